//! MuscleSet: many HillMuscle units in one FMU, one library for every set. The muscles
//! are data: the FMU's `resources/muscles.toml` (a TOML muscle table) is read and
//! validated at instantiation ([`Binding::prepare`]); its hash is the instantiation
//! token, so a table that was altered, or belongs to another set, is refused. Every
//! muscle is a [`muscle_unit::Unit`] with the unit's table (crates/muscle-unit/unit.toml)
//! at `vr = 1000 (i + 1) + local` ([`fmu_export::repeated`]), advanced exactly as the
//! HillMuscle FMU advances its one. One `relativeTolerance` for the set; a refused value
//! names its muscle in the variable (docs/muscle-set.md).
#![deny(unsafe_code)]
// The library file is renamed to <modelIdentifier>.so by the package tool.
#![allow(non_snake_case)]

use std::path::Path;
use std::sync::OnceLock;

use fmu_export::repeated::{self, Units};
use fmu_export::{
    Binding, Capabilities, Causality, DirectionalDerivatives, Interface, LoadCheck, Log, Model,
    ModelError, ModelExchange, ModelInfo, OutputDerivatives, StateError, StateReader, StateWriter,
    Status, Tolerance, UnitBinding, VariableInfo,
};
use lanes::LANES;
use muscle_set::fmu::{start_value, token, TABLE_FILE};
use muscle_unit::batch::Batch;
use muscle_unit::table::{vr as unit_vr, CONTINUOUS_STATES, VARIABLES};
use muscle_unit::{Known, StepError, StepFields, Unit, Unknown};

mod binding;

include!(concat!(env!("OUT_DIR"), "/model_info.rs"));

/// The set this loaded library serves: its table, names and start values, built once.
struct Layout {
    info: &'static ModelInfo,
    names: Vec<String>,
    /// Each muscle's unit at its start values (the table's parameters applied).
    starts: Vec<Unit>,
    token: String,
}

static LAYOUT: OnceLock<Layout> = OnceLock::new();

fn layout() -> Option<&'static Layout> {
    LAYOUT.get()
}

/// The muscle names (empty before instantiation).
pub fn muscle_names() -> &'static [String] {
    layout().map_or(&[], |l| &l.names)
}

/// The muscle table of `resources` (its path and text), checked against the
/// instantiation token `given`: its hash is the token.
pub(crate) fn read_table(
    resources: Option<&Path>,
    given: &str,
) -> Result<(std::path::PathBuf, String), String> {
    let dir = resources.ok_or(
        "no resource location given: a muscle set reads its muscles from resources/muscles.toml",
    )?;
    let path = dir.join(TABLE_FILE);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("{}: cannot read the muscle table: {e}", path.display()))?;
    let tok = token(&text);
    if tok != given {
        return Err(format!(
            "{}: the muscle table does not belong to this FMU (its hash gives the token {tok}, \
             the instantiation token is {given}): the resources were altered or are another \
             set's",
            path.display()
        ));
    }
    Ok((path, text))
}

/// Reads, checks and lays out the muscle table of `resources` for `token`.
fn load_layout(resources: Option<&Path>, given: &str) -> Result<Layout, String> {
    let (path, text) = read_table(resources, given)?;
    let tok = given.to_string();
    let set = muscle_set::table::parse(&text, &path.display().to_string(), "MuscleSet")
        .map_err(|e| e.to_string())?;
    let names: Vec<String> = set.muscles.iter().map(|m| m.name.clone()).collect();
    let start = |i: usize, row: &VariableInfo| start_value(&set.muscles[i], row.name);
    let units = Units {
        names: &names,
        rows: &VARIABLES,
        states: &CONTINUOUS_STATES,
        start: &start,
    };
    let info = repeated::build(&MODEL_INFO, &units, (&set.name, &set.name, &tok))?;
    let starts = (0..names.len())
        .map(|i| binding::unit_at_start(i, info))
        .collect();
    Ok(Layout {
        info,
        names,
        starts,
        token: tok,
    })
}

/// One `logSolver` line per set step (not one per muscle): the muscles' solver work
/// summed, and the muscle that needed the most steps.
#[derive(Default)]
struct StepSummary {
    integrated: usize,
    total: stiff_ode::Stats,
    most: Option<(u64, &'static str)>,
}

impl StepSummary {
    fn add(&mut self, s: &stiff_ode::Stats, name: &'static str) {
        self.integrated += 1;
        self.total.add(s);
        if self.most.is_none_or(|(n, _)| s.steps > n) {
            self.most = Some((s.steps, name));
        }
    }

