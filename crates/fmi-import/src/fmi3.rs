//! FMI 3.0 Co-Simulation binding: the function table and the [`Slave`] implementation.

use std::ffi::{c_char, c_int, c_void};
use std::sync::Arc;

use libloading::Library;

use super::logger::{fmi3_logger, LogContext};
use super::{check, same_len, sym, sym_opt, Slave, StepResult};
use crate::error::{Error, Result, Status};
use crate::md::{FmiVersion, VarType};
use crate::types::*;

type Get<T> = Fmi3Get<T>;
type Set<T> = Fmi3Set<T>;

/// Typed get/set pairs: only the Float64 pair is required.
#[derive(Clone, Copy)]
pub struct Accessors {
    pub f64: (Get<f64>, Set<f64>),
    pub f32: Option<(Get<f32>, Set<f32>)>,
    pub i8: Option<(Get<i8>, Set<i8>)>,
    pub u8: Option<(Get<u8>, Set<u8>)>,
    pub i16: Option<(Get<i16>, Set<i16>)>,
    pub u16: Option<(Get<u16>, Set<u16>)>,
    pub i32: Option<(Get<i32>, Set<i32>)>,
    pub u32: Option<(Get<u32>, Set<u32>)>,
    pub i64: Option<(Get<i64>, Set<i64>)>,
    pub u64: Option<(Get<u64>, Set<u64>)>,
    pub boolean: Option<(Get<bool>, Set<bool>)>,
    pub string: Option<(Get<*const c_char>, Set<*const c_char>)>,
}

/// The FMI 3 functions (fmi3Functions.h) a Co-Simulation importer calls; optional ones
/// are `None` when the FMU does not export them.
#[derive(Clone, Copy)]
pub struct Functions {
    pub get_version: Option<Fmi3GetVersion>,
    pub set_debug_logging: Option<Fmi3SetDebugLogging>,
    pub instantiate_model_exchange: Option<Fmi3InstantiateModelExchange>,
    pub instantiate_co_simulation: Fmi3InstantiateCoSimulation,
    pub free_instance: Fmi3FreeInstance,
    pub enter_initialization_mode: Fmi3EnterInitializationMode,
    pub exit_initialization_mode: Fmi3InstanceCall,
    pub terminate: Fmi3InstanceCall,
    pub reset: Option<Fmi3InstanceCall>,
    pub do_step: Fmi3DoStep,
    pub acc: Accessors,
    pub get_fmu_state: Option<Fmi3GetFmuState>,
    pub set_fmu_state: Option<Fmi3SetFmuState>,
    pub free_fmu_state: Option<Fmi3GetFmuState>,
    pub serialized_fmu_state_size: Option<Fmi3SerializedFmuStateSize>,
    pub serialize_fmu_state: Option<Fmi3SerializeFmuState>,
    pub deserialize_fmu_state: Option<Fmi3DeserializeFmuState>,
    pub get_output_derivatives: Option<Fmi3GetOutputDerivatives>,
}

/// An FMI 3 function table and the shared library it came from.
pub struct Api {
    /// The functions.
    pub f: Functions,
    _lib: Arc<Library>,
}

