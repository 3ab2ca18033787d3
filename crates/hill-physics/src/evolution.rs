//! Evolution law for the muscle length (elastic tendon), thesis Eqs.
//! (3.26), (3.28), (3.29), (3.34), (3.35), (3.38)-(3.40), and the force split (3.13).
//!
//! ```text
//! tau    = FT(L - LM) - FPE(LM)                    (3.34)
//! tau0   = F0 fL(LM) a                             (3.35)
//! alpha  = k F0,  beta = k vmax                    (3.39), (3.40)
//! dLM/dt = beta (tau - tau0) / (tau + alpha)       (3.38)
//! kappa  = F0/vmax fL(LM) a                        (3.28), (3.29)
//! FM     = kappa (dLM/dt + vmax) if dLM/dt >= -vmax, else 0   (3.26)
//! FD     = FT - FPE - FM                           (3.13)
//! ```
//!
//! Regularisation of the pole tau + alpha -> 0 (compressive net force on the
//! contractile element: slack tendon with a stretched muscle), see
//! docs/regularisation.md: with `d = tau + alpha` and `d_c = COMPRESSION_FRACTION alpha`,
//! the denominator is replaced by
//!
//! ```text
//! D(d) = d                        for d >= d_c   (exact: tau >= -0.9 alpha)
//! D(d) = d_c^2 / (2 d_c - d)      for d <  d_c   (C1 at d_c, > 0, D -> 0 like 1/|d|)
//! ```
//!
//! so dLM/dt stays finite (it grows like d^2 for d -> -inf) and keeps the sign of
//! tau - tau0. In the regularised region dLM/dt < -9 beta = -9 k vmax, which is
//! below -vmax for k > 1/9 (default 0.25), so the clutch is off (FM = 0) and
//! FD dLM/dt = tau dLM/dt > 0: dissipation holds there too.
//!
//! Activation is clamped to [0, 1] and lengths to |x| <= [`crate::LENGTH_LIMIT`].

use crate::{
    clamp_act, clamp_len, force_length::force_length_and_slope,
    passive::passive_force_and_stiffness, tendon::tendon_force_and_stiffness, Params,
};

/// Fraction of alpha below which tau + alpha is regularised (d_c = 0.1 alpha).
pub const COMPRESSION_FRACTION: f64 = 0.1;

/// All outputs of the model at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MuscleState {
    /// LM \[m\]
    pub lm: f64,
    /// LT \[m\]
    pub lt: f64,
    /// dLM/dt \[m/s\]
    pub lm_dot: f64,
    /// dLT/dt \[m/s\]
    pub lt_dot: f64,
    /// FT \[N\]
    pub ft: f64,
    /// FM (clutch) \[N\]
    pub fm: f64,
    /// FPE \[N\]
    pub fpe: f64,
    /// FD (damper) \[N\]
    pub fd: f64,
}

/// Which regularised or non-physiological regions a state is in (for warnings).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Regions {
    /// LT < LTs (FT = 0; thesis law, not a departure)
    pub tendon_slack: bool,
    /// tau + alpha < d_c: denominator of (3.38) regularised
    pub compressive: bool,
    /// tendon strain beyond the exponential cap (linear continuation)
    pub tendon_linearised: bool,
    /// muscle stretch beyond the exponential cap (linear continuation)
    pub passive_linearised: bool,
    /// LM <= 0 (non-physical, still finite)
    pub muscle_nonpositive: bool,
    /// dLM/dt < -vmax: clutch force FM = 0 by (3.26)
    pub clutch_off: bool,
    /// rigid mode: dLM/dt > 0.9 beta, pole of the rigid tau linearised
    pub rigid_pole: bool,
    /// an input length or speed was clamped to LENGTH_LIMIT / VELOCITY_LIMIT
    pub clamped: bool,
}

