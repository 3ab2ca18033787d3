//! Reliability campaign (docs/robustness.md): fuzz findings turned into regression
//! tests, and the singular and extreme regimes of the table in docs/robustness.md,
//! each through the packaged FMUs' C ABI, FMI 2.0 and FMI 3.0.

mod common;

use common::{DescExt, Slave, Slave2, Slave3, StatePtr, Version, DISCARD, F0, OK, WARNING};

/// Runs a scenario generic in the slave on the FMI 2 and the FMI 3 FMU (skipped when
/// they are not built).
macro_rules! both {
    ($f:ident) => {{
        if let Some(fmu) = common::load(Version::Fmi2) {
            $f::<Slave2>(fmu);
        }
        if let Some(fmu) = common::load(Version::Fmi3) {
            $f::<Slave3>(fmu);
        }
    }};
}

/// Everything gettable plus the serialised FMU state: "the instance is unchanged".
fn fingerprint<S: Slave>(s: &mut S) -> (Vec<u64>, Vec<u8>) {
    let reals = s.all_reals().iter().map(|x| x.to_bits()).collect();
    let mut st: StatePtr = std::ptr::null_mut();
    assert_eq!(s.get_state(&mut st), OK);
    let bytes = s.serialize(st);
    assert_eq!(s.free_state(&mut st), OK);
    (reals, bytes)
}

/// Every signal finite, L = LM + LT to rounding, force balance (elastic and rigid).
fn assert_sane<S: Slave>(s: &mut S, ctx: &str) {
    let sig = s.signals();
    assert!(
        sig.iter().all(|x| x.is_finite()),
        "{ctx}: non-finite signal {sig:?}"
    );
    let (l, lm, lt) = (
        s.get("totalLength"),
        s.get("muscleLength"),
        s.get("tendonLength"),
    );
    assert!(
        lm > 0.0 && lt >= 0.0,
        "{ctx}: non-physical length with status OK (LM {lm}, LT {lt})"
    );
    let scale = l.abs().max(lm.abs()).max(lt.abs()).max(1.0);
    assert!(
        (l - lm - lt).abs() <= 4.0 * f64::EPSILON * scale,
        "{ctx}: L - LM - LT = {:e} (L {l}, LM {lm}, LT {lt})",
        l - lm - lt
    );
    let (ft, fm, fpe, fd) = (
        s.get("tendonForce"),
        s.get("activeForce"),
        s.get("passiveForce"),
        s.get("dampingForce"),
    );
    let fscale = ft.abs().max(fm.abs()).max(fpe.abs()).max(fd.abs()).max(F0);
    assert!(
        (ft - fm - fpe - fd).abs() <= 1e-12 * fscale,
        "{ctx}: FT - FM - FPE - FD = {:e}",
        ft - fm - fpe - fd
    );
}

fn init<S: Slave>(s: &mut S, inputs: &[(&str, f64)], rigid: bool) {
    if rigid {
        let vr = s.vr("tendonModel");
        assert_eq!(s.set_enum(&[vr], &[2]), OK, "{:?}", s.logs());
    }
    for (name, v) in inputs {
        assert_eq!(s.set(name, *v), OK, "set {name} = {v}: {:?}", s.logs());
    }
    assert_eq!(s.enter_init(None), OK, "{:?}", s.logs());
    assert_eq!(s.exit_init(), OK, "{:?}", s.logs());
}

// -------------------------------------------------------------------------------------
// Fuzz finding 1: totalLength / totalLengthRate beyond the physics clamp (1e30) were
// accepted; the outputs then used the clamped L, so L != LM + LT (and L + rate·h could
// overflow to infinity at the end of a step).
// -------------------------------------------------------------------------------------

