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
//! * Cost: 2 + ... + 2^D hash steps, 2^D dot products, 2^D - 1 blends (see [`eval`] for the
//!   order of operations, and the cheaper cost along grid rows).
//! * Gradient: analytic (blend of corner gradients plus `ds (v1 - v0)`).

use crate::error::Error;
use crate::hash::LatticeHash;
use crate::interp;
use crate::kinds::LayerSpec;
use crate::kinds::{Batch, Kernel, RowForm};
use crate::lanes::Lane;
use crate::lattice::{Axis, Gradients, blend_outer, blend_x, corner_hashes, x_lines};
use crate::recipe::Interp;
use crate::recipe::OutputRange;
use std::sync::Arc;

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

/// One x-line of gradient noise: over the 2^(D-1) corners with the same offset on axis 0,
/// the outer blend `P` of the outer part of the dot products, `sum_{a >= 1} g_a d_a`, and the
/// outer blend `Q` of the x components `g_0` (with their gradients when `GRAD`). The corner's
/// full dot product is `g_0 d_0 + sum_{a >= 1} g_a d_a` and the blend is linear, so the x-line's
/// blended contribution at x offset `k` is exactly `Q (f_0 - k) + P` in real arithmetic; the
/// kernel *defines* its rounding that way, so a grid row can compute `P` and `Q` once per x
/// cell (`field::rows`). For D = 1, `P` is 0.
///
/// `hs[m]`: hash of the x-line's corner `m` (offset `(m >> (a - 1)) & 1` on axis `a`); `p`:
/// the split point (only axes 1.. are read); `s`, `ds`: the curve weights and slopes.
#[inline(always)]
#[allow(clippy::type_complexity)]
pub fn line<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
    grads: &Gradients,
    h: &H,
    hs: &[L::U; 8],
    p: &[Axis<L>; D],
    s: &[L::F; D],
    ds: &[L::F; D],
) -> ((L::F, [L::F; D]), (L::F, [L::F; D])) {
    line_with::<L, D, GRAD>(&line_gradients::<L, H, D>(grads, h, hs), p, s, ds)
}

/// The gradients of an x-line's 2^(D-1) corners from their hashes `hs` (entry `m` as in
/// [`line()`]): the half of [`line()`] that depends only on the cells, which a grid fill keeps
/// from row to row while the outer cells stay the same (`field::rows`).
#[inline(always)]
pub fn line_gradients<L: Lane, H: LatticeHash, const D: usize>(
    grads: &Gradients,
    h: &H,
    hs: &[L::U; 8],
) -> [[L::F; D]; 8] {
    let mut g = [[L::splat(0.0); D]; 8];
    for (gm, &hm) in g.iter_mut().zip(hs.iter()).take(1 << (D - 1)) {
        *gm = grads.pick::<L, D>(h.bits::<L>(hm));
    }
    g
}

/// [`line()`] from the corners' gradients `gs` ([`line_gradients`]).
#[inline(always)]
#[allow(clippy::type_complexity)]
pub fn line_with<L: Lane, const D: usize, const GRAD: bool>(
    gs: &[[L::F; D]; 8],
    p: &[Axis<L>; D],
    s: &[L::F; D],
    ds: &[L::F; D],
) -> ((L::F, [L::F; D]), (L::F, [L::F; D])) {
    let zero = L::splat(0.0);
    let one = L::splat(1.0);
    let mut pv = [zero; 8];
    let mut pg = [[zero; D]; 8];
    let mut qv = [zero; 8];
    for m in 0..(1 << (D - 1)) {
        let gc = gs[m];
        let mut dot = zero;
        for a in 1..D {
            let d = if (m >> (a - 1)) & 1 == 1 {
                p[a].frac - one
            } else {
                p[a].frac
            };
            dot = dot + gc[a] * d;
        }
        pv[m] = dot;
        if GRAD {
            pg[m][1..D].copy_from_slice(&gc[1..D]);
        }
        qv[m] = gc[0];
    }
    let pb = blend_outer::<L, D, GRAD>(pv, pg, s, ds);
    let qb = blend_outer::<L, D, GRAD>(qv, [[zero; D]; 8], s, ds);
    (pb, qb)
}

/// The x-line contribution at fraction `f0 - k` on axis 0: `Q (f0 - k) + P`, and its gradient
/// (d/d f0 = Q; d/d f_a = dQ/d f_a (f0 - k) + dP/d f_a).
#[inline(always)]
pub fn at<L: Lane, const D: usize, const GRAD: bool>(
    (pv, pg): (L::F, [L::F; D]),
    (qv, qg): (L::F, [L::F; D]),
    d0: L::F,
) -> (L::F, [L::F; D]) {
    let mut g = pg;
    if GRAD {
        for a in 1..D {
            g[a] = qg[a] * d0 + pg[a];
        }
        g[0] = qv;
    }
    (qv * d0 + pv, g)
}

/// Evaluate at a split point: value in [-1, 1] (after `scale`) and, when `GRAD`, its gradient
/// in lattice units. Cost: 2 + ... + 2^D hash steps, 2^D dot products, 2^D - 1 blends
/// (plus 2^D - 2 for `Q`); along a grid row, 2 multiply-adds and one blend per sample plus
/// `2^(D-1)` hash steps per x cell (`field::rows`).
///
/// Order of operations (the definition of the bits): per x-line `k`, `P_k` and `Q_k` as in
/// [`line()`]; `n_k = Q_k (f_0 - k) + P_k` ([`at`]); then `n_0 + s_0 (n_1 - n_0)`; times `scale`.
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
    let mut s = [zero; D];
    let mut ds = [zero; D];
    for a in 0..D {
        (s[a], ds[a]) = interp::curve::<L>(curve, p[a].frac);
    }
    let (he, ho) = x_lines(&hs, L::splat_u(0), D);
    let (p0, q0) = line::<L, H, D, GRAD>(grads, h, &he, p, &s, &ds);
    let (p1, q1) = line::<L, H, D, GRAD>(grads, h, &ho, p, &s, &ds);
    let n0 = at::<L, D, GRAD>(p0, q0, p[0].frac);
    let n1 = at::<L, D, GRAD>(p1, q1, p[0].frac - one);
    let (val, mut gr) = blend_x::<L, D, GRAD>(n0, n1, s[0], ds[0]);
    let k = L::splat(scale);
    if GRAD {
        for ga in gr.iter_mut() {
            *ga = *ga * k;
        }
    }
    (val * k, gr)
}

/// Perlin noise's compiled form: the curve, the gradient set and the scale of the dimension.
#[derive(Clone, Debug)]
pub struct Perlin {
    /// The blend curve.
    pub interp: Interp,
    /// The gradient set.
    pub grads: Arc<Gradients>,
    /// `1 / SUP` of the dimension and curve ([`scale`]).
    pub scale: f32,
}

impl Kernel for Perlin {
    const GRADIENT: bool = true;

    fn row_form(&self) -> Option<RowForm<'_>> {
        Some(RowForm::Perlin(self))
    }

    fn compile(s: &LayerSpec) -> Result<Self, Error> {
        Ok(Perlin {
            interp: s.interp,
            grads: Arc::new(Gradients::new(s.dims)),
            scale: scale(s.dims, s.interp),
        })
    }

    const NATIVE: OutputRange = OutputRange::Signed;

    #[inline(always)]
    fn octave<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
        &self,
        mut b: Batch<'_, L, H, D>,
    ) -> (L::F, [L::F; D]) {
        let p = b.split(1);
        eval::<L, H, D, GRAD>(self.interp, &self.grads, self.scale, b.h, &p)
    }
}
