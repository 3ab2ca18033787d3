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
    /// alpha (`pennationAngle`).
    PennationAngle,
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
    /// The unknown of a local value reference of the unit's table (unit.toml; HillMuscle
    /// has the same, a muscle set repeats them per muscle).
    pub fn from_unit_vr(local: u32) -> Option<Self> {
        use crate::table::vr;
        Some(match local {
            vr::TENDON_FORCE => Self::TendonForce,
            vr::MUSCLE_LENGTH => Self::MuscleLength,
            vr::TENDON_LENGTH => Self::TendonLength,
            vr::MUSCLE_ACTIVATION => Self::MuscleActivation,
            vr::MUSCLE_VELOCITY => Self::MuscleVelocity,
            vr::PENNATION_ANGLE => Self::PennationAngle,
            vr::ACTIVATION_RATE => Self::ActivationRate,
            _ => return None,
        })
    }
}

impl Known {
    /// The known of a local value reference of the unit's table (as
    /// [`Unknown::from_unit_vr`]).
    pub fn from_unit_vr(local: u32) -> Option<Self> {
        use crate::table::vr;
        Some(match local {
            vr::TOTAL_LENGTH => Self::TotalLength,
            vr::TOTAL_LENGTH_RATE => Self::TotalLengthRate,
            vr::ACTIVATION => Self::Activation,
            vr::EXCITATION => Self::Excitation,
            vr::MUSCLE_LENGTH => Self::MuscleLength,
            vr::ACTIVATION_STATE => Self::ActivationState,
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
        let one = |k: Known| f64::from(u8::from(known == k));
        let dl = one(Known::TotalLength);
        let geo = *self.kernel.geometry();
        // LM and its derivative by the known; LT = L - LM cos(alpha) unless the tendon
        // is held
        let (lm, dlm, dlt, held) = match (self.tendon, self.me) {
            // Co-Simulation, rigid: LM cos(alpha) = L - LT with the tendon length held
            (Tendon::Rigid, false) => {
                let (lm, held) = geo.fiber_of_projection(self.l - self.rigid_tendon_length());
                let dlm = if held { 0.0 } else { dl / geo.at(lm).dproj };
                (lm, dlm, if held { dl } else { 0.0 }, held)
            }
            // the state (elastic; rigid in Model Exchange)
            _ => {
                let dlm = one(Known::MuscleLength);
                let lm = self.current_lm();
                (lm, dlm, dl - geo.at(lm).dproj * dlm, false)
            }
        };
        let g = geo.at(lm);
        match (unknown, self.tendon) {
            (Unknown::MuscleLength, _) => dlm,
            (Unknown::TendonLength, _) => dlt,
            (Unknown::PennationAngle, _) => {
                // alpha = asin(h/LM): d alpha/d LM = -h / (LM sqrt(LM^2 - h^2)), 0 when frozen
                if geo.h == 0.0 || lm < geo.lm_min {
                    0.0
                } else {
                    -geo.h / (lm * g.proj) * dlm
                }
            }
            // FT = fT(LT) (3.5), dLM/dt by (3.38) or law 2
            (Unknown::TendonForce, Tendon::Elastic) => tendon_stiffness(p, self.l - g.proj) * dlt,
            (Unknown::MuscleVelocity, Tendon::Elastic) => {
                let (_, d_lm, d_l) = self.kernel.velocity_and_partials(lm, self.l, a);
                d_lm * dlm + d_l * dl + self.kernel.velocity_partial_activation(lm, self.l, a) * da
            }
            // rigid: the fibre moves at cos(alpha) dL/dt (Model Exchange: the rate input;
            // Co-Simulation: the rigid rate, a backward difference of L when no rate was given)
            (Unknown::MuscleVelocity | Unknown::TendonForce, Tendon::Rigid) => {
                let (rate, drate) = if self.me {
                    (self.l_dot, one(Known::TotalLengthRate))
                } else if self.rate_given {
                    (self.input_rate(), one(Known::TotalLengthRate))
                } else if self.h_last != 0.0 {
                    (self.input_rate(), dl / self.h_last.abs())
                } else {
                    (self.input_rate(), 0.0)
                };
                let (v, dv) = if held {
                    (0.0, 0.0)
                } else if geo.h == 0.0 {
                    (rate, drate)
                } else {
                    // d cos/d LM = -(d inv_cos/d LM) cos^2
                    let dcos = -g.dinv_cos * g.cos * g.cos;
                    (g.cos * rate, g.cos * drate + dcos * dlm * rate)
                };
                if unknown == Unknown::MuscleVelocity {
                    return dv;
                }
                if held {
                    return 0.0;
                }
                let (f_lm, f_v, f_a) = rigid_force_partials(p, lm, v, a);
                f_lm * dlm + f_v * dv + f_a * da
            }
            (Unknown::MuscleActivation | Unknown::ActivationRate, _) => 0.0,
        }
    }
}
