//! Simplex noise (Perlin 2001, as explained by Gustavson 2005), one implementation for 1D to 4D.
//!
//! The input lattice coordinate `u` is skewed, `v = u + F * sum(u)`, so that the simplices of the
//! regular simplex lattice become the Kuhn simplices of the unit cube; the driver does this in
//! f64 and splits `v` into the integer cell `k` and the fraction `fv`. The point then lies in the
//! simplex whose vertices are reached from `k` by stepping along the axes in decreasing order of
//! `fv`. Vertex `j` (0..=D) contributes `max(0, r2 - |d_j|^2)^4 * (g_j . d_j)`, where `d_j` is the
//! offset from the vertex in unskewed space: `d_0 = fv - G * sum(fv)` (the unskew of the
//! fraction, so far-away points lose nothing), `d_j = d_0 - e_j + j * G`.
//!
//! Skews (Gustavson): `F = (sqrt(D + 1) - 1) / D`, `G = (1 - 1 / sqrt(D + 1)) / D`.
//! The kernel radius `r2 = 1/2` is the squared distance from a vertex to the opposite face of the
//! simplex, so every kernel is zero before it reaches a simplex that does not contain its vertex
//! and the field is continuous (C2 with the fourth power). (Gustavson's 3D/4D code uses 0.6,
//! which leaves small discontinuities; `compat = "gustavson2005"` reproduces that.)
//!
//! **Tiling** needs lattice translations along every axis, which the skewed lattice does not
//! have; with a `period` the kernel runs on the unskewed lattice (F = G = 0: Kuhn simplices of the
//! unit cube, the same `r2 = 1/2`, which is then the distance from a middle vertex to its
//! opposite face). That field repeats with any integer period per axis and has the same
//! character, slightly stretched along the main diagonal.
//!
//! * Native range: signed [-1, 1], scaled by the reciprocal of the supremum (see [`scale`]).
//! * Domain: any finite point. Period: none (prime hash); `period` if set (unskewed lattice).
//! * Cost: D + 1 vertices, each D hash steps; O(D^2) for the ordering.
//! * Gradient: analytic, through the unskew and skew.

use crate::hash::{Cell, LatticeHash};
use crate::lanes::Lane;
use crate::lattice::{Axis, Gradients};

/// The squared kernel radius (see the module documentation).
pub const R2: f32 = 0.5;

/// Skew factors `(F, G)` of the regular simplex lattice in `d` dimensions, in f64.
pub fn skew(d: usize) -> (f64, f64) {
    let n = d as f64;
    let r = (n + 1.0).sqrt(); // correctly rounded sqrt: deterministic
    ((r - 1.0) / n, (1.0 - 1.0 / r) / n)
}

/// Reciprocal of the supremum of the unscaled sum, for the skewed (`tiling = false`) and the
/// unskewed lattice. Found by search and checked by `tests/bounds.rs`.
pub fn scale(d: usize, tiling: bool) -> f32 {
    let sup: f64 = match (d, tiling) {
        (1, false) => SUP[0],
        (2, false) => SUP[1],
        (3, false) => SUP[2],
        (4, false) => SUP[3],
        (1, true) => SUP_TILED[0],
        (2, true) => SUP_TILED[1],
        (3, true) => SUP_TILED[2],
        _ => SUP_TILED[3],
    };
    (1.0 / sup) as f32
}

/// Suprema of `sum_j max(0, r2 - |d_j|^2)^4 max_g (g . d_j)` over a simplex, skewed lattice,
/// D = 1..4: the largest value any choice of vertex gradients can give. Found by a grid search
/// refined with a pattern search, raised by 0.05% against a missed peak; `tests/bounds.rs`
/// repeats the search.
pub const SUP: [f64; 4] = [
    0.013_983_31 * 1.0005,
    0.010_080_20 * 1.0005,
    0.013_007_16 * 1.0005,
    0.015_929_22 * 1.0005,
];
/// The same on the unskewed lattice used for tiling.
pub const SUP_TILED: [f64; 4] = [
    0.009_196_74 * 1.0005,
    0.009_196_74 * 1.0005,
    0.013_006_15 * 1.0005,
    0.015_929_21 * 1.0005,
];

