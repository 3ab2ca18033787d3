//! `hillmuscle._native`: the Rust half of the `hillmuscle` Python package (python/hillmuscle
//! is the other half, and the documented API; docs/python.md).
//!
//! - [`single_fmu_bytes`]: the HillMuscle FMU (FMI 2.0 or 3.0) as the package tool wrote
//!   it when the extension was built (embedded bytes; Python writes them to a cache).
//! - [`package_set`]: a muscle-set FMU from an OpenSim model or a TOML muscle table, with
//!   the package tool's own functions (package/src/lib.rs) around the embedded prebuilt
//!   set library: no compiler per set.
//! - [`simulate`]: a run of one FMU through the project's master (tools/cosim,
//!   `harness::Master`) with input tables set at every communication point.
//!
//! Every error is a Python exception (ValueError, FileNotFoundError, OSError,
//! RuntimeError); the work runs without the GIL.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

mod sim;

/// The package tool's HillMuscle FMUs (build.rs).
static HILLMUSCLE_FMI2: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/HillMuscle-fmi2.fmu"));
static HILLMUSCLE_FMI3: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/HillMuscle-fmi3.fmu"));
/// The prebuilt set library (models/muscle-set), the same binary in every set FMU.
static SET_LIBRARY: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/libMuscleSet.so"));
/// The set's own table and the unit's table (package::SET_TABLE, package::UNIT_TABLE).
static SET_TABLE: &str = include_str!(concat!(env!("OUT_DIR"), "/MuscleSet.toml"));
static UNIT_TABLE: &str = include_str!(concat!(env!("OUT_DIR"), "/unit.toml"));
/// The FMUs' zip timestamp (build.rs: SOURCE_DATE_EPOCH or the commit time).
const EPOCH: &str = env!("HILLMUSCLE_EPOCH");

/// The HillMuscle FMU of FMI `fmi_version` (2 or 3) as bytes.
#[pyfunction]
fn single_fmu_bytes(py: Python<'_>, fmi_version: u32) -> PyResult<Bound<'_, PyBytes>> {
    let bytes = match fmi_version {
        2 => HILLMUSCLE_FMI2,
        3 => HILLMUSCLE_FMI3,
        v => return Err(PyValueError::new_err(format!("fmi_version {v}: 2 or 3"))),
    };
    Ok(PyBytes::new(py, bytes))
}

/// Writes the set FMU of `model` (an .osim or TOML muscle file) as `out_dir/<id>.fmu`, FMI
/// `fmi_version`; `force_velocity`: "eccentric-saturating" or "thesis" (OpenSim models);
/// `skip_unsupported`: leave muscles of unsupported classes out instead of refusing.
/// Returns (path, muscle names, mapping report, the ForceSet elements left out).
#[pyfunction]
#[pyo3(signature = (model, name, out_dir, fmi_version, force_velocity, skip_unsupported))]
fn package_set(
    py: Python<'_>,
    model: PathBuf,
    name: Option<String>,
    out_dir: PathBuf,
    fmi_version: u32,
    force_velocity: &str,
    skip_unsupported: bool,
) -> PyResult<(PathBuf, Vec<String>, String, String)> {
    let law = match force_velocity {
        "eccentric-saturating" => muscle_set::ForceVelocityLaw::EccentricSaturating,
        "thesis" => muscle_set::ForceVelocityLaw::Thesis,
        other => {
            return Err(PyValueError::new_err(format!(
                "force_velocity {other:?}: \"eccentric-saturating\" or \"thesis\""
            )))
        }
    };
    let opts = muscle_set::Options {
        force_velocity: law,
        skip_unsupported,
    };
    py.detach(|| write_set(&model, name.as_deref(), &out_dir, fmi_version, &opts))
        .map_err(PyValueError::new_err)
}

/// [`package_set`] without Python: the package tool's functions, the embedded library.
fn write_set(
    model: &Path,
    name: Option<&str>,
    out_dir: &Path,
    fmi_version: u32,
    opts: &muscle_set::Options,
) -> package::Result<(PathBuf, Vec<String>, String, String)> {
    package::check_platform()?;
    let fmi = package::fmi(fmi_version)?;
    let id = package::set_id(model, name)?;
    let tables = package::SetTables::from_text(SET_TABLE, UNIT_TABLE)?;
    let set = package::set_fmu(&tables, model, &id, opts)?;
    let skipped = package::skipped_report(model, &set.skipped);
    let bin = package::Binaries {
        lib: SET_LIBRARY,
        lib_path: Path::new("libMuscleSet.so (embedded in hillmuscle._native)"),
        dll: None,
    };
    let entries = package::fmu_entries(&set.table, &set.fragment, &bin, &set.resources, fmi)?;
    let path = out_dir.join(format!("{id}.fmu"));
    package::write_fmu(&path, &entries, package::zip_time(epoch()))?;
    Ok((path, set.muscles, set.report, skipped))
}

/// `SOURCE_DATE_EPOCH` at run time, else the build's timestamp.
fn epoch() -> i64 {
    std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or_else(|| EPOCH.parse().unwrap_or(0))
}

/// An input table from Python: (time, column names, columns), float64 bytes.
type InputTable<'py> = (Bound<'py, PyBytes>, Vec<String>, Vec<Bound<'py, PyBytes>>);
/// A result for Python: (names, time, columns as float64 bytes, the FMU's warnings).
type Output<'py> = (
    Vec<String>,
    Bound<'py, PyBytes>,
    Vec<Bound<'py, PyBytes>>,
    Vec<String>,
);

