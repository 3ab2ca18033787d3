//! The source models' force–velocity curves and the least-squares fits of HillMuscle's
//! law-2 branches to them (docs/muscle-set.md, "Force–velocity mapping").
//!
//! Velocities are normalised, `x = v / vmax` (lengthening positive, as in OpenSim and
//! HillMuscle), forces by `a fL F0`. HillMuscle's law 2 in these units:
//!
//! ```text
//! x <= 0:  g(x) = k (1 + x) / (k - x)                         (beta = k vmax)
//! x >  0:  g(x) = (b_e + Fecc x) / (b_e + x),  b_e = k (Fecc - 1) / (Se (1 + k))
//! ```

/// Samples of each branch in a fit (x = 0, 1/200, ..., 1 on either side).
pub const FIT_SAMPLES: usize = 201;

/// HillMuscle's shortening branch g(x), x <= 0 (law 2, and law 1 at full activation).
pub fn hill_shortening(k: f64, x: f64) -> f64 {
    k * (1.0 + x) / (k - x)
}

/// HillMuscle's lengthening branch g(x), x > 0 (law 2).
pub fn hill_lengthening(k: f64, fecc: f64, se: f64, x: f64) -> f64 {
    let be = k * (fecc - 1.0) / (se * (1.0 + k));
    (be + fecc * x) / (be + x)
}

/// The quintic Bezier corner of OpenSim's `SegmentedQuinticBezierToolkit::
/// calcQuinticBezierCornerControlPoints`: from (x0, y0) with slope dydx0 to (x1, y1)
/// with slope dydx1; the inner control points lie `c` of the way to the intersection of
/// the two tangents (doubled: 6 points).
fn corner(x0: f64, y0: f64, dydx0: f64, x1: f64, y1: f64, dydx1: f64, c: f64) -> [[f64; 6]; 2] {
    let xc = if (dydx0 - dydx1).abs() > f64::EPSILON.sqrt() {
        (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1)
    } else {
        0.5 * (x0 + x1)
    };
    let yc = (xc - x1) * dydx1 + y1;
    let (x0m, y0m) = (x0 + c * (xc - x0), y0 + c * (yc - y0));
    let (x1m, y1m) = (x1 + c * (xc - x1), y1 + c * (yc - y1));
    [[x0, x0m, x0m, x1m, x1m, x1], [y0, y0m, y0m, y1m, y1m, y1]]
}

/// A quintic Bezier polynomial (Bernstein form) at u in [0, 1].
fn bezier(p: &[f64; 6], u: f64) -> f64 {
    let w = 1.0 - u;
    let binom = [1.0, 5.0, 10.0, 10.0, 5.0, 1.0];
    (0..6)
        .map(|i| binom[i] * w.powi(5 - i as i32) * u.powi(i as i32) * p[i])
        .sum()
}

/// OpenSim's `scaleCurviness`: 0.1 + 0.8 c.
fn scale_curviness(c: f64) -> f64 {
    0.1 + 0.8 * c
}

/// The properties of OpenSim 4's Millard2012 `ForceVelocityCurve` (its defaults in
/// [`MillardForceVelocity::default`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MillardForceVelocity {
    pub concentric_slope_at_vmax: f64,
    pub concentric_slope_near_vmax: f64,
    pub isometric_slope: f64,
    pub eccentric_slope_at_vmax: f64,
    pub eccentric_slope_near_vmax: f64,
    pub max_eccentric_velocity_force_multiplier: f64,
    pub concentric_curviness: f64,
    pub eccentric_curviness: f64,
}

impl Default for MillardForceVelocity {
    /// opensim-core `OpenSim/Actuators/ForceVelocityCurve.cpp`, `constructProperties()`.
    fn default() -> Self {
        MillardForceVelocity {
            concentric_slope_at_vmax: 0.0,
            concentric_slope_near_vmax: 0.25,
            isometric_slope: 5.0,
            eccentric_slope_at_vmax: 0.0,
            eccentric_slope_near_vmax: 0.15,
            max_eccentric_velocity_force_multiplier: 1.4,
            concentric_curviness: 0.6,
            eccentric_curviness: 0.9,
        }
    }
}

/// The property names of [`MillardForceVelocity`], in field order.
pub const MILLARD_FV_PROPERTIES: [&str; 8] = [
    "concentric_slope_at_vmax",
    "concentric_slope_near_vmax",
    "isometric_slope",
    "eccentric_slope_at_vmax",
    "eccentric_slope_near_vmax",
    "max_eccentric_velocity_force_multiplier",
    "concentric_curviness",
    "eccentric_curviness",
];

impl MillardForceVelocity {
    /// The fields in [`MILLARD_FV_PROPERTIES`] order.
    pub fn values(&self) -> [f64; 8] {
        [
            self.concentric_slope_at_vmax,
            self.concentric_slope_near_vmax,
            self.isometric_slope,
            self.eccentric_slope_at_vmax,
            self.eccentric_slope_near_vmax,
            self.max_eccentric_velocity_force_multiplier,
            self.concentric_curviness,
            self.eccentric_curviness,
        ]
    }

