//! modelDescription.xml (FMI 2.0 and 3.0) parsed with quick-xml into plain data.
//!
//! Only what a Co-Simulation master needs is kept: version, identifiers, the
//! CoSimulation capabilities, the scalar variables and the default experiment.
//! Array variables of FMI 3 (with `<Dimension>`) are recorded but flagged so that the
//! master refuses to use them by name.
//!
//! FMI 3 aliases (`<Alias name=".." description=".." displayUnit=".."/>` children of a
//! variable) are listed in [`Variable::aliases`] of their variable and, as fmpy does,
//! appended to [`ModelDescription::variables`] after all declared variables (in document
//! order) as copies of their variable with the alias's name, description and display
//! unit and [`Variable::alias_of`] set: they can be read and recorded by name, and the
//! default outputs of a simulation include them after the declared outputs.

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// FMI major version.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0
    Fmi2,
    /// FMI 3.0
    Fmi3,
}

pub use crate::types::{Causality, VarType, Variability};

/// One (scalar) model variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Variable name.
    pub name: String,
    /// Value reference.
    pub value_reference: u32,
    /// Data type.
    pub var_type: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// The `initial` attribute, if given.
    pub initial: Option<String>,
    /// The start value as written in the XML (FMI 3 strings: the first `<Start value>`).
    pub start: Option<String>,
    /// Description.
    pub description: Option<String>,
    /// Unit (FMI 2: on the `<Real>` element; FMI 3: on the variable), else the unit of
    /// its `declaredType` (FMI 2 `<SimpleType><Real unit>`, FMI 3 `<Float64Type unit>`).
    pub unit: Option<String>,
    /// FMI 3 array variable (has `<Dimension>` children): not usable by name in the master.
    pub is_array: bool,
    /// Display unit (FMI 2: on the `<Real>` element; FMI 3: on the variable or alias),
    /// else its `declaredType`'s.
    pub display_unit: Option<String>,
    /// FMI 3 `<Alias>` children of this variable.
    pub aliases: Vec<Alias>,
    /// For an alias entry: the name of the variable it is an alias of.
    pub alias_of: Option<String>,
}

/// An FMI 3 `<Alias>` element.
#[derive(Debug, Clone, PartialEq)]
pub struct Alias {
    /// name
    pub name: String,
    /// description
    pub description: Option<String>,
    /// displayUnit
    pub display_unit: Option<String>,
}

/// The CoSimulation element.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CoSimulation {
    /// modelIdentifier: the shared library's base name.
    pub model_identifier: String,
    /// canHandleVariableCommunicationStepSize
    pub can_handle_variable_step: bool,
    /// canGetAndSetFMUstate (FMI 2) / canGetAndSetFMUState (FMI 3)
    pub can_get_and_set_state: bool,
    /// canInterpolateInputs (FMI 2 only; false for FMI 3)
    pub can_interpolate_inputs: bool,
    /// maxOutputDerivativeOrder
    pub max_output_derivative_order: u32,
    /// FMI 3 hasEventMode
    pub has_event_mode: bool,
}

/// The DefaultExperiment element.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefaultExperiment {
    /// startTime
    pub start_time: Option<f64>,
    /// stopTime
    pub stop_time: Option<f64>,
    /// tolerance
    pub tolerance: Option<f64>,
    /// stepSize
    pub step_size: Option<f64>,
}

/// A parsed modelDescription.xml.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    /// FMI version.
    pub fmi_version: FmiVersion,
    /// The version string as written.
    pub fmi_version_string: String,
    /// modelName.
    pub model_name: String,
    /// FMI 2 guid or FMI 3 instantiationToken.
    pub guid: String,
    /// The CoSimulation capabilities.
    pub co_simulation: CoSimulation,
    /// The default experiment (all fields optional).
    pub default_experiment: DefaultExperiment,
    /// All variables, in document order.
    pub variables: Vec<Variable>,
    /// Name -> position in `variables` (a muscle set of 10,000 muscles has 410,000).
    by_name: std::collections::HashMap<String, usize>,
}

impl ModelDescription {
    /// Finds a variable by name.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }

    /// The variables of causality output, in document order.
    pub fn outputs(&self) -> impl Iterator<Item = &Variable> {
        self.variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
    }
}

