//! First-order activation dynamics (Thelen 2003, after Winters 1995):
//! da/dt = (u - a) / tau(a, u), tau = tau_act (0.5 + 1.5 a) while u > a (activation),
//! tau = tau_deact / (0.5 + 1.5 a) otherwise (deactivation). u is the excitation.

use crate::ActivationDynamics;

/// `activationDynamics`, `activationTimeConstant`, `deactivationTimeConstant`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActivationParams {
    pub mode: ActivationDynamics,
    /// tau_act [s]
    pub tau_act: f64,
    /// tau_deact [s]
    pub tau_deact: f64,
}

impl Default for ActivationParams {
    /// OpenSim's Millard2012 defaults (10 ms / 40 ms), the table's start values.
    fn default() -> Self {
        Self {
            mode: ActivationDynamics::None,
            tau_act: 0.010,
            tau_deact: 0.040,
        }
    }
}

/// da/dt and its partial derivative d(da/dt)/da (u held). The activation used in the
/// time constant is clamped to [0, 1], so tau stays in [tau/2, 2 tau] for any a the
/// integrator tries; the switch at u = a is continuous (da/dt = 0 on both sides).
pub fn activation_rate(p: &ActivationParams, a: f64, u: f64) -> (f64, f64) {
    let ac = a.clamp(0.0, 1.0);
    let g = 0.5 + 1.5 * ac;
    // d g / d a (0 where the clamp is active)
    let dg = if (0.0..=1.0).contains(&a) { 1.5 } else { 0.0 };
    if u > a {
        // da/dt = (u - a) / (tau_act g)
        let tau = p.tau_act * g;
        let f = (u - a) / tau;
        let df = -1.0 / tau - f * dg / g;
        (f, df)
    } else {
        // da/dt = (u - a) g / tau_deact
        let f = (u - a) * g / p.tau_deact;
        let df = (-g + (u - a) * dg) / p.tau_deact;
        (f, df)
    }
}

/// d(da/dt)/du, the partial of [`activation_rate`] with respect to the excitation:
/// 1/(tau_act g) while u > a, g/tau_deact otherwise (g = 0.5 + 1.5 a, a clamped);
/// at u = a the two sides differ (the rate is continuous, its slope in u is not), the
/// deactivation side is returned as `activation_rate` takes it there.
pub fn activation_rate_du(p: &ActivationParams, a: f64, u: f64) -> f64 {
    let g = 0.5 + 1.5 * a.clamp(0.0, 1.0);
    if u > a {
        1.0 / (p.tau_act * g)
    } else {
        g / p.tau_deact
    }
}
