//! Reader of the muscles of an OpenSim model file (`.osim`, XML): the
//! `Thelen2003Muscle`, `Millard2012EquilibriumMuscle` and `DeGrooteFregly2016Muscle`
//! elements under `<Model>/<ForceSet>/<objects>`. Mapping and defaults:
//! docs/muscle-set.md.

use quick_xml::events::Event;
use quick_xml::Reader;

use hill_physics::params::{ForceVelocityLaw, DEFAULT_DAMPING, DEFAULT_FECC, DEFAULT_SE};

use crate::curves::{self, MillardForceVelocity, MILLARD_FV_PROPERTIES};
use crate::error::line_of;
use crate::{scaled_params, Error, ErrorKind, Mapping, MuscleSet, MuscleSpec, Options, Skipped};

/// OpenSim's defaults (opensim-core `constructProperties()` of each class, cited in
/// docs/muscle-set.md), used when a property is absent from the file.
pub mod defaults {
    /// `Muscle::max_contraction_velocity` \[optimal lengths / s\].
    pub const MAX_CONTRACTION_VELOCITY: f64 = 10.0;
    /// `Muscle::pennation_angle_at_optimal` \[rad\].
    pub const PENNATION_ANGLE_AT_OPTIMAL: f64 = 0.0;
    /// `Thelen2003Muscle::FmaxTendonStrain` (OpenSim 3.0 and later; 0.033 before).
    pub const THELEN_FMAX_TENDON_STRAIN: f64 = 0.04;
    /// `Thelen2003Muscle::activation_time_constant` \[s\].
    pub const THELEN_ACTIVATION: f64 = 0.015;
    /// `Thelen2003Muscle::deactivation_time_constant` \[s\].
    pub const THELEN_DEACTIVATION: f64 = 0.050;
    /// `TendonForceLengthCurve::strain_at_one_norm_force` (Millard2012).
    pub const MILLARD_TENDON_STRAIN: f64 = 0.049;
    /// `Millard2012EquilibriumMuscle::activation_time_constant` and
    /// `MuscleFirstOrderActivationDynamicModel::activation_time_constant` \[s\].
    pub const MILLARD_ACTIVATION: f64 = 0.010;
    /// As [`MILLARD_ACTIVATION`], deactivation \[s\].
    pub const MILLARD_DEACTIVATION: f64 = 0.040;
    /// `DeGrooteFregly2016Muscle::tendon_strain_at_one_norm_force`.
    pub const DEGROOTE_TENDON_STRAIN: f64 = 0.049;
    /// `DeGrooteFregly2016Muscle::activation_time_constant` \[s\].
    pub const DEGROOTE_ACTIVATION: f64 = 0.015;
    /// `DeGrooteFregly2016Muscle::deactivation_time_constant` \[s\].
    pub const DEGROOTE_DEACTIVATION: f64 = 0.060;
    /// `Thelen2003Muscle::Flen`, the lengthening force plateau (OpenSim 3.0 and later;
    /// 1.8, Thelen 2003's value, before).
    pub const THELEN_FLEN: f64 = 1.4;
    /// `Thelen2003Muscle::Af`, the force–velocity shape factor.
    pub const THELEN_AF: f64 = 0.25;
    /// `Thelen2003Muscle::KshapeActive`, gamma of fL = exp(-(l - 1)^2 / gamma).
    pub const THELEN_KSHAPE_ACTIVE: f64 = 0.45;
    /// `Thelen2003Muscle::KshapePassive`.
    pub const THELEN_KSHAPE_PASSIVE: f64 = 5.0;
    /// `Thelen2003Muscle::FmaxMuscleStrain`.
    pub const THELEN_FMAX_MUSCLE_STRAIN: f64 = 0.6;
    /// `Thelen2003Muscle::fv_linear_extrap_threshold`.
    pub const THELEN_FV_EXTRAP: f64 = 0.95;
    /// `Millard2012EquilibriumMuscle::fiber_damping` \[F0 / (LMopt vmax)\].
    pub const MILLARD_FIBER_DAMPING: f64 = 0.1;
    /// `DeGrooteFregly2016Muscle::fiber_damping`.
    pub const DEGROOTE_FIBER_DAMPING: f64 = 0.01;
    /// `DeGrooteFregly2016Muscle::active_force_width_scale`.
    pub const DEGROOTE_WIDTH_SCALE: f64 = 1.0;
    /// `DeGrooteFregly2016Muscle::passive_fiber_strain_at_one_norm_force`.
    pub const DEGROOTE_PASSIVE_STRAIN: f64 = 0.6;
}

