//! Pennation and the fibre's lower length bound (docs/force-velocity.md, "Pennation",
//! "Geometry"): constant fibre thickness `LM sin(alpha) = h = LMopt sin(alpha0)`
//! (OpenSim's MuscleFixedWidthPennationModel; Millard et al. 2013 Eq. 2), so the fibre's
//! projection on the line of action is `LM cos(alpha) = sqrt(LM^2 - h^2)`,
//! `LT = L - LM cos(alpha)` and `FT = (fibre force) cos(alpha)`.
//!
//! Below `minimumFiberLength` (where alpha would exceed acos(0.1), Millard's
//! `maximum_pennation_angle`) the angle is frozen at its value there, so every quantity
//! stays finite for any LM. With alpha0 = 0 every factor is exactly 1 and the thesis'
//! laws are unchanged bit for bit.

use lanes::{pick, Real, Select};

use crate::Params;

/// sin(acos(0.1)): the pennation angle never exceeds acos(0.1) = 84.26 deg (OpenSim's
/// MuscleFixedWidthPennationModel default `maximum_pennation_angle`).
pub const SIN_ALPHA_MAX: f64 = 0.994_987_437_106_62; // sqrt(0.99)

/// Width of the band above `minimumFiberLength` over which the fibre's shortening speed
/// is brought to 0 (C0 ramp), as a fraction of LMopt.
pub const FLOOR_BAND: f64 = 0.01;

/// The geometry at one fibre length (`R`: one muscle, or a chunk's lanes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pennate<R = f64> {
    /// cos(alpha)
    pub cos: R,
    /// LM cos(alpha): the fibre's projection \[m\]
    pub proj: R,
    /// d proj / d LM
    pub dproj: R,
    /// 1 / cos(alpha)
    pub inv_cos: R,
    /// d (1/cos(alpha)) / d LM \[1/m\]
    pub dinv_cos: R,
}

impl<R: Real> Select<R> for Pennate<R> {
    #[inline(always)]
    fn select(m: R::Mask, a: Self, b: Self) -> Self {
        Pennate {
            cos: R::select(m, a.cos, b.cos),
            proj: R::select(m, a.proj, b.proj),
            dproj: R::select(m, a.dproj, b.dproj),
            inv_cos: R::select(m, a.inv_cos, b.inv_cos),
            dinv_cos: R::select(m, a.dinv_cos, b.dinv_cos),
        }
    }
}

/// Parameter-only constants of the geometry.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Geometry<R = f64> {
    /// h = LMopt sin(alpha0) \[m\]
    pub h: R,
    /// `minimumFiberLength` \[m\]
    pub lm_min: R,
    /// FLOOR_BAND LMopt \[m\]
    pub band: R,
}

impl Geometry {
    pub fn new(p: &Params) -> Self {
        Geometry {
            h: p.thickness(),
            lm_min: p.min_fiber_length(),
            band: FLOOR_BAND * p.lm_opt,
        }
    }

    /// The pennation angle at `lm` \[rad\] (0 without pennation).
    pub fn angle(&self, lm: f64) -> f64 {
        if self.h == 0.0 {
            0.0
        } else {
            (self.h / lm.max(self.lm_min)).min(1.0).asin()
        }
    }

    /// The fibre length whose projection is `proj` (rigid mode: proj = L - LT), and
    /// whether the fibre had to be held at `lm_min` (the path is shorter than the
    /// shortest fibre's projection; the tendon is then slack).
    pub fn fiber_of_projection(&self, proj: f64) -> (f64, bool) {
        let lm = if self.h == 0.0 {
            proj
        } else {
            (proj * proj + self.h * self.h).sqrt()
        };
        if proj < self.min_projection() {
            (self.lm_min, true)
        } else {
            (lm, false)
        }
    }

    /// The projection of the shortest fibre, `lm_min cos(alpha(lm_min))` \[m\]: the
    /// shortest path the musculotendon can follow with a tendon of length 0.
    pub fn min_projection(&self) -> f64 {
        self.at(self.lm_min).proj
    }
}

impl<R: Real> Geometry<R> {
    /// The geometry at fibre length `lm` (alpha frozen below `lm_min`).
    #[inline(always)]
    pub fn at(&self, lm: R) -> Pennate<R> {
        let (one, zero) = (R::splat(1.0), R::splat(0.0));
        pick!(
            self.h.eq(zero),
            Pennate {
                cos: one,
                proj: lm,
                dproj: one,
                inv_cos: one,
                dinv_cos: zero,
            },
            {
                pick!(
                    lm.lt(self.lm_min),
                    {
                        let c = self.cos_at_r(self.lm_min);
                        Pennate {
                            cos: c,
                            proj: lm * c,
                            dproj: c,
                            inv_cos: one / c,
                            dinv_cos: zero,
                        }
                    },
                    {
                        let w = ((lm - self.h) * (lm + self.h)).sqrt();
                        Pennate {
                            cos: w / lm,
                            proj: w,
                            dproj: lm / w,
                            inv_cos: lm / w,
                            dinv_cos: -self.h * self.h / (w * w * w),
                        }
                    },
                )
            },
        )
    }

    #[inline(always)]
    fn cos_at_r(&self, lm: R) -> R {
        ((lm - self.h) * (lm + self.h)).sqrt() / lm
    }

    /// The factor w(LM) and dw/dLM that brings a shortening fibre to rest at `lm_min`:
    /// 1 above `lm_min + band`, 0 at and below `lm_min`, linear between.
    #[inline(always)]
    pub fn floor(&self, lm: R) -> (R, R) {
        let (one, zero) = (R::splat(1.0), R::splat(0.0));
        let x = lm - self.lm_min;
        pick!(x.ge(self.band), (one, zero), {
            pick!(x.le(zero), (zero, zero), (x / self.band, one / self.band),)
        },)
    }
}
