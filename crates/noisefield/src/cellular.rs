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
//! * Cost: 3^D cells, each D hash steps and D extra hash draws.
//! * Gradient: not offered.

use crate::hash::LatticeHash;
use crate::lanes::Lane;
use crate::lattice::Axis;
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

/// Evaluate at a split point: F1, F2, F2 - F1 (scaled by 1/B, clamped) or the cell value, in
/// [0, 1]. Cost: 3^D cells of D hash steps and D draws each.
#[inline(always)]
pub fn eval<L: Lane, H: LatticeHash, const D: usize>(
    cp: &CellularPlan,
    h: &H,
    p: &[Axis<L>; D],
) -> L::F {
    let zero = L::splat(0.0);
    let half = L::splat(0.5);
    let jit = L::splat(cp.jitter);
    let big = L::splat(f32::MAX);
    let mut f1 = big;
    let mut f2 = big;
    let mut cell_value = zero;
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
        let mut dist = zero;
        for a in 0..D {
            let r = h.unit_k::<L>(hh, a as u32 + 1);
            let feature = L::splat(off[a] as f32) + half + jit * (r - half);
            let delta = feature - p[a].frac;
            dist = match cp.metric {
                Metric::Euclidean => dist + delta * delta,
                Metric::Manhattan => dist + L::abs(delta),
                Metric::Chebyshev => L::max(dist, L::abs(delta)),
            };
        }
        // Insert into (f1, f2): a strictly smaller distance wins, ties keep the earlier cell.
        let nearer = L::lt(dist, f1);
        let second = L::lt(dist, f2);
        f2 = L::select(nearer, f1, L::select(second, dist, f2));
        if matches!(cp.returns, CellularReturn::Cell) {
            cell_value = L::select(nearer, h.unit::<L>(hh), cell_value);
        }
        f1 = L::select(nearer, dist, f1);
    }
    if matches!(cp.metric, Metric::Euclidean) {
        f1 = L::sqrt(f1);
        f2 = L::sqrt(f2);
    }
    let k = L::splat(cp.inv_bound);
    let one = L::splat(1.0);
    match cp.returns {
        CellularReturn::F1 => L::min(f1 * k, one),
        CellularReturn::F2 => L::min(f2 * k, one),
        CellularReturn::F2MinusF1 => L::min((f2 - f1) * k, one),
        CellularReturn::Cell => cell_value,
    }
}
