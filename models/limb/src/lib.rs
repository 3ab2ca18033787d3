//! Limb: a 1-DOF elbow, the partner FMU of HillMuscle for the biceps-curl
//! experiments. This file is the thin model layer: it maps the FMU variables
//! (generated from `modelDescription/Limb.toml`) onto the pure mechanics of
//! [`physics`], integrates the dynamic mode with `stiff-ode`, and leaves every FMI
//! concern to `fmu-export`. Equations, conventions and parameter sources:
//! `docs/partners.md`.
//!
//! Input hold: during a step from t_k, `FT(t) = tendonForce + dFT (t - t_k)` with
//! `dFT` the FMI 2 input derivative (0 unless set); after the step `tendonForce`
//! reads back as the extrapolated value until the master sets it again.
#![deny(unsafe_code)]
// The library must be called Limb: FMI requires <modelIdentifier>.so.
#![allow(non_snake_case)]

pub mod physics;

use fmu_export::{
    Experiment, Integration, Log, Model, ModelError, OutputDerivatives, StateError, Tolerance,
    VariableInfo,
};
use physics::LimbParams;
use stiff_ode::{integrate, OdeSystem, Options, Stats};

/// The items generated from the variable table. The table's exact angles (pi/2,
/// +-pi) are written as full-precision literals, which clippy would flag.
#[allow(clippy::approx_constant)]
mod generated {
    use super::*;
    include!(concat!(env!("OUT_DIR"), "/model_info.rs"));
}
pub use generated::*;

/// The equation of motion over one communication step, y = [theta, omega].
struct ElbowOde<'a> {
    p: &'a LimbParams,
    t0: f64,
    ft0: f64,
    ft_dot: f64,
}

impl OdeSystem<2> for ElbowOde<'_> {
    fn rhs(&mut self, t: f64, y: &[f64; 2]) -> [f64; 2] {
        let ft = self.ft0 + self.ft_dot * (t - self.t0);
        [y[1], self.p.acceleration(y[0], y[1], ft)]
    }
}

/// The Limb instance data: plain data, so `Clone` is the FMU state snapshot. The
/// fields named by `bind` in the table are handled by the generated binding.
#[derive(Debug, Clone, Default)]
pub struct Limb {
    params: LimbParams,
    mode: MotionMode,
    tolerance: Tolerance,
    /// Input at the current communication point and its time derivative.
    ft: f64,
    ft_dot: f64,
    /// Current communication point.
    time: f64,
    /// Dynamic-mode state.
    theta: f64,
    omega: f64,
    initialized: bool,
    integration: Integration,
    /// Outside the joint range has been reported and not yet left.
    warned: bool,
    /// The kinematics the gets read (recomputed by the export layer after a change).
    k: Kinematics,
}

/// The kinematic state in force now: `(theta, omega, alpha)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Kinematics {
    pub theta: f64,
    pub omega: f64,
    pub alpha: f64,
}

impl Limb {
    fn rtol(&self) -> f64 {
        self.tolerance.value()
    }

    /// Angle, velocity and acceleration at the current communication point.
    pub fn kinematics(&self) -> Kinematics {
        match self.mode {
            MotionMode::Prescribed => {
                let (theta, omega, alpha) = self.params.prescribed(self.time);
                Kinematics {
                    theta,
                    omega,
                    alpha,
                }
            }
            MotionMode::Dynamic => {
                let (theta, omega) = if self.initialized {
                    (self.theta, self.omega)
                } else {
                    (self.params.initial_angle, self.params.initial_velocity)
                };
                Kinematics {
                    theta,
                    omega,
                    alpha: self.params.acceleration(theta, omega, self.ft),
                }
            }
        }
    }

    /// Warns once on leaving the joint range (dynamic mode).
    fn report_limits(&mut self, log: &Log) {
        let k = self.kinematics();
        let outside = self.mode == MotionMode::Dynamic
            && (k.theta < self.params.min_angle || k.theta > self.params.max_angle);
        if outside && !self.warned && log.warnings_enabled() {
            log.warning(&format!(
                "t = {}: elbowAngle = {} rad outside [minAngle, maxAngle] = [{}, {}]; the joint-limit torque acts",
                self.time, k.theta, self.params.min_angle, self.params.max_angle
            ));
        }
        self.warned = outside;
    }

