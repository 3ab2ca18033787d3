//! The ODEs of one communication step, with L(t) = l0 + l_dot (t - t0) and the
//! activation input or the excitation held. RHS and Jacobian come from the
//! precomputed [`Kernel`] (same laws as `muscle_velocity`, fewer transcendental calls;
//! docs/performance.md), the Jacobian from the same evaluation as the RHS.

use hill_physics::Kernel;
use stiff_ode::OdeSystem;

use crate::activation::{activation_rate, ActivationParams};

/// The musculotendon length within a step: L(t) = L0 + dL/dt (t - t0).
#[derive(Clone, Copy)]
pub(crate) struct LengthRamp {
    pub t0: f64,
    pub l0: f64,
    pub l_dot: f64,
}

impl LengthRamp {
    fn at(&self, t: f64) -> f64 {
        self.l0 + self.l_dot * (t - self.t0)
    }
}

/// The evolution law (3.38) along a [`LengthRamp`]: dLM/dt at (t, LM, a).
#[derive(Clone, Copy)]
pub(crate) struct Fibre {
    pub k: Kernel,
    pub l: LengthRamp,
}

impl Fibre {
    fn velocity(&self, t: f64, lm: f64, a: f64) -> f64 {
        self.k.velocity(lm, self.l.at(t), a)
    }

    /// (dLM/dt, its partial by LM, its partial by t through L(t)).
    fn velocity_and_partials(&self, t: f64, lm: f64, a: f64) -> (f64, f64, f64) {
        let (v, d_lm, d_l) = self.k.velocity_and_partials(lm, self.l.at(t), a);
        (v, d_lm, d_l * self.l.l_dot)
    }
}

/// dLM/dt = f(t, LM) by (3.38), the activation held.
pub(crate) struct ElasticOde {
    pub fibre: Fibre,
    pub a: f64,
}

impl ScalarLaw for ElasticOde {
    fn f(&self, t: f64, lm: f64) -> f64 {
        self.fibre.velocity(t, lm, self.a)
    }

    fn f_and_partials(&self, t: f64, lm: f64) -> (f64, f64, f64) {
        self.fibre.velocity_and_partials(t, lm, self.a)
    }

    fn switch(&self, _lm: f64, lm_dot: f64) -> f64 {
        self.fibre.k.kink_switch(lm_dot)
    }
}

/// da/dt alone (rigid tendon with activation dynamics), the excitation held.
pub(crate) struct ActivationOde {
    pub act: ActivationParams,
    pub u: f64,
}

impl ScalarLaw for ActivationOde {
    fn f(&self, _t: f64, a: f64) -> f64 {
        activation_rate(&self.act, a, self.u).0
    }

    fn f_and_partials(&self, _t: f64, a: f64) -> (f64, f64, f64) {
        let (f, df) = activation_rate(&self.act, a, self.u);
        (f, df, 0.0)
    }
}

/// A one-state law dy/dt = f(t, y) with analytic partials.
pub(crate) trait ScalarLaw {
    fn f(&self, t: f64, y: f64) -> f64;
    /// (f, df/dy, df/dt).
    fn f_and_partials(&self, t: f64, y: f64) -> (f64, f64, f64);
    /// As [`OdeSystem::switch`].
    fn switch(&self, _y: f64, _f: f64) -> f64 {
        1.0
    }
}

/// A [`ScalarLaw`] as a one-component system (the Jacobian analytic).
pub(crate) struct Scalar<L>(pub L);

impl<L: ScalarLaw> OdeSystem<1> for Scalar<L> {
    const JACOBIAN_RHS_EVALS: u64 = 0;

    fn rhs(&mut self, t: f64, y: &[f64; 1]) -> [f64; 1] {
        [self.0.f(t, y[0])]
    }

    fn jacobian(&mut self, t: f64, y: &[f64; 1]) -> ([[f64; 1]; 1], [f64; 1]) {
        let (_, j, ft) = self.rhs_and_jacobian(t, y);
        (j, ft)
    }

    fn rhs_and_jacobian(&mut self, t: f64, y: &[f64; 1]) -> ([f64; 1], [[f64; 1]; 1], [f64; 1]) {
        let (f, d_y, d_t) = self.0.f_and_partials(t, y[0]);
        ([f], [[d_y]], [d_t])
    }

    fn switch(&self, y: &[f64; 1], f: &[f64; 1]) -> f64 {
        self.0.switch(y[0], f[0])
    }
}

/// (LM / scale, a): the evolution law driven by the activation state, and da/dt.
/// LM is scaled by the tendon stretch at F0 so that one absolute tolerance suits both
/// components. The column of d(dLM/dt)/da is a forward difference (one more law
/// evaluation per Jacobian); the rest is analytic.
pub(crate) struct ElasticActivationOde {
    pub fibre: Fibre,
    pub act: ActivationParams,
    pub u: f64,
    pub scale: f64,
}

impl OdeSystem<2> for ElasticActivationOde {
    const JACOBIAN_RHS_EVALS: u64 = 1;

    fn rhs(&mut self, t: f64, y: &[f64; 2]) -> [f64; 2] {
        let lm = y[0] * self.scale;
        [
            self.fibre.velocity(t, lm, y[1]) / self.scale,
            activation_rate(&self.act, y[1], self.u).0,
        ]
    }

    fn jacobian(&mut self, t: f64, y: &[f64; 2]) -> ([[f64; 2]; 2], [f64; 2]) {
        let (_, j, ft) = self.rhs_and_jacobian(t, y);
        (j, ft)
    }

    fn switch(&self, _y: &[f64; 2], f: &[f64; 2]) -> f64 {
        self.fibre.k.kink_switch(f[0])
    }

    fn rhs_and_jacobian(&mut self, t: f64, y: &[f64; 2]) -> ([f64; 2], [[f64; 2]; 2], [f64; 2]) {
        let lm = y[0] * self.scale;
        let a = y[1];
        let (v, d_lm, d_t) = self.fibre.velocity_and_partials(t, lm, a);
        // the activation column by a forward difference inside [0, 1]
        let da = if a < 0.5 { 1e-7 } else { -1e-7 };
        let d_a = (self.fibre.velocity(t, lm, a + da) - v) / da;
        let (fa, dfa) = activation_rate(&self.act, a, self.u);
        (
            [v / self.scale, fa],
            [[d_lm, d_a / self.scale], [0.0, dfa]],
            [d_t / self.scale, 0.0],
        )
    }
}
