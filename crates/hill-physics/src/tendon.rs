//! Tendon: Christensen et al. (2002), thesis Eqs. (4.5), (4.6).
//!
//! ```text
//! LT0 = LTs (1 + eps0)                                                 (4.5)
//! FT  = F0/(exp(JT) - 1) (exp(JT (LT - LTs)/(LT0 - LTs)) - 1),  LT >= LTs;  0 else   (4.6)
//! ```
//!
//! Regularisations (docs/regularisation.md):
//! * slack (LT < LTs): FT = 0 exactly, as in the thesis (the law is continuous,
//!   with a kink of the slope at LT = LTs, which the thesis has too);
//! * exponential overflow: with the normalised strain `x = (LT - LTs)/(LT0 - LTs)`
//!   the law is exact for `x <= x_c = max(1, TENDON_EXP_CAP / JT)` and continued
//!   linearly (C1) beyond. Defaults: x_c = 3.33 (strain 17.7 %), FT(x_c) = 1154 F0.
//! * lengths are clamped to |LT| <= [`crate::LENGTH_LIMIT`].
//!
//! Evaluated in the overflow-free form
//! `g(x) = exp(JT (x - 1)) (1 - exp(-JT x)) / (1 - exp(-JT))`, valid for any JT > 0.

use crate::{clamp_len, Params};

/// Exponent argument JT x beyond which the tendon law is continued linearly
/// (unless JT itself is larger; then the law is exact up to x = 1, FT = F0).
pub const TENDON_EXP_CAP: f64 = 10.0;

/// Normalised strain beyond which the tendon law is linear.
pub fn tendon_cap_strain(p: &Params) -> f64 {
    (TENDON_EXP_CAP / p.jt).max(1.0)
}

/// Normalised force g = FT/F0 and slope dg/dx at normalised strain x >= 0 (exact law).
fn g_exact(jt: f64, x: f64) -> (f64, f64) {
    let den = -(-jt).exp_m1(); // 1 - exp(-JT) > 0
    let e = (jt * (x - 1.0)).exp(); // exp(JT x)/exp(JT)
    let g = e * (-(-jt * x).exp_m1()) / den;
    let dg = jt * e / den;
    (g, dg)
}

/// Normalised force and slope, with slack and linear continuation.
fn g_reg(p: &Params, x: f64) -> (f64, f64) {
    if x < 0.0 {
        return (0.0, 0.0);
    }
    let xc = tendon_cap_strain(p);
    if x <= xc {
        g_exact(p.jt, x)
    } else {
        let (gc, dgc) = g_exact(p.jt, xc);
        (gc + dgc * (x - xc), dgc)
    }
}

fn strain(p: &Params, lt: f64) -> f64 {
    (clamp_len(lt) - p.lts) / (p.lt0() - p.lts)
}

/// Tendon force FT(LT) \[N\], (4.5), (4.6); 0 when slack (LT <= LTs).
pub fn tendon_force(p: &Params, lt: f64) -> f64 {
    p.f0 * g_reg(p, strain(p, lt)).0
}

/// Tendon stiffness dFT/dLT \[N/m\]: 0 when slack (LT < LTs); at exactly LT = LTs
/// the right (taut-side) derivative F0 JT/((exp(JT) - 1)(LT0 - LTs)), the side an
/// activated just-taut muscle moves to (useful for a Jacobian at the twitch start).
pub fn tendon_stiffness(p: &Params, lt: f64) -> f64 {
    p.f0 * g_reg(p, strain(p, lt)).1 / (p.lt0() - p.lts)
}

/// Tendon force and stiffness in one evaluation.
pub fn tendon_force_and_stiffness(p: &Params, lt: f64) -> (f64, f64) {
    let (g, dg) = g_reg(p, strain(p, lt));
    (p.f0 * g, p.f0 * dg / (p.lt0() - p.lts))
}

/// The tendon length at which the tendon carries `ft` >= 0 (the inverse of (4.6),
/// with its linear continuation): LT = LTs + (LT0 - LTs) x,
/// x = ln(1 + (FT/F0)(exp(JT) - 1)) / JT up to the cap strain. FT = 0 gives LTs (the
/// shortest length of a taut tendon). For the initialisation from a given tendon force.
pub fn tendon_length_at_force(p: &Params, ft: f64) -> f64 {
    let g = (ft / p.f0).max(0.0);
    let xc = tendon_cap_strain(p);
    let (gc, dgc) = g_exact(p.jt, xc);
    let x = if g <= gc {
        // (exp(JT x) - 1)/(exp(JT) - 1) = g, in the overflow-free form
        (g * p.jt.exp_m1()).ln_1p() / p.jt
    } else {
        xc + (g - gc) / dgc
    };
    p.lts + (p.lt0() - p.lts) * x
}
