//! HillMuscle: the Hill-type musculotendon FMU. This file is the model's hooks around
//! one [`muscle_unit::Unit`]: the variables, their starts, checks, get/set and the FMU
//! state are generated from `modelDescription/HillMuscle.toml` (`bind` names the field
//! each variable lives in); the unit (inputs, state, step, outputs) is `muscle-unit`,
//! the laws are `hill-physics`, the integrator is `stiff-ode`, every FMI concern is
//! `fmu-export`. Input hold: docs/model.md §3.
#![deny(unsafe_code)]
// The library must be called HillMuscle: FMI requires <modelIdentifier>.so.
#![allow(non_snake_case)]

use fmu_export::{
    check_loaded_f64, check_loaded_int, DirectionalDerivatives, Interface, Log, Model, ModelError,
    ModelExchange, OutputDerivatives, StateError, StateReader, Tolerance, VariableInfo,
};
use muscle_unit::{InitError, Known, StepError, Tendon, Unit, Unknown};
use stiff_ode::Stats;

include!(concat!(env!("OUT_DIR"), "/model_info.rs"));

/// The HillMuscle instance data: plain data, so `Clone` is the FMU state snapshot.
#[derive(Debug, Clone, Default)]
pub struct HillMuscle {
    unit: Unit,
    tolerance: Tolerance,
}

impl HillMuscle {
    /// Warns once on entering a regularised region (docs/regularisation.md).
    fn report_regions(&mut self, log: &Log, t: f64) {
        // The check costs one more evaluation of the laws per step (~1/9 of a step):
        // only pay it when somebody listens.
        if !log.warnings_enabled() {
            return;
        }
        let r = self.unit.regions();
        let inside = r.any_departure();
        if inside && !self.unit.warned {
            log.warning(&format!(
                "t = {t}: regularised region entered ({r:?}); see docs/regularisation.md"
            ));
        }
        self.unit.warned = inside;
    }

    /// Work counters of the last doStep (for benchmarks and tests).
    pub fn last_stats(&self) -> Stats {
        self.unit.integration.last
    }
}

impl Model for HillMuscle {
    fn check_f64(&self, var: &VariableInfo, value: f64) -> Result<(), String> {
        self.unit.check_set(var, value)
    }

    fn after_set(&mut self, var: &VariableInfo) {
        // HillMuscle's value references are the unit's local ones
        self.unit.after_set(var.value_reference, var.causality);
    }

    fn update_outputs(&mut self) {
        self.unit.update_outputs();
    }

    fn set_interface(&mut self, interface: Interface) {
        self.unit.me = interface == Interface::ModelExchange;
    }

