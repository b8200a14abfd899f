//! Gradient ("Perlin") noise: a random gradient at each lattice point, and the interpolated
//! dot products of those gradients with the offsets to the point.
//!
//! Corner `c` of the point's cell contributes `g_c . (f - c)`, with `f` the fraction in the
//! cell and `g_c` from the gradient set of [`crate::lattice::gradient_set`]; the 2^D
//! contributions are blended with the chosen curve. The value is 0 at every lattice point.
//!
//! * Native range: signed [-1, 1]. The raw sum is multiplied by the reciprocal of its least
//!   upper bound over the cell ([`SUP`]), so the bound is nearly reached but never passed; the
//!   driver clamps the last rounding.
//! * Domain: any finite point. Period: none (prime hash); `m` (table hash); `period` if set.
//! * Cost: 2 + ... + 2^D hash steps, 2^D dot products, 2^D - 1 blends.
//! * Gradient: analytic (blend of corner gradients plus `ds (v1 - v0)`).

use crate::hash::LatticeHash;
use crate::interp;
use crate::lanes::Lane;
use crate::lattice::{Axis, Gradients, blend, corner_hashes};
use crate::recipe::Interp;

/// Suprema of the unscaled gradient noise, `[dimension - 1][curve]` with curves in the order
/// lerp, smerp, quintic, cosine.
///
/// The supremum over all gradient choices of `sum_c w_c(f) g_c . (f - c)` is
/// `sup_f sum_c w_c(f) max_g g . (f - c)`: each corner can independently pick its best gradient,
/// and some cell of a large field does. In 1D and 2D it is reached at the cell centre, where each
/// corner's offset is (±1/2, ...): 1/2 and sqrt(2)/2. In 3D and 4D it lies off-centre (3D
/// quintic 1.03635 at about (0.48, 0.5, 0.36): the known range of Improved Noise). The values
/// were found by a grid search refined with a pattern search, and are raised by 0.05% so that
/// a slightly higher peak the search might have missed still maps inside [-1, 1];
/// `tests/bounds.rs` repeats the search and checks that no sample exceeds them.
pub const SUP: [[f64; 4]; 4] = [
    [0.5, 0.5, 0.5, 0.5],
    [
        core::f64::consts::FRAC_1_SQRT_2,
        core::f64::consts::FRAC_1_SQRT_2,
        core::f64::consts::FRAC_1_SQRT_2,
        core::f64::consts::FRAC_1_SQRT_2,
    ],
    [
        1.064828 * 1.0005,
        1.044905 * 1.0005,
        1.036354 * 1.0005,
        1.043099 * 1.0005,
    ],
    [
        1.565313 * 1.0005,
        1.545200 * 1.0005,
        1.536582 * 1.0005,
        1.543377 * 1.0005,
    ],
];

/// The factor that maps the unscaled sum into [-1, 1]: `1 / SUP[d - 1][curve]`.
pub fn scale(d: usize, curve: Interp) -> f32 {
    let c = match curve {
        Interp::Lerp => 0,
        Interp::Smerp => 1,
        Interp::Quintic => 2,
        Interp::Cosine => 3,
    };
    (1.0 / SUP[d - 1][c]) as f32
}

/// Evaluate at a split point: value in [-1, 1] (after `scale`) and, when `GRAD`, its gradient
/// in lattice units. Cost: 2 + ... + 2^D hash steps, 2^D dot products, 2^D - 1 blends.
#[inline(always)]
pub fn eval<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
    curve: Interp,
    grads: &Gradients,
    scale: f32,
    h: &H,
    p: &[Axis<L>; D],
) -> (L::F, [L::F; D]) {
    let hs = corner_hashes::<L, H, D>(h, p);
    let zero = L::splat(0.0);
    let one = L::splat(1.0);
    let mut v = [zero; 16];
    let mut g = [[zero; D]; 16];
    for c in 0..(1 << D) {
        let gc = grads.pick::<L, D>(h.bits::<L>(hs[c]));
        let mut dot = zero;
        for a in 0..D {
            let d = if (c >> a) & 1 == 1 {
                p[a].frac - one
            } else {
                p[a].frac
            };
            dot = dot + gc[a] * d;
        }
        v[c] = dot;
        g[c] = gc;
    }
    let mut s = [zero; D];
    let mut ds = [zero; D];
    for a in 0..D {
        (s[a], ds[a]) = interp::curve::<L>(curve, p[a].frac);
    }
    let (val, mut gr) = blend::<L, D, GRAD>(v, g, &s, &ds);
    let k = L::splat(scale);
    if GRAD {
        for ga in gr.iter_mut() {
            *ga = *ga * k;
        }
    }
    (val * k, gr)
}
