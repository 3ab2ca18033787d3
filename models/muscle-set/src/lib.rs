//! MuscleSet: many HillMuscle units in one FMU. Every muscle is a
//! [`muscle_unit::Unit`] advanced exactly as the HillMuscle FMU advances its one, with
//! the interface of HillMuscle repeated per muscle (`<muscle>.totalLength`, ...;
//! generated from HillMuscle's table and the set's muscle file by build.rs). One
//! `relativeTolerance` for the set; a refused value names its muscle in the variable.
#![deny(unsafe_code)]
// The library file is renamed to <modelIdentifier>.so by the package tool.
#![allow(non_snake_case)]

use fmu_export::{
    Causality, DirectionalDerivatives, Interface, Log, Model, ModelError, ModelExchange,
    OutputDerivatives, StateError, Tolerance, VariableInfo,
};
use muscle_unit::{Known, StepError, Unit, Unknown};

include!(concat!(env!("OUT_DIR"), "/model_info.rs"));
include!(concat!(env!("OUT_DIR"), "/muscles.rs"));

/// HillMuscle's value reference of a variable of muscle `i` is `vr - 1000 (i + 1)`.
const VR_STRIDE: u32 = 1000;

/// The set: plain data, so `Clone` is the FMU state snapshot.
#[derive(Debug, Clone)]
pub struct MuscleSet {
    muscles: [Unit; MUSCLES],
    tolerance: Tolerance,
    /// A regularised region has been reported for muscle i and not yet left.
    warned: [bool; MUSCLES],
}

impl Default for MuscleSet {
    fn default() -> Self {
        Self {
            muscles: std::array::from_fn(|_| Unit::default()),
            tolerance: Tolerance::default(),
            warned: [false; MUSCLES],
        }
    }
}

/// The muscle of a value reference and HillMuscle's value reference of the variable.
fn muscle_of(vr: u32) -> Option<(usize, u32)> {
    let i = (vr / VR_STRIDE).checked_sub(1)? as usize;
    (i < MUSCLES).then_some((i, vr % VR_STRIDE))
}

impl MuscleSet {
    fn report_regions(&mut self, log: &Log, t: f64) {
        if !log.warnings_enabled() {
            return;
        }
        for (i, (u, warned)) in self.muscles.iter().zip(&mut self.warned).enumerate() {
            let r = u.regions();
            let inside = r.any_departure();
            if inside && !*warned {
                log.warning(&format!(
                    "t = {t}: {}: regularised region entered ({r:?}); see docs/regularisation.md",
                    MUSCLE_NAMES[i]
                ));
            }
            *warned = inside;
        }
    }

    /// The muscles (for benchmarks and tests).
    pub fn units(&self) -> &[Unit] {
        &self.muscles
    }
}

// HillMuscle's value references the hooks need.
const TOTAL_LENGTH: u32 = 1;
const TOTAL_LENGTH_RATE: u32 = 2;
const TENDON_FORCE: u32 = 10;
const MUSCLE_ACTIVATION: u32 = 13;

impl Model for MuscleSet {
    fn check_f64(&self, var: &VariableInfo, value: f64) -> Result<(), String> {
        let Some((i, _)) = muscle_of(var.value_reference) else {
            return Ok(());
        };
        let local = var.name.rsplit_once('.').map_or(var.name, |(_, n)| n);
        self.muscles[i].check_set(local, value)
    }

    fn after_set(&mut self, var: &VariableInfo) {
        let Some((i, local)) = muscle_of(var.value_reference) else {
            return;
        };
        match local {
            TOTAL_LENGTH_RATE => self.muscles[i].rate_given = true,
            TOTAL_LENGTH => self.muscles[i].carry_fiber(),
            _ if var.causality == Causality::Parameter => self.muscles[i].refresh(),
            _ => {}
        }
    }

    fn update_outputs(&mut self) {
        for u in &mut self.muscles {
            u.update_outputs();
        }
    }

    fn set_interface(&mut self, interface: Interface) {
        for u in &mut self.muscles {
            u.me = interface == Interface::ModelExchange;
        }
    }

    fn exit_initialization(&mut self, log: &Log) -> Result<(), ModelError> {
        for (u, name) in self.muscles.iter_mut().zip(MUSCLE_NAMES) {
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
        let rtol = self.tolerance.value();
        for (u, name) in self.muscles.iter_mut().zip(MUSCLE_NAMES) {
            let integrated = u.step(t, h, rtol).map_err(|e| match e {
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
                u.integration.log_step(log, category::LOG_SOLVER, t, h);
            }
        }
        self.report_regions(log, t + h);
        Ok(())
    }

    fn validate_loaded(&mut self) -> Result<(), StateError> {
        for (u, name) in self.muscles.iter_mut().zip(MUSCLE_NAMES) {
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
        let (i, local) = muscle_of(var.value_reference).ok_or("not an output of a muscle")?;
        let u = &self.muscles[i];
        match local {
            TENDON_FORCE => Ok(u.tendon_force_rate()),
            MUSCLE_ACTIVATION => Ok(u.activation_rate_now()),
            _ => Err("not an output".into()),
        }
    }
}

/// Model Exchange: muscle i's states (LM, a) are x[2 i], x[2 i + 1] (the table order).
impl ModelExchange for MuscleSet {
    fn get_continuous_states(&self, x: &mut [f64]) {
        for (u, x) in self.muscles.iter().zip(x.chunks_exact_mut(2)) {
            x.copy_from_slice(&u.continuous_states());
        }
    }
    fn check_continuous_states(&self, x: &[f64]) -> Result<(), (usize, String)> {
        for (i, (u, x)) in self.muscles.iter().zip(x.chunks_exact(2)).enumerate() {
            u.check_continuous_states(&[x[0], x[1]])
                .map_err(|(j, r)| (2 * i + j, r))?;
        }
        Ok(())
    }
    fn set_continuous_states(&mut self, x: &[f64]) {
        for (u, x) in self.muscles.iter_mut().zip(x.chunks_exact(2)) {
            u.set_continuous_states(&[x[0], x[1]]);
        }
    }
    fn get_nominals(&self, x: &mut [f64]) {
        for (u, x) in self.muscles.iter().zip(x.chunks_exact_mut(2)) {
            x.copy_from_slice(&u.nominals());
        }
    }
}

/// Each muscle depends on its own inputs and states only.
impl DirectionalDerivatives for MuscleSet {
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, String> {
        let (Some((i, u)), Some((j, k))) = (muscle_of(unknown), muscle_of(known)) else {
            return Err("not a variable of a muscle".into());
        };
        match (Unknown::from_hill_vr(u), Known::from_hill_vr(k)) {
            (Some(u), Some(k)) if i == j => Ok(self.muscles[i].partial(u, k)),
            (Some(_), Some(_)) => Ok(0.0),
            _ => Err("no partial derivative for this pair".into()),
        }
    }
}

fmu_export::export_fmu!(MuscleSet);