fn attrs(e: &BytesStart<'_>) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| format!("bad attribute: {err}"))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let value = a
            .unescape_value()
            .map_err(|err| format!("bad attribute value of {key}: {err}"))?
            .into_owned();
        out.push((key, value));
    }
    Ok(out)
}

fn get<'a>(a: &'a [(String, String)], key: &str) -> Option<&'a str> {
    a.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

fn flag(a: &[(String, String)], key: &str) -> bool {
    matches!(get(a, key), Some("true") | Some("1"))
}

fn float(a: &[(String, String)], key: &str) -> Result<Option<f64>, String> {
    match get(a, key) {
        None => Ok(None),
        Some(s) => s
            .trim()
            .parse::<f64>()
            .map(Some)
            .map_err(|_| format!("{key}=\"{s}\" is not a number")),
    }
}

fn causality(s: Option<&str>, name: &str) -> Result<Causality, String> {
    Ok(match s {
        None | Some("local") => Causality::Local,
        Some("parameter") => Causality::Parameter,
        Some("calculatedParameter") => Causality::CalculatedParameter,
        Some("structuralParameter") => Causality::StructuralParameter,
        Some("input") => Causality::Input,
        Some("output") => Causality::Output,
        Some("independent") => Causality::Independent,
        Some(other) => return Err(format!("variable {name}: unknown causality \"{other}\"")),
    })
}

fn variability(s: Option<&str>, t: VarType, name: &str) -> Result<Variability, String> {
    Ok(match s {
        None if t.is_real() => Variability::Continuous,
        None => Variability::Discrete,
        Some("constant") => Variability::Constant,
        Some("fixed") => Variability::Fixed,
        Some("tunable") => Variability::Tunable,
        Some("discrete") => Variability::Discrete,
        Some("continuous") => Variability::Continuous,
        Some(other) => return Err(format!("variable {name}: unknown variability \"{other}\"")),
    })
}

/// A variable under construction while its children are read.
struct Pending {
    attrs: Vec<(String, String)>,
    var_type: Option<VarType>,
    type_attrs: Vec<(String, String)>,
    start_child: Option<String>,
    is_array: bool,
    aliases: Vec<Alias>,
}

/// (unit, displayUnit) of the float type definitions, by type name.
type FloatTypes = std::collections::HashMap<String, (Option<String>, Option<String>)>;

fn float_type(a: &[(String, String)]) -> (Option<String>, Option<String>) {
    (
        get(a, "unit").map(str::to_string),
        get(a, "displayUnit").map(str::to_string),
    )
}

impl Pending {
    fn finish(self, version: FmiVersion, types: &FloatTypes) -> Result<Variable, String> {
        let name = get(&self.attrs, "name")
            .ok_or("a variable without a name")?
            .to_string();
        let vr = get(&self.attrs, "valueReference")
            .ok_or_else(|| format!("variable {name}: no valueReference"))?;
        let value_reference = vr.trim().parse::<u32>().map_err(|_| {
            format!("variable {name}: valueReference \"{vr}\" is not an unsigned integer")
        })?;
        let var_type = self
            .var_type
            .ok_or_else(|| format!("variable {name}: no type element (Real, Integer, ...)"))?;
        // FMI 2 keeps start/unit on the type element, FMI 3 on the variable itself.
        let typed = match version {
            FmiVersion::Fmi2 => &self.type_attrs,
            FmiVersion::Fmi3 => &self.attrs,
        };
        let start = get(typed, "start").map(str::to_string).or(self.start_child);
        let declared = get(typed, "declaredType").and_then(|t| types.get(t));
        Ok(Variable {
            causality: causality(get(&self.attrs, "causality"), &name)?,
            variability: variability(get(&self.attrs, "variability"), var_type, &name)?,
            initial: get(&self.attrs, "initial").map(str::to_string),
            description: get(&self.attrs, "description").map(str::to_string),
            unit: get(typed, "unit")
                .map(str::to_string)
                .or_else(|| declared.and_then(|d| d.0.clone())),
            display_unit: get(typed, "displayUnit")
                .map(str::to_string)
                .or_else(|| declared.and_then(|d| d.1.clone())),
            start,
            name,
            value_reference,
            var_type,
            is_array: self.is_array,
            aliases: self.aliases,
            alias_of: None,
        })
    }
}

