//! FMI 2.0 Co-Simulation C API (fmi2Functions.h), generic over the model. The
//! `export_fmu!` macro re-exports each function under its C name.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, c_uint, c_void, CString};

use crate::ffi::{self, c_str, call, fill_calls, fill_f64, guard, mode_calls, slice, slice_mut};
use crate::instance::{FmiVersion, Instance, Op, Refusal};
use crate::log::{Callback, Log};
use crate::state_abi;
use crate::typed::{self, Float64, Fmi2Integer, FMI2_ARGS};
use crate::{Experiment, Interface, Model, Status};

pub type Fmi2Component = *mut c_void;
pub type Fmi2FmuState = *mut c_void;
pub type Fmi2Status = c_int;
pub type Fmi2Boolean = c_int;
pub type Fmi2String = *const c_char;
pub type Fmi2Vr = c_uint;

const FMI2_MODEL_EXCHANGE: c_int = 0;
const FMI2_CO_SIMULATION: c_int = 1;
// fmi2StatusKind
const FMI2_DO_STEP_STATUS: c_int = 0;
const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
const FMI2_TERMINATED: c_int = 3;

/// `fmi2CallbackFunctions`: the one definition of the FMI C types is fmi-import's.
pub use fmi_import::types::Fmi2CallbackFunctions;

fn st(s: Status) -> Fmi2Status {
    s as Fmi2Status
}

pub fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

pub fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

pub unsafe fn fmi2Instantiate<M: Model>(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    guard(std::ptr::null_mut(), || {
        // SAFETY: the importer passes a valid fmi2CallbackFunctions or NULL.
        let callbacks = unsafe { functions.as_ref() };
        let callback = match callbacks.and_then(|f| f.logger.map(|l| (l, f.component_environment)))
        {
            Some((logger, env)) => Callback::Fmi2 { logger, env },
            None => Callback::None,
        };
        // SAFETY: NUL-terminated strings from the importer (or NULL, refused).
        let name = unsafe { c_str(instance_name, "instanceName") }.unwrap_or("");
        let cname = CString::new(name).unwrap_or_default();
        let log = Log {
            callback,
            instance_name: cname.clone(),
            logging_on: true,
            enabled: u64::MAX,
            categories: M::info().log_categories,
        };
        let fail = |msg: String| {
            log.error(Status::Error, &format!("fmi2Instantiate: {msg}"));
            std::ptr::null_mut()
        };
        if name.is_empty() {
            return fail("instanceName is NULL or empty".into());
        }
        // SAFETY: NUL-terminated strings from the importer (or NULL).
        let (resources, token) = unsafe {
            (
                c_str(resource_location, "fmuResourceLocation").ok(),
                c_str(guid, "fmuGUID"),
            )
        };
        let resources = resources.and_then(crate::ffi::uri_to_path);
        if let Err(msg) = M::prepare(resources.as_deref(), token.as_ref().unwrap_or(&"")) {
            return fail(msg);
        }
        let interface = match fmu_type {
            FMI2_CO_SIMULATION => Interface::CoSimulation,
            FMI2_MODEL_EXCHANGE if M::info().model_exchange => Interface::ModelExchange,
            _ if M::info().model_exchange => {
                return fail(format!(
                    "fmuType {fmu_type} requested, but {} supports fmi2ModelExchange (0) and fmi2CoSimulation (1)",
                    M::info().model_identifier
                ))
            }
            _ => {
                return fail(format!(
                    "fmuType {fmu_type} requested, but {} supports only fmi2CoSimulation (1)",
                    M::info().model_identifier
                ))
            }
        };
        match token {
            Ok(g) if g == M::info().instantiation_token => {}
            Ok(g) => {
                return fail(format!(
                    "fmuGUID '{g}' does not match '{}'",
                    M::info().instantiation_token
                ))
            }
            Err(r) => return fail(r.message),
        }
        let inst = Instance::<M>::new(
            FmiVersion::Fmi2,
            interface,
            cname,
            callback,
            logging_on != 0,
        );
        Box::into_raw(Box::new(inst)) as Fmi2Component
    })
}

pub unsafe fn fmi2FreeInstance<M: Model>(c: Fmi2Component) {
    ffi::free_instance::<M>(c, FmiVersion::Fmi2)
}

pub unsafe fn fmi2SetDebugLogging<M: Model>(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    st(ffi::set_debug_logging::<M>(
        c,
        "fmi2SetDebugLogging",
        logging_on != 0,
        n,
        categories,
    ))
}

