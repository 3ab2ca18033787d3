//! FMI 2.0 Co-Simulation binding: the function table resolved from the shared library and
//! the [`Slave`] implementation over it.

use std::ffi::{c_char, c_int, c_void, CString};
use std::sync::Arc;

use libloading::Library;

use super::logger::{fmi2_logger, LogContext};
use super::{check, same_len, sym, sym_opt, Slave, StepResult};
use crate::error::{Error, Result, Status};
use crate::import::md::{FmiVersion, VarType};

type Component = *mut c_void;
type VariadicLogger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);
type FixedLogger = extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// `fmi2CallbackFunctions`.
#[repr(C)]
struct Callbacks {
    logger: Option<VariadicLogger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

extern "C" {
    fn calloc(nmemb: usize, size: usize) -> *mut c_void;
    fn free(ptr: *mut c_void);
}

type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const Callbacks,
    c_int,
    c_int,
) -> Component;
type FreeInstance = unsafe extern "C" fn(Component);
type SetupExperiment = unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int;
type Plain = unsafe extern "C" fn(Component) -> c_int;
type GetReal = unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> c_int;
type SetReal = unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> c_int;
type GetInt = unsafe extern "C" fn(Component, *const u32, usize, *mut c_int) -> c_int;
type SetInt = unsafe extern "C" fn(Component, *const u32, usize, *const c_int) -> c_int;
type GetString = unsafe extern "C" fn(Component, *const u32, usize, *mut *const c_char) -> c_int;
type SetString = unsafe extern "C" fn(Component, *const u32, usize, *const *const c_char) -> c_int;
type DoStep = unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int;
type GetState = unsafe extern "C" fn(Component, *mut *mut c_void) -> c_int;
type SetState = unsafe extern "C" fn(Component, *mut c_void) -> c_int;
type GetBooleanStatus = unsafe extern "C" fn(Component, c_int, *mut c_int) -> c_int;
type GetRealStatus = unsafe extern "C" fn(Component, c_int, *mut f64) -> c_int;
type InputDerivatives =
    unsafe extern "C" fn(Component, *const u32, usize, *const c_int, *const f64) -> c_int;

/// The FMI 2 functions the harness calls.
pub(crate) struct Api {
    _lib: Arc<Library>,
    instantiate: Instantiate,
    free_instance: FreeInstance,
    setup_experiment: SetupExperiment,
    enter_initialization_mode: Plain,
    exit_initialization_mode: Plain,
    terminate: Plain,
    get_real: GetReal,
    set_real: SetReal,
    get_integer: GetInt,
    set_integer: SetInt,
    get_boolean: GetInt,
    set_boolean: SetInt,
    get_string: Option<GetString>,
    set_string: Option<SetString>,
    do_step: DoStep,
    get_state: Option<GetState>,
    set_state: Option<SetState>,
    free_state: Option<GetState>,
    set_input_derivatives: Option<InputDerivatives>,
    get_boolean_status: Option<GetBooleanStatus>,
    get_real_status: Option<GetRealStatus>,
}

