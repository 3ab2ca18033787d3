//! A set of HillMuscle musculotendon units, read from an OpenSim model (`.osim`) or
//! from a TOML muscle table (for users without OpenSim). The input side of the
//! muscle-set FMU: this crate has no FMI code. Mapping, defaults and their sources,
//! the pennation decision and the limits: `docs/muscle-set.md`.
//!
//! ```no_run
//! let set = muscle_set::read_file("data/opensim/Gait10dof18musc/subject01.osim").unwrap();
//! for m in &set.muscles {
//!     println!("{} F0 = {} N", m.name, m.params.f0);
//! }
//! ```
#![forbid(unsafe_code)]

use std::path::Path;

pub use hill_physics::params::ForceVelocityLaw;
pub use hill_physics::Params;

pub mod curves;
mod error;
pub mod fmu;
pub mod mapping;
pub mod osim;
pub mod table;

pub use error::{Error, ErrorKind};
pub use mapping::Mapping;

/// How the readers map a source model (`--force-velocity` of the package tool).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// The force–velocity law of muscles read from an OpenSim model: by default
    /// [`ForceVelocityLaw::EccentricSaturating`] (law 2, with the source's eccentric
    /// plateau, curvature and damping); [`ForceVelocityLaw::Thesis`] keeps law 1 and
    /// leaves `eccentricForceMax`, `eccentricShapeFactor`, `fiberDamping` at their
    /// (unused) defaults. A TOML table carries its own `forceVelocityLaw`.
    pub force_velocity: ForceVelocityLaw,
    /// Leave muscles of unsupported OpenSim classes out of the set (listed as
    /// [`Skipped`]) instead of refusing the model.
    pub skip_unsupported: bool,
}

/// An element of an OpenSim model's ForceSet that the set does not carry: a muscle of an
/// unsupported class (with [`Options::skip_unsupported`]) or a force that is no muscle
/// (an actuator, a contact or limit force).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Skipped {
    /// The element's `name` attribute.
    pub name: String,
    /// Its OpenSim class (the element's tag).
    pub class: String,
    /// 1-based line in the file.
    pub line: usize,
    /// True for a muscle of an unsupported class, false for a force that is no muscle.
    pub muscle: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            force_velocity: ForceVelocityLaw::EccentricSaturating,
            skip_unsupported: false,
        }
    }
}

/// A named set of muscles (one FMU).
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleSet {
    /// The set's name: the `name` of the OpenSim `<Model>` or of the TOML table
    /// (else the file stem).
    pub name: String,
    /// The muscles, in file order. Names are unique.
    pub muscles: Vec<MuscleSpec>,
}

/// One musculotendon unit of a [`MuscleSet`].
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleSpec {
    /// The muscle's name (OpenSim `name` attribute), e.g. `soleus_r`.
    pub name: String,
    /// The HillMuscle parameters (docs/muscle-set.md, mapping table).
    pub params: Params,
    /// Activation time constant tau_act \[s\] (Thelen 2003 / Winters 1995 first-order law).
    pub activation_time_constant: f64,
    /// Deactivation time constant tau_deact \[s\].
    pub deactivation_time_constant: f64,
    /// Where the muscle came from: the OpenSim class (`Millard2012EquilibriumMuscle`,
    /// `Thelen2003Muscle`, `DeGrooteFregly2016Muscle`) or `table` for a TOML table.
    pub source_class: String,
    /// What was carried over, fitted, defaulted and dropped (docs/muscle-set.md);
    /// informative, not part of the FMU's parameters.
    pub mapping: Mapping,
    /// Start values of the unit's other per-muscle variables a TOML table gives
    /// (`tendonModel`, `activationDynamics`, `activation`, ...; HillMuscle's names,
    /// Enumerations by item value); empty for OpenSim muscles.
    pub starts: std::collections::BTreeMap<String, f64>,
}

/// sigma / LMopt of the default (brachialis) Gaussian force-length curve:
/// 0.025125 m / 0.123 m = 0.20427. `forceLengthWidth = SIGMA_PER_LMOPT * LMopt`.
pub const SIGMA_PER_LMOPT: f64 = 0.025125 / 0.123;
/// F0 * LMopt of the brachialis \[J\], the scale of the default `passiveC1`.
pub const BRACHIALIS_F0_LMOPT: f64 = 289.0 * 0.123;
/// Default Hill curvature k (brachialis, Hill 1938).
pub const DEFAULT_K: f64 = 0.25;
/// Default tendon shape factor JT (brachialis, Christensen et al. 2002).
pub const DEFAULT_JT: f64 = 3.0;
/// Default activation time constant of a TOML table \[s\] (the HillMuscle
/// `activationTimeConstant` default of the issue; equal to OpenSim's
/// Millard2012EquilibriumMuscle default).
pub const DEFAULT_ACTIVATION_TIME_CONSTANT: f64 = 0.010;
/// Default deactivation time constant of a TOML table \[s\] (as above).
pub const DEFAULT_DEACTIVATION_TIME_CONSTANT: f64 = 0.040;
/// Default maximum contraction velocity in optimal lengths per second (OpenSim's
/// `Muscle::max_contraction_velocity` default and the brachialis' 1.23 m/s / 0.123 m).
pub const DEFAULT_VMAX_PER_LMOPT: f64 = 10.0;