impl Regions {
    /// True if any regularisation departing from the thesis law is active
    /// (`tendon_slack` and `clutch_off` are the thesis' own law and not counted).
    pub fn any_departure(&self) -> bool {
        self.compressive
            || self.tendon_linearised
            || self.passive_linearised
            || self.muscle_nonpositive
            || self.rigid_pole
            || self.clamped
    }
}

/// Regularised denominator D(d) and dD/dd.
pub fn regularised_denominator(p: &Params, d: f64) -> (f64, f64) {
    let dc = COMPRESSION_FRACTION * p.alpha();
    if d >= dc {
        (d, 1.0)
    } else {
        let q = 2.0 * dc - d;
        let r = dc / q;
        (dc * r, r * r)
    }
}

/// Intermediate quantities of the evolution law at (lm, l, a).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evolution {
    pub lm: f64,
    pub lt: f64,
    pub a: f64,
    pub ft: f64,
    /// dFT/dLT
    pub kt: f64,
    pub fpe: f64,
    /// dFPE/dLM
    pub kpe: f64,
    pub fl: f64,
    /// dfL/dLM
    pub fl_slope: f64,
    /// tau = FT - FPE (3.34)
    pub tau: f64,
    /// tau0 = F0 fL a (3.35)
    pub tau0: f64,
    /// tau + alpha
    pub denom: f64,
    /// regularised denominator D(tau + alpha)
    pub denom_reg: f64,
    /// dD/dd
    pub denom_reg_slope: f64,
    /// dLM/dt (3.38), regularised
    pub lm_dot: f64,
}

impl Evolution {
    /// Evaluate the evolution law.
    pub fn new(p: &Params, lm: f64, l: f64, a: f64) -> Self {
        let lm = clamp_len(lm);
        let l = clamp_len(l);
        let a = clamp_act(a);
        let lt = l - lm;
        let (ft, kt) = tendon_force_and_stiffness(p, lt);
        let (fpe, kpe) = passive_force_and_stiffness(p, lm);
        let (fl, fl_slope) = force_length_and_slope(p, lm);
        let tau = ft - fpe;
        let tau0 = p.f0 * fl * a;
        let denom = tau + p.alpha();
        let (denom_reg, denom_reg_slope) = regularised_denominator(p, denom);
        let lm_dot = p.beta() * (tau - tau0) / denom_reg;
        Evolution {
            lm,
            lt,
            a,
            ft,
            kt,
            fpe,
            kpe,
            fl,
            fl_slope,
            tau,
            tau0,
            denom,
            denom_reg,
            denom_reg_slope,
            lm_dot,
        }
    }

    /// (d lm_dot/d tau, d lm_dot/d tau0).
    pub fn sensitivities(&self, p: &Params) -> (f64, f64) {
        let b = p.beta();
        let dv_dtau = b / self.denom_reg
            - b * (self.tau - self.tau0) * self.denom_reg_slope / (self.denom_reg * self.denom_reg);
        let dv_dtau0 = -b / self.denom_reg;
        (dv_dtau, dv_dtau0)
    }

    /// (d lm_dot/d LM, d lm_dot/d L).
    pub fn partials(&self, p: &Params) -> (f64, f64) {
        let (dv_dtau, dv_dtau0) = self.sensitivities(p);
        let dtau_dlm = -self.kt - self.kpe;
        let dtau0_dlm = p.f0 * self.a * self.fl_slope;
        (dv_dtau * dtau_dlm + dv_dtau0 * dtau0_dlm, dv_dtau * self.kt)
    }
}

/// Clutch force FM = kappa (v + vmax) for v >= -vmax, else 0 (3.26), with
/// kappa = F0/vmax fL a (3.28), (3.29).
pub fn clutch_force(p: &Params, fl: f64, a: f64, v: f64) -> f64 {
    if v >= -p.vmax {
        p.kappa_hat() * fl * clamp_act(a) * (v + p.vmax)
    } else {
        0.0
    }
}

