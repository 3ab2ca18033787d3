//! `cosim experiment NAME`: the thesis' experiments (docs/model.md section 4, issue 3), each
//! from a scenario file under `scenarios/` (a system file as `cosim run` reads it), each
//! writing CSV + PNG + SVG (and a `summary.txt`) into `OUT_DIR/NAME/` and printing a summary.
//! See docs/experiments.md.
//!
//! The experiments only use the library API (`System`, `Master`, `Table`,
//! `plot::Figure`); the FMUs are loaded from their .fmu files through the C API.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use harness::master::{MasterConfig, Scheme};
use harness::plot::{Figure, Panel, Series};
use harness::system::{FmuEntry, System};
use harness::{Error, Result, Table};

#[path = "experiments/biceps_curl.rs"]
pub(crate) mod biceps_curl;
#[path = "experiments/curl_dynamic.rs"]
mod curl_dynamic;
#[path = "experiments/curl_thesis.rs"]
mod curl_thesis;
#[path = "experiments/gait.rs"]
pub mod gait;
#[path = "experiments/gait_stance.rs"]
mod gait_stance;
#[path = "experiments/isometric.rs"]
mod isometric;
#[path = "experiments/isotonic.rs"]
mod isotonic;
#[path = "experiments/isotonic_quasistatic.rs"]
mod isotonic_quasistatic;
#[path = "experiments/sinusoid.rs"]
mod sinusoid;

/// The experiments.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Name {
    /// Isometric twitch (LTs = 0.5 LMopt, a = 1 from 0.1 s to 0.13 s; thesis Fig. 5.1, 5.2).
    Isometric,
    /// Muscle lifting a 100 N weight (HangingLoad), a = 1 from 1 s for 1.2 s (Fig. 5.3, 5.4),
    /// the support released after lift-off (deactivation phase), with a coupling-scheme /
    /// step study on the supported system.
    Isotonic,
    /// The thesis' isotonic run (section 4.3.2): quasi-static, massless load, FT = W held by
    /// the master (secant on the length with FMU-state rollback), LM from LMopt.
    IsotonicQuasistatic,
    /// Prescribed elbow flexion (Limb) on an elastic and a rigid tendon muscle: R^2, work,
    /// tendon-speed share (thesis section 4.4).
    BicepsCurl,
    /// The thesis' curl on the ascending limb (section 4.4, 5.2.1: LM about 0.112 -> 0.094 m,
    /// 1 s), from a given tendon force; zero- and first-order hold; both rigid conventions.
    CurlAscent,
    /// As curl-ascent on the descending limb (LM about 0.150 -> 0.143 m).
    CurlDescent,
    /// Closed loop: activation ramp -> muscle -> dynamic forearm against gravity.
    CurlDynamic,
    /// Sinusoidal stretch L0 + 0.05 LMopt sin(2 pi t) at a = 0, 0.5, 1: work loops.
    Sinusoid,
    /// Walking, OpenSim's Gait10dof18musc (18 muscles, one set FMU) driven by the motion's
    /// musculotendon lengths and CMC's excitations: elastic vs rigid tendon vs CMC.
    Gait,
}

impl Name {
    /// The name on the command line, of the scenario file and of the result directory.
    pub fn as_str(self) -> &'static str {
        match self {
            Name::Isometric => "isometric",
            Name::Isotonic => "isotonic",
            Name::IsotonicQuasistatic => "isotonic-quasistatic",
            Name::CurlAscent => "curl-ascent",
            Name::CurlDescent => "curl-descent",
            Name::BicepsCurl => "biceps-curl",
            Name::CurlDynamic => "curl-dynamic",
            Name::Sinusoid => "sinusoid",
            Name::Gait => "gait",
        }
    }
}

/// `cosim experiment` arguments.
#[derive(Args, Debug)]
pub struct ExperimentArgs {
    /// The experiment.
    pub name: Name,
    /// Results go to OUT_DIR/NAME/ (CSV, PNG + SVG, summary.txt; report.md/.csv for
    /// biceps-curl and gait).
    #[arg(long, default_value = "results")]
    pub out_dir: PathBuf,
    /// FMI version of the FMUs: 2 or 3 (the scenario's `fmi2` path component is replaced).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub fmi: u8,
    /// Directory of the scenario files (default: ./scenarios if present, else the
    /// repository's scenarios/ this binary was built from).
    #[arg(long)]
    pub scenarios: Option<PathBuf>,
}

