//! Test helpers over the workspace's importer (`fmi-import`): the packaged HillMuscle
//! FMU loaded once per process (packaged first when missing), and per-version instance
//! wrappers that return the raw FMI status, with log messages captured per instance.
//! Shared by `tests/*.rs` and `bench/benches/do_step.rs` (each compiles its own copy, so
//! not every item is used by every binary).
//!
//! The wrappers call the C functions directly (through fmi-import's function tables)
//! because the tests also make calls no master would make (NULL arrays, wrong sizes,
//! corrupted states) to check that the FMU refuses them.
#![allow(dead_code)]

use std::ffi::{c_char, c_int, c_void, CString};
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

pub use fmi_import::fmi2::Functions as Fmi2Api;
pub use fmi_import::fmi3::Functions as Fmi3Api;
pub use fmi_import::logger::{LogContext, LogMessage as LogMsg, LogSink as Sink};
use fmi_import::{fmi2, fmi3};
pub use fmi_import::{Causality, ModelDescription, Variable};

pub const OK: i32 = 0;
pub const WARNING: i32 = 1;
pub const DISCARD: i32 = 2;
pub const ERROR: i32 = 3;

/// Default maximum isometric force (MODEL.md §2).
pub const F0: f64 = 289.0;
/// The communication step of the tests.
pub const H: f64 = 1e-3;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
}

impl Version {
    pub fn number(self) -> u32 {
        match self {
            Version::Fmi2 => 2,
            Version::Fmi3 => 3,
        }
    }
}

/// What the tests look up in a model description.
pub trait DescExt {
    /// The variable `name` (panics when it is not declared).
    fn var(&self, name: &str) -> &Variable;
    fn vr(&self, name: &str) -> u32 {
        self.var(name).value_reference
    }
    /// Value references of every Float64 variable that is not a parameter (time, inputs,
    /// outputs, locals), in declaration order.
    fn real_signals(&self) -> Vec<u32>;
    /// Value references of every Float64 variable.
    fn all_reals(&self) -> Vec<u32>;
}

impl DescExt for ModelDescription {
    fn var(&self, name: &str) -> &Variable {
        self.variable(name)
            .unwrap_or_else(|| panic!("variable '{name}' not in modelDescription.xml"))
    }
    fn real_signals(&self) -> Vec<u32> {
        self.variables
            .iter()
            .filter(|v| {
                v.var_type == fmi_import::VarType::Float64
                    && v.causality != Causality::Parameter
                    && v.alias_of.is_none()
            })
            .map(|v| v.value_reference)
            .collect()
    }
    fn all_reals(&self) -> Vec<u32> {
        self.variables
            .iter()
            .filter(|v| v.var_type == fmi_import::VarType::Float64 && v.alias_of.is_none())
            .map(|v| v.value_reference)
            .collect()
    }
}

/// Path of a packaged FMU of this workspace, packaged first when missing.
pub fn model_fmu(v: Version, model: &str) -> PathBuf {
    fmi_import::packaged::fmu(v.number(), model)
}

/// Path of the packaged HillMuscle FMU (whether it exists or not).
pub fn fmu_path(v: Version) -> PathBuf {
    fmi_import::packaged::fmu_path(v.number(), "HillMuscle")
}

/// A loaded FMU and its model description.
pub struct Fmu {
    pub version: Version,
    pub desc: ModelDescription,
    pub fmu: fmi_import::Fmu,
}

impl Fmu {
    /// Loads the packaged FMU `model` (packaging the workspace first when it is missing).
    pub fn open(v: Version, model: &str) -> Fmu {
        let path = model_fmu(v, model);
        let fmu = fmi_import::Fmu::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let desc = fmu.model_description().clone();
        let expected = match v {
            Version::Fmi2 => fmi_import::FmiVersion::Fmi2,
            Version::Fmi3 => fmi_import::FmiVersion::Fmi3,
        };
        assert_eq!(desc.fmi_version, expected, "fmiVersion of {path:?}");
        assert_eq!(desc.co_simulation.model_identifier, model);
        Fmu {
            version: v,
            desc,
            fmu,
        }
    }
    pub fn vr(&self, name: &str) -> u32 {
        self.desc.vr(name)
    }
    /// Whether the binary exports `name`.
    pub fn has_symbol(&self, name: &str) -> bool {
        self.fmu.has_symbol(name)
    }
    pub fn f2(&self) -> &Fmi2Api {
        self.fmu.fmi2().expect("an FMI 2 FMU")
    }
    pub fn f3(&self) -> &Fmi3Api {
        self.fmu.fmi3().expect("an FMI 3 FMU")
    }
}