    fn log(&self, log: &Log, (t, h): (f64, f64), n: usize, batch: &Batch) {
        let (Some((most, name)), true) = (self.most, log.enabled(category::LOG_SOLVER)) else {
            return;
        };
        let s = &self.total;
        let most = match most {
            0 | 1 => String::new(),
            _ => format!(" (most: {name}, {most})"),
        };
        log.log(
            Status::Ok,
            category::LOG_SOLVER,
            &format!(
                "t = {t}, h = {h}: {} of {n} muscles integrated: {} steps{most}, {} rejected, \
                 {} RHS, {} Jacobians; {} in chunks of {LANES} ({})",
                self.integrated,
                s.steps,
                s.rejected,
                s.rhs_evals,
                s.jac_evals,
                batch.laned,
                batch.isa.map_or("chunks off", |i| i.name()),
            ),
        );
    }
}

/// The set: its units (one per muscle) and the shared tolerance.
#[derive(Debug, Default)]
pub struct MuscleSet {
    units: Vec<Unit>,
    tolerance: Tolerance,
    /// the lane attempts' buffers (scratch, not part of the state)
    batch: Batch,
    /// what the units' step can change, from before the step (scratch)
    before_step: Vec<StepFields>,
}

impl Clone for MuscleSet {
    fn clone(&self) -> Self {
        Self {
            units: self.units.clone(),
            tolerance: self.tolerance,
            batch: Batch::new(self.batch.isa),
            before_step: Vec::new(),
        }
    }
    /// Reuses the units' buffer: the export layer's rollback copy allocates nothing.
    fn clone_from(&mut self, source: &Self) {
        self.units.clone_from(&source.units);
        self.tolerance = source.tolerance;
    }
}

impl MuscleSet {
    fn report_regions(&mut self, log: &Log, t: f64) {
        if !log.warnings_enabled() {
            return;
        }
        for (u, name) in self.units.iter_mut().zip(muscle_names()) {
            let r = u.regions();
            let inside = r.any_departure();
            if inside && !u.warned {
                log.warning(&format!(
                    "t = {t}: {name}: regularised region entered ({r:?}); see docs/regularisation.md"
                ));
            }
            u.warned = inside;
        }
    }

    /// The muscles (for benchmarks and tests).
    pub fn units(&self) -> &[Unit] {
        &self.units
    }

    /// The muscle and the unit variable of a value reference.
    fn unit_var(&self, vr: u32) -> Option<(usize, &'static VariableInfo)> {
        let (i, local) = Self::info().repeat?.unit_of(vr)?;
        Some((i, unit_row(local)?))
    }
}

/// The unit's variable of local value reference `local` (by the layout's index).
fn unit_row(local: u32) -> Option<&'static VariableInfo> {
    let r = MuscleSet::info().repeat?;
    let at = *r.local_index.get(local as usize)?;
    VARIABLES.get(at as usize)
}

impl Model for MuscleSet {
    fn check_f64(&self, var: &VariableInfo, value: f64) -> Result<(), String> {
        match self.unit_var(var.value_reference) {
            Some((_, rule)) => self.check_f64_at(var.value_reference, rule, value),
            None => Ok(()),
        }
    }

    fn after_set(&mut self, var: &VariableInfo) {
        if let Some((i, local)) = Self::local(var.value_reference) {
            self.units[i].after_set(local, var.causality);
        }
    }

    /// The muscle from the value reference, the rules from the unit's row (the check,
    /// the put and the after-set never read the muscle variable's own row).
    fn check_f64_at(&self, vr: u32, rule: &'static VariableInfo, value: f64) -> Result<(), String> {
        match Self::local(vr) {
            Some((i, _)) => self.units[i].check_set(rule, value),
            None => Ok(()),
        }
    }

    fn apply_f64(&mut self, vr: u32, rule: &'static VariableInfo, value: f64) {
        let Some((i, local)) = Self::local(vr) else {
            // the shared relativeTolerance (no after-set)
            self.bound_set_f64(vr, value);
            return;
        };
        let u = &mut self.units[i];
        u.bound_set_f64(local, value);
        u.after_set(local, rule.causality);
    }

    fn update_outputs(&mut self) {
        for u in &mut self.units {
            u.update_outputs();
        }
    }

    fn set_interface(&mut self, interface: Interface) {
        for u in &mut self.units {
            u.me = interface == Interface::ModelExchange;
        }
    }