fn length_limits<S: Slave>(fmu: &'static common::Fmu) {
    let mut s = S::new(fmu, "limits");
    init(&mut s, &[], false);
    // at the limit: accepted and consistent
    assert_eq!(s.set("totalLength", 1e30), OK, "{:?}", s.logs());
    assert_sane(&mut s, "L = 1e30");
    assert_eq!(s.set("totalLength", 0.14145), OK);
    for (name, v) in [
        ("totalLength", 1e31),
        ("totalLength", 1e300),
        ("totalLength", f64::MAX),
        ("totalLengthRate", 1e31),
        ("totalLengthRate", -1e300),
    ] {
        let before = fingerprint(&mut s);
        let st = s.set(name, v);
        common::scenarios::expect_error(&s, st, &[name], &format!("{name} = {v:e}"));
        assert!(
            before == fingerprint(&mut s),
            "{name} = {v:e}: refused but changed"
        );
    }
    // a step whose end point L + rate·h leaves the limit is discarded, state unchanged
    assert_eq!(s.set("totalLengthRate", 1e29), OK);
    let before = fingerprint(&mut s);
    let st = s.do_step(0.0, 100.0);
    assert_eq!(st, DISCARD, "step to L = 1e31: {:?}", s.logs());
    assert!(
        before == fingerprint(&mut s),
        "discarded step changed the instance"
    );
    // and a smaller step is fine
    assert_eq!(s.set("totalLengthRate", 1.0), OK);
    assert_eq!(s.do_step(0.0, 1e-3), OK, "{:?}", s.logs());
    assert_sane(&mut s, "after the retry");
}

#[test]
fn lengths_beyond_the_physics_clamp_are_refused() {
    both!(length_limits);
}

// -------------------------------------------------------------------------------------
// Singular and extreme regimes (table in docs/robustness.md)
// -------------------------------------------------------------------------------------

/// A fresh instance with warnings logged, initialised with `inputs`.
fn regime<S: Slave>(fmu: &'static common::Fmu, inputs: &[(&str, f64)], rigid: bool) -> S {
    let mut s = S::new(fmu, "regime");
    assert_eq!(s.set_debug_logging(true, &["logStatusWarning"]), OK);
    init(&mut s, inputs, rigid);
    s
}

/// `n` steps of `h` from the instance's time; every status OK and every state sane.
fn steps<S: Slave>(s: &mut S, t0: f64, n: usize, h: f64, ctx: &str) -> f64 {
    let mut t = t0;
    for k in 0..n {
        let st = s.do_step(t, h);
        assert_eq!(st, OK, "{ctx}: step {k} (t = {t}, h = {h}): {:?}", s.logs());
        t += h;
        assert_sane(s, &format!("{ctx}, step {k}"));
    }
    t
}

/// The warnings logged so far contain `needle` (a `Regions` flag set to true).
fn warned<S: Slave>(s: &S, needle: &str) -> bool {
    s.logs()
        .iter()
        .any(|m| m.status == WARNING && m.message.contains(needle))
}

fn tendon_snap<S: Slave>(fmu: &'static common::Fmu) {
    // active, taut at equilibrium; then L drops by 3 cm at once: LT < LTs
    let mut s = regime::<S>(fmu, &[("activation", 1.0)], false);
    let t = steps(&mut s, 0.0, 10, 1e-3, "snap: before");
    let lm = s.get("muscleLength");
    let lts = 0.01845;
    assert_eq!(s.set("totalLength", lm + lts - 0.03), OK);
    assert_sane(&mut s, "snap: at once");
    assert_eq!(s.get("tendonForce"), 0.0, "slack tendon carries no force");
    steps(&mut s, t, 200, 1e-3, "snap: after");
    // the active muscle shortens and takes the slack up again
    assert!(s.get("tendonForce") > 0.0, "tendon taut again after 0.2 s");
}

#[test]
fn tendon_snap_gives_zero_force_then_recovers() {
    both!(tendon_snap);
}

