//! Version-generic test scenarios, run by `tests/fmu_fmi2.rs` with [`Slave2`] and by
//! `tests/fmu_fmi3.rs` with [`Slave3`].

use super::*;

/// The `#[test]`s of one FMI version that each run one generic scenario on the test
/// file's packaged FMU (its `fmu()`): `scenario_tests!(Slave2);`.
#[allow(unused_macros)]
macro_rules! scenario_tests {
    ($slave:ty) => {
        scenarios::scenario_tests!($slave;
            model_description_value_references => value_references;
            lifecycle_isometric_twitch => lifecycle;
            wrong_state_calls_are_illegal_call_sequences => wrong_state;
            refused_values_leave_the_instance_unchanged => refused_values;
            refused_do_step_arguments => refused_steps;
            fmu_state_get_set_serialize => fmu_state;
            interleaved_instances_are_independent => interleaved;
            eight_threads_equal_sequential => threads;
            rigid_tendon_mode => rigid;
            tolerance_selection => tolerance_selection;
            input_semantics => input_semantics;
            fmu_state_restores_the_mode => fmu_state_restores_the_mode;
        );
    };
    ($slave:ty; $($test:ident => $scenario:ident;)*) => {$(
        #[test]
        fn $test() {
            let Some(fmu) = fmu() else { return };
            scenarios::$scenario::<$slave>(fmu);
        }
    )*};
}
#[allow(unused_imports)]
pub(crate) use scenario_tests;

/// The first step of a twitch, logSolver enabled, logs the solver statistics in
/// category logSolver.
pub fn log_solver_message<S: Slave>(s: &mut S) {
    Case::Twitch.init(s, None);
    Case::Twitch.step(s, 0);
    let logs = s.logs();
    assert!(
        logs.iter()
            .any(|m| m.category == "logSolver" && m.message.contains("RHS")),
        "no logSolver message: {logs:?}"
    );
}

/// Every function of `names` is exported by the FMU's binary.
pub fn assert_exports(fmu: &Fmu, names: &[&str]) {
    let missing: Vec<_> = names.iter().filter(|n| !fmu.has_symbol(n)).collect();
    assert!(missing.is_empty(), "not exported: {missing:?}");
}

/// The value references and causalities of a few variables in the model description
/// (FMI 3: and their types).
pub fn value_references<S: Slave>(fmu: &'static Fmu) {
    let types = fmu.version == Version::Fmi3;
    for (name, vr, causality, ty) in [
        ("totalLength", 1, "input", "Float64"),
        ("totalLengthRate", 2, "input", "Float64"),
        ("activation", 3, "input", "Float64"),
        ("tendonForce", 10, "output", "Float64"),
        ("muscleLength", 11, "output", "Float64"),
        ("tendonLength", 12, "output", "Float64"),
        ("tendonModel", 100, "parameter", "Enumeration"),
    ] {
        let v = fmu.desc.var(name);
        assert_eq!(
            (
                v.value_reference,
                format!("{:?}", v.causality).to_lowercase()
            ),
            (vr, causality.to_string()),
            "{name}"
        );
        if types {
            assert_eq!(format!("{:?}", v.var_type), ty, "{name}");
        }
    }
}

/// Number of 1 ms steps of the isometric twitch (0.3 s, MODEL.md §4).
pub const TWITCH_STEPS: usize = 300;

/// Input protocols the scenarios drive an instance with.
#[derive(Debug, Clone, Copy)]
pub enum Case {
    /// MODEL.md §4: LTs = 0.5 LMopt = 0.0615, L = LMopt + LTs = 0.1845,
    /// a = 1 for 0.1 <= t < 0.13, else 0 (steps 100..130 of 1 ms).
    Twitch,
    /// Sinusoidal stretch around the default start length, L and dL/dt set every
    /// step, constant activation; optionally rigid tendon.
    Sine {
        amp: f64,
        freq: f64,
        act: f64,
        rigid: bool,
    },
}

impl Case {
    /// [`Case::Sine`] with the rigid tendon.
    pub fn rigid_sine(amp: f64, freq: f64, act: f64) -> Self {
        Case::Sine {
            amp,
            freq,
            act,
            rigid: true,
        }
    }

    pub fn sine(amp: f64, freq: f64, act: f64) -> Self {
        Case::Sine {
            amp,
            freq,
            act,
            rigid: false,
        }
    }

    /// L and dL/dt of the sine at step k.
    pub fn sine_inputs(amp: f64, freq: f64, k: usize) -> (f64, f64) {
        let t = k as f64 * H;
        let w = 2.0 * std::f64::consts::PI * freq;
        (0.14145 + amp * (w * t).sin(), amp * w * (w * t).cos())
    }

