//! Cost of one HillMuscle communication step (1 ms) for a sinusoidal stretch with the
//! rate input and full activation, at the default tolerance (1e-6) and at 1e-10.
//!
//! Two paths:
//! - `rlib`: the FMI 2 C functions of the HillMuscle rlib, linked statically into
//!   this binary and called directly (no `dlopen`). The `Model` trait itself cannot
//!   be driven from outside `fmu-export`: `Model::do_step` needs a `fmu_export::Log`,
//!   which has only crate-private fields and no public constructor.
//! - `fmu`: the packaged `target/fmu/fmi2/HillMuscle.fmu`, unzipped and `dlopen`ed
//!   through the tests' importer (`tests/common`), like any master would.
//!
//! Each iteration is what a master does per step: one `fmi2SetReal` of
//! (totalLength, totalLengthRate), then `fmi2DoStep`. A separate `setReal only`
//! benchmark gives the cost of the set call alone. Before the timings the binary
//! prints the integrator work per step (steps, rejected, RHS, Jacobians), parsed from
//! the `logSolver` messages.
//!
//! Run: `cargo bench -p bench --bench do_step` (after
//! `cargo run --release -p package` for the `fmu` path).

#![allow(non_snake_case)]

#[path = "../../tests/common/mod.rs"]
mod common;

use std::ffi::{c_char, c_int, c_void, CString};
use std::hint::black_box;

use criterion::Criterion;

use HillMuscle::vr;

use common::{Fmi2Api, Fmi2CallbackFunctions, Sink};

// The FMI 2 functions the HillMuscle rlib exports (#[no_mangle]); linked statically.
extern "C" {
    fn fmi2GetTypesPlatform() -> *const c_char;
    fn fmi2GetVersion() -> *const c_char;
    fn fmi2SetDebugLogging(c: *mut c_void, on: c_int, n: usize, cat: *const *const c_char)
        -> c_int;
    fn fmi2Instantiate(
        name: *const c_char,
        ty: c_int,
        guid: *const c_char,
        res: *const c_char,
        f: *const Fmi2CallbackFunctions,
        vis: c_int,
        log: c_int,
    ) -> *mut c_void;
    fn fmi2FreeInstance(c: *mut c_void);
    fn fmi2SetupExperiment(
        c: *mut c_void,
        td: c_int,
        tol: f64,
        t0: f64,
        sd: c_int,
        t1: f64,
    ) -> c_int;
    fn fmi2EnterInitializationMode(c: *mut c_void) -> c_int;
    fn fmi2ExitInitializationMode(c: *mut c_void) -> c_int;
    fn fmi2Terminate(c: *mut c_void) -> c_int;
    fn fmi2Reset(c: *mut c_void) -> c_int;
    fn fmi2GetReal(c: *mut c_void, vr: *const u32, n: usize, v: *mut f64) -> c_int;
    fn fmi2SetReal(c: *mut c_void, vr: *const u32, n: usize, v: *const f64) -> c_int;
    fn fmi2GetInteger(c: *mut c_void, vr: *const u32, n: usize, v: *mut c_int) -> c_int;
    fn fmi2SetInteger(c: *mut c_void, vr: *const u32, n: usize, v: *const c_int) -> c_int;
    fn fmi2GetFMUstate(c: *mut c_void, s: *mut *mut c_void) -> c_int;
    fn fmi2SetFMUstate(c: *mut c_void, s: *mut c_void) -> c_int;
    fn fmi2FreeFMUstate(c: *mut c_void, s: *mut *mut c_void) -> c_int;
    fn fmi2SerializedFMUstateSize(c: *mut c_void, s: *mut c_void, size: *mut usize) -> c_int;
    fn fmi2SerializeFMUstate(c: *mut c_void, s: *mut c_void, b: *mut c_char, n: usize) -> c_int;
    fn fmi2DeSerializeFMUstate(
        c: *mut c_void,
        b: *const c_char,
        n: usize,
        s: *mut *mut c_void,
    ) -> c_int;
    fn fmi2SetRealInputDerivatives(
        c: *mut c_void,
        vr: *const u32,
        n: usize,
        o: *const c_int,
        v: *const f64,
    ) -> c_int;
    fn fmi2GetRealOutputDerivatives(
        c: *mut c_void,
        vr: *const u32,
        n: usize,
        o: *const c_int,
        v: *mut f64,
    ) -> c_int;
    fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, np: c_int) -> c_int;
    fn fmi2GetRealStatus(c: *mut c_void, k: c_int, v: *mut f64) -> c_int;
}

