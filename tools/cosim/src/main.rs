//! `cosim`: simulate one FMU (`cosim simulate`), a system of connected FMUs
//! (`cosim run`), or show an FMU's interface (`cosim info`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use harness::import::Fmu;
use harness::master::{Master, MasterConfig, Rejection, Scheme, VariableStep};
use harness::progress::Progress;
use harness::system::System;
use harness::{Error, Result, Table};

mod experiment;

/// Co-simulation of FMI 2.0 / 3.0 Co-Simulation FMUs (any conforming FMU, loaded from its
/// .fmu file like any master would).
#[derive(Parser, Debug)]
#[command(name = "cosim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// Extension point: further subcommands (e.g. the thesis' experiments) are added as
// variants here and dispatched in `main`.
#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate one FMU, like `fmpy simulate`: inputs from CSV, results to CSV, optional plot.
    Simulate(SimulateArgs),
    /// Run a system file (TOML): several FMUs, connections, parameters, inputs, outputs.
    Run(RunArgs),
    /// Print an FMU's model description: version, capabilities, variables.
    Info {
        /// The .fmu file.
        fmu: PathBuf,
    },
    /// SSP 1.0 packages: `cosim ssp export SYSTEM.toml -o FILE.ssp` (run one with
    /// `cosim run FILE.ssp`; see docs/ssp.md).
    Ssp {
        #[command(subcommand)]
        command: SspCommand,
    },
    /// Run one of the thesis' experiments (scenarios/NAME.toml): CSV, PNG and a summary
    /// into OUT_DIR/NAME/ (see docs/experiments.md).
    Experiment(experiment::ExperimentArgs),
    /// A muscle-set FMU over a model's musculotendon lengths (from a motion): elastic and
    /// rigid tendon, both force-velocity laws, against reference forces; report.md/.csv
    /// and figures (scripts/gait.sh makes the inputs from an OpenSim model and motion).
    Gait(experiment::gait::GaitArgs),
}

#[derive(Subcommand, Debug)]
enum SspCommand {
    /// Write a system file's system as an SSP 1.0 package (SystemStructure.ssd, the FMUs,
    /// parameter set and input tables under resources/).
    Export {
        /// The system file (TOML).
        system: PathBuf,
        /// The package to write.
        #[arg(short, long)]
        output: PathBuf,
    },
}

/// Settings shared by `simulate` and `run`.
#[derive(Args, Debug, Clone, Default)]
struct StepArgs {
    /// Communication step size in s (default: the FMU's DefaultExperiment stepSize,
    /// else (stop - start) / 500; for `run`: the system file's `step`).
    #[arg(long)]
    step: Option<f64>,
    /// Variable communication step: the smallest step in s (needs --max-step). The step
    /// grows after accepted steps and halves on rejection (see --reject-*).
    #[arg(long, requires = "max_step")]
    min_step: Option<f64>,
    /// Variable communication step: the largest step in s (needs --min-step).
    #[arg(long, requires = "min_step")]
    max_step: Option<f64>,
    /// Reject a step on which an FMU returns Discard: restore every FMU's state and retry
    /// with half the step (needs canGetAndSetFMUstate).
    #[arg(long)]
    reject_on_discard: bool,
    /// Reject a step on which the variable changes by more than LIMIT (absolute), given
    /// as NAME=LIMIT; repeatable. Restores every FMU's state and retries with half the step.
    #[arg(long = "reject-change", value_name = "NAME=LIMIT")]
    reject_change: Vec<String>,
    /// Pass first-order input derivatives to FMI 2 FMUs that can interpolate inputs (the
    /// slope of the CSV input, a connection's `rate` variable, or a finite difference).
    #[arg(long)]
    input_derivatives: bool,
    /// Show the FMUs' debug log messages (warnings and errors are always shown).
    #[arg(long)]
    fmi_logging: bool,
    /// No progress bar (it is shown on a terminal for runs longer than a second).
    #[arg(long)]
    no_progress: bool,
}

#[derive(Args, Debug)]
struct SimulateArgs {
    /// The .fmu file (FMI 2.0 or 3.0, Co-Simulation).
    fmu: PathBuf,
    /// Start time in s (default: DefaultExperiment startTime, else 0).
    #[arg(long)]
    start_time: Option<f64>,
    /// Stop time in s (default: DefaultExperiment stopTime, else 1).
    #[arg(long)]
    stop_time: Option<f64>,
    /// Tolerance passed to the FMU at initialisation (default: DefaultExperiment
    /// tolerance, if any).
    #[arg(long)]
    tolerance: Option<f64>,
    /// Set a parameter or start value before initialisation, NAME=VALUE; repeatable.
    /// VALUE is parsed by the variable's type (number, integer/enumeration value,
    /// true/false, text).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Input signals: CSV with a time column first and one column per input variable
    /// (header with the variable names, optionally quoted), linearly interpolated,
    /// held constant outside its time range.
    #[arg(long)]
    input: Option<PathBuf>,
    /// Result CSV (header "time","var",... as fmpy writes it); default: <model>_out.csv.
    #[arg(long)]
    output: Option<PathBuf>,
    /// Also plot the recorded variables over time into this PNG (and an SVG beside it).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Comma-separated variables to record (default: every output).
    #[arg(long, value_delimiter = ',')]
    outputs: Vec<String>,
    #[command(flatten)]
    steps: StepArgs,
}

