//! exp(x) from IEEE operations only, the same code for `f64` and [`crate::Lanes`], so
//! a scalar and a lane agree bit for bit on every instruction set (libm's `exp` is not
//! vectorisable and its last bit differs between platforms).
//!
//! Method (Cody & Waite 1980; Tang 1989, ACM TOMS 15(2) §2): x = k ln2 + r with
//! k = round(x / ln2) by the 1.5·2^52 shifter (an add, no float-to-int conversion) and
//! ln2 split in fdlibm's ln2_hi + ln2_lo (k ln2_hi exact for |k| < 2^20), |r| ≤ ln2/2;
//! exp(r) = 1 + (r + r² q(r)) with q the Taylor series of (e^r − 1 − r)/r² to r^11
//! (truncation < 4e-18 relative at |r| = ln2/2), by Horner; 2^k from k's bits.
//!
//! Error (tested against libm and against exp by a second route, `tests` below):
//! at most 1 ulp from libm's correctly rounded values over [-700, 700], exactly 1 at
//! 0. Outside the laws' use: x < −708 gives 0 (the exact value is below 3.3e-308,
//! subnormal), x > 709 gives +inf (the exact value overflows at 709.78), NaN gives NaN.

use crate::{clamp, Mask, Real};

const LOG2E: f64 = std::f64::consts::LOG2_E;
/// 1.5 · 2^52: adding it rounds to an integer held in the mantissa's low bits.
const SHIFTER: f64 = 6_755_399_441_055_744.0;
/// fdlibm e_exp.c ln2_hi (0x3fe62e42fee00000) and ln2_lo (0x3dea39ef35793c76).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
const LOW: f64 = -708.0;
const HIGH: f64 = 709.0;

/// 1/n! for n = 13 down to 2.
const INV_FACT: [f64; 12] = [
    1.0 / 6_227_020_800.0,
    1.0 / 479_001_600.0,
    1.0 / 39_916_800.0,
    1.0 / 3_628_800.0,
    1.0 / 362_880.0,
    1.0 / 40_320.0,
    1.0 / 5_040.0,
    1.0 / 720.0,
    1.0 / 120.0,
    1.0 / 24.0,
    1.0 / 6.0,
    0.5,
];

/// e^x (see the module documentation for the error).
#[inline(always)]
pub fn exp<R: Real>(x: R) -> R {
    // a scalar in [LOW, HIGH] (the laws' case): the clamp and the limits' selects
    // would leave it as it is, so they are skipped (the same bits); lanes always take
    // the selects (`Real::SCALAR`: a branch there costs compile time, not run time)
    if R::SCALAR && Mask::all(R::and(R::splat(LOW).le(x), x.le(R::splat(HIGH)))) {
        return exp_within(x);
    }
    let y = exp_within(clamp(x, LOW, HIGH));
    let y = R::select(x.lt(R::splat(LOW)), R::splat(0.0), y);
    R::select(x.gt(R::splat(HIGH)), R::splat(f64::INFINITY), y)
}

/// e^x for x in [LOW, HIGH].
#[inline(always)]
fn exp_within<R: Real>(x: R) -> R {
    let t = x * R::splat(LOG2E) + R::splat(SHIFTER);
    let kf = t - R::splat(SHIFTER);
    let r = (x - kf * R::splat(LN2_HI)) - kf * R::splat(LN2_LO);
    let mut q = R::splat(INV_FACT[0]);
    for c in &INV_FACT[1..] {
        q = q * r + R::splat(*c);
    }
    let p = R::splat(1.0) + (r + (r * r) * q);
    // t's mantissa holds k + 2^51 (two's complement): (k + 1023) << 52 is 2^k, the
    // shifter's own bits shift out
    let scale = t.map_bits(|b| b.wrapping_add(1023) << 52);
    p * scale
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Lanes, LANES};

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Within 1 ulp of libm over the range the laws use and beyond, on a grid and at
    /// the reduction's boundaries (x near (k + 1/2) ln2).
    #[test]
    fn exp_within_one_ulp_of_libm() {
        let mut worst = (0u64, 0.0);
        let mut n = 0;
        let mut check = |x: f64| {
            let d = ulps(exp(x), x.exp());
            if d > worst.0 {
                worst = (d, x);
            }
            n += 1;
        };
        for i in -700_000..=700_000 {
            check(i as f64 * 1e-3 + 1.234_567e-7);
        }
        for k in -1000..1000 {
            let x = (k as f64 + 0.5) * std::f64::consts::LN_2;
            for d in [-1e-15, 0.0, 1e-15] {
                check(x + d);
            }
        }
        for i in 0..100_000 {
            check(1e-9 * (i as f64 - 50_000.0));
        }
        assert!(worst.0 <= 1, "worst {} ulp at x = {}", worst.0, worst.1);
        assert!(n > 1_500_000);
        assert_eq!(exp(0.0), 1.0);
    }

    /// An independent check of the values: e^(a+b) = e^a e^b to 4 ulp, for sums that
    /// are exact (a, b multiples of 1/64).
    #[test]
    fn exp_is_multiplicative() {
        for i in -300..300 {
            let a = i as f64 * (47.0 / 64.0);
            let b = 0.125 + (i % 17) as f64 / 64.0;
            assert!(ulps(exp(a + b), exp(a) * exp(b)) <= 4, "{a} {b}");
        }
    }

    #[test]
    fn exp_limits() {
        assert_eq!(exp(-1000.0), 0.0);
        assert_eq!(exp(-708.5), 0.0);
        assert_eq!(exp(710.0), f64::INFINITY);
        assert!(exp(f64::NAN).is_nan());
        assert!(exp(-708.0) > 0.0 && exp(709.0).is_finite());
    }

    #[test]
    fn lanes_exp_equals_scalar_exp() {
        // chunks within [LOW, HIGH], and chunks with lanes beyond either limit or NaN
        // (the clamped path), lane by lane as the scalar
        for base in [-30.0, -1.0, 0.0, 0.3, 5.0, 700.0, 708.5, -708.9] {
            let mut x = Lanes::from_fn(|i| base + 0.173 * i as f64);
            if base == 0.3 {
                x.0[5] = f64::NAN;
            }
            let y = exp(x);
            for i in 0..LANES {
                let (a, b) = (y.lane(i), exp(x.lane(i)));
                assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()));
            }
        }
    }
}
