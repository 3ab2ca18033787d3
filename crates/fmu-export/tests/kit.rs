//! The export layer tested on its own test model (`tests/counter/Counter.toml`: exact
//! exponential decay, one variable of every supported type), without HillMuscle: the
//! state machine, all-or-nothing sets, the rollback of a failed step, the outputs-stale
//! flag, the generated binding (starts, Int32, Boolean, Enumeration, derivatives), the
//! FMU state with the checks of a set call, and `logCalls` with arguments.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::Mutex;

use fmu_export::{
    Direct, DirectionalDerivatives, Log, Model, ModelError, ModelExchange, OutputDerivatives,
    VariableInfo,
};

include!(concat!(env!("OUT_DIR"), "/model_info.rs"));

#[derive(Debug, Clone, Default)]
pub struct Counter {
    u: f64,
    u_dot: f64,
    fail: bool,
    rate: f64,
    x0: f64,
    mode: Mode,
    max_steps: i32,
    x: f64,
    steps: i32,
    initialized: bool,
    out_x: f64,
    out_dx: f64,
    /// How often the layer asked for the outputs (not part of the FMU state's meaning).
    updates: u64,
}

impl Model for Counter {
    fn update_outputs(&mut self) {
        self.updates += 1;
        self.out_x = if self.initialized { self.x } else { self.x0 };
        self.out_dx = match self.mode {
            Mode::Decay => -self.rate * self.out_x,
            Mode::Hold => 0.0,
        };
    }

    fn exit_initialization(&mut self, _log: &Log) -> Result<(), ModelError> {
        self.x = self.x0;
        self.initialized = true;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &Log) -> Result<(), ModelError> {
        let x = self.x;
        // Changes made before a failure must not survive it (the layer restores).
        self.steps += 1;
        self.x = f64::NAN;
        if self.fail {
            return Err(ModelError::step_failed("x", t, h, "failNextStep is set"));
        }
        if self.steps > self.max_steps {
            return Err(ModelError::error("maxSteps exceeded"));
        }
        self.x = match self.mode {
            Mode::Decay => x * (-self.rate * h).exp(),
            Mode::Hold => x,
        };
        Ok(())
    }
}

impl OutputDerivatives for Counter {
    fn get_output_derivative(&mut self, var: &VariableInfo, _order: i32) -> Result<f64, String> {
        Err(format!("'{}' has no derivative", var.name))
    }
}

/// Model Exchange: the one state x, dx/dt = -rate x (xRate).
impl ModelExchange for Counter {
    fn get_continuous_states(&self, x: &mut [f64]) {
        x[0] = if self.initialized { self.x } else { self.x0 };
    }
    fn set_continuous_states(&mut self, x: &[f64]) {
        self.x = x[0];
    }
    fn get_nominals(&self, x: &mut [f64]) {
        x[0] = 1.0;
    }
}

impl DirectionalDerivatives for Counter {
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, String> {
        Ok(match (unknown, known) {
            (vr::X, vr::X) => 1.0,
            (vr::X_RATE, vr::X) if self.mode == Mode::Decay => -self.rate,
            _ => 0.0,
        })
    }
}

fmu_export::export_fmu!(Counter);

#[test]
fn model_exchange_state_machine_states_and_derivatives() {
    let mut m = Direct::<Counter>::new_model_exchange();
    m.set_f64(vr::RATE, 2.0).unwrap();
    let mut x = [0.0];
    m.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [1.0], "x0 before initialisation");
    m.exit_initialization().unwrap();
    // Event Mode: no states may be set, no Co-Simulation step taken
    let e = m.set_continuous_states(&[0.5]).unwrap_err();
    assert!(e.contains("not allowed in Event Mode"), "{e}");
    let e = m.do_step(0.0, 0.1).unwrap_err();
    assert!(
        e.contains("Co-Simulation function") && e.contains("Model Exchange"),
        "{e}"
    );
    m.enter_continuous_time_mode().unwrap();
    let mut dx = [0.0];
    m.get_derivatives(&mut dx).unwrap();
    assert_eq!(dx, [-2.0]);
    m.set_time(0.25).unwrap();
    assert_eq!(m.time(), 0.25);
    m.set_continuous_states(&[0.5]).unwrap();
    m.get_derivatives(&mut dx).unwrap();
    assert_eq!(dx, [-1.0]);
    assert_eq!(m.get_f64(vr::X), 0.5, "the state variable reads the state");
    // refused calls name the state and change nothing
    let e = m.set_continuous_states(&[f64::NAN]).unwrap_err();
    assert!(e.contains("'x'") && e.contains("not finite"), "{e}");
    let e = m.set_continuous_states(&[1.0, 2.0]).unwrap_err();
    assert!(
        e.contains("nx = 2") && e.contains("1 continuous states (x)"),
        "{e}"
    );
    let e = m.get_derivatives(&mut [0.0; 3]).unwrap_err();
    assert!(e.contains("nx = 3"), "{e}");
    assert!(m.set_time(f64::INFINITY).is_err());
    assert_eq!(m.time(), 0.25);
    m.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [0.5]);
    // a round trip through a serialised state keeps the mode and the state
    let mut b = Direct::<Counter>::deserialize(&m.serialize()).unwrap();
    b.get_derivatives(&mut dx).unwrap();
    assert_eq!(dx, [-1.0]);
    b.set_continuous_states(&[0.25]).unwrap();
}