    /// Parameters and start inputs, then initialisation (tolerance from the
    /// experiment, `None` = the FMU's default).
    pub fn init<S: Slave>(&self, s: &mut S, tolerance: Option<f64>) {
        match *self {
            Case::Twitch => {
                assert_eq!(s.set("tendonSlackLength", 0.0615), OK, "{:?}", s.logs());
                assert_eq!(s.set("totalLength", 0.1845), OK, "{:?}", s.logs());
                assert_eq!(s.set("activation", 0.0), OK, "{:?}", s.logs());
            }
            Case::Sine {
                amp,
                freq,
                act,
                rigid,
            } => {
                if rigid {
                    let vr = s.vr("tendonModel");
                    assert_eq!(s.set_enum(&[vr], &[2]), OK, "{:?}", s.logs());
                }
                let (l, r) = Self::sine_inputs(amp, freq, 0);
                assert_eq!(s.set("totalLength", l), OK, "{:?}", s.logs());
                assert_eq!(s.set("totalLengthRate", r), OK, "{:?}", s.logs());
                assert_eq!(s.set("activation", act), OK, "{:?}", s.logs());
            }
        }
        assert_eq!(s.enter_init(tolerance), OK, "{:?}", s.logs());
        assert_eq!(s.exit_init(), OK, "{:?}", s.logs());
    }

    /// Sets the inputs of step k (before the doStep from t_k = k h).
    pub fn apply<S: Slave>(&self, s: &mut S, k: usize) {
        match *self {
            Case::Twitch => {
                let a = if (100..130).contains(&k) { 1.0 } else { 0.0 };
                assert_eq!(s.set("activation", a), OK, "{:?}", s.logs());
            }
            Case::Sine { amp, freq, .. } => {
                let (l, r) = Self::sine_inputs(amp, freq, k);
                let vrs = [s.vr("totalLength"), s.vr("totalLengthRate")];
                assert_eq!(s.set_real(&vrs, &[l, r]), OK, "{:?}", s.logs());
            }
        }
    }

    /// Inputs of step k, then the step; returns the bits of every signal after it.
    pub fn step<S: Slave>(&self, s: &mut S, k: usize) -> Vec<u64> {
        self.apply(s, k);
        let st = s.do_step(k as f64 * H, H);
        assert_eq!(st, OK, "doStep {k}: {:?}", s.logs());
        s.signal_bits()
    }

    /// A fresh instance through `n` steps: the signal bits at t = 0 and after each step.
    pub fn run<S: Slave>(&self, fmu: &'static Fmu, name: &str, n: usize) -> Vec<Vec<u64>> {
        let mut s = S::new(fmu, name);
        self.init(&mut s, None);
        let mut rec = vec![s.signal_bits()];
        for k in 0..n {
            rec.push(self.step(&mut s, k));
        }
        rec
    }
}

/// Asserts an Error status and a logged Error message containing every needle.
pub fn expect_error<S: Slave>(s: &S, status: i32, needles: &[&str], what: &str) {
    let logs = s.logs();
    assert_eq!(status, ERROR, "{what}: status {status}, logs {logs:?}");
    assert!(
        logs.iter()
            .any(|m| m.status == ERROR && needles.iter().all(|n| m.message.contains(n))),
        "{what}: no Error message containing {needles:?}; got {logs:?}"
    );
}

/// FT - FM - FPE - FD within 1e-9 F0, L - LM - LT within 1e-12, all finite.
pub fn check_consistency<S: Slave>(s: &mut S, ctx: &str) {
    let sig = s.signals();
    assert!(
        sig.iter().all(|x| x.is_finite()),
        "{ctx}: non-finite signal {sig:?}"
    );
    let (ft, fm, fpe, fd) = (
        s.get("tendonForce"),
        s.get("activeForce"),
        s.get("passiveForce"),
        s.get("dampingForce"),
    );
    let res = ft - fm - fpe - fd;
    assert!(
        res.abs() <= 1e-9 * F0,
        "{ctx}: force balance FT - FM - FPE - FD = {res:e} (FT {ft}, FM {fm}, FPE {fpe}, FD {fd})"
    );
    let (l, lm, lt) = (
        s.get("totalLength"),
        s.get("muscleLength"),
        s.get("tendonLength"),
    );
    let res = l - lm - lt;
    assert!(
        res.abs() <= 1e-12,
        "{ctx}: length balance L - LM - LT = {res:e} (L {l}, LM {lm}, LT {lt})"
    );
}

/// Full lifecycle with the isometric twitch; re-run after Reset is bit-identical.
pub fn lifecycle<S: Slave>(fmu: &'static Fmu) {
    let mut s = S::new(fmu, "lifecycle");
    let mut runs = Vec::new();
    for run in 0..2 {
        Case::Twitch.init(&mut s, None);
        check_consistency(&mut s, "after initialisation");
        let mut rec = vec![s.signal_bits()];
        let mut peak = f64::NEG_INFINITY;
        for k in 0..TWITCH_STEPS {
            rec.push(Case::Twitch.step(&mut s, k));
            check_consistency(&mut s, &format!("run {run}, step {k}"));
            let t = s.get("time");
            assert!(
                (t - (k + 1) as f64 * H).abs() < 1e-12,
                "time {t} after step {k}"
            );
            peak = peak.max(s.get("tendonForce"));
        }
        assert!(
            peak > 50.0 && peak < 2.0 * F0,
            "twitch peak tendon force {peak} N implausible"
        );
        assert_eq!(s.terminate(), OK, "{:?}", s.logs());
        assert_eq!(s.reset(), OK, "{:?}", s.logs());
        runs.push(rec);
    }
    assert!(
        runs[0] == runs[1],
        "re-run after reset is not bit-identical"
    );
    // A fresh instance agrees too.
    let fresh = Case::Twitch.run::<S>(fmu, "fresh", TWITCH_STEPS);
    assert!(
        fresh == runs[0],
        "a fresh instance differs from the first run"
    );
    assert!(
        s.logs().iter().all(|m| m.status == OK),
        "unexpected messages"
    );
}