fn compressive<S: Slave>(fmu: &'static common::Fmu) {
    // passively stretched muscle (lambda ~ 1.6, FPE ~ F0), then the tendon goes slack:
    // the net force on the contractile element is compressive, tau + alpha < 0
    let mut s = regime::<S>(fmu, &[("totalLength", 0.215), ("activation", 0.0)], false);
    let lm = s.get("muscleLength");
    assert!(lm / 0.123 > 1.5, "lambda = {}", lm / 0.123);
    s.logs();
    assert_eq!(s.set("totalLength", lm - 0.01), OK);
    assert_sane(&mut s, "compressive: at once");
    let v = s.get("muscleVelocity");
    assert!(v < -9.0 * 0.25 * 1.23, "fast recoil, dLM/dt = {v}");
    // the warning is logged at the end of the step that entered the region
    steps(&mut s, 0.0, 1, 1e-4, "compressive");
    assert!(
        warned(&s, "compressive: true"),
        "a warning names the regularisation"
    );
    steps(&mut s, 1e-4, 100, 1e-3, "compressive");
}

#[test]
fn compressive_net_force_is_regularised_and_warned() {
    both!(compressive);
}

fn overstretch<S: Slave>(fmu: &'static common::Fmu) {
    for (l, a) in [(0.4, 0.0), (1.0, 1.0), (1e3, 0.5), (1e30, 1.0)] {
        let mut s = regime::<S>(fmu, &[("totalLength", l), ("activation", a)], false);
        let lm = s.get("muscleLength");
        assert!(lm / 0.123 > 1.5, "L = {l}: lambda = {}", lm / 0.123);
        assert!(
            warned(&s, "linearised: true"),
            "L = {l}: warning of the linear continuation"
        );
        steps(&mut s, 0.0, 20, 1e-3, &format!("overstretch L = {l}"));
        assert!(s.get("tendonForce") > F0, "L = {l}: large tendon force");
    }
}

#[test]
fn overstretch_uses_the_linear_continuations() {
    both!(overstretch);
}

fn muscle_to_zero<S: Slave>(fmu: &'static common::Fmu) {
    // L <= LTs: no state with LM > 0 has non-negative lengths, refused at initialisation
    // with an Error naming totalLength (issue 16: negative lengths came back with OK); with
    // law 2 also L below the shortest fibre's projection (minimumFiberLength = 0.5 LMopt =
    // 0.0615 m with the defaults), where the fibre is held
    for law in [1, 2] {
        let refused: &[(f64, f64)] = if law == 1 {
            &[(0.01845, 0.0), (0.01, 1.0), (0.0, 1.0)]
        } else {
            &[(0.01845, 0.0), (0.01, 1.0), (0.0, 1.0), (0.06, 1.0)]
        };
        for &(l, a) in refused {
            let mut s = S::new(fmu, "regime");
            let vr = s.vr("forceVelocityLaw");
            assert_eq!(s.set_enum(&[vr], &[law]), OK);
            assert_eq!(s.set("totalLength", l), OK);
            assert_eq!(s.set("activation", a), OK);
            assert_eq!(s.enter_init(None), OK);
            let st = s.exit_init();
            let what = format!("law {law}, L = {l}");
            common::scenarios::expect_error(&s, st, &["totalLength", "shortest"], &what);
        }
    }
    // L - LTs below minimumFiberLength but the fibre fits. Law 2: the fibre sits at
    // minimumFiberLength with a slack tendon. Law 1 keeps the thesis' equilibrium (the
    // just-taut tendon when inactive) and the fibre does not shorten further.
    for law in [1, 2] {
        for (l, a) in [(0.065, 0.0), (0.07, 1.0)] {
            let mut s = S::new(fmu, "regime");
            assert_eq!(s.set_debug_logging(true, &["logStatusWarning"]), OK);
            let vr = s.vr("forceVelocityLaw");
            assert_eq!(s.set_enum(&[vr], &[law]), OK);
            init(&mut s, &[("totalLength", l), ("activation", a)], false);
            let lm = s.get("muscleLength");
            if law == 2 {
                assert!((lm - 0.0615).abs() < 1e-6, "L = {l}: LM = {lm}");
                assert_eq!(s.get("tendonForce"), 0.0);
            } else if a == 0.0 {
                assert_eq!(lm, l - 0.01845, "L = {l}: the tendon just taut");
            }
            let lm0 = lm;
            let ctx = format!("law {law}, L = {l}");
            steps(&mut s, 0.0, 50, 1e-3, &format!("LM at minimum, {ctx}"));
            assert!(s.get("muscleLength") >= lm0.min(0.0615) - 1e-12, "{ctx}");
            // and from there back to a physiological length with a ramp
            assert_eq!(s.set("totalLengthRate", 1.0), OK);
            steps(&mut s, 0.05, 100, 1e-3, &format!("ramp back, {ctx}"));
            assert!(s.get("tendonForce") > 0.0, "{ctx}: taut again");
        }
    }
}