/// A Co-Simulation counter with the given Float64 and integer values, out of
/// Initialization Mode.
fn initialized(f64s: &[(u32, f64)], ints: &[(u32, i64)]) -> Direct<Counter> {
    let mut m = Direct::<Counter>::new();
    for &(vr, v) in f64s {
        m.set_f64(vr, v).unwrap();
    }
    for &(vr, v) in ints {
        m.set_int(vr, v).unwrap();
    }
    m.exit_initialization().unwrap();
    m
}

/// The refusal of d `unknowns` / d `knowns` (seed 1).
fn refused_derivative(m: &mut Direct<Counter>, unknowns: &[u32], knowns: &[u32]) -> String {
    m.directional_derivative(unknowns, knowns, &[1.0], &mut [0.0], false)
        .unwrap_err()
}

#[test]
fn directional_derivatives_by_interface() {
    let mut me = Direct::<Counter>::new_model_exchange();
    me.set_f64(vr::RATE, 3.0).unwrap();
    me.exit_initialization().unwrap();
    let mut out = [0.0; 2];
    me.directional_derivative(&[vr::X_RATE, vr::X], &[vr::X], &[2.0], &mut out, false)
        .unwrap();
    assert_eq!(out, [-6.0, 2.0]);
    let mut adj = [0.0];
    me.directional_derivative(&[vr::X_RATE, vr::X], &[vr::X], &[1.0, 1.0], &mut adj, true)
        .unwrap();
    assert_eq!(adj, [-2.0]);
    let e = refused_derivative(&mut me, &[vr::X], &[vr::RATE]);
    assert!(
        e.contains("'rate'") && e.contains("not a continuous input or a continuous state"),
        "{e}"
    );
    // Co-Simulation: outputs by inputs only
    let mut cs = initialized(&[], &[]);
    let e = refused_derivative(&mut cs, &[vr::X], &[vr::X]);
    assert!(
        e.contains("known 'x'") && e.contains("(Co-Simulation)"),
        "{e}"
    );
    let e = refused_derivative(&mut cs, &[vr::X_RATE], &[vr::INPUT]);
    assert!(e.contains("unknown 'xRate'"), "{e}");
    let mut d = [9.0];
    cs.directional_derivative(&[vr::X], &[vr::INPUT], &[1.0], &mut d, false)
        .unwrap();
    assert_eq!(d, [0.0]);
    let e = cs
        .directional_derivative(&[vr::X], &[vr::INPUT], &[f64::NAN], &mut d, false)
        .unwrap_err();
    assert!(e.contains("seed[0]"), "{e}");
}

#[test]
fn steps_follow_the_exact_decay_and_max_steps_is_an_error() {
    let mut m = initialized(&[(vr::RATE, 2.0)], &[(vr::MAX_STEPS, 4)]);
    for k in 0..4 {
        m.do_step(k as f64 * 0.25, 0.25).unwrap();
    }
    // x0 e^{-rate t} at t = 1, up to the rounding of four products
    assert!((m.get_f64(vr::X) - (-2.0f64).exp()).abs() < 1e-15);
    assert_eq!(m.get_int(vr::STEP_COUNT), 4);
    let e = m.do_step(1.0, 0.25).unwrap_err();
    assert!(e.contains("maxSteps exceeded"), "{e}");
}