/// The state of [`parse`] between XML events.
#[derive(Default)]
struct Parser {
    root: Option<Vec<(String, String)>>,
    version: Option<FmiVersion>,
    co_sim: Option<CoSimulation>,
    default_experiment: DefaultExperiment,
    variables: Vec<Variable>,
    /// The names of the open elements.
    stack: Vec<Vec<u8>>,
    pending: Option<Pending>,
    float_types: FloatTypes,
    /// The FMI 2 SimpleType whose Real child is next.
    simple_type: Option<String>,
}

/// Parses the text of a modelDescription.xml. The error is a plain message; the caller
/// adds the file name.
pub fn parse(xml: &str) -> Result<ModelDescription, String> {
    let mut reader = Reader::from_str(xml);
    reader.config_mut().trim_text(true);
    let mut p = Parser::default();
    loop {
        let event = reader
            .read_event()
            .map_err(|e| format!("XML error at byte {}: {e}", reader.error_position()))?;
        let (e, empty) = match &event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                p.stack.pop();
                if p.stack.len() == 2 {
                    p.finish_variable()?;
                }
                continue;
            }
            Event::Eof => {
                if let Some(open) = p.stack.last() {
                    return Err(format!(
                        "unexpected end of file inside <{}>",
                        String::from_utf8_lossy(open)
                    ));
                }
                break;
            }
            _ => continue,
        };
        let name = e.name().as_ref().to_vec();
        let depth = p.stack.len();
        p.element(&name, attrs(e)?)?;
        if empty {
            if depth == 2 {
                p.finish_variable()?;
            }
        } else {
            p.stack.push(name);
        }
    }
    p.finish()
}

impl Parser {
    fn version(&self) -> FmiVersion {
        self.version.unwrap_or(FmiVersion::Fmi2)
    }

    /// The variable being read, if any, complete.
    fn finish_variable(&mut self) -> Result<(), String> {
        if let Some(p) = self.pending.take() {
            let v = p.finish(self.version(), &self.float_types)?;
            self.variables.push(v);
        }
        Ok(())
    }

