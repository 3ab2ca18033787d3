//! The packaged HillMuscle FMU through the harness library: FMI 2 and FMI 3 give
//! bit-identical results; fmpy agrees when it is installed; system runs with connections,
//! Gauss–Seidel, rejection and variable steps.

mod common;

use harness::import::Fmu;
use harness::master::{Connection, Master, MasterConfig, Rejection, Scheme, VariableStep};
use harness::system::System;
use harness::Table;

fn twitch() -> Table {
    Table::parse_csv(
        "time,activation\n0,0\n0.1,0\n0.1,1\n0.13,1\n0.13,0\n0.3,0\n",
        "twitch",
    )
    .unwrap()
}

const OUTS: [&str; 6] = [
    "tendonForce",
    "muscleLength",
    "tendonLength",
    "activeForce",
    "passiveForce",
    "muscleVelocity",
];

fn simulate(version: u32, cfg: MasterConfig, rigid: bool) -> Option<Table> {
    let path = common::hill_muscle_fmu(version)?;
    let fmu = Fmu::load(&path).unwrap();
    let mut m = Master::new(cfg);
    m.add("muscle", &fmu, false).unwrap();
    m.set_start("tendonSlackLength", "0.0615").unwrap();
    m.set_start("totalLength", "0.1845").unwrap();
    if rigid {
        m.set_start("tendonModel", "2").unwrap();
    }
    m.add_inputs(twitch()).unwrap();
    m.record(&OUTS.iter().map(|s| s.to_string()).collect::<Vec<_>>())
        .unwrap();
    Some(m.run().unwrap())
}

fn cfg() -> MasterConfig {
    MasterConfig {
        start_time: 0.0,
        stop_time: 0.3,
        step: 1e-3,
        ..MasterConfig::default()
    }
}

