//! HillMuscle: the Hill-type musculotendon FMU. This file is the model's physics
//! hooks: the variables, their starts, checks, get/set and the parameter part of
//! the FMU state are generated from `modelDescription/HillMuscle.toml` (`bind`
//! names the field of [`HillMuscle`] each variable lives in); the laws are in
//! `hill-physics`, the integrator is `stiff-ode`, every FMI concern is `fmu-export`.
//!
//! Input hold (docs/model.md §3): during a step from t_k, `L(t) = totalLength +
//! totalLengthRate (t - t_k)` and `a` is constant; after the step `totalLength`
//! reads back as the extrapolated `L(t_k + h)` until the master sets it again.
#![deny(unsafe_code)]
// The library must be called HillMuscle: FMI requires <modelIdentifier>.so.
#![allow(non_snake_case)]

use fmu_export::{
    Causality, Integration, Log, Model, ModelError, OutputDerivatives, StateError, Tolerance,
    VariableInfo,
};
use hill_physics::{
    equilibrium_muscle_length, rigid_regions, rigid_state, tendon_stiffness, Kernel, MuscleState,
    Params, Regions, LENGTH_LIMIT,
};
use stiff_ode::{integrate, OdeSystem, Options, Stats};

include!(concat!(env!("OUT_DIR"), "/model_info.rs"));

/// The musculotendon ODE of one communication step: dLM/dt = f(t, LM) by (3.38),
/// with L(t) = l0 + l_dot (t - t0) and `a` held.
/// The RHS and Jacobian come from the precomputed [`Kernel`] of the parameters (same
/// laws as `muscle_velocity`/`muscle_velocity_partials`, fewer transcendental calls;
/// docs/performance.md), the Jacobian from the same evaluation as the RHS.
struct ElasticOde {
    k: Kernel,
    t0: f64,
    l0: f64,
    l_dot: f64,
    a: f64,
}

impl ElasticOde {
    fn l(&self, t: f64) -> f64 {
        self.l0 + self.l_dot * (t - self.t0)
    }
}

impl OdeSystem<1> for ElasticOde {
    // The Jacobian is analytic.
    const JACOBIAN_RHS_EVALS: u64 = 0;

    fn rhs(&mut self, t: f64, y: &[f64; 1]) -> [f64; 1] {
        [self.k.velocity(y[0], self.l(t), self.a)]
    }

    fn jacobian(&mut self, t: f64, y: &[f64; 1]) -> ([[f64; 1]; 1], [f64; 1]) {
        let (_, d_lm, d_l) = self.k.velocity_and_partials(y[0], self.l(t), self.a);
        ([[d_lm]], [d_l * self.l_dot])
    }

    fn rhs_and_jacobian(&mut self, t: f64, y: &[f64; 1]) -> ([f64; 1], [[f64; 1]; 1], [f64; 1]) {
        let (v, d_lm, d_l) = self.k.velocity_and_partials(y[0], self.l(t), self.a);
        ([v], [[d_lm]], [d_l * self.l_dot])
    }
}

/// The HillMuscle instance data: plain data, so `Clone` is the FMU state snapshot.
/// The fields named by `bind` in the table are set, read, started and saved by the
/// generated binding.
#[derive(Debug, Clone, Default)]
pub struct HillMuscle {
    params: Params,
    /// Precomputed constants of `params` (refreshed whenever a parameter is set or loaded).
    kernel: Kernel,
    tendon: TendonModel,
    tolerance: Tolerance,
    /// Inputs at the current communication point.
    l: f64,
    l_dot: f64,
    a: f64,
    /// Where dL/dt comes from (rigid mode needs it; docs/model.md §1 "Rigid-tendon
    /// mode"): `totalLengthRate` or an FMI 2 input derivative was set (true), or the
    /// master only ever set `totalLength` (false): then rigid mode takes the backward
    /// difference of `totalLength` between communication points and elastic mode
    /// holds L constant within a step (zero-order hold).
    rate_given: bool,
    /// L at the start of the last step and that step's length (for the backward
    /// difference when `rate_given` is false); h_last = 0 before the first step.
    l_step_start: f64,
    h_last: f64,
    /// Muscle length state (elastic mode).
    lm: f64,
    initialized: bool,
    integration: Integration,
    /// A regularised region has been reported and not yet left.
    warned: bool,
    /// Outputs and locals (recomputed by the export layer once after a change).
    out: MuscleState,
}

impl HillMuscle {
    fn rtol(&self) -> f64 {
        self.tolerance.value()
    }

    /// Absolute error allowed on LM per step. FT's sensitivity to LM is the tendon
    /// stiffness (~1e6 N/m at F0), so an error budget relative to LMopt would allow
    /// ~1e-3 F0 of force error at rtol 1e-6; the budget is instead relative to the
    /// tendon's stretch at F0, LT0 - LTs (docs/solver.md, "tolerance scaling").
    fn lm_tolerance(&self) -> f64 {
        self.rtol() * (self.params.lt0() - self.params.lts)
    }

    /// dL/dt used by the rigid-mode force law.
    fn rigid_rate(&self) -> f64 {
        if self.rate_given {
            self.l_dot
        } else if self.h_last > 0.0 {
            (self.l - self.l_step_start) / self.h_last
        } else {
            0.0
        }
    }

    /// The muscle length in force now: the state after initialisation, the static
    /// equilibrium of the current inputs before.
    fn current_lm(&self) -> f64 {
        if self.initialized {
            self.lm
        } else {
            equilibrium_muscle_length(&self.params, self.l, self.a)
        }
    }