/// Calls in the wrong state: Error and "illegal call sequence".
pub fn wrong_state<S: Slave>(fmu: &'static Fmu) {
    const ICS: &str = "illegal call sequence";
    let mut s = S::new(fmu, "wrongState");
    let st = s.do_step(0.0, H);
    expect_error(&s, st, &[ICS], "doStep before initialisation");

    let vr = s.vr("tendonForce");
    let mut out = [0.0];
    let st = s.get_real(&[vr], &mut out);
    expect_error(&s, st, &[ICS], "getReal before enterInitializationMode");

    assert_eq!(s.enter_init(None), OK, "{:?}", s.logs());
    assert_eq!(s.exit_init(), OK, "{:?}", s.logs());
    let st = s.exit_init();
    expect_error(&s, st, &[ICS], "exitInitializationMode twice");

    let before = s.all_reals();
    let st = s.set("maxIsometricForce", 300.0);
    expect_error(
        &s,
        st,
        &[ICS, "maxIsometricForce"],
        "fixed parameter after init",
    );
    let st = s.set("tendonSlackLength", 0.02);
    expect_error(
        &s,
        st,
        &[ICS, "tendonSlackLength"],
        "fixed parameter after init",
    );
    let vr = s.vr("tendonModel");
    let st = s.set_enum(&[vr], &[2]);
    expect_error(&s, st, &[ICS, "tendonModel"], "tendonModel after init");
    assert_eq!(before, s.all_reals(), "refused calls changed the instance");

    // The instance still works after all the refusals.
    assert_eq!(s.do_step(0.0, H), OK, "{:?}", s.logs());
    assert_eq!(s.terminate(), OK);
    let st = s.do_step(H, H);
    expect_error(&s, st, &[ICS], "doStep after terminate");
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// One refused set call: Error, a message naming the variable, nothing changed.
fn refuse_real<S: Slave>(s: &mut S, vrs: &[u32], values: &[f64], needle: &str, what: &str) {
    let before = bits(&s.all_reals());
    let st = s.set_real(vrs, values);
    expect_error(s, st, &[needle], what);
    assert_eq!(before, bits(&s.all_reals()), "{what}: instance changed");
}

/// Input values refused in every mode (not finite, a negative length, an activation
/// outside [0, 1]), by the set of a value and by the step that would use it.
const BAD_INPUTS: &[(&str, f64)] = &[
    ("totalLength", f64::NAN),
    ("totalLength", f64::INFINITY),
    ("totalLength", f64::NEG_INFINITY),
    ("totalLength", -1.0),
    ("activation", 1.5),
    ("activation", -0.1),
    ("activation", f64::NAN),
    ("totalLengthRate", f64::NAN),
    ("totalLengthRate", f64::INFINITY),
];

/// Illegal values are refused with a message naming the variable; state unchanged.
pub fn refused_values<S: Slave>(fmu: &'static Fmu) {
    let mut s = S::new(fmu, "refused");
    // Instantiated: parameters and inputs may be set, but not read yet; check the
    // effect through Initialization Mode, where both are possible.
    assert_eq!(s.enter_init(None), OK);
    let vr = |n: &str| fmu.vr(n);
    let parameters: &[(&str, f64)] = &[
        ("maxIsometricForce", 0.0),
        ("maxIsometricForce", -289.0),
        ("tendonStrainAtMaxForce", 0.0),
        ("forceLengthWidth", -1.0),
        ("forceLengthWidth", 0.0),
        ("relativeTolerance", 0.0),
    ];
    for (name, value) in BAD_INPUTS.iter().chain(parameters) {
        refuse_real(
            &mut s,
            &[vr(name)],
            &[*value],
            name,
            &format!("{name} = {value} in Initialization Mode"),
        );
    }
    // tendonModel 3 (fmi2SetInteger / fmi3SetInt64).
    let tm = vr("tendonModel");
    for bad in [3, 0, -1] {
        let st = s.set_enum(&[tm], &[bad]);
        expect_error(&s, st, &["tendonModel"], &format!("tendonModel = {bad}"));
        let mut out = [0i64];
        assert_eq!(s.get_enum(&[tm], &mut out), OK);
        assert_eq!(out[0], 1, "tendonModel changed by a refused set");
    }
    // Unknown value reference.
    refuse_real(&mut s, &[9999], &[1.0], "9999", "unknown value reference");
    let st = s.set_enum(&[9999], &[1]);
    expect_error(&s, st, &["9999"], "unknown value reference (enum)");
    // Outputs and locals cannot be set.
    for name in [
        "tendonForce",
        "muscleLength",
        "tendonLength",
        "muscleVelocity",
    ] {
        refuse_real(&mut s, &[vr(name)], &[0.05], name, &format!("set {name}"));
    }
    // A real set on an enumeration and the other way round.
    refuse_real(
        &mut s,
        &[tm],
        &[2.0],
        "tendonModel",
        "setReal on an enumeration",
    );
    // Multi-value set calls with one bad value change none of the values, wherever
    // the bad value stands.
    let l = vr("totalLength");
    let a = vr("activation");
    let f0 = vr("maxIsometricForce");
    refuse_real(
        &mut s,
        &[l, a, f0],
        &[0.19, 0.5, 0.0],
        "maxIsometricForce",
        "multi-value set, bad value last",
    );
    refuse_real(
        &mut s,
        &[l, a, f0],
        &[f64::NAN, 0.5, 300.0],
        "totalLength",
        "multi-value set, bad value first",
    );
    refuse_real(
        &mut s,
        &[f0, l, 9999],
        &[300.0, 0.19, 1.0],
        "9999",
        "multi-value set, unknown vr last",
    );
    assert_eq!(s.exit_init(), OK, "{:?}", s.logs());

    // Step Mode: the inputs' refusals leave the trajectory untouched.
    refusals_along_a_run::<S>(fmu, "refusedStep", 20, |s, k, _| {
        for &(name, value) in BAD_INPUTS {
            let st = s.set(name, value);
            expect_error(
                s,
                st,
                &[name],
                &format!("{name} = {value} in Step Mode (step {k})"),
            );
        }
    });
}

/// Steps the sine case `steps` times; before each step `refuse(s, k, t)` makes calls
/// that must each be refused: the signals must be unchanged by them, and the run's
/// trajectory must be that of a run without them (bit for bit).
fn refusals_along_a_run<S: Slave>(
    fmu: &'static Fmu,
    name: &str,
    steps: usize,
    mut refuse: impl FnMut(&mut S, usize, f64),
) {
    let case = Case::sine(0.004, 3.0, 0.7);
    let reference = case.run::<S>(fmu, "reference", steps);
    let mut s = S::new(fmu, name);
    case.init(&mut s, None);
    for k in 0..steps {
        case.apply(&mut s, k);
        let t = k as f64 * H;
        let before = s.signal_bits();
        refuse(&mut s, k, t);
        assert_eq!(
            before,
            s.signal_bits(),
            "step {k}: refused calls changed the signals"
        );
        assert_eq!(s.do_step(t, H), OK, "{:?}", s.logs());
        assert_eq!(
            s.signal_bits(),
            reference[k + 1],
            "step {k}: trajectory changed"
        );
    }
}

/// doStep with an illegal step size or communication point: Error, nothing changed.
pub fn refused_steps<S: Slave>(fmu: &'static Fmu) {
    refusals_along_a_run::<S>(fmu, "refusedSteps", 10, |s, _, t| {
        for (tt, h, needle) in [
            (t, 0.0, "communicationStepSize"),
            (t, -H, "communicationStepSize"),
            (t, -0.0, "communicationStepSize"),
            (t, f64::NAN, "communicationStepSize"),
            (t, f64::INFINITY, "communicationStepSize"),
            (f64::NAN, H, "currentCommunicationPoint"),
            (t + 0.5, H, "currentCommunicationPoint"),
            (t + H, H, "currentCommunicationPoint"),
            (t - 1e-4, H, "currentCommunicationPoint"),
        ] {
            let before = s.signal_bits();
            let st = s.do_step(tt, h);
            expect_error(s, st, &[needle], &format!("doStep({tt}, {h}) at t = {t}"));
            assert_eq!(
                before,
                s.signal_bits(),
                "refused doStep changed the instance"
            );
        }
    });
}

/// Runs the twitch steps `from..to`, returning the signal bits after each.
fn twitch_steps<S: Slave>(s: &mut S, from: usize, to: usize) -> Vec<Vec<u64>> {
    (from..to).map(|k| Case::Twitch.step(s, k)).collect()
}

/// Get/set FMU state, serialisation, and refusal of corrupted serialisations.
pub fn fmu_state<S: Slave>(fmu: &'static Fmu) {
    let mut s = S::new(fmu, "state");
    Case::Twitch.init(&mut s, None);
    let k0 = 110; // inside the activation window
    twitch_steps(&mut s, 0, k0);
    let at_k0 = s.signal_bits();
    let mut st: StatePtr = std::ptr::null_mut();
    assert_eq!(s.get_state(&mut st), OK, "{:?}", s.logs());
    assert!(!st.is_null());
    let first = twitch_steps(&mut s, k0, k0 + 50);

    assert_eq!(s.set_state(st), OK, "{:?}", s.logs());
    assert_eq!(
        s.signal_bits(),
        at_k0,
        "set state did not restore the signals"
    );
    let second = twitch_steps(&mut s, k0, k0 + 50);
    assert!(
        first == second,
        "steps after set state are not bit-identical"
    );

    // Get into an existing state (overwrite) and back.
    assert_eq!(s.get_state(&mut st), OK, "{:?}", s.logs());
    let at_end = s.signal_bits();
    let more = twitch_steps(&mut s, k0 + 50, k0 + 60);
    assert_eq!(s.set_state(st), OK);
    assert_eq!(s.signal_bits(), at_end);
    assert!(more == twitch_steps(&mut s, k0 + 50, k0 + 60));

    // Serialise the state of k0 + 50, deserialise, set, continue: same.
    let bytes = s.serialize(st);
    assert!(!bytes.is_empty());
    let mut st2: StatePtr = std::ptr::null_mut();
    assert_eq!(
        s.deserialize(bytes.as_ptr(), bytes.len(), &mut st2),
        OK,
        "{:?}",
        s.logs()
    );
    assert!(!st2.is_null());
    assert_eq!(s.set_state(st2), OK, "{:?}", s.logs());
    assert_eq!(s.signal_bits(), at_end);
    assert!(more == twitch_steps(&mut s, k0 + 50, k0 + 60));
    // The deserialised state serialises to the same bytes.
    assert_eq!(s.serialize(st2), bytes, "serialize(deserialize(b)) != b");
    // Deserialise into an existing state.
    assert_eq!(s.deserialize(bytes.as_ptr(), bytes.len(), &mut st2), OK);
    assert_eq!(s.set_state(st2), OK);
    assert!(more == twitch_steps(&mut s, k0 + 50, k0 + 60));

    // A fresh instance restored from the bytes continues identically too.
    let mut other = S::new(fmu, "stateOther");
    Case::Twitch.init(&mut other, None);
    let mut st3: StatePtr = std::ptr::null_mut();
    assert_eq!(other.deserialize(bytes.as_ptr(), bytes.len(), &mut st3), OK);
    assert_eq!(other.set_state(st3), OK, "{:?}", other.logs());
    assert!(more == twitch_steps(&mut other, k0 + 50, k0 + 60));
    assert_eq!(other.free_state(&mut st3), OK);

    // Corrupted buffers: any single byte flipped, any truncation, any extension.
    let now = s.signal_bits();
    let mut bad = bytes.clone();
    for i in 0..bytes.len() {
        for mask in [0x01u8, 0x80, 0xFF] {
            bad[i] ^= mask;
            let mut slot: StatePtr = std::ptr::null_mut();
            let r = s.deserialize(bad.as_ptr(), bad.len(), &mut slot);
            let logs = s.logs();
            assert_eq!(
                r,
                ERROR,
                "byte {i} of {} xor {mask:#04x} accepted",
                bytes.len()
            );
            assert!(slot.is_null(), "byte {i}: a state was returned on Error");
            assert!(!logs.is_empty(), "byte {i}: no message for the refusal");
            bad[i] ^= mask;
        }
    }
    for len in 0..bytes.len() {
        let mut slot: StatePtr = std::ptr::null_mut();
        let r = s.deserialize(bytes.as_ptr(), len, &mut slot);
        let logs = s.logs();
        assert_eq!(
            r,
            ERROR,
            "truncation to {len} of {} bytes accepted",
            bytes.len()
        );
        assert!(slot.is_null());
        assert!(!logs.is_empty(), "truncation to {len}: no message");
    }
    let mut longer = bytes.clone();
    longer.push(0);
    let mut slot: StatePtr = std::ptr::null_mut();
    let r = s.deserialize(longer.as_ptr(), longer.len(), &mut slot);
    expect_error(&s, r, &[], "one trailing byte");
    // Refused deserialisation into an existing state leaves it intact.
    let r = s.deserialize(bytes.as_ptr(), bytes.len() - 1, &mut st2);
    expect_error(&s, r, &[], "truncated into an existing state");
    assert_eq!(
        s.serialize(st2),
        bytes,
        "existing state changed by a refusal"
    );
    assert_eq!(now, s.signal_bits(), "refusals changed the instance");

    // Too small a buffer for serialisation.
    let mut buf = vec![0u8; bytes.len()];
    let r = s.serialize_into(st, buf.as_mut_ptr(), bytes.len() - 1);
    expect_error(&s, r, &[], "serialize into a buffer one byte short");
    let r = s.serialize_into(st, buf.as_mut_ptr(), 0);
    expect_error(&s, r, &[], "serialize into a zero-byte buffer");
    let r = s.serialize_into(st, std::ptr::null_mut(), bytes.len());
    expect_error(&s, r, &[], "serialize into NULL");

    for slot in [&mut st, &mut st2] {
        assert_eq!(s.free_state(slot), OK, "{:?}", s.logs());
        assert!(slot.is_null(), "free state did not clear the slot");
    }
}

fn mixed_cases() -> Vec<Case> {
    vec![
        Case::Twitch,
        Case::sine(0.004, 2.0, 1.0),
        Case::sine(0.006, 1.0, 0.3),
        Case::sine(0.002, 5.0, 0.0),
        Case::rigid_sine(0.004, 2.0, 1.0),
        Case::sine(0.008, 0.5, 0.6),
        Case::sine(0.001, 8.0, 0.9),
        Case::sine(0.005, 3.0, 0.1),
    ]
}

/// Two instances stepped alternately equal each run alone.
pub fn interleaved<S: Slave>(fmu: &'static Fmu) {
    let (ca, cb) = (Case::Twitch, Case::sine(0.005, 2.0, 1.0));
    let alone_a = ca.run::<S>(fmu, "aloneA", TWITCH_STEPS);
    let alone_b = cb.run::<S>(fmu, "aloneB", TWITCH_STEPS);
    let mut a = S::new(fmu, "A");
    let mut b = S::new(fmu, "B");
    ca.init(&mut a, None);
    cb.init(&mut b, None);
    let mut ra = vec![a.signal_bits()];
    let mut rb = vec![b.signal_bits()];
    for k in 0..TWITCH_STEPS {
        // Set both instances' inputs before stepping either.
        ca.apply(&mut a, k);
        cb.apply(&mut b, k);
        assert_eq!(b.do_step(k as f64 * H, H), OK);
        assert_eq!(a.do_step(k as f64 * H, H), OK);
        ra.push(a.signal_bits());
        rb.push(b.signal_bits());
    }
    assert!(ra == alone_a, "instance A differs when interleaved");
    assert!(rb == alone_b, "instance B differs when interleaved");
}

/// Eight instances in eight threads equal the same eight run sequentially.
pub fn threads<S: Slave>(fmu: &'static Fmu) {
    let cases = mixed_cases();
    let sequential: Vec<_> = cases
        .iter()
        .map(|c| c.run::<S>(fmu, "sequential", TWITCH_STEPS))
        .collect();
    let parallel: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = cases
            .iter()
            .enumerate()
            .map(|(i, c)| scope.spawn(move || c.run::<S>(fmu, &format!("thread{i}"), TWITCH_STEPS)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, (p, q)) in parallel.iter().zip(&sequential).enumerate() {
        assert!(p == q, "case {i} ({:?}) differs in a thread", cases[i]);
    }
}

/// Rigid tendon: LT = LTs, LM = L - LTs, dLM/dt = dL/dt, dLT/dt = 0.
pub fn rigid<S: Slave>(fmu: &'static Fmu) {
    for (lts, act) in [(None, 1.0), (Some(0.0615), 0.5), (None, 0.0)] {
        let mut s = S::new(fmu, "rigid");
        if let Some(lts) = lts {
            assert_eq!(s.set("tendonSlackLength", lts), OK);
        }
        let case = Case::rigid_sine(0.004, 2.0, act);
        case.init(&mut s, None);
        let mut out = [0i64];
        assert_eq!(s.get_enum(&[s.vr("tendonModel")], &mut out), OK);
        assert_eq!(out[0], 2);
        let lts = s.get("tendonSlackLength");
        for k in 0..TWITCH_STEPS {
            case.step(&mut s, k);
            check_consistency(&mut s, &format!("rigid step {k}"));
            let (l, lm, lt) = (
                s.get("totalLength"),
                s.get("muscleLength"),
                s.get("tendonLength"),
            );
            assert_eq!(
                lt.to_bits(),
                lts.to_bits(),
                "step {k}: LT {lt} != LTs {lts}"
            );
            assert_eq!(
                lm.to_bits(),
                (l - lts).to_bits(),
                "step {k}: LM {lm} != L - LTs"
            );
            assert_eq!(
                s.get("muscleVelocity").to_bits(),
                s.get("totalLengthRate").to_bits(),
                "step {k}: dLM/dt != dL/dt"
            );
            assert_eq!(s.get("tendonVelocity"), 0.0, "step {k}: dLT/dt != 0");
            assert!(s.get("tendonForce") >= 0.0);
        }
    }
}

/// Output derivative of order 1 equals the velocity; order 2 is refused.
pub fn output_derivatives<S: Slave>(
    fmu: &'static Fmu,
    get: impl Fn(&mut S, u32, i32, &mut f64) -> i32,
) {
    for case in [
        Case::sine(0.004, 2.0, 1.0),
        Case::rigid_sine(0.004, 2.0, 1.0),
    ] {
        let mut s = S::new(fmu, "outputDerivatives");
        case.init(&mut s, None);
        let (lm, lt) = (s.vr("muscleLength"), s.vr("tendonLength"));
        for k in 0..50 {
            case.step(&mut s, k);
            let mut d = f64::NAN;
            assert_eq!(get(&mut s, lm, 1, &mut d), OK, "{:?}", s.logs());
            assert_eq!(
                d.to_bits(),
                s.get("muscleVelocity").to_bits(),
                "{case:?} step {k}: d muscleLength/dt != muscleVelocity"
            );
            assert_eq!(get(&mut s, lt, 1, &mut d), OK, "{:?}", s.logs());
            assert_eq!(
                d.to_bits(),
                s.get("tendonVelocity").to_bits(),
                "{case:?} step {k}: d tendonLength/dt != tendonVelocity"
            );
            let r = get(&mut s, lm, 2, &mut d);
            expect_error(&s, r, &["muscleLength"], "output derivative of order 2");
            let mv = s.vr("muscleVelocity");
            let r = get(&mut s, mv, 1, &mut d);
            expect_error(&s, r, &["muscleVelocity"], "output derivative of a local");
        }
    }
}

/// A fresh instance: `pre` (before any input is set), then the case's initialisation
/// with the experiment tolerance `tolerance`, then `n` steps.
fn run_with<S: Slave>(
    fmu: &'static Fmu,
    case: Case,
    n: usize,
    tolerance: Option<f64>,
    pre: impl Fn(&mut S),
) -> Vec<Vec<u64>> {
    let mut s = S::new(fmu, "runWith");
    pre(&mut s);
    case.init(&mut s, tolerance);
    let mut rec = vec![s.signal_bits()];
    for k in 0..n {
        rec.push(case.step(&mut s, k));
    }
    rec
}

/// docs/fmi.md "Tolerance": relativeTolerance if set, else the experiment
/// tolerance, else 1e-6.
pub fn tolerance_selection<S: Slave>(fmu: &'static Fmu) {
    let case = Case::sine(0.005, 2.0, 1.0);
    let n = 100;
    let none = |_: &mut S| {};
    let set_tol = |tol: f64| {
        move |s: &mut S| {
            assert_eq!(s.set("relativeTolerance", tol), OK, "{:?}", s.logs());
        }
    };
    let default = run_with::<S>(fmu, case, n, None, none);
    let exp_tight = run_with::<S>(fmu, case, n, Some(1e-10), none);
    let par_tight = run_with::<S>(fmu, case, n, None, set_tol(1e-10));
    let exp_default = run_with::<S>(fmu, case, n, Some(1e-6), none);
    let par_wins = run_with::<S>(fmu, case, n, Some(1e-10), set_tol(1e-6));
    assert!(
        default != exp_tight,
        "experiment tolerance 1e-10 has no effect"
    );
    assert!(
        exp_tight == par_tight,
        "experiment tolerance 1e-10 differs from relativeTolerance = 1e-10"
    );
    assert!(
        exp_default == default,
        "experiment tolerance 1e-6 differs from the default"
    );
    assert!(
        par_wins == default,
        "an explicit relativeTolerance does not win over the experiment tolerance"
    );
    // The tight run is close to the default one (both converge to the same solution).
    let lm = fmu
        .desc
        .real_signals()
        .iter()
        .position(|v| *v == fmu.vr("muscleLength"))
        .unwrap();
    for (a, b) in default.iter().zip(&exp_tight) {
        let (a, b) = (f64::from_bits(a[lm]), f64::from_bits(b[lm]));
        assert!((a - b).abs() < 1e-5 * 0.123, "LM {a} vs {b}");
    }
}

/// docs/fmi.md "Direct feed-through", "Input hold", "Masters that give only
/// totalLength", "Initialisation".
pub fn input_semantics<S: Slave>(fmu: &'static Fmu) {
    // Initialisation at static equilibrium: dLM/dt = 0.
    for (l, a) in [(0.14145, 0.0), (0.14145, 0.5), (0.1845, 1.0), (0.16, 0.3)] {
        let mut s = S::new(fmu, "equilibrium");
        assert_eq!(
            s.set_real(&[s.vr("totalLength"), s.vr("activation")], &[l, a]),
            OK
        );
        assert_eq!(s.enter_init(None), OK);
        assert_eq!(s.exit_init(), OK, "{:?}", s.logs());
        let v = s.get("muscleVelocity");
        assert!(
            v.abs() < 1e-9,
            "L {l}, a {a}: dLM/dt = {v} after initialisation"
        );
        check_consistency(&mut s, "after initialisation");
    }

    // Direct feed-through of totalLength onto tendonForce; the state stays.
    let mut s = S::new(fmu, "feedThrough");
    Case::Twitch.init(&mut s, None);
    for k in 0..120 {
        Case::Twitch.step(&mut s, k);
    }
    let before = s.signal_bits();
    let (l, lm, lt, ft) = (
        s.get("totalLength"),
        s.get("muscleLength"),
        s.get("tendonLength"),
        s.get("tendonForce"),
    );
    assert_eq!(s.set("totalLength", l + 1e-3), OK);
    assert_eq!(
        s.get("muscleLength").to_bits(),
        lm.to_bits(),
        "LM is a state"
    );
    assert!(
        (s.get("tendonLength") - (lt + 1e-3)).abs() < 1e-12,
        "LT does not follow L at once"
    );
    assert!(
        s.get("tendonForce") > ft + 1.0,
        "tendonForce does not rise at once with totalLength"
    );
    check_consistency(&mut s, "after setting totalLength");
    assert_eq!(s.set("totalLength", l), OK);
    assert_eq!(
        s.signal_bits(),
        before,
        "setting L back does not restore the outputs"
    );

    // Input hold: with a rate, totalLength reads back the extrapolated L(t_k + h);
    // without one (only totalLength ever set), L is extrapolated with the backward
    // difference of the last two values set (held in the first step).
    let mut s = S::new(fmu, "hold");
    Case::sine(0.005, 2.0, 1.0).init(&mut s, None);
    for k in 0..20 {
        let (l, r) = Case::sine_inputs(0.005, 2.0, k);
        assert_eq!(
            s.set_real(&[s.vr("totalLength"), s.vr("totalLengthRate")], &[l, r]),
            OK
        );
        assert_eq!(s.do_step(k as f64 * H, H), OK);
        assert_eq!(
            s.get("totalLength").to_bits(),
            (l + r * H).to_bits(),
            "step {k}"
        );
    }
    let mut s = S::new(fmu, "holdNoRate");
    Case::Twitch.init(&mut s, None);
    let mut prev = None;
    for k in 0..20 {
        let (l, _) = Case::sine_inputs(0.005, 2.0, k);
        assert_eq!(s.set("totalLength", l), OK);
        assert_eq!(s.do_step(k as f64 * H, H), OK);
        let expected = match prev {
            None => l,
            Some(p) => l + (l - p) / H * H,
        };
        assert_eq!(
            s.get("totalLength").to_bits(),
            expected.to_bits(),
            "step {k}"
        );
        assert_eq!(s.get("totalLengthRate"), 0.0, "the input itself is not set");
        prev = Some(l);
    }

    // Rigid mode with only totalLength: dL/dt is the backward difference.
    let mut s = S::new(fmu, "rigidDifference");
    assert_eq!(s.set_enum(&[s.vr("tendonModel")], &[2]), OK);
    let (l0, _) = Case::sine_inputs(0.005, 2.0, 0);
    assert_eq!(
        s.set_real(&[s.vr("totalLength"), s.vr("activation")], &[l0, 1.0]),
        OK
    );
    assert_eq!(s.enter_init(None), OK);
    assert_eq!(s.exit_init(), OK);
    assert_eq!(s.get("muscleVelocity"), 0.0, "rate before the first step");
    let mut prev = l0;
    for k in 0..50 {
        assert_eq!(s.do_step(k as f64 * H, H), OK);
        let (l, _) = Case::sine_inputs(0.005, 2.0, k + 1);
        assert_eq!(s.set("totalLength", l), OK);
        let v = s.get("muscleVelocity");
        assert_eq!(
            v.to_bits(),
            ((l - prev) / H).to_bits(),
            "step {k}: rigid dLM/dt {v} is not the backward difference"
        );
        check_consistency(&mut s, &format!("rigid difference step {k}"));
        prev = l;
    }
}

/// An FMU state restored into an instance in another mode must either be refused or
/// bring its mode along, so that the instance continues exactly as the one the state
/// was taken from (the FMU state is "the state of the FMU", its mode included).
pub fn fmu_state_restores_the_mode<S: Slave>(fmu: &'static Fmu) {
    let fresh = Case::Twitch.run::<S>(fmu, "fresh", 10);

    // A state taken right after instantiation, restored into a Step Mode instance.
    let mut pre = S::new(fmu, "pre");
    let mut st_pre: StatePtr = std::ptr::null_mut();
    assert_eq!(pre.get_state(&mut st_pre), OK);
    let mut a = S::new(fmu, "a");
    Case::Twitch.init(&mut a, None);
    for k in 0..5 {
        Case::Twitch.step(&mut a, k);
    }
    let r = a.set_state(st_pre);
    if r == OK {
        let st = a.do_step(0.0, H);
        expect_error(
            &a,
            st,
            &["illegal call sequence"],
            "doStep after restoring a state taken before initialisation",
        );
        let rerun = {
            Case::Twitch.init(&mut a, None);
            let mut rec = vec![a.signal_bits()];
            for k in 0..10 {
                rec.push(Case::Twitch.step(&mut a, k));
            }
            rec
        };
        assert!(
            rerun == fresh,
            "restored pre-initialisation state differs from fresh"
        );
    } else {
        expect_error(&a, r, &[], "set state across modes");
    }
    assert_eq!(pre.free_state(&mut st_pre), OK);

    // A Step Mode state restored into an instance that is only instantiated.
    let mut src = S::new(fmu, "src");
    Case::Twitch.init(&mut src, None);
    for k in 0..5 {
        Case::Twitch.step(&mut src, k);
    }
    let mut st: StatePtr = std::ptr::null_mut();
    assert_eq!(src.get_state(&mut st), OK);
    let mut b = S::new(fmu, "b");
    let r = b.set_state(st);
    if r == OK {
        let st5 = b.do_step(5.0 * H, H);
        assert_eq!(
            st5,
            OK,
            "doStep after restoring a Step Mode state into an instantiated instance: {:?}",
            b.logs()
        );
        Case::Twitch.step(&mut src, 5);
        assert_eq!(b.signal_bits(), src.signal_bits());
    } else {
        expect_error(&b, r, &[], "set state across modes");
    }
    assert_eq!(src.free_state(&mut st), OK);
}