/// The supported OpenSim muscle classes.
pub const SUPPORTED_CLASSES: [&str; 3] = [
    "Thelen2003Muscle",
    "Millard2012EquilibriumMuscle",
    "DeGrooteFregly2016Muscle",
];

/// An XML element: tag, `name` attribute, byte offset of its `<`, text, children.
#[derive(Debug)]
struct Node {
    tag: String,
    name: Option<String>,
    pos: usize,
    text: String,
    children: Vec<Node>,
}

impl Node {
    fn new(tag: String, name: Option<String>, pos: usize) -> Self {
        Node {
            tag,
            name,
            pos,
            text: String::new(),
            children: Vec::new(),
        }
    }

    fn child(&self, tag: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.tag == tag)
    }
}

/// Builds the element tree; a malformed document gives (byte offset, message).
fn parse_tree(text: &str) -> Result<Node, (usize, String)> {
    let mut reader = Reader::from_str(text);
    reader.config_mut().trim_text(true);
    let mut stack = vec![Node::new("#document".into(), None, 0)];
    let start_of = |after: usize| text[..after].rfind('<').unwrap_or(0);
    loop {
        let event = reader
            .read_event()
            .map_err(|e| (reader.error_position() as usize, e.to_string()))?;
        let after = reader.buffer_position() as usize;
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let empty = matches!(event, Event::Empty(_));
                let tag = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                let pos = start_of(after);
                let name = match e.try_get_attribute("name") {
                    Ok(Some(a)) => Some(
                        a.unescape_value()
                            .map_err(|err| (pos, err.to_string()))?
                            .into_owned(),
                    ),
                    Ok(None) => None,
                    Err(err) => return Err((pos, err.to_string())),
                };
                let node = Node::new(tag, name, pos);
                if empty {
                    stack.last_mut().expect("document node").children.push(node);
                } else {
                    stack.push(node);
                }
            }
            Event::End(_) => {
                let node = stack.pop().expect("quick-xml checks end names");
                match stack.last_mut() {
                    Some(parent) => parent.children.push(node),
                    None => return Err((start_of(after), "unexpected end tag".into())),
                }
            }
            Event::Text(t) => {
                let s = t
                    .unescape()
                    .map_err(|err| (after.saturating_sub(t.len()), err.to_string()))?;
                stack.last_mut().expect("document node").text.push_str(&s);
            }
            Event::CData(c) => {
                let s = String::from_utf8_lossy(&c).into_owned();
                stack.last_mut().expect("document node").text.push_str(&s);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if stack.len() > 1 {
        let open = stack.last().expect("len > 1");
        return Err((
            open.pos,
            format!("element <{}> is never closed (end of file)", open.tag),
        ));
    }
    let doc = stack.pop().expect("document node");
    if doc.children.is_empty() {
        return Err((0, "no root element".into()));
    }
    Ok(doc)
}

/// Parses the muscles of an OpenSim model. `source` names the file in errors;
/// the set's name is the `<Model name=...>` attribute, else `default_name`.
///
/// Forces in the ForceSet that are no muscle (an element whose name does not contain
/// `Muscle`, e.g. `CoordinateLimitForce`, `McKibbenActuator`) are not in the set; muscles
/// of other classes are an error naming all of them, as is a file without muscles. The
/// muscles get law 2 ([`Options::default`]).
pub fn parse(text: &str, source: &str, default_name: &str) -> Result<MuscleSet, Error> {
    parse_with(text, source, default_name, &Options::default())
}

/// [`parse`] with the mapping options `opts` (the force–velocity law).
pub fn parse_with(
    text: &str,
    source: &str,
    default_name: &str,
    opts: &Options,
) -> Result<MuscleSet, Error> {
    parse_listing(text, source, default_name, opts).map(|(set, _)| set)
}

/// The `<objects>` of the model's `<ForceSet>`.
fn force_objects<'a>(
    doc: &'a Node,
    err: &dyn Fn(ErrorKind, usize) -> Error,
) -> Result<(&'a Node, Option<String>), Error> {
    let root = &doc.children[0];
    let model = if root.tag == "Model" {
        root
    } else {
        root.child("Model")
            .ok_or_else(|| err(ErrorKind::MissingElement("Model".into()), root.pos))?
    };
    let force_set = model
        .child("ForceSet")
        .ok_or_else(|| err(ErrorKind::MissingElement("ForceSet".into()), model.pos))?;
    let objects = force_set
        .child("objects")
        .ok_or_else(|| err(ErrorKind::MissingElement("objects".into()), force_set.pos))?;
    Ok((objects, model.name.clone()))
}