#[test]
fn starts_come_from_the_table_and_every_type_reads_back() {
    let mut m = Direct::<Counter>::new();
    assert_eq!(m.get_f64(vr::RATE), 1.0);
    assert_eq!(m.get_f64(vr::X0), 1.0);
    assert_eq!(m.get_int(vr::MODE), 1);
    assert_eq!(m.get_int(vr::MAX_STEPS), 1000);
    assert!(!m.get_bool(vr::FAIL_NEXT_STEP));
    assert_eq!(m.get_f64(vr::X), 1.0, "x = x0 before initialisation");
    assert_eq!(start::MAX_STEPS, 1000);
    assert_eq!(Mode::from_i64(2), Some(Mode::Hold));
    assert_eq!(Mode::from_i64(3), None);
    assert_eq!(category::LOG_CALLS.name, "logCalls");
}

#[test]
fn every_variable_is_found_by_its_value_reference() {
    let vrs: Vec<u32> = MODEL_INFO
        .variables
        .iter()
        .map(|v| v.value_reference)
        .collect();
    assert!(
        vrs.windows(2).any(|w| w[0] > w[1]),
        "the table is not sorted: {vrs:?}"
    );
    for v in MODEL_INFO.variables {
        let found = MODEL_INFO.variable(v.value_reference).map(|f| f.name);
        assert_eq!(found, Some(v.name));
    }
    assert!(MODEL_INFO.variable(9999).is_none());
}

#[test]
fn a_refused_set_changes_nothing_and_names_the_variable() {
    let mut m = Direct::<Counter>::new();
    let e = m.set_f64(vr::RATE, -1.0).unwrap_err();
    assert!(e.contains("'rate'") && e.contains("below min 0"), "{e}");
    // an enumeration value that is not an item, an Int32 beyond max
    assert!(m.set_int(vr::MODE, 3).unwrap_err().contains("'mode'"));
    assert!(m
        .set_int(vr::MAX_STEPS, 0)
        .unwrap_err()
        .contains("'maxSteps'"));
    assert_eq!((m.get_f64(vr::RATE), m.get_int(vr::MODE)), (1.0, 1));
    // all or nothing: a call with one bad value applies none
    let before = m.serialize();
    assert!(m.set_f64(vr::X0, f64::NAN).is_err());
    assert_eq!(m.serialize(), before);
}

#[test]
fn state_machine_refuses_illegal_sequences() {
    let mut m = Direct::<Counter>::new();
    let e = m.do_step(0.0, 0.1).unwrap_err();
    assert!(e.contains("illegal call sequence"), "{e}");
    m.exit_initialization().unwrap();
    // fixed parameters only before Step Mode, tunable ones also in it
    let e = m.set_f64(vr::RATE, 2.0).unwrap_err();
    assert!(e.contains("cannot be set in Step Mode"), "{e}");
    m.set_f64(vr::X0, 2.0).unwrap();
    // outputs cannot be set at all
    assert!(m.set_f64(vr::X, 1.0).unwrap_err().contains("cannot be set"));
    // a step must start at the FMU's time
    assert!(m
        .do_step(0.5, 0.1)
        .unwrap_err()
        .contains("differs from the FMU's time"));
    assert!(m.do_step(0.0, 0.0).is_err());
}

#[test]
fn a_failed_step_leaves_the_instance_as_it_was() {
    let mut m = initialized(&[], &[]);
    m.do_step(0.0, 0.1).unwrap();
    m.set_bool(vr::FAIL_NEXT_STEP, true).unwrap();
    let before = m.serialize();
    let e = m.do_step(0.1, 0.1).unwrap_err();
    assert!(e.contains("failNextStep is set"), "{e}");
    m.set_bool(vr::FAIL_NEXT_STEP, false).unwrap();
    m.set_bool(vr::FAIL_NEXT_STEP, true).unwrap();
    assert_eq!(
        m.serialize(),
        before,
        "x, steps and time restored by the layer"
    );
    assert_eq!(m.get_int(vr::STEP_COUNT), 1);
    assert!((m.time() - 0.1).abs() < 1e-15);
}