/// Runs `fmu` from the first to the last time of the first input table (the others are
/// held beyond their ends) with communication step `step`. `tables`: `(time, names, columns)`, each array as float64 bytes in native byte
/// order; the columns name FMU inputs and are linearly interpolated at every communication
/// point. `starts`: `(variable, value)` start values and parameters. `record`: the
/// variables to return. Returns `(names, time, columns, log)`: float64 bytes, and the
/// FMU's warnings (an error carries them in its message).
#[pyfunction]
#[pyo3(signature = (fmu, tables, starts, step, record))]
fn simulate<'py>(
    py: Python<'py>,
    fmu: PathBuf,
    tables: Vec<InputTable<'py>>,
    starts: Vec<(String, String)>,
    step: f64,
    record: Vec<String>,
) -> PyResult<Output<'py>> {
    let mut inputs = Vec::new();
    for (time, names, columns) in &tables {
        let cols: Vec<&[u8]> = columns.iter().map(|c| c.as_bytes()).collect();
        inputs.push(sim::table(time.as_bytes(), names, &cols).map_err(PyValueError::new_err)?);
    }
    let spec = sim::Spec {
        fmu,
        inputs,
        starts,
        step,
        record,
    };
    let (result, log) = py.detach(|| sim::run(&spec));
    let table = result.map_err(|e| to_py(e, &log))?;
    let columns = table
        .columns
        .iter()
        .map(|c| PyBytes::new(py, &sim::to_bytes(c)))
        .collect();
    let time = PyBytes::new(py, &sim::to_bytes(&table.time));
    Ok((table.names, time, columns, log))
}

/// The Python exception of a harness error, with the FMU's log lines: a missing file is
/// FileNotFoundError, other I/O OSError, a bad FMU, variable or configuration
/// ValueError, a failing FMU call RuntimeError.
fn to_py(e: harness::Error, log: &[String]) -> PyErr {
    use harness::Error as E;
    let mut msg = e.to_string();
    for line in log {
        msg.push_str("\n  FMU: ");
        msg.push_str(line);
    }
    match &e {
        E::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(msg)
        }
        E::Io { .. } => PyOSError::new_err(msg),
        E::Zip { .. } | E::ModelDescription { .. } | E::Variable { .. } | E::Config(_) => {
            PyValueError::new_err(msg)
        }
        _ => PyRuntimeError::new_err(msg),
    }
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(single_fmu_bytes, m)?)?;
    m.add_function(wrap_pyfunction!(package_set, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add("EPOCH", epoch())?;
    Ok(())
}