#[derive(Args, Debug)]
struct RunArgs {
    /// The system file: TOML (see scenarios/ and docs/harness.md), an SSP package
    /// (.ssp) or a bare SystemStructure .ssd beside its FMUs (docs/ssp.md).
    system: PathBuf,
    /// Result CSV (overrides the file's [output] file; default: <system>_out.csv).
    #[arg(long)]
    output: Option<PathBuf>,
    /// Plot PNG, with an SVG beside it (overrides the file's [output] plot).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Stop time in s (overrides the file's stop_time).
    #[arg(long)]
    stop_time: Option<f64>,
    /// Coupling scheme: jacobi or gauss-seidel (overrides the file's scheme).
    #[arg(long)]
    scheme: Option<String>,
    #[command(flatten)]
    steps: StepArgs,
}

fn split_pair(s: &str, what: &str) -> Result<(String, String)> {
    s.split_once('=')
        .map(|(a, b)| (a.trim().to_string(), b.trim().to_string()))
        .filter(|(a, _)| !a.is_empty())
        .ok_or_else(|| Error::Config(format!("{what} \"{s}\": expected NAME=VALUE")))
}

fn apply_step_args(cfg: &mut MasterConfig, a: &StepArgs) -> Result<()> {
    if let Some(h) = a.step {
        cfg.step = h;
    }
    if let (Some(min_step), Some(max_step)) = (a.min_step, a.max_step) {
        if !(min_step > 0.0 && min_step <= max_step) {
            return Err(Error::Config(
                "--min-step must be > 0 and <= --max-step".into(),
            ));
        }
        cfg.variable_step = Some(VariableStep { min_step, max_step });
    }
    if a.reject_on_discard || !a.reject_change.is_empty() {
        let mut r = cfg.rejection.clone().unwrap_or(Rejection {
            min_step: a.min_step.unwrap_or(cfg.step * 1e-6),
            ..Rejection::default()
        });
        r.on_discard |= a.reject_on_discard;
        for s in &a.reject_change {
            let (n, v) = split_pair(s, "--reject-change")?;
            let lim: f64 = v
                .parse()
                .map_err(|_| Error::Config(format!("--reject-change {s}: bad limit")))?;
            r.signals.push((n, lim));
        }
        cfg.rejection = Some(r);
    }
    cfg.input_derivatives |= a.input_derivatives;
    Ok(())
}

fn run_master(master: &mut Master, progress: bool) -> Result<Table> {
    let mut bar = Progress::new(progress);
    let shared = std::rc::Rc::new(std::cell::RefCell::new(std::mem::replace(
        &mut bar,
        Progress::new(false),
    )));
    let s2 = shared.clone();
    master.on_progress(move |t, a, b| s2.borrow_mut().update(t, a, b));
    let started = std::time::Instant::now();
    let result = master.run();
    shared.borrow_mut().finish();
    let table = result?;
    let st = master.stats();
    eprintln!(
        "{} communication steps ({} rejected), step {:.3e} .. {:.3e} s, {:.2} s wall time",
        st.steps,
        st.rejected,
        st.min_step,
        st.max_step,
        started.elapsed().as_secs_f64()
    );
    Ok(table)
}

fn write_outputs(table: &Table, csv: &Path, plot: Option<&Path>, title: &str) -> Result<()> {
    table.write_csv(csv)?;
    eprintln!(
        "wrote {} ({} rows, {} variables)",
        csv.display(),
        table.time.len(),
        table.names.len()
    );
    if let Some(p) = plot {
        harness::plot::plot_table(table, title, p)?;
        eprintln!(
            "wrote {} and {}",
            p.display(),
            harness::plot::svg_path(p).display()
        );
    }
    Ok(())
}