/// The packaged HillMuscle FMU of version `v`, loaded once per test process (packaged
/// first when missing). Always `Some`: the `Option` keeps the tests' `let Some(..) else`.
pub fn load(v: Version) -> Option<&'static Fmu> {
    static FMI2: OnceLock<Fmu> = OnceLock::new();
    static FMI3: OnceLock<Fmu> = OnceLock::new();
    let cell = match v {
        Version::Fmi2 => &FMI2,
        Version::Fmi3 => &FMI3,
    };
    Some(cell.get_or_init(|| Fmu::open(v, "HillMuscle")))
}

/// The FMI 3 logger of fmi-import (its environment: a [`LogContext`]).
pub fn fmi3_log_callback() -> fmi_import::types::Fmi3LogMessageCallback {
    fmi_import::logger::fmi3_logger()
}

fn capture(name: &str) -> (LogContext, Arc<Sink>) {
    let sink = Arc::new(Sink::new());
    let log = LogContext::Capture {
        instance: name.to_string(),
        sink: sink.clone(),
    };
    (log, sink)
}

type S = *const c_char;

// ------------------------------------------------------------------------------------
// Version-independent instance wrapper
// ------------------------------------------------------------------------------------

/// An opaque FMU state handle (`fmi2FMUstate` / `fmi3FMUState`).
pub type StatePtr = *mut c_void;

