//! HangingLoad: a weight hanging on the tendon, the partner FMU of HillMuscle for
//! the isotonic experiment. This file is the thin model layer over the mechanics
//! of [`physics`]: free flight is integrated with `stiff-ode`, the optional rigid
//! support is a unilateral constraint handled exactly (lift-off when the tendon
//! force exceeds the weight, inelastic landing located by bisection), and every
//! FMI concern is left to `fmu-export`. See `docs/partners.md`.
//!
//! Input hold: during a step from t_k, `FT(t) = tendonForce + dFT (t - t_k)` with
//! `dFT` the FMI 2 input derivative (0 unless set); after the step `tendonForce`
//! reads back as the extrapolated value until the master sets it again.
#![deny(unsafe_code)]
// The library must be called HangingLoad: FMI requires <modelIdentifier>.so.
#![allow(non_snake_case)]

pub mod physics;

use fmu_export::{
    Experiment, Integration, Log, Model, ModelError, OutputDerivatives, StateError, Status,
    Tolerance, VariableInfo,
};
use physics::{LoadParams, Motion};
use stiff_ode::Stats;

include!(concat!(env!("OUT_DIR"), "/model_info.rs"));

/// The HangingLoad instance data: plain data, so `Clone` is the FMU state snapshot.
/// The fields named by `bind` in the table are handled by the generated binding.
#[derive(Debug, Clone, Default)]
pub struct HangingLoad {
    params: LoadParams,
    tolerance: Tolerance,
    /// Input at the current communication point and its time derivative.
    ft: f64,
    ft_dot: f64,
    time: f64,
    motion: Motion,
    initialized: bool,
    integration: Integration,
    /// The motion the gets read (recomputed by the export layer after a change).
    out: Motion,
}

impl HangingLoad {
    /// The motion state in force now (the initial state before initialisation).
    pub fn motion(&self) -> Motion {
        if self.initialized {
            self.motion
        } else {
            self.params.initial_motion()
        }
    }

    /// Work counters of the last doStep.
    pub fn last_stats(&self) -> Stats {
        self.integration.last
    }

    /// The parameters in force.
    pub fn params(&self) -> &LoadParams {
        &self.params
    }
}

impl Model for HangingLoad {
    fn check_f64(&self, var: &VariableInfo, value: f64) -> Result<(), String> {
        match var.value_reference {
            vr::WEIGHT | vr::GRAVITY if value <= 0.0 => Err("must be > 0".into()),
            _ => Ok(()),
        }
    }

    fn update_outputs(&mut self) {
        self.out = self.motion();
    }

    /// The locals that are functions of the motion (the rest is bound).
    fn get_f64(&self, vr: u32) -> f64 {
        let s = self.out;
        let p = self.params;
        match vr {
            vr::ACCELERATION => p.acceleration(&s, self.ft),
            vr::SUPPORT_FORCE => p.support_force(&s, self.ft),
            vr::MASS => p.mass(),
            _ => f64::NAN,
        }
    }

    fn setup_experiment(&mut self, experiment: &Experiment) {
        self.time = experiment.start_time;
    }

    fn exit_initialization(&mut self, _log: &Log) -> Result<(), ModelError> {
        self.params
            .validate()
            .map_err(|e| ModelError::error(format!("fmiExitInitializationMode: {e}")))?;
        self.motion = self.params.initial_motion();
        self.initialized = true;
        self.integration.solver = Default::default();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> Result<(), ModelError> {
        let before = self.motion.resting;
        let mut solver = self.integration.solver;
        let out = self
            .params
            .advance(
                &mut self.motion,
                &mut solver,
                self.tolerance.value(),
                t,
                h,
                self.ft,
                self.ft_dot,
            )
            .map_err(|e| ModelError::step_failed("the load", t, h, e))?;
        self.integration.record(solver, out.stats);
        if log.enabled(category::LOG_EVENTS) {
            for (what, when) in [("lift-off", out.lift_off), ("landing", out.landing)] {
                if let Some(te) = when {
                    log.log(
                        Status::Ok,
                        category::LOG_EVENTS,
                        &format!("{what} from/on the support at t = {te}"),
                    );
                }
            }
            if before != self.motion.resting && out.lift_off.is_none() && out.landing.is_none() {
                log.log(Status::Ok, category::LOG_EVENTS, "support contact changed");
            }
        }
        log.log_step(&self.integration, category::LOG_SOLVER, t, h);
        self.ft += self.ft_dot * h;
        self.time = t + h;
        Ok(())
    }

    fn validate_loaded(&mut self) -> Result<(), StateError> {
        if self.initialized {
            self.params
                .validate()
                .map_err(|reason| StateError::Invalid {
                    field: "parameters",
                    reason,
                })?;
        }
        Ok(())
    }
}

/// d/dt of totalLengthRate (totalLength's is bound in the table).
impl OutputDerivatives for HangingLoad {
    fn get_output_derivative(&mut self, var: &VariableInfo, _order: i32) -> Result<f64, String> {
        let s = self.out;
        match var.value_reference {
            vr::TOTAL_LENGTH_RATE => Ok(self.params.acceleration(&s, self.ft)),
            _ => Err("not an output".into()),
        }
    }
}

fmu_export::export_fmu!(HangingLoad);

#[cfg(test)]
mod tests;