impl Api {
    /// Resolves the functions; `with_state`: the FMU declares canGetAndSetFMUState, so
    /// the three state functions are required.
    pub fn load(lib: Arc<Library>, fmu: &str, with_state: bool) -> Result<Api> {
        let l = &lib;
        // SAFETY: each symbol is cast to its prototype from fmi3FunctionTypes.h (the
        // types module); the library stays loaded as long as the table (`_lib`).
        unsafe {
            macro_rules! pair {
                ($t:ty, $g:literal, $s:literal) => {
                    match (sym_opt::<Get<$t>>(l, $g), sym_opt::<Set<$t>>(l, $s)) {
                        (Some(g), Some(s)) => Some((g, s)),
                        _ => None,
                    }
                };
            }
            let acc = Accessors {
                f64: (
                    sym(l, fmu, "fmi3GetFloat64")?,
                    sym(l, fmu, "fmi3SetFloat64")?,
                ),
                f32: pair!(f32, "fmi3GetFloat32", "fmi3SetFloat32"),
                i8: pair!(i8, "fmi3GetInt8", "fmi3SetInt8"),
                u8: pair!(u8, "fmi3GetUInt8", "fmi3SetUInt8"),
                i16: pair!(i16, "fmi3GetInt16", "fmi3SetInt16"),
                u16: pair!(u16, "fmi3GetUInt16", "fmi3SetUInt16"),
                i32: pair!(i32, "fmi3GetInt32", "fmi3SetInt32"),
                u32: pair!(u32, "fmi3GetUInt32", "fmi3SetUInt32"),
                i64: pair!(i64, "fmi3GetInt64", "fmi3SetInt64"),
                u64: pair!(u64, "fmi3GetUInt64", "fmi3SetUInt64"),
                boolean: pair!(bool, "fmi3GetBoolean", "fmi3SetBoolean"),
                string: pair!(*const c_char, "fmi3GetString", "fmi3SetString"),
            };
            let (get_fmu_state, set_fmu_state, free_fmu_state) = if with_state {
                (
                    Some(sym(l, fmu, "fmi3GetFMUState")?),
                    Some(sym(l, fmu, "fmi3SetFMUState")?),
                    Some(sym(l, fmu, "fmi3FreeFMUState")?),
                )
            } else {
                (
                    sym_opt(l, "fmi3GetFMUState"),
                    sym_opt(l, "fmi3SetFMUState"),
                    sym_opt(l, "fmi3FreeFMUState"),
                )
            };
            let f = Functions {
                get_version: sym_opt(l, "fmi3GetVersion"),
                set_debug_logging: sym_opt(l, "fmi3SetDebugLogging"),
                instantiate_model_exchange: sym_opt(l, "fmi3InstantiateModelExchange"),
                instantiate_co_simulation: sym(l, fmu, "fmi3InstantiateCoSimulation")?,
                free_instance: sym(l, fmu, "fmi3FreeInstance")?,
                enter_initialization_mode: sym(l, fmu, "fmi3EnterInitializationMode")?,
                exit_initialization_mode: sym(l, fmu, "fmi3ExitInitializationMode")?,
                terminate: sym(l, fmu, "fmi3Terminate")?,
                reset: sym_opt(l, "fmi3Reset"),
                do_step: sym(l, fmu, "fmi3DoStep")?,
                acc,
                get_fmu_state,
                set_fmu_state,
                free_fmu_state,
                serialized_fmu_state_size: sym_opt(l, "fmi3SerializedFMUStateSize"),
                serialize_fmu_state: sym_opt(l, "fmi3SerializeFMUState"),
                deserialize_fmu_state: sym_opt(l, "fmi3DeserializeFMUState"),
                get_output_derivatives: sym_opt(l, "fmi3GetOutputDerivatives"),
            };
            Ok(Api {
                f,
                _lib: lib.clone(),
            })
        }
    }
}

/// How to instantiate: the arguments of fmi3InstantiateCoSimulation that matter here.
pub struct Instantiate<'a> {
    /// instanceName
    pub name: &'a str,
    /// instantiationToken
    pub token: &'a str,
    /// resourcePath (a directory path ending in '/'), or NULL
    pub resource_path: Option<&'a str>,
    /// loggingOn
    pub logging_on: bool,
    /// eventModeUsed (the master here never uses event mode; true tests a refusal)
    pub event_mode_used: bool,
    /// Where the FMU's messages go.
    pub log: LogContext,
}

/// An FMI 3 Co-Simulation instance.
pub struct Fmi3Slave {
    api: Arc<Api>,
    i: Fmi3Instance,
    name: String,
    _log: Box<LogContext>,
    saved_state: *mut c_void,
    _dir: Option<Arc<tempfile::TempDir>>,
}

impl Fmi3Slave {
    /// fmi3InstantiateCoSimulation. `dir`: the unpacked FMU, kept until the instance is
    /// dropped.
    pub fn instantiate(
        api: Arc<Api>,
        dir: Option<Arc<tempfile::TempDir>>,
        args: Instantiate<'_>,
    ) -> Result<Fmi3Slave> {
        let name = args.name;
        let c_name = super::c_string(name, "instance name")?;
        let c_token = super::c_string(args.token, "instantiation token")?;
        let c_res = args
            .resource_path
            .map(|r| super::c_string(r, "resource path"))
            .transpose()?;
        let log = Box::new(args.log);
        // SAFETY: valid C strings (or NULL for the resource path); the log context is
        // owned by the instance and outlives it.
        let i = unsafe {
            (api.f.instantiate_co_simulation)(
                c_name.as_ptr(),
                c_token.as_ptr(),
                c_res.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                false,
                args.logging_on,
                args.event_mode_used,
                false,
                std::ptr::null(),
                0,
                log.as_env(),
                Some(fmi3_logger()),
                None,
            )
        };
        if i.is_null() {
            return Err(Error::Call {
                instance: name.to_string(),
                function: "fmi3InstantiateCoSimulation",
                status: Status::Error,
            });
        }
        Ok(Fmi3Slave {
            api,
            i,
            name: name.to_string(),
            _log: log,
            saved_state: std::ptr::null_mut(),
            _dir: dir,
        })
    }

