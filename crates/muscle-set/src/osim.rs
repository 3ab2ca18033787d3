//! Reader of the muscles of an OpenSim model file (`.osim`, XML): the
//! `Thelen2003Muscle`, `Millard2012EquilibriumMuscle` and `DeGrooteFregly2016Muscle`
//! elements under `<Model>/<ForceSet>/<objects>`. Mapping and defaults:
//! docs/muscle-set.md.

use quick_xml::events::Event;
use quick_xml::Reader;

use crate::error::line_of;
use crate::{scaled_params, Error, ErrorKind, MuscleSet, MuscleSpec};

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
/// Non-muscle forces in the ForceSet (an element whose name does not contain
/// `Muscle`, e.g. `CoordinateLimitForce`) are skipped; a muscle of another class is
/// an error, as is a file without muscles.
pub fn parse(text: &str, source: &str, default_name: &str) -> Result<MuscleSet, Error> {
    let err = |kind: ErrorKind, pos: usize| Error::new(source, kind).at_line(line_of(text, pos));
    let doc = parse_tree(text).map_err(|(pos, msg)| err(ErrorKind::Xml(msg.into()), pos))?;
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

    let mut muscles: Vec<MuscleSpec> = Vec::new();
    for el in &objects.children {
        if !el.tag.contains("Muscle") {
            continue;
        }
        let line = line_of(text, el.pos);
        let name = el.name.clone().unwrap_or_default();
        let here = |kind: ErrorKind| {
            Error::new(source, kind)
                .at_line(line)
                .with_muscle(&name, &el.tag)
        };
        if !SUPPORTED_CLASSES.contains(&el.tag.as_str()) {
            return Err(here(ErrorKind::UnsupportedClass(el.tag.as_str().into())));
        }
        if name.trim().is_empty() {
            return Err(here(ErrorKind::Invalid(
                "muscle without a name attribute".into(),
            )));
        }
        if muscles.iter().any(|m| m.name == name) {
            return Err(here(ErrorKind::DuplicateName));
        }
        let spec = read_muscle(el, &name, text, source)?;
        spec.validate().map_err(here)?;
        muscles.push(spec);
    }
    if muscles.is_empty() {
        return Err(err(ErrorKind::NoMuscles, objects.pos));
    }
    let name = model
        .name
        .clone()
        .filter(|n| !n.trim().is_empty())
        .unwrap_or_else(|| default_name.to_string());
    Ok(MuscleSet { name, muscles })
}

/// Reads one muscle element of a supported class.
fn read_muscle(el: &Node, name: &str, text: &str, source: &str) -> Result<MuscleSpec, Error> {
    let class = el.tag.as_str();
    let fail = |kind: ErrorKind, pos: usize| {
        Error::new(source, kind)
            .at_line(line_of(text, pos))
            .with_muscle(name, class)
    };
    // A positive number from child `tag` of `parent`, or `default` when absent.
    let num = |parent: &Node, tag: &str, default: Option<f64>| -> Result<f64, Error> {
        let Some(node) = parent.child(tag) else {
            return default.ok_or_else(|| fail(ErrorKind::Missing(tag.into()), parent.pos));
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
        let ok = v.is_finite() && if pennation { v >= 0.0 } else { v > 0.0 };
        if !ok {
            return Err(fail(
                if pennation {
                    ErrorKind::Invalid(format!("<{tag}> = {v} must be in [0, pi/2) rad").into())
                } else {
                    ErrorKind::NotPositive {
                        property: format!("<{tag}>").into(),
                        value: v,
                    }
                },
                node.pos,
            ));
        }
        Ok(v)
    };

    use defaults::*;
    let f0 = num(el, "max_isometric_force", None)?;
    let lm_opt = num(el, "optimal_fiber_length", None)?;
    let lts = num(el, "tendon_slack_length", None)?;
    let vmax_norm = num(
        el,
        "max_contraction_velocity",
        Some(MAX_CONTRACTION_VELOCITY),
    )?;
    let alpha0 = num(
        el,
        "pennation_angle_at_optimal",
        Some(PENNATION_ANGLE_AT_OPTIMAL),
    )?;
    let (eps0, tau_act, tau_deact) = match class {
        "Thelen2003Muscle" => (
            num(el, "FmaxTendonStrain", Some(THELEN_FMAX_TENDON_STRAIN))?,
            num(el, "activation_time_constant", Some(THELEN_ACTIVATION))?,
            num(el, "deactivation_time_constant", Some(THELEN_DEACTIVATION))?,
        ),
        "Millard2012EquilibriumMuscle" => {
            let eps0 = match el.child("TendonForceLengthCurve") {
                Some(c) => num(c, "strain_at_one_norm_force", Some(MILLARD_TENDON_STRAIN))?,
                None => MILLARD_TENDON_STRAIN,
            };
            // OpenSim 4 writes the time constants on the muscle; files of OpenSim
            // 3.x have them in a MuscleFirstOrderActivationDynamicModel child.
            let model = el.child("MuscleFirstOrderActivationDynamicModel");
            let tau = |tag: &str, default: f64| match (el.child(tag), model) {
                (None, Some(m)) => num(m, tag, Some(default)),
                _ => num(el, tag, Some(default)),
            };
            (
                eps0,
                tau("activation_time_constant", MILLARD_ACTIVATION)?,
                tau("deactivation_time_constant", MILLARD_DEACTIVATION)?,
            )
        }
        "DeGrooteFregly2016Muscle" => (
            num(
                el,
                "tendon_strain_at_one_norm_force",
                Some(DEGROOTE_TENDON_STRAIN),
            )?,
            num(el, "activation_time_constant", Some(DEGROOTE_ACTIVATION))?,
            num(
                el,
                "deactivation_time_constant",
                Some(DEGROOTE_DEACTIVATION),
            )?,
        ),
        _ => unreachable!("checked against SUPPORTED_CLASSES"),
    };
    Ok(MuscleSpec {
        name: name.to_string(),
        params: scaled_params(f0, lm_opt, lts, eps0, vmax_norm * lm_opt),
        activation_time_constant: tau_act,
        deactivation_time_constant: tau_deact,
        pennation_angle_at_optimal: alpha0,
        source_class: class.to_string(),
    })
}
