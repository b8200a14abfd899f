//! Cellular (Worley) noise: distances to random feature points, one per lattice cell.
//!
//! The feature point of cell `k` sits at `k + 1/2 + jitter * (r_a - 1/2)` on each axis, with
//! `r_a = unit_k(hash(k), a + 1)`. The kernel visits the 3^D cells around the point's cell and
//! keeps the two smallest distances F1 <= F2 in the chosen metric (Euclidean, Manhattan,
//! Chebyshev), and the value of the nearest point's cell.
//!
//! Returned, divided by the bound `B = (1/2 + jitter/2) * n(D)` on F1 (the distance from the
//! point to its own cell's feature point, with `n = sqrt(D)`, `D`, `1` for the three metrics)
//! and clamped to [0, 1]: `f1` F1/B, `f2` F2/B, `f2-f1` (F2 - F1)/B, or `cell` the nearest
//! cell's value in [0, 1]. F1/B never needs the clamp; F2/B rarely does.
//!
//! * Native range: unit [0, 1].
//! * Domain: any finite point. Period: none (prime hash); `m` (table hash); `period` if set
//!   (neighbour cells are wrapped before hashing; the geometry is not).
//! * Cost: 3^D cells, each D hash steps and D extra hash draws. Along a grid row the feature
//!   points are shared by every sample of a cell ([`feature_outer`]), leaving at most 3^D
//!   distance updates per sample (fewer where the nearer neighbours settle the result: see
//!   `field::rows`).
//! * Order of operations: the metric accumulates axes 1, 2, ... first and axis 0 last; the
//!   3^D cells are visited with the offset on axis 0 varying fastest.
//! * Gradient: not offered.

use crate::error::Error;
use crate::hash::{HashFn, LatticeHash};
use crate::kinds::LayerSpec;
use crate::kinds::{Batch, Kernel, RowForm};
use crate::lanes::Lane;
use crate::lattice::Axis;
use crate::recipe::OutputRange;
use crate::recipe::{CellularReturn, Metric};

/// Per-field cellular constants.
#[derive(Clone, Debug)]
pub struct CellularPlan {
    /// Distance metric.
    pub metric: Metric,
    /// What the kernel returns.
    pub returns: CellularReturn,
    /// Feature-point jitter in [0, 1].
    pub jitter: f32,
    /// 1 / B (see the module documentation).
    pub inv_bound: f32,
}

impl CellularPlan {
    /// Constants for a `d`-dimensional field (computes the bound B).
    pub fn new(d: usize, metric: Metric, returns: CellularReturn, jitter: f64) -> Self {
        let n = match metric {
            Metric::Euclidean => (d as f64).sqrt(),
            Metric::Manhattan => d as f64,
            Metric::Chebyshev => 1.0,
        };
        let bound = (0.5 + 0.5 * jitter) * n;
        CellularPlan {
            metric,
            returns,
            jitter: jitter as f32,
            inv_bound: (1.0 / bound.max(1e-6)) as f32,
        }
    }
}

/// The distance metric's accumulation step: `acc + d^2`, `acc + |d|` or `max(acc, |d|)`.
#[inline(always)]
pub fn combine<L: Lane>(metric: Metric, acc: L::F, d: L::F) -> L::F {
    match metric {
        Metric::Euclidean => acc + d * d,
        Metric::Manhattan => acc + L::abs(d),
        Metric::Chebyshev => L::max(acc, L::abs(d)),
    }
}

/// The part of a neighbour cell's feature point that does not depend on the sample's axis-0
/// position: `t = jitter (r_0 - 1/2)` (the axis-0 jitter) and the metric accumulated over the
/// outer axes 1.. (`acc` from 0, axis 1 first). `hh`: the neighbour cell's hash; `off`: its
/// offsets from the sample's cell. Axis 0 is added last ([`feature_x`], [`combine`]), which
/// lets a grid row compute this once per x cell (`field::rows`), and the feature point
/// ([`feature_point`]) once per x cell while the row's outer cells stay the same.
#[inline(always)]
pub fn feature_outer<L: Lane, H: LatticeHash, const D: usize>(
    cp: &CellularPlan,
    h: &H,
    hh: L::U,
    off: &[i32; D],
    p: &[Axis<L>; D],
) -> (L::F, L::F) {
    let (t, feature) = feature_point::<L, H, D>(cp, h, hh, off);
    (t, outer_metric::<L, D>(cp, &feature, p))
}

