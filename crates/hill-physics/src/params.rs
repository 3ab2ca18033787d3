//! Model parameters (docs/model.md section 2, thesis Table 4.1) and their validation.

use std::fmt;

/// Parameters of the musculotendon unit. Units: N, m, m/s, J.
///
/// Field <-> FMU variable name:
///
/// | field | FMU name | meaning |
/// |---|---|---|
/// | `f0` | `maxIsometricForce` | F0, maximum isometric force \[N\] |
/// | `lm_opt` | `optimalMuscleLength` | LMopt \[m\] |
/// | `lts` | `tendonSlackLength` | LTs \[m\] |
/// | `eps0` | `tendonStrainAtMaxForce` | eps0, tendon strain at F0, LT0 = LTs (1 + eps0) (4.5) |
/// | `jt` | `tendonShapeFactor` | JT, tendon shape factor (4.6) |
/// | `vmax` | `maxContractionVelocity` | vmax, max. shortening speed \[m/s\] |
/// | `k` | `hillCurvature` | k, alpha = k F0, beta = k vmax (3.39, 3.40) |
/// | `mu` | `forceLengthCenter` | mu, centre of the Gaussian fL (3.7) \[m\] |
/// | `sigma` | `forceLengthWidth` | sigma, width of the Gaussian fL (3.7) \[m\] |
/// | `c1` | `passiveC1` | C1, Holzapfel energy scale (4.7, 4.9) \[J\] |
/// | `c2` | `passiveC2` | C2, Holzapfel exponent (4.7, 4.9) \[1\] |
/// | `fecc` | `eccentricForceMax` | Fecc, lengthening force plateau / tau0 (law 2, Thelen 2003 Eq. 7 `Flen`) |
/// | `se` | `eccentricShapeFactor` | Se, lengthening/shortening slope ratio at v = 0 (law 2) |
/// | `damping` | `fiberDamping` | d, parallel fibre damper d F0/vmax (law 2) |
/// | `penn0` | `pennationAngleAtOptimal` | alpha0, pennation angle at LMopt \[rad\] |
/// | `law` | `forceVelocityLaw` | 1 thesis (3.38), 2 eccentricSaturating (docs/force-velocity.md) |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub f0: f64,
    pub lm_opt: f64,
    pub lts: f64,
    pub eps0: f64,
    pub jt: f64,
    pub vmax: f64,
    pub k: f64,
    pub mu: f64,
    pub sigma: f64,
    pub c1: f64,
    pub c2: f64,
    pub fecc: f64,
    pub se: f64,
    pub damping: f64,
    pub penn0: f64,
    pub law: ForceVelocityLaw,
}

/// The force–velocity law (`forceVelocityLaw`, docs/force-velocity.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ForceVelocityLaw {
    /// The thesis' evolution law (3.38), alpha = k F0, beta = k vmax (3.39, 3.40).
    #[default]
    Thesis = 1,
    /// alpha = k tau0, the lengthening branch saturating at Fecc tau0 (Thelen 2003
    /// Eqs. 6-7 in the thesis' form) and a parallel damper d F0/vmax.
    EccentricSaturating = 2,
}

impl ForceVelocityLaw {
    /// The item of an FMI value, if it is one.
    pub const fn from_i64(v: i64) -> Option<Self> {
        match v {
            1 => Some(Self::Thesis),
            2 => Some(Self::EccentricSaturating),
            _ => None,
        }
    }
    /// The FMI value of the item.
    pub const fn value(self) -> i64 {
        self as i64
    }
}

/// Default `eccentricForceMax` (Thelen 2003 `Flen` = 1.8; Katz 1939).
pub const DEFAULT_FECC: f64 = 1.8;
/// Default `eccentricShapeFactor`: Thelen 2003 Eqs. 6-7 make the lengthening branch's
/// force slope at v = 0 twice the shortening one (b = 2 a fL (1 + 1/Af) against
/// a fL (1 + 1/Af)), whatever Af.
pub const DEFAULT_SE: f64 = 2.0;
/// Default `fiberDamping` (OpenSim's Millard2012EquilibriumMuscle `fiber_damping`,
/// Millard et al. 2013's damped model).
pub const DEFAULT_DAMPING: f64 = 0.1;

