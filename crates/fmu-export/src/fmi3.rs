//! FMI 3.0 Co-Simulation C API (fmi3Functions.h), generic over the model. The
//! `export_fmu!` macro re-exports each function under its C name.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_void, CString};

use crate::ffi::{self, c_str, call, fill_calls, fill_f64, guard, mode_calls, slice, slice_mut};
use crate::instance::{FmiVersion, Instance, Op, Refusal};
use crate::log::{Callback, Fmi3Logger, Log};
use crate::state_abi;
use crate::typed::{self, check_counts, Boolean, Float64, Int32, Int64, FMI3_ARGS};
use crate::{Experiment, Interface, Model, Status};

pub type Fmi3Instance = *mut c_void;
pub type Fmi3FmuState = *mut c_void;
pub type Fmi3Status = i32;
pub type Fmi3String = *const c_char;
pub type Fmi3Vr = u32;

fn st(s: Status) -> Fmi3Status {
    s as Fmi3Status
}

pub fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// Logs why an instantiation was refused, through the importer's callback.
fn refuse_instantiation(
    logger: Option<Fmi3Logger>,
    env: *mut c_void,
    name: &str,
    func: &str,
    msg: &str,
) -> Fmi3Instance {
    if let Some(logger) = logger {
        let log = Log {
            callback: Callback::Fmi3 { logger, env },
            instance_name: CString::new(name).unwrap_or_default(),
            logging_on: true,
            enabled: u64::MAX,
            categories: &[],
        };
        log.error(Status::Error, &format!("{func}: {msg}"));
    }
    std::ptr::null_mut()
}

#[allow(clippy::too_many_arguments)]
pub unsafe fn fmi3InstantiateCoSimulation<M: Model>(
    instance_name: Fmi3String,
    token: Fmi3String,
    resource_path: Fmi3String,
    _visible: bool,
    logging_on: bool,
    event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate: *const Fmi3Vr,
    _n_required: usize,
    env: *mut c_void,
    logger: Option<Fmi3Logger>,
    _intermediate_update: *mut c_void,
) -> Fmi3Instance {
    guard(std::ptr::null_mut(), || {
        const F: &str = "fmi3InstantiateCoSimulation";
        // SAFETY: NUL-terminated strings from the importer (NULL refused).
        let name = unsafe { c_str(instance_name, "instanceName") }.unwrap_or("");
        // SAFETY: as above.
        if let Err(msg) = unsafe { check_identity::<M>(name, token, resource_path) } {
            return refuse_instantiation(logger, env, name, F, &msg);
        }
        if event_mode_used {
            return refuse_instantiation(
                logger,
                env,
                name,
                F,
                "eventModeUsed = true, but this FMU declares hasEventMode = false",
            );
        }
        new_instance::<M>(Interface::CoSimulation, name, logging_on, env, logger)
    })
}

/// The instance name must be given, the model prepared from its resources
/// ([`crate::Binding::prepare`]) and the token must be this FMU's.
///
/// # Safety
/// `token` and `resources` are NULL or NUL-terminated strings valid for the call.
unsafe fn check_identity<M: Model>(
    name: &str,
    token: Fmi3String,
    resources: Fmi3String,
) -> Result<(), String> {
    if name.is_empty() {
        return Err("instanceName is NULL or empty".into());
    }
    // SAFETY: by the contract above.
    let (dir, given) = unsafe {
        (
            c_str(resources, "resourcePath").ok(),
            c_str(token, "instantiationToken"),
        )
    };
    M::prepare(dir.map(std::path::Path::new), given.as_ref().unwrap_or(&""))?;
    match given {
        Ok(t) if t == M::info().instantiation_token => Ok(()),
        Ok(t) => Err(format!(
            "instantiationToken '{t}' does not match '{}'",
            M::info().instantiation_token
        )),
        Err(r) => Err(r.message),
    }
}