/// Per-field simplex constants.
#[derive(Clone, Debug)]
pub struct SimplexPlan {
    /// Unskew factor G as f32 (0 on the tiling lattice).
    pub g: f32,
    pub scale: f32,
}

#[inline(always)]
pub fn eval<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
    sp: &SimplexPlan,
    grads: &Gradients,
    h: &H,
    p: &[Axis<L>; D],
) -> (L::F, [L::F; D]) {
    let zero = L::splat(0.0);
    let one = L::splat(1.0);
    let g = L::splat(sp.g);
    let fv: [L::F; D] = core::array::from_fn(|a| p[a].frac);
    let mut sum = zero;
    for &x in fv.iter() {
        sum = sum + x;
    }
    let gs = g * sum;
    let d0: [L::F; D] = core::array::from_fn(|a| fv[a] - gs);
    // rank[a]: how many axes step before axis a (larger fraction first, ties by lower index).
    let mut rank = [zero; D];
    for a in 0..D {
        for b in 0..D {
            if b < a {
                rank[a] = rank[a] + L::select(L::lt(fv[b], fv[a]), zero, one);
            } else if b > a {
                rank[a] = rank[a] + L::select(L::lt(fv[a], fv[b]), one, zero);
            }
        }
    }
    let mut value = zero;
    let mut grad = [zero; D];
    let r2 = L::splat(R2);
    for j in 0..=D {
        let jf = L::splat(j as f32);
        let jg = L::splat(j as f32 * sp.g);
        let mut hh = h.start::<L>();
        let mut d = [zero; D];
        for a in (0..D).rev() {
            let stepped = L::lt(rank[a], jf);
            let c0 = p[a].cell(0);
            let c1 = p[a].cell(1);
            let cell = Cell::<L> {
                lo: L::select_u(stepped, c1.lo, c0.lo),
                hi: L::select_u(stepped, c1.hi, c0.hi),
            };
            hh = h.step::<L>(hh, cell);
            d[a] = d0[a] - L::select(stepped, one, zero) + jg;
        }
        let gv = grads.pick::<L, D>(h.bits::<L>(hh));
        let mut dot = zero;
        let mut dd = zero;
        for a in 0..D {
            dot = dot + gv[a] * d[a];
            dd = dd + d[a] * d[a];
        }
        let t = L::max(r2 - dd, zero);
        let t2 = t * t;
        let t4 = t2 * t2;
        value = value + t4 * dot;
        if GRAD {
            // d/dd [t^4 (g.d)] = t^4 g - 8 t^3 (g.d) d
            let k = L::splat(8.0) * t2 * t * dot;
            for a in 0..D {
                grad[a] = grad[a] + (t4 * gv[a] - k * d[a]);
            }
        }
    }
    let s = L::splat(sp.scale);
    if GRAD {
        // Back through d0 = fv - G sum(fv): grad_fv = grad_d - G sum(grad_d).
        let mut gsum = zero;
        for &x in grad.iter() {
            gsum = gsum + x;
        }
        let gg = g * gsum;
        for x in grad.iter_mut() {
            *x = *x - gg;
        }
        // Back through v = u + F sum(u): grad_u = grad_v + F sum(grad_v). F is a function of G:
        // F = G / (1 - D G) (both are 0 on the tiling lattice).
        let f = sp.g / (1.0 - D as f32 * sp.g);
        let mut vsum = zero;
        for &x in grad.iter() {
            vsum = vsum + x;
        }
        let fv = L::splat(f) * vsum;
        for x in grad.iter_mut() {
            *x = (*x + fv) * s;
        }
    }
    (value * s, grad)
}