/// The HillMuscle parameters of a muscle given by its five muscle-specific values:
/// the brachialis defaults scaled to the muscle (docs/muscle-set.md):
/// mu = LMopt, sigma = [`SIGMA_PER_LMOPT`] LMopt, k = 0.25, JT = 3,
/// C2 = the brachialis C2 (dimensionless) and
/// C1 = brachialis C1 * (F0 LMopt) / (289 N * 0.123 m), so that FPE/F0 as a function of
/// lambda = LM/LMopt is the brachialis curve. `vmax` is in m/s. The law-2 parameters
/// (`fecc`, `se`, `damping`), `penn0` and `law` are HillMuscle's defaults.
pub fn scaled_params(f0: f64, lm_opt: f64, lts: f64, eps0: f64, vmax: f64) -> Params {
    Params {
        f0,
        lm_opt,
        lts,
        eps0,
        jt: DEFAULT_JT,
        vmax,
        k: DEFAULT_K,
        mu: lm_opt,
        sigma: SIGMA_PER_LMOPT * lm_opt,
        c1: hill_physics::params::DEFAULT_C1 * (f0 * lm_opt) / BRACHIALIS_F0_LMOPT,
        c2: hill_physics::params::DEFAULT_C2,
        ..Params::default()
    }
}

impl MuscleSpec {
    /// Checks the muscle: a non-empty name, every parameter accepted by HillMuscle
    /// ([`Params::validate`], which includes the pennation angle in [0, pi/2)), time
    /// constants finite and > 0. The error names the muscle (no line: see the readers for that).
    pub fn validate(&self) -> Result<(), ErrorKind> {
        if self.name.trim().is_empty() {
            return Err(ErrorKind::Invalid("empty muscle name".into()));
        }
        self.params.validate().map_err(ErrorKind::Param)?;
        for (what, v) in [
            ("activationTimeConstant", self.activation_time_constant),
            ("deactivationTimeConstant", self.deactivation_time_constant),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ErrorKind::NotPositive {
                    property: what.into(),
                    value: v,
                });
            }
        }
        Ok(())
    }
}

impl MuscleSet {
    /// Checks every muscle ([`MuscleSpec::validate`]), that there is at least one and
    /// that the names are unique.
    pub fn validate(&self) -> Result<(), Error> {
        if self.muscles.is_empty() {
            return Err(Error::new("", ErrorKind::NoMuscles));
        }
        for (i, m) in self.muscles.iter().enumerate() {
            m.validate()
                .map_err(|k| Error::new("", k).with_muscle(&m.name, &m.source_class))?;
            if self.muscles[..i].iter().any(|o| o.name == m.name) {
                return Err(
                    Error::new("", ErrorKind::DuplicateName).with_muscle(&m.name, &m.source_class)
                );
            }
        }
        Ok(())
    }

    /// The muscle called `name`.
    pub fn get(&self, name: &str) -> Option<&MuscleSpec> {
        self.muscles.iter().find(|m| m.name == name)
    }
}

/// Reads a muscle set from a file: `.osim` (OpenSim model, [`osim::parse`]) or `.toml`
/// (muscle table, [`table::parse`]), chosen by the extension. The default set name
/// is the file stem. OpenSim muscles get law 2 ([`Options::default`]).
pub fn read_file(path: impl AsRef<Path>) -> Result<MuscleSet, Error> {
    read_file_with(path, &Options::default())
}

/// [`read_file`] with the mapping options `opts` (they apply to `.osim` files).
pub fn read_file_with(path: impl AsRef<Path>, opts: &Options) -> Result<MuscleSet, Error> {
    read_file_listing(path, opts).map(|(set, _)| set)
}

/// [`read_file_with`], with the ForceSet elements of an OpenSim model that the set does
/// not carry (none for a TOML table).
pub fn read_file_listing(
    path: impl AsRef<Path>,
    opts: &Options,
) -> Result<(MuscleSet, Vec<Skipped>), Error> {
    let path = path.as_ref();
    let label = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::new(&label, ErrorKind::Io(e.to_string().into())))?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "muscles".into());
    match path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .as_deref()
    {
        Some("osim") | Some("xml") => osim::parse_listing(&text, &label, &stem, opts),
        Some("toml") => table::parse(&text, &label, &stem).map(|set| (set, Vec::new())),
        _ => Err(Error::new(
            &label,
            ErrorKind::Invalid("unknown file type: expected a .osim or .toml file".into()),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brachialis_maps_to_the_defaults() {
        let d = Params::default();
        let p = scaled_params(d.f0, d.lm_opt, d.lts, d.eps0, d.vmax);
        assert_eq!(p.mu, d.mu);
        assert!((p.sigma - d.sigma).abs() < 1e-15);
        assert!((p.c1 - d.c1).abs() < 1e-12);
        assert_eq!((p.c2, p.k, p.jt), (d.c2, d.k, d.jt));
    }

    #[test]
    fn scaled_passive_curve_is_the_brachialis_curve_in_units_of_f0() {
        // FPE/F0 = 2 C1 lambda/(LMopt F0) (lambda^2-1) exp(C2 (lambda^2-1)^2)
        let fpe_over_f0 = |p: &Params, lambda: f64| {
            let s = lambda * lambda - 1.0;
            2.0 * p.c1 * lambda / (p.lm_opt * p.f0) * s * (p.c2 * s * s).exp()
        };
        let b = Params::default();
        let m = scaled_params(5137.0, 0.0503, 0.25, 0.049, 0.503);
        for lambda in [1.0, 1.1, 1.3, 1.6] {
            let (x, y) = (fpe_over_f0(&b, lambda), fpe_over_f0(&m, lambda));
            assert!(
                (x - y).abs() <= 1e-14 * x.abs().max(1.0),
                "{lambda}: {x} {y}"
            );
        }
    }
}
