//! The unit through Model Exchange: its continuous state vector (LM, a), their
//! nominals, and the analytic partial derivatives of its outputs and state derivatives
//! with respect to its inputs and states (directional derivatives, both interfaces).
//! docs/model-exchange.md gives the state-vector choice and the dependencies.

use hill_physics::{rigid_force_partials, tendon_stiffness, LENGTH_LIMIT};

use crate::activation::{activation_rate, activation_rate_du};
use crate::{ActivationDynamics, Tendon, Unit};

/// What is differentiated (an output or a state derivative).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unknown {
    TendonForce,
    MuscleLength,
    TendonLength,
    MuscleActivation,
    /// dLM/dt (`muscleVelocity`).
    MuscleVelocity,
    /// da/dt (`activationRate`).
    ActivationRate,
}

/// With respect to what (an input or, in Model Exchange, a state).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Known {
    TotalLength,
    TotalLengthRate,
    Activation,
    Excitation,
    /// The state LM (Model Exchange).
    MuscleLength,
    /// The state a (Model Exchange).
    ActivationState,
}

impl Unknown {
    /// The unknown of a value reference of HillMuscle's table
    /// (modelDescription/HillMuscle.toml; the muscle set repeats it per muscle).
    pub fn from_hill_vr(vr: u32) -> Option<Self> {
        Some(match vr {
            10 => Self::TendonForce,
            11 => Self::MuscleLength,
            12 => Self::TendonLength,
            13 => Self::MuscleActivation,
            20 => Self::MuscleVelocity,
            26 => Self::ActivationRate,
            _ => return None,
        })
    }
}

impl Known {
    /// The known of a value reference of HillMuscle's table (as [`Unknown::from_hill_vr`]).
    pub fn from_hill_vr(vr: u32) -> Option<Self> {
        Some(match vr {
            1 => Self::TotalLength,
            2 => Self::TotalLengthRate,
            3 => Self::Activation,
            4 => Self::Excitation,
            11 => Self::MuscleLength,
            25 => Self::ActivationState,
            _ => return None,
        })
    }
}

impl Unit {
    /// The continuous states (LM, a); before initialisation the values it would start
    /// from.
    pub fn continuous_states(&self) -> [f64; 2] {
        let a = if self.initialized { self.act } else { self.u };
        [self.current_lm(), a]
    }

    /// Why a state vector is refused (index, reason), if it is.
    pub fn check_continuous_states(&self, x: &[f64; 2]) -> Result<(), (usize, String)> {
        if !(x[0] > 0.0 && x[0] <= LENGTH_LIMIT) {
            return Err((
                0,
                format!("the muscle length must be in (0, {LENGTH_LIMIT:e}] m"),
            ));
        }
        Ok(())
    }

    pub fn set_continuous_states(&mut self, x: &[f64; 2]) {
        self.lm = x[0];
        self.act = x[1];
    }

    /// Nominal magnitudes: LM by the tendon stretch at F0 (LT0 - LTs, the length scale
    /// its error shows in the force, as the solver's own tolerance scaling), a by 1.
    pub fn nominals(&self) -> [f64; 2] {
        [self.lm_tolerance(1.0), 1.0]
    }

    /// d unknown / d known at the current point, analytic. In Co-Simulation the state is
    /// held (the states are no knowns there: the FMU layer refuses them).
    pub fn partial(&self, unknown: Unknown, known: Known) -> f64 {
        let p = &self.params;
        let a = self.current_activation();
        // d(activation in force)/d known
        let da = match (self.activation.mode, known) {
            (ActivationDynamics::None, Known::Activation)
            | (ActivationDynamics::FirstOrder, Known::ActivationState) => {
                f64::from(u8::from((0.0..=1.0).contains(&a)))
            }
            _ => 0.0,
        };
        let lm = self.current_lm();
        match unknown {
            Unknown::MuscleActivation => return da,
            Unknown::ActivationRate => {
                if self.activation.mode != ActivationDynamics::FirstOrder {
                    return 0.0;
                }
                return match known {
                    Known::ActivationState => activation_rate(&self.activation, self.act, self.u).1,
                    Known::Excitation => activation_rate_du(&self.activation, self.act, self.u),
                    _ => 0.0,
                };
            }
            _ => {}
        }
        match (self.tendon, self.me) {
            (Tendon::Elastic, _) => {
                // LT = L - LM, FT = fT(LT) (3.5), dLM/dt by (3.38)
                let dl = f64::from(u8::from(known == Known::TotalLength));
                let dlm = f64::from(u8::from(known == Known::MuscleLength));
                match unknown {
                    Unknown::MuscleLength => dlm,
                    Unknown::TendonLength => dl - dlm,
                    Unknown::TendonForce => tendon_stiffness(p, self.l - lm) * (dl - dlm),
                    Unknown::MuscleVelocity => {
                        let (_, d_lm, d_l) = self.kernel.velocity_and_partials(lm, self.l, a);
                        d_lm * dlm
                            + d_l * dl
                            + self.kernel.velocity_partial_activation(lm, self.l, a) * da
                    }
                    Unknown::MuscleActivation | Unknown::ActivationRate => 0.0,
                }
            }
            (Tendon::Rigid, true) => {
                // Model Exchange: LM the state, LT = L - LM, v = dL/dt
                let dlm = f64::from(u8::from(known == Known::MuscleLength));
                let dl = f64::from(u8::from(known == Known::TotalLength));
                let dv = f64::from(u8::from(known == Known::TotalLengthRate));
                match unknown {
                    Unknown::MuscleLength => dlm,
                    Unknown::TendonLength => dl - dlm,
                    Unknown::MuscleVelocity => dv,
                    Unknown::TendonForce => {
                        let (f_lm, f_v, f_a) = rigid_force_partials(p, lm, self.l_dot, a);
                        f_lm * dlm + f_v * dv + f_a * da
                    }
                    Unknown::MuscleActivation | Unknown::ActivationRate => 0.0,
                }
            }
            (Tendon::Rigid, false) => {
                // Co-Simulation: LM = L - LT (held tendon length), v = the rigid rate
                let dl = f64::from(u8::from(known == Known::TotalLength));
                let dv = match known {
                    Known::TotalLengthRate if self.rate_given => 1.0,
                    Known::TotalLength if !self.rate_given && self.h_last > 0.0 => {
                        1.0 / self.h_last
                    }
                    _ => 0.0,
                };
                let lm = self.l - self.rigid_tendon_length();
                match unknown {
                    Unknown::MuscleLength => dl,
                    Unknown::TendonLength => 0.0,
                    Unknown::MuscleVelocity => dv,
                    Unknown::TendonForce => {
                        let (f_lm, f_v, f_a) = rigid_force_partials(p, lm, self.rigid_rate(), a);
                        f_lm * dl + f_v * dv + f_a * da
                    }
                    Unknown::MuscleActivation | Unknown::ActivationRate => 0.0,
                }
            }
        }
    }
}