    /// The instance pointer, for calling [`Functions`] directly (e.g. to test how an FMU
    /// handles calls a master would not make).
    pub fn raw(&self) -> Fmi3Instance {
        self.i
    }

    /// The function table.
    pub fn functions(&self) -> &Functions {
        &self.api.f
    }

    fn check(&self, function: &'static str, status: c_int) -> Result<()> {
        check(&self.name, function, status)
    }

    fn missing(&self, function: &str) -> Error {
        Error::MissingSymbol {
            fmu: self.name.clone(),
            function: function.into(),
        }
    }
}

macro_rules! get_as_f64 {
    ($self:ident, $field:ident, $t:ty, $name:literal, $vr:ident, $values:ident, $conv:expr) => {{
        let (g, _) = $self.api.f.acc.$field.ok_or_else(|| $self.missing($name))?;
        let mut buf: Vec<$t> = vec![Default::default(); $vr.len()];
        // SAFETY: arrays of length vr.len() (scalar variables).
        let s = unsafe {
            g(
                $self.i,
                $vr.as_ptr(),
                $vr.len(),
                buf.as_mut_ptr(),
                buf.len(),
            )
        };
        $self.check($name, s)?;
        for (v, b) in $values.iter_mut().zip(buf) {
            *v = $conv(b);
        }
        Ok(())
    }};
}

macro_rules! set_from_f64 {
    // integers: the value rounded to the nearest
    ($self:ident, $field:ident, $t:ty, $name:literal, $vr:ident, $values:ident, round) => {
        set_from_f64!($self, $field, $t, $name, $vr, $values, |v: f64| v.round()
            as $t)
    };
    ($self:ident, $field:ident, $t:ty, $name:literal, $vr:ident, $values:ident, $conv:expr) => {{
        let (_, s) = $self.api.f.acc.$field.ok_or_else(|| $self.missing($name))?;
        let buf: Vec<$t> = $values.iter().map(|v| $conv(*v)).collect();
        // SAFETY: arrays of length vr.len() (scalar variables).
        let st = unsafe { s($self.i, $vr.as_ptr(), $vr.len(), buf.as_ptr(), buf.len()) };
        $self.check($name, st)
    }};
}

impl Slave for Fmi3Slave {
    fn instance_name(&self) -> &str {
        &self.name
    }

    fn fmi_version(&self) -> FmiVersion {
        FmiVersion::Fmi3
    }

    fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()> {
        // SAFETY: valid instance.
        let s = unsafe {
            (self.api.f.enter_initialization_mode)(
                self.i,
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                start_time,
                stop_time.is_some(),
                stop_time.unwrap_or(0.0),
            )
        };
        self.check("fmi3EnterInitializationMode", s)
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        // SAFETY: valid instance. Without event mode the FMU is in Step Mode afterwards.
        let s = unsafe { (self.api.f.exit_initialization_mode)(self.i) };
        self.check("fmi3ExitInitializationMode", s)
    }

    fn get_real(&mut self, vr: &[u32], values: &mut [f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        let g = self.api.f.acc.f64.0;
        // SAFETY: arrays of length vr.len().
        let s = unsafe {
            g(
                self.i,
                vr.as_ptr(),
                vr.len(),
                values.as_mut_ptr(),
                values.len(),
            )
        };
        self.check("fmi3GetFloat64", s)
    }

    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        let f = self.api.f.acc.f64.1;
        // SAFETY: arrays of length vr.len().
        let s = unsafe { f(self.i, vr.as_ptr(), vr.len(), values.as_ptr(), values.len()) };
        self.check("fmi3SetFloat64", s)
    }

