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

use crate::Params;

/// sin(acos(0.1)): the pennation angle never exceeds acos(0.1) = 84.26 deg (OpenSim's
/// MuscleFixedWidthPennationModel default `maximum_pennation_angle`).
pub const SIN_ALPHA_MAX: f64 = 0.994_987_437_106_62; // sqrt(0.99)

/// Width of the band above `minimumFiberLength` over which the fibre's shortening speed
/// is brought to 0 (C0 ramp), as a fraction of LMopt.
pub const FLOOR_BAND: f64 = 0.01;

/// The geometry at one fibre length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pennate {
    /// cos(alpha)
    pub cos: f64,
    /// LM cos(alpha): the fibre's projection \[m\]
    pub proj: f64,
    /// d proj / d LM
    pub dproj: f64,
    /// 1 / cos(alpha)
    pub inv_cos: f64,
    /// d (1/cos(alpha)) / d LM \[1/m\]
    pub dinv_cos: f64,
}

/// Parameter-only constants of the geometry.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Geometry {
    /// h = LMopt sin(alpha0) \[m\]
    pub h: f64,
    /// `minimumFiberLength` \[m\]
    pub lm_min: f64,
    /// FLOOR_BAND LMopt \[m\]
    pub band: f64,
}

impl Geometry {
    pub fn new(p: &Params) -> Self {
        Geometry {
            h: p.thickness(),
            lm_min: p.min_fiber_length(),
            band: FLOOR_BAND * p.lm_opt,
        }
    }

    /// The geometry at fibre length `lm` (alpha frozen below `lm_min`).
    #[inline]
    pub fn at(&self, lm: f64) -> Pennate {
        if self.h == 0.0 {
            return Pennate {
                cos: 1.0,
                proj: lm,
                dproj: 1.0,
                inv_cos: 1.0,
                dinv_cos: 0.0,
            };
        }
        if lm < self.lm_min {
            let c = self.cos_at(self.lm_min);
            return Pennate {
                cos: c,
                proj: lm * c,
                dproj: c,
                inv_cos: 1.0 / c,
                dinv_cos: 0.0,
            };
        }
        let w = ((lm - self.h) * (lm + self.h)).sqrt();
        Pennate {
            cos: w / lm,
            proj: w,
            dproj: lm / w,
            inv_cos: lm / w,
            dinv_cos: -self.h * self.h / (w * w * w),
        }
    }

    fn cos_at(&self, lm: f64) -> f64 {
        ((lm - self.h) * (lm + self.h)).sqrt() / lm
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

    /// The factor w(LM) and dw/dLM that brings a shortening fibre to rest at `lm_min`:
    /// 1 above `lm_min + band`, 0 at and below `lm_min`, linear between.
    #[inline]
    pub fn floor(&self, lm: f64) -> (f64, f64) {
        let x = lm - self.lm_min;
        if x >= self.band {
            (1.0, 0.0)
        } else if x <= 0.0 {
            (0.0, 0.0)
        } else {
            (x / self.band, 1.0 / self.band)
        }
    }
}
