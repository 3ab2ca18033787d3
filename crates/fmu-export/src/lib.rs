//! Generic FMI 2.0 and FMI 3.0 Co-Simulation export over the [`Model`] trait.
//!
//! One shared library serves both standards: the FMI 2 functions are named `fmi2*`,
//! the FMI 3 functions `fmi3*`, so a model crate invokes [`export_fmu!`] once and the
//! package tool puts the same binary into both FMUs. All `unsafe` of the project lives
//! in this crate, at the C boundary (`ffi.rs`, `fmi2.rs`, `fmi3.rs`, `log.rs`); every
//! exported function runs inside `catch_unwind`, so a panic becomes an Error status
//! with a log message, never an unwind into the importer.

pub mod exchange;
pub(crate) mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod kit;
pub mod log;
pub mod model;
pub mod repeated;
pub mod state;
mod state_abi;
pub mod tolerance;
mod typed;
pub mod variables;

pub use kit::{check_loaded_f64, check_loaded_int, range_problem, Direct, Integration, Persist};
pub use log::{Category, Log};
pub use model::{
    Binding, Capabilities, DirectionalDerivatives, ErrorStatus, Experiment, Interface, LoadCheck,
    Model, ModelError, ModelExchange, OutputDerivatives, UnitBinding,
};
pub use state::{StateError, StateReader, StateWriter};
pub use tolerance::Tolerance;
pub use variables::{Causality, ModelInfo, Repeat, VarType, Variability, VariableInfo};

/// Status values, identical in FMI 2.0 (`fmi2Status`) and FMI 3.0 (`fmi3Status`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// The exported C functions that forward their arguments unchanged to the function of
/// the same name in `fmi2`/`fmi3` (for `M`): one line each in [`export_fmu!`].
#[doc(hidden)]
#[macro_export]
macro_rules! __forward {
    ($m:ident; $($name:ident($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
            unsafe { $m::$name::<M>($($arg),*) }
        }
    )*};
}