/// Default C1 \[J\]: least-squares fit of (4.9) to Thelen (2003), see
/// `docs/parameters.md` and `crates/hill-physics/examples/fit_passive.rs`.
pub const DEFAULT_C1: f64 = 2.01937;
/// Default C2 \[1\]: as [`DEFAULT_C1`].
pub const DEFAULT_C2: f64 = 0.531673;

impl Default for Params {
    /// The brachialis of the thesis (docs/model.md section 2); provenance of every
    /// value in `docs/parameters.md`.
    fn default() -> Self {
        Params {
            f0: 289.0,
            lm_opt: 0.123,
            lts: 0.01845,
            eps0: 0.053,
            jt: 3.0,
            vmax: 1.23,
            k: 0.25,
            mu: 0.123,
            sigma: 0.025125,
            c1: DEFAULT_C1,
            c2: DEFAULT_C2,
            fecc: DEFAULT_FECC,
            se: DEFAULT_SE,
            damping: DEFAULT_DAMPING,
            penn0: 0.0,
            law: ForceVelocityLaw::Thesis,
        }
    }
}

/// A refused parameter value.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// FMU variable name, e.g. `"maxIsometricForce"` (`"unknown"` for an unknown name).
    pub name: &'static str,
    /// The refused value.
    pub value: f64,
    /// Why it is refused, e.g. `"must be > 0"`.
    pub reason: &'static str,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid value {} for parameter {}: {}",
            self.value, self.name, self.reason
        )
    }
}

impl std::error::Error for ParamError {}

/// The FMU names of all parameters, in [`Params`] field order.
pub const PARAM_NAMES: [&str; PARAM_COUNT] = [
    "maxIsometricForce",
    "optimalMuscleLength",
    "tendonSlackLength",
    "tendonStrainAtMaxForce",
    "tendonShapeFactor",
    "maxContractionVelocity",
    "hillCurvature",
    "forceLengthCenter",
    "forceLengthWidth",
    "passiveC1",
    "passiveC2",
    "eccentricForceMax",
    "eccentricShapeFactor",
    "fiberDamping",
    "pennationAngleAtOptimal",
];

/// The number of real-valued parameters ([`PARAM_NAMES`]).
pub const PARAM_COUNT: usize = 15;

/// The upper end of `pennationAngleAtOptimal` (pi/2 excluded: the fibre would be
/// perpendicular to the tendon; the largest double below pi/2).
pub const PENNATION_MAX: f64 = 1.5707963267948963;

/// Validates ONE parameter value by its FMU variable name (so the FMU can refuse
/// a bad value when it is set). Positive parameters must be finite and > 0;
/// `passiveC1`, `passiveC2` finite and >= 0. An unknown name is an error with
/// `name == "unknown"`. Cross-parameter conditions (LT0 > LTs in floating point)
/// are checked by [`Params::validate`].
/// Inclusive magnitude range of each parameter, in the order of [`PARAM_NAMES`]: about
/// three decades (or more) around the physiological values either way. Inside these
/// ranges every law and the FMU's outputs are finite for every finite input within
/// `LENGTH_LIMIT` / `VELOCITY_LIMIT` (tested at the corners); far outside them products
/// such as F0·JT/(LT0 - LTs)·L or kappa·(v + vmax) overflow (docs/robustness.md).
pub const PARAM_RANGES: [(f64, f64); PARAM_COUNT] = [
    (1e-3, 1e7),          // maxIsometricForce [N]
    (1e-4, 10.0),         // optimalMuscleLength [m]
    (1e-4, 10.0),         // tendonSlackLength [m]
    (1e-4, 10.0),         // tendonStrainAtMaxForce [1]
    (1e-3, 1e4),          // tendonShapeFactor [1]
    (1e-4, 1e3),          // maxContractionVelocity [m/s]
    (1e-3, 1e2),          // hillCurvature [1]
    (1e-4, 10.0),         // forceLengthCenter [m]
    (1e-5, 10.0),         // forceLengthWidth [m]
    (0.0, 1e4),           // passiveC1 [N]
    (0.0, 1e4),           // passiveC2 [1]
    (1.0, 10.0),          // eccentricForceMax [1], 1 excluded
    (1e-2, 1e2),          // eccentricShapeFactor [1]
    (0.0, 10.0),          // fiberDamping [1]
    (0.0, PENNATION_MAX), // pennationAngleAtOptimal [rad]
];

