//! One FMU run through the project's master (`harness::Master`, tools/cosim), for
//! `hillmuscle.simulate`.
//!
//! The coupling: a fixed communication step `h` on the grid `t0 + k h` up to the last
//! input time; at every communication point `t_k` each table column is set to its
//! linear interpolation at `t_k` (before the step, and in initialization mode at `t0`),
//! then the FMU steps. The FMU holds `totalLength` as a first-order hold inside the step,
//! `L(t) = totalLength + totalLengthRate (t - t_k)`, with the rate taken from the table
//! (never estimated), and the activation or excitation constant.

use std::path::PathBuf;
use std::sync::Arc;

use harness::import::logger::{LogContext, LogSink};
use harness::import::Fmu;
use harness::{Master, MasterConfig, Table};

/// The instance name of the FMU (no muscle is called that).
const INSTANCE: &str = "hillmuscle_python_instance";

/// A run: the FMU, its input tables, start values, step and recorded variables.
pub struct Spec {
    pub fmu: PathBuf,
    pub inputs: Vec<Table>,
    pub starts: Vec<(String, String)>,
    pub step: f64,
    pub record: Vec<String>,
}

/// float64 values from native-endian bytes; an error when the length is no multiple of 8.
fn floats(bytes: &[u8], what: &str) -> Result<Vec<f64>, String> {
    if !bytes.len().is_multiple_of(8) {
        return Err(format!("{what}: {} bytes, not float64 values", bytes.len()));
    }
    Ok(bytes
        .chunks_exact(8)
        .map(|c| {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            f64::from_ne_bytes(b)
        })
        .collect())
}

/// Native-endian bytes of float64 values.
pub fn to_bytes(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_ne_bytes()).collect()
}

/// An input table from its time and columns (float64 bytes): at least two rows, times
/// finite and not decreasing, every value finite, every column as long as the time.
pub fn table(time: &[u8], names: &[String], columns: &[&[u8]]) -> Result<Table, String> {
    let time = floats(time, "time")?;
    if names.len() != columns.len() {
        return Err(format!(
            "{} column names for {} columns",
            names.len(),
            columns.len()
        ));
    }
    if time.len() < 2 {
        return Err(format!(
            "time: {} row(s); an input needs two or more",
            time.len()
        ));
    }
    let increasing = |k: usize| time[k].is_finite() && time[k] >= time[k - 1];
    if let Some(k) = (1..time.len()).find(|&k| !increasing(k)) {
        return Err(format!(
            "time: not increasing (or not finite) at row {k}: {} after {}",
            time[k],
            time[k - 1]
        ));
    }
    if !time[0].is_finite() {
        return Err(format!("time: {} at row 0 is not finite", time[0]));
    }
    let mut t = Table::new(names.to_vec());
    let mut cols = Vec::new();
    for (name, bytes) in names.iter().zip(columns) {
        let c = floats(bytes, name)?;
        if c.len() != time.len() {
            return Err(format!(
                "{name}: {} values for {} times",
                c.len(),
                time.len()
            ));
        }
        if let Some(k) = c.iter().position(|v| !v.is_finite()) {
            return Err(format!("{name}: value {} at row {k} is not finite", c[k]));
        }
        cols.push(c);
    }
    t.time = time;
    t.columns = cols;
    Ok(t)
}

/// Runs the spec, from the first to the last time of the first input table. Returns the result and
/// the FMU's warnings and errors (`Status category: message`), captured, not printed.
pub fn run(spec: &Spec) -> (harness::Result<Table>, Vec<String>) {
    let sink = Arc::new(LogSink::new());
    let result = run_logged(spec, &sink);
    let log = sink
        .take()
        .into_iter()
        .filter(|m| m.status > 0)
        .map(|m| {
            let status = harness::Status::from_raw(m.status);
            format!("{status} {}: {}", m.category, m.message)
        })
        .collect();
    (result, log)
}

fn run_logged(spec: &Spec, sink: &Arc<LogSink>) -> harness::Result<Table> {
    // The run spans the first table (the lengths); the others are held beyond their ends.
    let Some((&start, &stop)) = spec
        .inputs
        .first()
        .and_then(|t| t.time.first().zip(t.time.last()))
    else {
        return Err(harness::Error::Config("no input table".into()));
    };
    let fmu = Fmu::load(&spec.fmu)?;
    let cfg = MasterConfig {
        start_time: start,
        stop_time: stop,
        step: spec.step,
        ..MasterConfig::default()
    };
    let mut master = Master::new(cfg);
    let log = LogContext::Capture {
        instance: INSTANCE.to_string(),
        sink: Arc::clone(sink),
    };
    master.add_instance(INSTANCE, fmu.instantiate_with_log(INSTANCE, false, log)?)?;
    for (name, value) in &spec.starts {
        master.set_start(name, value)?;
    }
    for t in &spec.inputs {
        master.add_inputs(t.clone())?;
    }
    master.record(&spec.record)?;
    master.run()
}
