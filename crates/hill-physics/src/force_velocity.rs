//! Law 2 of the force–velocity relation, `forceVelocityLaw = eccentricSaturating`
//! (docs/force-velocity.md; Thelen 2003 Eqs. 6-7 in the thesis' algebraic form).
//!
//! With `tau0 = F0 fL a` (3.35), `s`-free constants `beta = k vmax` (3.40),
//! `beta_e = beta (Fecc - 1) / (Se (1 + k))` and the Hill constant scaled by activation,
//! `alpha = k tau0`, the contractile element carries `f_ce = tau0 g(v)`:
//!
//! ```text
//! v <= 0:  g(v) = (beta + k v) / (beta - v)               (FV-1; (3.38) with alpha = k tau0)
//! v >  0:  g(v) = (beta_e + Fecc v) / (beta_e + v)         (FV-2; saturates at Fecc)
//! ```
//!
//! and a parallel damper `c v`, `c = max(d, DAMPING_FLOOR) F0/vmax`, so the fibre force
//! net of the passive element is `tau = tau0 g(v) + c v` (FV-3). `g` is increasing, so
//! (FV-3) has exactly one root `v(tau, tau0)` for c > 0: the elastic mode's evolution law,
//! a quadratic in each branch solved in the cancellation-free form. No pole is left:
//! g is bounded on v <= 0 by its value at v = 0 and on v > 0 by Fecc.
//!
//! Clutch and dissipation (3.24): the clutch (3.26) in shortening, `FM = kappa (v + vmax)`
//! for `v >= -vmax` (0 below), and slipping at `FM = tau0` in lengthening; the damper
//! `FD = tau - FM`. Then `FM (v + vmax) >= 0` and `FD v >= 0` for every v (tested on a grid).

use lanes::{pick, Real};

use crate::Params;

/// The parallel damper's floor \[F0/vmax\]: with `fiberDamping` = 0 and a = 0 the fibre
/// would carry no force at any finite speed; the floor keeps the law well posed.
pub const DAMPING_FLOOR: f64 = 1e-3;

/// g(v), dg/dv of (FV-1), (FV-2) for the constants of `p`.
#[inline]
pub fn fv_shape(p: &Params, v: f64) -> (f64, f64) {
    fv_shape_k(p.k, p.beta(), p.beta_ecc(), p.fecc, v)
}

/// [`fv_shape`] with the constants at hand (k, beta, beta_e, Fecc).
#[inline(always)]
pub fn fv_shape_k<R: Real>(k: R, b: R, be: R, fecc: R, v: R) -> (R, R) {
    let one = R::splat(1.0);
    pick!(
        v.le(R::splat(0.0)),
        {
            let q = b - v;
            ((b + k * v) / q, b * (one + k) / (q * q))
        },
        {
            let q = be + v;
            ((be + fecc * v) / q, be * (fecc - one) / (q * q))
        },
    )
}

/// The law-2 constants of one parameter set (see module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Law2<R = f64> {
    pub k: R,
    pub beta: R,
    pub beta_e: R,
    pub fecc: R,
    /// c = max(d, DAMPING_FLOOR) F0/vmax \[N s/m\]
    pub c: R,
}

impl Law2 {
    pub fn new(p: &Params) -> Self {
        Law2 {
            k: p.k,
            beta: p.beta(),
            beta_e: p.beta_ecc(),
            fecc: p.fecc,
            c: p.damper(),
        }
    }
}

impl<R: Real> Law2<R> {
    /// Rigid mode: the fibre force net of FPE at speed v, `tau = tau0 g(v) + c v` (FV-3),
    /// with `(tau, d tau/dv, d tau/d tau0)`.
    #[inline]
    pub fn tau(&self, tau0: R, v: R) -> (R, R, R) {
        let (g, dg) = fv_shape_k(self.k, self.beta, self.beta_e, self.fecc, v);
        (tau0 * g + self.c * v, tau0 * dg + self.c, g)
    }

    /// Elastic mode: the root v of (FV-3) for the net fibre force `tau`, with
    /// `(v, dv/d tau, dv/d tau0)` (implicit function theorem: dv/dtau = 1/(tau0 g' + c),
    /// dv/dtau0 = -g / (tau0 g' + c)).
    #[inline(always)]
    pub fn velocity(&self, tau: R, tau0: R) -> (R, R, R) {
        let (k, b, be, c) = (self.k, self.beta, self.beta_e, self.c);
        let (zero, two, four) = (R::splat(0.0), R::splat(2.0), R::splat(4.0));
        let tau0 = pick!(tau0.lt(zero), zero, tau0);
        let v = pick!(
            tau.le(tau0),
            {
                // c v^2 - B v - beta (tau0 - tau) = 0, the root <= 0
                let bb = k * tau0 + c * b + tau;
                let disc = (bb * bb + four * c * b * (tau0 - tau)).sqrt();
                pick!(
                    bb.gt(zero),
                    R::splat(-2.0) * b * (tau0 - tau) / (bb + disc),
                    (bb - disc) / (two * c),
                )
            },
            {
                // c v^2 + B v - beta_e (tau - tau0) = 0, the root > 0
                let bb = self.fecc * tau0 + c * be - tau;
                let disc = (bb * bb + four * c * be * (tau - tau0)).sqrt();
                pick!(
                    bb.gt(zero),
                    two * be * (tau - tau0) / (bb + disc),
                    (disc - bb) / (two * c),
                )
            },
        );
        let (g, dg) = fv_shape_k(k, b, be, self.fecc, v);
        let slope = tau0 * dg + c;
        (v, R::splat(1.0) / slope, -g / slope)
    }
}

/// The clutch force of law 2: (3.26) in shortening (`kappa (v + vmax)` for v >= -vmax,
/// 0 below; kappa vmax = tau0), slipping at tau0 in lengthening.
#[inline]
pub fn clutch_force_law2(p: &Params, tau0: f64, v: f64) -> f64 {
    if v > 0.0 {
        tau0
    } else if v >= -p.vmax {
        tau0 * (v + p.vmax) / p.vmax
    } else {
        0.0
    }
}