/// What the version-generic scenarios need of an instance.
pub trait Slave: Sized {
    fn fmu(&self) -> &'static Fmu;
    /// Instantiates a Co-Simulation instance (panics on NULL), loggingOn = false.
    fn new(fmu: &'static Fmu, name: &str) -> Self;
    /// FMI 2: setupExperiment + enterInitializationMode; FMI 3: enterInitializationMode.
    fn enter_init(&mut self, tolerance: Option<f64>) -> i32;
    fn exit_init(&mut self) -> i32;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> i32;
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> i32;
    fn set_enum(&mut self, vrs: &[u32], values: &[i64]) -> i32;
    fn get_enum(&mut self, vrs: &[u32], out: &mut [i64]) -> i32;
    fn do_step(&mut self, t: f64, h: f64) -> i32;
    fn terminate(&mut self) -> i32;
    fn reset(&mut self) -> i32;
    fn get_state(&mut self, state: &mut StatePtr) -> i32;
    fn set_state(&mut self, state: StatePtr) -> i32;
    fn free_state(&mut self, state: &mut StatePtr) -> i32;
    fn state_size(&mut self, state: StatePtr, size: &mut usize) -> i32;
    fn serialize_into(&mut self, state: StatePtr, buf: *mut u8, size: usize) -> i32;
    fn deserialize(&mut self, buf: *const u8, size: usize, state: &mut StatePtr) -> i32;
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> i32;
    fn sink(&self) -> &Sink;
    /// Raw component / instance pointer.
    fn raw(&self) -> *mut c_void;

    // ---- conveniences ----
    fn vr(&self, name: &str) -> u32 {
        self.fmu().vr(name)
    }
    fn set(&mut self, name: &str, value: f64) -> i32 {
        let vr = self.vr(name);
        self.set_real(&[vr], &[value])
    }
    fn get(&mut self, name: &str) -> f64 {
        let vr = self.vr(name);
        let mut out = [f64::NAN];
        let s = self.get_real(&[vr], &mut out);
        assert_eq!(s, OK, "get {name}: {:?}", self.logs());
        out[0]
    }
    /// Every non-parameter real (time, inputs, outputs, locals).
    fn signals(&mut self) -> Vec<f64> {
        let vrs = self.fmu().desc.real_signals();
        let mut out = vec![f64::NAN; vrs.len()];
        let s = self.get_real(&vrs, &mut out);
        assert_eq!(s, OK, "get signals: {:?}", self.logs());
        out
    }
    /// Every real variable, parameters included.
    fn all_reals(&mut self) -> Vec<f64> {
        let vrs = self.fmu().desc.all_reals();
        let mut out = vec![f64::NAN; vrs.len()];
        let s = self.get_real(&vrs, &mut out);
        assert_eq!(s, OK, "get all reals: {:?}", self.logs());
        out
    }
    fn logs(&self) -> Vec<LogMsg> {
        self.sink().take()
    }
    /// Serialises a state with the size/serialise pair.
    fn serialize(&mut self, state: StatePtr) -> Vec<u8> {
        let mut size = 0usize;
        assert_eq!(self.state_size(state, &mut size), OK, "{:?}", self.logs());
        let mut buf = vec![0u8; size];
        assert_eq!(
            self.serialize_into(state, buf.as_mut_ptr(), size),
            OK,
            "{:?}",
            self.logs()
        );
        buf
    }
    /// Bits of every signal, for bit-identical comparisons.
    fn signal_bits(&mut self) -> Vec<u64> {
        self.signals().iter().map(|x| x.to_bits()).collect()
    }
}

/// The [`Slave`] calls that are the same in both versions' wrappers (the two function
/// tables name these functions alike; `self.c` is the instance).
macro_rules! same_calls {
    () => {
        fn fmu(&self) -> &'static Fmu {
            self.fmu
        }
        fn terminate(&mut self) -> i32 {
            // SAFETY: live instance.
            unsafe { (self.api().terminate)(self.c) }
        }
        fn reset(&mut self) -> i32 {
            // SAFETY: live instance.
            unsafe { (self.api().reset.expect("reset"))(self.c) }
        }
        fn get_state(&mut self, state: &mut StatePtr) -> i32 {
            // SAFETY: state is a valid slot.
            unsafe { (self.api().get_fmu_state.expect("get_fmu_state"))(self.c, state) }
        }
        fn set_state(&mut self, state: StatePtr) -> i32 {
            // SAFETY: state from this FMU.
            unsafe { (self.api().set_fmu_state.expect("set_fmu_state"))(self.c, state) }
        }
        fn free_state(&mut self, state: &mut StatePtr) -> i32 {
            // SAFETY: state is a valid slot.
            unsafe { (self.api().free_fmu_state.expect("free_fmu_state"))(self.c, state) }
        }
        fn state_size(&mut self, state: StatePtr, size: &mut usize) -> i32 {
            // SAFETY: size is a valid out-parameter.
            unsafe {
                (self
                    .api()
                    .serialized_fmu_state_size
                    .expect("serialized_fmu_state_size"))(self.c, state, size)
            }
        }
        fn sink(&self) -> &Sink {
            &self.sink
        }
        fn raw(&self) -> *mut c_void {
            self.c
        }
    };
}

/// The categories as C strings and the array of their pointers (keep the strings
/// while the pointers are used).
fn c_categories(categories: &[&str]) -> (Vec<CString>, Vec<S>) {
    let c: Vec<CString> = categories
        .iter()
        .map(|s| CString::new(*s).unwrap())
        .collect();
    let p = c.iter().map(|s| s.as_ptr()).collect();
    (c, p)
}

/// The result of an instantiation `r` as a wrapper (None for a refusal) and the
/// messages logged during it.
macro_rules! wrapped {
    ($slave:ident, $fmu:ident, $r:ident, $sink:ident) => {{
        let msgs = $sink.take();
        let s = $r.ok().map(|inner| $slave {
            fmu: $fmu,
            c: inner.raw(),
            inner,
            sink: $sink,
        });
        (s, msgs)
    }};
}

pub struct Slave2 {
    fmu: &'static Fmu,
    inner: fmi2::Fmi2Slave,
    sink: Arc<Sink>,
    pub c: *mut c_void,
}

