//! The FMI Reference FMUs (github modelica/Reference-FMUs), when REFERENCE_FMUS_DIR points
//! at a folder with them: simulated with their default experiment and compared with their
//! published reference results `<Model>_out.csv` (see docs/harness.md for the layout).

use std::path::{Path, PathBuf};

use harness::import::{Causality, Fmu};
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
    let Some(dir) = std::env::var_os("REFERENCE_FMUS_DIR").map(PathBuf::from) else {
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
