//! What the reader did with each muscle's source values: carried over, fitted (with
//! the fit's largest error), set to a default, dropped; and the per-muscle report of a
//! set as a Markdown table (the package tool's stdout) and an HTML fragment (the
//! FMU's documentation).

use crate::MuscleSet;

/// One source value carried over (possibly converted, e.g. KshapeActive -> sigma).
#[derive(Debug, Clone, PartialEq)]
pub struct Carried {
    /// The HillMuscle parameter (FMU variable name), e.g. `eccentricForceMax`.
    pub target: String,
    /// Where it came from, e.g. `Flen` or `Flen (OpenSim default)`.
    pub source: String,
    /// The HillMuscle value.
    pub value: f64,
}

/// One HillMuscle parameter fitted by least squares to a source curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Fitted {
    /// The HillMuscle parameter, e.g. `hillCurvature`.
    pub target: String,
    /// The curve fitted, e.g. `ForceVelocityCurve, x in [-1, 0]`.
    pub source: String,
    /// The fitted value.
    pub value: f64,
    /// The largest |HillMuscle - source| on the fit's samples, in units of a fL F0.
    pub max_error: f64,
}

/// A HillMuscle parameter the source has no counterpart of: set to a default.
#[derive(Debug, Clone, PartialEq)]
pub struct Defaulted {
    pub target: String,
    pub value: f64,
    /// Why, e.g. `Thelen2003Muscle has no fibre damping`.
    pub reason: String,
}

/// A source value (or feature) HillMuscle does not represent.
#[derive(Debug, Clone, PartialEq)]
pub struct Dropped {
    /// The source property or feature, e.g. `KshapePassive`.
    pub source: String,
    /// Its value in words, or why it is dropped.
    pub note: String,
}

/// The mapping report of one muscle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mapping {
    pub carried: Vec<Carried>,
    pub fitted: Vec<Fitted>,
    pub defaulted: Vec<Defaulted>,
    pub dropped: Vec<Dropped>,
}

impl Mapping {
    pub(crate) fn carry(&mut self, target: &str, source: impl Into<String>, value: f64) {
        self.carried.push(Carried {
            target: target.into(),
            source: source.into(),
            value,
        });
    }
    pub(crate) fn fit(&mut self, target: &str, source: &str, fit: crate::curves::Fit) {
        self.fitted.push(Fitted {
            target: target.into(),
            source: source.into(),
            value: fit.value,
            max_error: fit.max_error,
        });
    }
    pub(crate) fn default_to(&mut self, target: &str, value: f64, reason: impl Into<String>) {
        self.defaulted.push(Defaulted {
            target: target.into(),
            value,
            reason: reason.into(),
        });
    }
    pub(crate) fn drop(&mut self, source: impl Into<String>, note: impl Into<String>) {
        self.dropped.push(Dropped {
            source: source.into(),
            note: note.into(),
        });
    }

    /// The carried entry of `target`, if any.
    pub fn carried(&self, target: &str) -> Option<&Carried> {
        self.carried.iter().find(|c| c.target == target)
    }
    /// The fitted entry of `target`, if any.
    pub fn fitted(&self, target: &str) -> Option<&Fitted> {
        self.fitted.iter().find(|c| c.target == target)
    }
    /// The defaulted entry of `target`, if any.
    pub fn defaulted(&self, target: &str) -> Option<&Defaulted> {
        self.defaulted.iter().find(|c| c.target == target)
    }
    /// The dropped entry of source `source`, if any.
    pub fn dropped(&self, source: &str) -> Option<&Dropped> {
        self.dropped.iter().find(|c| c.source == source)
    }