/// What an experiment gets: where its scenario is, where results go.
pub struct Context {
    /// The scenario file.
    pub scenario: PathBuf,
    /// OUT_DIR/NAME.
    pub out: PathBuf,
    /// 2 or 3.
    pub fmi: u8,
    /// Summary lines (printed and written to summary.txt).
    pub summary: Vec<String>,
}

impl Context {
    /// Adds a summary line.
    pub fn say(&mut self, line: impl Into<String>) {
        self.summary.push(line.into());
    }

    /// The scenario as a system, its FMU paths switched to the chosen FMI version.
    pub fn system(&self) -> Result<System> {
        let mut s = System::read(&self.scenario)?;
        if self.fmi != 2 {
            for f in &mut s.file.fmus {
                let p = f
                    .path
                    .to_string_lossy()
                    .replace("fmi2", &format!("fmi{}", self.fmi));
                f.path = PathBuf::from(p);
            }
        }
        for f in &s.file.fmus {
            let p = s.resolve(&f.path);
            if !p.is_file() {
                return Err(Error::Config(format!(
                    "{}: FMU {} not found (build the FMUs: `cargo run --release -p package`)",
                    self.scenario.display(),
                    p.display()
                )));
            }
        }
        Ok(s)
    }

    /// A file in the result directory.
    pub fn path(&self, file: &str) -> PathBuf {
        self.out.join(file)
    }

    /// Writes a table as CSV into the result directory.
    pub fn write_csv(&mut self, table: &Table, file: &str) -> Result<()> {
        let p = self.path(file);
        table.write_csv(&p)?;
        eprintln!("wrote {}", p.display());
        Ok(())
    }

    /// Saves a figure into the result directory: `file` (PNG) and the SVG beside it.
    pub fn save(&mut self, fig: &Figure, file: &str) -> Result<()> {
        let p = self.path(file);
        let svg = fig.save(&p)?;
        eprintln!("wrote {} and {}", p.display(), svg.display());
        Ok(())
    }

    /// Writes a text file into the result directory.
    pub fn write_text(&mut self, file: &str, text: &str) -> Result<()> {
        let p = self.path(file);
        std::fs::write(&p, text).map_err(|e| Error::io(&p, e))?;
        eprintln!("wrote {}", p.display());
        Ok(())
    }
}

/// Runs a built system (from `System::build`), returning its table.
pub fn run_system(system: &System, cfg: Option<MasterConfig>) -> Result<Table> {
    let mut master = system.build(cfg)?;
    master.run()
}

/// The scenario's FMU entry of instance `name`.
fn entry<'s>(system: &'s System, name: &str) -> Result<&'s FmuEntry> {
    system
        .file
        .fmus
        .iter()
        .find(|f| f.name == name)
        .ok_or_else(|| Error::Config(format!("scenario has no instance {name}")))
}

/// A parameter of an instance of the scenario: the scenario's value, else the FMU's
/// start value from its model description.
pub fn parameter(system: &System, instance: &str, name: &str) -> Result<f64> {
    let e = entry(system, instance)?;
    if let Some(v) = e.parameters.get(name) {
        return match v {
            toml::Value::Float(f) => Ok(*f),
            toml::Value::Integer(i) => Ok(*i as f64),
            other => Err(Error::Config(format!(
                "{instance}.{name} = {other}: not a number"
            ))),
        };
    }
    let fmu = harness::import::Fmu::load(system.resolve(&e.path))?;
    start_value(&fmu, name, &format!("{instance}.{name}"))
}

/// The start value of variable `name` in the FMU's model description, as a number;
/// `label` names it in the error.
pub fn start_value(fmu: &harness::import::Fmu, name: &str, label: &str) -> Result<f64> {
    let v = fmu
        .model_description()
        .variables
        .iter()
        .find(|v| v.name == name)
        .and_then(|v| v.start.clone())
        .ok_or_else(|| Error::Config(format!("{label}: no start value")))?;
    v.trim()
        .parse()
        .map_err(|_| Error::Config(format!("{label} start \"{v}\" is not a number")))
}

