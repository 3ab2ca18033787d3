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

/// Runs experiment `name` over FMI `fmi` into a fresh directory (the FMUs packaged first):
/// the directory (kept while the test reads it), the summary and the experiment's table.
fn run(name: &str, fmi: u32) -> (tempfile::TempDir, String, Table) {
    fmus_present();
    let dir = tempfile::tempdir().unwrap();
    let summary = experiment(name, dir.path(), fmi);
    let t = table(dir.path(), name);
    (dir, summary, t)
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
    let (dir, summary, r) = run("isotonic", 2);
    assert!(summary.contains("quasi-static"), "{summary}");
    // The run with the support released at lift-off: the weight then stretches the passive
    // muscle after deactivation until FPE = W.
    let (rel, lm, fpe_r, ft_r) = (
        c(&r, "load.released"),
        c(&r, "muscle.muscleLength"),
        c(&r, "muscle.passiveForce"),
        c(&r, "muscle.tendonForce"),
    );
    let n = r.time.len() - 1;
    let i_rel = rel.iter().position(|&x| x > 0.5).expect("never released");
    assert!(
        r.time[i_rel] > 1.0 && r.time[i_rel] < 1.01,
        "released at {}",
        r.time[i_rel]
    );
    assert!(rel[i_rel..].iter().all(|&x| x > 0.5));
    assert!(ft_r.iter().all(|f| f.is_finite()));
    assert!(lm[n] > 0.17 && lm[n] < 0.19, "end LM {}", lm[n]);
    assert!((fpe_r[n] - 100.0).abs() < 0.01, "end FPE {}", fpe_r[n]);
    assert!(
        (fpe(lm[n]) - 100.0).abs() < 0.01,
        "FPE(LM) by (4.9) {}",
        fpe(lm[n])
    );
    assert!((ft_r[n] - 100.0).abs() < 0.01);
    // The supported run (the scenario as `cosim run` runs it).
    let t = Table::read_csv(dir.path().join("isotonic/isotonic-support.csv")).unwrap();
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

/// FPE (docs/model.md 4.9) with the default parameters (docs/parameters.md), independent
/// of the FMU.
fn fpe(lm: f64) -> f64 {
    let (c1, c2, lmopt) = (2.01937, 0.531673, 0.123);
    let l = lm / lmopt;
    if l < 1.0 {
        return 0.0;
    }
    2.0 * c1 * l / lmopt * (l * l - 1.0) * (c2 * (l * l - 1.0).powi(2)).exp()
}

#[test]
fn isotonic_quasistatic_holds_the_weight() {
    let (_dir, summary, t) = run("isotonic-quasistatic", 2);
    assert!(summary.contains("FPE(LM) = W"), "{summary}");
    let (a, l, lm, lt, ft, fm, fpe_c) = (
        c(&t, "muscle.activation"),
        c(&t, "muscle.totalLength"),
        c(&t, "muscle.muscleLength"),
        c(&t, "muscle.tendonLength"),
        c(&t, "muscle.tendonForce"),
        c(&t, "muscle.activeForce"),
        c(&t, "muscle.passiveForce"),
    );
    assert_eq!(t.time[0], 0.0);
    assert!((t.time[t.time.len() - 1] - 4.0).abs() < 1e-12);
    // FT = W = 100 N exactly (the master's secant tolerance, 1e-9 N; stated: 1e-6 N) in
    // every row, L = LM + LT.
    for i in 0..t.time.len() {
        assert!(
            (ft[i] - 100.0).abs() < 1e-6,
            "FT = {} at t = {}",
            ft[i],
            t.time[i]
        );
        assert!((l[i] - lm[i] - lt[i]).abs() < 1e-12);
        let active = t.time[i] > 0.9995 && t.time[i] < 2.2005;
        assert_eq!(a[i] > 0.5, active, "a at t = {}", t.time[i]);
    }
    // LM starts at LMopt; the onset force is the quasi-static 209.7 N.
    let i1 = idx(&t, 1.0);
    assert!((lm[i1] - 0.123).abs() < 1e-9, "LM(1 s) = {}", lm[i1]);
    assert!((fm[i1] - 209.72).abs() < 0.01, "onset FM {}", fm[i1]);
    // The hold: F0 fL(LM) = W on the ascending limb.
    let lm_hold = 0.123 - 0.025125 * (2.0f64 * (289.0f64 / 100.0).ln()).sqrt();
    let ih = idx(&t, 2.2);
    assert!((lm[ih] - lm_hold).abs() < 1e-5, "hold LM {}", lm[ih]);
    // The end: the passive muscle carries W, FPE(LM) = W by (4.9).
    let n = lm.len() - 1;
    assert!(
        (fpe(lm[n]) - 100.0).abs() < 1e-3,
        "FPE(LM_end) = {}",
        fpe(lm[n])
    );
    assert!((fpe_c[n] - 100.0).abs() < 1e-3 && fm[n].abs() < 1e-9);
}

#[test]
fn curl_ascent_and_descent_from_a_given_force() {
    if !fmus_present() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // (name, given force, rigid LM at the start and the end, sign of the FOH work
    // difference rigid - elastic)
    for (name, f_given, lm0, lm1, sign) in [
        ("curl-ascent", 262.58831832631796, 0.112, 0.094, 1.0),
        ("curl-descent", 184.36368916314146, 0.150, 0.143, -1.0),
    ] {
        let summary = experiment(name, dir.path(), 2);
        assert!(summary.contains("given tendon force"), "{summary}");
        for file in [format!("{name}.csv"), format!("{name}-foh.csv")] {
            let t = Table::read_csv(dir.path().join(name).join(&file)).unwrap();
            let n = t.time.len() - 1;
            assert_eq!(n, 100, "{file}");
            // The elastic muscle starts at the given force.
            let ft = c(&t, "elastic.tendonForce");
            assert!((ft[0] - f_given).abs() < 1e-6, "{file}: FT(0) = {}", ft[0]);
            let lr = c(&t, "rigid_lts.muscleLength");
            assert!((lr[0] - lm0).abs() < 1e-9 && (lr[n] - lm1).abs() < 1e-9);
            // The loaded rigid tendon keeps the elastic tendon's length at the start.
            let (lt_e, lt_r) = (
                c(&t, "elastic.tendonLength"),
                c(&t, "rigid_loaded.tendonLength"),
            );
            assert!((lt_e[0] - lt_r[0]).abs() < 1e-12);
            assert!(lt_r.iter().all(|&x| (x - lt_r[0]).abs() < 1e-15));
            let l = c(&t, "elastic.totalLength");
            let lm = c(&t, "elastic.muscleLength");
            for i in 0..=n {
                assert!((l[i] - lm[i] - lt_e[i]).abs() < 1e-12);
            }
        }
        let report: Vec<Vec<String>> =
            std::fs::read_to_string(dir.path().join(name).join("report.csv"))
                .unwrap()
                .lines()
                .skip(1)
                .map(|l| l.split(',').map(str::to_string).collect())
                .collect();
        assert_eq!(report.len(), 8, "{name}: report rows");
        for row in &report {
            let r2_lm: f64 = row[3].parse().unwrap();
            assert!(r2_lm > 0.999 && r2_lm <= 1.0, "{name}: {row:?}");
            let dw: f64 = row[8].parse().unwrap();
            if row[0] == "foh" {
                assert_eq!(dw.signum(), sign, "{name}: {row:?}");
            }
        }
        // FOH: the loaded-length convention is nearer the elastic work than LT = LTs.
        let foh: Vec<f64> = report
            .iter()
            .filter(|r| r[0] == "foh" && r[1] == "10")
            .map(|r| r[8].parse::<f64>().unwrap().abs())
            .collect();
        assert!(foh[1] < foh[0], "{name}: {foh:?}");
    }
}

#[test]
fn biceps_curl_report() {
    let (dir, _, t) = run("biceps-curl", 2);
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
    let (_dir, _, t) = run("curl-dynamic", 3);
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
    let (_dir, _, t) = run("sinusoid", 2);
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

/// The gait experiment's data: the scenario file and its tables (data/opensim/...).
fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn gait_csv(dir: &Path, file: &str) -> Table {
    Table::read_csv(dir.join("gait").join(file)).unwrap()
}

#[test]
fn gait_elastic_rigid_and_cmc() {
    harness::import::packaged::fmu(2, "Gait10dof18musc");
    let dir = tempfile::tempdir().unwrap();
    let summary = experiment("gait", dir.path(), 2);
    assert!(summary.contains("soleus_r"), "{summary}");
    let (e, r, cmc) = (
        gait_csv(dir.path(), "gait-elastic.csv"),
        gait_csv(dir.path(), "gait-rigid.csv"),
        gait_csv(dir.path(), "gait-cmc.csv"),
    );
    assert_eq!(e.time, r.time);
    assert_eq!(e.time, cmc.time);
    let report = std::fs::read_to_string(dir.path().join("gait/report.csv")).unwrap();
    let mut lines = report.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 18, "one row per muscle");
    let value = |muscle: &str, column: &str| -> f64 {
        let j = header.iter().position(|h| *h == column).unwrap();
        let row = rows.iter().find(|r| r[0] == muscle).unwrap();
        row[j].parse().unwrap()
    };
    for row in &rows {
        let m = row[0];
        let (lm_e, lt_e, l, pen) = (
            c(&e, &format!("{m}.muscleLength")),
            c(&e, &format!("{m}.tendonLength")),
            c(&e, &format!("{m}.totalLength")),
            c(&e, &format!("{m}.pennationAngle")),
        );
        let lt_r = c(&r, &format!("{m}.tendonLength"));
        let lm_r = c(&r, &format!("{m}.muscleLength"));
        // the rigid tendon's length, except where the path is shorter than the fibre at
        // minimumFiberLength allows: the fibre is held there and the tendon goes slack
        let lt_rigid = lt_r.iter().cloned().fold(f64::MIN, f64::max);
        let lm_min = lm_r.iter().cloned().fold(f64::MAX, f64::min);
        for i in 0..e.time.len() {
            // the fibre's projection and the tendon make up the path (pennation)
            let proj = lm_e[i] * pen[i].cos();
            assert!(
                (proj + lt_e[i] - l[i]).abs() < 1e-9,
                "{m}: LM cos(alpha) + LT != L"
            );
            assert!(lm_e[i] > 0.0 && lt_e[i] >= 0.0, "{m}: negative length");
            assert!(
                lt_r[i] == lt_rigid || (lm_r[i] == lm_min && lt_r[i] < lt_rigid),
                "{m}: rigid LT must be constant unless the fibre is held at its minimum"
            );
        }
        for t in [&e, &r] {
            let ft = c(t, &format!("{m}.tendonForce"));
            assert!(ft.iter().all(|f| f.is_finite() && *f >= 0.0), "{m}: FT");
        }
        let r2 = value(m, "modified_R2_LM");
        assert!(r2 <= 1.0 && r2.is_finite(), "{m}: R^2 {r2}");
    }
    // forceVelocityLaw = 2 (the set's default from the .osim): no muscle's elastic peak
    // passes 2 F0 (with the thesis' pole the vasti reached 20-37 kN)
    for row in &rows {
        let m = row[0];
        let f0 = value(m, "F0");
        assert!(value(m, "peakFT_elastic") <= 2.0 * f0, "{m}: elastic peak");
        assert!(value(m, "peakFT_rigid") <= 2.0 * f0, "{m}: rigid peak");
        assert_eq!(value(m, "peakFT_elastic"), value(m, "peak_FT_elastic_N"));
    }
    // Law 1 beside it: the thesis' pole and activation-blind damper carry the vasti, at
    // a ~ 0.03, far past F0 (the reason for law 2), and law 2 is the closer to CMC there.
    for s in ["r", "l"] {
        let m = format!("vasti_{s}");
        let f0 = value(&m, "F0");
        assert!(
            value(&m, "peakFT_elastic_law1") > 2.0 * f0,
            "{m}: law-1 peak"
        );
        assert!(
            value(&m, "peakFT_rigid_law1") > 2.0 * f0,
            "{m}: law-1 rigid peak"
        );
        assert!(value(&m, "rms_elastic_cmc_N") < value(&m, "rms_elastic_cmc_law1_N"));
    }
    // The short-tendon muscle: the rigid assumption holds; the long-tendon plantarflexors:
    // the rigid tendon gets the force's course (r with CMC close to the elastic one) but
    // not the fibre's: the tendon takes > 40 % of the length change and R^2 of LM < 0.9.
    for s in ["r", "l"] {
        let bf = format!("bifemsh_{s}");
        assert!(value(&bf, "modified_R2_LM") > 0.99);
        assert!(value(&bf, "rms_FT_elastic_rigid_pct_F0") < 2.0);
        for m in [format!("gastroc_{s}"), format!("soleus_{s}")] {
            let (ce, cr) = (value(&m, "corr_elastic_cmc"), value(&m, "corr_rigid_cmc"));
            assert!(ce > 0.9 && cr > 0.9, "{m}: r elastic {ce}, rigid {cr}");
            assert!(value(&m, "modified_R2_LM") < 0.9, "{m}: R2 LM");
            assert!(value(&m, "tendon_speed_share") > 0.4, "{m}: share");
            assert!(value(&m, "LTs_over_LMopt") >= 5.0);
        }
    }
    // Kharazi et al. (2021): the Achilles tendon carries about 2 kN in walking. The peak of
    // gastrocnemius + soleus over the trial, with law 2, lands within +-50 % of it (another
    // subject and speed than Gait10dof18musc's); law 1's rigid tendon does not (the pole).
    let el1 = gait_csv(dir.path(), "gait-elastic-law1.csv");
    let ri1 = gait_csv(dir.path(), "gait-rigid-law1.csv");
    let achilles = |t: &Table, s: &str| -> f64 {
        let (g, so) = (
            c(t, &format!("gastroc_{s}.tendonForce")),
            c(t, &format!("soleus_{s}.tendonForce")),
        );
        let w0 = t.time.partition_point(|&x| x < 0.25 - 1e-9);
        (w0..t.time.len()).map(|i| g[i] + so[i]).fold(0.0, f64::max)
    };
    for s in ["r", "l"] {
        for (t, what) in [(&e, "elastic"), (&r, "rigid"), (&el1, "elastic law 1")] {
            let f = achilles(t, s);
            assert!((1000.0..=3000.0).contains(&f), "{s} {what}: Achilles {f} N");
        }
    }
    assert!(achilles(&ri1, "r") > 3000.0);
    // Fukunaga et al. (2001): in single support the gastrocnemius fascicles stay nearly
    // isometric while the tendon lengthens (about 7 mm). The elastic tendon takes more of
    // the stretch than the fibre; the rigid tendon leaves all of it to the fibre.
    for s in ["r", "l"] {
        let m = format!("gastroc_{s}");
        let dl = value(&m, "single_support_dL_mm");
        let (dlm, dlt) = (
            value(&m, "single_support_dLM_elastic_mm"),
            value(&m, "single_support_dLT_elastic_mm"),
        );
        assert!(
            dl > 10.0,
            "{m}: the musculotendon lengthens in single support ({dl} mm)"
        );
        assert!(
            dlt > 5.0 && dlt > dlm,
            "{m}: tendon {dlt} mm, fibre {dlm} mm"
        );
        assert!(value(&m, "single_support_dLM_rigid_mm") > 0.9 * dl);
        let (a, b) = (
            value(&m, "single_support_start_s"),
            value(&m, "single_support_end_s"),
        );
        assert!(b - a > 0.3 && b - a < 0.6, "{m}: single support {a}..{b} s");
    }
    assert!(dir.path().join("gait/report.md").is_file());
}

/// Runs `cosim experiment gait` on a copy of the scenario whose lengths and excitation
/// tables were changed by `edit(file name, text) -> text`; returns the error output.
fn gait_fails_with(edit: impl Fn(&str, String) -> String) -> String {
    let fmu = harness::import::packaged::fmu(2, "Gait10dof18musc");
    let dir = tempfile::tempdir().unwrap();
    let data = repo().join("data/opensim/Gait10dof18musc");
    for f in [
        "walk_lengths.csv",
        "walk_cmc_excitations.csv",
        "walk_cmc_forces.csv",
        "subject01_walk_IK.mot",
    ] {
        let text = std::fs::read_to_string(data.join(f)).unwrap();
        std::fs::write(dir.path().join(f), edit(f, text)).unwrap();
    }
    let scenario = std::fs::read_to_string(repo().join("scenarios/gait.toml"))
        .unwrap()
        .replace(
            "../target/fmu/fmi2/Gait10dof18musc.fmu",
            &fmu.display().to_string(),
        )
        .replace(
            "../data/opensim/Gait10dof18musc",
            &dir.path().display().to_string(),
        );
    let sc = dir.path().join("scenarios");
    std::fs::create_dir(&sc).unwrap();
    std::fs::write(sc.join("gait.toml"), scenario).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(["experiment", "gait", "--scenarios"])
        .arg(&sc)
        .arg("--out-dir")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert!(!o.status.success(), "bad data accepted");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Rewrites one column of a CSV text: `f(time, value) -> value`.
fn edit_column(text: &str, column: &str, f: impl Fn(f64, &str) -> String) -> String {
    let mut out = String::new();
    let mut j = None;
    for line in text.lines() {
        if line.starts_with('#') {
        } else if j.is_none() {
            j = Some(line.split(',').position(|n| n == column).unwrap());
        } else {
            let mut fields: Vec<String> = line.split(',').map(str::to_string).collect();
            let t: f64 = fields[0].parse().unwrap();
            let k = j.unwrap();
            fields[k] = f(t, &fields[k]);
            out.push_str(&fields.join(","));
            out.push('\n');
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// [`gait_fails_with`] `column` of data file `file` set to `value` for the times in
/// `window`.
fn gait_fails_with_value(
    file: &str,
    column: &str,
    window: std::ops::Range<f64>,
    value: &str,
) -> String {
    gait_fails_with(|f, text| {
        if f != file {
            return text;
        }
        edit_column(&text, column, |t, v| {
            if window.contains(&t) {
                value.into()
            } else {
                v.into()
            }
        })
    })
}

#[test]
fn gait_bad_data_is_named() {
    // A muscle missing in the lengths table.
    let err = gait_fails_with(|f, text| {
        if f != "walk_lengths.csv" {
            return text;
        }
        let header = text.lines().find(|l| !l.starts_with('#')).unwrap();
        let keep: Vec<usize> = header
            .split(',')
            .enumerate()
            .filter(|(_, n)| !n.starts_with("soleus_l."))
            .map(|(i, _)| i)
            .collect();
        text.lines()
            .map(|l| {
                if l.starts_with('#') {
                    return format!("{l}\n");
                }
                let f: Vec<&str> = l.split(',').collect();
                let row: Vec<&str> = keep.iter().map(|&i| f[i]).collect();
                format!("{}\n", row.join(","))
            })
            .collect()
    });
    assert!(
        err.contains("walk_lengths.csv")
            && err.contains("soleus_l.totalLength")
            && err.contains("muscle soleus_l"),
        "{err}"
    );
    // A motion outside the model's range: vasti_r shorter than its tendon slack length.
    let err = gait_fails_with_value("walk_lengths.csv", "vasti_r.totalLength", 1.0..1.2, "0.15");
    assert!(
        err.contains("vasti_r.totalLength")
            && err.contains("tendon slack length")
            && err.contains("walk_lengths.csv"),
        "{err}"
    );
    // An excitation the FMU would refuse (> 1).
    let err = gait_fails_with_value(
        "walk_cmc_excitations.csv",
        "tib_ant_l.excitation",
        0.5..0.6,
        "1.5",
    );
    assert!(
        err.contains("tib_ant_l.excitation") && err.contains("[0, 1]"),
        "{err}"
    );
    // A column naming no muscle of the FMU.
    let err = gait_fails_with(|f, text| {
        if f != "walk_cmc_excitations.csv" {
            return text;
        }
        text.replace("tib_ant_l.excitation", "tib_post_l.excitation")
    });
    assert!(
        err.contains("tib_post_l.excitation") && err.contains("names no muscle"),
        "{err}"
    );
}

/// Runs `cosim gait ARGS --out OUT`; (success, stdout + stderr).
fn cosim_gait(args: &[&str], out: &Path) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .arg("gait")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
    (o.status.success(), text)
}

#[test]
fn cosim_gait_runs_a_set_over_lengths_with_a_constant_activation() {
    let fmu = repo().join("target/fmu/fmi2/Gait10dof18musc.fmu");
    if !fmu.is_file() {
        harness::import::packaged::fmu(2, "HillMuscle"); // packages target/fmu
    }
    let data = repo().join("data/opensim/Gait10dof18musc");
    let dir = tempfile::tempdir().unwrap();
    // a motion whose right knee is renamed: no right-leg events, so no single support
    // for the left leg's muscles (their window is the right leg's swing)
    let mot = std::fs::read_to_string(data.join("subject01_walk_IK.mot")).unwrap();
    let mot_path = dir.path().join("walk.mot");
    std::fs::write(&mot_path, mot.replace("knee_angle_r", "knee_r")).unwrap();
    let lengths = data.join("walk_lengths.csv");
    let (l, m, f) = (
        lengths.to_str().unwrap(),
        mot_path.to_str().unwrap(),
        fmu.to_str().unwrap(),
    );
    let out = dir.path().join("out");
    let (ok, text) = cosim_gait(
        &[
            "--fmu",
            f,
            "--lengths",
            l,
            "--activation",
            "0.3",
            "--motion",
            m,
            "--stop",
            "1.5",
        ],
        &out,
    );
    assert!(ok, "{text}");
    let report = std::fs::read_to_string(out.join("report.csv")).unwrap();
    let head: Vec<&str> = report.lines().next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = report
        .lines()
        .skip(1)
        .map(|r| r.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 18);
    for r in &rows {
        let name = r[0];
        let peak: f64 = r[col("peakFT_elastic")].parse().unwrap();
        let f0: f64 = r[col("F0")].parse().unwrap();
        // a = 0.3 along the walk: some force, below the eccentric plateau
        assert!(peak > 0.0 && peak < 1.8 * f0, "{name}: {peak}");
        assert_eq!(
            r[col("corr_elastic_cmc")],
            "NaN",
            "{name}: no reference given"
        );
        let start = r[col("single_support_start_s")];
        assert_eq!(start == "NaN", name.ends_with("_l"), "{name}: {start}");
    }
    assert!(out.join("scenario.toml").is_file() && out.join("gait.png").is_file());
    // named refusals
    let (ok, text) = cosim_gait(&["--fmu", f, "--lengths", l, "--activation", "1.5"], &out);
    assert!(
        !ok && text.contains("--activation 1.5: outside the excitation's range"),
        "{text}"
    );
    let (ok, text) = cosim_gait(
        &[
            "--fmu",
            f,
            "--lengths",
            l,
            "--activation",
            "0.3",
            "--start",
            "-1",
        ],
        &out,
    );
    assert!(
        !ok && text.contains("walk_lengths.csv: covers 0 .. 2.5 s"),
        "{text}"
    );
}