    /// The four report cells: carried (without the [`ALWAYS_CARRIED`] ones), fitted,
    /// defaults, dropped.
    pub fn cells(&self) -> [String; 4] {
        let carried = self
            .carried
            .iter()
            .filter(|c| !ALWAYS_CARRIED.contains(&c.target.as_str()))
            .map(|c| {
                if c.source == c.target {
                    format!("{}={}", c.target, num(c.value))
                } else {
                    format!("{}={} ({})", c.target, num(c.value), c.source)
                }
            })
            .collect::<Vec<_>>()
            .join("; ");
        let fitted = self
            .fitted
            .iter()
            .map(|f| {
                format!(
                    "{}={:.4} (max error {:.4}; {})",
                    f.target, f.value, f.max_error, f.source
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        let defaulted = self
            .defaulted
            .iter()
            .map(|d| format!("{}={} ({})", d.target, num(d.value), d.reason))
            .collect::<Vec<_>>()
            .join("; ");
        let dropped = self
            .dropped
            .iter()
            .map(|d| format!("{} ({})", d.source, d.note))
            .collect::<Vec<_>>()
            .join("; ");
        [carried, fitted, defaulted, dropped].map(|s| if s.is_empty() { "-".into() } else { s })
    }
}

/// The parameters every reader carries over (OpenSim: from the properties of
/// docs/muscle-set.md section 1, or OpenSim's defaults); the report cells leave them
/// out.
pub const ALWAYS_CARRIED: [&str; 7] = [
    "maxIsometricForce",
    "optimalMuscleLength",
    "tendonSlackLength",
    "maxContractionVelocity",
    "tendonStrainAtMaxForce",
    "activationTimeConstant",
    "deactivationTimeConstant",
];

/// A value in the shortest form that reads back, at most 6 significant digits for the
/// converted ones (sigma = LMopt sqrt(gamma/2)).
fn num(v: f64) -> String {
    let short = format!("{v}");
    if short.len() <= 10 {
        short
    } else {
        format!("{v:.6}")
    }
}

/// The header of the report table.
pub const REPORT_COLUMNS: [&str; 6] = [
    "muscle",
    "class",
    "carried over",
    "fitted (value, max error)",
    "defaults",
    "dropped",
];

/// The note above the report table.
pub const REPORT_NOTE: &str = "F0, LMopt, LTs, vmax, eps0 and the time constants are always \
    carried over (not repeated below); max error = the largest |HillMuscle - source| on the \
    fit's 201 samples, in units of a fL F0 (docs/muscle-set.md).";

/// The per-muscle report of `set` as a Markdown table (one line per muscle).
pub fn markdown_report(set: &MuscleSet) -> String {
    let mut out = format!(
        "{REPORT_NOTE}\n\n| {} |\n|{}\n",
        REPORT_COLUMNS.join(" | "),
        "---|".repeat(REPORT_COLUMNS.len())
    );
    for m in &set.muscles {
        let [c, f, d, x] = m.mapping.cells();
        let row = [m.name.as_str(), &m.source_class, &c, &f, &d, &x]
            .map(|s| s.replace('|', "\\|"))
            .join(" | ");
        out.push_str(&format!("| {row} |\n"));
    }
    out
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The per-muscle report of `set` as a well-formed HTML fragment (a heading, a note on
/// the force–velocity law and a table), for the FMU's documentation/index.html.
pub fn html_report(set: &MuscleSet) -> String {
    let laws: Vec<String> = {
        let mut v: Vec<String> = set
            .muscles
            .iter()
            .map(|m| match m.params.law {
                hill_physics::params::ForceVelocityLaw::Thesis => "1 (thesis)".to_string(),
                hill_physics::params::ForceVelocityLaw::EccentricSaturating => {
                    "2 (eccentricSaturating)".to_string()
                }
            })
            .collect();
        v.dedup();
        v
    };
    let mut out = String::new();
    out.push_str("<h2>Parameters from the source model</h2>\n");
    out.push_str(&format!(
        "<p>Muscle set <code>{}</code>, {} muscles; <code>forceVelocityLaw</code> = {}. \
         Per muscle: the source values carried over into HillMuscle's parameters, the \
         parameters fitted by least squares to the source's curves, the parameters left at \
         HillMuscle's defaults and the source values HillMuscle does not represent. {}</p>\n",
        escape(&set.name),
        set.muscles.len(),
        escape(&laws.join(", ")),
        escape(REPORT_NOTE)
    ));
    out.push_str("<table>\n<tr>");
    for h in REPORT_COLUMNS {
        out.push_str(&format!("<th>{}</th>", escape(h)));
    }
    out.push_str("</tr>\n");
    for m in &set.muscles {
        let [c, f, d, x] = m.mapping.cells();
        out.push_str("<tr>");
        for cell in [m.name.as_str(), &m.source_class, &c, &f, &d, &x] {
            out.push_str(&format!("<td>{}</td>", escape(cell)));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
    out
}
