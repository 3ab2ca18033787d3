//! A precomputed evaluator of the evolution law for the integrator's inner loop.
//!
//! [`Evolution::new`] recomputes every parameter-only quantity on each call
//! (`exp(-JT)`, the tendon and passive caps with their square roots, `1/(LT0 - LTs)`,
//! ...) and evaluates the tendon law in the overflow-free form with one `exp` and two
//! `expm1`. In the RODAS4 loop that is 7 evaluations per internal step, so the constants
//! and the transcendental calls dominate the cost of a communication step
//! (docs/performance.md, profile). [`Kernel`] computes the constants once per parameter
//! set and evaluates the same laws with one `exp` for the tendon (the project's own
//! [`lanes::exp`], the same code for one muscle and for a chunk's lanes, docs/batched.md),
//!
//! ```text
//! g(x) = (exp(JT (x - 1)) - exp(-JT)) / (1 - exp(-JT))      (= (4.6)/F0, 0 <= x <= x_c)
//! ```
//!
//! (mathematically the form of [`crate::tendon`]; `g(0) = 0` exactly, overflow-free for
//! any JT since x_c = max(1, 10/JT)), one for the passive element (only when stretched)
//! and one for the force-length curve. Same clamps, caps, continuations and
//! regularisation as [`Evolution::new`]; results agree to rounding (tested).

use std::sync::atomic::{AtomicU64, Ordering};

use lanes::{clamp, exp, pick, Lanes, Real, LANES};

use crate::{
    evolution::{regions_of, state_of, LawConsts},
    passive::passive_cap_stretch,
    tendon::tendon_cap_strain,
    Evolution, ForceVelocityLaw, Geometry, Law2, MuscleState, Params, Regions, LENGTH_LIMIT,
};

/// Parameter-only constants of the evolution law: of one muscle (`R = f64`), or of a
/// chunk of muscles in structure-of-arrays form (`R = Lanes`, [`Kernel::gather`]).
#[derive(Debug, Clone, Copy)]
pub struct Kernel<R = f64> {
    f0: R,
    lts: R,
    inv_dlt: R,
    jt: R,
    exp_mjt: R,
    inv_den: R,
    xc: R,
    gc: R,
    dgc: R,
    lm_opt: R,
    inv_lm_opt: R,
    c2: R,
    scale: R,
    lc: R,
    fpe_c: R,
    dfpe_c: R,
    mu: R,
    inv_sigma: R,
    /// the projection of the shortest fibre ([`Geometry::min_projection`])
    min_proj: R,
    /// the force–velocity law and the geometry (shared with [`Evolution::new`])
    law: LawConsts<R>,
    /// [`Kernel::id`] (0 for a gathered chunk)
    id: u64,
}

/// Every constant field of [`Kernel`] once (not `law.law`, the enum, nor `id`), for
/// [`Kernel::gather`] and `PartialEq`.
macro_rules! fields {
    ($m:ident) => {
        $m!(
            f0,
            lts,
            inv_dlt,
            jt,
            exp_mjt,
            inv_den,
            xc,
            gc,
            dgc,
            lm_opt,
            inv_lm_opt,
            c2,
            scale,
            lc,
            fpe_c,
            dfpe_c,
            mu,
            inv_sigma,
            min_proj,
            law.f0,
            law.alpha,
            law.beta,
            law.dc,
            law.law2.k,
            law.law2.beta,
            law.law2.beta_e,
            law.law2.fecc,
            law.law2.c,
            law.geo.h,
            law.geo.lm_min,
            law.geo.band
        )
    };
}

/// The source of [`Kernel::id`]: one number per [`Kernel::new`] in the process.
static NEXT_ID: AtomicU64 = AtomicU64::new(1);

impl Default for Kernel {
    /// The kernel of the default parameters.
    fn default() -> Self {
        Kernel::new(&Params::default())
    }
}

/// Equal constants and force–velocity law; the [`Kernel::id`] is not compared (two
/// kernels of the same parameters are equal).
impl<R: PartialEq> PartialEq for Kernel<R> {
    fn eq(&self, other: &Self) -> bool {
        macro_rules! same {
            ($($($f:ident).+),*) => {
                $( self.$($f).+ == other.$($f).+ )&&*
            };
        }
        self.law.law == other.law.law && fields!(same)
    }
}

