//! System files for `cosim run`: several FMUs, parameters, connections, input tables,
//! output selection and the run settings, in TOML. Relative paths are relative to the
//! system file's directory. See `scenarios/*.toml` and docs/harness.md.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::import::Fmu;
use crate::master::{Connection, Master, MasterConfig, Rejection, Scheme, VariableStep};
use crate::signal::Table;

/// One FMU of a system.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuEntry {
    /// Instance name (unique, no '.').
    pub name: String,
    /// Path of the .fmu.
    pub path: PathBuf,
    /// Parameters and start values by variable name.
    #[serde(default)]
    pub parameters: BTreeMap<String, toml::Value>,
    /// FMU debug logging.
    #[serde(default)]
    pub logging: bool,
}

/// An input table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputEntry {
    /// CSV file: time column, then columns named `instance.variable`.
    pub file: PathBuf,
}

/// Output selection.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputEntry {
    /// Result CSV.
    pub file: Option<PathBuf>,
    /// Plot PNG.
    pub plot: Option<PathBuf>,
    /// Recorded variables `instance.variable` (default: all outputs).
    #[serde(default)]
    pub variables: Vec<String>,
}

/// Step rejection settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RejectionEntry {
    /// Retry on Discard.
    #[serde(default)]
    pub on_discard: bool,
    /// Smallest step.
    #[serde(default = "default_min_step")]
    pub min_step: f64,
    /// Monitored signals and their largest allowed change per step.
    #[serde(default)]
    pub signals: BTreeMap<String, f64>,
}

fn default_min_step() -> f64 {
    1e-9
}

/// Variable step settings.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariableStepEntry {
    /// Smallest step.
    pub min_step: f64,
    /// Largest step.
    pub max_step: f64,
}

/// A system file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemFile {
    /// Start time (default 0).
    #[serde(default)]
    pub start_time: f64,
    /// Stop time.
    pub stop_time: f64,
    /// Communication step (the initial one with a variable step).
    pub step: f64,
    /// Tolerance passed to the FMUs.
    pub tolerance: Option<f64>,
    /// "jacobi" (default) or "gauss-seidel".
    #[serde(default)]
    pub scheme: Option<String>,
    /// FMI 2 input derivatives (connection `rate` or finite differences, table slopes).
    #[serde(default)]
    pub input_derivatives: bool,
    /// Variable communication step.
    pub variable_step: Option<VariableStepEntry>,
    /// Step rejection.
    pub rejection: Option<RejectionEntry>,
    /// The FMUs, in Gauss–Seidel order.
    #[serde(default, rename = "fmu")]
    pub fmus: Vec<FmuEntry>,
    /// Connections.
    #[serde(default, rename = "connection")]
    pub connections: Vec<Connection>,
    /// Input tables.
    #[serde(default, rename = "input")]
    pub inputs: Vec<InputEntry>,
    /// Output selection.
    #[serde(default)]
    pub output: OutputEntry,
}

/// A parsed system with paths resolved against the file's directory.
#[derive(Debug, Clone)]
pub struct System {
    /// The file content.
    pub file: SystemFile,
    /// The directory relative paths are resolved against.
    pub base: PathBuf,
}

fn value_text(v: &toml::Value) -> Result<String> {
    Ok(match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(f) => format!("{f:?}"),
        toml::Value::Boolean(b) => b.to_string(),
        other => {
            return Err(Error::Config(format!(
                "parameter value {other} must be a number, boolean or string"
            )))
        }
    })
}

impl System {
    /// Parses TOML text; `base` resolves relative paths.
    pub fn parse(text: &str, base: &Path, origin: &str) -> Result<System> {
        let file: SystemFile =
            toml::from_str(text).map_err(|e| Error::Config(format!("{origin}: {e}")))?;
        Ok(System {
            file,
            base: base.to_path_buf(),
        })
    }

    /// Reads a system file.
    pub fn read(path: impl AsRef<Path>) -> Result<System> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let base = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        System::parse(&text, &base, &path.display().to_string())
    }

    /// A path from the file, resolved against its directory.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.base.join(p)
        }
    }

    /// The master configuration.
    pub fn config(&self) -> Result<MasterConfig> {
        let f = &self.file;
        Ok(MasterConfig {
            start_time: f.start_time,
            stop_time: f.stop_time,
            step: f.step,
            tolerance: f.tolerance,
            scheme: match &f.scheme {
                Some(s) => s.parse()?,
                None => Scheme::Jacobi,
            },
            input_derivatives: f.input_derivatives,
            variable_step: f.variable_step.map(|v| VariableStep {
                min_step: v.min_step,
                max_step: v.max_step,
            }),
            rejection: f.rejection.as_ref().map(|r| Rejection {
                on_discard: r.on_discard,
                min_step: r.min_step,
                signals: r.signals.iter().map(|(k, v)| (k.clone(), *v)).collect(),
            }),
        })
    }

    /// Loads the FMUs and builds the master (not yet run). `cfg` overrides the file's
    /// settings when given.
    pub fn build(&self, cfg: Option<MasterConfig>) -> Result<Master> {
        let cfg = match cfg {
            Some(c) => c,
            None => self.config()?,
        };
        let mut master = Master::new(cfg);
        for e in &self.file.fmus {
            let fmu = Fmu::load(self.resolve(&e.path))?;
            master.add(&e.name, &fmu, e.logging)?;
            for (k, v) in &e.parameters {
                master.set_start(&format!("{}.{k}", e.name), &value_text(v)?)?;
            }
        }
        for c in &self.file.connections {
            master.connect(c)?;
        }
        for i in &self.file.inputs {
            master.add_inputs(Table::read_csv(self.resolve(&i.file))?)?;
        }
        if !self.file.output.variables.is_empty() {
            master.record(&self.file.output.variables)?;
        }
        Ok(master)
    }
}