impl Slave2 {
    pub fn api(&self) -> &'static Fmi2Api {
        self.fmu.f2()
    }

    /// fmi2Instantiate with a capturing logger; returns the instance (None for NULL) and
    /// the messages logged during the call.
    pub fn try_instantiate(
        fmu: &'static Fmu,
        name: &str,
        fmu_type: c_int,
        guid: &str,
        logging_on: bool,
    ) -> (Option<Slave2>, Vec<LogMsg>) {
        let (log, sink) = capture(name);
        let r = fmu.fmu.instantiate_fmi2(fmi2::Instantiate {
            name,
            fmu_type,
            guid,
            resource_location: Some("file:///tmp/HillMuscle/resources"),
            logging_on,
            log,
        });
        wrapped!(Slave2, fmu, r, sink)
    }
}

impl Slave for Slave2 {
    same_calls!();
    fn new(fmu: &'static Fmu, name: &str) -> Self {
        let (s, msgs) = Self::try_instantiate(fmu, name, 1, &fmu.desc.guid, false);
        s.unwrap_or_else(|| panic!("fmi2Instantiate returned NULL: {msgs:?}"))
    }
    fn enter_init(&mut self, tolerance: Option<f64>) -> i32 {
        // SAFETY: live component.
        unsafe {
            let s = (self.api().setup_experiment)(
                self.c,
                c_int::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                0.0,
                0,
                0.0,
            );
            if s != OK {
                return s;
            }
            (self.api().enter_initialization_mode)(self.c)
        }
    }
    fn exit_init(&mut self) -> i32 {
        // SAFETY: live component.
        unsafe { (self.api().exit_initialization_mode)(self.c) }
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> i32 {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: arrays of the announced length.
        unsafe { (self.api().set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> i32 {
        assert_eq!(vrs.len(), out.len());
        // SAFETY: arrays of the announced length.
        unsafe { (self.api().get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }
    fn set_enum(&mut self, vrs: &[u32], values: &[i64]) -> i32 {
        let v: Vec<c_int> = values.iter().map(|x| *x as c_int).collect();
        // SAFETY: arrays of the announced length.
        unsafe { (self.api().set_integer)(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) }
    }
    fn get_enum(&mut self, vrs: &[u32], out: &mut [i64]) -> i32 {
        let mut v = vec![0 as c_int; vrs.len()];
        // SAFETY: arrays of the announced length.
        let s =
            unsafe { (self.api().get_integer)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        for (o, x) in out.iter_mut().zip(v) {
            *o = i64::from(x);
        }
        s
    }
    fn do_step(&mut self, t: f64, h: f64) -> i32 {
        // SAFETY: live component.
        unsafe { (self.api().do_step)(self.c, t, h, 1) }
    }
    fn serialize_into(&mut self, state: StatePtr, buf: *mut u8, size: usize) -> i32 {
        // SAFETY: the caller provides `size` writable bytes.
        unsafe {
            (self.api().serialize_fmu_state.expect("serialize_fmu_state"))(
                self.c,
                state,
                buf as *mut c_char,
                size,
            )
        }
    }
    fn deserialize(&mut self, buf: *const u8, size: usize, state: &mut StatePtr) -> i32 {
        // SAFETY: the caller provides `size` readable bytes.
        unsafe {
            (self
                .api()
                .de_serialize_fmu_state
                .expect("de_serialize_fmu_state"))(
                self.c, buf as *const c_char, size, state
            )
        }
    }
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> i32 {
        let (_c, p) = c_categories(categories);
        // SAFETY: p holds p.len() valid strings.
        unsafe {
            (self.api().set_debug_logging.expect("set_debug_logging"))(
                self.c,
                c_int::from(on),
                p.len(),
                p.as_ptr(),
            )
        }
    }
}

pub struct Slave3 {
    fmu: &'static Fmu,
    inner: fmi3::Fmi3Slave,
    sink: Arc<Sink>,
    pub c: *mut c_void,
}

impl Slave3 {
    pub fn api(&self) -> &'static Fmi3Api {
        self.fmu.f3()
    }

    /// A typed FMI 3 set: `values` for `vrs` (their lengths announced as they are).
    fn typed_set<T>(&self, f: fmi_import::types::Fmi3Set<T>, vrs: &[u32], values: &[T]) -> i32 {
        // SAFETY: live instance; arrays of the announced length.
        unsafe {
            f(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    /// A typed FMI 3 get into `out`.
    fn typed_get<T>(&self, f: fmi_import::types::Fmi3Get<T>, vrs: &[u32], out: &mut [T]) -> i32 {
        // SAFETY: live instance; arrays of the announced length.
        unsafe { f(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
    }

    /// fmi3InstantiateCoSimulation with a capturing logger; returns the instance (None
    /// for NULL) and the messages logged during the call.
    pub fn try_instantiate(
        fmu: &'static Fmu,
        name: &str,
        token: &str,
        logging_on: bool,
        event_mode_used: bool,
    ) -> (Option<Slave3>, Vec<LogMsg>) {
        let (log, sink) = capture(name);
        let r = fmu.fmu.instantiate_fmi3(fmi3::Instantiate {
            name,
            token,
            resource_path: Some("/tmp/HillMuscle/resources/"),
            logging_on,
            event_mode_used,
            log,
        });
        wrapped!(Slave3, fmu, r, sink)
    }
}

impl Slave for Slave3 {
    same_calls!();
    fn new(fmu: &'static Fmu, name: &str) -> Self {
        let (s, msgs) = Self::try_instantiate(fmu, name, &fmu.desc.guid, false, false);
        s.unwrap_or_else(|| panic!("fmi3InstantiateCoSimulation returned NULL: {msgs:?}"))
    }
    fn enter_init(&mut self, tolerance: Option<f64>) -> i32 {
        // SAFETY: live instance.
        unsafe {
            (self.api().enter_initialization_mode)(
                self.c,
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                0.0,
                false,
                0.0,
            )
        }
    }
    fn exit_init(&mut self) -> i32 {
        // SAFETY: live instance.
        unsafe { (self.api().exit_initialization_mode)(self.c) }
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> i32 {
        self.typed_set(self.api().acc.f64.1, vrs, values)
    }
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> i32 {
        self.typed_get(self.api().acc.f64.0, vrs, out)
    }
    fn set_enum(&mut self, vrs: &[u32], values: &[i64]) -> i32 {
        self.typed_set(self.api().acc.i64.expect("Int64").1, vrs, values)
    }
    fn get_enum(&mut self, vrs: &[u32], out: &mut [i64]) -> i32 {
        self.typed_get(self.api().acc.i64.expect("Int64").0, vrs, out)
    }
    fn do_step(&mut self, t: f64, h: f64) -> i32 {
        let (mut ev, mut term, mut early, mut last) = (true, true, true, f64::NAN);
        // SAFETY: live instance, valid out-parameters.
        let s = unsafe {
            (self.api().do_step)(
                self.c, t, h, true, &mut ev, &mut term, &mut early, &mut last,
            )
        };
        if s == OK {
            assert!(!ev && !term && !early, "fmi3DoStep flags set");
            assert_eq!(last.to_bits(), (t + h).to_bits(), "lastSuccessfulTime");
        }
        s
    }
    fn serialize_into(&mut self, state: StatePtr, buf: *mut u8, size: usize) -> i32 {
        // SAFETY: the caller provides `size` writable bytes.
        unsafe {
            (self.api().serialize_fmu_state.expect("serialize_fmu_state"))(self.c, state, buf, size)
        }
    }
    fn deserialize(&mut self, buf: *const u8, size: usize, state: &mut StatePtr) -> i32 {
        // SAFETY: the caller provides `size` readable bytes.
        unsafe {
            (self
                .api()
                .deserialize_fmu_state
                .expect("deserialize_fmu_state"))(self.c, buf, size, state)
        }
    }
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> i32 {
        let (_c, p) = c_categories(categories);
        // SAFETY: p holds p.len() valid strings.
        unsafe {
            (self.api().set_debug_logging.expect("set_debug_logging"))(
                self.c,
                on,
                p.len(),
                p.as_ptr(),
            )
        }
    }
}

pub mod scenarios;
