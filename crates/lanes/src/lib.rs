//! One number type for a scalar and for [`LANES`] muscles at a time (docs/batched.md).
//!
//! The muscle laws are written once over [`Real`]; `f64` runs one muscle, [`Lanes`] a
//! chunk of muscles in structure-of-arrays form. A branch of a law becomes a
//! [`Real::select`] of both sides, which for `f64` is the branch itself, so a lane
//! computes exactly the operations the scalar code computes and the results agree bit
//! for bit. Three rules keep it so on every instruction set:
//!
//! - only IEEE-754 operations that are correctly rounded everywhere (`+ - * /`, `sqrt`,
//!   comparisons); no libm call, whose results differ between platforms and between
//!   its scalar and vector versions: [`exp`] is this crate's, the same code for both;
//! - no fused multiply-add: Rust never contracts `a * b + c`, so enabling FMA for a
//!   dispatch path changes no result (the AVX2 path is compiled with `fma` enabled
//!   and still computes every product and sum rounded on its own);
//! - [`Lanes`] is a plain array whose element-wise loops the compiler vectorises
//!   inside a function compiled for the instruction set ([`Isa`]).

use std::ops::{Add, Div, Mul, Neg, Sub};

mod exp;
mod isa;
pub use exp::exp;
pub use isa::{Isa, LaneTask};

/// Muscles per chunk: 8 f64 lanes (one AVX-512 register, two AVX2 registers).
pub const LANES: usize = 8;

/// A number type the laws are written over: `f64` or [`Lanes`].
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + std::fmt::Debug
{
    /// The comparison result: `bool` for `f64`, one per lane for [`Lanes`].
    type Mask: Mask;
    /// One number (`f64`): a branch on a comparison is as cheap as a select. Not for
    /// [`Lanes`]: a branch there needs the mask's reduction and gained nothing at run
    /// time, while one in [`exp`] alone took a release build of muscle-unit from
    /// 2 min 44 s to 4 min 30 s (docs/batched.md).
    const SCALAR: bool = false;
    fn splat(x: f64) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    /// `if m { a } else { b }`, lane by lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn not(m: Self::Mask) -> Self::Mask;
    /// Correctly rounded square root.
    fn sqrt(self) -> Self;
    fn is_finite(self) -> Self::Mask;
    /// The IEEE bit patterns (for [`exp`]'s scaling by 2^k).
    fn map_bits(self, f: impl Fn(u64) -> u64) -> Self;

    #[inline(always)]
    fn gt(self, o: Self) -> Self::Mask {
        o.lt(self)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Self::Mask {
        o.le(self)
    }
    /// `if self < o { o } else { self }` (not NaN-aware: used where no NaN arrives).
    #[inline(always)]
    fn max_of(self, o: Self) -> Self {
        Self::select(self.lt(o), o, self)
    }
    #[inline(always)]
    fn min_of(self, o: Self) -> Self {
        Self::select(o.lt(self), o, self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Self::select(self.lt(Self::splat(0.0)), -self, self)
    }
}

impl Real for f64 {
    const SCALAR: bool = true;
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn eq(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a && b
    }
    #[inline(always)]
    fn not(m: bool) -> bool {
        !m
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn map_bits(self, f: impl Fn(u64) -> u64) -> Self {
        f64::from_bits(f(self.to_bits()))
    }
}

/// Values that [`pick`] can choose between: a number, or a tuple or struct of them.
pub trait Select<R: Real>: Sized {
    fn select(m: R::Mask, a: Self, b: Self) -> Self;
}

impl<R: Real> Select<R> for R {
    #[inline(always)]
    fn select(m: R::Mask, a: Self, b: Self) -> Self {
        R::select(m, a, b)
    }
}

impl<R: Real> Select<R> for (R, R) {
    #[inline(always)]
    fn select(m: R::Mask, a: Self, b: Self) -> Self {
        (R::select(m, a.0, b.0), R::select(m, a.1, b.1))
    }
}

impl<R: Real> Select<R> for (R, R, R) {
    #[inline(always)]
    fn select(m: R::Mask, a: Self, b: Self) -> Self {
        (
            R::select(m, a.0, b.0),
            R::select(m, a.1, b.1),
            R::select(m, a.2, b.2),
        )
    }
}

/// A comparison result: `bool`, or one per lane.
pub trait Mask: Copy {
    fn all(self) -> bool;
    fn any(self) -> bool;
}

impl Mask for bool {
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
}

impl Mask for LaneMask {
    #[inline(always)]
    fn all(self) -> bool {
        self.iter().fold(!0, |m, &x| m & x) != 0
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.iter().fold(0, |m, &x| m | x) != 0
    }
}

/// A law's branch, `pick!(m, a, b)` = `if m { a } else { b }` lane by lane: for `f64`
/// exactly the branch; for [`Lanes`] only the side the lanes take when they agree, else
/// both and a select (the side not taken may be anything, even NaN or inf: it is not
/// used). A macro, not a function of two closures: the sides are then part of the
/// function they are written in and compiled with it for its instruction set
/// ([`Isa::run`]), where a closure would be compiled once for the baseline.
#[macro_export]
macro_rules! pick {
    ($m:expr, $a:expr, $b:expr $(,)?) => {{
        let m = $m;
        if $crate::Mask::all(m) {
            $a
        } else if !$crate::Mask::any(m) {
            $b
        } else {
            $crate::Select::select(m, $a, $b)
        }
    }};
}

/// `x.clamp(lo, hi)` (NaN stays NaN).
#[inline(always)]
pub fn clamp<R: Real>(x: R, lo: f64, hi: f64) -> R {
    let x = R::select(x.lt(R::splat(lo)), R::splat(lo), x);
    R::select(x.gt(R::splat(hi)), R::splat(hi), x)
}

/// [`LANES`] values, one muscle each.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Lanes(pub [f64; LANES]);

/// One comparison result per lane, all bits set for true (as the vector compare
/// instructions give it, so that selects are bitwise blends).
pub type LaneMask = [u64; LANES];

impl Lanes {
    /// Lane `i`.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> f64 {
        self.0[i]
    }
    /// The lanes from a function of the lane index.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Lanes(std::array::from_fn(f))
    }
    // Every element-wise operation is a plain loop over the array, never
    // `std::array::from_fn` or `<[T; N]>::map`: those are library functions the
    // optimiser may leave as calls (compiled for the baseline, with every vector register
    // spilled around the call) inside an [`Isa`] kernel.
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = self.0;
        for (x, y) in r.iter_mut().zip(o.0) {
            *x = f(*x, y);
        }
        Lanes(r)
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut r = self.0;
        for x in r.iter_mut() {
            *x = f(*x);
        }
        Lanes(r)
    }
    #[inline(always)]
    fn cmp(self, o: Self, f: impl Fn(f64, f64) -> bool) -> LaneMask {
        let mut m = [0u64; LANES];
        for ((m, x), y) in m.iter_mut().zip(self.0).zip(o.0) {
            *m = if f(x, y) { !0 } else { 0 };
        }
        m
    }
}