impl Api {
    /// Resolves the functions; `with_state`: the FMU declares canGetAndSetFMUstate, so
    /// the three state functions are required.
    pub(crate) fn load(lib: Arc<Library>, fmu: &str, with_state: bool) -> Result<Api> {
        let l = &lib;
        // SAFETY: each symbol is cast to its prototype from fmi2FunctionTypes.h.
        unsafe {
            let state = |name: &str| -> Result<Option<GetState>> {
                if with_state {
                    sym(l, fmu, name).map(Some)
                } else {
                    Ok(sym_opt(l, name))
                }
            };
            let get_state = state("fmi2GetFMUstate")?;
            let free_state = state("fmi2FreeFMUstate")?;
            let set_state = if with_state {
                Some(sym(l, fmu, "fmi2SetFMUstate")?)
            } else {
                sym_opt(l, "fmi2SetFMUstate")
            };
            Ok(Api {
                instantiate: sym(l, fmu, "fmi2Instantiate")?,
                free_instance: sym(l, fmu, "fmi2FreeInstance")?,
                setup_experiment: sym(l, fmu, "fmi2SetupExperiment")?,
                enter_initialization_mode: sym(l, fmu, "fmi2EnterInitializationMode")?,
                exit_initialization_mode: sym(l, fmu, "fmi2ExitInitializationMode")?,
                terminate: sym(l, fmu, "fmi2Terminate")?,
                get_real: sym(l, fmu, "fmi2GetReal")?,
                set_real: sym(l, fmu, "fmi2SetReal")?,
                get_integer: sym(l, fmu, "fmi2GetInteger")?,
                set_integer: sym(l, fmu, "fmi2SetInteger")?,
                get_boolean: sym(l, fmu, "fmi2GetBoolean")?,
                set_boolean: sym(l, fmu, "fmi2SetBoolean")?,
                get_string: sym_opt(l, "fmi2GetString"),
                set_string: sym_opt(l, "fmi2SetString"),
                do_step: sym(l, fmu, "fmi2DoStep")?,
                get_state,
                set_state,
                free_state,
                set_input_derivatives: sym_opt(l, "fmi2SetRealInputDerivatives"),
                get_boolean_status: sym_opt(l, "fmi2GetBooleanStatus"),
                get_real_status: sym_opt(l, "fmi2GetRealStatus"),
                _lib: lib.clone(),
            })
        }
    }
}

/// An FMI 2 Co-Simulation instance.
pub struct Fmi2Slave {
    api: Arc<Api>,
    c: Component,
    name: String,
    // Kept alive for the instance's lifetime: the FMU may keep pointers to both.
    _callbacks: Box<Callbacks>,
    _log: Box<LogContext>,
    saved_state: *mut c_void,
    stop_time: Option<f64>,
    _dir: Arc<tempfile::TempDir>,
}

