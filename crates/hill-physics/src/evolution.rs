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

use lanes::{pick, Real};

use crate::{
    clamp_act, clamp_len,
    force_length::force_length_and_slope,
    force_velocity::{clutch_force_law2, Law2},
    passive::passive_force_and_stiffness,
    pennation::{Geometry, Pennate},
    tendon::tendon_force_and_stiffness,
    ForceVelocityLaw, Params,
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
    /// FD (damper, with law 2 also the parallel fibre damper) \[N\]; FM, FPE and FD act
    /// along the fibre: FT = (FM + FPE + FD) cos(alpha)
    pub fd: f64,
    /// pennation angle alpha \[rad\]
    pub penn: f64,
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
    /// the fibre is within the band above `minimumFiberLength` and its shortening is
    /// slowed (elastic), or held there with a slack tendon (rigid)
    pub fiber_at_minimum: bool,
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
            || self.fiber_at_minimum
    }
}

/// Regularised denominator D(d) and dD/dd.
pub fn regularised_denominator(p: &Params, d: f64) -> (f64, f64) {
    denominator_at(COMPRESSION_FRACTION * p.alpha(), d)
}

/// D(d) and dD/dd for the threshold `dc` (see module docs).
#[inline(always)]
fn denominator_at<R: Real>(dc: R, d: R) -> (R, R) {
    pick!(d.ge(dc), (d, R::splat(1.0)), {
        let q = R::splat(2.0) * dc - d;
        let r = dc / q;
        (dc * r, r * r)
    },)
}

/// Parameter-only constants of the evolution law's assembly: the force–velocity law
/// in force (thesis (3.38) or law 2, docs/force-velocity.md) and the geometry.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LawConsts<R = f64> {
    /// one law for all lanes of a chunk
    pub law: ForceVelocityLaw,
    pub f0: R,
    pub alpha: R,
    pub beta: R,
    /// d_c of the regularised denominator (thesis law)
    pub dc: R,
    pub law2: Law2<R>,
    pub geo: Geometry<R>,
}

impl LawConsts {
    pub fn new(p: &Params) -> Self {
        LawConsts {
            law: p.law,
            f0: p.f0,
            alpha: p.alpha(),
            beta: p.beta(),
            dc: COMPRESSION_FRACTION * p.alpha(),
            law2: Law2::new(p),
            geo: Geometry::new(p),
        }
    }
}

impl<R: Real> LawConsts<R> {
    /// Assembles the evolution law at the clamped (lm, lt, a) from the element laws'
    /// values (tendon, passive, force–length), `g` the geometry at lm.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn assemble(
        &self,
        lm: R,
        lt: R,
        a: R,
        (ft, kt): (R, R),
        (fpe, kpe): (R, R),
        (fl, fl_slope): (R, R),
        g: &Pennate<R>,
    ) -> Evolution<R> {
        let (one, zero) = (R::splat(1.0), R::splat(0.0));
        // tau = FT / cos(alpha) - FPE (3.34) along the fibre (inv_cos = 1 exactly
        // without pennation)
        let tau = ft * g.inv_cos - fpe;
        let tau0 = self.f0 * fl * a;
        let (denom, denom_reg, denom_reg_slope, v, dv_dtau, dv_dtau0) = match self.law {
            ForceVelocityLaw::Thesis => {
                let denom = tau + self.alpha;
                let (dr, ds) = denominator_at(self.dc, denom);
                let b = self.beta;
                let v = b * (tau - tau0) / dr;
                let dv_dtau = b / dr - b * (tau - tau0) * ds / (dr * dr);
                (denom, dr, ds, v, dv_dtau, -b / dr)
            }
            ForceVelocityLaw::EccentricSaturating => {
                let (v, dv_dtau, dv_dtau0) = self.law2.velocity(tau, tau0);
                let d = tau + self.law2.k * tau0;
                (d, d, one, v, dv_dtau, dv_dtau0)
            }
        };
        let floor = pick!(v.lt(zero), self.geo.floor(lm), (one, zero));
        let lm_dot = pick!(floor.0.eq(one), v, v * floor.0);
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
            v_law: v,
            dv_dtau,
            dv_dtau0,
            floor,
            pen: *g,
        }
    }

    /// (d lm_dot/d LM, d lm_dot/d L) of an assembled [`Evolution`].
    #[inline(always)]
    pub(crate) fn partials(&self, e: &Evolution<R>) -> (R, R) {
        let dtau0_dlm = self.f0 * e.a * e.fl_slope;
        let (d_lm, d_l) = pick!(
            self.geo.h.eq(R::splat(0.0)),
            {
                let dtau_dlm = -e.kt - e.kpe;
                (
                    e.dv_dtau * dtau_dlm + e.dv_dtau0 * dtau0_dlm,
                    e.dv_dtau * e.kt,
                )
            },
            {
                let g = &e.pen;
                let dtau_dlm = -e.kt * g.dproj * g.inv_cos + e.ft * g.dinv_cos - e.kpe;
                (
                    e.dv_dtau * dtau_dlm + e.dv_dtau0 * dtau0_dlm,
                    e.dv_dtau * e.kt * g.inv_cos,
                )
            },
        );
        let (w, dw) = e.floor;
        pick!(
            w.eq(R::splat(1.0)),
            (d_lm, d_l),
            (w * d_lm + dw * e.v_law, w * d_l),
        )
    }

    /// d lm_dot / d a at an assembled point (a inside [0, 1]): tau0 = F0 fL a enters
    /// through the force–velocity law only.
    #[inline(always)]
    pub(crate) fn partial_activation(&self, e: &Evolution<R>) -> R {
        let d = match self.law {
            ForceVelocityLaw::Thesis => -self.beta * self.f0 * e.fl / e.denom_reg,
            ForceVelocityLaw::EccentricSaturating => e.dv_dtau0 * self.f0 * e.fl,
        };
        pick!(e.floor.0.eq(R::splat(1.0)), d, d * e.floor.0)
    }
}

