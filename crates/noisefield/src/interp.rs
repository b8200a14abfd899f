//! Interpolation curves between lattice points, each with its derivative.
//!
//! Every curve maps t in [0, 1) to s(t) in [0, 1] with s(0) = 0 and s(1) = 1, and the lattice
//! kinds blend corner values as `a + s(t) * (b - a)` (the lecture's `lerp(pct, a, b)`).
//! The operations are written in the exact order the kernels round them.

use crate::detmath;
use crate::lanes::Lane;
use crate::recipe::Interp;

/// `s(t)` and `ds/dt` for the chosen curve.
///
/// * `Lerp`: s = t, ds = 1. C0.
/// * `Smerp`: the lecture's S-curve. With x = 2t - 1 (so x runs over [-1, 1]), the antiderivative
///   of 1 - x^2 is x - x^3/3, which runs from -2/3 to 2/3; shifting and scaling it onto [0, 1]
///   gives s = 0.5 + 0.75 x - 0.25 x^3 = 3t^2 - 2t^3. Evaluated as
///   `0.5 + x * (0.75 - 0.25 * (x * x))`; ds/dt = 1.5 * (1 - x * x). C1: ds = 0 at t = 0 and 1.
/// * `Quintic`: s = t^3 (t (6t - 15) + 10), ds = 30 t^2 (t (t - 2) + 1). C2.
/// * `Cosine`: s = (1 - cos(pi t)) / 2, evaluated as sin^2(pi t / 2), ds = (pi / 2) sin(pi t),
///   with [`detmath`]'s sine. C1.
#[inline(always)]
pub fn curve<L: Lane>(interp: Interp, t: L::F) -> (L::F, L::F) {
    match interp {
        Interp::Lerp => (t, L::splat(1.0)),
        Interp::Smerp => {
            let x = t * L::splat(2.0) - L::splat(1.0);
            let xx = x * x;
            let s = L::splat(0.5) + x * (L::splat(0.75) - L::splat(0.25) * xx);
            let ds = L::splat(1.5) * (L::splat(1.0) - xx);
            (s, ds)
        }
        Interp::Quintic => {
            let t2 = t * t;
            let s = t2 * t * (t * (t * L::splat(6.0) - L::splat(15.0)) + L::splat(10.0));
            let ds = L::splat(30.0) * t2 * (t * (t - L::splat(2.0)) + L::splat(1.0));
            (s, ds)
        }
        Interp::Cosine => {
            // (1 - cos(pi t)) / 2 = sin^2(pi t / 2): exactly 0 at t = 0, so lattice values stay
            // exact. sin(pi t / 2) = sin(2 pi (t / 4)); ds = (pi / 2) sin(pi t).
            let sn = detmath::sin_turns::<L>(t * L::splat(0.25));
            let s = sn * sn;
            let ds =
                L::splat(core::f32::consts::FRAC_PI_2) * detmath::sin_turns::<L>(t * L::splat(0.5));
            (s, ds)
        }
    }
}

/// The lecture's `lerp(pct, a, b) = a + pct * (b - a)`.
#[inline(always)]
pub fn lerp<L: Lane>(pct: L::F, a: L::F, b: L::F) -> L::F {
    a + pct * (b - a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::Scalar;

    #[test]
    fn endpoints_and_slopes() {
        for i in [Interp::Lerp, Interp::Smerp, Interp::Quintic, Interp::Cosine] {
            let (s0, _) = curve::<Scalar>(i, 0.0);
            let (s1, _) = curve::<Scalar>(i, 1.0);
            let (sh, _) = curve::<Scalar>(i, 0.5);
            assert_eq!(s0, 0.0, "{i:?}");
            assert!((s1 - 1.0).abs() < 1e-6, "{i:?} {s1}");
            assert!((sh - 0.5).abs() < 1e-6, "{i:?} {sh}");
        }
        // Smooth curves are flat at the lattice points (the lecture's "horizontal at both ends").
        for i in [Interp::Smerp, Interp::Quintic, Interp::Cosine] {
            assert!(curve::<Scalar>(i, 0.0).1.abs() < 1e-6, "{i:?}");
            assert!(curve::<Scalar>(i, 1.0).1.abs() < 1e-5, "{i:?}");
        }
    }

    #[test]
    fn smerp_is_three_t2_minus_two_t3() {
        for k in 0..=100 {
            let t = k as f32 / 100.0;
            let (s, ds) = curve::<Scalar>(Interp::Smerp, t);
            let want = 3.0 * t * t - 2.0 * t * t * t;
            assert!((s - want).abs() < 1e-6, "{t}: {s} vs {want}");
            assert!((ds - (6.0 * t - 6.0 * t * t)).abs() < 1e-5);
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for i in [Interp::Lerp, Interp::Smerp, Interp::Quintic, Interp::Cosine] {
            for k in 1..100 {
                let t = k as f64 / 100.0;
                let h = 1e-3;
                let a = curve::<Scalar>(i, (t - h) as f32).0 as f64;
                let b = curve::<Scalar>(i, (t + h) as f32).0 as f64;
                let ds = curve::<Scalar>(i, t as f32).1 as f64;
                assert!(((b - a) / (2.0 * h) - ds).abs() < 2e-3, "{i:?} at {t}");
            }
        }
    }
}
