//! Time of one communication step per muscle: the lane attempt on each instruction set
//! against the scalar step (no FMI), 96 default-parameter elastic units at 1 kHz.
//! `cargo run --release -p muscle-unit --example lane_timing`

use std::time::Instant;

use lanes::Isa;
use muscle_unit::batch::Batch;
use muscle_unit::Unit;

#[path = "../tests/common/mod.rs"]
mod common;
use common::units;

fn main() {
    let n = 96;
    let steps = 2000;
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
    // an argument (off, scalar, avx2, avx512) times that path alone (for a profiler)
    if let Some(only) = std::env::args().nth(1) {
        isas.retain(|i| i.map_or("off", |i| i.name()) == only);
    }
    for isa in isas {
        let mut us = units(n);
        let mut b = Batch::new(isa);
        let mut lane_ns = 0.0;
        let t0 = Instant::now();
        for k in 0..steps {
            let t = k as f64 * h;
            drive(&mut us, t);
            let a0 = Instant::now();
            b.attempt(&us, t, h, 1e-6);
            lane_ns += a0.elapsed().as_secs_f64();
            for (i, u) in us.iter_mut().enumerate() {
                u.step_with(b.prestep(i), t, h, 1e-6).unwrap();
            }
        }
        let total = t0.elapsed().as_secs_f64();
        let per = 1e9 / (n * steps) as f64;
        println!(
            "{:>7}: {:6.1} ns per muscle-step ({:6.1} in the lane attempts)",
            isa.map_or("off", |i| i.name()),
            total * per,
            lane_ns * per
        );
    }
}
