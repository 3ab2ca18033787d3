//! `cosim experiment NAME` end to end: each experiment runs into a temporary directory
//! through the `cosim` binary (the packaged FMUs, loaded through the C API), and its CSV
//! is checked against physical facts. Missing FMUs are packaged first.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use harness::Table;

/// Packages the FMUs the experiments use when they are missing; always true.
fn fmus_present() -> bool {
    for v in [2, 3] {
        for m in ["HillMuscle", "Limb", "HangingLoad"] {
            harness::import::packaged::fmu(v, m);
        }
    }
    true
}

/// Runs `cosim experiment NAME --out-dir OUT`; returns stdout (the summary).
fn experiment(name: &str, out: &Path, fmi: u32) -> String {
    let scenarios = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let o = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(["experiment", name, "--fmi", &fmi.to_string(), "--out-dir"])
        .arg(out)
        .arg("--scenarios")
        .arg(&scenarios)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "cosim experiment {name} failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let dir = out.join(name);
    assert!(dir.join("summary.txt").is_file());
    let pngs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "png"))
        .collect();
    assert!(!pngs.is_empty(), "no PNG in {}", dir.display());
    // Every plot decodes, and has its SVG beside it.
    for p in &pngs {
        let img = image::open(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(img.width() >= 600 && img.height() >= 300, "{}", p.display());
        let svg = std::fs::read_to_string(p.with_extension("svg")).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("time [s]"),
            "{}",
            p.display()
        );
    }
    stdout
}

fn table(out: &Path, name: &str) -> Table {
    Table::read_csv(out.join(name).join(format!("{name}.csv"))).unwrap()
}

fn c<'a>(t: &'a Table, n: &str) -> &'a [f64] {
    t.column(n).unwrap_or_else(|| panic!("no column {n}"))
}

fn idx(t: &Table, time: f64) -> usize {
    t.time.iter().position(|&x| x >= time - 1e-9).unwrap()
}

#[test]
fn isometric_twitch() {
    if !fmus_present() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for fmi in [2, 3] {
        experiment("isometric", dir.path(), fmi);
        let t = table(dir.path(), "isometric");
        let (l, lm, lt, ft) = (
            c(&t, "muscle.totalLength"),
            c(&t, "muscle.muscleLength"),
            c(&t, "muscle.tendonLength"),
            c(&t, "muscle.tendonForce"),
        );
        for i in 0..t.time.len() {
            assert!(
                (l[i] - lm[i] - lt[i]).abs() < 1e-12,
                "L != LM + LT at row {i}"
            );
            assert!((l[i] - 0.1845).abs() < 1e-15, "L not held constant");
            assert!(ft[i].is_finite() && ft[i] >= 0.0);
        }
        let (ip, fp) =
            ft.iter()
                .copied()
                .enumerate()
                .fold((0, 0.0), |a, (i, v)| if v > a.1 { (i, v) } else { a });
        assert!(
            t.time[ip] > 0.1 && t.time[ip] <= 0.1301,
            "peak at {}",
            t.time[ip]
        );
        assert!(fp > 250.0 && fp < 289.0, "peak {fp}");
        assert!(ft[idx(&t, 0.1) - 1] < 1e-9, "force before activation");
        assert!(
            ft[ft.len() - 1] < 0.01 * fp,
            "FT(0.3 s) = {}",
            ft[ft.len() - 1]
        );
        // The muscle shortens while active and stretches the tendon; back at the end.
        assert!(lm[idx(&t, 0.13)] < lm[0] - 1e-3);
        assert!((lm[lm.len() - 1] - lm[0]).abs() < 1e-5);
    }
}

#[test]
fn isotonic_lifts_only_while_active() {
    if !fmus_present() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let summary = experiment("isotonic", dir.path(), 2);
    assert!(summary.contains("quasi-static"), "{summary}");
    let t = table(dir.path(), "isotonic");
    let (a, l, on, ft, fpe) = (
        c(&t, "muscle.activation"),
        c(&t, "load.totalLength"),
        c(&t, "load.onSupport"),
        c(&t, "muscle.tendonForce"),
        c(&t, "muscle.passiveForce"),
    );
    let l0 = l[0];
    for i in 0..t.time.len() {
        // Off the support (lifted) only while active or shortly after (falling back).
        if on[i] < 0.5 {
            assert!(
                t.time[i] >= 1.0 && t.time[i] < 2.6,
                "lifted at t = {}",
                t.time[i]
            );
        }
        if a[i] < 0.5 && t.time[i] < 1.0 {
            assert_eq!(l[i], l0);
        }
        assert!(l[i] <= l0 + 1e-12, "below the support");
        assert!(ft[i].is_finite() && fpe[i] >= 0.0);
    }
    // During the hold the tendon carries the weight, the weight is up by ~3.6 cm.
    let ih = idx(&t, 2.0);
    assert!((ft[ih] - 100.0).abs() < 1.0, "FT in the hold {}", ft[ih]);
    assert!(l0 - l[ih] > 0.03, "lift {}", l0 - l[ih]);
    // Landed again at the end.
    assert!(on[on.len() - 1] > 0.5 && (l[l.len() - 1] - l0).abs() < 1e-12);
    let study = std::fs::read_to_string(dir.path().join("isotonic/coupling.csv")).unwrap();
    assert!(study.lines().count() >= 8);
}