impl Kernel {
    /// Precomputes the constants of `p` (valid parameters).
    pub fn new(p: &Params) -> Self {
        let exp_mjt = exp(-p.jt);
        let inv_den = 1.0 / (1.0 - exp_mjt);
        let xc = tendon_cap_strain(p);
        let ec = exp(p.jt * (xc - 1.0));
        let scale = 2.0 * p.c1 / p.lm_opt;
        let lc = passive_cap_stretch(p);
        let (fpe_c, dfpe_c) = passive_exact(scale, p.c2, lc);
        Kernel {
            f0: p.f0,
            lts: p.lts,
            inv_dlt: 1.0 / (p.lt0() - p.lts),
            jt: p.jt,
            exp_mjt,
            inv_den,
            xc,
            gc: (ec - exp_mjt) * inv_den,
            dgc: p.jt * ec * inv_den,
            lm_opt: p.lm_opt,
            inv_lm_opt: 1.0 / p.lm_opt,
            c2: p.c2,
            scale,
            lc,
            fpe_c,
            dfpe_c,
            mu: p.mu,
            inv_sigma: 1.0 / p.sigma,
            min_proj: Geometry::new(p).min_projection(),
            law: LawConsts::new(p),
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
        }
    }

    /// A number that names this kernel's constants: the same for its copies, another
    /// for every other [`Kernel::new`] (the fields are private, so a kernel's constants
    /// never change). A chunk's gathered constants can be kept while its kernels' ids
    /// stay the same.
    pub fn id(&self) -> u64 {
        self.id
    }

    /// The tendon's stiffness at F0 in units of F0 / (LT0 - LTs): dg/dx at x = 1 of
    /// (4.6) as normalised above, JT / (1 - exp(-JT)) (3.16 at the default JT = 3).
    pub fn tendon_slope_at_f0(&self) -> f64 {
        self.jt * self.inv_den
    }

    /// The constants of [`LANES`] muscles as one chunk, lane i from `ks[i]` (all of one
    /// force–velocity law: the caller groups them). Inlined: the chunk is then written
    /// where the caller keeps it (no copy of the 2 KB result).
    #[inline]
    pub fn gather(ks: &[&Kernel; LANES]) -> Kernel<Lanes> {
        // The chunk starts as lane 0's constants in every lane, then each other
        // kernel's fields (adjacent in memory) are written into its lane, in place (no
        // per-field temporary arrays copied into the result).
        let k0 = ks[0];
        let s = Lanes::splat;
        let mut out = Kernel {
            f0: s(k0.f0),
            lts: s(k0.lts),
            inv_dlt: s(k0.inv_dlt),
            jt: s(k0.jt),
            exp_mjt: s(k0.exp_mjt),
            inv_den: s(k0.inv_den),
            xc: s(k0.xc),
            gc: s(k0.gc),
            dgc: s(k0.dgc),
            lm_opt: s(k0.lm_opt),
            inv_lm_opt: s(k0.inv_lm_opt),
            c2: s(k0.c2),
            scale: s(k0.scale),
            lc: s(k0.lc),
            fpe_c: s(k0.fpe_c),
            dfpe_c: s(k0.dfpe_c),
            mu: s(k0.mu),
            inv_sigma: s(k0.inv_sigma),
            min_proj: s(k0.min_proj),
            law: LawConsts {
                law: k0.law.law,
                f0: s(k0.law.f0),
                alpha: s(k0.law.alpha),
                beta: s(k0.law.beta),
                dc: s(k0.law.dc),
                law2: Law2 {
                    k: s(k0.law.law2.k),
                    beta: s(k0.law.law2.beta),
                    beta_e: s(k0.law.law2.beta_e),
                    fecc: s(k0.law.law2.fecc),
                    c: s(k0.law.law2.c),
                },
                geo: Geometry {
                    h: s(k0.law.geo.h),
                    lm_min: s(k0.law.geo.lm_min),
                    band: s(k0.law.geo.band),
                },
            },
            id: 0,
        };
        for (i, k) in ks.iter().enumerate().skip(1) {
            macro_rules! put {
                ($($($f:ident).+),*) => {
                    $( out.$($f).+.0[i] = k.$($f).+; )*
                };
            }
            fields!(put);
        }
        out
    }