/// [`parse_with`], with the ForceSet elements the set does not carry: the forces that are
/// no muscle, and (with `opts.skip_unsupported`) the muscles of unsupported classes.
pub fn parse_listing(
    text: &str,
    source: &str,
    default_name: &str,
    opts: &Options,
) -> Result<(MuscleSet, Vec<Skipped>), Error> {
    let err = |kind: ErrorKind, pos: usize| Error::new(source, kind).at_line(line_of(text, pos));
    let doc = parse_tree(text).map_err(|(pos, msg)| err(ErrorKind::Xml(msg.into()), pos))?;
    let (objects, model_name) = force_objects(&doc, &err)?;
    let mut muscles: Vec<MuscleSpec> = Vec::new();
    let mut skipped = Vec::new();
    for el in &objects.children {
        let line = line_of(text, el.pos);
        let name = el.name.clone().unwrap_or_default();
        let supported = SUPPORTED_CLASSES.contains(&el.tag.as_str());
        if !supported {
            let muscle = el.tag.contains("Muscle");
            let (class, line) = (el.tag.clone(), line);
            skipped.push(Skipped {
                name,
                class,
                line,
                muscle,
            });
            continue;
        }
        let here = |kind: ErrorKind| {
            Error::new(source, kind)
                .at_line(line)
                .with_muscle(&name, &el.tag)
        };
        if name.trim().is_empty() {
            return Err(here(ErrorKind::Invalid(
                "muscle without a name attribute".into(),
            )));
        }
        if muscles.iter().any(|m| m.name == name) {
            return Err(here(ErrorKind::DuplicateName));
        }
        let spec = read_muscle(el, &name, text, source, opts)?;
        spec.validate().map_err(here)?;
        muscles.push(spec);
    }
    let unsupported: Vec<&Skipped> = skipped.iter().filter(|s| s.muscle).collect();
    if let ([one], false) = (unsupported.as_slice(), opts.skip_unsupported) {
        let kind = ErrorKind::UnsupportedClass(one.class.as_str().into());
        return Err(Error::new(source, kind)
            .at_line(one.line)
            .with_muscle(&one.name, &one.class));
    }
    if !unsupported.is_empty() && !opts.skip_unsupported {
        let list: Vec<String> = unsupported
            .iter()
            .map(|s| format!("{} ({}, line {})", s.name, s.class, s.line))
            .collect();
        let kind = ErrorKind::UnsupportedClasses(list.join(", ").into());
        return Err(Error::new(source, kind).at_line(unsupported[0].line));
    }
    if muscles.is_empty() {
        return Err(err(ErrorKind::NoMuscles, objects.pos));
    }
    let name = model_name
        .filter(|n| !n.trim().is_empty())
        .unwrap_or_else(|| default_name.to_string());
    Ok((MuscleSet { name, muscles }, skipped))
}

/// `[source] (OpenSim default)` when the value is OpenSim's default, else `source`.
fn label(source: &str, given: bool) -> String {
    if given {
        source.to_string()
    } else {
        format!("{source} (OpenSim default)")
    }
}