fn new_instance<M: Model>(
    interface: Interface,
    name: &str,
    logging_on: bool,
    env: *mut c_void,
    logger: Option<Fmi3Logger>,
) -> Fmi3Instance {
    let callback = match logger {
        Some(logger) => Callback::Fmi3 { logger, env },
        None => Callback::None,
    };
    let inst = Instance::<M>::new(
        FmiVersion::Fmi3,
        interface,
        CString::new(name).unwrap_or_default(),
        callback,
        logging_on,
    );
    Box::into_raw(Box::new(inst)) as Fmi3Instance
}

pub unsafe fn fmi3InstantiateModelExchange<M: Model>(
    instance_name: Fmi3String,
    token: Fmi3String,
    resource_path: Fmi3String,
    _visible: bool,
    logging_on: bool,
    env: *mut c_void,
    logger: Option<Fmi3Logger>,
) -> Fmi3Instance {
    guard(std::ptr::null_mut(), || {
        const F: &str = "fmi3InstantiateModelExchange";
        // SAFETY: NUL-terminated strings from the importer (NULL refused).
        let name = unsafe { c_str(instance_name, "instanceName") }.unwrap_or("");
        if !M::info().model_exchange {
            let msg = format!(
                "{} implements only FMI 3.0 Co-Simulation",
                M::info().model_identifier
            );
            return refuse_instantiation(logger, env, name, F, &msg);
        }
        // SAFETY: as above.
        if let Err(msg) = unsafe { check_identity::<M>(name, token, resource_path) } {
            return refuse_instantiation(logger, env, name, F, &msg);
        }
        new_instance::<M>(Interface::ModelExchange, name, logging_on, env, logger)
    })
}

/// Scheduled Execution is not offered: log and return NULL.
pub unsafe fn refuse_interface<M: Model>(
    instance_name: Fmi3String,
    env: *mut c_void,
    logger: Option<Fmi3Logger>,
    func: &str,
) -> Fmi3Instance {
    guard(std::ptr::null_mut(), || {
        // SAFETY: NUL-terminated string from the importer or NULL.
        let name = unsafe { c_str(instance_name, "instanceName") }.unwrap_or("");
        let msg = format!(
            "{} implements FMI 3.0 {}",
            M::info().model_identifier,
            if M::info().model_exchange {
                "Model Exchange and Co-Simulation only"
            } else {
                "Co-Simulation only"
            }
        );
        refuse_instantiation(logger, env, name, func, &msg)
    })
}

pub unsafe fn fmi3FreeInstance<M: Model>(c: Fmi3Instance) {
    ffi::free_instance::<M>(c, FmiVersion::Fmi3)
}

pub unsafe fn fmi3SetDebugLogging<M: Model>(
    c: Fmi3Instance,
    on: bool,
    n: usize,
    categories: *const Fmi3String,
) -> Fmi3Status {
    st(ffi::set_debug_logging::<M>(
        c,
        "fmi3SetDebugLogging",
        on,
        n,
        categories,
    ))
}

pub unsafe fn fmi3EnterInitializationMode<M: Model>(
    c: Fmi3Instance,
    tolerance_defined: bool,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: bool,
    stop_time: f64,
) -> Fmi3Status {
    st(call::<M>(c, "fmi3EnterInitializationMode", |inst| {
        const F: &str = "fmi3EnterInitializationMode";
        inst.require(F, Op::SetupExperiment)?;
        let exp = Experiment {
            start_time,
            tolerance: tolerance_defined.then_some(tolerance),
            stop_time: stop_time_defined.then_some(stop_time),
        };
        inst.setup_experiment(exp, F)?;
        inst.enter_initialization(F)
    }))
}

mode_calls! {
    Fmi3Instance => Fmi3Status;
    fmi3ExitInitializationMode: exit_initialization;
    fmi3Terminate: terminate;
    fmi3EnterEventMode: enter_event_mode;
    fmi3EnterContinuousTimeMode: enter_continuous_time_mode;
}

