//! Cost of one value set or got through the C API of a packaged muscle-set FMU: the
//! `activation` input of every muscle set (`fmi2SetReal` / `fmi3SetFloat64`) and the
//! `tendonForce` output of every muscle got (`fmi2GetReal` / `fmi3GetFloat64`), in Step
//! Mode after initialisation, the FMU loaded through fmi-import (unzip, `dlopen`).
//!
//! Two call shapes per function: one call carrying one value per muscle (`all`), and
//! one call per muscle with a single value (`one`). The gets run with the outputs fresh
//! (no set in between), so they time the lookup and the copy, not the model's output
//! update. Printed: ns per value, the median of 7 repetitions of `ROUNDS` rounds over all
//! muscles.
//!
//! Run: `cargo bench -p bench --bench set_values` (after `cargo run --release -p
//! package`); `HILLBENCH_FMU_DIR` (default `<workspace>/target/fmu`) names the folder
//! of `fmi{2,3}/<SET>.fmu`, `HILLBENCH_SET` the set (default `Gait10dof18musc`), so the
//! same binary times an FMU packaged by an older build.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

use fmi_import::{Fmu, Instance};

const ROUNDS: usize = 20_000;

/// [`ROUNDS`], or `HILLBENCH_ROUNDS` (few, for an instruction count under callgrind).
fn rounds() -> usize {
    std::env::var("HILLBENCH_ROUNDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(ROUNDS)
}
const REPS: usize = 7;

fn fmu_path(fmi: u8) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = std::env::var_os("HILLBENCH_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/fmu"));
    let set = std::env::var("HILLBENCH_SET").unwrap_or_else(|_| "Gait10dof18musc".into());
    dir.join(format!("fmi{fmi}/{set}.fmu"))
}

/// The value references of `<muscle>.<name>`, in the model description's order.
fn vrs_of(inst: &Instance, name: &str) -> Vec<u32> {
    let suffix = format!(".{name}");
    inst.model_description()
        .variables
        .iter()
        .filter(|v| v.name.ends_with(&suffix))
        .map(|v| v.value_reference)
        .collect()
}

/// ns per value of `f` (one round handles `per_round` values): the median of [`REPS`].
fn ns_per_value(per_round: usize, mut f: impl FnMut(usize)) -> f64 {
    let mut t: Vec<f64> = (0..REPS)
        .map(|_| {
            let start = Instant::now();
            for k in 0..rounds() {
                f(k);
            }
            start.elapsed().as_secs_f64() * 1e9 / (rounds() * per_round) as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[REPS / 2]
}

fn main() {
    println!(
        "{:<5} {:<15} {:>8} {:>14} {:>14}",
        "FMI", "function", "muscles", "all ns/value", "one ns/value"
    );
    for fmi in [2u8, 3] {
        let path = fmu_path(fmi);
        let Ok(fmu) = Fmu::load(&path) else {
            eprintln!(
                "{}: cannot load (cargo run --release -p package)",
                path.display()
            );
            continue;
        };
        let mut inst = fmu.instantiate("bench", false).expect("instantiate");
        inst.enter_initialization_mode(None, 0.0, None)
            .expect("init");
        inst.exit_initialization_mode().expect("exit init");
        let a = vrs_of(&inst, "activation");
        let ft = vrs_of(&inst, "tendonForce");
        let n = a.len();
        assert!(n > 0 && ft.len() == n, "{}: no muscles", path.display());
        let vals = [vec![0.3; n], vec![0.4; n]];
        let (set, get) = if fmi == 2 {
            ("fmi2SetReal", "fmi2GetReal")
        } else {
            ("fmi3SetFloat64", "fmi3GetFloat64")
        };
        let set_all = ns_per_value(n, |k| inst.set_real(&a, &vals[k % 2]).expect("set"));
        let set_one = ns_per_value(n, |k| {
            for v in &a {
                inst.set_real(&[*v], &vals[k % 2][..1]).expect("set");
            }
        });
        let mut out = vec![0.0; n];
        inst.get_real(&ft, &mut out).expect("get"); // the outputs fresh from here on
        let get_all = ns_per_value(n, |_| {
            inst.get_real(&ft, &mut out).expect("get");
            black_box(&out);
        });
        let get_one = ns_per_value(n, |_| {
            for (v, o) in ft.iter().zip(out.iter_mut()) {
                inst.get_real(&[*v], std::slice::from_mut(o)).expect("get");
            }
            black_box(&out);
        });
        println!("{fmi:<5} {set:<15} {n:>8} {set_all:>14.1} {set_one:>14.1}");
        println!("{fmi:<5} {get:<15} {n:>8} {get_all:>14.1} {get_one:>14.1}");
    }
}
