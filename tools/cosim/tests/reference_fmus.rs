//! The FMI Reference FMUs (github modelica/Reference-FMUs), when REFERENCE_FMUS_DIR points
//! at a folder with them: simulated with their default experiment and compared with their
//! published reference results `<Model>_out.csv` (see docs/harness.md for the layout);
//! and every FMI 3 one with `<Alias>` elements run through `cosim simulate` with its default
//! outputs, whose columns must be fmpy's (aliases included) with each alias equal to its
//! variable. `bash scripts/reference-fmus.sh SRC_DIR` builds them and runs this file.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

use harness::import::md::{self, ModelDescription};
use harness::import::{Causality, FmiVersion, Fmu};
use harness::master::{Master, MasterConfig};
use harness::Table;

const MODELS: [&str; 6] = [
    "BouncingBall",
    "Dahlquist",
    "Feedthrough",
    "Resource",
    "Stair",
    "VanDerPol",
];

/// A lenient CSV reader: numeric columns only (strings and binaries are dropped).
fn read_numeric_csv(path: &Path) -> Option<Table> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()?
        .split(',')
        .map(|s| s.trim().trim_matches('"').to_string())
        .collect();
    let rows: Vec<Vec<Option<f64>>> = lines
        .map(|l| {
            l.split(',')
                .map(|s| match s.trim() {
                    "true" => Some(1.0),
                    "false" => Some(0.0),
                    x => x.parse().ok(),
                })
                .collect()
        })
        .collect();
    let keep: Vec<usize> = (1..header.len())
        .filter(|&c| rows.iter().all(|r| r.get(c).copied().flatten().is_some()))
        .collect();
    let mut t = Table::new(keep.iter().map(|&c| header[c].clone()).collect());
    for r in &rows {
        let vals: Vec<f64> = keep.iter().map(|&c| r[c].unwrap()).collect();
        t.push(r[0]?, &vals);
    }
    Some(t)
}

/// REFERENCE_FMUS_DIR; a relative path is taken from the workspace root (cargo runs the
/// tests in tools/cosim), as in `REFERENCE_FMUS_DIR=target/reference-fmus cargo test ...`.
fn reference_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(std::env::var_os("REFERENCE_FMUS_DIR")?);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    Some(if dir.is_relative() && !dir.exists() {
        root.join(dir)
    } else {
        dir
    })
}

fn find(dir: &Path, sub: &[&str], file: &str) -> Option<PathBuf> {
    sub.iter()
        .map(|s| dir.join(s).join(file))
        .find(|p| p.is_file())
}

fn run_one(
    fmu_path: &Path,
    reference: &Table,
    input: Option<&Path>,
) -> Result<(usize, f64), String> {
    let fmu = Fmu::load(fmu_path).map_err(|e| e.to_string())?;
    let md = fmu.model_description().clone();
    let de = md.default_experiment;
    let stop = de.stop_time.unwrap_or(1.0);
    let step = de.step_size.unwrap_or(stop / 500.0);
    let mut m = Master::new(MasterConfig {
        start_time: de.start_time.unwrap_or(0.0),
        stop_time: stop,
        step,
        ..MasterConfig::default()
    });
    m.add("ref", &fmu, false).map_err(|e| e.to_string())?;
    if let Some(p) = input {
        if let Some(t) = read_numeric_csv(p) {
            // Only the columns that are numeric inputs of this FMU version.
            let keep: Vec<usize> = t
                .names
                .iter()
                .enumerate()
                .filter(|(_, n)| {
                    md.variable(n)
                        .is_some_and(|v| v.causality == Causality::Input && v.var_type.is_numeric())
                })
                .map(|(i, _)| i)
                .collect();
            if !keep.is_empty() {
                let mut sel = Table::new(keep.iter().map(|&i| t.names[i].clone()).collect());
                for (k, time) in t.time.iter().enumerate() {
                    let row: Vec<f64> = keep.iter().map(|&i| t.columns[i][k]).collect();
                    sel.push(*time, &row);
                }
                m.add_inputs(sel).map_err(|e| e.to_string())?;
            }
        }
    }
    let names: Vec<String> = reference
        .names
        .iter()
        .filter(|n| {
            md.variable(n)
                .is_some_and(|v| v.var_type.is_numeric() && !v.is_array)
        })
        .cloned()
        .collect();
    m.record(&names).map_err(|e| e.to_string())?;
    let ours = m.run().map_err(|e| e.to_string())?;
    let mut compared = 0;
    let mut worst = 0.0f64;
    for (k, t) in reference.time.iter().enumerate() {
        let Some(j) = ours
            .time
            .iter()
            .position(|x| (x - t).abs() < 1e-9 * t.abs().max(1.0))
        else {
            continue;
        };
        for n in &names {
            let r = reference.column(n).unwrap()[k];
            let o = ours.column(n).unwrap()[j];
            worst = worst.max((r - o).abs() / r.abs().max(1.0));
            compared += 1;
        }
    }
    Ok((compared, worst))
}