impl Fmi2Slave {
    pub(crate) fn new(
        api: Arc<Api>,
        dir: Arc<tempfile::TempDir>,
        name: &str,
        guid: &str,
        resource_uri: &str,
        logging: bool,
    ) -> Result<Fmi2Slave> {
        let cstr = |s: &str, what: &str| {
            CString::new(s).map_err(|_| Error::Config(format!("{what} contains a NUL byte")))
        };
        let c_name = cstr(name, "instance name")?;
        let c_guid = cstr(guid, "guid")?;
        let c_res = cstr(resource_uri, "resource location")?;
        let mut log = Box::new(LogContext {
            instance: name.to_string(),
            verbose: logging,
        });
        // SAFETY: see logger.rs: on x86_64 SysV the fixed arguments of a variadic call are
        // passed as for a non-variadic one.
        let logger: VariadicLogger =
            unsafe { std::mem::transmute::<FixedLogger, VariadicLogger>(fmi2_logger) };
        let callbacks = Box::new(Callbacks {
            logger: Some(logger),
            allocate_memory: Some(calloc),
            free_memory: Some(free),
            step_finished: None,
            component_environment: (&mut *log as *mut LogContext).cast(),
        });
        // SAFETY: valid C strings and a callbacks struct that outlives the instance.
        let c = unsafe {
            (api.instantiate)(
                c_name.as_ptr(),
                1, // fmi2CoSimulation
                c_guid.as_ptr(),
                c_res.as_ptr(),
                &*callbacks,
                0,
                c_int::from(logging),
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
            (self.api.setup_experiment)(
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
        let s = unsafe { (self.api.enter_initialization_mode)(self.c) };
        self.check("fmi2EnterInitializationMode", s)
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        // SAFETY: valid instance.
        let s = unsafe { (self.api.exit_initialization_mode)(self.c) };
        self.check("fmi2ExitInitializationMode", s)
    }

    fn get_real(&mut self, vr: &[u32], values: &mut [f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        // SAFETY: arrays of length vr.len().
        let s = unsafe { (self.api.get_real)(self.c, vr.as_ptr(), vr.len(), values.as_mut_ptr()) };
        self.check("fmi2GetReal", s)
    }

    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        // SAFETY: arrays of length vr.len().
        let s = unsafe { (self.api.set_real)(self.c, vr.as_ptr(), vr.len(), values.as_ptr()) };
        self.check("fmi2SetReal", s)
    }

    fn get_numeric(&mut self, t: VarType, vr: &[u32], values: &mut [f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        match t {
            VarType::Float64 => self.get_real(vr, values),
            VarType::Int32 | VarType::Enumeration | VarType::Boolean => {
                let mut buf = vec![0 as c_int; vr.len()];
                let (f, name) = if t == VarType::Boolean {
                    (self.api.get_boolean, "fmi2GetBoolean")
                } else {
                    (self.api.get_integer, "fmi2GetInteger")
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
                    (self.api.set_boolean, "fmi2SetBoolean")
                } else {
                    (self.api.set_integer, "fmi2SetInteger")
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
        let f = self.api.set_string.ok_or_else(|| Error::MissingSymbol {
            fmu: self.name.clone(),
            function: "fmi2SetString".into(),
        })?;
        let owned: Vec<CString> = values
            .iter()
            .map(|s| CString::new(*s).map_err(|_| Error::Config("string with a NUL byte".into())))
            .collect::<Result<_>>()?;
        let ptrs: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: arrays of length vr.len(), strings alive during the call.
        let s = unsafe { f(self.c, vr.as_ptr(), vr.len(), ptrs.as_ptr()) };
        self.check("fmi2SetString", s)
    }

    fn get_string(&mut self, vr: &[u32]) -> Result<Vec<String>> {
        let f = self.api.get_string.ok_or_else(|| Error::MissingSymbol {
            fmu: self.name.clone(),
            function: "fmi2GetString".into(),
        })?;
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
        let s = unsafe { (self.api.do_step)(self.c, t, h, c_int::from(no_set_state_prior)) };
        match Status::from_raw(s) {
            Status::Ok | Status::Warning => Ok(StepResult::default()),
            Status::Discard => {
                // fmi2Terminated (3): the FMU ends the simulation; the step counts as taken
                // up to fmi2LastSuccessfulTime (2).
                let mut terminated: c_int = 0;
                let mut last = t + h;
                // SAFETY: valid instance; both queries are allowed after a Discard.
                unsafe {
                    if let Some(f) = self.api.get_boolean_status {
                        if f(self.c, 3, &mut terminated) != 0 {
                            terminated = 0;
                        }
                    }
                    if let Some(f) = self.api.get_real_status {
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

    fn can_save_state(&self) -> bool {
        self.api.get_state.is_some() && self.api.set_state.is_some()
    }

    fn save_state(&mut self) -> Result<()> {
        let f = self.api.get_state.ok_or_else(|| Error::MissingSymbol {
            fmu: self.name.clone(),
            function: "fmi2GetFMUstate".into(),
        })?;
        // SAFETY: null or a state previously returned by this instance (updated in place).
        let s = unsafe { f(self.c, &mut self.saved_state) };
        self.check("fmi2GetFMUstate", s)
    }

    fn restore_state(&mut self) -> Result<()> {
        let f = self.api.set_state.ok_or_else(|| Error::MissingSymbol {
            fmu: self.name.clone(),
            function: "fmi2SetFMUstate".into(),
        })?;
        if self.saved_state.is_null() {
            return Err(Error::Config(format!(
                "instance '{}': no saved FMU state to restore",
                self.name
            )));
        }
        // SAFETY: a state returned by this instance.
        let s = unsafe { f(self.c, self.saved_state) };
        self.check("fmi2SetFMUstate", s)
    }

    fn set_input_derivatives(&mut self, vr: &[u32], order: i32, values: &[f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        let f = self
            .api
            .set_input_derivatives
            .ok_or_else(|| Error::MissingSymbol {
                fmu: self.name.clone(),
                function: "fmi2SetRealInputDerivatives".into(),
            })?;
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
        let s = unsafe { (self.api.terminate)(self.c) };
        self.check("fmi2Terminate", s)
    }
}

impl Drop for Fmi2Slave {
    fn drop(&mut self) {
        // SAFETY: the instance and its saved state are valid and freed exactly once.
        unsafe {
            if !self.saved_state.is_null() {
                if let Some(f) = self.api.free_state {
                    let _ = f(self.c, &mut self.saved_state);
                }
            }
            (self.api.free_instance)(self.c);
        }
    }
}