/// A neighbour cell's feature point relative to the sample's cell: the axis-0 jitter `t =
/// jitter (r_0 - 1/2)`, and on each outer axis `a` (index 0 unused) `off_a + 1/2 + jitter
/// (r_a - 1/2)`, with `r_a = unit_k(hh, a + 1)`. Depends on the cells only.
#[inline(always)]
pub fn feature_point<L: Lane, H: LatticeHash, const D: usize>(
    cp: &CellularPlan,
    h: &H,
    hh: L::U,
    off: &[i32; D],
) -> (L::F, [L::F; D]) {
    let half = L::splat(0.5);
    let jit = L::splat(cp.jitter);
    let mut feature = [L::splat(0.0); D];
    for a in 1..D {
        let r = h.unit_k::<L>(hh, a as u32 + 1);
        feature[a] = L::splat(off[a] as f32) + half + jit * (r - half);
    }
    (jit * (h.unit_k::<L>(hh, 1) - half), feature)
}

/// The metric over the outer axes from a feature point ([`feature_point`]): `combine`d from 0,
/// axis 1 first, of `feature_a - frac_a`.
#[inline(always)]
pub fn outer_metric<L: Lane, const D: usize>(
    cp: &CellularPlan,
    feature: &[L::F; D],
    p: &[Axis<L>; D],
) -> L::F {
    let mut acc = L::splat(0.0);
    for a in 1..D {
        acc = combine::<L>(cp.metric, acc, feature[a] - p[a].frac);
    }
    acc
}

/// The axis-0 coordinate of a feature point relative to the sample's cell:
/// `(off + 1/2) + t`.
#[inline(always)]
pub fn feature_x<L: Lane>(off: i32, t: L::F) -> L::F {
    L::splat(off as f32) + L::splat(0.5) + t
}

/// The two smallest distances so far and the nearest cell's value, per lane.
#[derive(Clone, Copy)]
pub struct Nearest<L: Lane> {
    f1: L::F,
    f2: L::F,
    cell: L::F,
}

impl<L: Lane> Nearest<L> {
    /// Nothing seen yet: `f1 = f2 = f32::MAX`, value 0.
    #[inline(always)]
    pub fn new() -> Self {
        Nearest {
            f1: L::splat(f32::MAX),
            f2: L::splat(f32::MAX),
            cell: L::splat(0.0),
        }
    }

    /// Insert the distance of the next cell (in visiting order): a strictly smaller distance
    /// wins, ties keep the earlier cell. `value` is that cell's value (read only when the plan
    /// returns `cell`).
    #[inline(always)]
    pub fn insert(&mut self, cp: &CellularPlan, dist: L::F, value: L::F) {
        if matches!(cp.returns, CellularReturn::Cell) {
            self.insert_valued(dist, value);
        } else {
            self.insert_distance(dist);
        }
    }

    /// [`Nearest::insert`] for a plan that returns `cell`, without the branch on the return.
    #[inline(always)]
    pub fn insert_valued(&mut self, dist: L::F, value: L::F) {
        let nearer = L::lt(dist, self.f1);
        self.cell = L::select(nearer, value, self.cell);
        self.insert_distance(dist);
    }

    /// [`Nearest::insert`] for a plan that returns a distance, without the branch on the
    /// return: the cell value stays 0.
    ///
    /// `f2 = min(f2, max(f1, d))`, then `f1 = min(f1, d)`: the two smallest distances so far,
    /// counted with multiplicity (a tie with F1 makes F2 equal to it), which is what keeping
    /// them with strict `<` in visiting order gives, to the bit: distances are never NaN or
    /// -0 (sums and maxima from +0 of squares and absolute values; a lane whose point does
    /// not split is replaced by NaN after the kernel), so the minimum of equal distances is
    /// the same bits whichever it returns. Three operations, with a one-operation dependency
    /// from one neighbour to the next on each of F1 and F2 (a compare-and-select insert takes
    /// five, three of them on F2's chain, which bounds the grid rows' neighbour loop).
    #[inline(always)]
    pub fn insert_distance(&mut self, dist: L::F) {
        self.f2 = L::min(self.f2, L::max(self.f1, dist));
        self.f1 = L::min(self.f1, dist);
    }

    /// Whether the distance the return needs, F2 (`needs_f2`) or F1, is below `bound` on
    /// every lane: then no distance of at least its lane's `bound` can change the output
    /// (inserting `d >= F1` leaves F1 and the nearest cell, `d >= F2` both distances, as they
    /// are).
    #[inline(always)]
    pub fn below(&self, needs_f2: bool, bound: L::F) -> bool {
        let f = if needs_f2 { self.f2 } else { self.f1 };
        L::all(L::lt(f, bound))
    }

