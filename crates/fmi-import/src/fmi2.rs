//! FMI 2.0 Co-Simulation binding: the function table (resolved from a shared library or
//! linked into the binary) and the [`Slave`] implementation over it.

use std::ffi::{c_char, c_int, c_void};
use std::sync::Arc;

use libloading::Library;

use super::logger::{fmi2_logger, LogContext};
use super::{check, same_len, sym, sym_opt, Slave, StepResult};
use crate::error::{Error, Result, Status};
use crate::md::{FmiVersion, VarType};
use crate::types::*;

extern "C" {
    fn calloc(nmemb: usize, size: usize) -> *mut c_void;
    fn free(ptr: *mut c_void);
}

/// The FMI 2 functions (fmi2Functions.h). Those a Co-Simulation master cannot do without
/// are required; the others are `None` when the FMU does not export them.
#[derive(Clone, Copy)]
pub struct Functions {
    pub get_types_platform: Option<Fmi2GetStaticString>,
    pub get_version: Option<Fmi2GetStaticString>,
    pub set_debug_logging: Option<Fmi2SetDebugLogging>,
    pub instantiate: Fmi2Instantiate,
    pub free_instance: Fmi2FreeInstance,
    pub setup_experiment: Fmi2SetupExperiment,
    pub enter_initialization_mode: Fmi2ComponentCall,
    pub exit_initialization_mode: Fmi2ComponentCall,
    pub terminate: Fmi2ComponentCall,
    pub reset: Option<Fmi2ComponentCall>,
    pub get_real: Fmi2GetReal,
    pub set_real: Fmi2SetReal,
    pub get_integer: Fmi2GetInteger,
    pub set_integer: Fmi2SetInteger,
    pub get_boolean: Fmi2GetInteger,
    pub set_boolean: Fmi2SetInteger,
    pub get_string: Option<Fmi2GetString>,
    pub set_string: Option<Fmi2SetString>,
    pub get_fmu_state: Option<Fmi2GetFmuState>,
    pub set_fmu_state: Option<Fmi2SetFmuState>,
    pub free_fmu_state: Option<Fmi2GetFmuState>,
    pub serialized_fmu_state_size: Option<Fmi2SerializedFmuStateSize>,
    pub serialize_fmu_state: Option<Fmi2SerializeFmuState>,
    pub de_serialize_fmu_state: Option<Fmi2DeSerializeFmuState>,
    pub set_real_input_derivatives: Option<Fmi2SetRealInputDerivatives>,
    pub get_real_output_derivatives: Option<Fmi2GetRealOutputDerivatives>,
    pub do_step: Fmi2DoStep,
    pub get_real_status: Option<Fmi2GetRealStatus>,
    pub get_boolean_status: Option<Fmi2GetIntegerStatus>,
}

