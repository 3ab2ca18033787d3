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
    Causality, Experiment, Log, Model, ModelError, ModelInfo, StateError, StateReader, StateWriter,
    Status, Tolerance, VarType, VariableInfo,
};
use physics::{LoadParams, Motion, SupportMode};
use stiff_ode::{SolverState, Stats};

include!(concat!(env!("OUT_DIR"), "/model_info.rs"));

/// The HangingLoad instance data: plain data, so `Clone` is the FMU state snapshot.
#[derive(Debug, Clone)]
pub struct HangingLoad {
    params: LoadParams,
    tolerance: Tolerance,
    /// Input at the current communication point and its time derivative.
    ft: f64,
    ft_dot: f64,
    time: f64,
    motion: Motion,
    initialized: bool,
    solver: SolverState,
    last_stats: Stats,
    total_stats: Stats,
}

impl HangingLoad {
    fn rtol(&self) -> f64 {
        self.tolerance.value()
    }

    /// The motion state in force now (the initial state before initialisation).
    pub fn motion(&self) -> Motion {
        if self.initialized {
            self.motion
        } else {
            self.params.initial_motion()
        }
    }

    fn param_mut(&mut self, vr: u32) -> Option<&mut f64> {
        let p = &mut self.params;
        Some(match vr {
            vr::WEIGHT => &mut p.weight,
            vr::GRAVITY => &mut p.gravity,
            vr::DAMPING => &mut p.damping,
            vr::INITIAL_LENGTH => &mut p.initial_length,
            vr::INITIAL_VELOCITY => &mut p.initial_velocity,
            vr::SUPPORT_LENGTH => &mut p.support_length,
            _ => return None,
        })
    }

    /// The physical Float64 parameters, in table order (the layout of `save`).
    fn physical_params() -> impl Iterator<Item = &'static VariableInfo> {
        MODEL_INFO.variables.iter().filter(|v| {
            v.causality == Causality::Parameter
                && v.var_type == VarType::Float64
                && v.value_reference != vr::RELATIVE_TOLERANCE
        })
    }

    /// Work counters of the last doStep.
    pub fn last_stats(&self) -> Stats {
        self.last_stats
    }

    /// The parameters in force.
    pub fn params(&self) -> &LoadParams {
        &self.params
    }
}

