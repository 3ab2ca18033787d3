//! Rigid-tendon mode (docs/model.md §1 "Rigid-tendon mode"): the classical assumption
//! dLT/dt = 0 the thesis examines, with the evolution law (3.38) solved for tau.
//!
//! ```text
//! LT = LTs,  LM = L - LTs,  dLM/dt = v = dL/dt
//! tau = (beta tau0 + alpha v) / (beta - v),   FT = max(0, FPE + tau)
//! ```
//!
//! Regularisation of the pole at v = beta (docs/regularisation.md): exact for
//! v <= v_c = RIGID_POLE_FRACTION beta, continued linearly (C1) beyond:
//! `tau = tau(v_c) + tau'(v_c) (v - v_c)`, `tau'(v) = beta (alpha + tau0) / (beta - v)^2`.
//! With the defaults v_c = 0.2768 m/s and, at a = 1, fL = 1: tau(v_c) = 10 tau0 + 9 alpha = 12.25 F0.
//! For v < -vmax nothing is needed: tau -> -alpha smoothly as v -> -inf and FM = 0 by (3.26).
//! LM <= 0 (L <= LTs) is computed by the same laws (fL is tiny, FPE = 0), never NaN.

use crate::{
    clamp_act, clamp_len, clamp_vel,
    evolution::clutch_force,
    force_length, force_length_and_slope,
    force_velocity::{clutch_force_law2, Law2},
    passive::{passive_force, passive_force_and_stiffness},
    pennation::{Geometry, Pennate},
    ForceVelocityLaw, MuscleState, Params, Regions,
};

/// Fraction of beta above which the rigid-mode pole is linearised.
pub const RIGID_POLE_FRACTION: f64 = 0.9;

/// tau and d tau/dv of the rigid mode for tau0 = F0 fL a at speed v.
pub fn rigid_tau(p: &Params, tau0: f64, v: f64) -> (f64, f64) {
    let (tau, dtau_dv, _) = rigid_tau_partials(p, tau0, v);
    (tau, dtau_dv)
}

/// tau, d tau/dv and d tau/d tau0 of the rigid mode. Thesis law: exact,
/// tau = (beta tau0 + alpha v) / (beta - v), up to v_c, continued linearly in v beyond
/// (the slopes at v_c). Law 2: tau = tau0 g(v) + c v (docs/force-velocity.md, FV-3), no
/// pole to regularise.
#[inline]
pub fn rigid_tau_partials(p: &Params, tau0: f64, v: f64) -> (f64, f64, f64) {
    if p.law == ForceVelocityLaw::EccentricSaturating {
        return Law2::new(p).tau(tau0, v);
    }
    let (al, b) = (p.alpha(), p.beta());
    let exact = |v: f64| {
        let q = b - v;
        ((b * tau0 + al * v) / q, b * (al + tau0) / (q * q), b / q)
    };
    let vc = RIGID_POLE_FRACTION * b;
    if v <= vc {
        exact(v)
    } else {
        // d/d tau0 of tc + dtc (v - vc): b/q + b (v - vc)/q^2, q = b - vc
        let (tc, dtc, dtc0) = exact(vc);
        (tc + dtc * (v - vc), dtc, dtc0 + dtc0 * dtc0 / b * (v - vc))
    }
}

/// Partial derivatives of the rigid-mode tendon force FT = max(0, cos(alpha) (FPE + tau))
/// with respect to the fibre length LM, the fibre speed v and the activation a:
/// `(dFT/dLM, dFT/dv, dFT/da)`, 0 where FT is clipped at 0 or an input is clamped.
pub fn rigid_force_partials(p: &Params, lm: f64, v: f64, a: f64) -> (f64, f64, f64) {
    let vc = clamp_vel(v);
    let ac = clamp_act(a);
    let (fl, fl_slope) = force_length_and_slope(p, lm);
    let tau0 = p.f0 * fl * ac;
    let (tau, dtau_dv, dtau_dtau0) = rigid_tau_partials(p, tau0, vc);
    let (fpe, kpe) = passive_force_and_stiffness(p, lm);
    if fpe + tau <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let da = if (0.0..=1.0).contains(&a) { 1.0 } else { 0.0 };
    let dv = if vc == v { 1.0 } else { 0.0 };
    let d_lm = kpe + dtau_dtau0 * p.f0 * ac * fl_slope;
    if p.penn0 == 0.0 {
        return (d_lm, dtau_dv * dv, dtau_dtau0 * p.f0 * fl * da);
    }
    let g = Geometry::new(p).at(lm);
    // d cos/d LM = -(d inv_cos/d LM) / inv_cos^2
    let dcos = -g.dinv_cos * g.cos * g.cos;
    (
        g.cos * d_lm + dcos * (fpe + tau),
        g.cos * dtau_dv * dv,
        g.cos * dtau_dtau0 * p.f0 * fl * da,
    )
}

