//! Gradient ("Perlin") noise: a random gradient at each lattice point, and the interpolated
//! dot products of those gradients with the offsets to the point.
//!
//! Corner `c` of the point's cell contributes `g_c . (f - c)`, with `f` the fraction in the
//! cell and `g_c` from the gradient set of [`crate::lattice::gradient_set`]; the 2^D
//! contributions are blended with the chosen curve. The value is 0 at every lattice point.
//!
//! * Native range: signed [-1, 1]. The raw sum is multiplied by `SCALE[D]`, the reciprocal of
//!   its least upper bound over the cell (see [`scale`]), so the bound is reached but never
//!   passed; the driver clamps the last rounding.
//! * Domain: any finite point. Period: none (prime hash); `m` (table hash); `period` if set.
//! * Cost: 2 + ... + 2^D hash steps, 2^D dot products, 2^D - 1 blends.
//! * Gradient: analytic (blend of corner gradients plus `ds (v1 - v0)`).

use crate::hash::LatticeHash;
use crate::interp;
use crate::lanes::Lane;
use crate::lattice::{Axis, Gradients, blend, corner_hashes};
use crate::recipe::Interp;

/// Reciprocal of the supremum of the unscaled gradient noise, per dimension and curve.
///
/// The supremum over all gradient choices of `sum_c w_c(f) g_c . (f - c)` is
/// `sup_f sum_c w_c(f) max_g g . (f - c)`: each corner can independently pick its best gradient,
/// and some cell of a large field does. It was found by a grid search refined with coordinate
/// ascent (`tests/bounds.rs` recomputes it and checks these constants), and is reached at the
/// cell centre for every curve: there each corner's offset is (±1/2, ...), so the bound is
/// `max_g g . (1/2, ..., 1/2)`: 1D 1/2, 2D sqrt(2)/2 (diagonal gradients), 3D 1 (edge
/// gradients), 4D 3/2.
pub fn scale(d: usize, _curve: Interp) -> f32 {
    match d {
        1 => 2.0,
        2 => core::f32::consts::SQRT_2,
        3 => 1.0,
        _ => 2.0 / 3.0,
    }
}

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
            let d = if (c >> a) & 1 == 1 { p[a].frac - one } else { p[a].frac };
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
