//! RHS evaluations, Jacobians and rejections per communication step of the HillMuscle
//! model (through the Model trait, no FMI), for the sinusoidal stretch
//! L = L0 + 0.05 LMopt sin(2 pi t) with the rate input, a = 1, 1 s.
//! Run: cargo run --release -p bench --example solver_work
use fmu_export::Direct;
use HillMuscle::{vr, HillMuscle as Muscle};

fn main() {
    println!(
        "{:>8} {:>8} {:>10} {:>10} {:>10} {:>10}",
        "h [ms]", "rtol", "RHS/step", "Jac/step", "rej/step", "steps/step"
    );
    for &h in &[1e-4f64, 1e-3, 1e-2, 5e-2] {
        for &rtol in &[1e-4, 1e-6, 1e-8, 1e-10] {
            let mut m = Direct::<Muscle>::new();
            let l0 = m.get_f64(vr::TOTAL_LENGTH);
            m.set_f64(vr::RELATIVE_TOLERANCE, rtol).expect("set");
            m.set_f64(vr::ACTIVATION, 1.0).expect("set");
            m.exit_initialization().expect("init");
            let n = (1.0 / h).round() as usize;
            let (mut rhs, mut jac, mut rej, mut steps) = (0u64, 0u64, 0u64, 0u64);
            for k in 0..n {
                let t = k as f64 * h;
                let w = 2.0 * std::f64::consts::PI;
                m.set_f64(vr::TOTAL_LENGTH, l0 + 0.05 * 0.123 * (w * t).sin())
                    .expect("set");
                m.set_f64(vr::TOTAL_LENGTH_RATE, 0.05 * 0.123 * w * (w * t).cos())
                    .expect("set");
                m.do_step(t, h).expect("step");
                let s = m.model().last_stats();
                rhs += s.rhs_evals;
                jac += s.jac_evals;
                rej += s.rejected;
                steps += s.steps;
            }
            let n = n as f64;
            println!(
                "{:>8} {:>8.0e} {:>10.2} {:>10.2} {:>10.3} {:>10.2}",
                h * 1e3,
                rtol,
                rhs as f64 / n,
                jac as f64 / n,
                rej as f64 / n,
                steps as f64 / n
            );
        }
    }
}