    /// d(dLM/dt)/da at (lm, l, a): tau0 = F0 fL a (3.35) enters through the
    /// force–velocity law only (thesis: -beta F0 fL / D(tau + alpha)); 0 where the
    /// activation is clamped (outside [0, 1]).
    #[inline]
    pub fn velocity_partial_activation(&self, lm: f64, l: f64, a: f64) -> f64 {
        if !(0.0..=1.0).contains(&a) {
            return 0.0;
        }
        self.law.partial_activation(&self.evolution(lm, l, a))
    }

    /// The projection of the shortest fibre, `Geometry::min_projection` (precomputed).
    pub fn min_projection(&self) -> f64 {
        self.min_proj
    }

    /// The geometry constants (pennation, `minimumFiberLength`).
    pub fn geometry(&self) -> &crate::pennation::Geometry {
        &self.law.geo
    }

    /// All outputs, as [`crate::elastic_state`] (`p`: the parameters of [`Kernel::new`]).
    pub fn elastic_state(&self, p: &Params, lm: f64, l: f64, l_dot: f64, a: f64) -> MuscleState {
        self.state_from(p, &self.evolution(lm, l, a), l_dot)
    }

    /// All outputs from an evaluation `e` of [`Kernel::evolution`] (one done for a
    /// chunk's lanes: [`Evolution::lane`]).
    pub fn state_from(&self, p: &Params, e: &Evolution, l_dot: f64) -> MuscleState {
        state_of(p, &self.law.geo, e, l_dot)
    }

    /// Regions, as [`crate::elastic_regions`] (`p`: the parameters of [`Kernel::new`]).
    pub fn elastic_regions(&self, p: &Params, lm: f64, l: f64, a: f64) -> Regions {
        regions_of(p, &self.evolution(lm, l, a), lm, l)
    }
}

impl<R: Real> Kernel<R> {
    /// The force–velocity law in force.
    #[inline(always)]
    pub fn law(&self) -> ForceVelocityLaw {
        self.law.law
    }

    /// A switching function of the law's kink, given dLM/dt (the integrator's
    /// `OdeSystem::switch`): law 2 changes branch at v = 0 (FV-1 / FV-2, continuous in
    /// slope, not in curvature; docs/solver.md, "Kinks") and dLM/dt has the sign of v;
    /// the thesis' law is smooth there (a constant, no switch).
    #[inline(always)]
    pub fn kink_switch(&self, lm_dot: R) -> R {
        match self.law.law {
            ForceVelocityLaw::EccentricSaturating => lm_dot,
            ForceVelocityLaw::Thesis => R::splat(1.0),
        }
    }

    /// (FT, dFT/dLT).
    #[inline(always)]
    fn tendon(&self, lt: R) -> (R, R) {
        let zero = R::splat(0.0);
        let x = (lt - self.lts) * self.inv_dlt;
        let (g, dg) = pick!(x.lt(zero), (zero, zero), {
            pick!(
                x.le(self.xc),
                {
                    let e = exp(self.jt * (x - R::splat(1.0)));
                    (
                        (e - self.exp_mjt) * self.inv_den,
                        self.jt * e * self.inv_den,
                    )
                },
                (self.gc + self.dgc * (x - self.xc), self.dgc),
            )
        },);
        (self.f0 * g, self.f0 * dg * self.inv_dlt)
    }

    /// (FPE, dFPE/dLM).
    #[inline(always)]
    fn passive(&self, lm: R) -> (R, R) {
        // divided, not multiplied by the inverse: the kink at lambda = 1 sits exactly
        // where crate::passive puts it
        let zero = R::splat(0.0);
        let l = lm / self.lm_opt;
        let (f, dfl) = pick!(l.lt(R::splat(1.0)), (zero, zero), {
            pick!(
                l.le(self.lc),
                passive_exact(self.scale, self.c2, l),
                (self.fpe_c + self.dfpe_c * (l - self.lc), self.dfpe_c),
            )
        },);
        (f, dfl * self.inv_lm_opt)
    }

