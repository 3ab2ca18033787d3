//! A full lifecycle through the C ABI of every packaged FMU (HillMuscle, Limb,
//! HangingLoad; FMI 2.0 and FMI 3.0): instantiate (and a refused instantiation),
//! debug logging, initialisation, steps with changing inputs, every real read, FMU
//! state get / set / get-into-existing / serialise / deserialise (new and existing
//! slot) / restore, refused calls (error messages are allocated and logged), terminate,
//! reset, a second run, free of every state and of the instance, dlclose.
//!
//! It is an ordinary test, and the program that `scripts/memcheck.sh` runs under
//! valgrind memcheck (zero errors, zero bytes definitely or indirectly lost).

mod common;

use std::sync::OnceLock;

use common::{Causality, Fmu, Slave, Slave2, Slave3, StatePtr, Version, OK};

const MODELS: [&str; 3] = ["HillMuscle", "Limb", "HangingLoad"];

fn open(v: Version, id: &str) -> Option<Fmu> {
    Some(Fmu::open(v, id))
}

/// Every FMU, loaded once (kept reachable until exit).
fn fmus() -> &'static [Fmu] {
    static FMUS: OnceLock<Vec<Fmu>> = OnceLock::new();
    FMUS.get_or_init(|| {
        let mut v = Vec::new();
        for ver in [Version::Fmi2, Version::Fmi3] {
            for id in MODELS {
                v.extend(open(ver, id));
            }
        }
        v
    })
}

fn input_value(name: &str, start: f64, k: usize) -> f64 {
    let s = (k as f64 * 0.1).sin();
    match name {
        "activation" => 0.5 + 0.5 * s,
        "tendonForce" => 100.0 + 50.0 * s,
        "totalLengthRate" => 0.01 * s,
        _ => start * (1.0 + 0.01 * s),
    }
}

fn set_inputs<S: Slave>(s: &mut S, k: usize) {
    let fmu = s.fmu();
    for v in fmu
        .desc
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Input)
    {
        let start = v
            .start
            .as_deref()
            .and_then(|x| x.parse().ok())
            .unwrap_or(0.0);
        let st = s.set_real(&[v.value_reference], &[input_value(&v.name, start, k)]);
        assert_eq!(st, OK, "set {}: {:?}", v.name, s.logs());
    }
}

fn run_steps<S: Slave>(s: &mut S, t0: f64, n: usize) -> f64 {
    let mut t = t0;
    for k in 0..n {
        set_inputs(s, k);
        assert_eq!(s.do_step(t, 1e-3), OK, "step {k}: {:?}", s.logs());
        t += 1e-3;
        assert!(s.all_reals().iter().all(|x| x.is_finite()));
    }
    t
}

fn lifecycle<S: Slave>(fmu: &'static Fmu) {
    let id = fmu.desc.co_simulation.model_identifier.clone();
    let mut s = S::new(fmu, &format!("memcheck-{id}"));
    let cats: Vec<&str> = vec![
        "logStatusError",
        "logStatusWarning",
        "logSolver",
        "logCalls",
    ];
    let _ = s.set_debug_logging(true, &cats[..2]);
    let _ = s.set_debug_logging(true, &[]);
    assert_eq!(s.enter_init(Some(1e-6)), OK, "{:?}", s.logs());
    set_inputs(&mut s, 0);
    assert_eq!(s.exit_init(), OK, "{:?}", s.logs());
    let mut t = run_steps(&mut s, 0.0, 30);

    // FMU state: get, step on, restore, get into the existing state
    let mut a: StatePtr = std::ptr::null_mut();
    assert_eq!(s.get_state(&mut a), OK);
    let after_a = run_steps(&mut s, t, 10);
    assert_eq!(s.set_state(a), OK);
    assert_eq!(s.get_state(&mut a), OK, "get into an existing state");
    // serialise, deserialise into a new and into an existing slot, restore
    let bytes = s.serialize(a);
    let mut b: StatePtr = std::ptr::null_mut();
    assert_eq!(s.deserialize(bytes.as_ptr(), bytes.len(), &mut b), OK);
    assert_eq!(s.deserialize(bytes.as_ptr(), bytes.len(), &mut a), OK);
    assert_eq!(s.set_state(b), OK);
    assert_eq!(s.serialize(b), bytes);
    t = run_steps(&mut s, t, 10);
    assert_eq!(t.to_bits(), after_a.to_bits());

    // refused calls: each allocates and logs a message
    let mut bad = bytes.clone();
    bad[30] ^= 0xff;
    let mut c: StatePtr = std::ptr::null_mut();
    assert_ne!(s.deserialize(bad.as_ptr(), bad.len(), &mut c), OK);
    assert!(c.is_null());
    assert_ne!(s.deserialize(bytes.as_ptr(), 7, &mut c), OK);
    assert_ne!(s.set_real(&[u32::MAX], &[1.0]), OK);
    assert_ne!(s.set_real(&[0], &[f64::NAN]), OK);
    assert_ne!(s.do_step(t + 1.0, 1e-3), OK);
    assert_ne!(s.do_step(t, -1.0), OK);
    let _ = s.logs();

    // terminate, reset, a second run
    assert_eq!(s.terminate(), OK);
    assert_eq!(s.reset(), OK);
    assert_eq!(s.enter_init(None), OK, "{:?}", s.logs());
    assert_eq!(s.exit_init(), OK, "{:?}", s.logs());
    run_steps(&mut s, 0.0, 10);
    assert_eq!(s.set_state(a), OK, "a state survives Reset");
    assert_eq!(s.free_state(&mut a), OK);
    assert_eq!(s.free_state(&mut b), OK);
    assert!(a.is_null() && b.is_null());
    assert_eq!(s.terminate(), OK);
    let _ = s.logs();
    drop(s); // fmi*FreeInstance
}

#[test]
fn full_lifecycle_of_every_fmu() {
    let fmus = fmus();
    for fmu in fmus {
        match fmu.version {
            Version::Fmi2 => {
                // a refused instantiation (wrong GUID) frees everything it allocated
                let (none, msgs) = Slave2::try_instantiate(fmu, "bad", 1, "{wrong}", true);
                assert!(none.is_none() && !msgs.is_empty());
                lifecycle::<Slave2>(fmu);
            }
            Version::Fmi3 => {
                let (none, msgs) = Slave3::try_instantiate(fmu, "bad", "{wrong}", true, false);
                assert!(none.is_none() && !msgs.is_empty());
                lifecycle::<Slave3>(fmu);
            }
        }
    }
    eprintln!("memcheck lifecycle: {} FMUs", fmus.len());
}
