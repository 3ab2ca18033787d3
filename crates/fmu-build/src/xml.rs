//! FMI 2.0 and FMI 3.0 modelDescription.xml, written with quick-xml's `Writer`.

use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::Writer;

use crate::table::{ModelTable, VarType, Variable};

pub(crate) const GENERATION_TOOL: &str = "HillMuscle fmu-build";

/// An xs:double that round-trips (shortest representation), e.g. `0.14145`,
/// `289`, `1e-14`.
pub(crate) fn fmt_real(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-4..1e15).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// An enumeration value stored as f64 in the table (validated integral).
pub(crate) fn fmt_int(x: f64) -> String {
    format!("{}", x as i64)
}

pub(crate) struct Xml {
    w: Writer<Vec<u8>>,
}

impl Xml {
    pub(crate) fn new() -> Self {
        Xml {
            w: Writer::new_with_indent(Vec::new(), b' ', 2),
        }
    }

    pub(crate) fn event(&mut self, e: Event<'_>) {
        // Writing into a Vec<u8> cannot fail.
        self.w.write_event(e).expect("write to Vec");
    }

    pub(crate) fn decl(&mut self) {
        self.event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
    }

    pub(crate) fn comment(&mut self, text: &str) {
        // "--" is not allowed inside a comment.
        let t = format!(" {} ", text.replace("--", "- -"));
        self.event(Event::Comment(BytesText::from_escaped(t)));
    }

    fn element(name: &str, attrs: &[(&str, String)]) -> BytesStart<'static> {
        let mut e = BytesStart::new(name.to_string());
        for (k, v) in attrs {
            e.push_attribute((*k, v.as_str()));
        }
        e
    }

    pub(crate) fn start(&mut self, name: &str, attrs: &[(&str, String)]) {
        self.event(Event::Start(Self::element(name, attrs)));
    }

    pub(crate) fn empty(&mut self, name: &str, attrs: &[(&str, String)]) {
        self.event(Event::Empty(Self::element(name, attrs)));
    }

    pub(crate) fn end(&mut self, name: &str) {
        self.event(Event::End(BytesEnd::new(name.to_string())));
    }

    pub(crate) fn text_element(&mut self, name: &str, attrs: &[(&str, String)], text: &str) {
        self.start(name, attrs);
        self.event(Event::Text(BytesText::new(text)));
        self.end(name);
    }

    /// Insert already well-formed markup verbatim (the documentation fragment).
    pub(crate) fn raw(&mut self, markup: &str) {
        use std::io::Write;
        let out = self.w.get_mut();
        out.push(b'\n');
        out.write_all(markup.trim().as_bytes())
            .expect("write to Vec");
    }

    pub(crate) fn raw_line(&mut self, s: &str) {
        let out = self.w.get_mut();
        out.extend_from_slice(s.as_bytes());
    }

    pub(crate) fn finish(self) -> String {
        let mut s = String::from_utf8(self.w.into_inner()).expect("UTF-8 in, UTF-8 out");
        s.push('\n');
        s
    }
}

