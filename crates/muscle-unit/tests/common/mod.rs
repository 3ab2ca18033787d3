// Shared by the muscle-unit tests (`mod common;`) and the lane_timing example (by path).

use muscle_unit::Unit;

/// `n` initialised default-parameter elastic units at full activation, each 0.1 mm longer
/// than the one before from 0.14145 m, the rate given.
pub fn units(n: usize) -> Vec<Unit> {
    (0..n)
        .map(|i| {
            let mut u = Unit {
                l: 0.14145 + 1e-4 * i as f64,
                a_input: 1.0,
                rate_given: true,
                ..Default::default()
            };
            u.refresh();
            u.initialize().unwrap();
            u
        })
        .collect()
}