#[test]
fn muscle_length_to_zero_stays_finite() {
    both!(muscle_to_zero);
}

fn rigid_fast_lengthening<S: Slave>(fmu: &'static common::Fmu) {
    for rate in [0.2, 0.5, 10.0, 1e6, 1e30] {
        let mut s = regime::<S>(fmu, &[("activation", 1.0), ("totalLengthRate", rate)], true);
        assert!(
            rate < 0.27675 || warned(&s, "rigid_pole: true"),
            "rate {rate}: warning of the rigid-mode pole"
        );
        let ft = s.get("tendonForce");
        assert!(ft > 0.0 && ft.is_finite(), "rate {rate}: FT = {ft}");
        let n = if rate > 1.0 { 1 } else { 20 };
        let h = if rate > 1e3 { 1e-9 } else { 1e-3 };
        steps(&mut s, 0.0, n, h, &format!("rigid rate {rate}"));
    }
}

#[test]
fn rigid_lengthening_beyond_beta_is_linearised() {
    both!(rigid_fast_lengthening);
}

fn step_sizes<S: Slave>(fmu: &'static common::Fmu) {
    for rigid in [false, true] {
        for h in [1e-9, 1e-7, 1e-5, 1e-3, 1e-2, 0.1, 1.0] {
            let mut s = regime::<S>(fmu, &[("activation", 1.0)], rigid);
            let mut t = 0.0;
            let n = if h < 1e-6 { 50 } else { 5 };
            for k in 0..n {
                let (l, r) = common::scenarios::Case::sine_inputs(0.005, 2.0, k);
                assert_eq!(
                    s.set_real(&[s.vr("totalLength"), s.vr("totalLengthRate")], &[l, r]),
                    OK,
                    "{:?}",
                    s.logs()
                );
                t = steps(&mut s, t, 1, h, &format!("h = {h}, rigid {rigid}"));
            }
            assert_eq!(s.get("time"), t, "time advanced exactly");
        }
    }
}

#[test]
fn communication_steps_from_1e_9_to_1_s() {
    both!(step_sizes);
}

fn switching<S: Slave>(fmu: &'static common::Fmu) {
    for (rigid, h) in [(false, 1e-3), (false, 1e-5), (true, 1e-3)] {
        let mut s = regime::<S>(fmu, &[], rigid);
        let mut t = 0.0;
        for k in 0..1000 {
            assert_eq!(s.set("activation", (k % 2) as f64), OK);
            t = steps(
                &mut s,
                t,
                1,
                h,
                &format!("switching k {k}, rigid {rigid}, h {h}"),
            );
        }
    }
}

#[test]
fn activation_switching_every_step() {
    both!(switching);
}

// -------------------------------------------------------------------------------------
// Fuzz finding 2: in Initialization Mode the outputs are computed on the fly from the
// parameters set so far, which are validated together only at ExitInitializationMode;
// tendonStrainAtMaxForce = 2.4e-289 (LT0 = LTs in floating point) made tendonForce NaN,
// returned with OK.
// -------------------------------------------------------------------------------------

fn non_finite_outputs<S: Slave>(fmu: &'static common::Fmu) {
    let mut s = S::new(fmu, "nonfinite");
    assert_eq!(s.enter_init(None), OK);
    // since finding 5 this value is outside the parameter range and refused at once;
    // either way no get may answer OK with a non-finite value
    let _ = s.set("tendonStrainAtMaxForce", 2.4416035482154424e-289);
    assert_eq!(s.set("totalLength", 1e-320), OK);
    let vrs = fmu.desc.all_reals();
    for vr in vrs {
        let mut v = [0.0];
        let st = s.get_real(&[vr], &mut v);
        assert!(
            st != OK || v[0].is_finite(),
            "vr {vr}: OK with the non-finite value {}",
            v[0]
        );
    }
    assert_eq!(s.set("totalLength", 0.14145), OK);
    assert_eq!(s.exit_init(), OK, "{:?}", s.logs());
    assert_sane(&mut s, "after initialisation");
}