pub unsafe fn fmi2SetupExperiment<M: Model>(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2SetupExperiment", |inst| {
        inst.require("fmi2SetupExperiment", Op::SetupExperiment)?;
        let exp = Experiment {
            start_time,
            tolerance: (tolerance_defined != 0).then_some(tolerance),
            stop_time: (stop_time_defined != 0).then_some(stop_time),
        };
        inst.setup_experiment(exp, "fmi2SetupExperiment")
    }))
}

mode_calls! {
    Fmi2Component => Fmi2Status;
    fmi2EnterInitializationMode: enter_initialization;
    fmi2ExitInitializationMode: exit_initialization;
    fmi2Terminate: terminate;
    fmi2EnterEventMode: enter_event_mode;
    fmi2EnterContinuousTimeMode: enter_continuous_time_mode;
}

pub unsafe fn fmi2Reset<M: Model>(c: Fmi2Component) -> Fmi2Status {
    st(call::<M>(c, "fmi2Reset", |inst| {
        inst.reset();
        Ok(())
    }))
}

/// The typed get/set functions: `n` value references and `n` values (room for them).
macro_rules! typed_access {
    ($($(#[$doc:meta])* $name:ident: $op:ident $kind:ty, $ptr:ty;)*) => {$(
        $(#[$doc])*
        pub unsafe fn $name<M: Model>(
            c: Fmi2Component,
            vr: *const Fmi2Vr,
            n: usize,
            value: $ptr,
        ) -> Fmi2Status {
            st(typed::$op::<M, $kind>(c, stringify!($name), (vr, n), (value, n), FMI2_ARGS))
        }
    )*};
}

typed_access! {
    fmi2GetReal: get Float64, *mut f64;
    fmi2SetReal: set Float64, *const f64;
    /// FMI 2 `Integer` and `Enumeration` variables both travel as `fmi2Integer`.
    fmi2GetInteger: get Fmi2Integer, *mut c_int;
    fmi2SetInteger: set Fmi2Integer, *const c_int;
    fmi2GetBoolean: get typed::Fmi2Boolean, *mut Fmi2Boolean;
    fmi2SetBoolean: set typed::Fmi2Boolean, *const Fmi2Boolean;
}

pub unsafe fn fmi2GetString<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2Vr,
    n: usize,
    _v: *mut Fmi2String,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2GetString", |inst| {
        // SAFETY: importer passes n value references.
        let vrs = unsafe { slice(vr, n, "vr") }?;
        inst.no_variables_of_type("fmi2GetString", vrs)
    }))
}

pub unsafe fn fmi2SetString<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2Vr,
    n: usize,
    _v: *const Fmi2String,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2SetString", |inst| {
        // SAFETY: importer passes n value references.
        let vrs = unsafe { slice(vr, n, "vr") }?;
        inst.no_variables_of_type("fmi2SetString", vrs)
    }))
}

pub unsafe fn fmi2GetFMUstate<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    st(state_abi::get_state::<M>(c, state, "fmi2GetFMUstate"))
}

pub unsafe fn fmi2SetFMUstate<M: Model>(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    st(state_abi::set_state::<M>(c, state, "fmi2SetFMUstate"))
}

pub unsafe fn fmi2FreeFMUstate<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    st(state_abi::free_state::<M>(c, state, "fmi2FreeFMUstate"))
}

pub unsafe fn fmi2SerializedFMUstateSize<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    st(state_abi::serialized_size::<M>(
        c,
        state,
        size,
        "fmi2SerializedFMUstateSize",
    ))
}

pub unsafe fn fmi2SerializeFMUstate<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut c_char,
    size: usize,
) -> Fmi2Status {
    st(state_abi::serialize::<M>(
        c,
        state,
        bytes as *mut u8,
        size,
        "fmi2SerializeFMUstate",
    ))
}

pub unsafe fn fmi2DeSerializeFMUstate<M: Model>(
    c: Fmi2Component,
    bytes: *const c_char,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    st(state_abi::deserialize::<M>(
        c,
        bytes as *const u8,
        size,
        state,
        "fmi2DeSerializeFMUstate",
    ))
}