/// An initialised-to-be instance of the scenario's FMU entry `name`: loaded, instantiated
/// and its scenario parameters set, then `overrides` (name, value text) on top. The caller
/// enters and leaves initialisation mode (for experiments that step FMUs themselves).
pub fn instance(
    system: &System,
    name: &str,
    label: &str,
    overrides: &[(&str, String)],
) -> Result<harness::import::Instance> {
    let e = entry(system, name)?;
    let fmu = harness::import::Fmu::load(system.resolve(&e.path))?;
    let mut inst = fmu.instantiate(label, e.logging)?;
    for (k, v) in &e.parameters {
        if overrides.iter().any(|(o, _)| o == k) {
            continue;
        }
        let text = match v {
            toml::Value::String(s) => s.clone(),
            toml::Value::Integer(i) => i.to_string(),
            toml::Value::Float(f) => format!("{f:?}"),
            toml::Value::Boolean(b) => b.to_string(),
            other => return Err(Error::Config(format!("{name}.{k} = {other}"))),
        };
        inst.set_start(k, &text)?;
    }
    for (k, v) in overrides {
        inst.set_start(k, v)?;
    }
    Ok(inst)
}

/// A column of a result table (an error naming it when absent).
pub fn col<'a>(t: &'a Table, name: &str) -> Result<&'a [f64]> {
    t.column(name)
        .ok_or_else(|| Error::Config(format!("result has no column {name}")))
}

/// A series over time.
pub fn over_time(t: &Table, name: &str, label: &str) -> Result<Series> {
    Ok(Series::new(label, t.time.clone(), col(t, name)?.to_vec()))
}

/// A panel.
pub fn panel(title: &str, x_label: &str, y_label: &str, series: Vec<Series>) -> Panel {
    Panel {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        series,
    }
}

/// A figure of panels in `columns` columns.
pub fn figure(title: &str, columns: usize, panels: Vec<Panel>) -> Figure {
    Figure {
        title: title.into(),
        panels,
        columns,
        panel_width: if columns > 1 { 640 } else { 900 },
        panel_height: 300,
    }
}

/// (index, value) of the largest value.
pub fn argmax(y: &[f64]) -> (usize, f64) {
    y.iter().copied().enumerate().fold(
        (0, f64::NEG_INFINITY),
        |a, (i, v)| if v > a.1 { (i, v) } else { a },
    )
}

/// (index, value) of the smallest value.
pub fn argmin(y: &[f64]) -> (usize, f64) {
    y.iter().copied().enumerate().fold(
        (0, f64::INFINITY),
        |a, (i, v)| if v < a.1 { (i, v) } else { a },
    )
}

/// Index of the sample nearest to time `t`.
pub fn at(table: &Table, t: f64) -> usize {
    let i = table.time.partition_point(|&x| x < t);
    if i == 0 {
        0
    } else if i >= table.time.len() {
        table.time.len() - 1
    } else if (table.time[i] - t).abs() < (t - table.time[i - 1]).abs() {
        i
    } else {
        i - 1
    }
}

/// The scheme's name as written in scenario files.
pub fn scheme_name(s: Scheme) -> &'static str {
    match s {
        Scheme::Jacobi => "jacobi",
        Scheme::GaussSeidel => "gauss-seidel",
    }
}

fn scenario_dir(arg: Option<&Path>) -> PathBuf {
    if let Some(d) = arg {
        return d.to_path_buf();
    }
    let local = PathBuf::from("scenarios");
    if local.is_dir() {
        return local;
    }
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// `cosim experiment NAME`.
pub fn run(a: ExperimentArgs) -> Result<()> {
    let name = a.name.as_str();
    let scenario = scenario_dir(a.scenarios.as_deref()).join(format!("{name}.toml"));
    if !scenario.is_file() {
        return Err(Error::Config(format!(
            "scenario file {} not found (use --scenarios DIR)",
            scenario.display()
        )));
    }
    let out = a.out_dir.join(name);
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let mut cx = Context {
        scenario,
        out,
        fmi: a.fmi,
        summary: vec![format!("experiment {name} (FMI {}.0)", a.fmi)],
    };
    let started = std::time::Instant::now();
    match a.name {
        Name::Isometric => isometric::run(&mut cx)?,
        Name::Isotonic => isotonic::run(&mut cx)?,
        Name::IsotonicQuasistatic => isotonic_quasistatic::run(&mut cx)?,
        Name::CurlAscent | Name::CurlDescent => curl_thesis::run(&mut cx)?,
        Name::BicepsCurl => biceps_curl::run(&mut cx)?,
        Name::CurlDynamic => curl_dynamic::run(&mut cx)?,
        Name::Sinusoid => sinusoid::run(&mut cx)?,
        Name::Gait => gait::run(&mut cx)?,
    }
    eprintln!("{:.2} s wall time", started.elapsed().as_secs_f64());
    let mut text = cx.summary.join("\n");
    text.push('\n');
    println!("{text}");
    cx.write_text("summary.txt", &text)
}