/// [`PARAM_RANGES`] as the reason of a refusal.
const PARAM_RANGE_TEXT: [&str; PARAM_COUNT] = [
    "must be in [1e-3, 1e7] N (supported magnitude range, docs/robustness.md)",
    "must be in [1e-4, 10] m (supported magnitude range, docs/robustness.md)",
    "must be in [1e-4, 10] m (supported magnitude range, docs/robustness.md)",
    "must be in [1e-4, 10] (supported magnitude range, docs/robustness.md)",
    "must be in [1e-3, 1e4] (supported magnitude range, docs/robustness.md)",
    "must be in [1e-4, 1e3] m/s (supported magnitude range, docs/robustness.md)",
    "must be in [1e-3, 100] (supported magnitude range, docs/robustness.md)",
    "must be in [1e-4, 10] m (supported magnitude range, docs/robustness.md)",
    "must be in [1e-5, 10] m (supported magnitude range, docs/robustness.md)",
    "must be in [0, 1e4] N (supported magnitude range, docs/robustness.md)",
    "must be in [0, 1e4] (supported magnitude range, docs/robustness.md)",
    "must be in (1, 10]: the lengthening plateau Fecc tau0 must exceed tau0",
    "must be in [0.01, 100] (supported range)",
    "must be in [0, 10] (in units of F0/vmax)",
    "must be in [0, pi/2) rad",
];

pub fn check_param(name: &str, value: f64) -> Result<(), ParamError> {
    let Some(&sname) = PARAM_NAMES.iter().find(|&&n| n == name) else {
        return Err(ParamError {
            name: "unknown",
            value,
            reason: "unknown parameter name",
        });
    };
    if !value.is_finite() {
        return Err(ParamError {
            name: sname,
            value,
            reason: "must be finite",
        });
    }
    if sname == "eccentricForceMax" && value <= 1.0 {
        return Err(ParamError {
            name: sname,
            value,
            reason: "must be > 1: the lengthening plateau Fecc tau0 must exceed tau0",
        });
    }
    let nonneg = matches!(
        sname,
        "passiveC1" | "passiveC2" | "fiberDamping" | "pennationAngleAtOptimal"
    );
    if nonneg {
        if value < 0.0 {
            return Err(ParamError {
                name: sname,
                value,
                reason: "must be >= 0",
            });
        }
    } else if value <= 0.0 {
        let reason = if sname == "tendonStrainAtMaxForce" {
            "must be > 0 (LT0 = LTs (1 + eps0) must exceed LTs)"
        } else {
            "must be > 0"
        };
        return Err(ParamError {
            name: sname,
            value,
            reason,
        });
    }
    let i = PARAM_NAMES.iter().position(|n| *n == sname).unwrap_or(0);
    let (lo, hi) = PARAM_RANGES[i];
    if value < lo || value > hi {
        return Err(ParamError {
            name: sname,
            value,
            reason: PARAM_RANGE_TEXT[i],
        });
    }
    Ok(())
}

