//! What every lattice kernel shares: the split point it receives, the nested corner hashes, the
//! multilinear blend with its gradient, and the gradient sets.
//!
//! Kernels never see a raw float coordinate. The driver ([`crate::field`]) splits each f64
//! coordinate into an integer lattice cell and a fraction in [0, 1) *before* any float32
//! arithmetic, wraps the cell by the tiling period, and hands over, per axis, the fraction and the
//! hash words of the cells at offsets -1, 0 and +1. So a field at x = 1e12 is computed from the
//! same small fractions as one at 0: the promise "exact far from the origin".

use crate::hash::{Cell, LatticeHash};
use crate::lanes::Lane;

/// One axis of a split point.
#[derive(Clone, Copy)]
pub struct Axis<L: Lane> {
    /// Position inside the cell, in [0, 1).
    pub frac: L::F,
    /// Hash words of the cells at offsets -1, 0, +1 from the point's own cell.
    pub cells: [Cell<L>; 3],
}

impl<L: Lane> Axis<L> {
    /// The cell at offset `o` in {-1, 0, 1}.
    #[inline(always)]
    pub fn cell(&self, o: i32) -> Cell<L> {
        self.cells[(o + 1) as usize]
    }
}

/// The hashes of the 2^D corners of the point's cell; corner `c` has offset `(c >> a) & 1` on
/// axis `a`. Built innermost axis first, sharing prefixes: 2 + 4 + ... + 2^D hash steps.
#[inline(always)]
pub fn corner_hashes<L: Lane, H: LatticeHash, const D: usize>(
    h: &H,
    p: &[Axis<L>; D],
) -> [L::U; 16] {
    let mut hs = [h.start::<L>(); 16];
    let mut n = 1;
    for a in (0..D).rev() {
        for j in (0..n).rev() {
            let prefix = hs[j];
            hs[2 * j + 1] = h.step::<L>(prefix, p[a].cell(1));
            hs[2 * j] = h.step::<L>(prefix, p[a].cell(0));
        }
        n *= 2;
    }
    hs
}

/// Blend 2^D corner values (and, when `GRAD`, their gradients) with the weights `s[a]`,
/// reducing axis 0 first, then axis 1, and so on: `v = v0 + s (v1 - v0)` at each step, the
/// lecture's `smerp(pct, a, b)`.
///
/// The gradient follows the product rule: along the axis being reduced it gains
/// `ds (v1 - v0)`; every component is blended like the values.
#[inline(always)]
pub fn blend<L: Lane, const D: usize, const GRAD: bool>(
    mut v: [L::F; 16],
    mut g: [[L::F; D]; 16],
    s: &[L::F; D],
    ds: &[L::F; D],
) -> (L::F, [L::F; D]) {
    let mut n = 1usize << D;
    for a in 0..D {
        n /= 2;
        for j in 0..n {
            let (v0, v1) = (v[2 * j], v[2 * j + 1]);
            let dv = v1 - v0;
            if GRAD {
                let (g0, g1) = (g[2 * j], g[2 * j + 1]);
                let mut gj = g0;
                for b in 0..D {
                    gj[b] = g0[b] + s[a] * (g1[b] - g0[b]);
                }
                gj[a] = gj[a] + ds[a] * dv;
                g[j] = gj;
            }
            v[j] = v0 + s[a] * dv;
        }
    }
    (v[0], g[0])
}

/// Gradient sets of the gradient kinds, one per dimension, as `(count, components)`.
///
/// * 1D: the 16 slopes ±k/8, k = 1..8 (lengths 1/8 to 1).
/// * 2D: the 8 unit vectors at multiples of 45 degrees; 1/sqrt(2) is rounded to f32.
/// * 3D: Perlin's 12 cube-edge vectors, e.g. (1, 1, 0) (length sqrt 2).
/// * 4D: the 32 vectors with three components ±1 and one 0 (length sqrt 3), as Gustavson's.
///
/// Corner `c` uses gradient `bits(hash) mod count`.
pub fn gradient_set(d: usize) -> (u32, Vec<[f32; 4]>) {
    let mut v = Vec::new();
    match d {
        1 => {
            for k in 1..=8 {
                v.push([k as f32 / 8.0, 0.0, 0.0, 0.0]);
                v.push([-(k as f32) / 8.0, 0.0, 0.0, 0.0]);
            }
        }
        2 => {
            let s = core::f32::consts::FRAC_1_SQRT_2;
            v.extend_from_slice(&[
                [1.0, 0.0, 0.0, 0.0],
                [-1.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, -1.0, 0.0, 0.0],
                [s, s, 0.0, 0.0],
                [-s, s, 0.0, 0.0],
                [s, -s, 0.0, 0.0],
                [-s, -s, 0.0, 0.0],
            ]);
        }
        _ => {
            // Every vector with entries in {-1, 0, 1}, exactly one zero, in a fixed order:
            // the zero's position, then the signs as binary digits (bit set = negative).
            for zero in 0..d {
                for signs in 0..(1u32 << (d - 1)) {
                    let mut g = [0.0f32; 4];
                    let mut bit = 0;
                    for (a, ga) in g.iter_mut().enumerate().take(d) {
                        if a == zero {
                            continue;
                        }
                        *ga = if (signs >> bit) & 1 == 1 { -1.0 } else { 1.0 };
                        bit += 1;
                    }
                    v.push(g);
                }
            }
        }
    }
    (v.len() as u32, v)
}

/// A gradient set laid out per component for lane gathers.
#[derive(Clone, Debug)]
pub struct Gradients {
    /// Number of gradients.
    pub count: u32,
    /// `comp[a][i]`: component `a` of gradient `i`.
    pub comp: [Vec<f32>; 4],
}

impl Gradients {
    /// The gradient set of dimension `d`.
    pub fn new(d: usize) -> Self {
        let (count, v) = gradient_set(d);
        let comp = core::array::from_fn(|a| v.iter().map(|g| g[a]).collect());
        Gradients { count, comp }
    }

    /// The gradient selected by the hash state `h` (after the hash's `bits`).
    #[inline(always)]
    pub fn pick<L: Lane, const D: usize>(&self, bits: L::U) -> [L::F; D] {
        let i = L::rem_u(bits, self.count);
        // A loop, not `array::from_fn`: a closure handed to library code is compiled outside
        // the SIMD backend's target-feature context, and every lane operation in it becomes a call.
        let mut g = [L::splat(0.0); D];
        for (a, ga) in g.iter_mut().enumerate() {
            *ga = L::gather_f(&self.comp[a], i);
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_sets_have_the_documented_sizes() {
        assert_eq!(gradient_set(1).0, 16);
        assert_eq!(gradient_set(2).0, 8);
        assert_eq!(gradient_set(3).0, 12);
        assert_eq!(gradient_set(4).0, 32);
        for g in gradient_set(3).1 {
            assert_eq!(g.iter().map(|x| x * x).sum::<f32>(), 2.0);
        }
    }
}
