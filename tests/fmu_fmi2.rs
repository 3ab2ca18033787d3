//! Integration tests of the packaged FMI 2.0 FMU (target/fmu/fmi2/HillMuscle.fmu)
//! through its C API, loaded with `dlopen` like any importer would.

mod common;

use std::ffi::{c_int, CStr};

use common::scenarios::{self, expect_error, Case};
use common::{Fmu, Slave, Slave2, Version, ERROR, H, OK};

fn fmu() -> Option<&'static Fmu> {
    common::load(Version::Fmi2)
}

/// Every function declared in fmi2Functions.h (FMI 2.0.4): 44, Model Exchange included.
const FMI2_FUNCTIONS: [&str; 44] = [
    // common
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    // Model Exchange
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
    // Co-Simulation
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

#[test]
fn exports_every_fmi2_function() {
    let Some(fmu) = fmu() else { return };
    scenarios::assert_exports(fmu, &FMI2_FUNCTIONS);
    // SAFETY: static strings of the FMU.
    unsafe {
        let api = fmu.f2();
        assert_eq!(
            CStr::from_ptr((api.get_version.unwrap())()).to_str(),
            Ok("2.0")
        );
        assert_eq!(
            CStr::from_ptr((api.get_types_platform.unwrap())()).to_str(),
            Ok("default")
        );
    }
}

scenarios::scenario_tests!(Slave2);

#[test]
fn output_derivatives() {
    let Some(fmu) = fmu() else { return };
    scenarios::output_derivatives::<Slave2>(fmu, |s, vr, order, out| {
        let o: c_int = order;
        // SAFETY: one entry in each array.
        unsafe { (s.api().get_real_output_derivatives.unwrap())(s.c, &vr, 1, &o, out) }
    });
}

/// fmi2SetRealInputDerivatives(totalLength, 1, v) has the same effect as setting
/// totalLengthRate = v, bit for bit, in both tendon modes.
#[test]
fn input_derivative_equals_rate_input() {
    let Some(fmu) = fmu() else { return };
    let l = fmu.vr("totalLength");
    let rate = fmu.vr("totalLengthRate");
    for rigid in [false, true] {
        let case = Case::Sine {
            amp: 0.005,
            freq: 2.0,
            act: 0.8,
            rigid,
        };
        let mut a = Slave2::new(fmu, "viaRate");
        let mut b = Slave2::new(fmu, "viaDerivative");
        case.init(&mut a, None);
        case.init(&mut b, None);
        assert_eq!(a.signal_bits(), b.signal_bits());
        for k in 0..TWITCH {
            let (lv, rv) = Case::sine_inputs(0.005, 2.0, k);
            assert_eq!(a.set_real(&[l, rate], &[lv, rv]), OK);
            assert_eq!(b.set_real(&[l], &[lv]), OK);
            let order: c_int = 1;
            // SAFETY: one entry in each array.
            let st =
                unsafe { (b.api().set_real_input_derivatives.unwrap())(b.c, &l, 1, &order, &rv) };
            assert_eq!(st, OK, "{:?}", b.logs());
            let t = k as f64 * H;
            assert_eq!(a.do_step(t, H), OK);
            assert_eq!(b.do_step(t, H), OK);
            assert_eq!(
                a.signal_bits(),
                b.signal_bits(),
                "rigid = {rigid}, step {k}: input derivative differs from totalLengthRate"
            );
        }
        // Order 2, a non-input, NaN: refused, nothing changed.
        let before = b.signal_bits();
        for (vr, order, v, needle) in [
            (l, 2, 0.1, "totalLength"),
            (fmu.vr("tendonForce"), 1, 0.1, "tendonForce"),
            (l, 1, f64::NAN, "totalLength"),
        ] {
            let o: c_int = order;
            // SAFETY: one entry in each array.
            let st = unsafe { (b.api().set_real_input_derivatives.unwrap())(b.c, &vr, 1, &o, &v) };
            expect_error(&b, st, &[needle], "refused input derivative");
        }
        assert_eq!(before, b.signal_bits());
    }
}

const TWITCH: usize = scenarios::TWITCH_STEPS;

#[test]
fn null_pointers_and_refused_instantiation() {
    let Some(fmu) = fmu() else { return };
    let api = fmu.f2();
    let mut s = Slave2::new(fmu, "nulls");
    Case::Twitch.init(&mut s, None);
    let vr = [fmu.vr("tendonForce")];
    // SAFETY: deliberately NULL arrays with n > 0: the FMU must refuse, not crash.
    unsafe {
        let st = (api.get_real)(s.c, vr.as_ptr(), 1, std::ptr::null_mut());
        expect_error(&s, st, &["NULL"], "fmi2GetReal with NULL values");
        let st = (api.get_real)(s.c, std::ptr::null(), 1, [0.0].as_mut_ptr());
        expect_error(&s, st, &["NULL"], "fmi2GetReal with NULL vr");
        let st = (api.set_real)(s.c, [fmu.vr("activation")].as_ptr(), 1, std::ptr::null());
        expect_error(&s, st, &["NULL"], "fmi2SetReal with NULL values");
        let st = (api.get_integer)(s.c, [100].as_ptr(), 1, std::ptr::null_mut());
        expect_error(&s, st, &["NULL"], "fmi2GetInteger with NULL values");
        // n = 0 with NULL arrays is a legal no-op.
        assert_eq!(
            (api.get_real)(s.c, std::ptr::null(), 0, std::ptr::null_mut()),
            OK
        );
        // NULL component.
        assert_eq!((api.do_step)(std::ptr::null_mut(), 0.0, H, 1), ERROR);
        assert_eq!(
            (api.get_real)(std::ptr::null_mut(), vr.as_ptr(), 1, [0.0].as_mut_ptr()),
            ERROR
        );
        (api.free_instance)(std::ptr::null_mut());
        let st = (api.get_fmu_state.unwrap())(s.c, std::ptr::null_mut());
        expect_error(&s, st, &["NULL"], "fmi2GetFMUstate with NULL slot");
        let st = (api.set_fmu_state.unwrap())(s.c, std::ptr::null_mut());
        expect_error(&s, st, &["NULL"], "fmi2SetFMUstate(NULL)");
        let mut last = f64::NAN;
        assert_eq!((api.get_real_status.unwrap())(s.c, 2, &mut last), OK);
        assert_eq!(last, 0.0);
    }
    // The instance is fine afterwards.
    assert_eq!(s.do_step(0.0, H), OK, "{:?}", s.logs());

    // Wrong GUID: NULL and a message saying why.
    let (inst, msgs) = Slave2::try_instantiate(fmu, "badGuid", 1, "{not-the-guid}", false);
    assert!(inst.is_none(), "fmi2Instantiate accepted a wrong GUID");
    assert!(
        msgs.iter()
            .any(|m| m.status == ERROR && m.message.contains("{not-the-guid}")),
        "no message for the wrong GUID: {msgs:?}"
    );
    // Model Exchange (0) and Co-Simulation (1) are offered, nothing else.
    let (inst, msgs) = Slave2::try_instantiate(fmu, "me", 2, &fmu.desc.guid, false);
    assert!(inst.is_none(), "fmi2Instantiate accepted fmuType 2");
    assert!(
        msgs.iter().any(|m| m.status == ERROR
            && m.message.contains("fmuType 2")
            && m.message.contains("fmi2ModelExchange (0)")),
        "no message for fmuType 2: {msgs:?}"
    );
    // Empty instance name.
    let (inst, msgs) = Slave2::try_instantiate(fmu, "", 1, &fmu.desc.guid, false);
    assert!(inst.is_none(), "fmi2Instantiate accepted an empty name");
    assert!(!msgs.is_empty());
    // NULL callbacks: no logger to report to, but no crash either.
    let name = c"noCallbacks";
    let guid = std::ffi::CString::new(fmu.desc.guid.clone()).unwrap();
    // SAFETY: valid strings, NULL callbacks.
    unsafe {
        let c = (api.instantiate)(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        );
        if !c.is_null() {
            assert_eq!((api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!((api.do_step)(c, 0.0, H, 1), ERROR);
            (api.free_instance)(c);
        }
    }
}

/// Solver statistics reach the logger in category logSolver.
#[test]
fn log_solver_category() {
    let Some(fmu) = fmu() else { return };
    let mut s = Slave2::new(fmu, "logSolver");
    assert_eq!(s.set_debug_logging(true, &["logSolver"]), OK);
    let st = s.set_debug_logging(true, &["noSuchCategory"]);
    expect_error(&s, st, &["noSuchCategory"], "unknown log category");
    scenarios::log_solver_message(&mut s);
}