/// Exports the complete FMI 2.0 and FMI 3.0 C APIs for a [`Model`] type. Invoke once
/// in the model's cdylib crate: `fmu_export::export_fmu!(MyModel);`
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        mod __fmi_exports {
            use super::*;
            use ::std::ffi::{c_char, c_int, c_uint, c_void};
            use $crate::fmi2 as f2;
            use $crate::fmi3 as f3;
            type M = $model;
            type C2 = *mut c_void;
            type S2 = *const c_char;
            type Vr2 = *const c_uint;
            type I3 = *mut c_void;
            type Vr3 = *const u32;
            type L3 = Option<$crate::log::Fmi3Logger>;

            // ---------------- FMI 2.0 ----------------
            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                f2::fmi2GetTypesPlatform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                f2::fmi2GetVersion()
            }
            $crate::__forward! {
                f2;
                fmi2SetDebugLogging(c: C2, on: c_int, n: usize, cat: *const S2) -> c_int;
                fmi2Instantiate(name: S2, ty: c_int, guid: S2, res: S2, f: *const f2::Fmi2CallbackFunctions, vis: c_int, log: c_int) -> C2;
                fmi2FreeInstance(c: C2);
                fmi2SetupExperiment(c: C2, td: c_int, tol: f64, t0: f64, sd: c_int, t1: f64) -> c_int;
                fmi2EnterInitializationMode(c: C2) -> c_int;
                fmi2ExitInitializationMode(c: C2) -> c_int;
                fmi2Terminate(c: C2) -> c_int;
                fmi2Reset(c: C2) -> c_int;
                fmi2GetReal(c: C2, vr: Vr2, n: usize, v: *mut f64) -> c_int;
                fmi2GetInteger(c: C2, vr: Vr2, n: usize, v: *mut c_int) -> c_int;
                fmi2GetBoolean(c: C2, vr: Vr2, n: usize, v: *mut c_int) -> c_int;
                fmi2GetString(c: C2, vr: Vr2, n: usize, v: *mut S2) -> c_int;
                fmi2SetReal(c: C2, vr: Vr2, n: usize, v: *const f64) -> c_int;
                fmi2SetInteger(c: C2, vr: Vr2, n: usize, v: *const c_int) -> c_int;
                fmi2SetBoolean(c: C2, vr: Vr2, n: usize, v: *const c_int) -> c_int;
                fmi2SetString(c: C2, vr: Vr2, n: usize, v: *const S2) -> c_int;
                fmi2GetFMUstate(c: C2, s: *mut *mut c_void) -> c_int;
                fmi2SetFMUstate(c: C2, s: *mut c_void) -> c_int;
                fmi2FreeFMUstate(c: C2, s: *mut *mut c_void) -> c_int;
                fmi2SerializedFMUstateSize(c: C2, s: *mut c_void, size: *mut usize) -> c_int;
                fmi2SerializeFMUstate(c: C2, s: *mut c_void, b: *mut c_char, size: usize) -> c_int;
                fmi2DeSerializeFMUstate(c: C2, b: *const c_char, size: usize, s: *mut *mut c_void) -> c_int;
                fmi2GetDirectionalDerivative(c: C2, u: Vr2, nu: usize, k: Vr2, nk: usize, dk: *const f64, du: *mut f64) -> c_int;
                fmi2EnterEventMode(c: C2) -> c_int;
                fmi2NewDiscreteStates(c: C2, e: *mut f2::Fmi2EventInfo) -> c_int;
                fmi2EnterContinuousTimeMode(c: C2) -> c_int;
                fmi2CompletedIntegratorStep(c: C2, n: c_int, e: *mut c_int, t: *mut c_int) -> c_int;
                fmi2SetTime(c: C2, t: f64) -> c_int;
                fmi2SetContinuousStates(c: C2, x: *const f64, n: usize) -> c_int;
                fmi2GetDerivatives(c: C2, x: *mut f64, n: usize) -> c_int;
                fmi2GetEventIndicators(c: C2, z: *mut f64, n: usize) -> c_int;
                fmi2GetContinuousStates(c: C2, x: *mut f64, n: usize) -> c_int;
                fmi2GetNominalsOfContinuousStates(c: C2, x: *mut f64, n: usize) -> c_int;
                fmi2SetRealInputDerivatives(c: C2, vr: Vr2, n: usize, o: *const c_int, v: *const f64) -> c_int;
                fmi2GetRealOutputDerivatives(c: C2, vr: Vr2, n: usize, o: *const c_int, v: *mut f64) -> c_int;
                fmi2DoStep(c: C2, t: f64, h: f64, np: c_int) -> c_int;
                fmi2CancelStep(c: C2) -> c_int;
                fmi2GetStatus(c: C2, k: c_int, v: *mut c_int) -> c_int;
                fmi2GetRealStatus(c: C2, k: c_int, v: *mut f64) -> c_int;
                fmi2GetIntegerStatus(c: C2, k: c_int, v: *mut c_int) -> c_int;
                fmi2GetBooleanStatus(c: C2, k: c_int, v: *mut c_int) -> c_int;
                fmi2GetStringStatus(c: C2, k: c_int, v: *mut S2) -> c_int;
            }

            // ---------------- FMI 3.0 ----------------
            const NO_EV: &str = "this FMU has no Event Mode (hasEventMode = false)";
            const NO_CFG: &str = "this FMU has no structural parameters (no Configuration Mode)";
            const NO_CLK: &str = "this FMU has no clocks";
            const NO_SE: &str = "this FMU implements Co-Simulation only (no Scheduled Execution)";
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                f3::fmi3GetVersion()
            }
            $crate::__forward! {
                f3;
                fmi3SetDebugLogging(c: I3, on: bool, n: usize, cat: *const S2) -> i32;
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: S2,
                tok: S2,
                res: S2,
                vis: bool,
                log: bool,
                env: *mut c_void,
                logger: L3,
            ) -> I3 {
                unsafe {
                    f3::fmi3InstantiateModelExchange::<M>(name, tok, res, vis, log, env, logger)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: S2,
                tok: S2,
                res: S2,
                vis: bool,
                log: bool,
                ev: bool,
                early: bool,
                req: Vr3,
                nreq: usize,
                env: *mut c_void,
                logger: L3,
                iu: *mut c_void,
            ) -> I3 {
                unsafe {
                    f3::fmi3InstantiateCoSimulation::<M>(
                        name, tok, res, vis, log, ev, early, req, nreq, env, logger, iu,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                name: S2,
                _tok: S2,
                _res: S2,
                _vis: bool,
                _log: bool,
                env: *mut c_void,
                logger: L3,
                _cu: *mut c_void,
                _lp: *mut c_void,
                _up: *mut c_void,
            ) -> I3 {
                unsafe {
                    f3::refuse_interface::<M>(
                        name,
                        env,
                        logger,
                        "fmi3InstantiateScheduledExecution",
                    )
                }
            }
            $crate::__forward! {
                f3;
                fmi3FreeInstance(c: I3);
                fmi3EnterInitializationMode(c: I3, td: bool, tol: f64, t0: f64, sd: bool, t1: f64) -> i32;
                fmi3ExitInitializationMode(c: I3) -> i32;
                fmi3EnterEventMode(c: I3) -> i32;
                fmi3Terminate(c: I3) -> i32;
                fmi3Reset(c: I3) -> i32;
                fmi3GetFloat64(c: I3, vr: Vr3, nvr: usize, v: *mut f64, n: usize) -> i32;
                fmi3SetFloat64(c: I3, vr: Vr3, nvr: usize, v: *const f64, n: usize) -> i32;
                fmi3GetInt64(c: I3, vr: Vr3, nvr: usize, v: *mut i64, n: usize) -> i32;
                fmi3SetInt64(c: I3, vr: Vr3, nvr: usize, v: *const i64, n: usize) -> i32;
                fmi3GetInt32(c: I3, vr: Vr3, nvr: usize, v: *mut i32, n: usize) -> i32;
                fmi3SetInt32(c: I3, vr: Vr3, nvr: usize, v: *const i32, n: usize) -> i32;
                fmi3GetBoolean(c: I3, vr: Vr3, nvr: usize, v: *mut bool, n: usize) -> i32;
                fmi3SetBoolean(c: I3, vr: Vr3, nvr: usize, v: *const bool, n: usize) -> i32;
            }
            $crate::__fmi3_no_variables!(
                fmi3GetFloat32,
                fmi3GetInt8,
                fmi3GetUInt8,
                fmi3GetInt16,
                fmi3GetUInt16,
                fmi3GetUInt32,
                fmi3GetUInt64,
                fmi3GetString,
                fmi3SetFloat32,
                fmi3SetInt8,
                fmi3SetUInt8,
                fmi3SetInt16,
                fmi3SetUInt16,
                fmi3SetUInt32,
                fmi3SetUInt64,
                fmi3SetString
            );
            $crate::__fmi3_no_variables_of! {
                fmi3GetBinary(_s: *mut usize, _v: *mut *const u8, _n: usize);
                fmi3SetBinary(_s: *const usize, _v: *const *const u8, _n: usize);
                fmi3GetClock(_v: *mut bool);
                fmi3SetClock(_v: *const bool);
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                c: I3,
                _vr: u32,
                _n: *mut usize,
            ) -> i32 {
                unsafe {
                    f3::unsupported::<M>(
                        c,
                        "fmi3GetNumberOfVariableDependencies",
                        "dependencies are declared in modelDescription.xml",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                c: I3,
                _d: u32,
                _ei: *mut usize,
                _ind: *mut u32,
                _eii: *mut usize,
                _k: *mut c_int,
                _n: usize,
            ) -> i32 {
                unsafe {
                    f3::unsupported::<M>(
                        c,
                        "fmi3GetVariableDependencies",
                        "dependencies are declared in modelDescription.xml",
                    )
                }
            }
            $crate::__forward! {
                f3;
                fmi3GetFMUState(c: I3, s: *mut *mut c_void) -> i32;
                fmi3SetFMUState(c: I3, s: *mut c_void) -> i32;
                fmi3FreeFMUState(c: I3, s: *mut *mut c_void) -> i32;
                fmi3SerializedFMUStateSize(c: I3, s: *mut c_void, size: *mut usize) -> i32;
                fmi3SerializeFMUState(c: I3, s: *mut c_void, b: *mut u8, size: usize) -> i32;
                fmi3DeserializeFMUState(c: I3, b: *const u8, size: usize, s: *mut *mut c_void) -> i32;
                fmi3GetDirectionalDerivative(c: I3, u: Vr3, nu: usize, k: Vr3, nk: usize, s: *const f64, ns: usize, r: *mut f64, nr: usize) -> i32;
                fmi3GetAdjointDerivative(c: I3, u: Vr3, nu: usize, k: Vr3, nk: usize, s: *const f64, ns: usize, r: *mut f64, nr: usize) -> i32;
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: I3) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3EnterConfigurationMode", NO_CFG) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: I3) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3ExitConfigurationMode", NO_CFG) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(
                c: I3,
                _vr: Vr3,
                _n: usize,
                _i: *mut f64,
                _q: *mut c_int,
            ) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3GetIntervalDecimal", NO_CLK) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(
                c: I3,
                _vr: Vr3,
                _n: usize,
                _cnt: *mut u64,
                _r: *mut u64,
                _q: *mut c_int,
            ) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3GetIntervalFraction", NO_CLK) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(
                c: I3,
                _vr: Vr3,
                _n: usize,
                _s: *mut f64,
            ) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3GetShiftDecimal", NO_CLK) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(
                c: I3,
                _vr: Vr3,
                _n: usize,
                _cnt: *mut u64,
                _r: *mut u64,
            ) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3GetShiftFraction", NO_CLK) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(
                c: I3,
                _vr: Vr3,
                _n: usize,
                _i: *const f64,
            ) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3SetIntervalDecimal", NO_CLK) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(
                c: I3,
                _vr: Vr3,
                _n: usize,
                _cnt: *const u64,
                _r: *const u64,
            ) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3SetIntervalFraction", NO_CLK) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(
                c: I3,
                _vr: Vr3,
                _n: usize,
                _s: *const f64,
            ) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3SetShiftDecimal", NO_CLK) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(
                c: I3,
                _vr: Vr3,
                _n: usize,
                _cnt: *const u64,
                _r: *const u64,
            ) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3SetShiftFraction", NO_CLK) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: I3) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3EvaluateDiscreteStates", NO_EV) }
            }
            $crate::__forward! {
                f3;
                fmi3UpdateDiscreteStates(c: I3, a: *mut bool, b: *mut bool, d: *mut bool, e: *mut bool, f: *mut bool, g: *mut f64) -> i32;
                fmi3EnterContinuousTimeMode(c: I3) -> i32;
                fmi3CompletedIntegratorStep(c: I3, n: bool, e: *mut bool, t: *mut bool) -> i32;
                fmi3SetTime(c: I3, t: f64) -> i32;
                fmi3SetContinuousStates(c: I3, x: *const f64, n: usize) -> i32;
                fmi3GetContinuousStateDerivatives(c: I3, x: *mut f64, n: usize) -> i32;
                fmi3GetEventIndicators(c: I3, x: *mut f64, n: usize) -> i32;
                fmi3GetContinuousStates(c: I3, x: *mut f64, n: usize) -> i32;
                fmi3GetNominalsOfContinuousStates(c: I3, x: *mut f64, n: usize) -> i32;
                fmi3GetNumberOfEventIndicators(c: I3, n: *mut usize) -> i32;
                fmi3GetNumberOfContinuousStates(c: I3, n: *mut usize) -> i32;
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: I3) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3EnterStepMode", NO_EV) }
            }
            $crate::__forward! {
                f3;
                fmi3GetOutputDerivatives(c: I3, vr: Vr3, nvr: usize, o: *const i32, v: *mut f64, n: usize) -> i32;
                fmi3DoStep(c: I3, t: f64, h: f64, np: bool, ev: *mut bool, term: *mut bool, early: *mut bool, last: *mut f64) -> i32;
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(c: I3, _clk: u32, _t: f64) -> i32 {
                unsafe { f3::unsupported::<M>(c, "fmi3ActivateModelPartition", NO_SE) }
            }
        }
    };
}

/// Exports FMI 3 get/set functions of types the model has no variables of.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_no_variables {
    ($($name:ident),*) => {
        $crate::__fmi3_no_variables_of! {
            $($name(_v: *mut c_void, _n: usize);)*
        }
    };
}

/// Exports FMI 3 functions on value references of which the model has no variables:
/// `(instance, valueReferences, nValueReferences)`, then the given arguments (unused).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_no_variables_of {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(c: I3, vr: Vr3, nvr: usize, $($arg: $ty),*) -> i32 {
                unsafe { f3::no_variables::<M>(c, stringify!($name), vr, nvr) }
            }
        )*
    };
}
