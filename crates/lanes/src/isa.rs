//! Runtime choice of the instruction set a chunk kernel runs on.

use std::sync::atomic::{AtomicU8, Ordering};

/// The instruction sets a chunk kernel is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Isa {
    /// The x86-64 baseline (SSE2) or any other architecture.
    Scalar,
    /// AVX2 with FMA enabled (Rust contracts no `a * b + c`, so results are unchanged).
    Avx2,
    /// AVX-512F.
    Avx512,
}

const UNSET: u8 = 0;
static CHOSEN: AtomicU8 = AtomicU8::new(UNSET);

impl Isa {
    pub const ALL: [Isa; 3] = [Isa::Scalar, Isa::Avx2, Isa::Avx512];

    pub fn name(self) -> &'static str {
        match self {
            Isa::Scalar => "scalar",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }

    /// Whether this CPU can run `self`.
    pub fn available(self) -> bool {
        match self {
            Isa::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma"),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The best available, or the one named by `HILLMUSCLE_ISA` (scalar, avx2, avx512;
    /// for benchmarks and tests), chosen once per process.
    pub fn current() -> Isa {
        match CHOSEN.load(Ordering::Relaxed) {
            1 => Isa::Scalar,
            2 => Isa::Avx2,
            3 => Isa::Avx512,
            _ => {
                let isa = std::env::var("HILLMUSCLE_ISA")
                    .ok()
                    .and_then(|v| Isa::ALL.into_iter().find(|i| i.name() == v))
                    .filter(|i| i.available())
                    .unwrap_or_else(Isa::best);
                isa.force();
                isa
            }
        }
    }

    /// The best this CPU runs.
    pub fn best() -> Isa {
        [Isa::Avx512, Isa::Avx2]
            .into_iter()
            .find(|i| i.available())
            .unwrap_or(Isa::Scalar)
    }

    /// Uses `self` from now on in this process (tests); an unavailable one is ignored.
    pub fn force(self) {
        if self.available() {
            let v = match self {
                Isa::Scalar => 1,
                Isa::Avx2 => 2,
                Isa::Avx512 => 3,
            };
            CHOSEN.store(v, Ordering::Relaxed);
        }
    }
}

/// Runs `f` compiled for the current [`Isa`]: `f` must be `#[inline(always)]` code
/// over [`crate::Lanes`], which each wrapper below then compiles for its features.
#[inline]
pub fn dispatch<T>(f: impl FnOnce() -> T) -> T {
    match Isa::current() {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: Isa::current returns Avx512 only when the CPU has AVX-512F.
        Isa::Avx512 => unsafe { with_avx512(f) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: Isa::current returns Avx2 only when the CPU has AVX2 and FMA.
        Isa::Avx2 => unsafe { with_avx2(f) },
        _ => f(),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn with_avx512<T>(f: impl FnOnce() -> T) -> T {
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn with_avx2<T>(f: impl FnOnce() -> T) -> T {
    f()
}