/// Reads one muscle element of a supported class and maps it (docs/muscle-set.md,
/// section 1), recording what was carried over, fitted, defaulted and dropped.
fn read_muscle(
    el: &Node,
    name: &str,
    text: &str,
    source: &str,
    opts: &Options,
) -> Result<MuscleSpec, Error> {
    let class = el.tag.as_str();
    let fail = |kind: ErrorKind, pos: usize| {
        Error::new(source, kind)
            .at_line(line_of(text, pos))
            .with_muscle(name, class)
    };
    // The number of child `tag` of `parent`, if present: finite and > 0 (>= 0 where
    // `nonneg`).
    let get = |parent: &Node, tag: &str, nonneg: bool| -> Result<Option<f64>, Error> {
        let Some(node) = parent.child(tag) else {
            return Ok(None);
        };
        let s = node.text.trim();
        let v: f64 = s.parse().map_err(|_| {
            fail(
                ErrorKind::NotANumber {
                    property: tag.into(),
                    text: s.into(),
                },
                node.pos,
            )
        })?;
        let pennation = tag == "pennation_angle_at_optimal";
        let ok = v.is_finite()
            && if nonneg || pennation {
                v >= 0.0
            } else {
                v > 0.0
            };
        if !ok {
            return Err(fail(
                if pennation {
                    ErrorKind::Invalid(format!("<{tag}> = {v} must be in [0, pi/2) rad").into())
                } else if nonneg {
                    ErrorKind::Invalid(format!("<{tag}> = {v} must be finite and >= 0").into())
                } else {
                    ErrorKind::NotPositive {
                        property: format!("<{tag}>").into(),
                        value: v,
                    }
                },
                node.pos,
            ));
        }
        Ok(Some(v))
    };
    let required = |tag: &str| -> Result<f64, Error> {
        get(el, tag, false)?.ok_or_else(|| fail(ErrorKind::Missing(tag.into()), el.pos))
    };
    // The value of `tag` in `parent` or OpenSim's `default`, with its report label.
    let or_default = |parent: Option<&Node>,
                      tag: &str,
                      default: f64,
                      nonneg: bool|
     -> Result<(f64, String), Error> {
        let given = match parent {
            Some(p) => get(p, tag, nonneg)?,
            None => None,
        };
        Ok((given.unwrap_or(default), label(tag, given.is_some())))
    };

    use defaults::*;
    let mut map = Mapping::default();
    let f0 = required("max_isometric_force")?;
    let lm_opt = required("optimal_fiber_length")?;
    let lts = required("tendon_slack_length")?;
    let (vmax_norm, vmax_src) = or_default(
        Some(el),
        "max_contraction_velocity",
        MAX_CONTRACTION_VELOCITY,
        false,
    )?;
    let (alpha0, alpha0_src) = or_default(
        Some(el),
        "pennation_angle_at_optimal",
        PENNATION_ANGLE_AT_OPTIMAL,
        true,
    )?;
    let ((eps0, eps0_src), (tau_act, act_src), (tau_deact, deact_src)) = match class {
        "Thelen2003Muscle" => (
            or_default(
                Some(el),
                "FmaxTendonStrain",
                THELEN_FMAX_TENDON_STRAIN,
                false,
            )?,
            or_default(
                Some(el),
                "activation_time_constant",
                THELEN_ACTIVATION,
                false,
            )?,
            or_default(
                Some(el),
                "deactivation_time_constant",
                THELEN_DEACTIVATION,
                false,
            )?,
        ),
        "Millard2012EquilibriumMuscle" => {
            let (eps0, src) = or_default(
                el.child("TendonForceLengthCurve"),
                "strain_at_one_norm_force",
                MILLARD_TENDON_STRAIN,
                false,
            )?;
            // OpenSim 4 writes the time constants on the muscle; files of OpenSim
            // 3.x have them in a MuscleFirstOrderActivationDynamicModel child.
            let model = el.child("MuscleFirstOrderActivationDynamicModel");
            let tau = |tag: &str, default: f64| match (el.child(tag), model) {
                (None, Some(m)) => or_default(Some(m), tag, default, false),
                _ => or_default(Some(el), tag, default, false),
            };
            (
                (eps0, format!("TendonForceLengthCurve/{src}")),
                tau("activation_time_constant", MILLARD_ACTIVATION)?,
                tau("deactivation_time_constant", MILLARD_DEACTIVATION)?,
            )
        }
        "DeGrooteFregly2016Muscle" => (
            or_default(
                Some(el),
                "tendon_strain_at_one_norm_force",
                DEGROOTE_TENDON_STRAIN,
                false,
            )?,
            or_default(
                Some(el),
                "activation_time_constant",
                DEGROOTE_ACTIVATION,
                false,
            )?,
            or_default(
                Some(el),
                "deactivation_time_constant",
                DEGROOTE_DEACTIVATION,
                false,
            )?,
        ),
        _ => unreachable!("checked against SUPPORTED_CLASSES"),
    };
    let mut p = scaled_params(f0, lm_opt, lts, eps0, vmax_norm * lm_opt);
    p.penn0 = alpha0;
    p.law = opts.force_velocity;
    let law2 = opts.force_velocity == ForceVelocityLaw::EccentricSaturating;
    map.carry("maxIsometricForce", "max_isometric_force", f0);
    map.carry("optimalMuscleLength", "optimal_fiber_length", lm_opt);
    map.carry("tendonSlackLength", "tendon_slack_length", lts);
    map.carry(
        "maxContractionVelocity",
        format!("{vmax_src} x optimal_fiber_length"),
        p.vmax,
    );
    map.carry("tendonStrainAtMaxForce", eps0_src, eps0);
    map.carry("activationTimeConstant", act_src, tau_act);
    map.carry("deactivationTimeConstant", deact_src, tau_deact);
    map.carry("pennationAngleAtOptimal", alpha0_src, alpha0);
    let thesis_note = "unused: forceVelocityLaw = thesis";
    let width_default = "brachialis ratio 0.20427 LMopt";

    match class {
        "Thelen2003Muscle" => {
            let (flen, flen_src) = or_default(Some(el), "Flen", THELEN_FLEN, false)?;
            let (af, af_src) = or_default(Some(el), "Af", THELEN_AF, false)?;
            let (gamma, gamma_src) =
                or_default(Some(el), "KshapeActive", THELEN_KSHAPE_ACTIVE, false)?;
            // Thelen 2003 Eq. 6 solved for F is (3.38) with alpha = Af a fL F0 and
            // beta = Af vmax: k = Af exactly.
            p.k = af;
            map.carry("hillCurvature", format!("{af_src}; Eq. 6: k = Af"), af);
            // exp(-(l - 1)^2 / gamma) = exp(-(LM - LMopt)^2 / (2 sigma^2)).
            p.sigma = lm_opt * (0.5 * gamma).sqrt();
            map.carry(
                "forceLengthWidth",
                format!("{gamma_src}={gamma}; sigma = LMopt sqrt(gamma/2)"),
                p.sigma,
            );
            if law2 {
                p.fecc = flen;
                map.carry("eccentricForceMax", flen_src, flen);
                p.se = DEFAULT_SE;
                map.carry(
                    "eccentricShapeFactor",
                    "Eq. 6 lengthening b = (2 + 2/Af)(a fL Flen - F)/(Flen - 1)",
                    DEFAULT_SE,
                );
                p.damping = DEFAULT_DAMPING;
                map.default_to(
                    "fiberDamping",
                    DEFAULT_DAMPING,
                    "Thelen2003Muscle has no fibre damping",
                );
            } else {
                map.drop(format!("{flen_src}={flen}"), thesis_note);
            }
            let (kp, kp_src) = or_default(Some(el), "KshapePassive", THELEN_KSHAPE_PASSIVE, false)?;
            let (fm, fm_src) = or_default(
                Some(el),
                "FmaxMuscleStrain",
                THELEN_FMAX_MUSCLE_STRAIN,
                false,
            )?;
            map.drop(
                format!("{kp_src}={kp}, {fm_src}={fm}"),
                "passive curve: the brachialis' Holzapfel fit to Thelen's 5, 0.6, scaled",
            );
            let (th, th_src) = or_default(
                Some(el),
                "fv_linear_extrap_threshold",
                THELEN_FV_EXTRAP,
                false,
            )?;
            map.drop(
                format!("{th_src}={th}"),
                "the lengthening branch is the hyperbola throughout",
            );
            map.drop(
                "Eq. 6 vmax (0.25 + 0.75 a)",
                "HillMuscle's vmax does not depend on activation",
            );
        }
        "Millard2012EquilibriumMuscle" => {
            let fv_node = el.child("ForceVelocityCurve");
            let d = MillardForceVelocity::default().values();
            let mut v = [0.0; 8];
            let mut given = [false; 8];
            for (i, tag) in MILLARD_FV_PROPERTIES.iter().enumerate() {
                let x = match fv_node {
                    Some(n) => get(n, tag, true)?,
                    None => None,
                };
                v[i] = x.unwrap_or(d[i]);
                given[i] = x.is_some();
            }
            let fv = MillardForceVelocity::from_values(v);
            fv.check().map_err(|why| {
                fail(
                    ErrorKind::Invalid(format!("ForceVelocityCurve: {why}").into()),
                    fv_node.map_or(el.pos, |n| n.pos),
                )
            })?;
            let fit = curves::fit_k(|x| fv.value(x));
            p.k = fit.value;
            map.fit(
                "hillCurvature",
                "ForceVelocityCurve, v/vmax in [-1, 0]",
                fit,
            );
            let fmax = fv.max_eccentric_velocity_force_multiplier;
            let fmax_src = format!(
                "ForceVelocityCurve/{}",
                label("max_eccentric_velocity_force_multiplier", given[5])
            );
            let (damp, damp_src) =
                or_default(Some(el), "fiber_damping", MILLARD_FIBER_DAMPING, true)?;
            if law2 {
                p.fecc = fmax;
                map.carry("eccentricForceMax", fmax_src, fmax);
                let fit = curves::fit_se(p.k, fmax, |x| fv.value(x));
                p.se = fit.value;
                map.fit(
                    "eccentricShapeFactor",
                    "ForceVelocityCurve, v/vmax in [0, 1]",
                    fit,
                );
                p.damping = damp;
                map.carry("fiberDamping", damp_src, damp);
            } else {
                map.drop(format!("{fmax_src}={fmax}"), thesis_note);
                map.drop(format!("{damp_src}={damp}"), thesis_note);
            }
            map.default_to(
                "forceLengthWidth",
                p.sigma,
                "Millard's active curve is not fitted",
            );
            map.drop("ActiveForceLengthCurve", width_default);
            map.drop(
                "FiberForceLengthCurve",
                "passive curve: the brachialis' Holzapfel fit, scaled",
            );
            map.drop(
                "TendonForceLengthCurve shape",
                "tendon law (4.6) with JT = 3; only the strain is carried",
            );
        }
        "DeGrooteFregly2016Muscle" => {
            let fit = curves::fit_k(curves::degroote_fv);
            p.k = fit.value;
            map.fit("hillCurvature", "fV(d1..d4), v/vmax in [-1, 0]", fit);
            let (damp, damp_src) =
                or_default(Some(el), "fiber_damping", DEGROOTE_FIBER_DAMPING, true)?;
            let fecc = curves::degroote_fv(1.0);
            if law2 {
                p.fecc = fecc;
                map.carry("eccentricForceMax", "fV(+1) of De Groote's curve", fecc);
                let fit = curves::fit_se(p.k, fecc, curves::degroote_fv);
                p.se = fit.value;
                map.fit("eccentricShapeFactor", "fV(d1..d4), v/vmax in [0, 1]", fit);
                p.damping = damp;
                map.carry("fiberDamping", damp_src, damp);
            } else {
                map.drop(format!("fV(+1)={fecc:.4}"), thesis_note);
                map.drop(format!("{damp_src}={damp}"), thesis_note);
            }
            let (w, w_src) = or_default(
                Some(el),
                "active_force_width_scale",
                DEGROOTE_WIDTH_SCALE,
                false,
            )?;
            map.default_to(
                "forceLengthWidth",
                p.sigma,
                "De Groote's active curve is not fitted",
            );
            map.drop(
                format!("active curve (3 Gaussians), {w_src}={w}"),
                width_default,
            );
            let (ps, ps_src) = or_default(
                Some(el),
                "passive_fiber_strain_at_one_norm_force",
                DEGROOTE_PASSIVE_STRAIN,
                false,
            )?;
            map.drop(
                format!("{ps_src}={ps}"),
                "passive curve: the brachialis' Holzapfel fit, scaled",
            );
            map.drop(
                "fV beyond |v| = vmax",
                "De Groote's grows logarithmically; law 2 saturates at Fecc",
            );
        }
        _ => unreachable!("checked against SUPPORTED_CLASSES"),
    }
    if !law2 {
        p.fecc = DEFAULT_FECC;
        p.se = DEFAULT_SE;
        p.damping = DEFAULT_DAMPING;
    }
    Ok(MuscleSpec {
        name: name.to_string(),
        params: p,
        activation_time_constant: tau_act,
        deactivation_time_constant: tau_deact,
        source_class: class.to_string(),
        mapping: map,
        starts: Default::default(),
    })
}
