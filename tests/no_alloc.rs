//! doStep allocates nothing: a counting global allocator around 1000 steps of the
//! model (set inputs, step, read every output), elastic and rigid, at two tolerances.
//! Only allocations of the measuring thread count (libtest's own threads allocate too).

use fmu_export::Direct;
use HillMuscle::{vr, HillMuscle as Muscle};

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

const OUTPUTS: [u32; 8] = [
    vr::TENDON_FORCE,
    vr::MUSCLE_LENGTH,
    vr::TENDON_LENGTH,
    vr::MUSCLE_VELOCITY,
    vr::TENDON_VELOCITY,
    vr::ACTIVE_FORCE,
    vr::PASSIVE_FORCE,
    vr::DAMPING_FORCE,
];

fn run(tendon_model: i64, rtol: f64) -> (u64, f64) {
    let mut m = Direct::<Muscle>::new();
    let l0 = m.get_f64(vr::TOTAL_LENGTH);
    m.set_int(vr::TENDON_MODEL, tendon_model).expect("set");
    m.set_f64(vr::RELATIVE_TOLERANCE, rtol).expect("set");
    m.exit_initialization().expect("initialisation");
    let h = 1e-3;
    let w = 2.0 * std::f64::consts::PI;
    let mut checksum = 0.0;
    let ((), allocs) = alloc_count::allocations(|| {
        for k in 0..1000 {
            let t = k as f64 * h;
            m.set_f64(vr::TOTAL_LENGTH, l0 + 0.006 * (w * t).sin())
                .expect("set");
            m.set_f64(vr::TOTAL_LENGTH_RATE, 0.006 * w * (w * t).cos())
                .expect("set");
            m.set_f64(vr::ACTIVATION, if k % 200 < 100 { 1.0 } else { 0.2 })
                .expect("set");
            m.do_step(t, h).expect("step");
            for o in OUTPUTS {
                checksum += m.get_f64(o);
            }
        }
    });
    (allocs, checksum)
}

#[test]
fn do_step_and_get_set_allocate_nothing() {
    for (model, rtol) in [(1, 1e-6), (1, 1e-10), (2, 1e-6)] {
        let (allocs, checksum) = run(model, rtol);
        assert!(checksum.is_finite());
        assert_eq!(
            allocs, 0,
            "tendonModel {model}, rtol {rtol}: {allocs} heap allocations in 1000 steps"
        );
    }
}

/// Model Exchange: what an importer's integrator calls per right-hand side (set the
/// time, the states and the inputs, read the derivatives and outputs, one directional
/// derivative) allocates nothing either. Explicit Euler at 0.1 ms over 0.1 s.
fn run_me(tendon_model: i64, activation_dynamics: i64) -> (u64, f64) {
    let mut m = Direct::<Muscle>::new_model_exchange();
    let l0 = m.get_f64(vr::TOTAL_LENGTH);
    m.set_int(vr::TENDON_MODEL, tendon_model).expect("set");
    m.set_int(vr::ACTIVATION_DYNAMICS, activation_dynamics)
        .expect("set");
    m.exit_initialization().expect("initialisation");
    m.enter_continuous_time_mode()
        .expect("continuous-time mode");
    let (h, w) = (1e-4, 2.0 * std::f64::consts::PI);
    let (mut x, mut dx, mut jac) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    m.get_continuous_states(&mut x).expect("states");
    let mut checksum = 0.0;
    let ((), allocs) = alloc_count::allocations(|| {
        for k in 0..1000 {
            let t = k as f64 * h;
            m.set_time(t).expect("time");
            m.set_f64(vr::TOTAL_LENGTH, l0 + 0.006 * (w * t).sin())
                .expect("set");
            m.set_f64(vr::TOTAL_LENGTH_RATE, 0.006 * w * (w * t).cos())
                .expect("set");
            m.set_f64(vr::ACTIVATION, 1.0).expect("set");
            m.set_f64(vr::EXCITATION, 1.0).expect("set");
            m.set_continuous_states(&x).expect("states");
            m.get_derivatives(&mut dx).expect("derivatives");
            m.directional_derivative(
                &[vr::MUSCLE_VELOCITY, vr::TENDON_FORCE],
                &[vr::MUSCLE_LENGTH],
                &[1.0],
                &mut jac,
                false,
            )
            .expect("directional derivative");
            for (xi, d) in x.iter_mut().zip(dx) {
                *xi += h * d;
            }
            checksum += m.get_f64(vr::TENDON_FORCE) + jac[0];
        }
    });
    (allocs, checksum)
}

#[test]
fn model_exchange_calls_allocate_nothing() {
    for (model, act) in [(1, 1), (1, 2), (2, 2)] {
        let (allocs, checksum) = run_me(model, act);
        assert!(checksum.is_finite());
        assert_eq!(
            allocs, 0,
            "tendonModel {model}, activationDynamics {act}: {allocs} heap allocations in 1000 ME evaluations"
        );
    }
}