pub unsafe fn fmi2SetRealInputDerivatives<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2Vr,
    n: usize,
    order: *const c_int,
    value: *const f64,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2SetRealInputDerivatives", |inst| {
        // SAFETY: importer passes n entries in each array.
        let (vrs, ords, vals) = unsafe {
            (
                slice(vr, n, "vr")?,
                slice(order, n, "order")?,
                slice(value, n, "value")?,
            )
        };
        inst.set_input_derivatives("fmi2SetRealInputDerivatives", vrs, ords, vals)
    }))
}

pub unsafe fn fmi2GetRealOutputDerivatives<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2Vr,
    n: usize,
    order: *const c_int,
    value: *mut f64,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2GetRealOutputDerivatives", |inst| {
        // SAFETY: importer passes n entries and room for n values.
        let (vrs, ords, out) = unsafe {
            (
                slice(vr, n, "vr")?,
                slice(order, n, "order")?,
                slice_mut(value, n, "value")?,
            )
        };
        inst.get_output_derivatives("fmi2GetRealOutputDerivatives", vrs, ords, out)
    }))
}

pub unsafe fn fmi2DoStep<M: Model>(
    c: Fmi2Component,
    t: f64,
    h: f64,
    _no_prior: Fmi2Boolean,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2DoStep", |inst| {
        inst.do_step("fmi2DoStep", t, h)
    }))
}

pub unsafe fn fmi2CancelStep<M: Model>(c: Fmi2Component) -> Fmi2Status {
    st(call::<M>(c, "fmi2CancelStep", |_| {
        Err(Refusal::error("fmi2CancelStep: not supported, fmi2DoStep is synchronous and never returns fmi2Pending"))
    }))
}

pub unsafe fn fmi2GetStatus<M: Model>(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Status,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2GetStatus", |_| {
        if kind == FMI2_DO_STEP_STATUS {
            Err(Refusal { status: Status::Discard, message: "fmi2GetStatus(fmi2DoStepStatus): no asynchronous step is pending (fmi2DoStep is synchronous)".into() })
        } else {
            let _ = value;
            Err(Refusal::error(format!(
                "fmi2GetStatus: status kind {kind} is not provided"
            )))
        }
    }))
}

pub unsafe fn fmi2GetRealStatus<M: Model>(
    c: Fmi2Component,
    kind: c_int,
    value: *mut f64,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2GetRealStatus", |inst| {
        inst.require_interface("fmi2GetRealStatus", Interface::CoSimulation)?;
        if kind != FMI2_LAST_SUCCESSFUL_TIME {
            return Err(Refusal::error(format!("fmi2GetRealStatus: status kind {kind} is not provided (only fmi2LastSuccessfulTime)")));
        }
        if value.is_null() {
            return Err(Refusal::error("fmi2GetRealStatus: value is NULL"));
        }
        // SAFETY: value points to an fmi2Real of the importer.
        unsafe { *value = inst.time };
        Ok(())
    }))
}

pub unsafe fn fmi2GetIntegerStatus<M: Model>(
    c: Fmi2Component,
    kind: c_int,
    _value: *mut c_int,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2GetIntegerStatus", |_| {
        Err(Refusal::error(format!(
            "fmi2GetIntegerStatus: status kind {kind} is not provided"
        )))
    }))
}

pub unsafe fn fmi2GetBooleanStatus<M: Model>(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2GetBooleanStatus", |inst| {
        inst.require_interface("fmi2GetBooleanStatus", Interface::CoSimulation)?;
        if kind != FMI2_TERMINATED {
            return Err(Refusal::error(format!(
                "fmi2GetBooleanStatus: status kind {kind} is not provided (only fmi2Terminated)"
            )));
        }
        if value.is_null() {
            return Err(Refusal::error("fmi2GetBooleanStatus: value is NULL"));
        }
        // SAFETY: value points to an fmi2Boolean; this FMU never asks to terminate.
        unsafe { *value = 0 };
        Ok(())
    }))
}

pub unsafe fn fmi2GetStringStatus<M: Model>(
    c: Fmi2Component,
    kind: c_int,
    _value: *mut Fmi2String,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2GetStringStatus", |_| {
        Err(Refusal::error(format!(
            "fmi2GetStringStatus: status kind {kind} is not provided"
        )))
    }))
}

/// Functions of FMI 2 this FMU does not offer (directional derivatives, Model
/// Exchange): exported so every importer can bind them, answering Error with a reason.
pub unsafe fn unsupported<M: Model>(
    c: Fmi2Component,
    func: &'static str,
    reason: &'static str,
) -> Fmi2Status {
    st(call::<M>(c, func, |_| {
        Err(Refusal::error(format!("{func}: not supported: {reason}")))
    }))
}