#[test]
fn reference_fmus_match_their_reference_results() {
    let Some(dir) = reference_dir() else {
        eprintln!(
            "SKIP: REFERENCE_FMUS_DIR is not set (a folder with <Model>.fmu in fmi2/ and/or \
             fmi3/ (or 2.0/, 3.0/, or itself) and <Model>_out.csv next to them)"
        );
        return;
    };
    let mut ran = 0;
    let mut failures = Vec::new();
    for (version_dirs, label) in [(["fmi2", "2.0"], "FMI 2"), (["fmi3", "3.0"], "FMI 3")] {
        for model in MODELS {
            let fmu_name = format!("{model}.fmu");
            let Some(fmu) = find(&dir, &version_dirs, &fmu_name) else {
                continue;
            };
            let csv = format!("{model}_out.csv");
            let in_csv = format!("{model}_in.csv");
            let subs = [version_dirs[0], version_dirs[1], ".", model];
            let Some(ref_path) = find(&dir, &subs, &csv) else {
                eprintln!("{label} {model}: no {csv}, not compared");
                continue;
            };
            let reference = read_numeric_csv(&ref_path).expect("readable reference CSV");
            let input = find(&dir, &subs, &in_csv);
            match run_one(&fmu, &reference, input.as_deref()) {
                Ok((n, worst)) => {
                    eprintln!("{label} {model}: {n} values compared, worst relative difference {worst:.2e}");
                    ran += 1;
                    if n == 0 || worst > 1e-6 {
                        failures.push(format!("{label} {model}: {n} values, worst {worst:.2e}"));
                    }
                }
                Err(e) => failures.push(format!("{label} {model}: {e}")),
            }
        }
    }
    assert!(
        ran > 0,
        "REFERENCE_FMUS_DIR={} holds no Reference FMU",
        dir.display()
    );
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The result columns of fmpy 0.3.32 for the FMI 3 Reference FMU BouncingBall with its
/// default outputs, taken from one run by hand on the FMU built from the Reference-FMUs
/// sources (`print(fmpy.simulate_fmu("fmi3/BouncingBall.fmu").dtype.names)`, also with
/// `fmi_type="CoSimulation"`): the outputs in document order, then the alias `h_ft` of `h`.
const FMPY_BOUNCING_BALL_FMI3: [&str; 4] = ["time", "h", "v", "h_ft"];

/// modelDescription.xml of an FMU, parsed by the importer's reader (no binary loaded, so
/// FMUs that are not Co-Simulation, like Clocks, are read too).
fn read_model_description(fmu: &Path) -> Result<ModelDescription, String> {
    let file = std::fs::File::open(fmu).map_err(|e| e.to_string())?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| e.to_string())?;
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .map_err(|e| e.to_string())?
        .read_to_string(&mut xml)
        .map_err(|e| e.to_string())?;
    md::parse(&xml)
}

