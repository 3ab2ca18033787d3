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
    passive::{passive_force, passive_force_and_stiffness},
    MuscleState, Params, Regions,
};

/// Fraction of beta above which the rigid-mode pole is linearised.
pub const RIGID_POLE_FRACTION: f64 = 0.9;

/// tau and d tau/dv of the rigid mode for tau0 = F0 fL a at speed v.
pub fn rigid_tau(p: &Params, tau0: f64, v: f64) -> (f64, f64) {
    let (tau, dtau_dv, _) = rigid_tau_partials(p, tau0, v);
    (tau, dtau_dv)
}

/// tau, d tau/dv and d tau/d tau0 of the rigid mode: exact, tau = (beta tau0 + alpha v) /
/// (beta - v), up to v_c, continued linearly in v beyond (the slopes at v_c).
#[inline]
pub fn rigid_tau_partials(p: &Params, tau0: f64, v: f64) -> (f64, f64, f64) {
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

/// Partial derivatives of the rigid-mode tendon force FT = max(0, FPE + tau) with
/// respect to the muscle length LM, its speed v and the activation a:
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
    (
        kpe + dtau_dtau0 * p.f0 * ac * fl_slope,
        dtau_dv * dv,
        dtau_dtau0 * p.f0 * fl * da,
    )
}

/// All outputs in rigid mode for total length `l`, rate `l_dot`, activation `a`.
/// FT = max(0, FPE + tau); FM by (3.26) at v = l_dot; FD = FT - FPE - FM.
pub fn rigid_state(p: &Params, l: f64, l_dot: f64, a: f64) -> MuscleState {
    rigid_state_at(p, p.lts, l, l_dot, a)
}

/// [`rigid_state`] with the rigid tendon fixed at length `lt` instead of LTs (e.g. at
/// its initial loaded length: docs/model.md §3 `rigidTendonLength`).
pub fn rigid_state_at(p: &Params, lt: f64, l: f64, l_dot: f64, a: f64) -> MuscleState {
    let l = clamp_len(l);
    let v = clamp_vel(l_dot);
    let a = clamp_act(a);
    let lm = l - lt;
    let fl = force_length(p, lm);
    let tau0 = p.f0 * fl * a;
    let (tau, _) = rigid_tau(p, tau0, v);
    let fpe = passive_force(p, lm);
    let ft = (fpe + tau).max(0.0);
    let fm = clutch_force(p, fl, a, v);
    MuscleState {
        lm,
        lt,
        lm_dot: v,
        lt_dot: 0.0,
        ft,
        fm,
        fpe,
        fd: ft - fpe - fm,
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
    let v = clamp_vel(l_dot);
    let lm = lc - lt;
    let tau0 = p.f0 * force_length(p, lm) * clamp_act(a);
    let (tau, _) = rigid_tau(p, tau0, v);
    let fpe = passive_force(p, lm);
    Regions {
        tendon_slack: fpe + tau < 0.0,
        compressive: false,
        tendon_linearised: false,
        passive_linearised: lm / p.lm_opt > crate::passive::passive_cap_stretch(p),
        muscle_nonpositive: lm <= 0.0,
        clutch_off: v < -p.vmax,
        rigid_pole: v > RIGID_POLE_FRACTION * p.beta(),
        clamped: lc != l || v != l_dot,
    }
}
