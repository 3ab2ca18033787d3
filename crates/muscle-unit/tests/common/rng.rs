// A small deterministic generator, shared by path: crates/muscle-unit/tests/batch.rs and
// bench/src/set.rs (`#[path]`), so the random tables and units come from one stream.

/// A small deterministic generator (xorshift64*), values in [0, 1).
pub struct Rng(pub u64);

// Each includer uses some of the methods.
#[allow(dead_code)]
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    /// A uniformly chosen element of a non-empty slice.
    pub fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[((self.next() * v.len() as f64) as usize).min(v.len() - 1)]
    }
}
