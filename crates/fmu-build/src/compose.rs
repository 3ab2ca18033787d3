//! A unit table: the variables of one repeated unit (a musculotendon unit), with local
//! value references and bind paths relative to the unit's Rust type. A model table
//! composes it (`[model] compose = { table, field, after }`: HillMuscle is one unit plus
//! its shared variables); a set repeats it per unit (fmu_export::repeated). The unit's
//! own binding (`fmu_export::UnitBinding`) is generated from it once.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::table::{
    Capabilities, Enumeration, Error, ModelSection, ModelTable, RawTable, Unit, Variable,
};

/// `[model] compose`: the unit table (relative to the model table's folder), the
/// model's field that holds the unit, the variable after which the unit's rows go
/// (first if absent).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Compose {
    pub table: String,
    pub field: String,
    pub after: Option<String>,
}

/// `[unit_model]` of a unit table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitModelSection {
    /// The unit's Rust type (the generated `UnitBinding` is implemented for it).
    pub rust_type: String,
    /// The unit's own FMU state after its bound variables: field paths relative to it.
    #[serde(default)]
    pub state: Vec<String>,
    /// Version of the unit's FMU-state layout (default 1).
    pub state_version: Option<u32>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawUnitTable {
    unit_model: UnitModelSection,
    #[serde(default)]
    unit: Vec<Unit>,
    #[serde(default)]
    enumeration: Vec<Enumeration>,
    #[serde(default)]
    variable: Vec<Variable>,
}

/// A parsed and validated unit table.
#[derive(Debug, Clone)]
pub struct UnitTable {
    pub unit_model: UnitModelSection,
    /// The rows as a model table (a synthetic `[model]` named after the unit type), so
    /// that a unit is validated, and its XML rows written, by the model table's rules.
    pub table: ModelTable,
}

impl UnitTable {
    /// Reads and validates a unit table file.
    pub fn load(path: &Path) -> Result<UnitTable, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        UnitTable::from_toml_str(&text, path)
    }

    /// Parses and validates unit table text (embedded copies, e.g. the Python package's
    /// set packager); `path` names the source in errors and is the table's directory.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<UnitTable, Error> {
        let raw: RawUnitTable = toml::from_str(text).map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let ty = raw.unit_model.rust_type.clone();
        let model = ModelSection {
            name: ty.clone(),
            model_identifier: ty.clone(),
            description: None,
            instantiation_token: format!("unit {ty}"),
            version: None,
            author: None,
            copyright: None,
            license: None,
            documentation_fragment: None,
            rust_type: Some(ty.clone()),
            state: raw.unit_model.state.clone(),
            state_version: raw.unit_model.state_version,
            compose: None,
        };
        let table = ModelTable {
            model,
            default_experiment: Default::default(),
            // what a unit may use; the composing model's table declares its own
            capabilities: Capabilities {
                can_handle_variable_communication_step_size: true,
                can_interpolate_inputs: true,
                max_output_derivative_order: 1,
                can_get_and_set_fmu_state: true,
                can_serialize_fmu_state: true,
                model_exchange: true,
                provides_directional_derivatives: true,
            },
            log_categories: Vec::new(),
            units: raw.unit,
            enumerations: raw.enumeration,
            variables: raw.variable,
            dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
            sources: vec![path.to_path_buf()],
            index: Default::default(),
        }
        .reindexed();
        let problems = table.check();
        if !problems.is_empty() {
            return Err(Error::Invalid {
                path: path.to_path_buf(),
                problems,
            });
        }
        Ok(UnitTable {
            unit_model: raw.unit_model,
            table,
        })
    }
}

fn prefixed(field: &str, path: &Option<String>) -> Option<String> {
    path.as_ref().map(|p| format!("{field}.{p}"))
}