impl Model for HangingLoad {
    fn info() -> &'static ModelInfo {
        &MODEL_INFO
    }

    fn new() -> Self {
        let mut m = HangingLoad {
            params: LoadParams {
                support: SupportMode::Rigid,
                weight: 0.0,
                gravity: 0.0,
                damping: 0.0,
                initial_length: 0.0,
                initial_velocity: 0.0,
                support_length: 0.0,
            },
            tolerance: Tolerance::new(start::RELATIVE_TOLERANCE),
            ft: start::TENDON_FORCE,
            ft_dot: 0.0,
            time: 0.0,
            motion: Motion {
                x: 0.0,
                v: 0.0,
                resting: false,
            },
            initialized: false,
            solver: SolverState::default(),
            last_stats: Stats::default(),
            total_stats: Stats::default(),
        };
        for var in MODEL_INFO.variables {
            if let (Some(slot), Some(start)) = (m.param_mut(var.value_reference), var.start) {
                *slot = start;
            }
        }
        m.params.support = SupportMode::from_i64(start::SUPPORT).unwrap_or(SupportMode::Rigid);
        m
    }

    fn check_f64(&self, var: &VariableInfo, value: f64) -> Result<(), String> {
        match var.value_reference {
            vr::WEIGHT | vr::GRAVITY if value <= 0.0 => Err("must be > 0".into()),
            _ => Ok(()),
        }
    }

    fn set_f64(&mut self, vr: u32, value: f64) {
        match vr {
            vr::TENDON_FORCE => self.ft = value,
            vr::RELATIVE_TOLERANCE => self.tolerance.set_parameter(value),
            _ => {
                if let Some(slot) = self.param_mut(vr) {
                    *slot = value;
                }
            }
        }
    }

    fn get_f64(&mut self, vr: u32) -> f64 {
        let s = self.motion();
        let p = self.params;
        match vr {
            vr::TIME => self.time,
            vr::TENDON_FORCE => self.ft,
            vr::TOTAL_LENGTH => s.x,
            vr::TOTAL_LENGTH_RATE => s.v,
            vr::ACCELERATION => p.acceleration(&s, self.ft),
            vr::SUPPORT_FORCE => p.support_force(&s, self.ft),
            vr::ON_SUPPORT => {
                if s.resting {
                    1.0
                } else {
                    0.0
                }
            }
            vr::MASS => p.mass(),
            vr::RELATIVE_TOLERANCE => self.tolerance.parameter(),
            _ => self.param_mut(vr).map(|x| *x).unwrap_or(f64::NAN),
        }
    }

    fn check_enum(&self, var: &VariableInfo, value: i64) -> Result<(), String> {
        match (var.value_reference, value) {
            (vr::SUPPORT, 1 | 2) => Ok(()),
            (vr::SUPPORT, _) => Err("must be 1 (none) or 2 (rigid)".into()),
            _ => Err("not an enumeration of this model".into()),
        }
    }

    fn set_enum(&mut self, vr: u32, value: i64) {
        if vr == vr::SUPPORT {
            if let Some(s) = SupportMode::from_i64(value) {
                self.params.support = s;
            }
        }
    }

    fn get_enum(&mut self, vr: u32) -> i64 {
        match vr {
            vr::SUPPORT => self.params.support as i64,
            _ => 0,
        }
    }

    fn setup_experiment(&mut self, experiment: &Experiment) {
        self.tolerance.set_master(experiment.tolerance);
        self.time = experiment.start_time;
    }

    fn exit_initialization(&mut self, _log: &Log) -> Result<(), ModelError> {
        self.params
            .validate()
            .map_err(|e| ModelError::error(format!("fmiExitInitializationMode: {e}")))?;
        self.motion = self.params.initial_motion();
        self.initialized = true;
        self.solver = SolverState::default();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> Result<(), ModelError> {
        let mut motion = self.motion;
        let mut solver = self.solver;
        let before = motion.resting;
        let out = self
            .params
            .advance(
                &mut motion,
                &mut solver,
                self.rtol(),
                t,
                h,
                self.ft,
                self.ft_dot,
            )
            .map_err(|e| {
                ModelError::discard(format!(
                    "fmiDoStep: integration of the load from t = {t} over h = {h} failed ({e}); instance unchanged, retry with a smaller step"
                ))
            })?;
        self.motion = motion;
        self.solver = solver;
        self.last_stats = out.stats;
        self.total_stats.add(&out.stats);
        if log.enabled("logEvents") {
            for (what, when) in [("lift-off", out.lift_off), ("landing", out.landing)] {
                if let Some(te) = when {
                    log.log(
                        Status::Ok,
                        "logEvents",
                        &format!("{what} from/on the support at t = {te}"),
                    );
                }
            }
            if before != motion.resting && out.lift_off.is_none() && out.landing.is_none() {
                log.log(Status::Ok, "logEvents", "support contact changed");
            }
        }
        if log.enabled("logSolver") {
            let s = out.stats;
            log.log(
                Status::Ok,
                "logSolver",
                &format!(
                    "t = {t}, h = {h}: {} steps, {} rejected, {} RHS, {} Jacobians",
                    s.steps, s.rejected, s.rhs_evals, s.jac_evals
                ),
            );
        }
        self.ft += self.ft_dot * h;
        self.time = t + h;
        Ok(())
    }

    fn set_input_derivative(
        &mut self,
        var: &VariableInfo,
        order: i32,
        value: f64,
    ) -> Result<(), String> {
        match (var.value_reference, order) {
            (vr::TENDON_FORCE, 1) => {
                self.ft_dot = value;
                Ok(())
            }
            (vr::TENDON_FORCE, _) => Err("only order 1 is supported (first-order hold)".into()),
            _ => Err("input derivatives are accepted for 'tendonForce' only".into()),
        }
    }

    fn get_output_derivative(&mut self, var: &VariableInfo, order: i32) -> Result<f64, String> {
        if order != 1 {
            return Err("only order 1 is provided (maxOutputDerivativeOrder = 1)".into());
        }
        let s = self.motion();
        match var.value_reference {
            vr::TOTAL_LENGTH => Ok(s.v),
            vr::TOTAL_LENGTH_RATE => Ok(self.params.acceleration(&s, self.ft)),
            _ => Err("not an output".into()),
        }
    }

    const STATE_VERSION: u32 = 1;

    fn save(&self, w: &mut StateWriter) {
        let mut me = self.clone();
        for v in Self::physical_params() {
            w.f64(me.param_mut(v.value_reference).map(|x| *x).unwrap_or(0.0));
        }
        w.u8(self.params.support as u8);
        self.tolerance.save(w);
        w.f64(self.ft);
        w.f64(self.ft_dot);
        w.f64(self.time);
        w.f64(self.motion.x);
        w.f64(self.motion.v);
        w.bool(self.motion.resting);
        w.bool(self.initialized);
        for x in self.solver.to_words() {
            w.f64(x);
        }
        for s in [&self.last_stats, &self.total_stats] {
            for x in s.to_words() {
                w.u64(x);
            }
        }
    }

    fn load(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        for v in Self::physical_params() {
            let x = r.finite_f64("parameter")?;
            if let Some(slot) = self.param_mut(v.value_reference) {
                *slot = x;
            }
        }
        let b = r.u8("support")?;
        self.params.support =
            SupportMode::from_i64(i64::from(b)).ok_or_else(|| StateError::Invalid {
                field: "support",
                reason: format!("value {b}"),
            })?;
        self.tolerance = Tolerance::load(r)?;
        self.ft = r.finite_f64("tendonForce")?;
        self.ft_dot = r.finite_f64("tendonForce derivative")?;
        self.time = r.finite_f64("time")?;
        self.motion.x = r.finite_f64("totalLength")?;
        self.motion.v = r.finite_f64("totalLengthRate")?;
        self.motion.resting = r.bool("onSupport")?;
        self.initialized = r.bool("initialized")?;
        if self.initialized {
            self.params
                .validate()
                .map_err(|reason| StateError::Invalid {
                    field: "parameters",
                    reason,
                })?;
        }
        let mut words = [0.0; SolverState::WORDS];
        for x in &mut words {
            *x = r.finite_f64("solver state")?;
        }
        self.solver = SolverState::from_words(words);
        for s in [&mut self.last_stats, &mut self.total_stats] {
            let mut words = [0u64; Stats::WORDS];
            for x in &mut words {
                *x = r.u64("solver stats")?;
            }
            *s = Stats::from_words(words);
        }
        Ok(())
    }
}

fmu_export::export_fmu!(HangingLoad);

#[cfg(test)]
mod tests;