#[test]
fn outputs_are_computed_once_per_change() {
    let mut m = initialized(&[], &[]);
    let n0 = m.model().updates;
    for _ in 0..5 {
        m.get_f64(vr::X);
        m.get_int(vr::STEP_COUNT);
    }
    assert_eq!(m.model().updates, n0 + 1, "ten gets, one update");
    m.set_f64(vr::INPUT, 1.0).unwrap();
    m.get_f64(vr::X);
    m.get_f64(vr::X);
    assert_eq!(
        m.model().updates,
        n0 + 2,
        "a set makes the outputs stale once"
    );
}

#[test]
fn derivatives_go_through_the_binding() {
    let mut m = Direct::<Counter>::new();
    m.set_input_derivative(vr::INPUT, 1, 0.5).unwrap();
    assert_eq!(m.model().u_dot, 0.5);
    let e = m.set_input_derivative(vr::INPUT, 2, 0.5).unwrap_err();
    assert!(e.contains("only order 1"), "{e}");
    let e = m
        .set_input_derivative(vr::FAIL_NEXT_STEP, 1, 0.5)
        .unwrap_err();
    assert!(e.contains("not Float64") || e.contains("Boolean"), "{e}");
    m.set_f64(vr::RATE, 2.0).unwrap();
    m.set_f64(vr::X0, 3.0).unwrap();
    m.exit_initialization().unwrap();
    assert_eq!(m.get_output_derivative(vr::X, 1), Ok(-6.0));
    assert!(m.get_output_derivative(vr::X, 2).is_err());
}

#[test]
fn state_round_trip_and_loaded_values_pass_the_checks_of_a_set() {
    let mut a = initialized(&[], &[(vr::MODE, 2), (vr::MAX_STEPS, 7)]);
    a.do_step(0.0, 0.25).unwrap();
    let bytes = a.serialize();
    let mut b = Direct::<Counter>::deserialize(&bytes).unwrap();
    assert_eq!(b.serialize(), bytes);
    assert_eq!((b.get_int(vr::MODE), b.get_int(vr::MAX_STEPS)), (2, 7));
    assert_eq!(b.get_int(vr::STEP_COUNT), 1);
    // rate is the first Float64 parameter of the payload (after the layer's phase u8,
    // time f64, version u32 and the envelope): 1e6 is finite but above max 1000.
    const AT: usize = 4 + 4 + 8 + 8 + 1 + 8 + 4;
    let mut bad = bytes.clone();
    bad[AT..AT + 8].copy_from_slice(&1e6f64.to_bits().to_le_bytes());
    let n = bad.len() - 4;
    let crc = fmu_export::state::crc32(&bad[..n]);
    bad[n..].copy_from_slice(&crc.to_le_bytes());
    let e = Direct::<Counter>::deserialize(&bad)
        .err()
        .unwrap_or_default();
    assert!(e.contains("'rate'") && e.contains("above max 1000"), "{e}");
    // a truncated state is refused
    assert!(Direct::<Counter>::deserialize(&bytes[..bytes.len() - 1]).is_err());
}

static LOGGED: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn logger(
    _env: *mut c_void,
    _status: c_int,
    cat: *const c_char,
    msg: *const c_char,
) {
    // SAFETY: the export layer passes NUL-terminated strings valid for the call.
    let (cat, msg) = unsafe { (CStr::from_ptr(cat), CStr::from_ptr(msg)) };
    LOGGED.lock().unwrap().push(format!(
        "{}: {}",
        cat.to_string_lossy(),
        msg.to_string_lossy()
    ));
}

/// fmi3InstantiateCoSimulation of a Counter (no resources, invisible, no event mode, no
/// early return, no intermediate update); loggingOn when a logger is given.
///
/// # Safety
/// As the function's: the instance is freed by the caller.
unsafe fn instantiate_co_simulation(
    name: &CStr,
    token: &CStr,
    logger: Option<fmu_export::log::Fmi3Logger>,
) -> *mut c_void {
    // SAFETY: valid NUL-terminated strings, no arrays.
    unsafe {
        fmu_export::fmi3::fmi3InstantiateCoSimulation::<Counter>(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            logger.is_some(),
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            logger,
            std::ptr::null_mut(),
        )
    }
}

