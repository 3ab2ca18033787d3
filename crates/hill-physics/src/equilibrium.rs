//! Static equilibrium of the elastic model: dLM/dt = 0 in (3.38), i.e. tau = tau0:
//!
//! ```text
//! h(LM) = FT(L - LM) - FPE(LM) - F0 a fL(LM) = 0        (3.34), (3.35), (3.38)
//! ```
//!
//! (the regularised denominator of (3.38) is positive everywhere, and at a root
//! tau = tau0 >= 0, so the root of h is exactly the root of dLM/dt.)
//!
//! Behaviour (docs/regularisation.md, "Equilibrium"):
//! * h(L - LTs) = -FPE - tau0 <= 0 always. If it is 0 (inactive, or fL underflowed,
//!   and LM = L - LTs <= LMopt or C1 = 0), the equilibrium is not unique and the
//!   convention of docs/model.md section 3 is returned: tendon just taut, LM = L - LTs.
//! * Otherwise a root lies in [lo, L - LTs], lo = min(L - LTs - 2 (LT0 - LTs), LMopt),
//!   where FT(L - lo) > F0 >= tau0, FPE(lo) = 0, so h(lo) > 0. The bracket is scanned downwards from
//!   L - LTs in 64 equal steps for the first sign change and the root refined by a
//!   safeguarded Newton/bisection iteration. This selects the LARGEST root on the
//!   scan grid: the equilibrium reached by activating the relaxed, just-taut muscle
//!   (relevant only on the descending limb with a compliant tendon, where h is not monotone).
//! * L <= LTs: no state with LM > 0 has a taut tendon; the same rule applies and
//!   returns LM <= 0 (LM = L - LTs when inactive, slightly less when active). Callers
//!   can detect LM <= 0 and warn. Never NaN for finite inputs.

use crate::{
    clamp_act, clamp_len, force_length::force_length_and_slope,
    passive::passive_force_and_stiffness, pennation::Geometry, tendon::tendon_force_and_stiffness,
    Params,
};

/// Scan resolution of the bracket.
pub const EQUILIBRIUM_SCAN_STEPS: usize = 64;
/// Maximum Newton/bisection iterations.
pub const EQUILIBRIUM_MAX_ITER: usize = 200;

/// h(LM) = FT(L - LM) - FPE(LM) - F0 a fL(LM) \[N\] and dh/dLM.
pub fn equilibrium_residual(p: &Params, lm: f64, l: f64, a: f64) -> (f64, f64) {
    residual(p, &Geometry::new(p), lm, l, a)
}

/// [`equilibrium_residual`] with the geometry of `p` at hand.
fn residual(p: &Params, geo: &Geometry, lm: f64, l: f64, a: f64) -> (f64, f64) {
    let lm = clamp_len(lm);
    let l = clamp_len(l);
    let a = clamp_act(a);
    if geo.h != 0.0 {
        return pennate_residual(p, geo, lm, l, a);
    }
    let (ft, kt) = tendon_force_and_stiffness(p, l - lm);
    let (fpe, kpe) = passive_force_and_stiffness(p, lm);
    let (fl, fl_slope) = force_length_and_slope(p, lm);
    let h = ft - fpe - p.f0 * a * fl;
    let dh = -kt - kpe - p.f0 * a * fl_slope;
    (h, dh)
}

/// [`equilibrium_residual`] with pennation: h = FT(L - LM cos(alpha)) / cos(alpha) - FPE -
/// F0 a fL, the balance along the fibre (docs/force-velocity.md, "Pennation").
fn pennate_residual(p: &Params, geo: &Geometry, lm: f64, l: f64, a: f64) -> (f64, f64) {
    let g = geo.at(lm);
    let (ft, kt) = tendon_force_and_stiffness(p, l - g.proj);
    let (fpe, kpe) = passive_force_and_stiffness(p, lm);
    let (fl, fl_slope) = force_length_and_slope(p, lm);
    let h = ft * g.inv_cos - fpe - p.f0 * a * fl;
    let dh = -kt * g.dproj * g.inv_cos + ft * g.dinv_cos - kpe - p.f0 * a * fl_slope;
    (h, dh)
}

/// Static-equilibrium muscle length (dLM/dt = 0) for total length `l` and
/// activation `a` (see module docs for the non-unique cases and L <= LTs).
pub fn equilibrium_muscle_length(p: &Params, l: f64, a: f64) -> f64 {
    let l = clamp_len(l);
    let a = clamp_act(a);
    let geo = Geometry::new(p);
    let h = |x: f64| residual(p, &geo, x, l, a);
    // the fibre whose projection leaves the tendon just taut
    let hi = if p.penn0 == 0.0 {
        l - p.lts
    } else {
        geo.fiber_of_projection(l - p.lts).0
    };
    let h_hi = h(hi).0;
    if h_hi >= 0.0 {
        return hi; // tendon just taut (non-unique convention)
    }
    let lo = if p.penn0 == 0.0 {
        (hi - 2.0 * (p.lt0() - p.lts)).min(p.lm_opt)
    } else {
        let lo = geo
            .fiber_of_projection(l - p.lts - 2.0 * (p.lt0() - p.lts))
            .0;
        lo.min(p.lm_opt)
    };
    // scan downwards for the first sign change
    let width = hi - lo;
    let (mut neg, mut pos) = (hi, lo);
    let mut h_pos = f64::NAN;
    for i in 1..=EQUILIBRIUM_SCAN_STEPS {
        let x = if i == EQUILIBRIUM_SCAN_STEPS {
            lo
        } else {
            hi - width * (i as f64 / EQUILIBRIUM_SCAN_STEPS as f64)
        };
        let hx = h(x).0;
        if hx >= 0.0 {
            pos = x;
            h_pos = hx;
            break;
        }
        neg = x;
    }
    if h_pos.is_nan() {
        // cannot happen for valid parameters (h(lo) > 0); stay finite anyway
        return lo;
    }
    if h_pos == 0.0 {
        return pos;
    }
    // safeguarded Newton in the bracket (pos < neg, h(pos) > 0 > h(neg))
    let mut x = 0.5 * (pos + neg);
    let mut best = (f64::INFINITY, x);
    for _ in 0..EQUILIBRIUM_MAX_ITER {
        let (hx, dhx) = h(x);
        if hx.abs() < best.0 {
            best = (hx.abs(), x);
        }
        if hx == 0.0 {
            return x;
        }
        if hx > 0.0 {
            pos = x;
        } else {
            neg = x;
        }
        let tol = 2.0 * f64::EPSILON * pos.abs().max(neg.abs()).max(p.lm_opt * 1e-3);
        if (neg - pos).abs() <= tol {
            break;
        }
        let newton = x - hx / dhx;
        let inside = newton.is_finite() && newton > pos.min(neg) && newton < pos.max(neg);
        let next = if inside { newton } else { 0.5 * (pos + neg) };
        if (next - x).abs() <= 0.5 * tol {
            // converged by Newton; evaluate once more to keep the best point
            let hn = h(next).0.abs();
            if hn < best.0 {
                best = (hn, next);
            }
            break;
        }
        x = next;
    }
    best.1
}
