//! Model Exchange costs next to Co-Simulation's, in one run (in-process through the
//! export layer's checks, `fmu_export::Direct`): what an importer's integrator pays per
//! right-hand side (set time, inputs and states, read the derivatives), per directional
//! derivative (d(muscleVelocity, tendonForce)/d muscleLength: the Jacobian column an
//! implicit solver needs), and Co-Simulation's 1 ms doStep (RODAS4 inside) on the same
//! sinusoidal stretch at full activation.
//!
//! Run: `cargo bench -p bench --bench model_exchange`.

#![allow(non_snake_case)]

use std::hint::black_box;

use criterion::Criterion;
use fmu_export::Direct;
use HillMuscle::{vr, HillMuscle as Muscle};

const AMP: f64 = 0.005;
const W: f64 = 2.0 * std::f64::consts::PI * 2.0;

fn inputs(l0: f64, t: f64) -> (f64, f64) {
    (l0 + AMP * (W * t).sin(), AMP * W * (W * t).cos())
}

fn me_instance() -> (Direct<Muscle>, f64) {
    let mut m = Direct::<Muscle>::new_model_exchange();
    let l0 = m.get_f64(vr::TOTAL_LENGTH);
    m.set_f64(vr::ACTIVATION, 1.0).unwrap();
    m.exit_initialization().unwrap();
    m.enter_continuous_time_mode().unwrap();
    (m, l0)
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    let mut g = c.benchmark_group("model_exchange");

    let (mut m, l0) = me_instance();
    let mut x = [0.0; 2];
    m.get_continuous_states(&mut x).unwrap();
    let mut t = 0.0;
    g.bench_function("ME right-hand side", |b| {
        b.iter(|| {
            t += 1e-5;
            let (l, r) = inputs(l0, t);
            m.set_time(t).unwrap();
            m.set_f64(vr::TOTAL_LENGTH, l).unwrap();
            m.set_f64(vr::TOTAL_LENGTH_RATE, r).unwrap();
            m.set_continuous_states(&x).unwrap();
            let mut dx = [0.0; 2];
            m.get_derivatives(&mut dx).unwrap();
            black_box(dx)
        })
    });

    let (mut m, _) = me_instance();
    g.bench_function("ME directional derivative (2 unknowns x 1 known)", |b| {
        b.iter(|| {
            let mut out = [0.0; 2];
            m.directional_derivative(
                &[vr::MUSCLE_VELOCITY, vr::TENDON_FORCE],
                &[vr::MUSCLE_LENGTH],
                &[1.0],
                &mut out,
                false,
            )
            .unwrap();
            black_box(out)
        })
    });

    let mut cs = Direct::<Muscle>::new();
    let l0 = cs.get_f64(vr::TOTAL_LENGTH);
    cs.set_f64(vr::ACTIVATION, 1.0).unwrap();
    cs.exit_initialization().unwrap();
    let mut t = 0.0;
    g.bench_function("CS doStep 1 ms", |b| {
        b.iter(|| {
            let (l, r) = inputs(l0, t);
            cs.set_f64(vr::TOTAL_LENGTH, l).unwrap();
            cs.set_f64(vr::TOTAL_LENGTH_RATE, r).unwrap();
            cs.do_step(t, 1e-3).unwrap();
            t += 1e-3;
            black_box(cs.get_f64(vr::TENDON_FORCE))
        })
    });
    g.finish();
    c.final_summary();
}