/// The FMI 2 function table of an FMU linked into this binary (its `#[no_mangle]`
/// `fmi2*` symbols), e.g. a model crate's rlib: `fmi_import::fmi2_linked_functions!()`.
#[macro_export]
macro_rules! fmi2_linked_functions {
    () => {{
        use $crate::types::*;
        extern "C" {
            fn fmi2GetTypesPlatform() -> Fmi2String;
            fn fmi2GetVersion() -> Fmi2String;
            fn fmi2SetDebugLogging(
                c: Fmi2Component,
                on: Fmi2Boolean,
                n: usize,
                cat: *const Fmi2String,
            ) -> Fmi2Status;
            fn fmi2Instantiate(
                name: Fmi2String,
                ty: Fmi2Type,
                guid: Fmi2String,
                res: Fmi2String,
                f: *const Fmi2CallbackFunctions,
                vis: Fmi2Boolean,
                log: Fmi2Boolean,
            ) -> Fmi2Component;
            fn fmi2FreeInstance(c: Fmi2Component);
            fn fmi2SetupExperiment(
                c: Fmi2Component,
                td: Fmi2Boolean,
                tol: f64,
                t0: f64,
                sd: Fmi2Boolean,
                t1: f64,
            ) -> Fmi2Status;
            fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status;
            fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status;
            fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status;
            fn fmi2Reset(c: Fmi2Component) -> Fmi2Status;
            fn fmi2GetReal(c: Fmi2Component, vr: *const u32, n: usize, v: *mut f64) -> Fmi2Status;
            fn fmi2SetReal(c: Fmi2Component, vr: *const u32, n: usize, v: *const f64)
                -> Fmi2Status;
            fn fmi2GetInteger(
                c: Fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut Fmi2Integer,
            ) -> Fmi2Status;
            fn fmi2SetInteger(
                c: Fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const Fmi2Integer,
            ) -> Fmi2Status;
            fn fmi2GetBoolean(
                c: Fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut Fmi2Boolean,
            ) -> Fmi2Status;
            fn fmi2SetBoolean(
                c: Fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const Fmi2Boolean,
            ) -> Fmi2Status;
            fn fmi2GetString(
                c: Fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut Fmi2String,
            ) -> Fmi2Status;
            fn fmi2SetString(
                c: Fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const Fmi2String,
            ) -> Fmi2Status;
            fn fmi2GetFMUstate(c: Fmi2Component, s: *mut Fmi2FmuState) -> Fmi2Status;
            fn fmi2SetFMUstate(c: Fmi2Component, s: Fmi2FmuState) -> Fmi2Status;
            fn fmi2FreeFMUstate(c: Fmi2Component, s: *mut Fmi2FmuState) -> Fmi2Status;
            fn fmi2SerializedFMUstateSize(
                c: Fmi2Component,
                s: Fmi2FmuState,
                size: *mut usize,
            ) -> Fmi2Status;
            fn fmi2SerializeFMUstate(
                c: Fmi2Component,
                s: Fmi2FmuState,
                b: *mut Fmi2Byte,
                n: usize,
            ) -> Fmi2Status;
            fn fmi2DeSerializeFMUstate(
                c: Fmi2Component,
                b: *const Fmi2Byte,
                n: usize,
                s: *mut Fmi2FmuState,
            ) -> Fmi2Status;
            fn fmi2SetRealInputDerivatives(
                c: Fmi2Component,
                vr: *const u32,
                n: usize,
                o: *const Fmi2Integer,
                v: *const f64,
            ) -> Fmi2Status;
            fn fmi2GetRealOutputDerivatives(
                c: Fmi2Component,
                vr: *const u32,
                n: usize,
                o: *const Fmi2Integer,
                v: *mut f64,
            ) -> Fmi2Status;
            fn fmi2DoStep(c: Fmi2Component, t: f64, h: f64, np: Fmi2Boolean) -> Fmi2Status;
            fn fmi2GetRealStatus(c: Fmi2Component, k: Fmi2StatusKind, v: *mut f64) -> Fmi2Status;
            fn fmi2GetBooleanStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2Boolean,
            ) -> Fmi2Status;
        }
        $crate::fmi2::Functions {
            get_types_platform: Some(fmi2GetTypesPlatform),
            get_version: Some(fmi2GetVersion),
            set_debug_logging: Some(fmi2SetDebugLogging),
            instantiate: fmi2Instantiate,
            free_instance: fmi2FreeInstance,
            setup_experiment: fmi2SetupExperiment,
            enter_initialization_mode: fmi2EnterInitializationMode,
            exit_initialization_mode: fmi2ExitInitializationMode,
            terminate: fmi2Terminate,
            reset: Some(fmi2Reset),
            get_real: fmi2GetReal,
            set_real: fmi2SetReal,
            get_integer: fmi2GetInteger,
            set_integer: fmi2SetInteger,
            get_boolean: fmi2GetBoolean,
            set_boolean: fmi2SetBoolean,
            get_string: Some(fmi2GetString),
            set_string: Some(fmi2SetString),
            get_fmu_state: Some(fmi2GetFMUstate),
            set_fmu_state: Some(fmi2SetFMUstate),
            free_fmu_state: Some(fmi2FreeFMUstate),
            serialized_fmu_state_size: Some(fmi2SerializedFMUstateSize),
            serialize_fmu_state: Some(fmi2SerializeFMUstate),
            de_serialize_fmu_state: Some(fmi2DeSerializeFMUstate),
            set_real_input_derivatives: Some(fmi2SetRealInputDerivatives),
            get_real_output_derivatives: Some(fmi2GetRealOutputDerivatives),
            do_step: fmi2DoStep,
            get_real_status: Some(fmi2GetRealStatus),
            get_boolean_status: Some(fmi2GetBooleanStatus),
        }
    }};
}

