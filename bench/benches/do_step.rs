//! Cost of one HillMuscle communication step (1 ms) for a sinusoidal stretch with the
//! rate input and full activation, at the default tolerance (1e-6) and at 1e-10.
//!
//! Two paths:
//! - `rlib`: the FMI 2 C functions of the HillMuscle rlib, linked statically into
//!   this binary (fmi-import's linked function table, no `dlopen`), i.e. the export
//!   layer's checks and state machine without the dynamic loader.
//! - `fmu`: the packaged `target/fmu/fmi2/HillMuscle.fmu`, unzipped and `dlopen`ed
//!   through fmi-import (`tests/common`), like any master would.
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

use std::hint::black_box;
use std::sync::Arc;

use criterion::Criterion;
use fmi_import::fmi2::{Api, Fmi2Slave, Instantiate};
use fmi_import::Slave;
use fmu_export::Binding;
use HillMuscle::vr;

use common::{LogContext, Sink};

const H: f64 = 1e-3;
/// Sinusoidal stretch: L = 0.14145 m + AMP sin(2 pi FREQ t), a = 1.
const AMP: f64 = 0.005;
const FREQ: f64 = 2.0;

/// One FMI 2 instance running the sinusoidal stretch.
struct Driver {
    inst: Fmi2Slave,
    sink: Arc<Sink>,
    t: f64,
    k: u64,
}

impl Driver {
    fn new(api: &Arc<Api>, rtol: f64, log_solver: bool) -> Self {
        let sink = Arc::new(Sink::new());
        let guid = <HillMuscle::HillMuscle as Binding>::info().instantiation_token;
        let inst = Fmi2Slave::instantiate(
            api.clone(),
            None,
            Instantiate {
                name: "bench",
                fmu_type: fmi_import::types::FMI2_CO_SIMULATION,
                guid,
                resource_location: None,
                logging_on: log_solver,
                log: LogContext::Capture {
                    instance: "bench".into(),
                    sink: sink.clone(),
                },
            },
        )
        .unwrap_or_else(|e| panic!("{e}: {:?}", sink.take()));
        let mut d = Driver {
            inst,
            sink,
            t: 0.0,
            k: 0,
        };
        if log_solver {
            d.inst.set_debug_logging(true, &["logSolver"]).unwrap();
        }
        let (l, r) = d.inputs();
        let vrs = [
            vr::RELATIVE_TOLERANCE,
            vr::ACTIVATION,
            vr::TOTAL_LENGTH,
            vr::TOTAL_LENGTH_RATE,
        ];
        d.inst.set_real(&vrs, &[rtol, 1.0, l, r]).unwrap();
        d.inst.enter_initialization_mode(None, 0.0, None).unwrap();
        d.inst.exit_initialization_mode().unwrap();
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
        let s = self.inst.set_real(&vrs, &[l, r]);
        debug_assert!(s.is_ok());
        let _ = black_box(s);
    }

    /// What a master does per communication step: set the inputs, step.
    fn step(&mut self) {
        self.set_inputs();
        let s = self.inst.do_step(self.t, H, true);
        assert!(
            s.as_ref().is_ok_and(|r| !r.discarded && !r.terminate),
            "fmi2DoStep at t = {}: {s:?} {:?}",
            self.t,
            self.sink.take()
        );
        self.t += H;
        self.k += 1;
    }
}

/// Mean integrator work per doStep over `n` steps, from the logSolver messages
/// "... N steps, N rejected, N RHS, N Jacobians ...".
fn solver_work(api: &Arc<Api>, rtol: f64, n: usize) -> [f64; 4] {
    let mut d = Driver::new(api, rtol, true);
    d.sink.take();
    let mut sum = [0u64; 4];
    for _ in 0..n {
        d.step();
        let msgs = d.sink.take();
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
    let rlib = Arc::new(Api::linked(fmi_import::fmi2_linked_functions!()));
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
    let mut paths: Vec<(&str, Arc<Api>)> = vec![("rlib", rlib.clone())];
    if let Some(f) = fmu {
        if let fmi_import::Api::Fmi2(api) = f.fmu.api() {
            paths.push(("fmu", api.clone()));
        }
    }
    for (path, api) in paths {
        for (label, rtol) in [("1e-6", 1e-6), ("1e-10", 1e-10)] {
            let mut d = Driver::new(&api, rtol, false);
            c.bench_function(&format!("doStep/{path}/rtol={label}"), |b| {
                b.iter(|| d.step())
            });
        }
        let mut d = Driver::new(&api, 1e-6, false);
        c.bench_function(&format!("setReal only/{path}"), |b| {
            b.iter(|| d.set_inputs())
        });
    }
    c.final_summary();
}
