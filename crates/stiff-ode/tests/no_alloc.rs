//! `integrate` must not touch the heap: run it under a counting global
//! allocator. (Own test binary so no other test allocates concurrently.)

use stiff_ode::*;

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

struct Relax2;
impl OdeSystem<2> for Relax2 {
    fn rhs(&mut self, t: f64, y: &[f64; 2]) -> [f64; 2] {
        [
            -800.0 * (y[0] - 0.1 - 0.01 * (30.0 * t).sin()) + y[1],
            -2.0 * y[1] + y[0] * y[0],
        ]
    }
}

#[test]
fn integrate_does_not_allocate() {
    let opts = Options::<2>::new(1e-8, 1e-10);
    let mut st = SolverState::default();
    let mut y = [0.12, 0.0];
    let ((), allocs) = alloc_count::allocations(|| {
        for k in 0..100 {
            let (t0, t1) = (k as f64 * 1e-3, (k + 1) as f64 * 1e-3);
            integrate(&mut Relax2, &mut st, &opts, t0, t1, &mut y).unwrap();
        }
    });
    assert_eq!(allocs, 0, "heap allocations during integrate");
}
