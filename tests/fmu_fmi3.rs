//! Integration tests of the packaged FMI 3.0 FMU (target/fmu/fmi3/HillMuscle.fmu)
//! through its C API, loaded with `dlopen` like any importer would.

mod common;

use std::ffi::{CStr, CString};

use common::scenarios::{self, expect_error, Case};
use common::{Fmu, Slave, Slave3, Version, ERROR, H, OK};

fn fmu() -> Option<&'static Fmu> {
    common::load(Version::Fmi3)
}

/// Every function declared in fmi3Functions.h (FMI 3.0.x).
const FMI3_FUNCTIONS: [&str; 75] = [
    // inquire version, logging
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    // instantiation, lifecycle
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    // getters
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    // setters
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    // variable dependencies
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    // FMU state
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    // partial derivatives
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    // configuration mode
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    // clocks
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    // Model Exchange
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    // Co-Simulation
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    // Scheduled Execution
    "fmi3ActivateModelPartition",
];

#[test]
fn exports_every_fmi3_function() {
    let Some(fmu) = fmu() else { return };
    scenarios::assert_exports(fmu, &FMI3_FUNCTIONS);
    // SAFETY: static string of the FMU.
    let v = unsafe { CStr::from_ptr((fmu.f3().get_version.unwrap())()) };
    assert_eq!(v.to_str(), Ok("3.0"));
}

scenarios::scenario_tests!(Slave3);

#[test]
fn output_derivatives() {
    let Some(fmu) = fmu() else { return };
    scenarios::output_derivatives::<Slave3>(fmu, |s, vr, order, out| {
        // SAFETY: one entry in each array.
        unsafe { (s.api().get_output_derivatives.unwrap())(s.c, &vr, 1, &order, out, 1) }
    });
}

#[test]
fn null_pointers_and_refused_instantiation() {
    let Some(fmu) = fmu() else { return };
    let api = fmu.f3();
    let mut s = Slave3::new(fmu, "nulls");
    Case::Twitch.init(&mut s, None);
    let vr = [fmu.vr("tendonForce")];
    // SAFETY: deliberately NULL arrays with n > 0: the FMU must refuse, not crash.
    unsafe {
        let st = (api.acc.f64.0)(s.c, vr.as_ptr(), 1, std::ptr::null_mut(), 1);
        expect_error(&s, st, &["NULL"], "fmi3GetFloat64 with NULL values");
        let st = (api.acc.f64.0)(s.c, std::ptr::null(), 1, [0.0].as_mut_ptr(), 1);
        expect_error(&s, st, &["NULL"], "fmi3GetFloat64 with NULL vr");
        let st = (api.acc.f64.1)(s.c, [3].as_ptr(), 1, std::ptr::null(), 1);
        expect_error(&s, st, &["NULL"], "fmi3SetFloat64 with NULL values");
        // nValues != nValueReferences for scalar variables.
        let mut out = [0.0; 2];
        let st = (api.acc.f64.0)(s.c, vr.as_ptr(), 1, out.as_mut_ptr(), 2);
        expect_error(
            &s,
            st,
            &["nValues"],
            "fmi3GetFloat64 with nValues 2 for 1 scalar",
        );
        assert_eq!(
            (api.acc.f64.0)(s.c, std::ptr::null(), 0, std::ptr::null_mut(), 0),
            OK
        );
        // fmi3DoStep(c, 0, H, true) with NULL out-flags.
        let null_flags_step = |c| {
            (api.do_step)(
                c,
                0.0,
                H,
                true,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
            )
        };
        let st = null_flags_step(std::ptr::null_mut());
        assert_eq!(st, ERROR);
        // NULL out-flags of fmi3DoStep are tolerated.
        let st = null_flags_step(s.c);
        assert_eq!(st, OK, "{:?}", s.logs());
        (api.free_instance)(std::ptr::null_mut());
    }
    assert_eq!(s.do_step(H, H), OK, "{:?}", s.logs());

    // Wrong instantiation token: NULL and a message.
    let (inst, msgs) = Slave3::try_instantiate(fmu, "badToken", "{not-the-token}", false, false);
    assert!(inst.is_none(), "accepted a wrong instantiationToken");
    assert!(
        msgs.iter()
            .any(|m| m.status == ERROR && m.message.contains("{not-the-token}")),
        "no message for the wrong token: {msgs:?}"
    );
    // eventModeUsed = true, but hasEventMode = false.
    let (inst, msgs) = Slave3::try_instantiate(fmu, "eventMode", &fmu.desc.guid, false, true);
    assert!(inst.is_none(), "accepted eventModeUsed = true");
    assert!(!msgs.is_empty());
    // Model Exchange is not offered.
    let sink = std::sync::Arc::new(common::Sink::new());
    let log = common::LogContext::Capture {
        instance: "me".into(),
        sink: sink.clone(),
    };
    let name = CString::new("me").unwrap();
    let instantiate = |token: &str| {
        let token = CString::new(token).unwrap();
        // SAFETY: valid strings; the sink outlives the call.
        unsafe {
            (api.instantiate_model_exchange.unwrap())(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                false,
                log.as_env(),
                Some(common::fmi3_log_callback()),
            )
        }
    };
    // Model Exchange is offered, with the same token check as Co-Simulation.
    let c = instantiate("{not-the-token}");
    assert!(
        c.is_null(),
        "fmi3InstantiateModelExchange accepted a wrong token"
    );
    let msgs = sink.take();
    assert!(
        msgs.iter()
            .any(|m| m.status == ERROR && m.message.contains("{not-the-token}")),
        "no message from fmi3InstantiateModelExchange: {msgs:?}"
    );
    let c = instantiate(&fmu.desc.guid);
    assert!(
        !c.is_null(),
        "fmi3InstantiateModelExchange refused: {:?}",
        sink.take()
    );
    // SAFETY: a live instance, freed once.
    unsafe { (api.free_instance)(c) };
}

#[test]
fn log_solver_category() {
    let Some(fmu) = fmu() else { return };
    let mut s = Slave3::new(fmu, "logSolver");
    assert_eq!(s.set_debug_logging(true, &["logSolver"]), OK);
    scenarios::log_solver_message(&mut s);
}