/// An FMI 2 function table and what keeps it valid (the shared library, if loaded).
pub struct Api {
    /// The functions.
    pub f: Functions,
    _lib: Option<Arc<Library>>,
}

impl Api {
    /// A table of functions linked into this binary ([`fmi2_linked_functions!`]).
    pub fn linked(f: Functions) -> Api {
        Api { f, _lib: None }
    }

    /// Resolves the functions; `with_state`: the FMU declares canGetAndSetFMUstate, so
    /// the three state functions are required.
    pub fn load(lib: Arc<Library>, fmu: &str, with_state: bool) -> Result<Api> {
        let l = &lib;
        // SAFETY: each symbol is cast to its prototype from fmi2FunctionTypes.h (the
        // types module), and the library stays loaded as long as the table (`_lib`).
        unsafe {
            let state = |name: &str| -> Result<Option<Fmi2GetFmuState>> {
                if with_state {
                    sym(l, fmu, name).map(Some)
                } else {
                    Ok(sym_opt(l, name))
                }
            };
            let get_fmu_state = state("fmi2GetFMUstate")?;
            let free_fmu_state = state("fmi2FreeFMUstate")?;
            let set_fmu_state = if with_state {
                Some(sym(l, fmu, "fmi2SetFMUstate")?)
            } else {
                sym_opt(l, "fmi2SetFMUstate")
            };
            let f = Functions {
                get_types_platform: sym_opt(l, "fmi2GetTypesPlatform"),
                get_version: sym_opt(l, "fmi2GetVersion"),
                set_debug_logging: sym_opt(l, "fmi2SetDebugLogging"),
                instantiate: sym(l, fmu, "fmi2Instantiate")?,
                free_instance: sym(l, fmu, "fmi2FreeInstance")?,
                setup_experiment: sym(l, fmu, "fmi2SetupExperiment")?,
                enter_initialization_mode: sym(l, fmu, "fmi2EnterInitializationMode")?,
                exit_initialization_mode: sym(l, fmu, "fmi2ExitInitializationMode")?,
                terminate: sym(l, fmu, "fmi2Terminate")?,
                reset: sym_opt(l, "fmi2Reset"),
                get_real: sym(l, fmu, "fmi2GetReal")?,
                set_real: sym(l, fmu, "fmi2SetReal")?,
                get_integer: sym(l, fmu, "fmi2GetInteger")?,
                set_integer: sym(l, fmu, "fmi2SetInteger")?,
                get_boolean: sym(l, fmu, "fmi2GetBoolean")?,
                set_boolean: sym(l, fmu, "fmi2SetBoolean")?,
                get_string: sym_opt(l, "fmi2GetString"),
                set_string: sym_opt(l, "fmi2SetString"),
                get_fmu_state,
                set_fmu_state,
                free_fmu_state,
                serialized_fmu_state_size: sym_opt(l, "fmi2SerializedFMUstateSize"),
                serialize_fmu_state: sym_opt(l, "fmi2SerializeFMUstate"),
                de_serialize_fmu_state: sym_opt(l, "fmi2DeSerializeFMUstate"),
                set_real_input_derivatives: sym_opt(l, "fmi2SetRealInputDerivatives"),
                get_real_output_derivatives: sym_opt(l, "fmi2GetRealOutputDerivatives"),
                do_step: sym(l, fmu, "fmi2DoStep")?,
                get_real_status: sym_opt(l, "fmi2GetRealStatus"),
                get_boolean_status: sym_opt(l, "fmi2GetBooleanStatus"),
            };
            Ok(Api {
                f,
                _lib: Some(lib.clone()),
            })
        }
    }
}

/// How to instantiate: the arguments of fmi2Instantiate besides the function table.
pub struct Instantiate<'a> {
    /// instanceName
    pub name: &'a str,
    /// fmuType (FMI2_CO_SIMULATION; anything else is for testing refusals)
    pub fmu_type: Fmi2Type,
    /// fmuGUID
    pub guid: &'a str,
    /// fmuResourceLocation (a file:// URI), or NULL
    pub resource_location: Option<&'a str>,
    /// loggingOn
    pub logging_on: bool,
    /// Where the FMU's messages go.
    pub log: LogContext,
}