#[test]
fn an_ok_get_never_returns_a_non_finite_value() {
    both!(non_finite_outputs);
}

// -------------------------------------------------------------------------------------
// Fuzz finding 3: startTime = f64::MAX, then a doStep with h = 10 (or any h with
// t + h = inf) returned OK and set the FMU's time (and fmi3 lastSuccessfulTime) to
// infinity; a step with t + h == t in floating point made no progress in time.
// -------------------------------------------------------------------------------------

fn time_overflow<S: Slave>(s: &mut S, t0: f64) {
    for h in [1e300, f64::MAX]
        .into_iter()
        .filter(|h| (t0 + h).is_infinite())
    {
        let before = fingerprint(s);
        let st = s.do_step(t0, h);
        common::scenarios::expect_error(
            s,
            st,
            &["communicationStepSize"],
            &format!("t {t0:e} h {h:e}"),
        );
        assert!(
            before == fingerprint(s),
            "refused step changed the instance"
        );
    }
    if t0 > 1e10 {
        // h below the resolution of t: t + h == t
        let before = fingerprint(s);
        let st = s.do_step(t0, 1e-9);
        common::scenarios::expect_error(s, st, &["communicationStepSize"], "t + h == t");
        assert!(
            before == fingerprint(s),
            "refused step changed the instance"
        );
    }
}

#[test]
fn a_step_whose_end_time_overflows_is_refused() {
    for t0 in [f64::MAX, 1e300, 1e20] {
        if let Some(fmu) = common::load(Version::Fmi2) {
            let mut s = Slave2::new(fmu, "t-overflow");
            // SAFETY: live component.
            let st = unsafe { (s.api().setup_experiment)(s.raw(), 0, 0.0, t0, 0, 0.0) };
            assert_eq!(st, OK);
            assert_eq!(unsafe { (s.api().enter_initialization_mode)(s.raw()) }, OK);
            assert_eq!(s.exit_init(), OK);
            time_overflow(&mut s, t0);
        }
        if let Some(fmu) = common::load(Version::Fmi3) {
            let mut s = Slave3::new(fmu, "t-overflow");
            // SAFETY: live instance.
            let st =
                unsafe { (s.api().enter_initialization_mode)(s.raw(), false, 0.0, t0, false, 0.0) };
            assert_eq!(st, OK);
            assert_eq!(s.exit_init(), OK);
            time_overflow(&mut s, t0);
        }
    }
}

// -------------------------------------------------------------------------------------
// Fuzz finding 4: an FMU state taken before ExitInitializationMode, with parameters
// that are valid one by one but not together (validated only at ExitInitialization-
// Mode), serialised fine but its deserialisation was refused (the load validated the
// parameter set as a whole): the FMU could not read back its own state.
// -------------------------------------------------------------------------------------

/// The instance's FMU state taken, serialised and deserialised into a new state:
/// (the taken state, its bytes, the deserialised state, the status of deserialising).
fn state_reloaded<S: Slave>(s: &mut S) -> (StatePtr, Vec<u8>, StatePtr, i32) {
    let mut a: StatePtr = std::ptr::null_mut();
    assert_eq!(s.get_state(&mut a), OK);
    let bytes = s.serialize(a);
    let mut b: StatePtr = std::ptr::null_mut();
    let st = s.deserialize(bytes.as_ptr(), bytes.len(), &mut b);
    (a, bytes, b, st)
}

