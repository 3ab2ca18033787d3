//! What a muscle-set FMU carries besides the prebuilt set library: the muscle table
//! (`resources/muscles.toml`, this crate's TOML format, read and validated by the FMU at
//! instantiation), the instantiation token derived from it, and the per-muscle start
//! values of the unit's variables. The variable layout itself (HillMuscle's unit table
//! repeated per muscle, `<muscle>.<name>` at vr = 1000 (i + 1) + local) is
//! fmu_export::repeated at run time and fmu_build::repeat for the XML.

use crate::{MuscleSet, MuscleSpec};

/// The muscle table's file name inside the FMU's `resources/`.
pub const TABLE_FILE: &str = "muscles.toml";

/// FNV-1a, for an instantiation token that changes with the table (a state of another
/// set, or of the same set with other muscles, is refused).
fn fnv(text: &str) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The instantiation token of a set FMU whose `resources/muscles.toml` is `text` (a
/// GUID-shaped form of its hash).
pub fn token(text: &str) -> String {
    let h = fnv(text);
    format!(
        "{{{:08x}-{:04x}-4{:03x}-8{:03x}-{:012x}}}",
        (h >> 32) as u32,
        (h >> 16) as u16,
        (h >> 4) as u16 & 0xfff,
        h as u16 & 0xfff,
        h & 0xffff_ffff_ffff
    )
}

/// The start value of the unit variable `name` (HillMuscle's name) for muscle `m`, if
/// the set gives one (the item value for the `forceVelocityLaw` Enumeration): the
/// package tool writes it into modelDescription.xml, the set FMU applies it at
/// instantiation, so the two agree.
pub fn start_value(m: &MuscleSpec, name: &str) -> Option<f64> {
    let p = &m.params;
    Some(match name {
        "maxIsometricForce" => p.f0,
        "optimalMuscleLength" => p.lm_opt,
        "tendonSlackLength" => p.lts,
        "tendonStrainAtMaxForce" => p.eps0,
        "tendonShapeFactor" => p.jt,
        "maxContractionVelocity" => p.vmax,
        "hillCurvature" => p.k,
        "forceLengthCenter" => p.mu,
        "forceLengthWidth" => p.sigma,
        "passiveC1" => p.c1,
        "passiveC2" => p.c2,
        "eccentricForceMax" => p.fecc,
        "eccentricShapeFactor" => p.se,
        "fiberDamping" => p.damping,
        "pennationAngleAtOptimal" => p.penn0,
        "forceVelocityLaw" => p.law.value() as f64,
        "activationTimeConstant" => m.activation_time_constant,
        "deactivationTimeConstant" => m.deactivation_time_constant,
        // the muscle at its slack total length, LMopt + LTs, unless the table gives one
        "totalLength" => m.starts.get(name).copied().unwrap_or(p.lm_opt + p.lts),
        _ => return m.starts.get(name).copied(),
    })
}

/// The set's documentation fragment (well-formed HTML for documentation/index.html):
/// the per-muscle mapping report ([`crate::mapping::html_report`]).
pub fn documentation_fragment(set: &MuscleSet) -> String {
    crate::mapping::html_report(set)
}