    /// Work counters of the last doStep (for benchmarks and tests).
    pub fn last_stats(&self) -> Stats {
        self.integration.last
    }

    /// The parameters in force.
    pub fn params(&self) -> &LimbParams {
        &self.params
    }
}

impl Model for Limb {
    fn update_outputs(&mut self) {
        self.k = self.kinematics();
    }

    /// The outputs that are functions of the kinematics (the rest is bound).
    fn get_f64(&self, vr: u32) -> f64 {
        let k = self.k;
        let p = self.params;
        match vr {
            vr::TOTAL_LENGTH => p.length(k.theta),
            vr::TOTAL_LENGTH_RATE => p.length_rate(k.omega),
            vr::MUSCLE_TORQUE => p.moment_arm * self.ft,
            vr::GRAVITY_TORQUE => p.gravity_torque(k.theta),
            vr::LIMIT_TORQUE => match self.mode {
                MotionMode::Dynamic => p.limit_torque(k.theta, k.omega),
                MotionMode::Prescribed => 0.0,
            },
            vr::REQUIRED_TENDON_FORCE => match self.mode {
                // The prescribed motion ignores the joint limits.
                MotionMode::Prescribed => {
                    (p.inertia() * k.alpha - p.gravity_torque(k.theta) + p.damping * k.omega)
                        / p.moment_arm
                }
                MotionMode::Dynamic => p.required_tendon_force(k.theta, k.omega, k.alpha),
            },
            vr::MOMENT_OF_INERTIA => p.inertia(),
            _ => f64::NAN,
        }
    }

    fn setup_experiment(&mut self, experiment: &Experiment) {
        self.time = experiment.start_time;
    }

    fn exit_initialization(&mut self, log: &Log) -> Result<(), ModelError> {
        self.params
            .validate(self.mode == MotionMode::Prescribed)
            .map_err(|e| ModelError::error(format!("fmiExitInitializationMode: {e}")))?;
        self.theta = self.params.initial_angle;
        self.omega = self.params.initial_velocity;
        self.initialized = true;
        self.integration.solver = Default::default();
        self.report_limits(log);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> Result<(), ModelError> {
        if self.mode == MotionMode::Dynamic {
            let rtol = self.rtol();
            let opts = Options::new(rtol, rtol);
            let mut sys = ElbowOde {
                p: &self.params,
                t0: t,
                ft0: self.ft,
                ft_dot: self.ft_dot,
            };
            let mut y = [self.theta, self.omega];
            let mut solver = self.integration.solver;
            let stats = integrate(&mut sys, &mut solver, &opts, t, t + h, &mut y)
                .map_err(|e| ModelError::step_failed("the elbow", t, h, e))?;
            self.theta = y[0];
            self.omega = y[1];
            self.integration.record(solver, stats);
            log.log_step(&self.integration, category::LOG_SOLVER, t, h);
        }
        self.ft += self.ft_dot * h;
        self.time = t + h;
        self.report_limits(log);
        Ok(())
    }

    fn validate_loaded(&mut self) -> Result<(), StateError> {
        if self.initialized {
            self.params
                .validate(self.mode == MotionMode::Prescribed)
                .map_err(|reason| StateError::Invalid {
                    field: "parameters",
                    reason,
                })?;
        }
        Ok(())
    }
}

/// d/dt of the musculotendon length and rate (the angle's are bound in the table).
impl OutputDerivatives for Limb {
    fn get_output_derivative(&mut self, var: &VariableInfo, _order: i32) -> Result<f64, String> {
        let k = self.k;
        let r = self.params.moment_arm;
        match var.value_reference {
            vr::TOTAL_LENGTH => Ok(-r * k.omega),
            vr::TOTAL_LENGTH_RATE => Ok(-r * k.alpha),
            _ => Err("not an output".into()),
        }
    }
}

fmu_export::export_fmu!(Limb);

#[cfg(test)]
mod tests;
