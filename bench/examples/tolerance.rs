//! Error against relativeTolerance 1e-10 and work per step of each muscle of a bench
//! table (the set bench's hard scenario: activation jumping 0 <-> 1 every 50 ms, the
//! stretch of `hillbench sets`), the units stepped directly (no FMI), at 1 ms and
//! 10 ms. Prints the worst muscles with their tendon shape factor JT.
//! Run: cargo run --release -p bench --example tolerance -- target/bench/sets/hard1000.toml [T_END]
use std::f64::consts::PI;

use fmu_export::UnitBinding;
use muscle_set::MuscleSpec;
use muscle_unit::{Tendon, Unit};

fn drive(u0: &Unit, i: usize, t: f64) -> (f64, f64, f64) {
    let p = &u0.params;
    let (l0, amp) = (p.lm_opt + p.lts, 0.05 * p.lm_opt);
    let phase = 2.0 * PI * (0.618034 * i as f64).fract();
    let x = 2.0 * PI * t + phase;
    let k = (t / 0.05 + phase / (2.0 * PI)).floor() as i64;
    let a = if std::env::var_os("STEADY").is_some() || k % 2 == 0 {
        1.0
    } else {
        0.0
    };
    (l0 + amp * x.sin(), amp * 2.0 * PI * x.cos(), a)
}

/// FT/F0 after every step, and the RHS evaluations.
fn run(m: &MuscleSpec, i: usize, h: f64, t_end: f64, rtol: f64) -> (Vec<f64>, u64) {
    let p = &m.params;
    let mut u = Unit::default();
    u.apply_starts();
    u.params = *p;
    u.tendon = Tendon::Elastic;
    u.rate_given = true;
    let (l, ld, a) = drive(&u, i, 0.0);
    (u.l, u.l_dot, u.a_input) = (l, ld, a);
    u.refresh();
    u.initialize().expect("initialize");
    let steps = (t_end / h).round() as usize;
    let (mut ft, mut rhs) = (Vec::with_capacity(steps), 0);
    for k in 0..steps {
        let t = k as f64 * h;
        let (l, ld, a) = drive(&u, i, t);
        (u.l, u.l_dot, u.a_input) = (l, ld, a);
        u.length_set();
        u.step(t, h, rtol).expect("step");
        u.update_outputs();
        rhs += u.integration.last.rhs_evals;
        ft.push(u.out.ft / p.f0);
        if std::env::var("TRACE")
            .ok()
            .and_then(|x| x.parse::<usize>().ok())
            == Some(i)
        {
            let o = &u.out;
            eprintln!("{rtol:e} k {k} a {a} ft {:.9e} lm {:.6e} lt-lts {:.3e} lmdot {:.4e} fpe {:.3e} fd {:.3e} steps {} rej {} h_next {:.3e}",
                o.ft / p.f0, u.lm, o.lt - p.lts, o.lm_dot, o.fpe/p.f0, o.fd/p.f0, u.integration.last.steps, u.integration.last.rejected, u.integration.solver.h_next);
        }
    }
    (ft, rhs)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let set = muscle_set::read_file(&args[1]).unwrap_or_else(|e| panic!("{e}"));
    let t_end: f64 = args.get(2).map_or(0.2, |s| s.parse().expect("T_END"));
    for h in [1e-3, 1e-2] {
        let mut rows = Vec::new();
        let mut rhs_total = 0;
        for (i, m) in set.muscles.iter().enumerate() {
            let (r, _) = run(m, i, h, t_end, 1e-10);
            let (x, rhs) = run(m, i, h, t_end, 1e-6);
            rhs_total += rhs;
            let (k, e) = r
                .iter()
                .zip(&x)
                .map(|(a, b)| (a - b).abs())
                .enumerate()
                .fold((0, 0.0), |m, (k, e)| if e > m.1 { (k, e) } else { m });
            rows.push((e, i, k, m.params.jt, m.params.law as u8));
        }
        rows.sort_by(|a, b| b.0.total_cmp(&a.0));
        let steps = set.muscles.len() as f64 * (t_end / h).round();
        println!(
            "h = {} ms: RHS per muscle-step {:.2}",
            h * 1e3,
            rhs_total as f64 / steps
        );
        for (e, i, k, jt, law) in rows.iter().take(8) {
            println!("  max dFT/F0 {e:.3e}  muscle {i}  at step {k}  JT {jt:.2}  law {law}");
        }
        let over = rows.iter().filter(|r| r.0 > 2e-6).count();
        println!("  {over} of {} muscles above 2e-6", rows.len());
    }
}