    /// (fL, dfL/dLM).
    #[inline(always)]
    fn force_length(&self, lm: R) -> (R, R) {
        let zero = R::splat(0.0);
        let d = (lm - self.mu) * self.inv_sigma;
        let f = exp(R::splat(-0.5) * d * d);
        pick!(f.eq(zero), (zero, zero), (f, -d * self.inv_sigma * f))
    }

    /// The evolution law at (lm, l, a): the same quantities as [`Evolution::new`].
    #[inline(always)]
    pub fn evolution(&self, lm: R, l: R, a: R) -> Evolution<R> {
        let lm = clamp(lm, -LENGTH_LIMIT, LENGTH_LIMIT);
        let l = clamp(l, -LENGTH_LIMIT, LENGTH_LIMIT);
        let a = clamp(a, 0.0, 1.0);
        let g = self.law.geo.at(lm);
        // proj = lm exactly without pennation
        let lt = l - g.proj;
        self.law.assemble(
            lm,
            lt,
            a,
            self.tendon(clamp(lt, -LENGTH_LIMIT, LENGTH_LIMIT)),
            self.passive(lm),
            self.force_length(lm),
            &g,
        )
    }

    /// dLM/dt, as [`crate::muscle_velocity`].
    #[inline(always)]
    pub fn velocity(&self, lm: R, l: R, a: R) -> R {
        self.evolution(lm, l, a).lm_dot
    }

    /// (dLM/dt, d(dLM/dt)/dLM, d(dLM/dt)/dL) from one evaluation, as
    /// [`crate::muscle_velocity`] and [`crate::muscle_velocity_partials`].
    #[inline(always)]
    pub fn velocity_and_partials(&self, lm: R, l: R, a: R) -> (R, R, R) {
        let e = self.evolution(lm, l, a);
        let (d_lm, d_l) = self.law.partials(&e);
        (e.lm_dot, d_lm, d_l)
    }
}