pub unsafe fn fmi3Reset<M: Model>(c: Fmi3Instance) -> Fmi3Status {
    st(call::<M>(c, "fmi3Reset", |inst| {
        inst.reset();
        Ok(())
    }))
}

/// The typed get/set functions: `nvr` value references and `n` values (room for them).
macro_rules! typed_access {
    ($($(#[$doc:meta])* $name:ident: $op:ident $kind:ty, $ptr:ty;)*) => {$(
        $(#[$doc])*
        pub unsafe fn $name<M: Model>(
            c: Fmi3Instance,
            vr: *const Fmi3Vr,
            nvr: usize,
            values: $ptr,
            n: usize,
        ) -> Fmi3Status {
            st(typed::$op::<M, $kind>(c, stringify!($name), (vr, nvr), (values, n), FMI3_ARGS))
        }
    )*};
}

typed_access! {
    fmi3GetFloat64: get Float64, *mut f64;
    fmi3SetFloat64: set Float64, *const f64;
    /// FMI 3 enumerations travel as `fmi3Int64`.
    fmi3GetInt64: get Int64, *mut i64;
    fmi3SetInt64: set Int64, *const i64;
    fmi3GetInt32: get Int32, *mut i32;
    fmi3SetInt32: set Int32, *const i32;
    fmi3GetBoolean: get Boolean, *mut bool;
    /// The importer passes fmi3Boolean (C bool) values.
    fmi3SetBoolean: set Boolean, *const bool;
}

/// Get/set of a type this FMU has no variables of (Float32, Int8…UInt64 but Int64,
/// Boolean, String, Binary, Clock): legal only with an empty list.
pub unsafe fn no_variables<M: Model>(
    c: Fmi3Instance,
    func: &'static str,
    vr: *const Fmi3Vr,
    nvr: usize,
) -> Fmi3Status {
    st(call::<M>(c, func, |inst| {
        // SAFETY: importer passes nvr value references.
        let vrs = unsafe { slice(vr, nvr, "valueReferences") }?;
        inst.no_variables_of_type(func, vrs)
    }))
}

pub unsafe fn fmi3GetFMUState<M: Model>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    st(state_abi::get_state::<M>(c, state, "fmi3GetFMUState"))
}

pub unsafe fn fmi3SetFMUState<M: Model>(c: Fmi3Instance, state: Fmi3FmuState) -> Fmi3Status {
    st(state_abi::set_state::<M>(c, state, "fmi3SetFMUState"))
}

pub unsafe fn fmi3FreeFMUState<M: Model>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    st(state_abi::free_state::<M>(c, state, "fmi3FreeFMUState"))
}

pub unsafe fn fmi3SerializedFMUStateSize<M: Model>(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    size: *mut usize,
) -> Fmi3Status {
    st(state_abi::serialized_size::<M>(
        c,
        state,
        size,
        "fmi3SerializedFMUStateSize",
    ))
}

pub unsafe fn fmi3SerializeFMUState<M: Model>(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    bytes: *mut u8,
    size: usize,
) -> Fmi3Status {
    st(state_abi::serialize::<M>(
        c,
        state,
        bytes,
        size,
        "fmi3SerializeFMUState",
    ))
}

pub unsafe fn fmi3DeserializeFMUState<M: Model>(
    c: Fmi3Instance,
    bytes: *const u8,
    size: usize,
    state: *mut Fmi3FmuState,
) -> Fmi3Status {
    st(state_abi::deserialize::<M>(
        c,
        bytes,
        size,
        state,
        "fmi3DeserializeFMUState",
    ))
}