/// fmpy's column names for `fmu` with default outputs (Co-Simulation), when the python of
/// FMPY_PYTHON or .venv/bin/python has fmpy; `None` otherwise.
fn fmpy_columns(fmu: &Path) -> Option<Vec<String>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let py = std::env::var_os("FMPY_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join(".venv/bin/python"));
    let script = "import sys, fmpy\n\
                  r = fmpy.simulate_fmu(sys.argv[1], fmi_type='CoSimulation')\n\
                  print(fmpy.__version__)\n\
                  print(','.join(r.dtype.names))";
    let out = Command::new(&py)
        .args(["-c", script])
        .arg(fmu)
        .output()
        .map_err(|e| eprintln!("fmpy not run ({}: {e})", py.display()))
        .ok()?;
    if !out.status.success() {
        eprintln!(
            "fmpy not run for {} ({}): {}",
            fmu.display(),
            py.display(),
            String::from_utf8_lossy(&out.stderr)
                .lines()
                .last()
                .unwrap_or("")
        );
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines();
    let version = lines.next()?.to_string();
    let cols: Vec<String> = lines.next()?.split(',').map(str::to_string).collect();
    eprintln!("  fmpy {version}: {cols:?}");
    Some(cols)
}

/// `cosim simulate FMU` with default outputs: the CSV header and the table.
fn cosim_simulate(fmu: &Path, out: &Path) -> Result<(Vec<String>, Table), String> {
    let run = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .arg("simulate")
        .arg(fmu)
        .arg("--no-progress")
        .arg("--output")
        .arg(out)
        .output()
        .map_err(|e| e.to_string())?;
    if !run.status.success() {
        return Err(format!(
            "cosim simulate failed: {}",
            String::from_utf8_lossy(&run.stderr).trim()
        ));
    }
    let text = std::fs::read_to_string(out).map_err(|e| e.to_string())?;
    let header: Vec<String> = text
        .lines()
        .next()
        .unwrap_or("")
        .split(',')
        .map(|s| s.trim().trim_matches('"').to_string())
        .collect();
    let table = Table::read_csv(out).map_err(|e| e.to_string())?;
    Ok((header, table))
}

/// One FMI 3 FMU with aliases: its `cosim simulate` columns against fmpy's (the literal for
/// BouncingBall; a live fmpy run when available) and each alias column against its variable.
fn check_aliases(
    fmu: &Path,
    md: &ModelDescription,
    tmp: &Path,
    failures: &mut Vec<String>,
) -> Result<(), String> {
    let model = fmu.file_stem().unwrap().to_string_lossy().to_string();
    let out = tmp.join(format!("{model}_out.csv"));
    let (header, table) = cosim_simulate(fmu, &out)?;
    eprintln!("FMI 3 {model}: cosim simulate columns {header:?}");
    let mut expected: Vec<(String, Vec<String>)> = Vec::new();
    if model == "BouncingBall" {
        let lit = FMPY_BOUNCING_BALL_FMI3.iter().map(|s| s.to_string());
        expected.push(("fmpy 0.3.32 (recorded)".into(), lit.collect()));
    }
    if let Some(cols) = fmpy_columns(fmu) {
        expected.push(("fmpy (this run)".into(), cols));
    }
    if expected.is_empty() {
        eprintln!("  no fmpy columns to compare with (fmpy not available)");
    }
    for (what, cols) in &expected {
        if *cols != header {
            failures.push(format!(
                "FMI 3 {model}: cosim columns {header:?}, {what} {cols:?}"
            ));
        }
    }
    for alias in md.variables.iter().filter(|v| v.alias_of.is_some()) {
        let original = alias.alias_of.as_deref().unwrap();
        let v = md.variable(original).unwrap();
        if (alias.value_reference, alias.var_type) != (v.value_reference, v.var_type) {
            failures.push(format!(
                "FMI 3 {model}: alias {} is not read as {original}",
                alias.name
            ));
        }
        if v.causality != Causality::Output || !v.var_type.is_numeric() || v.is_array {
            continue; // not among the default outputs
        }
        let (Some(a), Some(o)) = (table.column(&alias.name), table.column(original)) else {
            failures.push(format!(
                "FMI 3 {model}: alias {} of output {original} is not a cosim column",
                alias.name
            ));
            continue;
        };
        let same = a.len() == o.len() && a.iter().zip(o).all(|(x, y)| x.to_bits() == y.to_bits());
        eprintln!(
            "  alias {} = {original}: {} values, {}",
            alias.name,
            a.len(),
            if same { "identical" } else { "DIFFERENT" }
        );
        if !same || a.is_empty() {
            failures.push(format!(
                "FMI 3 {model}: column {} differs from {original}",
                alias.name
            ));
        }
    }
    Ok(())
}

#[test]
fn fmi3_alias_columns_are_fmpys() {
    let Some(dir) = reference_dir() else {
        eprintln!(
            "SKIP: REFERENCE_FMUS_DIR is not set (a folder with the FMI 3 Reference FMUs \
             <Model>.fmu in fmi3/ (or 3.0/, or itself); bash scripts/reference-fmus.sh \
             SRC_DIR builds them)"
        );
        return;
    };
    let Some(fmi3) = ["fmi3", "3.0", "."]
        .iter()
        .map(|s| dir.join(s))
        .find(|d| d.join("BouncingBall.fmu").is_file())
    else {
        panic!(
            "REFERENCE_FMUS_DIR={} has no fmi3/BouncingBall.fmu",
            dir.display()
        );
    };
    let mut fmus: Vec<PathBuf> = std::fs::read_dir(&fmi3)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "fmu"))
        .collect();
    fmus.sort();
    let tmp = tempfile::tempdir().unwrap();
    let mut checked = Vec::new();
    let mut failures = Vec::new();
    for fmu in &fmus {
        let md = match read_model_description(fmu) {
            Ok(md) => md,
            // cosim simulates Co-Simulation FMUs only (Clocks is Scheduled Execution).
            Err(e) if e.contains("not a Co-Simulation FMU") => {
                eprintln!("{}: {e}, not simulated", fmu.display());
                continue;
            }
            Err(e) => {
                failures.push(format!("{}: {e}", fmu.display()));
                continue;
            }
        };
        if md.fmi_version == FmiVersion::Fmi2 {
            continue;
        }
        if md.variables.iter().all(|v| v.alias_of.is_none()) {
            continue;
        }
        checked.push(md.model_name.clone());
        if let Err(e) = check_aliases(fmu, &md, tmp.path(), &mut failures) {
            failures.push(format!("{}: {e}", fmu.display()));
        }
    }
    assert!(
        !checked.is_empty(),
        "no FMI 3 FMU with <Alias> elements in {} (BouncingBall has one)",
        fmi3.display()
    );
    assert!(failures.is_empty(), "{failures:#?}");
}
