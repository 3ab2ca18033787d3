//! The variable table (`modelDescription/<Model>.toml`): its serde form and its
//! validation. Everything downstream (Rust constants, both modelDescription.xml
//! files, the documentation) works on a validated [`ModelTable`].

use std::collections::{BTreeMap, HashMap, HashSet};
use std::fmt;
use std::path::{Path, PathBuf};

use serde::Deserialize;

/// Why a table could not be loaded.
#[derive(Debug)]
pub enum Error {
    /// The file could not be read (or an output could not be written).
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The file is not valid TOML or does not have the table's shape.
    Parse { path: PathBuf, message: String },
    /// The table parsed but breaks one or more rules; every problem is listed.
    Invalid {
        path: PathBuf,
        problems: Vec<String>,
    },
    /// Anything else (e.g. `OUT_DIR` missing in a build script).
    Other(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Io { path, source } => write!(f, "{}: {source}", path.display()),
            Error::Parse { path, message } => {
                write!(
                    f,
                    "{}: not a valid variable table: {message}",
                    path.display()
                )
            }
            Error::Invalid { path, problems } => {
                write!(
                    f,
                    "{}: {} problem(s) in the variable table:",
                    path.display(),
                    problems.len()
                )?;
                for p in problems {
                    write!(f, "\n  - {p}")?;
                }
                Ok(())
            }
            Error::Other(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// The FMI variable vocabulary (one definition for the workspace: fmi-import's). A
/// table may use the types the export layer supports: Float64, Int32, Boolean and
/// Enumeration, and the causalities independent, parameter, input, output, local.
pub use fmi_import::types::{Causality, VarType, Variability};

/// What a variable's `bind` target is, when it is not a plain field of its type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Role {
    /// A Float64 parameter bound to an `fmu_export::Tolerance`: the integrator
    /// tolerance with the project's precedence (explicit, master's, start).
    Tolerance,
}

/// The `<CoSimulation>` capability flags, declared per model and checked against the
/// model at build time: `can_interpolate_inputs` needs an input with `derivative` or
/// `derivative_bind` (checked here), `max_output_derivative_order >= 1` needs
/// `impl fmu_export::OutputDerivatives` (checked by the compiler).
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Capabilities {
    #[serde(default)]
    pub can_handle_variable_communication_step_size: bool,
    /// FMI 2 input derivatives (first-order hold of inputs).
    #[serde(default)]
    pub can_interpolate_inputs: bool,
    #[serde(default)]
    pub max_output_derivative_order: u32,
    #[serde(default)]
    pub can_get_and_set_fmu_state: bool,
    #[serde(default)]
    pub can_serialize_fmu_state: bool,
    /// Also a Model Exchange FMU (`<ModelExchange>`): the continuous states are the
    /// variables with `state_derivative`; the model implements
    /// `fmu_export::ModelExchange` (checked by the compiler).
    #[serde(default)]
    pub model_exchange: bool,
    /// `fmi*GetDirectionalDerivative` (and FMI 3's adjoint): the model implements
    /// `fmu_export::DirectionalDerivatives` (checked by the compiler).
    #[serde(default)]
    pub provides_directional_derivatives: bool,
}

/// FMI `initial` attribute, derived from causality, variability and start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
}

impl Initial {
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Calculated => "calculated",
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    pub name: String,
    pub model_identifier: String,
    pub description: Option<String>,
    pub instantiation_token: String,
    pub version: Option<String>,
    pub author: Option<String>,
    pub copyright: Option<String>,
    pub license: Option<String>,
    /// File name of the HTML fragment (relative to the table's folder).
    pub documentation_fragment: Option<String>,
    /// The model's Rust type: with it the generated code binds variables (`bind`)
    /// to its fields and implements `fmu_export::Binding` for it.
    pub rust_type: Option<String>,
    /// The model's own FMU state after the bound variables: field paths (relative to
    /// `self`) of types implementing `fmu_export::Persist`, saved and loaded in order.
    #[serde(default)]
    pub state: Vec<String>,
    /// Version of that layout inside a serialised FMU state (default 1).
    pub state_version: Option<u32>,
    /// A unit table composed into this one (crate::compose).
    pub compose: Option<crate::compose::Compose>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
    pub tolerance: Option<f64>,
}

impl DefaultExperiment {
    /// The fields by their table names, in table order (checks, constants, documentation).
    pub fn fields(&self) -> [(&'static str, Option<f64>); 4] {
        [
            ("start_time", self.start_time),
            ("stop_time", self.stop_time),
            ("step_size", self.step_size),
            ("tolerance", self.tolerance),
        ]
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogCategory {
    pub name: String,
    pub description: Option<String>,
}

/// SI base-unit exponents (FMI `BaseUnit`).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseUnit {
    #[serde(default)]
    pub kg: i32,
    #[serde(default)]
    pub m: i32,
    #[serde(default)]
    pub s: i32,
    #[serde(default, rename = "A")]
    pub a: i32,
    #[serde(default, rename = "K")]
    pub k: i32,
    #[serde(default)]
    pub mol: i32,
    #[serde(default)]
    pub cd: i32,
    #[serde(default)]
    pub rad: i32,
}

impl BaseUnit {
    /// (attribute name, exponent) for every non-zero exponent, in FMI attribute order.
    pub fn exponents(&self) -> Vec<(&'static str, i32)> {
        [
            ("kg", self.kg),
            ("m", self.m),
            ("s", self.s),
            ("A", self.a),
            ("K", self.k),
            ("mol", self.mol),
            ("cd", self.cd),
            ("rad", self.rad),
        ]
        .into_iter()
        .filter(|(_, e)| *e != 0)
        .collect()
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Unit {
    pub name: String,
    #[serde(default)]
    pub base: BaseUnit,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnumItem {
    pub name: String,
    pub value: i64,
    pub description: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Enumeration {
    pub name: String,
    pub description: Option<String>,
    pub items: Vec<EnumItem>,
    /// A Rust enum the model already has (a path, e.g. `muscle_unit::Tendon`, with
    /// `from_i64`/`value`) instead of a generated one.
    pub rust: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    #[serde(rename = "type")]
    pub var_type: VarType,
    pub declared_type: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: Option<String>,
    pub start: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
    /// Outputs only: names of the inputs this output depends on directly.
    /// Absent means "depends on all" (no `dependencies` attribute).
    pub depends_on: Option<Vec<String>>,
    pub description: Option<String>,
    /// Rust place (relative to `self`) that holds the value, e.g. `params.f0`:
    /// the generated binding reads, writes, starts and saves it.
    pub bind: Option<String>,
    pub role: Option<Role>,
    /// Inputs: the first time derivative (FMI 2 input derivative of order 1) is set as
    /// this Float64 input variable is set, through all of its checks.
    pub derivative: Option<String>,
    /// Inputs: the field the first time derivative is stored in; outputs: the field
    /// that holds the output's first time derivative.
    pub derivative_bind: Option<String>,
    /// A continuous state (Model Exchange): the name of the local Float64 variable
    /// that is its time derivative.
    pub state_derivative: Option<String>,
    /// `dependenciesKind` of each `depends_on` entry (FMI: dependent, constant, fixed,
    /// tunable, discrete); absent: not declared (= dependent).
    pub dependencies_kind: Option<Vec<String>>,
    /// Bound parameters and inputs: the `[model] state_version` that added the
    /// variable to the FMU state; states of older versions are read without it (it
    /// keeps its start value).
    pub since_state: Option<u32>,
}

impl Variable {
    /// The FMI `initial` attribute to write, `None` where FMI forbids it
    /// (inputs, the independent variable).
    pub fn initial(&self) -> Option<Initial> {
        match self.causality {
            Causality::Independent | Causality::Input => None,
            Causality::Parameter => Some(Initial::Exact),
            // refused by the table's rules; the FMI default
            Causality::CalculatedParameter | Causality::StructuralParameter => {
                Some(Initial::Calculated)
            }
            Causality::Output | Causality::Local => Some(if self.start.is_some() {
                Initial::Exact
            } else {
                Initial::Calculated
            }),
        }
    }

    /// The Float64 type definition this variable is declared with (`declaredType`):
    /// named after its unit and nominal, e.g. `m`, `N`, `m, nominal 0.1`, `nominal 100`.
    /// The unit and nominal are written only on that type, not on the variable
    /// (fmi-sim's FMI 3 reader refuses them there); min, max and start stay on the
    /// variable. `None` for other types and for Float64 variables with neither.
    pub fn float_type_name(&self) -> Option<String> {
        if self.var_type != VarType::Float64 {
            return None;
        }
        let nominal = self
            .nominal
            .map(|n| format!("nominal {}", crate::xml::fmt_real(n)));
        match (&self.unit, nominal) {
            (None, None) => None,
            (Some(u), None) => Some(u.clone()),
            (None, Some(n)) => Some(n),
            (Some(u), Some(n)) => Some(format!("{u}, {n}")),
        }
    }

    /// SCREAMING_SNAKE_CASE Rust identifier of the name (`totalLengthRate` ->
    /// `TOTAL_LENGTH_RATE`, `passiveC1` -> `PASSIVE_C1`).
    pub fn const_name(&self) -> String {
        screaming_snake(&self.name)
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTable {
    pub(crate) model: ModelSection,
    #[serde(default)]
    pub(crate) default_experiment: DefaultExperiment,
    #[serde(default)]
    pub(crate) capabilities: Capabilities,
    #[serde(default)]
    pub(crate) log_category: Vec<LogCategory>,
    #[serde(default)]
    pub(crate) unit: Vec<Unit>,
    #[serde(default)]
    pub(crate) enumeration: Vec<Enumeration>,
    #[serde(default)]
    pub(crate) variable: Vec<Variable>,
}

/// A parsed and validated variable table.
#[derive(Debug, Clone)]
pub struct ModelTable {
    pub model: ModelSection,
    pub default_experiment: DefaultExperiment,
    pub capabilities: Capabilities,
    pub log_categories: Vec<LogCategory>,
    pub units: Vec<Unit>,
    pub enumerations: Vec<Enumeration>,
    /// In table order; this is also the order of ModelVariables (FMI 2 indices
    /// are positions in this list, 1-based).
    pub variables: Vec<Variable>,
    /// Folder of the table file (the documentation fragment is relative to it).
    pub dir: PathBuf,
    /// The files the table was read from (itself and a composed unit table).
    pub sources: Vec<PathBuf>,
    /// Lookups by name (a set of 1000 muscles has 41,000 variables).
    pub(crate) index: Index,
}

/// Name -> position, and derivative name -> position of its state.
#[derive(Debug, Clone, Default)]
pub(crate) struct Index {
    by_name: HashMap<String, usize>,
    state_of: HashMap<String, usize>,
}

pub(crate) fn screaming_snake(name: &str) -> String {
    let mut out = String::new();
    let mut prev: Option<char> = None;
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            if c.is_ascii_uppercase() {
                if let Some(p) = prev {
                    if p.is_ascii_lowercase() || p.is_ascii_digit() {
                        out.push('_');
                    }
                }
            }
            out.push(c.to_ascii_uppercase());
            prev = Some(c);
        } else {
            if !out.is_empty() && !out.ends_with('_') {
                out.push('_');
            }
            prev = None;
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    out
}

impl ModelTable {
    /// Read and validate a table file.
    pub fn load(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::from_toml_str(&text, path, dir)
    }

    /// Parse and validate table text; `path` only names the source in errors.
    pub fn from_toml_str(text: &str, path: &Path, dir: PathBuf) -> Result<Self, Error> {
        let mut raw: RawTable = toml::from_str(text).map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut sources = vec![path.to_path_buf()];
        if let Some(c) = raw.model.compose.clone() {
            sources.push(crate::compose::compose(&mut raw, &c, &dir)?);
        }
        let table = ModelTable {
            model: raw.model,
            default_experiment: raw.default_experiment,
            capabilities: raw.capabilities,
            log_categories: raw.log_category,
            units: raw.unit,
            enumerations: raw.enumeration,
            variables: raw.variable,
            dir,
            sources,
            index: Index::default(),
        };
        let table = table.reindexed();
        let problems = table.problems();
        if problems.is_empty() {
            Ok(table)
        } else {
            Err(Error::Invalid {
                path: path.to_path_buf(),
                problems,
            })
        }
    }

    pub fn model_identifier(&self) -> &str {
        &self.model.model_identifier
    }

    pub fn enumeration(&self, name: &str) -> Option<&Enumeration> {
        self.enumerations.iter().find(|e| e.name == name)
    }

    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.index.by_name.get(name).map(|&i| &self.variables[i])
    }

    /// The table with its lookups rebuilt (after its variables changed).
    pub fn reindexed(mut self) -> Self {
        let mut ix = Index::default();
        for (i, v) in self.variables.iter().enumerate() {
            // the first of a duplicated name (refused by the checks)
            ix.by_name.entry(v.name.clone()).or_insert(i);
            if let Some(d) = &v.state_derivative {
                ix.state_of.entry(d.clone()).or_insert(i);
            }
        }
        self.index = ix;
        self
    }

    /// Validation of a table built in memory (a muscle set's layout): every problem.
    pub fn check(&self) -> Vec<String> {
        self.problems()
    }

    /// 1-based FMI 2 ScalarVariable index of a variable name.
    pub fn fmi2_index(&self, name: &str) -> Option<usize> {
        self.index.by_name.get(name).map(|i| i + 1)
    }

    /// Outputs, in table order.
    pub fn outputs(&self) -> impl Iterator<Item = &Variable> {
        self.variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
    }

    /// The Float64 type definitions (name, unit, nominal) the variables are declared
    /// with ([`Variable::float_type_name`]), each once, in order of first use.
    pub(crate) fn float_types(&self) -> Vec<(String, Option<&str>, Option<f64>)> {
        let mut out: Vec<(String, Option<&str>, Option<f64>)> = Vec::new();
        for v in &self.variables {
            if let Some(name) = v.float_type_name() {
                if !out.iter().any(|t| t.0 == name) {
                    out.push((name, v.unit.as_deref(), v.nominal));
                }
            }
        }
        out
    }

    /// Unknowns of Initialization Mode: outputs with initial calculated, and for Model
    /// Exchange the continuous states and their derivatives (calculated), in table
    /// order.
    pub fn initial_unknowns(&self) -> impl Iterator<Item = &Variable> {
        let me = self.capabilities.model_exchange;
        self.variables.iter().filter(move |v| {
            v.initial() == Some(Initial::Calculated)
                && (v.causality == Causality::Output
                    || (me && (v.state_derivative.is_some() || self.is_state_derivative(v))))
        })
    }

    /// The continuous states with their derivatives, in table order (Model Exchange).
    pub fn continuous_states(&self) -> Vec<(&Variable, &Variable)> {
        self.variables
            .iter()
            .filter_map(|v| {
                let d = self.variable(v.state_derivative.as_deref()?)?;
                Some((v, d))
            })
            .collect()
    }

    /// Is `v` the derivative of a continuous state?
    pub fn is_state_derivative(&self, v: &Variable) -> bool {
        self.index.state_of.contains_key(&v.name)
    }

    /// The state whose derivative `v` is.
    pub fn state_of_derivative(&self, v: &Variable) -> Option<&Variable> {
        self.index
            .state_of
            .get(&v.name)
            .map(|&i| &self.variables[i])
    }

    /// Type, causality and variability, and the start value they require; true for the
    /// independent variable.
    fn kind_rules(&self, v: &Variable, bad: &mut dyn FnMut(String)) -> bool {
        use Causality as C;
        use Variability as V;
        let mut independent = false;
        if !matches!(
            v.var_type,
            VarType::Float64 | VarType::Int32 | VarType::Boolean | VarType::Enumeration
        ) {
            bad(format!(
                "type {:?} is not supported by the export layer (Float64, Int32, Boolean, Enumeration)",
                v.var_type
            ));
        }
        let legal = match v.causality {
            C::CalculatedParameter | C::StructuralParameter => false,
            C::Independent => v.variability == V::Continuous,
            C::Parameter => matches!(v.variability, V::Fixed | V::Tunable),
            C::Input => matches!(v.variability, V::Discrete | V::Continuous),
            C::Output => matches!(v.variability, V::Constant | V::Discrete | V::Continuous),
            C::Local => true,
        };
        if !legal {
            bad(format!(
                "causality {} with variability {} is not allowed by FMI",
                v.causality.as_str(),
                v.variability.as_str()
            ));
        }
        if v.var_type != VarType::Float64 && v.variability == V::Continuous {
            bad("only Float64 variables can have variability continuous".into());
        }

        // start
        match v.causality {
            C::Independent => {
                independent = true;
                if v.var_type != VarType::Float64 {
                    bad("the independent variable must be Float64".into());
                }
                if v.start.is_some() {
                    bad("the independent variable must not have a start value".into());
                }
            }
            C::Input | C::Parameter => {
                if v.start.is_none() {
                    bad(format!("{}s need a start value", v.causality.as_str()));
                }
            }
            C::CalculatedParameter | C::StructuralParameter => {}
            C::Output | C::Local => {
                if v.variability == V::Constant {
                    if v.start.is_none() {
                        bad("constants need a start value".into());
                    }
                } else if v.start.is_some() {
                    bad(format!(
                        "{}s are calculated by the model and must not have a start value",
                        v.causality.as_str()
                    ));
                }
            }
        }
        independent
    }

    /// Start, min, max, nominal: finite and consistent.
    fn value_rules(&self, v: &Variable, bad: &mut dyn FnMut(String)) {
        for (what, x) in [
            ("start", v.start),
            ("min", v.min),
            ("max", v.max),
            ("nominal", v.nominal),
        ] {
            if let Some(x) = x {
                if !x.is_finite() {
                    bad(format!("{what} = {x} is not finite"));
                }
            }
        }
        if let (Some(lo), Some(hi)) = (v.min, v.max) {
            if lo > hi {
                bad(format!("min {lo} > max {hi}"));
            }
        }
        if let Some(s) = v.start {
            if v.min.is_some_and(|lo| s < lo) {
                bad(format!("start {s} < min {}", v.min.unwrap_or_default()));
            }
            if v.max.is_some_and(|hi| s > hi) {
                bad(format!("start {s} > max {}", v.max.unwrap_or_default()));
            }
        }
    }

    /// Binds, derivatives, the tolerance role.
    fn binding_rules(&self, v: &Variable, bad: &mut dyn FnMut(String)) {
        use Causality as C;
        if let Some(b) = &v.bind {
            if self.model.rust_type.is_none() {
                bad("bind needs model.rust_type (the type the binding is generated for)".into());
            }
            if !is_field_path(b) {
                bad(format!("bind {b:?} must be a field path like `params.f0`"));
            }
            if v.causality == C::Independent {
                bad(
                    "the independent variable is answered by the export layer; it cannot be bound"
                        .into(),
                );
            }
        }
        if (v.derivative.is_some() || v.derivative_bind.is_some()) && v.bind.is_none() {
            bad("derivative and derivative_bind need the variable itself bound".into());
        }
        if v.derivative.is_some() && v.derivative_bind.is_some() {
            bad("give derivative or derivative_bind, not both".into());
        }
        if let Some(d) = &v.derivative {
            match self.variable(d) {
                Some(dv) if dv.causality == C::Input && dv.var_type == VarType::Float64 => {}
                _ => bad(format!(
                    "derivative names {d:?}, which is not a Float64 input"
                )),
            }
        }
        if (v.derivative.is_some() || v.derivative_bind.is_some())
            && !matches!(v.causality, C::Input | C::Output)
        {
            bad("derivatives are declared for inputs and outputs only".into());
        }
        if v.derivative.is_some() && v.causality != C::Input {
            bad("derivative (a variable) is for inputs; outputs use derivative_bind".into());
        }
        if v.causality == C::Input
            && (v.derivative.is_some() || v.derivative_bind.is_some())
            && !self.capabilities.can_interpolate_inputs
        {
            bad(
                "an input derivative is declared but capabilities.can_interpolate_inputs is false"
                    .into(),
            );
        }
        if v.role == Some(Role::Tolerance)
            && (v.var_type != VarType::Float64 || v.causality != C::Parameter || v.bind.is_none())
        {
            bad("role tolerance needs a bound Float64 parameter".into());
        }
    }

    /// Units, declared types, enumeration items.
    fn type_rules(&self, v: &Variable, bad: &mut dyn FnMut(String)) {
        if let Some(u) = &v.unit {
            if v.var_type != VarType::Float64 {
                bad("only Float64 variables can have a unit".into());
            } else if !self.units.iter().any(|x| &x.name == u) {
                bad(format!("unit {u:?} is not declared in [[unit]]"));
            }
        }

        match v.var_type {
            VarType::Int32 | VarType::Boolean => {
                if v.declared_type.is_some() || v.nominal.is_some() {
                    bad("declared_type and nominal are not supported for Int32/Boolean".into());
                }
                for (what, x) in [("start", v.start), ("min", v.min), ("max", v.max)] {
                    if let Some(x) = x {
                        let ok = match v.var_type {
                            VarType::Boolean => what == "start" && (x == 0.0 || x == 1.0),
                            _ => x.fract() == 0.0 && x.abs() <= i32::MAX as f64,
                        };
                        if !ok {
                            bad(format!("{what} {x} is not a legal {:?} value", v.var_type));
                        }
                    }
                }
            }
            VarType::Float64 => {
                if v.declared_type.is_some() {
                    bad("declared_type is only supported for Enumeration variables".into());
                }
                if let Some(nom) = v.nominal {
                    if nom <= 0.0 {
                        bad(format!("nominal {nom} must be > 0"));
                    }
                }
            }
            VarType::Enumeration => {
                if v.nominal.is_some() {
                    bad("nominal is only allowed for Float64 variables".into());
                }
                match v.declared_type.as_deref() {
                    None => bad("Enumeration variables need declared_type".into()),
                    Some(t) => match self.enumeration(t) {
                        None => bad(format!(
                            "declared_type {t:?} is not a declared [[enumeration]]"
                        )),
                        Some(e) => {
                            for (what, x) in [("start", v.start), ("min", v.min), ("max", v.max)] {
                                if let Some(x) = x {
                                    if x.fract() != 0.0
                                        || !e.items.iter().any(|it| it.value as f64 == x)
                                    {
                                        let vals: Vec<String> =
                                            e.items.iter().map(|it| it.value.to_string()).collect();
                                        bad(format!(
                                            "{what} {x} is not an item value of {t} ({})",
                                            vals.join(", ")
                                        ));
                                    }
                                }
                            }
                        }
                    },
                }
            }
            // refused above (not supported by the export layer)
            _ => {}
        }
    }

    /// State derivatives and dependencies.
    fn structure_rules(
        &self,
        v: &Variable,
        sd_count: &HashMap<&str, usize>,
        bad: &mut dyn FnMut(String),
    ) {
        use Causality as C;
        use Variability as V;
        if let Some(sd) = &v.state_derivative {
            if !self.capabilities.model_exchange {
                bad("state_derivative needs capabilities.model_exchange".into());
            }
            if v.var_type != VarType::Float64
                || v.variability != V::Continuous
                || !matches!(v.causality, C::Output | C::Local)
            {
                bad("a continuous state must be a continuous Float64 output or local".into());
            }
            match self.variable(sd) {
                Some(d)
                    if d.var_type == VarType::Float64
                        && d.variability == V::Continuous
                        && d.causality == C::Local
                        && d.state_derivative.is_none() => {}
                _ => bad(format!(
                    "state_derivative names {sd:?}, which is not a continuous Float64 local (that is not a state itself)"
                )),
            }
            if sd_count.get(sd.as_str()).copied().unwrap_or(0) > 1 {
                bad(format!("{sd:?} is the derivative of more than one state"));
            }
        }
        if let Some(kinds) = &v.dependencies_kind {
            const KINDS: [&str; 5] = ["dependent", "constant", "fixed", "tunable", "discrete"];
            if v.depends_on.as_ref().map(Vec::len) != Some(kinds.len()) {
                bad("dependencies_kind needs one entry per depends_on entry".into());
            }
            for k in kinds {
                if !KINDS.contains(&k.as_str()) {
                    bad(format!("dependencies_kind {k:?} is not one of {KINDS:?}"));
                }
            }
        }
        if let Some(deps) = &v.depends_on {
            if v.causality != C::Output && !self.is_state_derivative(v) {
                bad("depends_on is only for outputs and state derivatives".into());
            }
            let mut seen = HashSet::new();
            for d in deps {
                if !seen.insert(d.as_str()) {
                    bad(format!("depends_on lists {d:?} twice"));
                }
                match self.variable(d) {
                    None => bad(format!("depends_on names {d:?}, which is not a variable")),
                    Some(dv)
                        if dv.causality != C::Input && dv.state_derivative.is_none() =>
                    {
                        bad(format!(
                            "depends_on names {d:?}, which is a {} (only inputs and continuous states are allowed)",
                            dv.causality.as_str()
                        ))
                    }
                    Some(_) => {}
                }
            }
        }
    }

    /// The model section and the default experiment.
    fn model_problems(&self, p: &mut Vec<String>) {
        let m = &self.model;
        if !is_c_identifier(&m.model_identifier) {
            p.push(format!(
                "model.model_identifier {:?} must be a C identifier (it prefixes the exported functions and names the shared library)",
                m.model_identifier
            ));
        }
        if m.name.trim().is_empty() {
            p.push("model.name is empty".into());
        }
        if m.instantiation_token.trim().is_empty() {
            p.push("model.instantiation_token is empty".into());
        }

        let de = &self.default_experiment;
        for (what, v) in de.fields() {
            if let Some(v) = v {
                if !v.is_finite() {
                    p.push(format!("default_experiment.{what} = {v} is not finite"));
                }
            }
        }
        if let (Some(a), Some(b)) = (de.start_time, de.stop_time) {
            if b < a {
                p.push(format!(
                    "default_experiment: stop_time {b} < start_time {a}"
                ));
            }
        }
        for (what, v) in [("step_size", de.step_size), ("tolerance", de.tolerance)] {
            if let Some(v) = v {
                if v <= 0.0 {
                    p.push(format!("default_experiment.{what} = {v} must be > 0"));
                }
            }
        }
    }

    /// Log categories, units and enumerations: unique, non-empty.
    fn declaration_problems(&self, p: &mut Vec<String>) {
        let mut seen = HashSet::new();
        for c in &self.log_categories {
            if !seen.insert(c.name.as_str()) {
                p.push(format!("log category {:?} declared twice", c.name));
            }
        }

        let mut seen = HashSet::new();
        for u in &self.units {
            if u.name.is_empty() {
                p.push("a unit has an empty name".into());
            }
            if !seen.insert(u.name.as_str()) {
                p.push(format!("unit {:?} declared twice", u.name));
            }
        }

        let mut seen = HashSet::new();
        for e in &self.enumerations {
            if !seen.insert(e.name.as_str()) {
                p.push(format!("enumeration {:?} declared twice", e.name));
            }
            if e.items.is_empty() {
                p.push(format!("enumeration {:?} has no items", e.name));
            }
            let mut names = HashSet::new();
            let mut values = HashSet::new();
            for it in &e.items {
                if !names.insert(it.name.as_str()) {
                    p.push(format!(
                        "enumeration {:?}: item name {:?} used twice",
                        e.name, it.name
                    ));
                }
                if !values.insert(it.value) {
                    p.push(format!(
                        "enumeration {:?}: item value {} used twice",
                        e.name, it.value
                    ));
                }
            }
        }
    }
    /// Every rule the table breaks (empty when valid).
    fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        self.model_problems(&mut p);
        self.declaration_problems(&mut p);

        // how many states name each derivative (one pass: a set has 2 N states)
        let mut sd_count: HashMap<&str, usize> = HashMap::new();
        for v in &self.variables {
            if let Some(sd) = &v.state_derivative {
                *sd_count.entry(sd.as_str()).or_default() += 1;
            }
        }
        let mut names: HashSet<&str> = HashSet::new();
        let mut vrs: BTreeMap<u32, &str> = BTreeMap::new();
        let mut consts: HashMap<String, &str> = HashMap::new();
        let mut independents = 0;
        for v in &self.variables {
            let n = v.name.as_str();
            let mut bad = |msg: String| p.push(format!("variable {n:?}: {msg}"));
            if n.is_empty() {
                bad("empty name".into());
            }
            if !names.insert(n) {
                bad("name declared twice".into());
            }
            if let Some(other) = vrs.insert(v.vr, n) {
                if other != n {
                    bad(format!(
                        "value reference {} already used by {other:?}",
                        v.vr
                    ));
                }
            }
            let c = v.const_name();
            if c.is_empty() || c.starts_with(|ch: char| ch.is_ascii_digit()) {
                bad(format!("name gives no usable Rust constant name ({c:?})"));
            } else if let Some(other) = consts.insert(c.clone(), n) {
                bad(format!(
                    "Rust constant vr::{c} collides with variable {other:?}"
                ));
            }

            if self.kind_rules(v, &mut bad) {
                independents += 1;
            }
            self.value_rules(v, &mut bad);
            self.binding_rules(v, &mut bad);
            self.type_rules(v, &mut bad);
            self.structure_rules(v, &sd_count, &mut bad);
        }
        for (name, _, _) in self.float_types() {
            if self.enumeration(&name).is_some() {
                p.push(format!(
                    "enumeration {name:?} has the name of the generated Float64 type of unit/nominal {name:?}"
                ));
            }
        }
        // (a set's own table has no inputs: its units bring them)
        let has_inputs = self
            .variables
            .iter()
            .any(|v| v.causality == Causality::Input);
        if self.capabilities.can_interpolate_inputs
            && has_inputs
            && !self.variables.iter().any(|v| {
                v.causality == Causality::Input
                    && (v.derivative.is_some() || v.derivative_bind.is_some())
            })
        {
            p.push("capabilities.can_interpolate_inputs is true but no input declares derivative or derivative_bind".into());
        }
        for path in &self.model.state {
            if !is_field_path(path) {
                p.push(format!(
                    "model.state: {path:?} must be a field path like `integration`"
                ));
            }
        }
        if independents > 1 {
            p.push(format!(
                "{independents} independent variables declared, at most one allowed"
            ));
        }
        if self.variables.is_empty() {
            p.push("no [[variable]] declared".into());
        }
        p
    }
}

/// A Rust field path relative to `self` as the generated binding writes it
/// (`params.f0`, `muscles[3].lm`).
fn is_field_path(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|ch| ch.is_ascii_alphanumeric() || "_.[]".contains(ch))
}

fn is_c_identifier(s: &str) -> bool {
    let mut cs = s.chars();
    matches!(cs.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && cs.all(|c| c.is_ascii_alphanumeric() || c == '_')
}
