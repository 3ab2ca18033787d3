//! The TOML muscle table, for users without OpenSim: one `[[muscle]]` table per
//! muscle with the HillMuscle parameter names of `modelDescription/HillMuscle.toml`
//! (`forceVelocityLaw` as its item value, 1 or 2; `pennationAngleAtOptimal`) plus
//! `activationTimeConstant`, `deactivationTimeConstant` and the optional, informative
//! `sourceClass`. Unknown keys are refused by name.
//!
//! ```toml
//! name = "arm"                      # optional, default: the file stem
//!
//! [[muscle]]
//! name = "brachialis"
//! maxIsometricForce = 289.0         # required [N]
//! optimalMuscleLength = 0.123       # required [m]
//! tendonSlackLength = 0.01845       # required [m]
//! tendonStrainAtMaxForce = 0.053    # optional, the other keys too (defaults:
//! activationTimeConstant = 0.010    #   docs/muscle-set.md, "TOML muscle table")
//! ```

use serde::{Deserialize, Serialize};
use toml::Spanned;

use crate::error::line_of;
use hill_physics::params::ForceVelocityLaw;

use crate::{
    scaled_params, Error, ErrorKind, Mapping, MuscleSet, MuscleSpec,
    DEFAULT_ACTIVATION_TIME_CONSTANT, DEFAULT_DEACTIVATION_TIME_CONSTANT, DEFAULT_VMAX_PER_LMOPT,
};

/// `sourceClass` of a muscle read from a table without that key.
pub const TABLE_CLASS: &str = "table";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TableIn {
    name: Option<String>,
    #[serde(default)]
    muscle: Vec<Spanned<MuscleIn>>,
}

type Num = Option<Spanned<f64>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
struct MuscleIn {
    name: Spanned<String>,
    max_isometric_force: Num,
    optimal_muscle_length: Num,
    tendon_slack_length: Num,
    tendon_strain_at_max_force: Num,
    tendon_shape_factor: Num,
    max_contraction_velocity: Num,
    hill_curvature: Num,
    force_length_center: Num,
    force_length_width: Num,
    #[serde(rename = "passiveC1")]
    passive_c1: Num,
    #[serde(rename = "passiveC2")]
    passive_c2: Num,
    force_velocity_law: Option<Spanned<i64>>,
    eccentric_force_max: Num,
    eccentric_shape_factor: Num,
    fiber_damping: Num,
    activation_time_constant: Num,
    deactivation_time_constant: Num,
    pennation_angle_at_optimal: Num,
    source_class: Option<String>,
    // the unit's other per-muscle variables: start values (MuscleSpec::starts)
    tendon_model: Option<Spanned<i64>>,
    activation_dynamics: Option<Spanned<i64>>,
    initialization: Option<Spanned<i64>>,
    rigid_tendon_length: Option<Spanned<i64>>,
    clutch_law: Option<Spanned<i64>>,
    initial_tendon_force: Num,
    total_length: Num,
    total_length_rate: Num,
    activation: Num,
    excitation: Num,
}

/// The Enumeration keys among [`MuscleIn`]'s start values (written as integers).
pub const START_ENUMS: [&str; 5] = [
    "tendonModel",
    "activationDynamics",
    "initialization",
    "rigidTendonLength",
    "clutchLaw",
];

impl MuscleIn {
    /// The start values of the unit's other variables given for this muscle.
    fn starts(&self) -> std::collections::BTreeMap<String, f64> {
        let ints = [
            &self.tendon_model,
            &self.activation_dynamics,
            &self.initialization,
            &self.rigid_tendon_length,
            &self.clutch_law,
        ];
        let floats = [
            ("initialTendonForce", &self.initial_tendon_force),
            ("totalLength", &self.total_length),
            ("totalLengthRate", &self.total_length_rate),
            ("activation", &self.activation),
            ("excitation", &self.excitation),
        ];
        let i = START_ENUMS
            .iter()
            .zip(ints)
            .filter_map(|(k, v)| v.as_ref().map(|v| (k.to_string(), *v.get_ref() as f64)));
        let f = floats
            .into_iter()
            .filter_map(|(k, v)| v.as_ref().map(|v| (k.to_string(), *v.get_ref())));
        i.chain(f).collect()
    }
}