#[test]
fn fmi2_and_fmi3_bit_identical() {
    for rigid in [false, true] {
        let (Some(a), Some(b)) = (simulate(2, cfg(), rigid), simulate(3, cfg(), rigid)) else {
            return;
        };
        assert_eq!(a.time.len(), 301);
        assert_eq!(a, b, "FMI 2 and FMI 3 results differ (rigid = {rigid})");
        let ft = a.column("tendonForce").unwrap();
        let peak = ft.iter().cloned().fold(0.0, f64::max);
        assert!(peak > 50.0 && peak <= 289.0 + 1e-9, "twitch peak {peak}");
        assert!(ft.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn variable_step_with_rejection_matches_fixed() {
    let mut c = cfg();
    c.variable_step = Some(VariableStep {
        min_step: 1e-5,
        max_step: 1e-2,
    });
    c.rejection = Some(Rejection {
        on_discard: true,
        signals: vec![("tendonForce".into(), 2.0)],
        min_step: 1e-5,
    });
    let (Some(var), Some(fixed)) = (simulate(2, c, false), simulate(2, cfg(), false)) else {
        return;
    };
    // Steps are non-uniform and the tendon force never jumps by more than the limit.
    let ft = var.column("tendonForce").unwrap();
    assert!(ft.windows(2).all(|w| (w[1] - w[0]).abs() <= 2.0 + 1e-9));
    assert!(var.time.len() != fixed.time.len());
    assert_eq!(*var.time.last().unwrap(), 0.3);
    // The FMU integrates with error control whatever the step: same force at the end of
    // the plateau and after relaxation.
    for probe in [0.125, 0.3] {
        let i = var.time.iter().position(|t| *t >= probe).unwrap();
        let j = fixed
            .time
            .iter()
            .position(|t| *t >= var.time[i] - 1e-12)
            .unwrap();
        if (fixed.time[j] - var.time[i]).abs() < 1e-12 {
            let (x, y) = (ft[i], fixed.column("tendonForce").unwrap()[j]);
            assert!(
                (x - y).abs() < 1e-3 * y.abs().max(1.0),
                "t={probe}: {x} vs {y}"
            );
        }
    }
}

#[test]
fn two_instances_connected_gauss_seidel_and_jacobi() {
    let Some(path) = common::hill_muscle_fmu(2) else {
        return;
    };
    let Some(path3) = common::hill_muscle_fmu(3) else {
        return;
    };
    let run = |scheme: Scheme| {
        let a = Fmu::load(&path).unwrap();
        let b = Fmu::load(&path3).unwrap();
        let mut m = Master::new(MasterConfig {
            scheme,
            stop_time: 0.05,
            ..cfg()
        });
        m.add("driver", &a, false).unwrap();
        m.add("follower", &b, false).unwrap();
        m.set_start("driver.activation", "1").unwrap();
        // Nonsense physically, but exercises the plumbing: the follower's total length is
        // the driver's tendon length plus a constant offset via its own start value.
        m.connect(&Connection {
            from: "driver.muscleLength".into(),
            to: "follower.totalLength".into(),
            rate: Some("driver.muscleVelocity".into()),
            transform: None,
        })
        .unwrap();
        m.record(&[
            "driver.muscleLength".to_string(),
            "follower.totalLength".to_string(),
        ])
        .unwrap();
        m.run().unwrap()
    };
    for scheme in [Scheme::Jacobi, Scheme::GaussSeidel] {
        let t = run(scheme);
        // After each step the connection is propagated: the recorded input equals the
        // recorded source at every communication point.
        assert_eq!(t.columns[0], t.columns[1], "{scheme:?}");
    }
}

#[test]
fn system_file_example_runs() {
    if common::hill_muscle_fmu(2).is_none() || common::hill_muscle_fmu(3).is_none() {
        return;
    }
    let ex = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/twitch-elastic-rigid.toml");
    let sys = System::read(&ex).unwrap();
    let mut m = sys.build(None).unwrap();
    let t = m.run().unwrap();
    assert!(t.names.iter().any(|n| n == "elastic.tendonForce"));
    assert!(t.names.iter().any(|n| n == "rigid.tendonForce"));
    assert_eq!(*t.time.last().unwrap(), sys.file.stop_time);
}

#[test]
fn state_rollback_reproduces_step() {
    let Some(path) = common::hill_muscle_fmu(3) else {
        return;
    };
    let fmu = Fmu::load(&path).unwrap();
    let mut i = fmu.instantiate("m", false).unwrap();
    i.set("activation", 1.0).unwrap();
    i.enter_initialization_mode(None, 0.0, None).unwrap();
    i.exit_initialization_mode().unwrap();
    i.save_state().unwrap();
    i.do_step(0.0, 0.01, false).unwrap();
    let a = i.get("tendonForce").unwrap();
    i.restore_state().unwrap();
    i.do_step(0.0, 0.01, false).unwrap();
    let b = i.get("tendonForce").unwrap();
    assert_eq!(a.to_bits(), b.to_bits());
    i.terminate().unwrap();
}

/// fmpy's result of the same run, when python with fmpy is available.
#[test]
fn agrees_with_fmpy() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    // FMPY_PYTHON overrides the project's venv interpreter.
    let py = std::env::var_os("FMPY_PYTHON")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| root.join(".venv/bin/python"));
    if !py.is_file() {
        eprintln!(
            "SKIP: {} not found (scripts/test.sh creates it)",
            py.display()
        );
        return;
    }
    let has_fmpy = std::process::Command::new(&py)
        .args(["-c", "import fmpy"])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !has_fmpy {
        eprintln!("SKIP: fmpy is not installed in {}", py.display());
        return;
    }
    for version in [2, 3] {
        let Some(fmu) = common::hill_muscle_fmu(version) else {
            return;
        };
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.csv");
        std::fs::write(
            &input,
            "time,activation\n0,0\n0.1,0\n0.1,1\n0.13,1\n0.13,0\n0.3,0\n",
        )
        .unwrap();
        let out = dir.path().join("fmpy.csv");
        let script = format!(
            r#"
import fmpy, numpy as np
inp = np.genfromtxt(r"{input}", delimiter=",", names=True)
res = fmpy.simulate_fmu(r"{fmu}", start_time=0, stop_time=0.3, step_size=1e-3, output_interval=1e-3,
    start_values={{"tendonSlackLength": 0.0615, "totalLength": 0.1845}}, input=inp,
    output={outs:?})
fmpy.util.write_csv(r"{out}", res)
"#,
            input = input.display(),
            fmu = fmu.display(),
            out = out.display(),
            outs = OUTS.to_vec(),
        );
        let st = std::process::Command::new(&py)
            .args(["-c", &script])
            .status()
            .unwrap();
        assert!(st.success(), "fmpy run failed");
        let theirs = Table::read_csv(&out).unwrap();
        let ours = simulate(version, cfg(), false).unwrap();
        let n = theirs.time.len().min(ours.time.len());
        assert!(n > 250, "fmpy gave {} rows", theirs.time.len());
        let mut worst = 0.0f64;
        for name in OUTS {
            let a = ours.column(name).unwrap();
            let b = theirs.column(name).unwrap();
            for k in 0..n {
                assert!((ours.time[k] - theirs.time[k]).abs() < 1e-9);
                let d = (a[k] - b[k]).abs() / b[k].abs().max(1.0);
                worst = worst.max(d);
            }
        }
        eprintln!("FMI {version}: harness vs fmpy worst relative difference {worst:.3e}");
        assert!(worst < 1e-9, "harness vs fmpy: {worst}");
    }
}