/// (FPE, dFPE/dlambda) of the exact Holzapfel law, as in [`crate::passive`].
#[inline(always)]
fn passive_exact<R: Real>(scale: R, c2: R, l: R) -> (R, R) {
    let (one, three, four) = (R::splat(1.0), R::splat(3.0), R::splat(4.0));
    let s = l * l - one;
    let e = exp(c2 * s * s);
    let f = scale * l * s * e;
    let df = scale * (three * l * l - one + four * c2 * l * l * s * s) * e;
    (f, df)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{elastic_regions, elastic_state, muscle_velocity, muscle_velocity_partials};

    fn close(a: f64, b: f64, scale: f64) -> bool {
        (a - b).abs() <= 1e-12 * (a.abs().max(b.abs()) + scale)
    }

    fn params_set() -> Vec<Params> {
        let base = Params::default();
        let mut v = vec![base];
        // the pytest random_params ranges, a stiff and a soft tendon, large C2
        for (i, jt) in [2.0, 3.7, 0.5, 12.0].iter().enumerate() {
            let lm_opt = 0.05 + 0.04 * i as f64;
            v.push(Params {
                f0: 100.0 + 250.0 * i as f64,
                lm_opt,
                lts: (0.1 + 0.3 * i as f64) * lm_opt,
                eps0: 0.03 + 0.015 * i as f64,
                jt: *jt,
                vmax: (5.0 + i as f64) * lm_opt,
                mu: lm_opt,
                sigma: (0.15 + 0.05 * i as f64) * lm_opt,
                c2: 0.5 + 3.0 * i as f64,
                ..base
            });
        }
        v
    }

    #[test]
    fn kernel_matches_evolution() {
        for p in params_set() {
            p.validate().unwrap();
            let k = Kernel::new(&p);
            let dlt = p.lt0() - p.lts;
            let mut n = 0;
            for i in 0..=80 {
                // muscle from 0.3 to 2.7 LMopt (through lambda = 1 and the passive cap)
                let lm = p.lm_opt * (0.3 + 0.03 * i as f64);
                for j in -20..=60 {
                    // tendon from slack through x = 0 to beyond the exponential cap
                    let lt = p.lts + dlt * (0.1 * j as f64);
                    let l = lm + lt;
                    for a in [0.0, 0.3, 1.0] {
                        let e0 = Evolution::new(&p, lm, l, a);
                        let e1 = k.evolution(lm, l, a);
                        let fs = p.f0;
                        assert!(close(e0.ft, e1.ft, fs * 1e-3), "ft {e0:?} {e1:?}");
                        assert!(close(e0.kt, e1.kt, fs / dlt * 1e-3), "kt {e0:?} {e1:?}");
                        assert!(close(e0.fpe, e1.fpe, fs * 1e-3), "fpe {e0:?} {e1:?}");
                        assert!(close(e0.kpe, e1.kpe, fs / p.lm_opt * 1e-3));
                        assert!(
                            close(e0.fl, e1.fl, 1e-3)
                                && close(e0.fl_slope, e1.fl_slope, 1e-3 / p.sigma)
                        );
                        assert!(close(e0.denom_reg, e1.denom_reg, fs * 1e-3));
                        let (s0, s1) = (
                            elastic_state(&p, lm, l, 0.01, a),
                            k.elastic_state(&p, lm, l, 0.01, a),
                        );
                        for (x0, x1, sc) in [
                            (s0.ft, s1.ft, fs),
                            (s0.fm, s1.fm, fs),
                            (s0.fpe, s1.fpe, fs),
                            (s0.fd, s1.fd, fs),
                            (s0.lm_dot, s1.lm_dot, p.vmax),
                            (s0.lt_dot, s1.lt_dot, p.vmax),
                            (s0.lm, s1.lm, 0.0),
                            (s0.lt, s1.lt, 0.0),
                        ] {
                            assert!(close(x0, x1, sc * 1e-3), "state {s0:?} {s1:?}");
                        }
                        let (r0, r1) = (
                            elastic_regions(&p, lm, l, a),
                            k.elastic_regions(&p, lm, l, a),
                        );
                        // the clutch switch and the regularisation threshold may flip at rounding distance
                        if !close(s0.lm_dot, -p.vmax, 1e-9)
                            && !close(e0.denom, 0.1 * p.alpha(), 1e-9)
                        {
                            assert_eq!(r0, r1, "regions at {lm} {l} {a}");
                        }
                        let v = muscle_velocity(&p, lm, l, a);
                        let (d_lm, d_l) = muscle_velocity_partials(&p, lm, l, a);
                        let (v1, d_lm1, d_l1) = k.velocity_and_partials(lm, l, a);
                        assert!(close(v, v1, p.vmax * 1e-3), "v {v} {v1} at {lm} {l} {a}");
                        assert!(close(v, k.velocity(lm, l, a), p.vmax * 1e-3));
                        let js = p.vmax / dlt * 1e-3;
                        assert!(close(d_lm, d_lm1, js), "dlm {d_lm} {d_lm1} at {lm} {l} {a}");
                        assert!(close(d_l, d_l1, js), "dl {d_l} {d_l1} at {lm} {l} {a}");
                        n += 1;
                    }
                }
            }
            assert!(n > 10_000);
        }
    }

    /// Equality is of the constants, not of the id: the same parameters give equal
    /// kernels with different ids, another parameter an unequal kernel.
    #[test]
    fn kernels_equal_by_constants() {
        let p = Params::default();
        let (a, b) = (Kernel::new(&p), Kernel::new(&p));
        assert_ne!(a.id(), b.id());
        assert_eq!(a, b);
        let c = Kernel::new(&Params {
            c2: p.c2 * 1.5,
            ..p
        });
        assert_ne!(a, c);
        let d = Kernel::new(&Params {
            law: ForceVelocityLaw::EccentricSaturating,
            ..p
        });
        assert_ne!(a, d);
    }

    #[test]
    fn kernel_exact_zero_at_slack_and_finite_at_extremes() {
        let p = Params::default();
        let k = Kernel::new(&p);
        assert_eq!(k.evolution(0.1, 0.1 + p.lts, 1.0).ft, 0.0);
        for &(lm, l) in &[
            (1e30, -1e30),
            (-1e30, 1e30),
            (0.0, 0.0),
            (1e3, 1e3),
            (-5.0, 3.0),
        ] {
            let (v, a, b) = k.velocity_and_partials(lm, l, 1.0);
            assert!(
                v.is_finite() && a.is_finite() && b.is_finite(),
                "{lm} {l}: {v} {a} {b}"
            );
        }
    }
}