/// Composes the unit table `c` into `raw` (its units and enumerations first, its rows
/// after `c.after` with bind paths under `c.field`, its state and state version);
/// returns the unit table's path.
pub(crate) fn compose(raw: &mut RawTable, c: &Compose, dir: &Path) -> Result<PathBuf, Error> {
    let path = dir.join(&c.table);
    let unit = UnitTable::load(&path)?;
    let t = unit.table;
    let invalid = |msg: String| Error::Invalid {
        path: path.clone(),
        problems: vec![msg],
    };
    let mut units = t.units;
    for u in raw.unit.drain(..) {
        if !units.iter().any(|x| x.name == u.name) {
            units.push(u);
        }
    }
    raw.unit = units;
    let mut enums = t.enumerations;
    for e in raw.enumeration.drain(..) {
        if enums.iter().any(|x| x.name == e.name) {
            return Err(invalid(format!("enumeration {:?} declared twice", e.name)));
        }
        enums.push(e);
    }
    raw.enumeration = enums;
    let rows = t.variables.into_iter().map(|mut v| {
        v.bind = prefixed(&c.field, &v.bind);
        v.derivative_bind = prefixed(&c.field, &v.derivative_bind);
        v
    });
    let at = match &c.after {
        None => 0,
        Some(a) => {
            1 + raw
                .variable
                .iter()
                .position(|v| &v.name == a)
                .ok_or_else(|| invalid(format!("compose.after: no variable {a:?}")))?
        }
    };
    let tail = raw.variable.split_off(at);
    raw.variable.extend(rows);
    raw.variable.extend(tail);
    let mut state: Vec<String> = t
        .model
        .state
        .iter()
        .map(|s| format!("{}.{s}", c.field))
        .collect();
    state.append(&mut raw.model.state);
    raw.model.state = state;
    raw.model.state_version = raw.model.state_version.or(t.model.state_version);
    Ok(path)
}

/// Value reference of unit 0's local value reference 0 in a repeated table (the same
/// as `fmu_export::repeated::BASE`; models/muscle-set tests that they agree).
pub const REPEAT_BASE: u32 = 1000;
/// Value references per unit (`fmu_export::repeated::STRIDE`).
pub const REPEAT_STRIDE: u32 = 1000;

/// The variable table of a model of `names.len()` units of `unit` (a muscle set, for
/// its modelDescription.xml): `base`'s own variables, then unit i's variable `v` as
/// `<name>.<v>` at `REPEAT_BASE + REPEAT_STRIDE i + v.vr`, its references (depends_on,
/// derivative, state_derivative) renamed alike, bind paths under `units[i]` (what the
/// model binds at run time; the table is not turned into Rust), the start values
/// `start(i, v)` where given. O(N): no search per variable.
pub fn repeat(
    base: &ModelTable,
    unit: &UnitTable,
    names: &[String],
    start: &dyn Fn(usize, &str) -> Option<f64>,
) -> ModelTable {
    let mut t = base.clone();
    for u in &unit.table.units {
        if !t.units.iter().any(|x| x.name == u.name) {
            t.units.push(u.clone());
        }
    }
    for e in &unit.table.enumerations {
        if !t.enumerations.iter().any(|x| x.name == e.name) {
            t.enumerations.push(e.clone());
        }
    }
    let rows = &unit.table.variables;
    t.variables.reserve(names.len() * rows.len());
    for (i, name) in names.iter().enumerate() {
        let offset = REPEAT_BASE + REPEAT_STRIDE * i as u32;
        let local = |n: &String| format!("{name}.{n}");
        for v in rows {
            let mut w = v.clone();
            w.name = local(&v.name);
            w.vr = v.vr + offset;
            w.bind = prefixed(&format!("units[{i}]"), &v.bind);
            w.derivative_bind = prefixed(&format!("units[{i}]"), &v.derivative_bind);
            w.derivative = v.derivative.as_ref().map(local);
            w.state_derivative = v.state_derivative.as_ref().map(local);
            w.depends_on = v.depends_on.as_ref().map(|d| d.iter().map(local).collect());
            if let Some(s) = start(i, &v.name) {
                w.start = Some(s);
            }
            t.variables.push(w);
        }
    }
    t.model.state.clear();
    t.model
        .rust_type
        .get_or_insert_with(|| unit.unit_model.rust_type.clone() + "s");
    t.reindexed()
}
