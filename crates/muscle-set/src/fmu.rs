//! The variable table of a muscle-set FMU: HillMuscle's table
//! (`modelDescription/HillMuscle.toml`) repeated per muscle, so the two interfaces
//! cannot drift apart. Muscle `i` (0-based) gets every HillMuscle variable as
//! `<muscle>.<name>` with value reference `HillMuscle's + 1000 (i + 1)`, bound to
//! `muscles[i]` of the set model, its parameters started at the muscle's values; `time`
//! and `relativeTolerance` exist once.

use toml::{Table, Value};

use crate::MuscleSet;

/// The single-muscle table the set repeats.
pub const HILL_MUSCLE_TABLE: &str = include_str!("../../../modelDescription/HillMuscle.toml");

/// Value references of muscle `i` are HillMuscle's plus `VR_STRIDE (i + 1)`.
pub const VR_STRIDE: u32 = 1000;

/// Names that exist once for the whole set.
const SHARED: [&str; 2] = ["time", "relativeTolerance"];

/// FNV-1a, for an instantiation token that changes with the table (a state of another
/// set, or of the same set with other muscles, is refused).
fn fnv(text: &str) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn rebind(path: &str, i: usize) -> String {
    match path.strip_prefix("unit.") {
        Some(rest) => format!("muscles[{i}].{rest}"),
        None => format!("{path}[{i}]"),
    }
}

/// The start value of a HillMuscle parameter for this muscle, if the set gives one
/// (an integer for the `forceVelocityLaw` Enumeration).
fn start_of(set: &MuscleSet, i: usize, name: &str) -> Option<Value> {
    let m = &set.muscles[i];
    let p = &m.params;
    Some(Value::from(match name {
        "maxIsometricForce" => p.f0,
        "optimalMuscleLength" => p.lm_opt,
        "tendonSlackLength" => p.lts,
        "tendonStrainAtMaxForce" => p.eps0,
        "tendonShapeFactor" => p.jt,
        "maxContractionVelocity" => p.vmax,
        "hillCurvature" => p.k,
        "forceLengthCenter" => p.mu,
        "forceLengthWidth" => p.sigma,
        "passiveC1" => p.c1,
        "passiveC2" => p.c2,
        "eccentricForceMax" => p.fecc,
        "eccentricShapeFactor" => p.se,
        "fiberDamping" => p.damping,
        "pennationAngleAtOptimal" => p.penn0,
        "forceVelocityLaw" => return Some(Value::from(p.law.value())),
        "activationTimeConstant" => m.activation_time_constant,
        "deactivationTimeConstant" => m.deactivation_time_constant,
        // the muscle at its slack total length, LMopt + LTs
        "totalLength" => p.lm_opt + p.lts,
        _ => return None,
    }))
}

/// The set's documentation fragment (well-formed HTML for documentation/index.html):
/// the per-muscle mapping report ([`crate::mapping::html_report`]).
pub fn documentation_fragment(set: &MuscleSet) -> String {
    crate::mapping::html_report(set)
}

/// The FMU variable table (TOML text) of `set` as model `id` (a C identifier).
pub fn fmu_table(set: &MuscleSet, id: &str) -> Result<String, String> {
    let base: Table = HILL_MUSCLE_TABLE
        .parse()
        .map_err(|e| format!("HillMuscle.toml: {e}"))?;
    let mut t = base.clone();
    let model = t
        .get_mut("model")
        .and_then(Value::as_table_mut)
        .ok_or("HillMuscle.toml has no [model]")?;
    model.insert("name".into(), Value::from(id));
    model.insert("model_identifier".into(), Value::from(id));
    model.insert("rust_type".into(), Value::from("MuscleSet"));
    model.insert(
        "description".into(),
        Value::from(format!(
            "{} HillMuscle musculotendon units of the muscle set '{}' in one FMU ({} muscles; each as HillMuscle, see its documentation)",
            set.muscles.len(),
            set.name,
            set.muscles.len()
        )),
    );
    model.remove("documentation_fragment");
    let unit_state: Vec<String> = model
        .get("state")
        .and_then(Value::as_array)
        .ok_or("HillMuscle.toml has no model.state")?
        .iter()
        .filter_map(|v| v.as_str().map(String::from))
        .collect();
    let mut state = Vec::new();
    for i in 0..set.muscles.len() {
        for s in &unit_state {
            state.push(Value::from(rebind(s, i)));
        }
    }
    model.insert("state".into(), Value::Array(state));

    let vars = base
        .get("variable")
        .and_then(Value::as_array)
        .ok_or("HillMuscle.toml has no [[variable]]")?;
    let mut out = Vec::new();
    for v in vars.iter().filter_map(Value::as_table) {
        let name = v.get("name").and_then(Value::as_str).unwrap_or_default();
        if SHARED.contains(&name) {
            out.push(Value::Table(v.clone()));
        }
    }
    for (i, m) in set.muscles.iter().enumerate() {
        let offset = VR_STRIDE * (i as u32 + 1);
        for v in vars.iter().filter_map(Value::as_table) {
            let name = v.get("name").and_then(Value::as_str).unwrap_or_default();
            if SHARED.contains(&name) {
                continue;
            }
            let mut w = v.clone();
            w.insert("name".into(), Value::from(format!("{}.{name}", m.name)));
            let vr = v.get("vr").and_then(Value::as_integer).unwrap_or(0);
            w.insert("vr".into(), Value::from(vr + i64::from(offset)));
            for key in ["bind", "derivative_bind"] {
                if let Some(b) = v.get(key).and_then(Value::as_str) {
                    w.insert(key.into(), Value::from(rebind(b, i)));
                }
            }
            for key in ["derivative", "state_derivative"] {
                if let Some(d) = v.get(key).and_then(Value::as_str) {
                    w.insert(key.into(), Value::from(format!("{}.{d}", m.name)));
                }
            }
            if let Some(deps) = v.get("depends_on").and_then(Value::as_array) {
                let deps = deps
                    .iter()
                    .filter_map(Value::as_str)
                    .map(|d| Value::from(format!("{}.{d}", m.name)))
                    .collect();
                w.insert("depends_on".into(), Value::Array(deps));
            }
            if let Some(s) = start_of(set, i, name) {
                w.insert("start".into(), s);
            }
            out.push(Value::Table(w));
        }
    }
    t.insert("variable".into(), Value::Array(out));
    let body = toml::to_string(&t).map_err(|e| e.to_string())?;
    let h = fnv(&body);
    let token = format!(
        "{{{:08x}-{:04x}-4{:03x}-8{:03x}-{:012x}}}",
        (h >> 32) as u32,
        (h >> 16) as u16,
        (h >> 4) as u16 & 0xfff,
        h as u16 & 0xfff,
        h & 0xffff_ffff_ffff
    );
    if let Some(model) = t.get_mut("model").and_then(Value::as_table_mut) {
        model.insert("instantiation_token".into(), Value::from(token));
    }
    let text = toml::to_string(&t).map_err(|e| e.to_string())?;
    Ok(format!(
        "# @generated from modelDescription/HillMuscle.toml and the muscles of '{}'. Do not edit.\n{text}",
        set.name
    ))
}