    fn exit_initialization(&mut self, log: &Log) -> Result<(), ModelError> {
        self.unit
            .initialize()
            .map_err(|e: InitError| ModelError::error(format!("fmiExitInitializationMode: {e}")))?;
        if let Some(w) = self.unit.option_warning() {
            log.warning(w);
        }
        self.report_regions(log, 0.0);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> Result<(), ModelError> {
        if self.unit.starts_estimating_rate() {
            log.warning(&format!("t = {t}: {}", Unit::RATE_ESTIMATE_NOTE));
        }
        let integrated = self
            .unit
            .step(t, h, self.tolerance.value())
            .map_err(|e| match e {
                StepError::Length { .. } => ModelError::discard(format!(
                    "fmiDoStep: {e} at t = {}; instance unchanged, retry with a smaller step",
                    t + h
                )),
                StepError::Integration(e) => ModelError::step_failed("muscleLength", t, h, e),
                StepError::Geometry(why) => ModelError::discard(format!(
                    "fmiDoStep: at t = {}: {why}; instance unchanged",
                    t + h
                )),
            })?;
        if integrated {
            log.log_step(&self.unit.integration, category::LOG_SOLVER, t, h);
        }
        self.report_regions(log, t + h);
        Ok(())
    }

    /// FMU states of version 1 (before activation dynamics and the thesis options:
    /// 11 parameters, tendonModel, the tolerance, 3 inputs, then the unit's state) load
    /// with the new variables at their starts, which are the old behaviour.
    /// States of version 3 (before the force–velocity law and pennation) load with
    /// `forceVelocityLaw` = thesis and no pennation (their starts).
    fn load_older(&mut self, version: u32, r: &mut StateReader) -> Option<Result<(), StateError>> {
        match version {
            1 => Some(self.load_v1(r)),
            3 => Some(
                fmu_export::Binding::load_bound_at(self, 3, r)
                    .and_then(|()| fmu_export::Binding::load_fields(self, r)),
            ),
            _ => None,
        }
    }

    /// Each parameter was checked as a set call checks it; the set as a whole here.
    fn validate_loaded(&mut self) -> Result<(), StateError> {
        self.unit.revalidate().map_err(|e| StateError::Invalid {
            field: e.name,
            reason: format!("{} = {}: {}", e.name, e.value, e.reason),
        })
    }
}

impl HillMuscle {
    fn load_v1(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        const PARAMS: [u32; 11] = [
            vr::MAX_ISOMETRIC_FORCE,
            vr::OPTIMAL_MUSCLE_LENGTH,
            vr::TENDON_SLACK_LENGTH,
            vr::TENDON_STRAIN_AT_MAX_FORCE,
            vr::TENDON_SHAPE_FACTOR,
            vr::MAX_CONTRACTION_VELOCITY,
            vr::HILL_CURVATURE,
            vr::FORCE_LENGTH_CENTER,
            vr::FORCE_LENGTH_WIDTH,
            vr::PASSIVE_C1,
            vr::PASSIVE_C2,
        ];
        let mut p = [0.0; 11];
        for (x, vr) in p.iter_mut().zip(PARAMS) {
            *x = check_loaded_f64(self, vr, r.f64("parameter")?)?;
        }
        let q = &mut self.unit.params;
        [
            q.f0, q.lm_opt, q.lts, q.eps0, q.jt, q.vmax, q.k, q.mu, q.sigma, q.c1, q.c2,
        ] = p;
        let t = check_loaded_int::<Self>(vr::TENDON_MODEL, i64::from(r.u8("tendonModel")?))?;
        self.unit.tendon = Tendon::from_i64(t).unwrap_or_default();
        self.tolerance = r.get("relativeTolerance")?;
        self.unit.l = check_loaded_f64(self, vr::TOTAL_LENGTH, r.f64("totalLength")?)?;
        self.unit.l_dot = check_loaded_f64(self, vr::TOTAL_LENGTH_RATE, r.f64("totalLengthRate")?)?;
        self.unit.a_input = check_loaded_f64(self, vr::ACTIVATION, r.f64("activation")?)?;
        let u = &mut self.unit;
        u.rate_given = r.get("rate given")?;
        u.l_step_start = r.get("L at step start")?;
        u.h_last = r.get("last step size")?;
        u.lm = r.get("muscleLength")?;
        u.initialized = r.get("initialized")?;
        u.integration = r.get("solver")?;
        self.unit.warned = r.get("warned")?;
        self.unit.lt_rigid = self.unit.params.lts;
        Ok(())
    }
}

/// dFT/dt (muscleLength's and tendonLength's derivatives are bound in the table).
impl OutputDerivatives for HillMuscle {
    fn get_output_derivative(&mut self, var: &VariableInfo, _order: i32) -> Result<f64, String> {
        match var.value_reference {
            vr::TENDON_FORCE => Ok(self.unit.tendon_force_rate()),
            vr::MUSCLE_ACTIVATION => Ok(self.unit.activation_rate_now()),
            _ => Err("not an output".into()),
        }
    }
}

/// Model Exchange: the states (LM, a) of the unit (docs/model-exchange.md).
impl ModelExchange for HillMuscle {
    fn get_continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.unit.continuous_states());
    }
    fn check_continuous_states(&self, x: &[f64]) -> Result<(), (usize, String)> {
        self.unit.check_continuous_states(&[x[0], x[1]])
    }
    fn set_continuous_states(&mut self, x: &[f64]) {
        self.unit.set_continuous_states(&[x[0], x[1]]);
    }
    fn get_nominals(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.unit.nominals());
    }
}

impl DirectionalDerivatives for HillMuscle {
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, String> {
        match (Unknown::from_unit_vr(unknown), Known::from_unit_vr(known)) {
            (Some(u), Some(k)) => Ok(self.unit.partial(u, k)),
            _ => Err("no partial derivative for this pair".into()),
        }
    }
}

fmu_export::export_fmu!(HillMuscle);

#[cfg(test)]
mod tests;