fn own_state_round_trip<S: Slave>(fmu: &'static common::Fmu) {
    let mut s = S::new(fmu, "roundtrip");
    // the fuzz case (LT0 overflowing) is refused at set since finding 5; the round
    // trip of a pre-initialisation state with parameters at their range limits
    let _ = s.set("tendonSlackLength", 1e10);
    let _ = s.set("tendonStrainAtMaxForce", 1e300);
    assert_eq!(s.set("tendonSlackLength", 10.0), OK);
    assert_eq!(s.set("tendonStrainAtMaxForce", 10.0), OK);
    assert_eq!(s.set("maxContractionVelocity", 1e-4), OK);
    let (a, bytes, mut b, st) = state_reloaded(&mut s);
    assert_eq!(st, OK, "own state refused: {:?}", s.logs());
    assert_eq!(s.serialize(b), bytes);
    assert_eq!(s.set_state(b), OK);
    assert_eq!(s.enter_init(None), OK);
    assert_eq!(s.exit_init(), OK, "{:?}", s.logs());
    // and the state of the initialised instance round-trips too
    let mut c: StatePtr = std::ptr::null_mut();
    assert_eq!(s.get_state(&mut c), OK);
    let bytes = s.serialize(c);
    assert_eq!(s.deserialize(bytes.as_ptr(), bytes.len(), &mut b), OK);
    assert_eq!(s.serialize(b), bytes);
    for mut x in [a, b, c] {
        assert_eq!(s.free_state(&mut x), OK);
    }
}

#[test]
fn a_state_taken_before_initialisation_round_trips() {
    both!(own_state_round_trip);
}

// -------------------------------------------------------------------------------------
// Fuzz finding 5: parameters of absurd magnitude were accepted (maxIsometricForce =
// 1e300 with maxContractionVelocity = 1e-10 passed ExitInitializationMode) and the
// outputs were NaN (inf - inf) after OK steps. Every parameter now has a documented
// magnitude range (docs/robustness.md); at its corners every output is finite.
// -------------------------------------------------------------------------------------

/// (name, min, max) of the parameter magnitude ranges (hill_physics::PARAM_RANGES).
const RANGES: [(&str, f64, f64); 15] = [
    ("maxIsometricForce", 1e-3, 1e7),
    ("optimalMuscleLength", 1e-4, 10.0),
    ("tendonSlackLength", 1e-4, 10.0),
    ("tendonStrainAtMaxForce", 1e-4, 10.0),
    ("tendonShapeFactor", 1e-3, 1e4),
    ("maxContractionVelocity", 1e-4, 1e3),
    ("hillCurvature", 1e-3, 1e2),
    ("forceLengthCenter", 1e-4, 10.0),
    ("forceLengthWidth", 1e-5, 10.0),
    ("passiveC1", 0.0, 1e4),
    ("passiveC2", 0.0, 1e4),
    // 1 itself is refused (the plateau must exceed tau0): the corner just above
    ("eccentricForceMax", 1.000001, 10.0),
    ("eccentricShapeFactor", 1e-2, 1e2),
    ("fiberDamping", 0.0, 10.0),
    ("pennationAngleAtOptimal", 0.0, hill_physics::PENNATION_MAX),
];

