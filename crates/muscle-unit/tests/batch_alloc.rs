//! A batched set step allocates nothing once its buffers have grown: a counting global
//! allocator around 500 steps of 37 units (lane attempts, each unit's step, the outputs)
//! after one warm-up step. Only allocations of the measuring thread count.

use lanes::Isa;
use muscle_unit::batch::Batch;
use muscle_unit::Unit;

mod common;

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

fn step_all(units: &mut [Unit], batch: &mut Batch, t: f64, h: f64) -> usize {
    for (i, u) in units.iter_mut().enumerate() {
        u.l = 0.14145 + 0.004 * (7.0 * t + i as f64).sin();
        u.l_dot = 0.028 * (7.0 * t + i as f64).cos();
        u.length_set();
        u.a_input = if (t * 20.0) as i64 % 2 == 0 { 1.0 } else { 0.2 };
    }
    batch.attempt(units, t, h, 1e-6);
    for (i, u) in units.iter_mut().enumerate() {
        let pre = batch.prestep(i);
        u.step_with(pre, t, h, 1e-6).expect("step");
        u.update_outputs_after(pre);
    }
    batch.laned
}

#[test]
fn batched_steps_allocate_nothing() {
    for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
        let mut units = common::units(37);
        let mut batch = Batch::new(Some(isa));
        let h = 1e-3;
        step_all(&mut units, &mut batch, 0.0, h);
        let (laned, allocs) = alloc_count::allocations(|| {
            (1..=500)
                .map(|k| step_all(&mut units, &mut batch, k as f64 * h, h))
                .sum::<usize>()
        });
        assert_eq!(allocs, 0, "{isa:?}");
        // the chunks took most steps (not only the scalar path; 60 % with the
        // tolerance in force, the rest after the activation's jumps)
        assert!(laned * 2 > 500 * units.len(), "{isa:?}: {laned}");
    }
}