    fn exit_initialization(&mut self, log: &Log) -> Result<(), ModelError> {
        for (u, name) in self.units.iter_mut().zip(muscle_names()) {
            u.initialize().map_err(|e| {
                ModelError::error(format!("fmiExitInitializationMode: {name}: {e}"))
            })?;
            if let Some(w) = u.option_warning() {
                log.warning(&format!("{name}: {w}"));
            }
        }
        self.report_regions(log, 0.0);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> Result<(), ModelError> {
        let estimating = self
            .units
            .iter()
            .filter(|u| u.starts_estimating_rate())
            .count();
        if estimating > 0 {
            // one line for the set, not one per muscle
            log.warning(&format!(
                "t = {t}: {estimating} of {} muscles: {}",
                self.units.len(),
                Unit::RATE_ESTIMATE_NOTE
            ));
        }
        let rtol = self.tolerance.value();
        let mut summary = StepSummary::default();
        // the elastic muscles LANES at a time, then each muscle in order with its result
        // (docs/batched.md)
        self.batch.attempt(&self.units, t, h, rtol);
        for (i, (u, name)) in self.units.iter_mut().zip(muscle_names()).enumerate() {
            let pre = self.batch.prestep(i);
            let integrated = u.step_with(pre, t, h, rtol).map_err(|e| match e {
                StepError::Length { .. } => ModelError::discard(format!(
                    "fmiDoStep: {name}: {e} at t = {}; instance unchanged, retry with a smaller step",
                    t + h
                )),
                StepError::Integration(e) => {
                    ModelError::step_failed(&format!("{name}.muscleLength"), t, h, e)
                }
                StepError::Geometry(why) => ModelError::discard(format!(
                    "fmiDoStep: {name}: at t = {}: {why}; instance unchanged",
                    t + h
                )),
            })?;
            if integrated {
                summary.add(&u.integration.last, name.as_str());
            }
            // the outputs now, from the lanes' evaluation where there is one
            u.update_outputs_after(pre);
        }
        summary.log(log, (t, h), self.units.len(), &self.batch);
        self.report_regions(log, t + h);
        Ok(())
    }

    fn step_updates_outputs(&self) -> bool {
        true
    }

    /// The units' step fields, not the whole set (the parameters do not change in a
    /// step): 248 of 696 bytes per muscle (docs/batched.md).
    fn save_before_step(&mut self) -> bool {
        self.before_step.clear();
        self.before_step
            .extend(self.units.iter().map(Unit::step_fields));
        true
    }

    fn restore_failed_step(&mut self) {
        for (u, s) in self.units.iter_mut().zip(&self.before_step) {
            u.restore_step_fields(s);
        }
    }

    fn validate_loaded(&mut self) -> Result<(), StateError> {
        for (u, name) in self.units.iter_mut().zip(muscle_names()) {
            u.revalidate().map_err(|e| StateError::Invalid {
                field: e.name,
                reason: format!("{name}.{} = {}: {}", e.name, e.value, e.reason),
            })?;
        }
        Ok(())
    }
}

impl OutputDerivatives for MuscleSet {
    fn get_output_derivative(&mut self, var: &VariableInfo, _order: i32) -> Result<f64, String> {
        let (i, v) = self
            .unit_var(var.value_reference)
            .ok_or("not an output of a muscle")?;
        let u = &self.units[i];
        if let Some(d) = u.bound_output_derivative(v.value_reference) {
            return Ok(d);
        }
        match v.value_reference {
            unit_vr::TENDON_FORCE => Ok(u.tendon_force_rate()),
            unit_vr::MUSCLE_ACTIVATION => Ok(u.activation_rate_now()),
            _ => Err("not an output".into()),
        }
    }
}

/// Model Exchange: muscle i's states (LM, a) are x[2 i], x[2 i + 1] (the table order).
impl ModelExchange for MuscleSet {
    fn get_continuous_states(&self, x: &mut [f64]) {
        for (u, x) in self.units.iter().zip(x.chunks_exact_mut(2)) {
            x.copy_from_slice(&u.continuous_states());
        }
    }
    fn check_continuous_states(&self, x: &[f64]) -> Result<(), (usize, String)> {
        for (i, (u, x)) in self.units.iter().zip(x.chunks_exact(2)).enumerate() {
            u.check_continuous_states(&[x[0], x[1]])
                .map_err(|(j, r)| (2 * i + j, r))?;
        }
        Ok(())
    }
    fn set_continuous_states(&mut self, x: &[f64]) {
        for (u, x) in self.units.iter_mut().zip(x.chunks_exact(2)) {
            u.set_continuous_states(&[x[0], x[1]]);
        }
    }
    fn get_nominals(&self, x: &mut [f64]) {
        for (u, x) in self.units.iter().zip(x.chunks_exact_mut(2)) {
            x.copy_from_slice(&u.nominals());
        }
    }
}

/// Each muscle depends on its own inputs and states only.
impl DirectionalDerivatives for MuscleSet {
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, String> {
        let (Some((i, u)), Some((j, k))) = (self.unit_var(unknown), self.unit_var(known)) else {
            return Err("not a variable of a muscle".into());
        };
        let (u, k) = (u.value_reference, k.value_reference);
        match (Unknown::from_unit_vr(u), Known::from_unit_vr(k)) {
            (Some(u), Some(k)) if i == j => Ok(self.units[i].partial(u, k)),
            (Some(_), Some(_)) => Ok(0.0),
            _ => Err("no partial derivative for this pair".into()),
        }
    }
}

fmu_export::export_fmu!(MuscleSet);
