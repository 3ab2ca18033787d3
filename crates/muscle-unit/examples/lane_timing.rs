//! Time of one communication step per muscle: the lane attempt on each instruction set
//! against the scalar step (no FMI), 96 default-parameter elastic units at 1 kHz.
//! `cargo run --release -p muscle-unit --example lane_timing`
//!
//! Each line: the mean over the run, then the median over the steps of each step's
//! time (robust to the other processes of a shared machine: a step preempted by
//! them is an outlier, not a shift of the mean). An argument (off, scalar, avx2,
//! avx512) times that path alone (for a profiler).

use std::time::Instant;

use lanes::Isa;
use muscle_unit::batch::Batch;
use muscle_unit::Unit;

#[path = "../tests/common/mod.rs"]
mod common;
use common::units;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let n = 96;
    let steps: usize = std::env::var("LANE_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let h = 1e-3;
    let drive = |us: &mut [Unit], t: f64| {
        for (i, u) in us.iter_mut().enumerate() {
            let w = 6.0 + 0.01 * i as f64;
            u.l = 0.14145 + 0.005 * (w * t).sin();
            u.l_dot = 0.005 * w * (w * t).cos();
            u.length_set();
        }
    };
    let mut isas: Vec<Option<Isa>> = vec![None];
    isas.extend(Isa::ALL.into_iter().filter(|i| i.available()).map(Some));
    if let Some(only) = std::env::args().nth(1) {
        isas.retain(|i| i.map_or("off", |i| i.name()) == only);
    }
    for isa in isas {
        let mut us = units(n);
        let mut b = Batch::new(isa);
        let (mut lane_ns, mut step_ns) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
        let t0 = Instant::now();
        for k in 0..steps {
            let t = k as f64 * h;
            let s0 = Instant::now();
            drive(&mut us, t);
            let a0 = Instant::now();
            b.attempt(&us, t, h, 1e-6);
            lane_ns.push(a0.elapsed().as_secs_f64());
            for (i, u) in us.iter_mut().enumerate() {
                u.step_with(b.prestep(i), t, h, 1e-6).unwrap();
            }
            step_ns.push(s0.elapsed().as_secs_f64());
        }
        let total = t0.elapsed().as_secs_f64();
        let per = 1e9 / (n * steps) as f64;
        let lane_mean: f64 = lane_ns.iter().sum();
        let per_step = 1e9 / n as f64;
        println!(
            "{:>7}: {:6.1} ns per muscle-step ({:6.1} in the lane attempts); median step {:6.1} ({:6.1})",
            isa.map_or("off", |i| i.name()),
            total * per,
            lane_mean * per,
            median(&mut step_ns) * per_step,
            median(&mut lane_ns) * per_step,
        );
    }
}
