//! The instruction set a chunk kernel runs on, chosen at run time.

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

    /// The best this CPU runs.
    pub fn best() -> Isa {
        [Isa::Avx512, Isa::Avx2]
            .into_iter()
            .find(|i| i.available())
            .unwrap_or(Isa::Scalar)
    }

    /// The chunk path to use: `HILLMUSCLE_ISA` = `scalar`, `avx2`, `avx512` (if this CPU
    /// runs it, else the best), `off` (no chunks: every muscle on its own, the path
    /// before batching; `None`); unset: the best. Read when called (a set reads it when
    /// instantiated), so benchmarks and tests compare the paths in one process.
    pub fn from_env() -> Option<Isa> {
        match std::env::var("HILLMUSCLE_ISA").ok().as_deref() {
            Some("off") => None,
            Some(v) => Some(
                Isa::ALL
                    .into_iter()
                    .find(|i| i.name() == v && i.available())
                    .unwrap_or_else(Isa::best),
            ),
            None => Some(Isa::best()),
        }
    }

    /// Runs `task` compiled for `self` (the baseline if this CPU cannot run `self`).
    #[inline]
    pub fn run<T: LaneTask>(self, task: T) -> T::Output {
        match self {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU has AVX-512F (checked by `available`).
            Isa::Avx512 if self.available() => unsafe { with_avx512(task) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU has AVX2 and FMA (checked by `available`).
            Isa::Avx2 if self.available() => unsafe { with_avx2(task) },
            _ => task.run(),
        }
    }
}

/// Work over [`crate::Lanes`] that [`Isa::run`] compiles once per instruction set: its
/// `run` must be `#[inline(always)]`, and so must everything it calls, so that each
/// wrapper below compiles the whole of it for its features (a closure would be compiled
/// once, for the baseline, and called from the wrapper).
pub trait LaneTask {
    type Output;
    fn run(self) -> Self::Output;
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn with_avx512<T: LaneTask>(task: T) -> T::Output {
    task.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn with_avx2<T: LaneTask>(task: T) -> T::Output {
    task.run()
}