    /// An element opened (or empty) below the open ones.
    fn element(&mut self, name: &[u8], a: Vec<(String, String)>) -> Result<(), String> {
        let version = self.version();
        let in_section = |s: &[u8]| self.stack.get(1).is_some_and(|t| t == s);
        let types = in_section(b"TypeDefinitions");
        match (self.stack.len(), name) {
            (0, b"fmiModelDescription") => {
                let v = get(&a, "fmiVersion").ok_or("no fmiVersion attribute")?;
                self.version = Some(if v.starts_with("2.") {
                    FmiVersion::Fmi2
                } else if v.starts_with("3.") {
                    FmiVersion::Fmi3
                } else {
                    return Err(format!("unsupported fmiVersion \"{v}\""));
                });
                self.root = Some(a);
            }
            (0, other) => {
                return Err(format!(
                    "root element is <{}>, expected <fmiModelDescription>",
                    String::from_utf8_lossy(other)
                ))
            }
            (1, b"CoSimulation") => self.co_sim = Some(co_simulation(version, &a)?),
            (1, b"DefaultExperiment") => {
                self.default_experiment = DefaultExperiment {
                    start_time: float(&a, "startTime")?,
                    stop_time: float(&a, "stopTime")?,
                    tolerance: float(&a, "tolerance")?,
                    step_size: float(&a, "stepSize")?,
                };
            }
            (2, b"Float64Type" | b"Float32Type") if types && version == FmiVersion::Fmi3 => {
                if let Some(n) = get(&a, "name") {
                    self.float_types.insert(n.to_string(), float_type(&a));
                }
            }
            (2, b"SimpleType") if types => {
                self.simple_type = get(&a, "name").map(str::to_string);
            }
            (3, b"Real") if types && version == FmiVersion::Fmi2 => {
                if let Some(n) = self.simple_type.take() {
                    self.float_types.insert(n, float_type(&a));
                }
            }
            (2, tag) if in_section(b"ModelVariables") => {
                let var_type = match version {
                    FmiVersion::Fmi2 if tag == b"ScalarVariable" => None,
                    FmiVersion::Fmi3 => Some(VarType::from_element(tag).ok_or_else(|| {
                        format!(
                            "unknown variable element <{}>",
                            String::from_utf8_lossy(tag)
                        )
                    })?),
                    _ => return Ok(()),
                };
                self.pending = Some(Pending {
                    attrs: a,
                    var_type,
                    type_attrs: Vec::new(),
                    start_child: None,
                    is_array: false,
                    aliases: Vec::new(),
                });
            }
            (3, tag) => {
                if let Some(p) = self.pending.as_mut() {
                    p.child(version, tag, a)?;
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// The model description of what was read: the FMI 3 aliases after the declared
    /// variables, as fmpy lists them.
    fn finish(self) -> Result<ModelDescription, String> {
        let version = self.version();
        let root = self.root.ok_or("no <fmiModelDescription> element")?;
        let co_simulation = self
            .co_sim
            .ok_or("no <CoSimulation> element: not a Co-Simulation FMU")?;
        let guid_key = match version {
            FmiVersion::Fmi2 => "guid",
            FmiVersion::Fmi3 => "instantiationToken",
        };
        let guid = get(&root, guid_key)
            .ok_or_else(|| format!("no {guid_key} attribute"))?
            .to_string();
        let mut variables = self.variables;
        let aliases = aliases(&variables)?;
        variables.extend(aliases);
        let mut by_name = std::collections::HashMap::with_capacity(variables.len());
        for (i, v) in variables.iter().enumerate() {
            by_name.entry(v.name.clone()).or_insert(i);
        }
        Ok(ModelDescription {
            fmi_version: version,
            fmi_version_string: get(&root, "fmiVersion").unwrap_or_default().to_string(),
            model_name: get(&root, "modelName").unwrap_or_default().to_string(),
            guid,
            co_simulation,
            default_experiment: self.default_experiment,
            variables,
            by_name,
        })
    }
}

impl Pending {
    /// A child element of the variable: FMI 2 its type element, FMI 3 its dimensions,
    /// start values and aliases.
    fn child(
        &mut self,
        version: FmiVersion,
        tag: &[u8],
        a: Vec<(String, String)>,
    ) -> Result<(), String> {
        match version {
            FmiVersion::Fmi2 => {
                if let Some(t) = VarType::from_element(tag) {
                    self.var_type = Some(t);
                    self.type_attrs = a;
                }
            }
            FmiVersion::Fmi3 => match tag {
                b"Dimension" => self.is_array = true,
                b"Start" if self.start_child.is_none() => {
                    self.start_child = get(&a, "value").map(str::to_string);
                }
                b"Alias" => {
                    let name = get(&a, "name")
                        .ok_or("an <Alias> without a name")?
                        .to_string();
                    self.aliases.push(Alias {
                        name,
                        description: get(&a, "description").map(str::to_string),
                        display_unit: get(&a, "displayUnit").map(str::to_string),
                    });
                }
                _ => {}
            },
        }
        Ok(())
    }
}

fn co_simulation(version: FmiVersion, a: &[(String, String)]) -> Result<CoSimulation, String> {
    let state_key = match version {
        FmiVersion::Fmi2 => "canGetAndSetFMUstate",
        FmiVersion::Fmi3 => "canGetAndSetFMUState",
    };
    let order = match get(a, "maxOutputDerivativeOrder") {
        None => 0,
        Some(s) => s
            .trim()
            .parse::<u32>()
            .map_err(|_| format!("maxOutputDerivativeOrder=\"{s}\" is not an unsigned integer"))?,
    };
    Ok(CoSimulation {
        model_identifier: get(a, "modelIdentifier")
            .ok_or("<CoSimulation> without modelIdentifier")?
            .to_string(),
        can_handle_variable_step: flag(a, "canHandleVariableCommunicationStepSize"),
        can_get_and_set_state: flag(a, state_key),
        can_interpolate_inputs: version == FmiVersion::Fmi2 && flag(a, "canInterpolateInputs"),
        max_output_derivative_order: order,
        has_event_mode: flag(a, "hasEventMode"),
    })
}

/// The FMI 3 aliases of `variables` as variables of their own; none may have the name
/// of a declared variable.
fn aliases(variables: &[Variable]) -> Result<Vec<Variable>, String> {
    let aliases: Vec<Variable> = variables
        .iter()
        .flat_map(|v| {
            v.aliases.iter().map(move |a| Variable {
                name: a.name.clone(),
                description: a.description.clone().or_else(|| v.description.clone()),
                display_unit: a.display_unit.clone().or_else(|| v.display_unit.clone()),
                aliases: Vec::new(),
                alias_of: Some(v.name.clone()),
                ..v.clone()
            })
        })
        .collect();
    let names: std::collections::HashSet<&str> =
        variables.iter().map(|v| v.name.as_str()).collect();
    for a in &aliases {
        if names.contains(a.name.as_str()) {
            return Err(format!("alias {} has the name of a variable", a.name));
        }
    }
    Ok(aliases)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmi2_minimal() {
        let xml = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}">
  <CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1"/>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="1" causality="output"><Real start="1.5" unit="m"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="2" causality="parameter" variability="fixed"><Integer start="3"/></ScalarVariable>
    <ScalarVariable name="e" valueReference="3" causality="parameter" variability="fixed"><Enumeration declaredType="T" start="2"/></ScalarVariable>
    <ScalarVariable name="b" valueReference="4" causality="input"><Boolean start="true"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
        let md = parse(xml).unwrap();
        assert_eq!(md.fmi_version, FmiVersion::Fmi2);
        assert_eq!(md.guid, "{g}");
        assert!(md.co_simulation.can_interpolate_inputs);
        assert_eq!(md.co_simulation.max_output_derivative_order, 1);
        assert_eq!(md.default_experiment.stop_time, Some(2.0));
        assert_eq!(md.variables.len(), 4);
        let x = md.variable("x").unwrap();
        assert_eq!(x.var_type, VarType::Float64);
        assert_eq!(x.causality, Causality::Output);
        assert_eq!(x.variability, Variability::Continuous);
        assert_eq!(x.start.as_deref(), Some("1.5"));
        assert_eq!(x.unit.as_deref(), Some("m"));
        assert_eq!(md.variable("n").unwrap().var_type, VarType::Int32);
        assert_eq!(md.variable("e").unwrap().var_type, VarType::Enumeration);
        assert_eq!(md.variable("b").unwrap().variability, Variability::Discrete);
    }

    #[test]
    fn units_of_declared_types() {
        // As fmu-build writes them: the unit on the type definition, not the variable.
        let fmi2 = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}">
  <CoSimulation modelIdentifier="M"/>
  <TypeDefinitions>
    <SimpleType name="m, nominal 0.1"><Real unit="m" displayUnit="mm" nominal="0.1"/></SimpleType>
    <SimpleType name="T"><Enumeration><Item name="a" value="1"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="1" causality="output"><Real declaredType="m, nominal 0.1"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output"><Real declaredType="m, nominal 0.1" unit="km"/></ScalarVariable>
    <ScalarVariable name="e" valueReference="3" causality="parameter" variability="fixed"><Enumeration declaredType="T" start="1"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
        let fmi3 = r#"<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{t}">
  <CoSimulation modelIdentifier="M"/>
  <TypeDefinitions>
    <Float64Type name="m, nominal 0.1" unit="m" displayUnit="mm" nominal="0.1"/>
    <EnumerationType name="T"><Item name="a" value="1"/></EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="x" valueReference="1" causality="output" declaredType="m, nominal 0.1"/>
    <Float64 name="y" valueReference="2" causality="output" declaredType="m, nominal 0.1" unit="km"/>
    <Enumeration name="e" valueReference="3" causality="parameter" variability="fixed" declaredType="T" start="1"/>
  </ModelVariables>
</fmiModelDescription>"#;
        for xml in [fmi2, fmi3] {
            let md = parse(xml).unwrap();
            let x = md.variable("x").unwrap();
            assert_eq!(
                (x.unit.as_deref(), x.display_unit.as_deref()),
                (Some("m"), Some("mm"))
            );
            // the variable's own unit wins
            assert_eq!(md.variable("y").unwrap().unit.as_deref(), Some("km"));
            assert_eq!(md.variable("e").unwrap().unit, None);
        }
    }

    #[test]
    fn fmi3_minimal() {
        let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{t}">
  <CoSimulation modelIdentifier="M" canGetAndSetFMUState="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent"/>
    <Float32 name="f" valueReference="1" causality="output"/>
    <Int64 name="i" valueReference="2" causality="parameter" variability="fixed" start="-4"/>
    <String name="s" valueReference="3" causality="parameter" variability="fixed"><Start value="hi"/></String>
    <Float64 name="a" valueReference="4" causality="parameter" variability="fixed" start="1 2"><Dimension start="2"/></Float64>
  </ModelVariables>
</fmiModelDescription>"#;
        let md = parse(xml).unwrap();
        assert_eq!(md.fmi_version, FmiVersion::Fmi3);
        assert_eq!(md.guid, "{t}");
        assert!(md.co_simulation.can_get_and_set_state);
        assert_eq!(md.variables.len(), 5);
        assert_eq!(md.variable("s").unwrap().start.as_deref(), Some("hi"));
        assert_eq!(md.variable("i").unwrap().start.as_deref(), Some("-4"));
        assert!(md.variable("a").unwrap().is_array);
        assert!(!md.variable("f").unwrap().is_array);
    }

    #[test]
    fn fmi3_aliases_follow_the_declared_variables() {
        // As in the FMI 3 Reference FMU BouncingBall: h has the alias h_ft in feet.
        let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="BouncingBall" instantiationToken="{t}">
  <UnitDefinitions><Unit name="m"><DisplayUnit name="ft" factor="3.28084"/></Unit></UnitDefinitions>
  <CoSimulation modelIdentifier="BouncingBall"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="h" valueReference="1" causality="output" variability="continuous" initial="exact" declaredType="Position" start="1" description="Position of the ball">
      <Alias name="h_ft" description="Position of the ball in feet" displayUnit="ft"/>
    </Float64>
    <Float64 name="der(h)" valueReference="2" causality="local" variability="continuous" derivative="1"/>
    <Float64 name="v" valueReference="3" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="g" valueReference="5" causality="parameter" variability="fixed" start="-9.81"><Alias name="gravity"/></Float64>
  </ModelVariables>
  <ModelStructure><Output valueReference="1"/><Output valueReference="3"/></ModelStructure>
</fmiModelDescription>"#;
        let md = parse(xml).unwrap();
        let names: Vec<&str> = md.variables.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["time", "h", "der(h)", "v", "g", "h_ft", "gravity"]);
        let h = md.variable("h").unwrap();
        assert_eq!(h.aliases.len(), 1);
        assert_eq!(h.aliases[0].name, "h_ft");
        assert_eq!(h.aliases[0].display_unit.as_deref(), Some("ft"));
        assert_eq!(h.alias_of, None);
        let ft = md.variable("h_ft").unwrap();
        assert_eq!(ft.alias_of.as_deref(), Some("h"));
        assert_eq!(ft.value_reference, 1);
        assert_eq!(ft.causality, Causality::Output);
        assert_eq!(
            ft.description.as_deref(),
            Some("Position of the ball in feet")
        );
        assert_eq!(ft.display_unit.as_deref(), Some("ft"));
        // fmpy's default outputs of BouncingBall: h, v, h_ft (columns time,h,v,h_ft).
        let outs: Vec<&str> = md.outputs().map(|v| v.name.as_str()).collect();
        assert_eq!(outs, ["h", "v", "h_ft"]);
        let g = md.variable("gravity").unwrap();
        assert_eq!((g.value_reference, g.description.as_deref()), (5, None));
        assert!(parse(&xml.replace("gravity", "v"))
            .unwrap_err()
            .contains("alias v"));
    }

    #[test]
    fn errors() {
        assert!(parse("<notfmi/>").unwrap_err().contains("root element"));
        assert!(parse("<fmiModelDescription fmiVersion=\"2.0\" guid=\"x\"><ModelExchange modelIdentifier=\"M\"/></fmiModelDescription>")
            .unwrap_err()
            .contains("not a Co-Simulation FMU"));
        assert!(parse("<fmiModelDescription fmiVersion=\"1.0\"/>")
            .unwrap_err()
            .contains("unsupported fmiVersion"));
        assert!(parse("<fmiModelDescription fmiVersion=\"2.0\" <<").is_err());
    }
}