    fn get_numeric(&mut self, t: VarType, vr: &[u32], values: &mut [f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        match t {
            VarType::Float64 => self.get_real(vr, values),
            VarType::Float32 => {
                get_as_f64!(self, f32, f32, "fmi3GetFloat32", vr, values, f64::from)
            }
            VarType::Int8 => get_as_f64!(self, i8, i8, "fmi3GetInt8", vr, values, f64::from),
            VarType::UInt8 => get_as_f64!(self, u8, u8, "fmi3GetUInt8", vr, values, f64::from),
            VarType::Int16 => get_as_f64!(self, i16, i16, "fmi3GetInt16", vr, values, f64::from),
            VarType::UInt16 => get_as_f64!(self, u16, u16, "fmi3GetUInt16", vr, values, f64::from),
            VarType::Int32 => get_as_f64!(self, i32, i32, "fmi3GetInt32", vr, values, f64::from),
            VarType::UInt32 => get_as_f64!(self, u32, u32, "fmi3GetUInt32", vr, values, f64::from),
            VarType::Int64 | VarType::Enumeration => {
                get_as_f64!(self, i64, i64, "fmi3GetInt64", vr, values, |b: i64| b
                    as f64)
            }
            VarType::UInt64 => {
                get_as_f64!(self, u64, u64, "fmi3GetUInt64", vr, values, |b: u64| b
                    as f64)
            }
            VarType::Boolean => get_as_f64!(
                self,
                boolean,
                bool,
                "fmi3GetBoolean",
                vr,
                values,
                |b: bool| f64::from(u8::from(b))
            ),
            other => Err(Error::Config(format!(
                "instance '{}': type {other:?} is not numeric",
                self.name
            ))),
        }
    }

    fn set_numeric(&mut self, t: VarType, vr: &[u32], values: &[f64]) -> Result<()> {
        same_len(&self.name, vr.len(), values.len())?;
        match t {
            VarType::Float64 => self.set_real(vr, values),
            VarType::Float32 => {
                set_from_f64!(self, f32, f32, "fmi3SetFloat32", vr, values, |v: f64| v
                    as f32)
            }
            VarType::Int8 => set_from_f64!(self, i8, i8, "fmi3SetInt8", vr, values, round),
            VarType::UInt8 => set_from_f64!(self, u8, u8, "fmi3SetUInt8", vr, values, round),
            VarType::Int16 => set_from_f64!(self, i16, i16, "fmi3SetInt16", vr, values, round),
            VarType::UInt16 => set_from_f64!(self, u16, u16, "fmi3SetUInt16", vr, values, round),
            VarType::Int32 => set_from_f64!(self, i32, i32, "fmi3SetInt32", vr, values, round),
            VarType::UInt32 => set_from_f64!(self, u32, u32, "fmi3SetUInt32", vr, values, round),
            VarType::Int64 | VarType::Enumeration => {
                set_from_f64!(self, i64, i64, "fmi3SetInt64", vr, values, round)
            }
            VarType::UInt64 => set_from_f64!(self, u64, u64, "fmi3SetUInt64", vr, values, round),
            VarType::Boolean => set_from_f64!(
                self,
                boolean,
                bool,
                "fmi3SetBoolean",
                vr,
                values,
                |v: f64| v != 0.0
            ),
            other => Err(Error::Config(format!(
                "instance '{}': type {other:?} is not numeric",
                self.name
            ))),
        }
    }

    fn set_string(&mut self, vr: &[u32], values: &[&str]) -> Result<()> {
        let (_, f) = self
            .api
            .f
            .acc
            .string
            .ok_or_else(|| self.missing("fmi3SetString"))?;
        let (_owned, ptrs) = super::c_strings(values, "string")?;
        // SAFETY: arrays of length vr.len(), strings alive during the call.
        let s = unsafe { f(self.i, vr.as_ptr(), vr.len(), ptrs.as_ptr(), ptrs.len()) };
        self.check("fmi3SetString", s)
    }

    fn get_string(&mut self, vr: &[u32]) -> Result<Vec<String>> {
        let (g, _) = self
            .api
            .f
            .acc
            .string
            .ok_or_else(|| self.missing("fmi3GetString"))?;
        let mut ptrs = vec![std::ptr::null::<c_char>(); vr.len()];
        // SAFETY: arrays of length vr.len().
        let s = unsafe { g(self.i, vr.as_ptr(), vr.len(), ptrs.as_mut_ptr(), ptrs.len()) };
        self.check("fmi3GetString", s)?;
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
        let mut event = false;
        let mut terminate = false;
        let mut early = false;
        let mut last = t;
        // SAFETY: valid instance and out-pointers.
        let s = unsafe {
            (self.api.f.do_step)(
                self.i,
                t,
                h,
                no_set_state_prior,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        match Status::from_raw(s) {
            Status::Ok | Status::Warning => Ok(StepResult {
                discarded: false,
                terminate,
                last_successful_time: early.then_some(last),
            }),
            Status::Discard => Ok(StepResult {
                discarded: true,
                terminate,
                last_successful_time: Some(last),
            }),
            status => Err(Error::Call {
                instance: self.name.clone(),
                function: "fmi3DoStep",
                status,
            }),
        }
    }

    saved_state_calls!(i, "fmi3GetFMUState", "fmi3SetFMUState");

    fn set_input_derivatives(&mut self, _vr: &[u32], _order: i32, _values: &[f64]) -> Result<()> {
        Err(Error::Config(format!(
            "instance '{}': FMI 3 Co-Simulation has no input derivatives; connect the rate \
             to an input variable instead",
            self.name
        )))
    }

    fn terminate(&mut self) -> Result<()> {
        // SAFETY: valid instance.
        let s = unsafe { (self.api.f.terminate)(self.i) };
        self.check("fmi3Terminate", s)
    }
}

free_on_drop!(Fmi3Slave, i);