impl Params {
    /// The fields in [`PARAM_NAMES`] order.
    pub fn values(&self) -> [f64; PARAM_COUNT] {
        [
            self.f0,
            self.lm_opt,
            self.lts,
            self.eps0,
            self.jt,
            self.vmax,
            self.k,
            self.mu,
            self.sigma,
            self.c1,
            self.c2,
            self.fecc,
            self.se,
            self.damping,
            self.penn0,
        ]
    }

    /// Checks every parameter ([`check_param`]) and that LT0 > LTs and
    /// beta = k vmax > 0, alpha = k F0 > 0 hold in floating point.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, value) in PARAM_NAMES.iter().zip(self.values()) {
            check_param(name, value)?;
        }
        if self.lt0() - self.lts <= 0.0 || !self.lt0().is_finite() {
            return Err(ParamError {
                name: "tendonStrainAtMaxForce",
                value: self.eps0,
                reason: "too small: LT0 = LTs (1 + eps0) must exceed LTs in floating point",
            });
        }
        if !(self.alpha() > 0.0 && self.alpha().is_finite()) {
            return Err(ParamError {
                name: "hillCurvature",
                value: self.k,
                reason: "alpha = k F0 must be finite and > 0",
            });
        }
        if !(self.beta() > 0.0 && self.beta().is_finite()) {
            return Err(ParamError {
                name: "hillCurvature",
                value: self.k,
                reason: "beta = k vmax must be finite and > 0",
            });
        }
        Ok(())
    }

    /// LT0 = LTs (1 + eps0), tendon length at F0 (4.5).
    pub fn lt0(&self) -> f64 {
        self.lts * (1.0 + self.eps0)
    }

    /// alpha = k F0 (3.39).
    pub fn alpha(&self) -> f64 {
        self.k * self.f0
    }

    /// beta = k vmax (3.40).
    pub fn beta(&self) -> f64 {
        self.k * self.vmax
    }

    /// kappa_hat = F0 / vmax (3.35).
    pub fn kappa_hat(&self) -> f64 {
        self.f0 / self.vmax
    }

    /// beta_e = beta (Fecc - 1) / (Se (1 + k)), the lengthening branch's speed constant
    /// of law 2 (docs/force-velocity.md, Eq. FV-2, with alpha = k tau0).
    pub fn beta_ecc(&self) -> f64 {
        self.beta() * (self.fecc - 1.0) / (self.se * (1.0 + self.k))
    }

    /// The parallel fibre damper's coefficient c = max(d, DAMPING_FLOOR) F0/vmax \[N s/m\]
    /// of law 2 (the floor keeps a -> 0 well posed when d = 0; docs/force-velocity.md).
    pub fn damper(&self) -> f64 {
        self.damping.max(crate::force_velocity::DAMPING_FLOOR) * self.kappa_hat()
    }

    /// The fibre's constant thickness h = LMopt sin(alpha0) \[m\] (pennation).
    pub fn thickness(&self) -> f64 {
        self.lm_opt * self.penn0.sin()
    }

    /// `minimumFiberLength` \[m\] (docs/force-velocity.md, "Geometry"), as OpenSim's
    /// Millard2012EquilibriumMuscle derives it: the largest of the active curve's lower
    /// end (here the Gaussian's 5 % point mu - sigma sqrt(2 ln 20), the thesis' LMmin of
    /// (4.3), 0.500 LMopt with the defaults; at most 0.6 LMopt, so that a Gaussian centred
    /// far from LMopt cannot forbid physiological lengths; Millard's default active curve
    /// ends at 0.4441 LMopt), the length
    /// at which the pennation angle reaches acos(0.1) (h / sin(acos 0.1)), and 0.01 LMopt.
    pub fn min_fiber_length(&self) -> f64 {
        let active = (self.mu - self.sigma * (2.0 * 20f64.ln()).sqrt()).min(0.6 * self.lm_opt);
        let pennated = self.thickness() / crate::pennation::SIN_ALPHA_MAX;
        active.max(pennated).max(0.01 * self.lm_opt)
    }
}
