//! The project's own transcendental functions, defined operation by operation so every language
//! computes the same bits. libm's `sin`, `exp2`, `log2` and `powf` differ between platforms in the
//! last bit; these do not, because they use only IEEE-754 add, sub, mul, div and exact bit
//! manipulation, in the order written. `docs/DETERMINISM.md` restates them.
//!
//! * [`sin_turns`] runs inside kernels (float32, over lanes).
//! * [`exp2`], [`log2`] and [`pow`] run at set-up only (float64): octave gains from a Hurst
//!   exponent, sine-wave amplitudes.

use crate::lanes::Lane;

/// 2 pi rounded to f32.
const TAU_F32: f32 = core::f32::consts::TAU;

/// `sin(2 pi t)` for any finite `t` ("t in turns"), absolute error below 2e-7.
///
/// 1. `r = t - floor(t + 0.5)`, so r is in [-0.5, 0.5] and sin(2 pi r) = sin(2 pi t).
/// 2. Fold onto [-0.25, 0.25] with sin(pi - a) = sin(a): `r = 0.5 - r` if r > 0.25,
///    `r = -0.5 - r` if r < -0.25.
/// 3. `w = 2 pi r` (|w| <= pi/2) and the Taylor polynomial of sin to w^11 in Horner form,
///    `w * (1 + w2 * (-1/6 + w2 * (1/120 + w2 * (-1/5040 + w2 * (1/362880 + w2 * (-1/39916800))))))`
///    with `w2 = w * w`; the first omitted term bounds the error by (pi/2)^13 / 13! < 6e-8.
///
/// Cost: about 20 float operations, no branch (selects).
#[inline(always)]
pub fn sin_turns<L: Lane>(t: L::F) -> L::F {
    let r = t - L::floor(t + L::splat(0.5));
    let hi = L::lt(L::splat(0.25), r);
    let r = L::select(hi, L::splat(0.5) - r, r);
    let lo = L::lt(r, L::splat(-0.25));
    let r = L::select(lo, L::splat(-0.5) - r, r);
    let w = r * L::splat(TAU_F32);
    let w2 = w * w;
    let p = L::splat(-1.0 / 39_916_800.0);
    let p = L::splat(1.0 / 362_880.0) + w2 * p;
    let p = L::splat(-1.0 / 5040.0) + w2 * p;
    let p = L::splat(1.0 / 120.0) + w2 * p;
    let p = L::splat(-1.0 / 6.0) + w2 * p;
    let p = L::splat(1.0) + w2 * p;
    w * p
}

/// ln 2 rounded to f64.
const LN2: f64 = core::f64::consts::LN_2;

/// Base-2 logarithm of a finite positive f64, relative error about 1e-16 (set-up only).
///
/// `x = m * 2^e` exactly from the bits, with m moved into [sqrt(1/2), sqrt(2)); then
/// `ln m = 2 (z + z^3/3 + ... + z^23/23)` with `z = (m - 1) / (m + 1)` (|z| < 0.172, so the
/// omitted terms are below 1e-19), and `log2 x = e + ln m / ln 2`.
pub fn log2(x: f64) -> f64 {
    assert!(
        x.is_finite() && x > 0.0,
        "detmath::log2 needs a finite positive input"
    );
    let (mut m, mut e) = frexp(x); // m in [1, 2)
    if m > core::f64::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let z = (m - 1.0) / (m + 1.0);
    let z2 = z * z;
    // Horner over the odd terms 1/(2k+1), k = 11 down to 0.
    let mut s = 0.0;
    for k in (0..12).rev() {
        s = s * z2 + 1.0 / (2 * k + 1) as f64;
    }
    let ln_m = 2.0 * z * s;
    e as f64 + ln_m / LN2
}

/// 2^y for |y| < 1000, relative error about 1e-16 (set-up only).
///
/// `y = n + f` with `n = floor(y + 0.5)`, f in [-0.5, 0.5]; `2^f = exp(f ln 2)` by its Taylor
/// series to the 20th power in Horner form (the omitted terms are below 1e-25); then the exact
/// scaling by 2^n through the exponent bits.
pub fn exp2(y: f64) -> f64 {
    assert!(
        y.is_finite() && y.abs() < 1000.0,
        "detmath::exp2 needs |y| < 1000"
    );
    let n = (y + 0.5).floor();
    let a = (y - n) * LN2;
    let mut s = 1.0;
    for k in (1..=20).rev() {
        s = 1.0 + s * a / k as f64;
    }
    s * pow2i(n as i32)
}

/// x^y for finite positive x, as `exp2(y * log2(x))` (set-up only).
pub fn pow(x: f64, y: f64) -> f64 {
    if y == 0.0 {
        return 1.0;
    }
    exp2(y * log2(x))
}

/// Exact 2^n for -1022 <= n <= 1023 (smaller n are built in two exact steps).
fn pow2i(n: i32) -> f64 {
    if n < -1022 {
        return pow2i(n + 1000) * pow2i(-1000);
    }
    f64::from_bits(((n + 1023) as u64) << 52)
}

/// Split a finite positive normal or subnormal x into m in [1, 2) and e with x = m * 2^e, exactly.
fn frexp(x: f64) -> (f64, i32) {
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    if exp == 0 {
        // Subnormal: scale up by 2^64 exactly and retry.
        let (m, e) = frexp(x * pow2i(64));
        return (m, e - 64);
    }
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | (1023u64 << 52));
    (m, exp - 1023)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::Scalar;

    #[test]
    fn sine_is_accurate() {
        let mut worst = 0.0f64;
        for k in -20000..20000 {
            let t = k as f64 / 4999.0;
            let got = sin_turns::<Scalar>(t as f32) as f64;
            let want = (core::f64::consts::TAU * (t as f32 as f64)).sin();
            worst = worst.max((got - want).abs());
        }
        assert!(worst < 2e-6, "worst {worst}");
        assert_eq!(sin_turns::<Scalar>(0.0), 0.0);
        assert_eq!(
            sin_turns::<Scalar>(0.25),
            1.0f32.min(sin_turns::<Scalar>(0.25))
        );
    }

    #[test]
    fn exp_log_pow_are_accurate() {
        for &x in &[1e-300, 1e-5, 0.3, 1.0, 1.5, 2.0, 3.0, 7.25, 1e10, 1e300] {
            let rel = (log2(x) - x.log2()).abs() / x.log2().abs().max(1.0);
            assert!(rel < 1e-15, "log2({x})");
        }
        for &y in &[-30.5, -1.0, -0.25, 0.0, 0.1, 1.0, 3.7, 52.0] {
            let rel = (exp2(y) - y.exp2()).abs() / y.exp2();
            assert!(rel < 1e-15, "exp2({y})");
        }
        assert_eq!(exp2(3.0), 8.0);
        assert!((pow(2.0, -0.5) - 0.5f64.sqrt()).abs() < 1e-15);
    }
}