fn static_api() -> Fmi2Api {
    Fmi2Api {
        get_types_platform: fmi2GetTypesPlatform,
        get_version: fmi2GetVersion,
        set_debug_logging: fmi2SetDebugLogging,
        instantiate: fmi2Instantiate,
        free_instance: fmi2FreeInstance,
        setup_experiment: fmi2SetupExperiment,
        enter_initialization_mode: fmi2EnterInitializationMode,
        exit_initialization_mode: fmi2ExitInitializationMode,
        terminate: fmi2Terminate,
        reset: fmi2Reset,
        get_real: fmi2GetReal,
        set_real: fmi2SetReal,
        get_integer: fmi2GetInteger,
        set_integer: fmi2SetInteger,
        get_fmu_state: fmi2GetFMUstate,
        set_fmu_state: fmi2SetFMUstate,
        free_fmu_state: fmi2FreeFMUstate,
        serialized_fmu_state_size: fmi2SerializedFMUstateSize,
        serialize_fmu_state: fmi2SerializeFMUstate,
        de_serialize_fmu_state: fmi2DeSerializeFMUstate,
        set_real_input_derivatives: fmi2SetRealInputDerivatives,
        get_real_output_derivatives: fmi2GetRealOutputDerivatives,
        do_step: fmi2DoStep,
        get_real_status: fmi2GetRealStatus,
    }
}

const H: f64 = 1e-3;
/// Sinusoidal stretch: L = 0.14145 m + AMP sin(2 pi FREQ t), a = 1.
const AMP: f64 = 0.005;
const FREQ: f64 = 2.0;

struct Env {
    sink: Sink,
    callbacks: Fmi2CallbackFunctions,
}

/// One FMI 2 instance running the sinusoidal stretch.
struct Driver<'a> {
    api: &'a Fmi2Api,
    env: Box<Env>,
    c: *mut c_void,
    t: f64,
    k: u64,
}

impl<'a> Driver<'a> {
    fn new(api: &'a Fmi2Api, rtol: f64, log_solver: bool) -> Self {
        let mut env = Box::new(Env {
            sink: Sink::default(),
            callbacks: Fmi2CallbackFunctions {
                logger: Some(common::fmi2_logger()),
                allocate_memory: None,
                free_memory: None,
                step_finished: None,
                component_environment: std::ptr::null_mut(),
            },
        });
        env.callbacks.component_environment = &env.sink as *const Sink as *mut c_void;
        let guid =
            CString::new(<HillMuscle::HillMuscle as fmu_export::Binding>::info().instantiation_token).unwrap();
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            (api.instantiate)(
                c"bench".as_ptr(),
                1,
                guid.as_ptr(),
                std::ptr::null(),
                &env.callbacks,
                0,
                c_int::from(log_solver),
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate: {:?}", env.sink.take());
        let d = Driver {
            api,
            env,
            c,
            t: 0.0,
            k: 0,
        };
        // SAFETY: live component, arrays of the announced lengths.
        unsafe {
            if log_solver {
                let cat = [c"logSolver".as_ptr()];
                assert_eq!((api.set_debug_logging)(c, 1, 1, cat.as_ptr()), 0);
            }
            let (l, r) = d.inputs();
            let vrs = [
                vr::RELATIVE_TOLERANCE,
                vr::ACTIVATION,
                vr::TOTAL_LENGTH,
                vr::TOTAL_LENGTH_RATE,
            ];
            let vals = [rtol, 1.0, l, r];
            assert_eq!((api.set_real)(c, vrs.as_ptr(), 4, vals.as_ptr()), 0);
            assert_eq!((api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!((api.enter_initialization_mode)(c), 0);
            assert_eq!((api.exit_initialization_mode)(c), 0);
        }
        d
    }

    fn inputs(&self) -> (f64, f64) {
        let w = 2.0 * std::f64::consts::PI * FREQ;
        let t = self.k as f64 * H;
        (0.14145 + AMP * (w * t).sin(), AMP * w * (w * t).cos())
    }

    fn set_inputs(&mut self) {
        let (l, r) = self.inputs();
        let vrs = [vr::TOTAL_LENGTH, vr::TOTAL_LENGTH_RATE];
        // SAFETY: live component, two entries each.
        let s = unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), 2, [l, r].as_ptr()) };
        debug_assert_eq!(s, 0);
        black_box(s);
    }