    fn regions(&self) -> Regions {
        match self.tendon {
            TendonModel::Elastic => {
                self.kernel
                    .elastic_regions(&self.params, self.current_lm(), self.l, self.a)
            }
            TendonModel::Rigid => rigid_regions(&self.params, self.l, self.rigid_rate(), self.a),
        }
    }

    /// Warns once on entering a regularised region (docs/regularisation.md).
    fn report_regions(&mut self, log: &Log, t: f64) {
        // The check costs one more evaluation of the laws per step (~1/9 of a step):
        // only pay it when somebody listens.
        if !log.warnings_enabled() {
            return;
        }
        let r = self.regions();
        let inside = r.any_departure();
        if inside && !self.warned {
            log.warning(&format!(
                "t = {t}: regularised region entered ({r:?}); see docs/regularisation.md"
            ));
        }
        self.warned = inside;
    }

    /// Work counters of the last doStep (for benchmarks and tests).
    pub fn last_stats(&self) -> Stats {
        self.integration.last
    }
}

impl Model for HillMuscle {
    fn after_set(&mut self, var: &VariableInfo) {
        match var.value_reference {
            vr::TOTAL_LENGTH_RATE => self.rate_given = true,
            _ if var.causality == Causality::Parameter => self.kernel = Kernel::new(&self.params),
            _ => {}
        }
    }

    fn update_outputs(&mut self) {
        self.out = match self.tendon {
            TendonModel::Elastic => self.kernel.elastic_state(
                &self.params,
                self.current_lm(),
                self.l,
                self.l_dot,
                self.a,
            ),
            TendonModel::Rigid => rigid_state(&self.params, self.l, self.rigid_rate(), self.a),
        };
    }

    fn exit_initialization(&mut self, log: &Log) -> Result<(), ModelError> {
        self.params.validate().map_err(|e| {
            ModelError::error(format!(
                "fmiExitInitializationMode: parameter '{}' = {}: {}",
                e.name, e.value, e.reason
            ))
        })?;
        self.lm = equilibrium_muscle_length(&self.params, self.l, self.a);
        if !self.lm.is_finite() {
            return Err(ModelError::error(format!(
                "fmiExitInitializationMode: no finite static equilibrium for totalLength = {}, activation = {}",
                self.l, self.a
            )));
        }
        self.initialized = true;
        self.integration.solver = Default::default();
        self.l_step_start = self.l;
        self.h_last = 0.0;
        self.report_regions(log, 0.0);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> Result<(), ModelError> {
        let l_start = self.l;
        let l_dot = if self.rate_given { self.l_dot } else { 0.0 };
        let l_end = l_start + l_dot * h;
        if !l_end.is_finite() || l_end.abs() > LENGTH_LIMIT {
            return Err(ModelError::discard(format!(
                "fmiDoStep: totalLength would reach {l_end:e} m at t = {} (limit {LENGTH_LIMIT:e} m); instance unchanged, retry with a smaller step",
                t + h
            )));
        }
        if self.tendon == TendonModel::Elastic {
            let opts = Options::new(0.0, self.lm_tolerance());
            let mut sys = ElasticOde {
                k: self.kernel,
                t0: t,
                l0: l_start,
                l_dot,
                a: self.a,
            };
            let mut y = [self.lm];
            let mut solver = self.integration.solver;
            let stats = integrate(&mut sys, &mut solver, &opts, t, t + h, &mut y)
                .map_err(|e| ModelError::step_failed("muscleLength", t, h, e))?;
            self.lm = y[0];
            self.integration.record(solver, stats);
            self.integration.log_step(log, category::LOG_SOLVER, t, h);
        }
        self.l_step_start = l_start;
        self.h_last = h;
        self.l = l_end;
        self.report_regions(log, t + h);
        Ok(())
    }

    /// Each parameter was checked as a set call checks it; the set as a whole only for
    /// an initialised instance: before ExitInitializationMode a state may hold
    /// parameters that are valid one by one but not yet together.
    fn validate_loaded(&mut self) -> Result<(), StateError> {
        self.kernel = Kernel::new(&self.params);
        if self.initialized {
            self.params.validate().map_err(|e| StateError::Invalid {
                field: e.name,
                reason: format!("{} = {}: {}", e.name, e.value, e.reason),
            })?;
        }
        Ok(())
    }
}

/// dFT/dt (muscleLength's and tendonLength's derivatives are bound in the table).
impl OutputDerivatives for HillMuscle {
    fn get_output_derivative(&mut self, var: &VariableInfo, _order: i32) -> Result<f64, String> {
        let s = self.out;
        match var.value_reference {
            vr::TENDON_FORCE => Ok(match self.tendon {
                // dFT/dt = dFT/dLT * dLT/dt (4.6); zero while slack.
                TendonModel::Elastic => tendon_stiffness(&self.params, s.lt) * s.lt_dot,
                // Rigid: FT(L(t)) with the rate held, differentiated centrally in time.
                TendonModel::Rigid => {
                    let v = self.rigid_rate();
                    let dt = 1e-6;
                    let plus = rigid_state(&self.params, self.l + v * dt, v, self.a).ft;
                    let minus = rigid_state(&self.params, self.l - v * dt, v, self.a).ft;
                    (plus - minus) / (2.0 * dt)
                }
            }),
            _ => Err("not an output".into()),
        }
    }
}

fmu_export::export_fmu!(HillMuscle);

#[cfg(test)]
mod tests;