pub unsafe fn fmi3GetOutputDerivatives<M: Model>(
    c: Fmi3Instance,
    vr: *const Fmi3Vr,
    nvr: usize,
    orders: *const i32,
    values: *mut f64,
    n: usize,
) -> Fmi3Status {
    st(call::<M>(c, "fmi3GetOutputDerivatives", |inst| {
        check_counts("fmi3GetOutputDerivatives", nvr, n)?;
        // SAFETY: importer passes nvr entries and room for n values.
        let (vrs, ords, out) = unsafe {
            (
                slice(vr, nvr, "valueReferences")?,
                slice(orders, nvr, "orders")?,
                slice_mut(values, n, "values")?,
            )
        };
        inst.get_output_derivatives("fmi3GetOutputDerivatives", vrs, ords, out)
    }))
}

#[allow(clippy::too_many_arguments)]
pub unsafe fn fmi3DoStep<M: Model>(
    c: Fmi3Instance,
    t: f64,
    h: f64,
    _no_prior: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Fmi3Status {
    st(call::<M>(c, "fmi3DoStep", |inst| {
        let result = inst.do_step("fmi3DoStep", t, h);
        // SAFETY: the importer passes pointers to its own variables (NULL tolerated).
        unsafe {
            for flag in [event_handling_needed, terminate_simulation, early_return] {
                if let Some(f) = flag.as_mut() {
                    *f = false;
                }
            }
            if let Some(last) = last_successful_time.as_mut() {
                *last = inst.time;
            }
        }
        result
    }))
}

/// Functions of FMI 3 this FMU does not offer: Error with the reason.
pub unsafe fn unsupported<M: Model>(
    c: Fmi3Instance,
    func: &'static str,
    reason: &'static str,
) -> Fmi3Status {
    st(call::<M>(c, func, |_| {
        Err(Refusal::error(format!("{func}: not supported: {reason}")))
    }))
}

/// Writes `value` through an importer's out-pointer (NULL tolerated).
///
/// # Safety
/// `p` is NULL or points to a writable `T` of the importer.
unsafe fn put<T>(p: *mut T, value: T) {
    // SAFETY: by the contract above.
    if let Some(r) = unsafe { p.as_mut() } {
        *r = value;
    }
}

#[allow(clippy::too_many_arguments)]
pub unsafe fn fmi3UpdateDiscreteStates<M: Model>(
    c: Fmi3Instance,
    update_needed: *mut bool,
    terminate: *mut bool,
    nominals_changed: *mut bool,
    values_changed: *mut bool,
    next_defined: *mut bool,
    next_time: *mut f64,
) -> Fmi3Status {
    st(call::<M>(c, "fmi3UpdateDiscreteStates", |inst| {
        let r = inst.update_discrete_states("fmi3UpdateDiscreteStates")?;
        // SAFETY: the importer passes pointers to its own variables (NULL tolerated).
        unsafe {
            put(update_needed, r.new_discrete_states_needed);
            put(terminate, r.terminate_simulation);
            put(nominals_changed, r.nominals_changed);
            put(values_changed, r.values_changed);
            put(next_defined, r.next_event_time.is_some());
            put(next_time, r.next_event_time.unwrap_or(0.0));
        }
        Ok(())
    }))
}

pub unsafe fn fmi3CompletedIntegratorStep<M: Model>(
    c: Fmi3Instance,
    _no_set_prior: bool,
    enter_event_mode: *mut bool,
    terminate: *mut bool,
) -> Fmi3Status {
    st(call::<M>(c, "fmi3CompletedIntegratorStep", |inst| {
        let (event, stop) = inst.completed_integrator_step("fmi3CompletedIntegratorStep")?;
        // SAFETY: the importer passes pointers to its own variables (NULL tolerated).
        unsafe {
            put(enter_event_mode, event);
            put(terminate, stop);
        }
        Ok(())
    }))
}

pub unsafe fn fmi3SetTime<M: Model>(c: Fmi3Instance, t: f64) -> Fmi3Status {
    st(call::<M>(c, "fmi3SetTime", |inst| {
        inst.set_time("fmi3SetTime", t)
    }))
}

pub unsafe fn fmi3SetContinuousStates<M: Model>(
    c: Fmi3Instance,
    x: *const f64,
    n: usize,
) -> Fmi3Status {
    st(call::<M>(c, "fmi3SetContinuousStates", |inst| {
        // SAFETY: importer passes n values.
        let x = unsafe { slice(x, n, "continuousStates") }?;
        inst.set_continuous_states("fmi3SetContinuousStates", x)
    }))
}

fill_calls! {
    Fmi3Instance => Fmi3Status;
    fmi3GetContinuousStates: "continuousStates" => get_continuous_states;
    fmi3GetContinuousStateDerivatives: "derivatives" => get_derivatives;
    fmi3GetNominalsOfContinuousStates: "nominals" => get_nominals;
}

pub unsafe fn fmi3GetEventIndicators<M: Model>(
    c: Fmi3Instance,
    _z: *mut f64,
    n: usize,
) -> Fmi3Status {
    st(call::<M>(c, "fmi3GetEventIndicators", |inst| {
        inst.get_event_indicators("fmi3GetEventIndicators", n)
    }))
}

pub unsafe fn fmi3GetNumberOfContinuousStates<M: Model>(
    c: Fmi3Instance,
    n: *mut usize,
) -> Fmi3Status {
    let count = M::info().continuous_states.len();
    // SAFETY: forwarded from the importer.
    unsafe {
        put_count::<M>(
            c,
            "fmi3GetNumberOfContinuousStates",
            "nContinuousStates",
            n,
            count,
        )
    }
}

pub unsafe fn fmi3GetNumberOfEventIndicators<M: Model>(
    c: Fmi3Instance,
    n: *mut usize,
) -> Fmi3Status {
    // SAFETY: forwarded from the importer (no event indicators: the laws are continuous).
    unsafe {
        put_count::<M>(
            c,
            "fmi3GetNumberOfEventIndicators",
            "nEventIndicators",
            n,
            0,
        )
    }
}

/// A Model Exchange size query: `count` into the importer's `n`.
///
/// # Safety
/// As [`call`]; `n` is NULL (refused) or points to the importer's size_t.
unsafe fn put_count<M: Model>(
    c: Fmi3Instance,
    func: &'static str,
    what: &str,
    n: *mut usize,
    count: usize,
) -> Fmi3Status {
    st(call::<M>(c, func, |inst| {
        inst.require_interface(func, Interface::ModelExchange)?;
        if n.is_null() {
            return Err(Refusal::error(format!("{func}: {what} is NULL")));
        }
        // SAFETY: non-NULL pointer to the importer's size_t.
        unsafe { put(n, count) };
        Ok(())
    }))
}

/// The two partial-derivative functions of FMI 3 (`adjoint`: fmi3GetAdjointDerivative),
/// each array with its length.
macro_rules! partials {
    ($($name:ident: $adjoint:expr;)*) => {$(
        #[allow(clippy::too_many_arguments)]
        pub unsafe fn $name<M: Model>(
            c: Fmi3Instance,
            unknowns: *const Fmi3Vr,
            n_unknowns: usize,
            knowns: *const Fmi3Vr,
            n_knowns: usize,
            seed: *const f64,
            n_seed: usize,
            sensitivity: *mut f64,
            n_sensitivity: usize,
        ) -> Fmi3Status {
            const F: &str = stringify!($name);
            st(call::<M>(c, F, |inst| {
                // SAFETY: importer passes the announced number of entries in each array.
                let (u, k, s, out) = unsafe {
                    (
                        slice(unknowns, n_unknowns, "unknowns")?,
                        slice(knowns, n_knowns, "knowns")?,
                        slice(seed, n_seed, "seed")?,
                        slice_mut(sensitivity, n_sensitivity, "sensitivity")?,
                    )
                };
                inst.directional_derivative(F, u, k, s, out, $adjoint)
            }))
        }
    )*};
}

partials! {
    fmi3GetDirectionalDerivative: false;
    fmi3GetAdjointDerivative: true;
}
