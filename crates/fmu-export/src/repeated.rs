//! A model of N units of one unit table plus shared variables (a muscle set), its
//! variable table built at run time from the unit's rows and the units' names:
//! unit `i`'s variable of local value reference `local` is `<name>.<variable>` at
//! `vr = BASE + STRIDE i + local`, found by arithmetic ([`crate::variables::Repeat`]).
//! The table is built once per process and table (leaked: the export layer hands out
//! `&'static` rows), a few hundred bytes per unit.

use crate::variables::{ModelInfo, Repeat, VariableInfo};

/// Value reference of unit 0's local value reference 0.
pub const BASE: u32 = 1000;
/// Value references per unit (every local value reference is below it).
pub const STRIDE: u32 = 1000;

/// The value reference of unit `i`'s variable `local`.
pub const fn vr(i: usize, local: u32) -> u32 {
    BASE + STRIDE * i as u32 + local
}

/// What [`build`] needs besides the rows.
pub struct Units<'a> {
    /// Unit names (`<name>.<variable>`), in unit order.
    pub names: &'a [String],
    /// The unit's rows (local value references, unprefixed names).
    pub rows: &'static [VariableInfo],
    /// The unit's (state, derivative) local value references.
    pub states: &'static [(u32, u32)],
    /// Start value of unit `i`'s variable `row` (None: the row's own).
    pub start: &'a dyn Fn(usize, &VariableInfo) -> Option<f64>,
}

/// The run-time variable table: `template`'s settings (log categories, capabilities,
/// tolerance) and shared rows, then every unit's rows; the given name, identifier and
/// token. Err when a unit has a local value reference >= [`STRIDE`] or too many units.
pub fn build(
    template: &ModelInfo,
    units: &Units,
    (name, identifier, token): (&str, &str, &str),
) -> Result<&'static ModelInfo, String> {
    let n = units.names.len();
    if BASE as u64 + STRIDE as u64 * n as u64 > u64::from(u32::MAX) {
        return Err(format!("{n} units exceed the value-reference range"));
    }
    let mut local_index = vec![u32::MAX; STRIDE as usize];
    for (j, r) in units.rows.iter().enumerate() {
        let slot = local_index
            .get_mut(r.value_reference as usize)
            .ok_or_else(|| format!("unit variable {} has vr >= {STRIDE}", r.name))?;
        *slot = j as u32;
    }
    let leak = |s: String| -> &'static str { Box::leak(s.into_boxed_str()) };
    let mut vars: Vec<VariableInfo> = template.variables.to_vec();
    vars.reserve(n * units.rows.len());
    let mut states = Vec::with_capacity(n * units.states.len());
    for (i, unit) in units.names.iter().enumerate() {
        for r in units.rows {
            vars.push(VariableInfo {
                name: leak(format!("{unit}.{}", r.name)),
                value_reference: vr(i, r.value_reference),
                start: (units.start)(i, r).or(r.start),
                ..*r
            });
        }
        states.extend(units.states.iter().map(|&(s, d)| (vr(i, s), vr(i, d))));
    }
    let info = ModelInfo {
        model_name: leak(name.into()),
        model_identifier: leak(identifier.into()),
        instantiation_token: leak(token.into()),
        variables: Box::leak(vars.into_boxed_slice()),
        continuous_states: Box::leak(states.into_boxed_slice()),
        repeat: Some(Repeat {
            count: n as u32,
            per_unit: units.rows.len() as u32,
            shared: template.variables.len() as u32,
            local_index: Box::leak(local_index.into_boxed_slice()),
            unit_states: units.states,
            rows: units.rows,
        }),
        ..*template
    };
    Ok(Box::leak(Box::new(info)))
}