/// All outputs in rigid mode for total length `l`, rate `l_dot`, activation `a`.
/// FT = max(0, FPE + tau); FM by (3.26) at v = l_dot; FD = FT - FPE - FM.
pub fn rigid_state(p: &Params, l: f64, l_dot: f64, a: f64) -> MuscleState {
    rigid_state_at(p, p.lts, l, l_dot, a)
}

/// The rigid fibre for the path: (LM, its speed, the geometry, held at
/// `minimumFiberLength`) for the fibre projection `l - lt` moving at `l_dot`; `geo` is
/// the geometry of the parameters.
pub fn rigid_fiber(geo: &Geometry, lt: f64, l: f64, l_dot: f64) -> (f64, f64, Pennate, bool) {
    let (lm, held) = geo.fiber_of_projection(l - lt);
    let g = geo.at(lm);
    // cos = 1 exactly without pennation
    let v = if held { 0.0 } else { g.cos * l_dot };
    (lm, v, g, held)
}

/// [`rigid_state`] with the rigid tendon fixed at length `lt` instead of LTs (e.g. at
/// its initial loaded length: docs/model.md §3 `rigidTendonLength`). With pennation
/// LM cos(alpha) = L - LT and the fibre moves at cos(alpha) dL/dt; a path shorter than
/// the shortest fibre's projection holds the fibre at `minimumFiberLength` with the
/// tendon slack (FT = 0, LT = L - LM cos(alpha) < `lt`).
pub fn rigid_state_at(p: &Params, lt: f64, l: f64, l_dot: f64, a: f64) -> MuscleState {
    let l = clamp_len(l);
    let a = clamp_act(a);
    let geo = Geometry::new(p);
    let (lm, v, g, held) = rigid_fiber(&geo, lt, l, clamp_vel(l_dot));
    let fl = force_length(p, lm);
    let tau0 = p.f0 * fl * a;
    let (tau, _, _) = rigid_tau_partials(p, tau0, v);
    let fpe = passive_force(p, lm);
    let thesis = p.law == ForceVelocityLaw::Thesis;
    let fm = if thesis {
        clutch_force(p, fl, a, v)
    } else {
        clutch_force_law2(p, tau0, v)
    };
    if held {
        return MuscleState {
            lm,
            lt: l - g.proj,
            lm_dot: 0.0,
            lt_dot: 0.0,
            ft: 0.0,
            fm,
            fpe,
            fd: -fpe - fm,
            penn: geo.angle(lm),
        };
    }
    // cos = inv_cos = 1 exactly and the angle 0 without pennation
    let ft = ((fpe + tau) * g.cos).max(0.0);
    MuscleState {
        lm,
        lt,
        lm_dot: v,
        lt_dot: 0.0,
        ft,
        fm,
        fpe,
        fd: ft * g.inv_cos - fpe - fm,
        penn: geo.angle(lm),
    }
}

/// Regions of the rigid-mode state (for warnings). `tendon_slack` here means the
/// algebraic FT = max(0, FPE + tau) was clipped at 0 (the muscle would have to push).
pub fn rigid_regions(p: &Params, l: f64, l_dot: f64, a: f64) -> Regions {
    rigid_regions_at(p, p.lts, l, l_dot, a)
}

/// [`rigid_regions`] with the rigid tendon fixed at length `lt`.
pub fn rigid_regions_at(p: &Params, lt: f64, l: f64, l_dot: f64, a: f64) -> Regions {
    let lc = clamp_len(l);
    let vp = clamp_vel(l_dot);
    let (lm, v, _, held) = rigid_fiber(&Geometry::new(p), lt, lc, vp);
    let tau0 = p.f0 * force_length(p, lm) * clamp_act(a);
    let (tau, _, _) = rigid_tau_partials(p, tau0, v);
    let fpe = passive_force(p, lm);
    Regions {
        tendon_slack: held || fpe + tau < 0.0,
        compressive: false,
        tendon_linearised: false,
        passive_linearised: lm / p.lm_opt > crate::passive::passive_cap_stretch(p),
        muscle_nonpositive: lm <= 0.0,
        clutch_off: v < -p.vmax,
        rigid_pole: p.law == ForceVelocityLaw::Thesis && v > RIGID_POLE_FRACTION * p.beta(),
        clamped: lc != l || vp != l_dot,
        fiber_at_minimum: held,
    }
}