/// `fmi2EventInfo`.
#[repr(C)]
pub struct Fmi2EventInfo {
    pub new_discrete_states_needed: Fmi2Boolean,
    pub terminate_simulation: Fmi2Boolean,
    pub nominals_of_continuous_states_changed: Fmi2Boolean,
    pub values_of_continuous_states_changed: Fmi2Boolean,
    pub next_event_time_defined: Fmi2Boolean,
    pub next_event_time: f64,
}

pub unsafe fn fmi2SetTime<M: Model>(c: Fmi2Component, t: f64) -> Fmi2Status {
    st(call::<M>(c, "fmi2SetTime", |inst| {
        inst.set_time("fmi2SetTime", t)
    }))
}

pub unsafe fn fmi2NewDiscreteStates<M: Model>(
    c: Fmi2Component,
    info: *mut Fmi2EventInfo,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2NewDiscreteStates", |inst| {
        const F: &str = "fmi2NewDiscreteStates";
        if info.is_null() {
            return Err(Refusal::error(format!("{F}: eventInfo is NULL")));
        }
        let r = inst.update_discrete_states(F)?;
        // SAFETY: non-NULL pointer to the importer's fmi2EventInfo.
        let e = unsafe { &mut *info };
        e.new_discrete_states_needed = r.new_discrete_states_needed.into();
        e.terminate_simulation = r.terminate_simulation.into();
        e.nominals_of_continuous_states_changed = r.nominals_changed.into();
        e.values_of_continuous_states_changed = r.values_changed.into();
        e.next_event_time_defined = r.next_event_time.is_some().into();
        e.next_event_time = r.next_event_time.unwrap_or(0.0);
        Ok(())
    }))
}

pub unsafe fn fmi2CompletedIntegratorStep<M: Model>(
    c: Fmi2Component,
    _no_set_prior: Fmi2Boolean,
    enter_event_mode: *mut Fmi2Boolean,
    terminate: *mut Fmi2Boolean,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2CompletedIntegratorStep", |inst| {
        let (event, stop) = inst.completed_integrator_step("fmi2CompletedIntegratorStep")?;
        // SAFETY: the importer passes pointers to its own variables (NULL tolerated).
        unsafe {
            if let Some(e) = enter_event_mode.as_mut() {
                *e = event.into();
            }
            if let Some(t) = terminate.as_mut() {
                *t = stop.into();
            }
        }
        Ok(())
    }))
}

pub unsafe fn fmi2SetContinuousStates<M: Model>(
    c: Fmi2Component,
    x: *const f64,
    nx: usize,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2SetContinuousStates", |inst| {
        // SAFETY: importer passes nx values.
        let x = unsafe { slice(x, nx, "x") }?;
        inst.set_continuous_states("fmi2SetContinuousStates", x)
    }))
}

fill_calls! {
    Fmi2Component => Fmi2Status;
    fmi2GetContinuousStates: "x" => get_continuous_states;
    fmi2GetDerivatives: "derivatives" => get_derivatives;
    fmi2GetNominalsOfContinuousStates: "x_nominal" => get_nominals;
}

pub unsafe fn fmi2GetEventIndicators<M: Model>(
    c: Fmi2Component,
    _z: *mut f64,
    ni: usize,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2GetEventIndicators", |inst| {
        inst.get_event_indicators("fmi2GetEventIndicators", ni)
    }))
}

pub unsafe fn fmi2GetDirectionalDerivative<M: Model>(
    c: Fmi2Component,
    unknown: *const Fmi2Vr,
    n_unknown: usize,
    known: *const Fmi2Vr,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> Fmi2Status {
    st(call::<M>(c, "fmi2GetDirectionalDerivative", |inst| {
        // SAFETY: importer passes nUnknown/nKnown references, nKnown seeds and room
        // for nUnknown results.
        let (u, k, seed, out) = unsafe {
            (
                slice(unknown, n_unknown, "vUnknown_ref")?,
                slice(known, n_known, "vKnown_ref")?,
                slice(dv_known, n_known, "dvKnown")?,
                slice_mut(dv_unknown, n_unknown, "dvUnknown")?,
            )
        };
        inst.directional_derivative("fmi2GetDirectionalDerivative", u, k, seed, out, false)
    }))
}