#[test]
fn log_calls_carries_the_arguments() {
    let name = CString::new("c").unwrap();
    let token = CString::new(INSTANTIATION_TOKEN).unwrap();
    // SAFETY: valid NUL-terminated strings and a logger with the FMI 3 signature; the
    // instance is freed below and used only in between.
    unsafe {
        let c = instantiate_co_simulation(&name, &token, Some(logger));
        assert!(!c.is_null());
        let vrs = [vr::X0];
        let vals = [2.5];
        assert_eq!(
            fmu_export::fmi3::fmi3SetFloat64::<Counter>(c, vrs.as_ptr(), 1, vals.as_ptr(), 1),
            0
        );
        fmu_export::fmi3::fmi3FreeInstance::<Counter>(c);
    }
    let logged = LOGGED.lock().unwrap();
    assert!(
        logged
            .iter()
            .any(|l| l == "logCalls: fmi3SetFloat64(vr = [21], value = [2.5])"),
        "{logged:?}"
    );
}

/// Fuzz finding (fmi2_me): fmi2GetRealStatus(fmi2LastSuccessfulTime) and
/// fmi2GetBooleanStatus(fmi2Terminated) are Co-Simulation functions; a Model Exchange
/// instance answered them with OK.
#[test]
fn a_model_exchange_instance_refuses_the_co_simulation_status_functions() {
    use fmu_export::fmi2 as f2;
    let name = CString::new("c").unwrap();
    let token = CString::new(INSTANTIATION_TOKEN).unwrap();
    let cb = f2::Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    // SAFETY: valid strings and callbacks; the instances are freed below and used only
    // in between, with pointers to locals.
    unsafe {
        for (fmu_type, accepted) in [(0, false), (1, true)] {
            let c = f2::fmi2Instantiate::<Counter>(
                name.as_ptr(),
                fmu_type,
                token.as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0,
            );
            assert!(!c.is_null());
            assert_eq!(f2::fmi2EnterInitializationMode::<Counter>(c), 0);
            assert_eq!(f2::fmi2ExitInitializationMode::<Counter>(c), 0);
            let (mut t, mut b) = (-1.0, 7 as c_int);
            let want = if accepted { 0 } else { 3 };
            assert_eq!(f2::fmi2GetRealStatus::<Counter>(c, 2, &mut t), want);
            assert_eq!(f2::fmi2GetBooleanStatus::<Counter>(c, 3, &mut b), want);
            if !accepted {
                assert_eq!((t, b), (-1.0, 7), "a refused call writes nothing");
            }
            f2::fmi2FreeInstance::<Counter>(c);
        }
    }
}

/// Fuzz finding (state_bytes): a serialised Model Exchange state (the phase byte's
/// interface bit set) was deserialised by a Co-Simulation instance, which then refused
/// to restore it; such a state is refused when deserialised (and vice versa).
#[test]
fn a_state_of_the_other_interface_is_refused_when_deserialised() {
    use fmu_export::fmi3 as f3;
    let name = CString::new("c").unwrap();
    let token = CString::new(INSTANTIATION_TOKEN).unwrap();
    let mut me = Direct::<Counter>::new_model_exchange();
    me.exit_initialization().unwrap();
    let cs = initialized(&[], &[]);
    // SAFETY: valid strings; the instances are freed below and used only in between;
    // the byte arrays are passed with their lengths.
    unsafe {
        for (me_instance, foreign, own) in [
            (false, me.serialize(), cs.serialize()),
            (true, cs.serialize(), me.serialize()),
        ] {
            let c = if me_instance {
                f3::fmi3InstantiateModelExchange::<Counter>(
                    name.as_ptr(),
                    token.as_ptr(),
                    std::ptr::null(),
                    false,
                    false,
                    std::ptr::null_mut(),
                    None,
                )
            } else {
                instantiate_co_simulation(&name, &token, None)
            };
            assert!(!c.is_null());
            let mut s: *mut c_void = std::ptr::null_mut();
            let st =
                f3::fmi3DeserializeFMUState::<Counter>(c, foreign.as_ptr(), foreign.len(), &mut s);
            assert_eq!(st, 3, "a state of the other interface is refused");
            assert!(s.is_null(), "nothing was allocated");
            let st = f3::fmi3DeserializeFMUState::<Counter>(c, own.as_ptr(), own.len(), &mut s);
            assert_eq!(st, 0);
            assert_eq!(f3::fmi3SetFMUState::<Counter>(c, s), 0);
            assert_eq!(f3::fmi3FreeFMUState::<Counter>(c, &mut s), 0);
            f3::fmi3FreeInstance::<Counter>(c);
        }
    }
}
