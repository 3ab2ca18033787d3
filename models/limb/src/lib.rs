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
    Causality, Experiment, Log, Model, ModelError, ModelInfo, StateError, StateReader, StateWriter,
    Status, Tolerance, VarType, VariableInfo,
};
use physics::LimbParams;
use stiff_ode::{integrate, OdeSystem, Options, SolverState, Stats};

/// The items generated from the variable table. The table's exact angles (pi/2,
/// +-pi) are written as full-precision literals, which clippy would flag.
#[allow(clippy::approx_constant)]
mod generated {
    include!(concat!(env!("OUT_DIR"), "/model_info.rs"));
}
pub use generated::*;

/// Where the elbow angle comes from (`motionMode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionMode {
    Dynamic = 1,
    Prescribed = 2,
}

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

/// The Limb instance data: plain data, so `Clone` is the FMU state snapshot.
#[derive(Debug, Clone)]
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
    solver: SolverState,
    last_stats: Stats,
    total_stats: Stats,
    /// Outside the joint range has been reported and not yet left.
    warned: bool,
}

/// The kinematic state in force now: `(theta, omega, alpha)`.
#[derive(Debug, Clone, Copy, PartialEq)]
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

    fn param_mut(&mut self, vr: u32) -> Option<&mut f64> {
        let p = &mut self.params;
        Some(match vr {
            vr::FOREARM_MASS => &mut p.forearm_mass,
            vr::FOREARM_COM_DISTANCE => &mut p.forearm_com,
            vr::FOREARM_INERTIA => &mut p.forearm_inertia,
            vr::HAND_LOAD_MASS => &mut p.load_mass,
            vr::HAND_LOAD_DISTANCE => &mut p.load_distance,
            vr::JOINT_DAMPING => &mut p.damping,
            vr::MOMENT_ARM => &mut p.moment_arm,
            vr::GRAVITY => &mut p.gravity,
            vr::SHOULDER_ANGLE => &mut p.shoulder_angle,
            vr::REFERENCE_ANGLE => &mut p.reference_angle,
            vr::LENGTH_AT_REFERENCE_ANGLE => &mut p.reference_length,
            vr::INITIAL_ANGLE => &mut p.initial_angle,
            vr::INITIAL_ANGULAR_VELOCITY => &mut p.initial_velocity,
            vr::MIN_ANGLE => &mut p.min_angle,
            vr::MAX_ANGLE => &mut p.max_angle,
            vr::LIMIT_STIFFNESS => &mut p.limit_stiffness,
            vr::LIMIT_DAMPING => &mut p.limit_damping,
            vr::FINAL_ANGLE => &mut p.final_angle,
            vr::MOTION_START_TIME => &mut p.motion_start,
            vr::MOTION_DURATION => &mut p.motion_duration,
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

    /// Warns once on leaving the joint range (dynamic mode).
    fn report_limits(&mut self, log: &Log) {
        let k = self.kinematics();
        let outside = self.mode == MotionMode::Dynamic
            && (k.theta < self.params.min_angle || k.theta > self.params.max_angle);
        if outside && !self.warned && log.enabled("logStatusWarning") {
            log.warning(&format!(
                "t = {}: elbowAngle = {} rad outside [minAngle, maxAngle] = [{}, {}]; the joint-limit torque acts",
                self.time, k.theta, self.params.min_angle, self.params.max_angle
            ));
        }
        self.warned = outside;
    }

    /// Work counters of the last doStep (for benchmarks and tests).
    pub fn last_stats(&self) -> Stats {
        self.last_stats
    }

    /// The parameters in force.
    pub fn params(&self) -> &LimbParams {
        &self.params
    }
}

impl Model for Limb {
    fn info() -> &'static ModelInfo {
        &MODEL_INFO
    }

    fn new() -> Self {
        let zero = LimbParams {
            forearm_mass: 0.0,
            forearm_com: 0.0,
            forearm_inertia: 0.0,
            load_mass: 0.0,
            load_distance: 0.0,
            damping: 0.0,
            moment_arm: 0.0,
            gravity: 0.0,
            shoulder_angle: 0.0,
            reference_angle: 0.0,
            reference_length: 0.0,
            initial_angle: 0.0,
            initial_velocity: 0.0,
            min_angle: 0.0,
            max_angle: 0.0,
            limit_stiffness: 0.0,
            limit_damping: 0.0,
            final_angle: 0.0,
            motion_start: 0.0,
            motion_duration: 0.0,
        };
        let mut m = Limb {
            params: zero,
            mode: MotionMode::Dynamic,
            tolerance: Tolerance::new(start::RELATIVE_TOLERANCE),
            ft: start::TENDON_FORCE,
            ft_dot: 0.0,
            time: 0.0,
            theta: 0.0,
            omega: 0.0,
            initialized: false,
            solver: SolverState::default(),
            last_stats: Stats::default(),
            total_stats: Stats::default(),
            warned: false,
        };
        // The table is the source of the parameter start values.
        for var in MODEL_INFO.variables {
            if let (Some(slot), Some(start)) = (m.param_mut(var.value_reference), var.start) {
                *slot = start;
            }
        }
        m
    }

    fn check_f64(&self, var: &VariableInfo, value: f64) -> Result<(), String> {
        // Magnitude limits (docs/robustness.md): beyond them products such as
        // m d^2 or F r / I overflow and the outputs would not be finite.
        const MAX: f64 = 1e6;
        const MIN_POSITIVE: f64 = 1e-6;
        match var.value_reference {
            vr::RELATIVE_TOLERANCE => Ok(()),
            _ if value.abs() > MAX => Err(format!("|value| must be <= {MAX:e}")),
            vr::FOREARM_MASS
            | vr::MOMENT_ARM
            | vr::MOTION_DURATION
            | vr::LENGTH_AT_REFERENCE_ANGLE
                if value < MIN_POSITIVE =>
            {
                Err(format!("must be >= {MIN_POSITIVE:e}"))
            }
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
        let k = self.kinematics();
        let p = self.params;
        match vr {
            vr::TIME => self.time,
            vr::TENDON_FORCE => self.ft,
            vr::TOTAL_LENGTH => p.length(k.theta),
            vr::TOTAL_LENGTH_RATE => p.length_rate(k.omega),
            vr::ELBOW_ANGLE => k.theta,
            vr::ELBOW_ANGULAR_VELOCITY => k.omega,
            vr::ELBOW_ANGULAR_ACCELERATION => k.alpha,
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
            vr::RELATIVE_TOLERANCE => self.tolerance.parameter(),
            _ => self.param_mut(vr).map(|x| *x).unwrap_or(f64::NAN),
        }
    }

    fn check_enum(&self, var: &VariableInfo, value: i64) -> Result<(), String> {
        match (var.value_reference, value) {
            (vr::MOTION_MODE, 1 | 2) => Ok(()),
            (vr::MOTION_MODE, _) => Err("must be 1 (dynamic) or 2 (prescribed)".into()),
            _ => Err("not an enumeration of this model".into()),
        }
    }

    fn set_enum(&mut self, vr: u32, value: i64) {
        if vr == vr::MOTION_MODE {
            self.mode = if value == 2 {
                MotionMode::Prescribed
            } else {
                MotionMode::Dynamic
            };
        }
    }

    fn get_enum(&mut self, vr: u32) -> i64 {
        match vr {
            vr::MOTION_MODE => self.mode as i64,
            _ => 0,
        }
    }

    fn setup_experiment(&mut self, experiment: &Experiment) {
        self.tolerance.set_master(experiment.tolerance);
        self.time = experiment.start_time;
    }

    fn exit_initialization(&mut self, log: &Log) -> Result<(), ModelError> {
        self.params
            .validate(self.mode == MotionMode::Prescribed)
            .map_err(|e| ModelError::error(format!("fmiExitInitializationMode: {e}")))?;
        self.theta = self.params.initial_angle;
        self.omega = self.params.initial_velocity;
        self.initialized = true;
        self.solver = SolverState::default();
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
            let mut solver = self.solver;
            let stats = integrate(&mut sys, &mut solver, &opts, t, t + h, &mut y).map_err(|e| {
                ModelError::discard(format!(
                    "fmiDoStep: integration of the elbow from t = {t} over h = {h} failed ({e}); instance unchanged, retry with a smaller step"
                ))
            })?;
            self.theta = y[0];
            self.omega = y[1];
            self.solver = solver;
            self.last_stats = stats;
            self.total_stats.add(&stats);
            if log.enabled("logSolver") {
                log.log(
                    Status::Ok,
                    "logSolver",
                    &format!(
                        "t = {t}, h = {h}: {} steps, {} rejected, {} RHS, {} Jacobians, next h = {:.3e}",
                        stats.steps, stats.rejected, stats.rhs_evals, stats.jac_evals, solver.h_next
                    ),
                );
            }
        }
        self.ft += self.ft_dot * h;
        self.time = t + h;
        self.report_limits(log);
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
        let k = self.kinematics();
        let r = self.params.moment_arm;
        match var.value_reference {
            vr::TOTAL_LENGTH => Ok(-r * k.omega),
            vr::TOTAL_LENGTH_RATE => Ok(-r * k.alpha),
            vr::ELBOW_ANGLE => Ok(k.omega),
            vr::ELBOW_ANGULAR_VELOCITY => Ok(k.alpha),
            _ => Err("not an output".into()),
        }
    }

    const STATE_VERSION: u32 = 1;

    fn save(&self, w: &mut StateWriter) {
        let mut me = self.clone();
        for v in Self::physical_params() {
            w.f64(me.param_mut(v.value_reference).map(|x| *x).unwrap_or(0.0));
        }
        w.u8(self.mode as u8);
        self.tolerance.save(w);
        w.f64(self.ft);
        w.f64(self.ft_dot);
        w.f64(self.time);
        w.f64(self.theta);
        w.f64(self.omega);
        w.bool(self.initialized);
        for x in self.solver.to_words() {
            w.f64(x);
        }
        for s in [&self.last_stats, &self.total_stats] {
            for x in s.to_words() {
                w.u64(x);
            }
        }
        w.bool(self.warned);
    }

    fn load(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        for v in Self::physical_params() {
            let x = r.finite_f64("parameter")?;
            // The same limits as a set call (declared range, then magnitude limits).
            let out_of_range = v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m);
            let refused = if out_of_range {
                Some("outside its declared range".to_string())
            } else {
                self.check_f64(v, x).err()
            };
            if let Some(reason) = refused {
                return Err(StateError::Invalid {
                    field: v.name,
                    reason: format!("{} = {x}: {reason}", v.name),
                });
            }
            if let Some(slot) = self.param_mut(v.value_reference) {
                *slot = x;
            }
        }
        self.mode = match r.u8("motionMode")? {
            1 => MotionMode::Dynamic,
            2 => MotionMode::Prescribed,
            b => {
                return Err(StateError::Invalid {
                    field: "motionMode",
                    reason: format!("value {b}"),
                })
            }
        };
        self.tolerance = Tolerance::load(r)?;
        self.ft = r.finite_f64("tendonForce")?;
        if let Some(var) = MODEL_INFO.variable(vr::TENDON_FORCE) {
            self.check_f64(var, self.ft)
                .map_err(|reason| StateError::Invalid {
                    field: "tendonForce",
                    reason,
                })?;
        }
        self.ft_dot = r.finite_f64("tendonForce derivative")?;
        self.time = r.finite_f64("time")?;
        self.theta = r.finite_f64("elbowAngle")?;
        self.omega = r.finite_f64("elbowAngularVelocity")?;
        self.initialized = r.bool("initialized")?;
        if self.initialized {
            self.params
                .validate(self.mode == MotionMode::Prescribed)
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
        self.warned = r.bool("warned")?;
        Ok(())
    }
}

fmu_export::export_fmu!(Limb);

#[cfg(test)]
mod tests;