    /// From values in [`MILLARD_FV_PROPERTIES`] order.
    pub fn from_values(v: [f64; 8]) -> Self {
        MillardForceVelocity {
            concentric_slope_at_vmax: v[0],
            concentric_slope_near_vmax: v[1],
            isometric_slope: v[2],
            eccentric_slope_at_vmax: v[3],
            eccentric_slope_near_vmax: v[4],
            max_eccentric_velocity_force_multiplier: v[5],
            concentric_curviness: v[6],
            eccentric_curviness: v[7],
        }
    }

    /// OpenSim's checks of `createFiberForceVelocityCurve`: the first violated one, in
    /// words, naming the property.
    pub fn check(&self) -> Result<(), String> {
        let s = self;
        let fe = s.max_eccentric_velocity_force_multiplier;
        let rules: [(bool, &str); 8] = [
            (fe > 1.0, "max_eccentric_velocity_force_multiplier must be > 1"),
            (
                (0.0..1.0).contains(&s.concentric_slope_at_vmax),
                "concentric_slope_at_vmax must be in [0, 1)",
            ),
            (
                s.concentric_slope_near_vmax > s.concentric_slope_at_vmax
                    && s.concentric_slope_near_vmax <= 1.0,
                "concentric_slope_near_vmax must be in (concentric_slope_at_vmax, 1]",
            ),
            (s.isometric_slope > 1.0, "isometric_slope must be > 1"),
            (
                s.eccentric_slope_at_vmax >= 0.0 && s.eccentric_slope_at_vmax < fe - 1.0,
                "eccentric_slope_at_vmax must be in [0, max_eccentric_velocity_force_multiplier - 1)",
            ),
            (
                s.eccentric_slope_near_vmax >= s.eccentric_slope_at_vmax
                    && s.eccentric_slope_near_vmax < fe - 1.0,
                "eccentric_slope_near_vmax must be in [eccentric_slope_at_vmax, max_eccentric_velocity_force_multiplier - 1)",
            ),
            (
                (0.0..=1.0).contains(&s.concentric_curviness),
                "concentric_curviness must be in [0, 1]",
            ),
            (
                (0.0..=1.0).contains(&s.eccentric_curviness),
                "eccentric_curviness must be in [0, 1]",
            ),
        ];
        match rules.iter().find(|(ok, _)| !ok) {
            Some((_, why)) => Err((*why).to_string()),
            None => Ok(()),
        }
    }

    /// The four Bezier sections of opensim-core's
    /// `SmoothSegmentedFunctionFactory::createFiberForceVelocityCurve` (OpenSim 4):
    /// (-1, 0) -> (-0.9, yNearC) -> (0, 1) -> (0.9, yNearE) -> (1, fmaxE).
    fn sections(&self) -> [[[f64; 6]; 2]; 4] {
        let s = self;
        let (cc, ce) = (
            scale_curviness(s.concentric_curviness),
            scale_curviness(s.eccentric_curviness),
        );
        let (xc, yc, dc) = (-1.0, 0.0, s.concentric_slope_at_vmax);
        let (xnc, dnc) = (-0.9, s.concentric_slope_near_vmax);
        let ync = yc + 0.5 * dnc * (xnc - xc) + 0.5 * dc * (xnc - xc);
        let (xi, yi, di) = (0.0, 1.0, s.isometric_slope);
        let (xe, ye, de) = (
            1.0,
            s.max_eccentric_velocity_force_multiplier,
            s.eccentric_slope_at_vmax,
        );
        let (xne, dne) = (0.9, s.eccentric_slope_near_vmax);
        let yne = ye + 0.5 * dne * (xne - xe) + 0.5 * de * (xne - xe);
        [
            corner(xc, yc, dc, xnc, ync, dnc, cc),
            corner(xnc, ync, dnc, xi, yi, di, cc),
            corner(xi, yi, di, xne, yne, dne, ce),
            corner(xne, yne, dne, xe, ye, de, ce),
        ]
    }

    /// Millard's fV(x) on [-1, 1] (linear with the end slopes outside, as OpenSim).
    pub fn value(&self, x: f64) -> f64 {
        let s = self;
        if x <= -1.0 {
            return s.concentric_slope_at_vmax * (x + 1.0);
        }
        if x >= 1.0 {
            return s.max_eccentric_velocity_force_multiplier
                + s.eccentric_slope_at_vmax * (x - 1.0);
        }
        let secs = self.sections();
        let sec = secs.iter().find(|p| x <= p[0][5]).unwrap_or(&secs[3]);
        // x(u) is increasing on a corner section: bisection to round-off.
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if bezier(&sec[0], mid) < x {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        bezier(&sec[1], 0.5 * (lo + hi))
    }
}

/// De Groote et al. (2016)'s force–velocity curve,
/// fV(x) = d1 ln(d2 x + d3 + sqrt((d2 x + d3)^2 + 1)) + d4 = d1 asinh(d2 x + d3) + d4.
pub fn degroote_fv(x: f64) -> f64 {
    const D1: f64 = -0.3211;
    const D2: f64 = -8.149;
    const D3: f64 = -0.374;
    const D4: f64 = 0.8825;
    D1 * (D2 * x + D3).asinh() + D4
}

/// A fitted value and the largest absolute difference of the fitted branch from the
/// source curve on the samples (in units of a fL F0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    pub value: f64,
    pub max_error: f64,
}