/// An FMI 2 Co-Simulation instance.
pub struct Fmi2Slave {
    api: Arc<Api>,
    c: Fmi2Component,
    name: String,
    // Kept alive for the instance's lifetime: the FMU may keep pointers to both.
    _callbacks: Box<Fmi2CallbackFunctions>,
    _log: Box<LogContext>,
    saved_state: *mut c_void,
    stop_time: Option<f64>,
    _dir: Option<Arc<tempfile::TempDir>>,
}

impl Fmi2Slave {
    /// fmi2Instantiate. `dir`: the unpacked FMU, kept until the instance is dropped.
    pub fn instantiate(
        api: Arc<Api>,
        dir: Option<Arc<tempfile::TempDir>>,
        args: Instantiate<'_>,
    ) -> Result<Fmi2Slave> {
        let name = args.name;
        let c_name = super::c_string(name, "instance name")?;
        let c_guid = super::c_string(args.guid, "guid")?;
        let c_res = args
            .resource_location
            .map(|r| super::c_string(r, "resource location"))
            .transpose()?;
        let log = Box::new(args.log);
        let callbacks = Box::new(Fmi2CallbackFunctions {
            logger: Some(fmi2_logger()),
            allocate_memory: Some(calloc),
            free_memory: Some(free),
            step_finished: None,
            component_environment: log.as_env(),
        });
        // SAFETY: valid C strings (or NULL for the resource location) and a callbacks
        // struct and log context that outlive the instance (both are owned by it).
        let c = unsafe {
            (api.f.instantiate)(
                c_name.as_ptr(),
                args.fmu_type,
                c_guid.as_ptr(),
                c_res.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &*callbacks,
                0,
                c_int::from(args.logging_on),
            )
        };
        if c.is_null() {
            return Err(Error::Call {
                instance: name.to_string(),
                function: "fmi2Instantiate",
                status: Status::Error,
            });
        }
        Ok(Fmi2Slave {
            api,
            c,
            name: name.to_string(),
            _callbacks: callbacks,
            _log: log,
            saved_state: std::ptr::null_mut(),
            stop_time: None,
            _dir: dir,
        })
    }

    /// The component pointer, for calling [`Functions`] directly (e.g. to test how an
    /// FMU handles calls a master would not make).
    pub fn raw(&self) -> Fmi2Component {
        self.c
    }

    /// The function table.
    pub fn functions(&self) -> &Functions {
        &self.api.f
    }

    /// fmi2SetDebugLogging for the given categories (all of the FMU's with none).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<()> {
        let f = self
            .api
            .f
            .set_debug_logging
            .ok_or_else(|| self.missing("fmi2SetDebugLogging"))?;
        let (_owned, ptrs) = super::c_strings(categories, "category")?;
        // SAFETY: ptrs holds ptrs.len() valid strings, alive during the call.
        let s = unsafe { f(self.c, c_int::from(on), ptrs.len(), ptrs.as_ptr()) };
        self.check("fmi2SetDebugLogging", s)
    }

    /// The current FMU state serialised (fmi2GetFMUstate, fmi2SerializedFMUstateSize,
    /// fmi2SerializeFMUstate, fmi2FreeFMUstate).
    pub fn serialize_state(&mut self) -> Result<Vec<u8>> {
        let missing = |function: &str| Error::MissingSymbol {
            fmu: self.name.clone(),
            function: function.into(),
        };
        let f = &self.api.f;
        let get = f.get_fmu_state.ok_or_else(|| missing("fmi2GetFMUstate"))?;
        let free_state = f
            .free_fmu_state
            .ok_or_else(|| missing("fmi2FreeFMUstate"))?;
        let size_of = f
            .serialized_fmu_state_size
            .ok_or_else(|| missing("fmi2SerializedFMUstateSize"))?;
        let serialize = f
            .serialize_fmu_state
            .ok_or_else(|| missing("fmi2SerializeFMUstate"))?;
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        // SAFETY: a NULL slot asks the FMU for a new state.
        self.check("fmi2GetFMUstate", unsafe { get(self.c, &mut state) })?;
        let mut size = 0usize;
        // SAFETY: a state of this instance and a valid out-parameter.
        let r = self.check("fmi2SerializedFMUstateSize", unsafe {
            size_of(self.c, state, &mut size)
        });
        let mut bytes = vec![0u8; size];
        let r = r.and_then(|()| {
            // SAFETY: a buffer of `size` writable bytes.
            let s = unsafe { serialize(self.c, state, bytes.as_mut_ptr().cast(), size) };
            self.check("fmi2SerializeFMUstate", s)
        });
        // SAFETY: the state was returned by this instance and is freed once.
        let freed = self.check("fmi2FreeFMUstate", unsafe {
            free_state(self.c, &mut state)
        });
        r.and(freed).map(|()| bytes)
    }

    /// The error of an absent optional function.
    fn missing(&self, function: &str) -> Error {
        Error::MissingSymbol {
            fmu: self.name.clone(),
            function: function.into(),
        }
    }

    fn check(&self, function: &'static str, status: c_int) -> Result<()> {
        check(&self.name, function, status)
    }
}