#[derive(Serialize)]
struct TableOut<'a> {
    name: &'a str,
    muscle: Vec<MuscleOut<'a>>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct MuscleOut<'a> {
    name: &'a str,
    max_isometric_force: f64,
    optimal_muscle_length: f64,
    tendon_slack_length: f64,
    tendon_strain_at_max_force: f64,
    tendon_shape_factor: f64,
    max_contraction_velocity: f64,
    hill_curvature: f64,
    force_length_center: f64,
    force_length_width: f64,
    #[serde(rename = "passiveC1")]
    passive_c1: f64,
    #[serde(rename = "passiveC2")]
    passive_c2: f64,
    force_velocity_law: i64,
    eccentric_force_max: f64,
    eccentric_shape_factor: f64,
    fiber_damping: f64,
    activation_time_constant: f64,
    deactivation_time_constant: f64,
    pennation_angle_at_optimal: f64,
    source_class: &'a str,
    #[serde(flatten)]
    starts: std::collections::BTreeMap<&'a str, toml::Value>,
}

/// Parses a TOML muscle table. `source` names the file in errors; the set's name is
/// the top-level `name`, else `default_name`.
///
/// Required per muscle: `name`, `maxIsometricForce`, `optimalMuscleLength`,
/// `tendonSlackLength`. Every other key defaults as for an OpenSim muscle
/// ([`scaled_params`]), with `tendonStrainAtMaxForce` = 0.053 (HillMuscle's default),
/// `maxContractionVelocity` = 10 LMopt/s, time constants 0.010 s / 0.040 s, no
/// pennation, and HillMuscle's defaults of `forceVelocityLaw` (1, thesis),
/// `eccentricForceMax`, `eccentricShapeFactor`, `fiberDamping`.
pub fn parse(text: &str, source: &str, default_name: &str) -> Result<MuscleSet, Error> {
    let table: TableIn = toml::from_str(text).map_err(|e| {
        let msg = e.message().to_string();
        let kind = match msg
            .strip_prefix("unknown field `")
            .and_then(|r| r.split('`').next())
        {
            Some(key) => ErrorKind::UnknownKey(key.into()),
            None => match e.span().and_then(|span| key_at(text, span.start)) {
                Some(key) => ErrorKind::Toml(format!("{msg} (key `{key}`)").into()),
                None => ErrorKind::Toml(msg.into()),
            },
        };
        let err = Error::new(source, kind);
        match e.span() {
            Some(span) => err.at_line(line_of(text, span.start)),
            None => err,
        }
    })?;
    let mut muscles: Vec<MuscleSpec> = Vec::new();
    // lines by binary search and names by hash: a table of 10,000 muscles reads in O(N)
    let newlines: Vec<usize> = text
        .bytes()
        .enumerate()
        .filter(|(_, b)| *b == b'\n')
        .map(|(i, _)| i)
        .collect();
    let line_of = |pos: usize| newlines.partition_point(|&p| p < pos) + 1;
    let mut seen = std::collections::HashSet::new();
    for entry in &table.muscle {
        let m = entry.get_ref();
        let name = m.name.get_ref().clone();
        let class = m.source_class.clone().unwrap_or_else(|| TABLE_CLASS.into());
        let line = line_of(m.name.span().start);
        let fail = |kind: ErrorKind, line: usize| {
            Error::new(source, kind)
                .at_line(line)
                .with_muscle(&name, &class)
        };
        if !seen.insert(name.clone()) {
            return Err(fail(ErrorKind::DuplicateName, line));
        }
        // The value of `key`, or `default` (None: required), checked finite and
        // > 0 (>= 0 where `nonneg`).
        let value = |v: &Num, key: &str, default: Option<f64>, nonneg: bool| match v {
            None => default.ok_or_else(|| fail(ErrorKind::Missing(key.into()), line)),
            Some(s) => {
                let x = *s.get_ref();
                let ok = x.is_finite() && (x > 0.0 || (nonneg && x == 0.0));
                if ok {
                    Ok(x)
                } else if nonneg {
                    Err(fail(
                        ErrorKind::Invalid(format!("{key} = {x} must be finite and >= 0").into()),
                        line_of(s.span().start),
                    ))
                } else {
                    Err(fail(
                        ErrorKind::NotPositive {
                            property: key.into(),
                            value: x,
                        },
                        line_of(s.span().start),
                    ))
                }
            }
        };
        let f0 = value(&m.max_isometric_force, "maxIsometricForce", None, false)?;
        let lm_opt = value(&m.optimal_muscle_length, "optimalMuscleLength", None, false)?;
        let lts = value(&m.tendon_slack_length, "tendonSlackLength", None, false)?;
        let d = scaled_params(
            f0,
            lm_opt,
            lts,
            hill_physics::Params::default().eps0,
            DEFAULT_VMAX_PER_LMOPT * lm_opt,
        );
        let mut p = d;
        p.eps0 = value(
            &m.tendon_strain_at_max_force,
            "tendonStrainAtMaxForce",
            Some(d.eps0),
            false,
        )?;
        p.jt = value(
            &m.tendon_shape_factor,
            "tendonShapeFactor",
            Some(d.jt),
            false,
        )?;
        p.vmax = value(
            &m.max_contraction_velocity,
            "maxContractionVelocity",
            Some(d.vmax),
            false,
        )?;
        p.k = value(&m.hill_curvature, "hillCurvature", Some(d.k), false)?;
        p.mu = value(
            &m.force_length_center,
            "forceLengthCenter",
            Some(d.mu),
            false,
        )?;
        p.sigma = value(
            &m.force_length_width,
            "forceLengthWidth",
            Some(d.sigma),
            false,
        )?;
        p.c1 = value(&m.passive_c1, "passiveC1", Some(d.c1), true)?;
        p.c2 = value(&m.passive_c2, "passiveC2", Some(d.c2), true)?;
        p.fecc = value(
            &m.eccentric_force_max,
            "eccentricForceMax",
            Some(d.fecc),
            false,
        )?;
        p.se = value(
            &m.eccentric_shape_factor,
            "eccentricShapeFactor",
            Some(d.se),
            false,
        )?;
        p.damping = value(&m.fiber_damping, "fiberDamping", Some(d.damping), true)?;
        p.penn0 = value(
            &m.pennation_angle_at_optimal,
            "pennationAngleAtOptimal",
            Some(0.0),
            true,
        )?;
        if let Some(law) = &m.force_velocity_law {
            p.law = ForceVelocityLaw::from_i64(*law.get_ref()).ok_or_else(|| {
                fail(
                    ErrorKind::Invalid(
                        format!(
                            "forceVelocityLaw = {} must be 1 (thesis) or 2 (eccentricSaturating)",
                            law.get_ref()
                        )
                        .into(),
                    ),
                    line_of(law.span().start),
                )
            })?;
        }
        // The table's own values are taken as they are: the report lists the keys given.
        let mut mapping = Mapping::default();
        for (key, v) in [
            ("maxIsometricForce", &m.max_isometric_force),
            ("optimalMuscleLength", &m.optimal_muscle_length),
            ("tendonSlackLength", &m.tendon_slack_length),
            ("tendonStrainAtMaxForce", &m.tendon_strain_at_max_force),
            ("tendonShapeFactor", &m.tendon_shape_factor),
            ("maxContractionVelocity", &m.max_contraction_velocity),
            ("hillCurvature", &m.hill_curvature),
            ("forceLengthCenter", &m.force_length_center),
            ("forceLengthWidth", &m.force_length_width),
            ("passiveC1", &m.passive_c1),
            ("passiveC2", &m.passive_c2),
            ("eccentricForceMax", &m.eccentric_force_max),
            ("eccentricShapeFactor", &m.eccentric_shape_factor),
            ("fiberDamping", &m.fiber_damping),
            ("pennationAngleAtOptimal", &m.pennation_angle_at_optimal),
            ("activationTimeConstant", &m.activation_time_constant),
            ("deactivationTimeConstant", &m.deactivation_time_constant),
        ] {
            if let Some(x) = v {
                mapping.carry(key, key, *x.get_ref());
            }
        }
        if let Some(law) = &m.force_velocity_law {
            mapping.carry(
                "forceVelocityLaw",
                "forceVelocityLaw",
                *law.get_ref() as f64,
            );
        }
        let spec = MuscleSpec {
            name: name.clone(),
            params: p,
            activation_time_constant: value(
                &m.activation_time_constant,
                "activationTimeConstant",
                Some(DEFAULT_ACTIVATION_TIME_CONSTANT),
                false,
            )?,
            deactivation_time_constant: value(
                &m.deactivation_time_constant,
                "deactivationTimeConstant",
                Some(DEFAULT_DEACTIVATION_TIME_CONSTANT),
                false,
            )?,
            source_class: class.clone(),
            mapping,
            starts: m.starts(),
        };
        spec.validate().map_err(|k| fail(k, line))?;
        muscles.push(spec);
    }
    if muscles.is_empty() {
        return Err(Error::new(source, ErrorKind::NoMuscles));
    }
    let name = table
        .name
        .filter(|n| !n.trim().is_empty())
        .unwrap_or_else(|| default_name.to_string());
    Ok(MuscleSet { name, muscles })
}