/// Push `(name, value)` when the value is present.
fn opt(attrs: &mut Vec<(&'static str, String)>, name: &'static str, v: Option<impl Into<String>>) {
    if let Some(v) = v {
        attrs.push((name, v.into()));
    }
}

impl ModelTable {
    fn root_attrs(&self, version: &str, token_attr: &'static str) -> Vec<(&'static str, String)> {
        let m = &self.model;
        let mut a = vec![
            ("fmiVersion", version.to_string()),
            ("modelName", m.name.clone()),
        ];
        if version.starts_with('2') {
            a.push((token_attr, m.instantiation_token.clone()));
            opt(&mut a, "description", m.description.clone());
        } else {
            opt(&mut a, "description", m.description.clone());
            a.push((token_attr, m.instantiation_token.clone()));
        }
        opt(&mut a, "author", m.author.clone());
        opt(&mut a, "version", m.version.clone());
        opt(&mut a, "copyright", m.copyright.clone());
        opt(&mut a, "license", m.license.clone());
        a.push(("generationTool", GENERATION_TOOL.to_string()));
        a.push(("variableNamingConvention", "flat".to_string()));
        a
    }

    fn write_units(&self, x: &mut Xml) {
        if self.units.is_empty() {
            return;
        }
        x.start("UnitDefinitions", &[]);
        for u in &self.units {
            x.start("Unit", &[("name", u.name.clone())]);
            let exps: Vec<(&str, String)> = u
                .base
                .exponents()
                .into_iter()
                .map(|(k, e)| (k, e.to_string()))
                .collect();
            x.empty("BaseUnit", &exps);
            x.end("Unit");
        }
        x.end("UnitDefinitions");
    }

    fn write_log_categories(&self, x: &mut Xml) {
        if self.log_categories.is_empty() {
            return;
        }
        x.start("LogCategories", &[]);
        for c in &self.log_categories {
            let mut a = vec![("name", c.name.clone())];
            opt(&mut a, "description", c.description.clone());
            x.empty("Category", &a);
        }
        x.end("LogCategories");
    }

    fn write_default_experiment(&self, x: &mut Xml) {
        let d = &self.default_experiment;
        let mut a = Vec::new();
        opt(&mut a, "startTime", d.start_time.map(fmt_real));
        opt(&mut a, "stopTime", d.stop_time.map(fmt_real));
        opt(&mut a, "tolerance", d.tolerance.map(fmt_real));
        opt(&mut a, "stepSize", d.step_size.map(fmt_real));
        if !a.is_empty() {
            x.empty("DefaultExperiment", &a);
        }
    }

    /// The attributes every variable element starts with, in the schema's order (FMI 2
    /// ScalarVariable and FMI 3 typed elements alike).
    fn variable_attrs(v: &Variable) -> Vec<(&'static str, String)> {
        let mut a = vec![
            ("name", v.name.clone()),
            ("valueReference", v.vr.to_string()),
        ];
        opt(&mut a, "description", v.description.clone());
        a.push(("causality", v.causality.as_str().into()));
        a.push(("variability", v.variability.as_str().into()));
        opt(&mut a, "initial", v.initial().map(|i| i.as_str()));
        a
    }

    /// Value attributes (declaredType, min, max, start) in the schema's order for
    /// FMI 2 type elements; FMI 3 accepts any order. A Float64 variable's unit and
    /// nominal are on its declared type ([`Variable::float_type_name`]).
    fn value_attrs(v: &Variable, a: &mut Vec<(&'static str, String)>) {
        let num = |x: f64| match v.var_type {
            VarType::Float64 => fmt_real(x),
            VarType::Boolean => (x != 0.0).to_string(),
            _ => fmt_int(x),
        };
        opt(
            a,
            "declaredType",
            v.declared_type.clone().or(v.float_type_name()),
        );
        opt(a, "min", v.min.map(num));
        opt(a, "max", v.max.map(num));
        opt(a, "start", v.start.map(num));
    }

    /// `<TypeDefinitions>`: the Float64 types of the variables' units and nominals
    /// (FMI 2 `<SimpleType><Real/>`, FMI 3 `<Float64Type/>`), then the enumerations.
    fn write_type_definitions(&self, x: &mut Xml, fmi3: bool) {
        let floats = self.float_types();
        if floats.is_empty() && self.enumerations.is_empty() {
            return;
        }
        x.start("TypeDefinitions", &[]);
        for (name, unit, nominal) in floats {
            let mut a = Vec::new();
            opt(&mut a, "unit", unit);
            opt(&mut a, "nominal", nominal.map(fmt_real));
            if fmi3 {
                a.insert(0, ("name", name));
                x.empty("Float64Type", &a);
            } else {
                x.start("SimpleType", &[("name", name)]);
                x.empty("Real", &a);
                x.end("SimpleType");
            }
        }
        for e in &self.enumerations {
            let mut a = vec![("name", e.name.clone())];
            opt(&mut a, "description", e.description.clone());
            let items = if fmi3 {
                x.start("EnumerationType", &a);
                "EnumerationType"
            } else {
                x.start("SimpleType", &a);
                x.start("Enumeration", &[]);
                "Enumeration"
            };
            for it in &e.items {
                let mut a = vec![("name", it.name.clone()), ("value", it.value.to_string())];
                opt(&mut a, "description", it.description.clone());
                x.empty("Item", &a);
            }
            x.end(items);
            if !fmi3 {
                x.end("SimpleType");
            }
        }
        x.end("TypeDefinitions");
    }

    /// FMI 2.0 Co-Simulation modelDescription.xml.
    pub fn fmi2_model_description(&self) -> String {
        let mut x = Xml::new();
        x.decl();
        let mut root = self.root_attrs("2.0", "guid");
        root.push(("numberOfEventIndicators", "0".into()));
        x.start("fmiModelDescription", &root);

        let id = self.model.model_identifier.clone();
        let c = &self.capabilities;
        let b = |x: bool| x.to_string();
        if c.model_exchange {
            x.empty(
                "ModelExchange",
                &[
                    ("modelIdentifier", id.clone()),
                    ("completedIntegratorStepNotNeeded", b(true)),
                    ("canNotUseMemoryManagementFunctions", b(true)),
                    ("canGetAndSetFMUstate", b(c.can_get_and_set_fmu_state)),
                    ("canSerializeFMUstate", b(c.can_serialize_fmu_state)),
                    (
                        "providesDirectionalDerivative",
                        b(c.provides_directional_derivatives),
                    ),
                ],
            );
        }
        x.empty(
            "CoSimulation",
            &[
                ("modelIdentifier", id),
                (
                    "canHandleVariableCommunicationStepSize",
                    b(c.can_handle_variable_communication_step_size),
                ),
                ("canInterpolateInputs", b(c.can_interpolate_inputs)),
                (
                    "maxOutputDerivativeOrder",
                    c.max_output_derivative_order.to_string(),
                ),
                ("canNotUseMemoryManagementFunctions", b(true)),
                ("canGetAndSetFMUstate", b(c.can_get_and_set_fmu_state)),
                ("canSerializeFMUstate", b(c.can_serialize_fmu_state)),
                (
                    "providesDirectionalDerivative",
                    b(c.provides_directional_derivatives),
                ),
            ],
        );

        self.write_units(&mut x);
        self.write_type_definitions(&mut x, false);

        self.write_log_categories(&mut x);
        self.write_default_experiment(&mut x);

        x.start("ModelVariables", &[]);
        for (i, v) in self.variables.iter().enumerate() {
            x.comment(&format!("index {}", i + 1));
            let a = Self::variable_attrs(v);
            x.start("ScalarVariable", &a);
            let mut ta = Vec::new();
            Self::value_attrs(v, &mut ta);
            if let Some(s) = self.state_of_derivative(v) {
                ta.push((
                    "derivative",
                    self.fmi2_index(&s.name).unwrap_or(0).to_string(),
                ));
            }
            // The table admits only types FMI 2 has (Float64, Int32, Boolean, Enumeration).
            let elem = v.var_type.fmi2_element().unwrap_or("Real");
            x.empty(elem, &ta);
            x.end("ScalarVariable");
        }
        x.end("ModelVariables");

        x.start("ModelStructure", &[]);
        if self.outputs().next().is_some() {
            x.start("Outputs", &[]);
            for v in self.outputs() {
                let mut a = vec![(
                    "index",
                    self.fmi2_index(&v.name)
                        .expect("output in table")
                        .to_string(),
                )];
                self.dependency_attrs(v, false, &mut a);
                x.empty("Unknown", &a);
            }
            x.end("Outputs");
        }
        let states = self.continuous_states();
        if !states.is_empty() {
            x.start("Derivatives", &[]);
            for (_, d) in &states {
                let mut a = vec![(
                    "index",
                    self.fmi2_index(&d.name).expect("in table").to_string(),
                )];
                self.dependency_attrs(d, false, &mut a);
                x.empty("Unknown", &a);
            }
            x.end("Derivatives");
        }
        if self.initial_unknowns().next().is_some() {
            x.start("InitialUnknowns", &[]);
            for v in self.initial_unknowns() {
                // No dependencies attribute: depends on all knowns (inputs and
                // exact parameters), which is what the equilibrium at
                // initialisation does.
                x.empty(
                    "Unknown",
                    &[(
                        "index",
                        self.fmi2_index(&v.name).expect("in table").to_string(),
                    )],
                );
            }
            x.end("InitialUnknowns");
        }
        x.end("ModelStructure");

        x.end("fmiModelDescription");
        x.finish()
    }

    /// `dependencies` (and `dependenciesKind`, when the table declares them) of `v`:
    /// FMI 2 indices or FMI 3 value references, ascending.
    fn dependency_attrs(&self, v: &Variable, fmi3: bool, a: &mut Vec<(&'static str, String)>) {
        let Some(deps) = &v.depends_on else {
            return;
        };
        let mut keyed: Vec<(usize, &str)> = deps
            .iter()
            .enumerate()
            .filter_map(|(i, d)| {
                let key = if fmi3 {
                    self.variable(d)?.vr as usize
                } else {
                    self.fmi2_index(d)?
                };
                let kind = v.dependencies_kind.as_ref().map_or("", |k| k[i].as_str());
                Some((key, kind))
            })
            .collect();
        keyed.sort_unstable();
        let join = |f: &dyn Fn(&(usize, &str)) -> String| {
            keyed.iter().map(f).collect::<Vec<_>>().join(" ")
        };
        a.push(("dependencies", join(&|e| e.0.to_string())));
        if v.dependencies_kind.is_some() {
            a.push(("dependenciesKind", join(&|e| e.1.to_string())));
        }
    }

    /// Space-separated 1-based indices of `depends_on`, ascending (FMI 2 wants
    /// them ordered).
    pub fn fmi2_dependencies(&self, v: &Variable) -> Option<String> {
        v.depends_on.as_ref().map(|deps| {
            let mut idx: Vec<usize> = deps.iter().filter_map(|d| self.fmi2_index(d)).collect();
            idx.sort_unstable();
            idx.iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(" ")
        })
    }

    /// Space-separated value references of `depends_on`, ascending.
    pub fn fmi3_dependencies(&self, v: &Variable) -> Option<String> {
        v.depends_on.as_ref().map(|deps| {
            let mut vrs: Vec<u32> = deps
                .iter()
                .filter_map(|d| self.variable(d))
                .map(|d| d.vr)
                .collect();
            vrs.sort_unstable();
            vrs.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
        })
    }

    /// FMI 3.0 Co-Simulation modelDescription.xml.
    pub fn fmi3_model_description(&self) -> String {
        let mut x = Xml::new();
        x.decl();
        let root = self.root_attrs("3.0", "instantiationToken");
        x.start("fmiModelDescription", &root);

        let c = &self.capabilities;
        let b = |x: bool| x.to_string();
        let dd = c.provides_directional_derivatives;
        // the attributes both interface elements start with, then each its own
        let with_shared = |own: &[(&'static str, String)]| {
            let mut a = vec![
                ("modelIdentifier", self.model.model_identifier.clone()),
                ("canGetAndSetFMUState", b(c.can_get_and_set_fmu_state)),
                ("canSerializeFMUState", b(c.can_serialize_fmu_state)),
                ("providesDirectionalDerivatives", b(dd)),
                ("providesAdjointDerivatives", b(dd)),
            ];
            a.extend_from_slice(own);
            a
        };
        if c.model_exchange {
            x.empty(
                "ModelExchange",
                &with_shared(&[
                    ("needsCompletedIntegratorStep", b(false)),
                    ("providesEvaluateDiscreteStates", b(false)),
                ]),
            );
        }
        x.empty(
            "CoSimulation",
            &with_shared(&[
                (
                    "maxOutputDerivativeOrder",
                    c.max_output_derivative_order.to_string(),
                ),
                ("providesIntermediateUpdate", b(false)),
                (
                    "canHandleVariableCommunicationStepSize",
                    b(c.can_handle_variable_communication_step_size),
                ),
                ("hasEventMode", b(false)),
            ]),
        );

        self.write_units(&mut x);
        self.write_type_definitions(&mut x, true);

        self.write_log_categories(&mut x);
        self.write_default_experiment(&mut x);

        x.start("ModelVariables", &[]);
        for v in &self.variables {
            let mut a = Self::variable_attrs(v);
            Self::value_attrs(v, &mut a);
            if let Some(s) = self.state_of_derivative(v) {
                a.push(("derivative", s.vr.to_string()));
            }
            let elem = v.var_type.fmi3_element();
            x.empty(elem, &a);
        }
        x.end("ModelVariables");

        x.start("ModelStructure", &[]);
        for v in self.outputs() {
            let mut a = vec![("valueReference", v.vr.to_string())];
            self.dependency_attrs(v, true, &mut a);
            x.empty("Output", &a);
        }
        for (_, d) in self.continuous_states() {
            let mut a = vec![("valueReference", d.vr.to_string())];
            self.dependency_attrs(d, true, &mut a);
            x.empty("ContinuousStateDerivative", &a);
        }
        for v in self.initial_unknowns() {
            x.empty("InitialUnknown", &[("valueReference", v.vr.to_string())]);
        }
        x.end("ModelStructure");

        x.end("fmiModelDescription");
        x.finish()
    }
}