    /// What a master does per communication step: set the inputs, step.
    fn step(&mut self) {
        self.set_inputs();
        // SAFETY: live component.
        let s = unsafe { (self.api.do_step)(self.c, self.t, H, 1) };
        assert_eq!(
            s,
            0,
            "fmi2DoStep at t = {}: {:?}",
            self.t,
            self.env.sink.take()
        );
        self.t += H;
        self.k += 1;
    }
}

impl Drop for Driver<'_> {
    fn drop(&mut self) {
        // SAFETY: freed once.
        unsafe { (self.api.free_instance)(self.c) }
    }
}

/// Mean integrator work per doStep over `n` steps, from the logSolver messages
/// "... N steps, N rejected, N RHS, N Jacobians ...".
fn solver_work(api: &Fmi2Api, rtol: f64, n: usize) -> [f64; 4] {
    let mut d = Driver::new(api, rtol, true);
    d.env.sink.take();
    let mut sum = [0u64; 4];
    for _ in 0..n {
        d.step();
        let msgs = d.env.sink.take();
        let m = msgs
            .iter()
            .find(|m| m.category == "logSolver")
            .unwrap_or_else(|| panic!("no logSolver message: {msgs:?}"));
        for (i, key) in ["steps", "rejected", "RHS", "Jacobians"].iter().enumerate() {
            sum[i] += count_before(&m.message, key)
                .unwrap_or_else(|| panic!("no '{key}' count in '{}'", m.message));
        }
    }
    sum.map(|s| s as f64 / n as f64)
}

/// The integer right before ` key` in `msg`.
fn count_before(msg: &str, key: &str) -> Option<u64> {
    let pos = msg.find(&format!(" {key}"))?;
    msg[..pos].rsplit([' ', ':', ',']).next()?.parse().ok()
}

fn main() {
    let rlib = static_api();
    let fmu = common::fmu_path(common::Version::Fmi2)
        .exists()
        .then(|| common::load(common::Version::Fmi2))
        .flatten();
    if fmu.is_none() {
        eprintln!("packaged FMU missing: only the rlib path is measured");
    }

    println!("integrator work per 1 ms doStep (sinusoidal stretch, a = 1, mean of 1000 steps):");
    println!(
        "{:>8} {:>7} {:>9} {:>7} {:>10}",
        "rtol", "steps", "rejected", "RHS", "Jacobians"
    );
    for rtol in [1e-6, 1e-10] {
        let w = solver_work(&rlib, rtol, 1000);
        println!(
            "{rtol:>8.0e} {:>7.3} {:>9.3} {:>7.3} {:>10.3}",
            w[0], w[1], w[2], w[3]
        );
    }

    let mut c = Criterion::default().configure_from_args();
    let mut paths: Vec<(&str, &Fmi2Api)> = vec![("rlib", &rlib)];
    if let Some(f) = fmu {
        paths.push(("fmu", f.f2()));
    }
    for (path, api) in paths {
        for (label, rtol) in [("1e-6", 1e-6), ("1e-10", 1e-10)] {
            let mut d = Driver::new(api, rtol, false);
            c.bench_function(&format!("doStep/{path}/rtol={label}"), |b| {
                b.iter(|| d.step())
            });
        }
        let mut d = Driver::new(api, 1e-6, false);
        c.bench_function(&format!("setReal only/{path}"), |b| {
            b.iter(|| d.set_inputs())
        });
    }
    c.final_summary();
}
