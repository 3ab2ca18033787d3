//! Pure constitutive laws of the HillMuscle musculotendon model: the Hill-type
//! model with an elastic tendon governed by an evolution law for the muscle
//! length (2019 Linköping master's thesis; contract: docs/model.md). No FMI, no unsafe,
//! no dependencies.
//!
//! One module per constitutive law, each with its thesis equation numbers:
//! [`params`] (Table 4.1), [`tendon`] (4.5, 4.6), [`passive`] (4.7-4.9),
//! [`mod@force_length`] (3.7), [`evolution`] (3.13, 3.26-3.40), [`rigid`] (rigid-tendon
//! mode), [`equilibrium`] (dLM/dt = 0).
//!
//! Every function returns finite values for all finite inputs and valid
//! parameters of physiological magnitude. Regularisations (all documented in
//! `docs/regularisation.md`): lengths and speeds are clamped to
//! |x| <= [`LENGTH_LIMIT`] / [`VELOCITY_LIMIT`], activation to [0, 1], exponentials
//! continued linearly beyond large arguments, the pole of (3.38) at tau = -alpha and
//! the rigid-mode pole at v = beta replaced by C1 continuations.
//!
//! ```
//! use hill_physics::*;
//! let p = Params::default();
//! p.validate().unwrap();
//! // relaxed muscle at L = LMopt + LTs: tendon just taut, LM = LMopt
//! let l = 0.14145;
//! let lm = equilibrium_muscle_length(&p, l, 0.0);
//! assert!((lm - 0.123).abs() < 1e-12);
//! // switch on: shortens at vmax (tendon force still 0)
//! let s = elastic_state(&p, lm, l, 0.0, 1.0);
//! assert!((s.lm_dot + p.vmax).abs() < 1e-12);
//! assert!((s.ft - (s.fm + s.fpe + s.fd)).abs() < 1e-12);
//! // Jacobian entries for a stiff solver
//! let (df_dlm, df_dl) = muscle_velocity_partials(&p, lm, l, 1.0);
//! assert!(df_dlm.is_finite() && df_dl.is_finite());
//! // rigid tendon, isometric, fully active: FT = F0
//! assert!((rigid_state(&p, l, 0.0, 1.0).ft - 289.0).abs() < 1e-9);
//! ```

#![forbid(unsafe_code)]

pub mod equilibrium;
pub mod evolution;
pub mod force_length;
pub mod force_velocity;
pub mod kernel;
pub mod params;
pub mod passive;
pub mod pennation;
pub mod rigid;
pub mod tendon;

pub use equilibrium::{equilibrium_muscle_length, equilibrium_residual};
pub use evolution::{
    clutch_force, clutch_force_cubic, elastic_regions, elastic_state, muscle_velocity,
    muscle_velocity_partials, regularised_denominator, Evolution, LawConsts, MuscleState, Regions,
    COMPRESSION_FRACTION,
};
pub use force_length::{force_length, force_length_and_slope, force_length_slope};
pub use force_velocity::{clutch_force_law2, fv_shape, Law2, DAMPING_FLOOR};
pub use kernel::Kernel;
pub use params::{
    check_param, ForceVelocityLaw, ParamError, Params, DEFAULT_C1, DEFAULT_C2, DEFAULT_DAMPING,
    DEFAULT_FECC, DEFAULT_SE, PARAM_COUNT, PARAM_NAMES, PARAM_RANGES, PENNATION_MAX,
};
pub use passive::{
    passive_cap_stretch, passive_energy, passive_force, passive_stiffness, PASSIVE_EXP_CAP,
    PASSIVE_LAMBDA_MAX,
};
pub use pennation::{Geometry, Pennate, FLOOR_BAND, SIN_ALPHA_MAX};
pub use rigid::{
    rigid_fiber, rigid_force_partials, rigid_regions, rigid_regions_at, rigid_state,
    rigid_state_at, rigid_tau, rigid_tau_partials, RIGID_POLE_FRACTION,
};
pub use tendon::{
    tendon_cap_strain, tendon_force, tendon_length_at_force, tendon_stiffness, TENDON_EXP_CAP,
};

/// Lengths are clamped to |x| <= LENGTH_LIMIT \[m\] (keeps every product finite).
pub const LENGTH_LIMIT: f64 = 1e30;
/// Speeds are clamped to |v| <= VELOCITY_LIMIT \[m/s\].
pub const VELOCITY_LIMIT: f64 = 1e30;

#[inline]
pub(crate) fn clamp_len(x: f64) -> f64 {
    x.clamp(-LENGTH_LIMIT, LENGTH_LIMIT)
}

#[inline]
pub(crate) fn clamp_vel(x: f64) -> f64 {
    x.clamp(-VELOCITY_LIMIT, VELOCITY_LIMIT)
}

#[inline]
pub(crate) fn clamp_act(a: f64) -> f64 {
    a.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests;