/// The cubic clutch law (3.27), FM = kappa (dLM/dt + vmax)^3 for dLM/dt >= -vmax, 0
/// otherwise, scaled as the thesis scales (3.26): kappa = kappa_hat fL phi (3.28) with
/// kappa_hat fixed by FM = F0 at the isometric maximum (3.29), here kappa_hat = F0/vmax^3.
/// Then tau0 = kappa vmax^3 = F0 fL phi is the linear law's (3.35), so the evolution law
/// (3.38) is unchanged and only the split of tau between clutch and damper differs
/// (docs/clutch-law.md).
pub fn clutch_force_cubic(p: &Params, fl: f64, a: f64, v: f64) -> f64 {
    if v >= -p.vmax {
        let r = (v + p.vmax) / p.vmax;
        p.f0 * fl * clamp_act(a) * r * r * r
    } else {
        0.0
    }
}

/// Elastic mode: dLM/dt by the evolution law (3.34), (3.35), (3.38), regularised
/// for tau + alpha < 0.1 alpha (see module docs).
pub fn muscle_velocity(p: &Params, lm: f64, l: f64, a: f64) -> f64 {
    Evolution::new(p, lm, l, a).lm_dot
}

/// Analytic partial derivatives (d(dLM/dt)/dLM, d(dLM/dt)/dL) of [`muscle_velocity`].
/// At the kinks of the thesis law (LT = LTs, LM = LMopt) the one-sided
/// derivative of the taut / stretched side (LT >= LTs, LM >= LMopt) is returned.
pub fn muscle_velocity_partials(p: &Params, lm: f64, l: f64, a: f64) -> (f64, f64) {
    Evolution::new(p, lm, l, a).partials(p)
}

/// All outputs in elastic mode for state `lm`, total length `l`, its rate `l_dot`
/// and activation `a`. `fd = ft - fpe - fm` so (3.13) holds to rounding, and
/// `lt = l - lm` (after clamping to [`crate::LENGTH_LIMIT`]).
pub fn elastic_state(p: &Params, lm: f64, l: f64, l_dot: f64, a: f64) -> MuscleState {
    state_of(p, &Evolution::new(p, lm, l, a), l_dot)
}

/// [`elastic_state`] from an evaluated [`Evolution`] (also used by [`crate::Kernel`]).
pub(crate) fn state_of(p: &Params, e: &Evolution, l_dot: f64) -> MuscleState {
    let fm = clutch_force(p, e.fl, e.a, e.lm_dot);
    MuscleState {
        lm: e.lm,
        lt: e.lt,
        lm_dot: e.lm_dot,
        lt_dot: crate::clamp_vel(l_dot) - e.lm_dot,
        ft: e.ft,
        fm,
        fpe: e.fpe,
        fd: e.ft - e.fpe - fm,
    }
}

/// Regions of the elastic-mode state (for warnings).
pub fn elastic_regions(p: &Params, lm: f64, l: f64, a: f64) -> Regions {
    regions_of(p, &Evolution::new(p, lm, l, a), lm, l)
}

/// [`elastic_regions`] from an evaluated [`Evolution`] at the unclamped (lm, l).
pub(crate) fn regions_of(p: &Params, e: &Evolution, lm: f64, l: f64) -> Regions {
    let x = (e.lt - p.lts) / (p.lt0() - p.lts);
    Regions {
        tendon_slack: e.lt < p.lts,
        compressive: e.denom < COMPRESSION_FRACTION * p.alpha(),
        tendon_linearised: x > crate::tendon::tendon_cap_strain(p),
        passive_linearised: e.lm / p.lm_opt > crate::passive::passive_cap_stretch(p),
        muscle_nonpositive: e.lm <= 0.0,
        clutch_off: e.lm_dot < -p.vmax,
        rigid_pole: false,
        clamped: e.lm != lm || clamp_len(l) != l,
    }
}