fn simulate(a: SimulateArgs) -> Result<()> {
    if is_ssp(&a.fmu) {
        // A system, not one FMU: run it as `cosim run` does.
        if !a.set.is_empty() || a.input.is_some() || !a.outputs.is_empty() {
            return Err(Error::Config(format!(
                "{}: --set, --input and --outputs apply to one FMU; a system takes its \
                 parameters, inputs and outputs from its description",
                a.fmu.display()
            )));
        }
        return run(RunArgs {
            system: a.fmu,
            output: a.output,
            plot: a.plot,
            stop_time: a.stop_time,
            scheme: None,
            steps: a.steps,
        });
    }
    let fmu = Fmu::load(&a.fmu)?;
    let md = fmu.model_description().clone();
    let de = md.default_experiment;
    let start_time = a.start_time.or(de.start_time).unwrap_or(0.0);
    let stop_time = a.stop_time.or(de.stop_time).unwrap_or(1.0);
    let mut cfg = MasterConfig {
        start_time,
        stop_time,
        step: de.step_size.unwrap_or((stop_time - start_time) / 500.0),
        tolerance: a.tolerance.or(de.tolerance),
        scheme: Scheme::Jacobi,
        ..MasterConfig::default()
    };
    apply_step_args(&mut cfg, &a.steps)?;
    let mut master = Master::new(cfg);
    master.add(&md.model_name_or_id(), &fmu, a.steps.fmi_logging)?;
    for s in &a.set {
        let (n, v) = split_pair(s, "--set")?;
        master.set_start(&n, &v)?;
    }
    if let Some(p) = &a.input {
        master.add_inputs(Table::read_csv(p)?)?;
    }
    if !a.outputs.is_empty() {
        master.record(&a.outputs)?;
    }
    let table = run_master(&mut master, !a.steps.no_progress)?;
    let csv = a
        .output
        .unwrap_or_else(|| PathBuf::from(format!("{}_out.csv", md.model_name_or_id())));
    write_outputs(&table, &csv, a.plot.as_deref(), &md.model_name_or_id())
}

/// Whether `p` names an SSP package or description (by its extension).
fn is_ssp(p: &Path) -> bool {
    p.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp") || e.eq_ignore_ascii_case("ssd"))
}

fn run(a: RunArgs) -> Result<()> {
    // The extracted package lives until the run is over.
    let mut package = None;
    let system = if is_ssp(&a.system) {
        let p = harness::ssp::read(&a.system)?;
        let s = p.system.clone();
        package = Some(p);
        s
    } else {
        System::read(&a.system)?
    };
    let mut cfg = system.config()?;
    if let Some(t) = a.stop_time {
        cfg.stop_time = t;
    }
    if let Some(s) = &a.scheme {
        cfg.scheme = s.parse()?;
    }
    apply_step_args(&mut cfg, &a.steps)?;
    let mut master = system.build(Some(cfg))?;
    let table = run_master(&mut master, !a.steps.no_progress)?;
    let stem = a
        .system
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "system".into());
    let csv = a
        .output
        .or_else(|| system.file.output.file.as_ref().map(|p| system.resolve(p)))
        .unwrap_or_else(|| PathBuf::from(format!("{stem}_out.csv")));
    let plot = a
        .plot
        .or_else(|| system.file.output.plot.as_ref().map(|p| system.resolve(p)));
    write_outputs(&table, &csv, plot.as_deref(), &stem)?;
    drop(package);
    Ok(())
}

fn info(path: &Path) -> Result<()> {
    let fmu = Fmu::load(path)?;
    let md = fmu.model_description();
    let cs = &md.co_simulation;
    println!("{}", path.display());
    println!("  FMI version     {}", md.fmi_version_string);
    println!("  model name      {}", md.model_name);
    println!("  identifier      {}", cs.model_identifier);
    println!("  guid/token      {}", md.guid);
    println!(
        "  capabilities    variableStep={} getSetState={} interpolateInputs={} maxOutputDerivativeOrder={}",
        cs.can_handle_variable_step,
        cs.can_get_and_set_state,
        cs.can_interpolate_inputs,
        cs.max_output_derivative_order
    );
    let de = md.default_experiment;
    println!(
        "  default exp.    start={:?} stop={:?} tolerance={:?} step={:?}",
        de.start_time, de.stop_time, de.tolerance, de.step_size
    );
    println!("  variables");
    for v in &md.variables {
        println!(
            "    {:<28} vr={:<6} {:<12} {:<20} {:<11} start={}{}",
            v.name,
            v.value_reference,
            format!("{:?}", v.var_type),
            format!("{:?}", v.causality),
            format!("{:?}", v.variability),
            v.start.as_deref().unwrap_or("-"),
            v.unit
                .as_deref()
                .map(|u| format!(" [{u}]"))
                .unwrap_or_default()
        );
    }
    Ok(())
}

trait NameOrId {
    fn model_name_or_id(&self) -> String;
}

impl NameOrId for harness::import::ModelDescription {
    fn model_name_or_id(&self) -> String {
        let n = if self.model_name.is_empty() {
            &self.co_simulation.model_identifier
        } else {
            &self.model_name
        };
        n.chars()
            .map(|c| {
                if c.is_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Simulate(a) => simulate(a),
        Command::Run(a) => run(a),
        Command::Info { fmu } => info(&fmu),
        Command::Experiment(a) => experiment::run(a),
        Command::Gait(a) => experiment::gait::run_user(a),
        Command::Ssp {
            command: SspCommand::Export { system, output },
        } => System::read(&system).and_then(|s| {
            harness::ssp::export(&s, &output)?;
            eprintln!("wrote {}", output.display());
            Ok(())
        }),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