fn parameter_ranges<S: Slave>(fmu: &'static common::Fmu) {
    // the fuzz case
    let mut s = S::new(fmu, "ranges");
    assert_eq!(s.enter_init(None), OK);
    let st = s.set("maxIsometricForce", 1e300);
    common::scenarios::expect_error(&s, st, &["maxIsometricForce"], "F0 = 1e300");
    let st = s.set("maxContractionVelocity", 1.0378125e-10);
    common::scenarios::expect_error(&s, st, &["maxContractionVelocity"], "vmax = 1e-10");
    // each parameter just outside its range is refused, at its corners it works with
    // extreme inputs in both tendon modes
    for (name, lo, hi) in RANGES {
        for bad in [lo * 0.5, hi * 2.0].into_iter().filter(|b| *b > 0.0) {
            let mut s = S::new(fmu, "ranges");
            let st = s.set(name, bad);
            common::scenarios::expect_error(&s, st, &[name], &format!("{name} = {bad:e}"));
        }
        for value in [lo, hi] {
            for (rigid, law) in [(false, 1), (true, 1), (false, 2), (true, 2)] {
                for (l, a) in [(0.0, 1.0), (0.14145, 0.0), (0.14145, 1.0), (1e30, 1.0)] {
                    let ctx =
                        format!("{name} = {value:e}, rigid {rigid}, law {law}, L = {l}, a = {a}");
                    let mut s = S::new(fmu, "ranges");
                    assert_eq!(s.set(name, value), OK, "{ctx}: {:?}", s.logs());
                    let vr = s.vr("forceVelocityLaw");
                    assert_eq!(s.set_enum(&[vr], &[law]), OK, "{ctx}");
                    if l == 0.0 {
                        // no fibre fits a path of length 0: refused at initialisation
                        if rigid {
                            let vr = s.vr("tendonModel");
                            assert_eq!(s.set_enum(&[vr], &[2]), OK);
                        }
                        assert_eq!(s.set("totalLength", l), OK, "{ctx}");
                        assert_eq!(s.enter_init(None), OK, "{ctx}");
                        let st = s.exit_init();
                        common::scenarios::expect_error(&s, st, &["totalLength"], &ctx);
                        continue;
                    }
                    init(&mut s, &[("totalLength", l), ("activation", a)], rigid);
                    let sig = s.signals();
                    assert!(sig.iter().all(|x| x.is_finite()), "{ctx}: {sig:?}");
                    for k in 0..3 {
                        let st = s.do_step(k as f64 * 1e-3, 1e-3);
                        assert!(st == OK || st == DISCARD, "{ctx}: step {k}: {st}");
                        let sig = s.signals();
                        assert!(
                            sig.iter().all(|x| x.is_finite()),
                            "{ctx}: step {k}: {sig:?}"
                        );
                        if st != OK {
                            break;
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn parameters_have_magnitude_ranges_with_finite_outputs_at_the_corners() {
    both!(parameter_ranges);
}

// -------------------------------------------------------------------------------------
// Fuzz finding 6: a doStep with h = f64::MAX returned OK but left the integrator's
// next step size at 6·h = inf in the FMU state, so the serialised state was refused
// on deserialisation ("solver state: non-finite value inf").
// -------------------------------------------------------------------------------------

fn huge_step_state<S: Slave>(fmu: &'static common::Fmu) {
    for (a, h) in [
        (1.9308447891883463e-260, f64::MAX),
        (0.0, 1e308),
        (1.0, f64::MAX),
    ] {
        let mut s = regime::<S>(fmu, &[("activation", a)], false);
        let st = s.do_step(0.0, h);
        assert!(st == OK || st == DISCARD, "a {a}, h {h:e}: {st}");
        let (mut x, _bytes, mut y, st) = state_reloaded(&mut s);
        assert_eq!(st, OK, "a {a}, h {h:e}: own state refused: {:?}", s.logs());
        assert_eq!(s.free_state(&mut x), OK);
        assert_eq!(s.free_state(&mut y), OK);
    }
}

#[test]
fn the_state_after_a_huge_step_round_trips() {
    both!(huge_step_state);
}

// -------------------------------------------------------------------------------------
// Fuzz finding 7 (state_bytes target): a deserialised FMU state with solver work
// counters near u64::MAX made the next doStep overflow `Stats::add` (a panic with
// overflow checks, caught and poisoning the instance; silent wrap-around without).
// The counters saturate now.
// -------------------------------------------------------------------------------------

#[test]
fn solver_work_counters_saturate() {
    let mut total = stiff_ode::Stats {
        steps: u64::MAX - 1,
        rejected: u64::MAX,
        rhs_evals: u64::MAX,
        jac_evals: u64::MAX,
        lu_decomps: u64::MAX,
    };
    let one = stiff_ode::Stats {
        steps: 5,
        rejected: 1,
        rhs_evals: 1,
        jac_evals: 1,
        lu_decomps: 1,
    };
    total.add(&one);
    assert_eq!(total.steps, u64::MAX);
    assert_eq!(total.rejected, u64::MAX);
    assert_eq!(total.rhs_evals, u64::MAX);
    assert_eq!(total.jac_evals, u64::MAX);
    assert_eq!(total.lu_decomps, u64::MAX);
}