fn to_int(values: &[f64]) -> Vec<c_int> {
    values.iter().map(|v| v.round() as c_int).collect()
}

impl Slave for Fmi2Slave {
    fn instance_name(&self) -> &str {
        &self.name
    }

    fn fmi_version(&self) -> FmiVersion {
        FmiVersion::Fmi2
    }

    fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()> {
        self.stop_time = stop_time;
        // SAFETY: valid instance.
        let s = unsafe {
            (self.api.f.setup_experiment)(
                self.c,
                c_int::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start_time,
                c_int::from(stop_time.is_some()),
                stop_time.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s)?;
        // SAFETY: valid instance.
        let s = unsafe { (self.api.f.enter_initialization_mode)(self.c) };
        self.check("fmi2EnterInitializationMode", s)
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        // SAFETY: valid instance.
        let s = unsafe { (self.api.f.exit_initialization_mode)(self.c) };
        self.check("fmi2ExitInitializationMode", s)
    }

    fn get_real(&mut self, vr: &[u32], values: &mut [f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        // SAFETY: arrays of length vr.len().
        let s =
            unsafe { (self.api.f.get_real)(self.c, vr.as_ptr(), vr.len(), values.as_mut_ptr()) };
        self.check("fmi2GetReal", s)
    }

    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        // SAFETY: arrays of length vr.len().
        let s = unsafe { (self.api.f.set_real)(self.c, vr.as_ptr(), vr.len(), values.as_ptr()) };
        self.check("fmi2SetReal", s)
    }

    fn get_numeric(&mut self, t: VarType, vr: &[u32], values: &mut [f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        match t {
            VarType::Float64 => self.get_real(vr, values),
            VarType::Int32 | VarType::Enumeration | VarType::Boolean => {
                let mut buf = vec![0 as c_int; vr.len()];
                let (f, name) = if t == VarType::Boolean {
                    (self.api.f.get_boolean, "fmi2GetBoolean")
                } else {
                    (self.api.f.get_integer, "fmi2GetInteger")
                };
                // SAFETY: arrays of length vr.len().
                let s = unsafe { f(self.c, vr.as_ptr(), vr.len(), buf.as_mut_ptr()) };
                self.check(name, s)?;
                for (v, b) in values.iter_mut().zip(buf) {
                    *v = if t == VarType::Boolean {
                        f64::from(u8::from(b != 0))
                    } else {
                        f64::from(b)
                    };
                }
                Ok(())
            }
            other => Err(Error::Config(format!(
                "instance '{}': type {other:?} does not exist in FMI 2",
                self.name
            ))),
        }
    }

    fn set_numeric(&mut self, t: VarType, vr: &[u32], values: &[f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        match t {
            VarType::Float64 => self.set_real(vr, values),
            VarType::Int32 | VarType::Enumeration | VarType::Boolean => {
                let buf = if t == VarType::Boolean {
                    values.iter().map(|v| c_int::from(*v != 0.0)).collect()
                } else {
                    to_int(values)
                };
                let (f, name) = if t == VarType::Boolean {
                    (self.api.f.set_boolean, "fmi2SetBoolean")
                } else {
                    (self.api.f.set_integer, "fmi2SetInteger")
                };
                // SAFETY: arrays of length vr.len().
                let s = unsafe { f(self.c, vr.as_ptr(), vr.len(), buf.as_ptr()) };
                self.check(name, s)
            }
            other => Err(Error::Config(format!(
                "instance '{}': type {other:?} does not exist in FMI 2",
                self.name
            ))),
        }
    }

    fn set_string(&mut self, vr: &[u32], values: &[&str]) -> Result<()> {
        let f = self
            .api
            .f
            .set_string
            .ok_or_else(|| self.missing("fmi2SetString"))?;
        let (_owned, ptrs) = super::c_strings(values, "string")?;
        // SAFETY: arrays of length vr.len(), strings alive during the call.
        let s = unsafe { f(self.c, vr.as_ptr(), vr.len(), ptrs.as_ptr()) };
        self.check("fmi2SetString", s)
    }

    fn get_string(&mut self, vr: &[u32]) -> Result<Vec<String>> {
        let f = self
            .api
            .f
            .get_string
            .ok_or_else(|| self.missing("fmi2GetString"))?;
        let mut ptrs = vec![std::ptr::null::<c_char>(); vr.len()];
        // SAFETY: arrays of length vr.len().
        let s = unsafe { f(self.c, vr.as_ptr(), vr.len(), ptrs.as_mut_ptr()) };
        self.check("fmi2GetString", s)?;
        Ok(ptrs
            .into_iter()
            .map(|p| {
                if p.is_null() {
                    String::new()
                } else {
                    // SAFETY: NUL-terminated string owned by the FMU.
                    unsafe { std::ffi::CStr::from_ptr(p) }
                        .to_string_lossy()
                        .into_owned()
                }
            })
            .collect())
    }

    fn do_step(&mut self, t: f64, h: f64, no_set_state_prior: bool) -> Result<StepResult> {
        // SAFETY: valid instance.
        let s = unsafe { (self.api.f.do_step)(self.c, t, h, c_int::from(no_set_state_prior)) };
        match Status::from_raw(s) {
            Status::Ok | Status::Warning => Ok(StepResult::default()),
            Status::Discard => {
                // fmi2Terminated (3): the FMU ends the simulation; the step counts as taken
                // up to fmi2LastSuccessfulTime (2).
                let mut terminated: c_int = 0;
                let mut last = t + h;
                // SAFETY: valid instance; both queries are allowed after a Discard.
                unsafe {
                    if let Some(f) = self.api.f.get_boolean_status {
                        if f(self.c, 3, &mut terminated) != 0 {
                            terminated = 0;
                        }
                    }
                    if let Some(f) = self.api.f.get_real_status {
                        if f(self.c, 2, &mut last) != 0 {
                            last = t + h;
                        }
                    }
                }
                Ok(StepResult {
                    discarded: terminated == 0,
                    terminate: terminated != 0,
                    last_successful_time: Some(last),
                })
            }
            status => Err(Error::Call {
                instance: self.name.clone(),
                function: "fmi2DoStep",
                status,
            }),
        }
    }

    saved_state_calls!(c, "fmi2GetFMUstate", "fmi2SetFMUstate");

    fn set_input_derivatives(&mut self, vr: &[u32], order: i32, values: &[f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        let f = self
            .api
            .f
            .set_real_input_derivatives
            .ok_or_else(|| self.missing("fmi2SetRealInputDerivatives"))?;
        let orders = vec![order as c_int; vr.len()];
        // SAFETY: arrays of length vr.len().
        let s = unsafe {
            f(
                self.c,
                vr.as_ptr(),
                vr.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        };
        self.check("fmi2SetRealInputDerivatives", s)
    }

    fn terminate(&mut self) -> Result<()> {
        // SAFETY: valid instance.
        let s = unsafe { (self.api.f.terminate)(self.c) };
        self.check("fmi2Terminate", s)
    }
}

free_on_drop!(Fmi2Slave, c);