/// The minimiser of `f` over ln p in [ln lo, ln hi]: a scan of 400 points, then a golden
/// section search in the best scan interval.
fn minimise_log(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let (a, b) = (lo.ln(), hi.ln());
    let n = 400;
    let at = |i: usize| a + (b - a) * i as f64 / n as f64;
    let best = (0..=n)
        .min_by(|&i, &j| f(at(i).exp()).total_cmp(&f(at(j).exp())))
        .unwrap_or(0);
    let (mut l, mut r) = (at(best.saturating_sub(1)), at((best + 1).min(n)));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let (m1, m2) = (r - g * (r - l), l + g * (r - l));
        if f(m1.exp()) < f(m2.exp()) {
            r = m2;
        } else {
            l = m1;
        }
    }
    (0.5 * (l + r)).exp()
}

/// The samples x_i of one branch: `sign` = -1 for [-1, 0], +1 for [0, 1].
fn samples(sign: f64) -> impl Iterator<Item = f64> {
    (0..FIT_SAMPLES).map(move |i| sign * i as f64 / (FIT_SAMPLES - 1) as f64)
}

/// The samples (x_i, curve(x_i)) of one branch (`sign` as [`samples`]), evaluated once.
fn sampled(sign: f64, curve: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    samples(sign).map(|x| (x, curve(x))).collect()
}

/// Least-squares fit of `model(p, x)` to the sampled curve, p in [lo, hi].
fn fit(lo: f64, hi: f64, data: &[(f64, f64)], model: impl Fn(f64, f64) -> f64) -> Fit {
    let sse = |p: f64| {
        data.iter()
            .map(|&(x, y)| (model(p, x) - y).powi(2))
            .sum::<f64>()
    };
    let value = minimise_log(lo, hi, sse);
    let max_error = data
        .iter()
        .map(|&(x, y)| (model(value, x) - y).abs())
        .fold(0.0, f64::max);
    Fit { value, max_error }
}

/// Least-squares k of the shortening branch to `curve` on x in [-1, 0]
/// (k in HillMuscle's range [1e-3, 100]).
pub fn fit_k(curve: impl Fn(f64) -> f64) -> Fit {
    fit(1e-3, 100.0, &sampled(-1.0, curve), hill_shortening)
}

/// Least-squares Se of the lengthening branch (k, Fecc given) to `curve` on x in
/// [0, 1] (Se in HillMuscle's range [0.01, 100]).
pub fn fit_se(k: f64, fecc: f64, curve: impl Fn(f64) -> f64) -> Fit {
    fit(1e-2, 100.0, &sampled(1.0, curve), |se, x| {
        hill_lengthening(k, fecc, se, x)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn millard_default_curve_passes_its_knots_with_its_slopes() {
        let m = MillardForceVelocity::default();
        assert!(m.check().is_ok());
        assert!(m.value(-1.0).abs() < 1e-12);
        assert!((m.value(0.0) - 1.0).abs() < 1e-12);
        assert!((m.value(1.0) - 1.4).abs() < 1e-12);
        // yNearC = 0.5 * 0.25 * 0.1 = 0.0125; yNearE = 1.4 - 0.5 * 0.15 * 0.1 = 1.3925
        assert!((m.value(-0.9) - 0.0125).abs() < 1e-12);
        assert!((m.value(0.9) - 1.3925).abs() < 1e-12);
        let h = 1e-6;
        let slope = (m.value(h) - m.value(-h)) / (2.0 * h);
        assert!((slope - 5.0).abs() < 1e-3, "{slope}");
        // increasing
        let mut last = -1.0;
        for i in 0..=400 {
            let y = m.value(-1.0 + i as f64 / 200.0);
            assert!(y >= last - 1e-12);
            last = y;
        }
    }

    #[test]
    fn fit_recovers_a_hill_curve() {
        let f = fit_k(|x| hill_shortening(0.3, x));
        assert!((f.value - 0.3).abs() < 1e-6 && f.max_error < 1e-6, "{f:?}");
        let f = fit_se(0.3, 1.8, |x| hill_lengthening(0.3, 1.8, 2.0, x));
        assert!((f.value - 2.0).abs() < 1e-5 && f.max_error < 1e-6, "{f:?}");
    }

    #[test]
    fn degroote_curve_values() {
        assert!((degroote_fv(0.0) - 1.0).abs() < 1e-3);
        assert!(degroote_fv(-1.0).abs() < 1e-2);
        assert!((degroote_fv(1.0) - 1.794).abs() < 1e-3);
    }
}
