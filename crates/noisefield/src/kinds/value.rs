//! Lattice ("value") noise: random values at the lattice points, smoothly interpolated.
//!
//! The lecture's `smerpNoise2(x, y)`, in any dimension: hash the 2^D corners of the point's
//! cell to values in [0, 1] (`latticeNoise`), then blend them axis by axis with the chosen
//! curve (`lerp`, `smerp`, `quintic`, `cosine`). With `smerp` the highest and lowest points
//! are at lattice points and the slope there is zero, as the lecture observes.
//!
//! * Native range: unit [0, 1] (a convex blend of values in [0, 1]).
//! * Domain: any finite point. Period: none (prime hash); `m` (table hash); `period` if set.
//! * Continuity: that of the curve (C0 lerp, C1 smerp/cosine, C2 quintic).
//! * Cost: 2 + 4 + ... + 2^D hash steps and 2^D - 1 blends. Along a grid row the outer blends
//!   of each x-line ([`line()`]) are shared by every sample of a cell, so a row costs one blend
//!   per sample plus `2^(D-1)` hash steps and blends per x cell (`field::rows`).
//! * Order of operations: each x-line (corners with the same offset on axis 0) is blended over
//!   axes 1, 2, ... first, then the two x-lines along axis 0 ([`crate::lattice::blend`]).
//! * Gradient: analytic, `ds (v1 - v0)` along each axis (see [`crate::lattice::blend`]).

use crate::error::Error;
use crate::hash::{HashFn, LatticeHash};
use crate::interp;
use crate::kinds::LayerSpec;
use crate::kinds::{Batch, Kernel, RowForm};
use crate::lanes::Lane;
use crate::lattice::{Axis, blend, blend_outer, corner_hashes};
use crate::recipe::Interp;
use crate::recipe::OutputRange;

/// Evaluate at a split point: value in [0, 1] and, when `GRAD`, its gradient in lattice units.
#[inline(always)]
pub fn eval<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
    curve: Interp,
    h: &H,
    p: &[Axis<L>; D],
) -> (L::F, [L::F; D]) {
    let v = h.with(CornerValues::<L, D> { p });
    let zero = L::splat(0.0);
    let mut s = [zero; D];
    let mut ds = [zero; D];
    for a in 0..D {
        (s[a], ds[a]) = interp::curve::<L>(curve, p[a].frac);
    }
    blend::<L, D, GRAD>(v, [[zero; D]; 16], &s, &ds)
}

/// The hashing part of [`eval`]: the lattice values of the cell's 2^D corners
/// ([`corner_hashes`] order).
struct CornerValues<'a, L: Lane, const D: usize> {
    p: &'a [Axis<L>; D],
}

impl<L: Lane, const D: usize> HashFn for CornerValues<'_, L, D> {
    type Output = [L::F; 16];
    #[inline(always)]
    fn call<H: LatticeHash>(self, h: &H) -> [L::F; 16] {
        let hs = corner_hashes::<L, H, D>(h, self.p);
        let mut v = [L::splat(0.0); 16];
        for c in 0..(1 << D) {
            v[c] = h.unit::<L>(hs[c]);
        }
        v
    }
}

/// The outer blend of one x-line from the hashes of its 2^(D-1) corners (entry `m` as in
/// [`blend_outer`]), with the outer axes' weights `s[1..]`: the number [`eval`] blends along
/// axis 0 last. Used by the grid fast path; `eval` computes the same bits per point.
#[inline(always)]
pub fn line<L: Lane, H: LatticeHash, const D: usize>(h: &H, hs: &[L::U; 8], s: &[L::F; D]) -> L::F {
    line_with::<L, D>(&line_values::<L, H, D>(h, hs), s)
}

/// The lattice values of an x-line's 2^(D-1) corners from their hashes: the half of [`line()`]
/// that depends only on the cells (a grid fill keeps it while the outer cells stay the same).
#[inline(always)]
pub fn line_values<L: Lane, H: LatticeHash, const D: usize>(h: &H, hs: &[L::U; 8]) -> [L::F; 8] {
    let mut v = [L::splat(0.0); 8];
    for (vm, &hm) in v.iter_mut().zip(hs.iter()).take(1 << (D - 1)) {
        *vm = h.unit::<L>(hm);
    }
    v
}

/// [`line()`] from the corners' values `v` ([`line_values`]).
#[inline(always)]
pub fn line_with<L: Lane, const D: usize>(v: &[L::F; 8], s: &[L::F; D]) -> L::F {
    let zero = L::splat(0.0);
    blend_outer::<L, D, false>(*v, [[zero; D]; 8], s, &[zero; D]).0
}

/// [`line_with`] and the x-line's gradient by the outer fractions (entry 0, along axis 0, is
/// 0): the outer blends with the gradient rule, the numbers [`eval`] blends along axis 0 last
/// when it takes the gradient. `ds`: the outer axes' curve slopes.
#[inline(always)]
pub fn line_with_gradient<L: Lane, const D: usize>(
    v: &[L::F; 8],
    s: &[L::F; D],
    ds: &[L::F; D],
) -> (L::F, [L::F; D]) {
    let zero = L::splat(0.0);
    blend_outer::<L, D, true>(*v, [[zero; D]; 8], s, ds)
}

/// Value noise's compiled form: the interpolation curve.
#[derive(Clone, Copy, Debug)]
pub struct Value {
    /// The blend curve.
    pub interp: Interp,
}

impl Kernel for Value {
    const GRADIENT: bool = true;
    const HASH_PER_BATCH: bool = true;

    fn row_form(&self) -> Option<RowForm<'_>> {
        Some(RowForm::Value(self))
    }

    fn compile(s: &LayerSpec) -> Result<Self, Error> {
        Ok(Value { interp: s.interp })
    }

    const NATIVE: OutputRange = OutputRange::Unit;

    #[inline(always)]
    fn octave<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
        &self,
        mut b: Batch<'_, L, H, D>,
    ) -> (L::F, [L::F; D]) {
        let p = b.split(1);
        eval::<L, H, D, GRAD>(self.interp, b.h, &p)
    }
}