/// The bare key of the `key = value` line holding byte `pos`, if the line is one.
fn key_at(text: &str, pos: usize) -> Option<&str> {
    let pos = pos.min(text.len());
    let start = text[..pos].rfind('\n').map_or(0, |i| i + 1);
    let line = &text[start..];
    let line = &line[..line.find('\n').unwrap_or(line.len())];
    let (key, _) = line.split_once('=')?;
    let key = key.trim();
    let bare = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    bare.then_some(key)
}

/// Writes `set` as a TOML muscle table with every key, so that [`parse`] gives the
/// same set back (floats are written in the shortest form that reads back exactly).
pub fn to_string(set: &MuscleSet) -> String {
    let out = TableOut {
        name: &set.name,
        muscle: set
            .muscles
            .iter()
            .map(|m| {
                let p = &m.params;
                MuscleOut {
                    name: &m.name,
                    max_isometric_force: p.f0,
                    optimal_muscle_length: p.lm_opt,
                    tendon_slack_length: p.lts,
                    tendon_strain_at_max_force: p.eps0,
                    tendon_shape_factor: p.jt,
                    max_contraction_velocity: p.vmax,
                    hill_curvature: p.k,
                    force_length_center: p.mu,
                    force_length_width: p.sigma,
                    passive_c1: p.c1,
                    passive_c2: p.c2,
                    force_velocity_law: p.law.value(),
                    eccentric_force_max: p.fecc,
                    eccentric_shape_factor: p.se,
                    fiber_damping: p.damping,
                    activation_time_constant: m.activation_time_constant,
                    deactivation_time_constant: m.deactivation_time_constant,
                    pennation_angle_at_optimal: p.penn0,
                    source_class: &m.source_class,
                    starts: m
                        .starts
                        .iter()
                        .map(|(k, &v)| {
                            let v = match START_ENUMS.contains(&k.as_str()) {
                                true => toml::Value::Integer(v as i64),
                                false => toml::Value::Float(v),
                            };
                            (k.as_str(), v)
                        })
                        .collect(),
                }
            })
            .collect(),
    };
    let body = toml::to_string(&out).expect("a muscle table always serialises");
    format!("# HillMuscle muscle table (docs/muscle-set.md). Units: N, m, m/s, J, s, rad.\n{body}")
}

/// Writes `set` to `path` as a TOML muscle table ([`to_string`]).
pub fn write_file(set: &MuscleSet, path: impl AsRef<std::path::Path>) -> std::io::Result<()> {
    std::fs::write(path, to_string(set))
}