/// Intermediate quantities of the evolution law at (lm, l, a).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evolution<R = f64> {
    pub lm: R,
    pub lt: R,
    pub a: R,
    pub ft: R,
    /// dFT/dLT
    pub kt: R,
    pub fpe: R,
    /// dFPE/dLM
    pub kpe: R,
    pub fl: R,
    /// dfL/dLM
    pub fl_slope: R,
    /// tau = FT/cos(alpha) - FPE (3.34)
    pub tau: R,
    /// tau0 = F0 fL a (3.35)
    pub tau0: R,
    /// tau + alpha (thesis; law 2: tau + k tau0)
    pub denom: R,
    /// regularised denominator D(tau + alpha) (thesis law)
    pub denom_reg: R,
    /// dD/dd
    pub denom_reg_slope: R,
    /// dLM/dt, regularised, with the fibre's floor at `minimumFiberLength`
    pub lm_dot: R,
    /// dLM/dt of the force–velocity law before the floor
    pub v_law: R,
    /// d v_law / d tau
    pub dv_dtau: R,
    /// d v_law / d tau0
    pub dv_dtau0: R,
    /// the floor factor w(LM) and dw/dLM (1, 0 away from `minimumFiberLength`)
    pub floor: (R, R),
    /// the geometry at LM
    pub pen: Pennate<R>,
}

impl Evolution<lanes::Lanes> {
    /// The evolution of lane `j`.
    pub fn lane(&self, j: usize) -> Evolution {
        let p = &self.pen;
        Evolution {
            lm: self.lm.lane(j),
            lt: self.lt.lane(j),
            a: self.a.lane(j),
            ft: self.ft.lane(j),
            kt: self.kt.lane(j),
            fpe: self.fpe.lane(j),
            kpe: self.kpe.lane(j),
            fl: self.fl.lane(j),
            fl_slope: self.fl_slope.lane(j),
            tau: self.tau.lane(j),
            tau0: self.tau0.lane(j),
            denom: self.denom.lane(j),
            denom_reg: self.denom_reg.lane(j),
            denom_reg_slope: self.denom_reg_slope.lane(j),
            lm_dot: self.lm_dot.lane(j),
            v_law: self.v_law.lane(j),
            dv_dtau: self.dv_dtau.lane(j),
            dv_dtau0: self.dv_dtau0.lane(j),
            floor: (self.floor.0.lane(j), self.floor.1.lane(j)),
            pen: Pennate {
                cos: p.cos.lane(j),
                proj: p.proj.lane(j),
                dproj: p.dproj.lane(j),
                inv_cos: p.inv_cos.lane(j),
                dinv_cos: p.dinv_cos.lane(j),
            },
        }
    }
}

impl Evolution {
    /// Evaluate the evolution law.
    pub fn new(p: &Params, lm: f64, l: f64, a: f64) -> Self {
        let c = LawConsts::new(p);
        let lm = clamp_len(lm);
        let l = clamp_len(l);
        let a = clamp_act(a);
        let g = c.geo.at(lm);
        // proj = lm exactly without pennation
        let lt = l - g.proj;
        c.assemble(
            lm,
            lt,
            a,
            tendon_force_and_stiffness(p, lt),
            passive_force_and_stiffness(p, lm),
            force_length_and_slope(p, lm),
            &g,
        )
    }

    /// (d v_law/d tau, d v_law/d tau0).
    pub fn sensitivities(&self, _p: &Params) -> (f64, f64) {
        (self.dv_dtau, self.dv_dtau0)
    }

    /// (d lm_dot/d LM, d lm_dot/d L).
    pub fn partials(&self, p: &Params) -> (f64, f64) {
        LawConsts::new(p).partials(self)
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
    state_of(p, &Geometry::new(p), &Evolution::new(p, lm, l, a), l_dot)
}

/// [`elastic_state`] from an evaluated [`Evolution`] (also used by [`crate::Kernel`]).
/// `geo`: the geometry of `p`.
pub(crate) fn state_of(p: &Params, geo: &Geometry, e: &Evolution, l_dot: f64) -> MuscleState {
    let thesis = p.law == ForceVelocityLaw::Thesis;
    let fm = if thesis {
        clutch_force(p, e.fl, e.a, e.lm_dot)
    } else {
        clutch_force_law2(p, e.tau0, e.lm_dot)
    };
    // dproj = inv_cos = 1 exactly and the angle 0 without pennation
    let g = &e.pen;
    MuscleState {
        lm: e.lm,
        lt: e.lt,
        lm_dot: e.lm_dot,
        lt_dot: crate::clamp_vel(l_dot) - g.dproj * e.lm_dot,
        ft: e.ft,
        fm,
        fpe: e.fpe,
        fd: e.ft * g.inv_cos - e.fpe - fm,
        penn: geo.angle(e.lm),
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
        compressive: p.law == ForceVelocityLaw::Thesis
            && e.denom < COMPRESSION_FRACTION * p.alpha(),
        tendon_linearised: x > crate::tendon::tendon_cap_strain(p),
        passive_linearised: e.lm / p.lm_opt > crate::passive::passive_cap_stretch(p),
        muscle_nonpositive: e.lm <= 0.0,
        clutch_off: e.lm_dot < -p.vmax,
        rigid_pole: false,
        clamped: e.lm != lm || clamp_len(l) != l,
        fiber_at_minimum: e.floor.0 < 1.0,
    }
}