/// `f` of two masks, lane by lane (a loop, as [`Lanes::zip`]).
#[inline(always)]
fn mask_zip(a: LaneMask, b: LaneMask, f: impl Fn(u64, u64) -> u64) -> LaneMask {
    let mut r = a;
    for (x, y) in r.iter_mut().zip(b) {
        *x = f(*x, y);
    }
    r
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: Lanes) -> Lanes {
                self.zip(o, |a, b| a $op b)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        self.map(|x| -x)
    }
}

impl Real for Lanes {
    type Mask = LaneMask;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Lanes([x; LANES])
    }
    #[inline(always)]
    fn lt(self, o: Self) -> LaneMask {
        self.cmp(o, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> LaneMask {
        self.cmp(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> LaneMask {
        self.cmp(o, |a, b| a == b)
    }
    #[inline(always)]
    fn select(m: LaneMask, a: Self, b: Self) -> Self {
        let mut r = a.0;
        for ((x, y), m) in r.iter_mut().zip(b.0).zip(m) {
            *x = f64::from_bits((x.to_bits() & m) | (y.to_bits() & !m));
        }
        Lanes(r)
    }
    #[inline(always)]
    fn and(a: LaneMask, b: LaneMask) -> LaneMask {
        mask_zip(a, b, |x, y| x & y)
    }
    #[inline(always)]
    fn not(m: LaneMask) -> LaneMask {
        mask_zip(m, m, |x, _| !x)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn is_finite(self) -> LaneMask {
        self.cmp(Lanes::splat(f64::INFINITY), |a, inf| a.abs() < inf)
    }
    #[inline(always)]
    fn map_bits(self, f: impl Fn(u64) -> u64) -> Self {
        self.map(|x| f64::from_bits(f(x.to_bits())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_compute_what_the_scalar_computes() {
        let a = Lanes::from_fn(|i| i as f64 - 3.5);
        let b = Lanes::from_fn(|i| 0.25 * i as f64 + 0.1);
        let r = <Lanes as Real>::select(a.lt(b), (a * b + a) / b, (a - b).sqrt());
        for i in 0..LANES {
            let (x, y) = (a.lane(i), b.lane(i));
            let s = <f64 as Real>::select(x.lt(y), (x * y + x) / y, (x - y).sqrt());
            assert_eq!(r.lane(i).to_bits(), s.to_bits(), "lane {i}");
        }
        assert!(Mask::any(a.lt(b)) && !Mask::all(a.lt(b)));
        assert_eq!(a.abs().lane(0), 3.5);
        assert_eq!(a.max_of(b).lane(7), 3.5);
        assert_eq!(a.min_of(b).lane(0), -3.5);
    }
}