    /// The kernel's output from the distances: see the module documentation.
    #[inline(always)]
    pub fn finish(self, cp: &CellularPlan) -> L::F {
        // Square roots only of the distances returned: F1 or F2 takes one, and so only
        // F2 - F1 a second (the slowest operation of a grid row's batch; roots written
        // before the match are hoisted by the optimiser, both computed for every return).
        // (No closure for the root: closures in kernel code can be compiled outside the
        // backend's target features.)
        let euclidean = matches!(cp.metric, Metric::Euclidean);
        let first = if matches!(cp.returns, CellularReturn::F2) {
            self.f2
        } else {
            self.f1
        };
        let first = if euclidean { L::sqrt(first) } else { first };
        let k = L::splat(cp.inv_bound);
        let one = L::splat(1.0);
        match cp.returns {
            CellularReturn::F1 | CellularReturn::F2 => L::min(first * k, one),
            CellularReturn::F2MinusF1 => {
                let f2 = if euclidean { L::sqrt(self.f2) } else { self.f2 };
                L::min((f2 - first) * k, one)
            }
            CellularReturn::Cell => self.cell,
        }
    }
}

impl<L: Lane> Default for Nearest<L> {
    fn default() -> Self {
        Self::new()
    }
}

/// Evaluate at a split point: F1, F2, F2 - F1 (scaled by 1/B, clamped) or the cell value, in
/// [0, 1]. Cost: 3^D cells of D hash steps and D draws each.
#[inline(always)]
pub fn eval<L: Lane, H: LatticeHash, const D: usize>(
    cp: &CellularPlan,
    h: &H,
    p: &[Axis<L>; D],
) -> L::F {
    let mut near = Nearest::<L>::new();
    let cells = 3usize.pow(D as u32);
    for idx in 0..cells {
        // Offsets in {-1, 0, 1}, axis 0 fastest.
        let mut off = [0i32; D];
        let mut rest = idx;
        for o in off.iter_mut() {
            *o = (rest % 3) as i32 - 1;
            rest /= 3;
        }
        let mut hh = h.start::<L>();
        for a in (0..D).rev() {
            hh = h.step::<L>(hh, p[a].cell(off[a]));
        }
        let (t, outer) = feature_outer::<L, H, D>(cp, h, hh, &off, p);
        let dist = combine::<L>(cp.metric, outer, feature_x::<L>(off[0], t) - p[0].frac);
        let value = if matches!(cp.returns, CellularReturn::Cell) {
            h.unit::<L>(hh)
        } else {
            L::splat(0.0)
        };
        near.insert(cp, dist, value);
    }
    near.finish(cp)
}

/// [`eval`] with the octave's hash mode as its own type (the per-point octave is compiled
/// once for both modes: [`Kernel::HASH_PER_BATCH`]).
struct Eval<'a, L: Lane, const D: usize> {
    cp: &'a CellularPlan,
    p: &'a [Axis<L>; D],
}

impl<L: Lane, const D: usize> HashFn for Eval<'_, L, D> {
    type Output = L::F;
    #[inline(always)]
    fn call<H: LatticeHash>(self, h: &H) -> L::F {
        eval::<L, H, D>(self.cp, h, self.p)
    }
}

impl Kernel for CellularPlan {
    const GRADIENT: bool = false;
    const HASH_PER_BATCH: bool = true;

    fn row_form(&self) -> Option<RowForm<'_>> {
        Some(RowForm::Cellular(self))
    }

    fn compile(s: &LayerSpec) -> Result<Self, Error> {
        let c = s.cellular.cloned().unwrap_or_default();
        Ok(CellularPlan::new(s.dims, c.metric, c.returns, c.jitter))
    }

    const NATIVE: OutputRange = OutputRange::Unit;

    /// Reads the cells at offsets -1, 0 and +1 of every axis.
    #[inline(always)]
    fn octave<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
        &self,
        mut b: Batch<'_, L, H, D>,
    ) -> (L::F, [L::F; D]) {
        let p = b.split(0);
        let value = b.h.with(Eval::<L, D> { cp: self, p: &p });
        (value, [L::splat(0.0); D])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hash::SplitMix64;
    use crate::lanes::Scalar;

    /// `insert_distance`'s min/max form keeps, to the bit, the two distances that keeping them
    /// with strict `<` in visiting order keeps, on sequences with ties (distances drawn from
    /// few values, +0 among them) and without.
    #[test]
    fn min_max_insert_is_the_strict_insert() {
        let mut rng = SplitMix64::new(11);
        for case in 0..2000 {
            let values = if case % 2 == 0 { 4 } else { 1 << 20 };
            let n = 1 + (rng.next_u64() % 81) as usize;
            let mut near = Nearest::<Scalar>::new();
            let (mut f1, mut f2) = (f32::MAX, f32::MAX);
            for _ in 0..n {
                let d = (rng.next_u64() % values) as f32 * 0.25;
                near.insert_distance(d);
                if d < f1 {
                    f2 = f1;
                    f1 = d;
                } else if d < f2 {
                    f2 = d;
                }
            }
            assert_eq!(near.f1.to_bits(), f1.to_bits(), "case {case}");
            assert_eq!(near.f2.to_bits(), f2.to_bits(), "case {case}");
        }
    }
}