#[test]
fn biceps_curl_report() {
    if !fmus_present() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    experiment("biceps-curl", dir.path(), 2);
    let t = table(dir.path(), "biceps-curl");
    let lt_e = c(&t, "elastic.tendonLength");
    let lt_r = c(&t, "rigid.tendonLength");
    let range = |y: &[f64]| {
        y.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - y.iter().copied().fold(f64::INFINITY, f64::min)
    };
    assert!(range(lt_e) > 1e-5, "elastic LT should vary");
    assert!(range(lt_r) == 0.0, "rigid LT must be constant");
    let l = c(&t, "limb.totalLength");
    for (k, m) in [("elastic", lt_e), ("rigid", lt_r)] {
        let lm = c(&t, &format!("{k}.muscleLength"));
        for i in 0..t.time.len() {
            assert!((lm[i] + m[i] - l[i]).abs() < 1e-9, "{k}: LM + LT != L");
        }
    }
    let report = std::fs::read_to_string(dir.path().join("biceps-curl/report.csv")).unwrap();
    let value = |prefix: &str| -> f64 {
        let line = report
            .lines()
            .find(|l| l.trim_start_matches('"').starts_with(prefix))
            .unwrap_or_else(|| panic!("no row {prefix}"));
        // "measure",unit,value at h,value at h/10
        line.rsplit(',').nth(1).unwrap().parse().unwrap()
    };
    for q in [
        "modified R^2; LM",
        "modified R^2; dLM/dt",
        "modified R^2; FM",
    ] {
        let r2 = value(&q.replace(';', ","));
        assert!(r2 <= 1.0 && r2.is_finite(), "{q} = {r2}");
        assert!(
            r2 > 0.99,
            "{q} = {r2}: same movement, curves should agree in shape"
        );
    }
    let we = value("muscle work abs(trapz(LM, FM)), elastic");
    let wr = value("muscle work abs(trapz(LM, FM)), rigid");
    assert!(we > 0.0 && wr > 0.0);
    let share = value("tendon-speed share dLT/dt / dL/dt, elastic, mean");
    assert!(share.abs() < 0.5, "tendon share {share}");
    assert!(dir.path().join("biceps-curl/report.md").is_file());
}

#[test]
fn curl_dynamic_settles_against_gravity() {
    if !fmus_present() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    experiment("curl-dynamic", dir.path(), 3);
    let t = table(dir.path(), "curl-dynamic");
    let (th, ft, tg) = (
        c(&t, "limb.elbowAngle"),
        c(&t, "muscle.tendonForce"),
        c(&t, "limb.gravityTorque"),
    );
    let n = t.time.len() - 1;
    // At rest until the activation starts; flexed at the end.
    assert!(th[idx(&t, 0.2)].abs() < 1e-9);
    assert!(th[n] > 0.5 && th[n] < 2.5, "final angle {}", th[n]);
    // Static balance at the end: r_m FT = gravity torque (r_m = 0.025 m).
    assert!(
        (0.025 * ft[n] + tg[n]).abs() < 0.02 * tg[n].abs(),
        "torque balance"
    );
}

#[test]
fn sinusoid_work_loops() {
    if !fmus_present() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    experiment("sinusoid", dir.path(), 2);
    let t = table(dir.path(), "sinusoid");
    let l = c(&t, "a0.totalLength");
    for (&time, &li) in t.time.iter().zip(l) {
        let want = 0.14145 + 0.05 * 0.123 * (2.0 * std::f64::consts::PI * time).sin();
        assert!((li - want).abs() < 1e-6, "L input at {time}");
    }
    // a = 0: passive only (no active force), FT = FPE + FD, small.
    let fm0 = c(&t, "a0.activeForce");
    assert!(fm0.iter().all(|&v| v == 0.0));
    let (ft0, fpe0, fd0) = (
        c(&t, "a0.tendonForce"),
        c(&t, "a0.passiveForce"),
        c(&t, "a0.dampingForce"),
    );
    for i in 0..t.time.len() {
        assert!((ft0[i] - fpe0[i] - fd0[i]).abs() < 1e-6 * (1.0 + ft0[i].abs()));
    }
    // Force grows with activation; each loop absorbs energy (positive work over a cycle).
    let last: Vec<usize> = (0..t.time.len()).filter(|&i| t.time[i] >= 2.0).collect();
    let mut prev_mean = -1.0;
    for n in ["a0", "a05", "a1"] {
        let ft = c(&t, &format!("{n}.tendonForce"));
        let mean = last.iter().map(|&i| ft[i]).sum::<f64>() / last.len() as f64;
        assert!(mean > prev_mean, "{n}: mean FT {mean}");
        prev_mean = mean;
        let w: f64 = last
            .windows(2)
            .map(|p| (l[p[1]] - l[p[0]]) * (ft[p[0]] + ft[p[1]]) / 2.0)
            .sum();
        assert!(w > 0.0, "{n}: loop work {w}");
    }
}
