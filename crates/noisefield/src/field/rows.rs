//! The grid fast path: lattice work shared along the rows of a grid.
//!
//! Along a grid row only the x coordinate changes. The value, perlin and cellular kernels are
//! written so that axis 0 enters last (see [`crate::lattice::blend`], [`crate::perlin::eval`],
//! [`crate::cellular::feature_outer`]): everything they compute from the outer axes and from
//! the hashes of an *x-line* (the corners or neighbour cells of one x cell) is a number that
//! depends only on the row and the x cell. So a grid fill, per octave:
//!
//! 1. splits the x coordinates once for the whole fill (they are the same on every row): the
//!    f32 fraction, the curve weight, and the x cell as an index from the lowest cell;
//! 2. per row, splits the outer coordinates once and builds a **row table**, one entry per x
//!    cell the row touches: value: the outer blend `A` of the x-line ([`value::line`]); perlin:
//!    `P` and `Q` ([`perlin::line`]); cellular: per outer neighbour, the axis-0 jitter `t`, the
//!    metric over the outer axes, and the cell value ([`cellular::feature_outer`]);
//! 3. per batch of `L::N` samples, reads the table entries of each lane's cell with one
//!    `vpermps` per table (a window of `N` entries when the batch spans fewer than `N` cells, a
//!    per-lane gather otherwise) and finishes the kernel: value one blend, perlin two
//!    multiply-adds and a blend, cellular 3^D distance updates.
//!
//! Every number is computed by the same function, from the same inputs, as on the per-point
//! path ([`super::eval_octave`]), only once instead of once per sample; the output is the same
//! to the bit (`tests/backends.rs` compares grid fills with point fills of the same
//! coordinates, and every backend with the scalar one).
//!
//! An octave takes the fast path when `|step_x * frequency| <= 1` (at most one x cell per
//! sample, so a row table is never longer than the row) and every x coordinate splits; other
//! octaves of the same fill (the fine octaves of an fBm, say) use the per-point path batch by
//! batch. A row whose outer coordinates cannot be split (beyond 2^52 cells) is filled by the
//! per-point path, which gives NaN there. Gradients, warps and the other kinds always use the
//! per-point path.
//!
//! Cost per sample and fast octave (2D, AVX2, 8 lanes): value about 10 instructions per 8
//! samples, perlin about 16, cellular about 100 (9 neighbours); plus, per row and x cell,
//! `2^(D-1)` (value, perlin) or `3^(D-1)` (cellular) hash steps and the outer blends.

use super::{Field, KernelPlan, Octave, Words, clamp, eval_octave, split, to_range, words};
use crate::cellular::{self, Nearest};
use crate::fractal::Acc;
use crate::grid::Grid;
use crate::hash::{Cell, Hasher, LatticeHash};
use crate::interp;
use crate::lanes::{Lane, Scalar};
use crate::lattice::{Axis, blend_x};
use crate::perlin;
use crate::recipe::CellularReturn;
use crate::value;

/// The x axis of one octave, split once for the whole fill. Per-lane vectors hold
/// `batches * N` entries; lanes past the end of the row repeat its last sample.
struct XAxis {
    /// Fraction in the cell.
    frac: Vec<f32>,
    /// Curve weight of the fraction (value, perlin).
    s: Vec<f32>,
    /// Per lane: the x cell's index in the row table, from the batch's window start when the
    /// batch has a window, else from the table start.
    lane: Vec<u32>,
    /// Per batch: the window start, when the batch's cells span fewer than `N` entries.
    window: Vec<Option<u32>>,
    /// The x cell of table entry 0 (value, perlin: the lowest cell; cellular: one below).
    first: i64,
    /// Table entries per row: the x-lines from `first` to one past the highest cell.
    lines: usize,
}

/// How one octave is filled.
enum Plan {
    /// Per point ([`super::eval_octave`]).
    General,
    /// From row tables.
    Fast(XAxis),
}

/// One octave's row tables (reused from row to row).
#[derive(Default)]
struct Tables {
    /// Value: `A`; perlin: `P`.
    a: Vec<f32>,
    /// Perlin: `Q`.
    b: Vec<f32>,
    /// Cellular, per outer neighbour `j` at `[j * stride + k]`: axis-0 jitter, outer metric,
    /// cell value.
    t: Vec<f32>,
    o: Vec<f32>,
    v: Vec<f32>,
    stride: usize,
}

/// Whether a layer's kernel has a row form.
fn has_rows(k: &KernelPlan) -> bool {
    matches!(
        k,
        KernelPlan::Value(_) | KernelPlan::Perlin { .. } | KernelPlan::Cellular(_)
    )
}

/// Fill `out` with the grid by row tables. Returns `false`, having written nothing, when no
/// octave can use them (the caller then fills per point).
#[inline(always)]
pub(super) fn fill<L: Lane, const D: usize>(f: &Field, grid: &Grid, out: &mut [f32]) -> bool {
    let l = &f.main;
    if f.warp.is_some() || !has_rows(&l.kernel) {
        return false;
    }
    let shape = grid.shape();
    let n0 = shape[0];
    if n0 == 0 || out.is_empty() {
        return false;
    }
    let xs: Vec<f64> = (0..n0).map(|i| grid.coord(0, i)).collect();
    let plans: Vec<Plan> = l
        .octaves
        .iter()
        .map(|o| x_axis::<L>(&l.kernel, o, &xs, grid.step()[0]))
        .collect();
    if plans.iter().all(|p| matches!(p, Plan::General)) {
        return false;
    }
    let mut tables: Vec<Tables> = plans.iter().map(|_| Tables::default()).collect();
    let rows = out.len() / n0;
    let mut pts = L::scratch([0.0f64; D]);
    let zero = L::splat(0.0);
    let (lo, hi) = f.range();
    for r in 0..rows {
        let mut x = [0.0f64; D];
        let mut rest = r;
        for a in 1..D {
            x[a] = grid.coord(a, rest % shape[a]);
            rest /= shape[a];
        }
        let row = &mut out[r * n0..(r + 1) * n0];
        let mut ok = true;
        for ((o, p), t) in l.octaves.iter().zip(&plans).zip(tables.iter_mut()) {
            if let Plan::Fast(xa) = p {
                ok &= match &o.hasher {
                    Hasher::Prime(h) => build::<_, D>(&l.kernel, o, h, &x, xa, t),
                    Hasher::Table(h) => build::<_, D>(&l.kernel, o, h.as_ref(), &x, xa, t),
                };
            }
        }
        if !ok {
            // An outer coordinate beyond the lattice: the per-point path (NaN).
            f.fill_row::<L, D>(&xs, x, row);
            continue;
        }
        for (b, chunk) in row.chunks_mut(L::N).enumerate() {
            let mut nan = L::scratch(false);
            if plans.iter().any(|p| matches!(p, Plan::General)) {
                for (i, p) in pts.as_mut().iter_mut().enumerate() {
                    x[0] = xs[(b * L::N + i).min(n0 - 1)];
                    *p = x;
                }
            }
            let mut acc = Acc::<L, D>::new();
            for ((o, p), t) in l.octaves.iter().zip(&plans).zip(&tables) {
                let v = match p {
                    Plan::Fast(xa) => octave::<L, D>(&l.kernel, xa, t, b),
                    Plan::General => eval_octave::<L, D, false>(&l.kernel, o, &pts, &mut nan).0,
                };
                acc.add::<false>(&l.fractal, l.kind_native, o.amp, v, [zero; D]);
            }
            let (v, _) = acc.finish::<false>(&l.fractal);
            // As `Field::eval_batch`: range, then the clamp of the last rounding.
            let (v, _) = to_range::<L, D, false>(l.fractal.native, f.recipe.range, v, [zero; D]);
            let v = if l.fractal.unbounded {
                v
            } else {
                clamp::<L>(v, lo, hi)
            };
            let mut vs = L::scratch(0.0f32);
            L::store(v, vs.as_mut());
            for (i, c) in chunk.iter_mut().enumerate() {
                *c = if nan.as_ref()[i] {
                    f32::NAN
                } else {
                    vs.as_ref()[i]
                };
            }
        }
    }
    true
}

/// Split the x coordinates of one octave for the whole fill, or `General` when the octave has
/// more than one cell per sample or a coordinate does not split.
fn x_axis<L: Lane>(kernel: &KernelPlan, o: &Octave, xs: &[f64], step: f64) -> Plan {
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !((step * o.freq).abs() <= 1.0) {
        return Plan::General;
    }
    let n0 = xs.len();
    let batches = n0.div_ceil(L::N);
    let mut cells = Vec::with_capacity(batches * L::N);
    let mut frac = Vec::with_capacity(batches * L::N);
    for i in 0..batches * L::N {
        // The same f64 product and split as `eval_octave`.
        match split(xs[i.min(n0 - 1)] * o.freq) {
            Some((c, f)) => {
                cells.push(c);
                frac.push(f);
            }
            None => return Plan::General,
        }
    }
    let lowest = *cells.iter().min().expect("a non-empty row");
    let highest = *cells.iter().max().expect("a non-empty row");
    let (first, lines) = match kernel {
        // x-lines lowest ..= highest + 1.
        KernelPlan::Value(_) | KernelPlan::Perlin { .. } => (lowest, highest - lowest + 2),
        // neighbour cells lowest - 1 ..= highest + 1.
        _ => (lowest - 1, highest - lowest + 3),
    };
    let s = match kernel {
        KernelPlan::Value(c) | KernelPlan::Perlin { interp: c, .. } => frac
            .iter()
            .map(|&t| interp::curve::<Scalar>(*c, t).0)
            .collect(),
        _ => Vec::new(),
    };
    // Index of each lane's own cell in the table: value/perlin read entries `k` and `k + 1`,
    // cellular `k - 1 ..= k + 1` stored from `k` (the table starts one cell lower).
    let mut lane = vec![0u32; batches * L::N];
    let mut window = Vec::with_capacity(batches);
    for b in 0..batches {
        let idx = &cells[b * L::N..(b + 1) * L::N];
        let lo = *idx.iter().min().expect("N >= 1") - lowest;
        let hi = *idx.iter().max().expect("N >= 1") - lowest;
        let base = if ((hi - lo) as usize) < L::N { lo } else { 0 };
        window.push((((hi - lo) as usize) < L::N).then_some(base as u32));
        for (i, &c) in idx.iter().enumerate() {
            lane[b * L::N + i] = (c - lowest - base) as u32;
        }
    }
    Plan::Fast(XAxis {
        frac,
        s,
        lane,
        window,
        first,
        lines: lines as usize,
    })
}

/// The outer axes of a row for one octave, split as `eval_octave` splits them (axis 0 is left
/// empty), with their curve weights; `None` when a coordinate does not split.
#[allow(clippy::type_complexity)]
fn outer<const D: usize>(
    kernel: &KernelPlan,
    o: &Octave,
    x: &[f64; D],
    wm: Words,
) -> Option<([Axis<Scalar>; D], [f32; D], [f32; D])> {
    let empty = Cell { lo: 0, hi: 0 };
    let mut p = [Axis::<Scalar> {
        frac: 0.0,
        cells: [empty; 3],
    }; D];
    let mut s = [0.0f32; D];
    let mut ds = [0.0f32; D];
    for a in 1..D {
        let (c, fr) = split(x[a] * o.freq)?;
        p[a].frac = fr;
        for k in 0..3 {
            p[a].cells[k] = words(c + k as i64 - 1, o.period[a], wm);
        }
        if let KernelPlan::Value(cv) | KernelPlan::Perlin { interp: cv, .. } = kernel {
            (s[a], ds[a]) = interp::curve::<Scalar>(*cv, fr);
        }
    }
    Some((p, s, ds))
}

/// Build one octave's row table for the row with outer coordinates `x[1..]`. `false` when an
/// outer coordinate does not split.
fn build<H: LatticeHash, const D: usize>(
    kernel: &KernelPlan,
    o: &Octave,
    h: &H,
    x: &[f64; D],
    xa: &XAxis,
    t: &mut Tables,
) -> bool {
    let wm = match &o.hasher {
        Hasher::Table(th) => Words::Table(th.size()),
        Hasher::Prime(_) => Words::Prime,
    };
    let Some((p, s, ds)) = outer::<D>(kernel, o, x, wm) else {
        return false;
    };
    // Room for a window of N entries starting at the last entry, whatever N is.
    const PAD: usize = 18;
    let xw = |k: usize| words(xa.first + k as i64, o.period[0], wm);
    match kernel {
        KernelPlan::Value(_) | KernelPlan::Perlin { .. } => {
            // Hash prefixes of the x-line corners: outer axes, outermost first, as
            // `corner_hashes` builds them; corner m has offset (m >> (a - 1)) & 1 on axis a.
            let mut pre = [0u32; 8];
            for (m, pm) in pre.iter_mut().enumerate().take(1 << (D - 1)) {
                let mut hh = h.start::<Scalar>();
                for a in (1..D).rev() {
                    hh = h.step::<Scalar>(hh, p[a].cell(((m >> (a - 1)) & 1) as i32));
                }
                *pm = hh;
            }
            t.a.clear();
            t.b.clear();
            for k in 0..xa.lines {
                let w = xw(k);
                let mut hs = [0u32; 8];
                for m in 0..(1 << (D - 1)) {
                    hs[m] = h.step::<Scalar>(pre[m], w);
                }
                match kernel {
                    KernelPlan::Value(_) => t.a.push(value::line::<Scalar, H, D>(h, &hs, &s)),
                    KernelPlan::Perlin { grads, .. } => {
                        let ((pv, _), (qv, _)) =
                            perlin::line::<Scalar, H, D, false>(grads, h, &hs, &p, &s, &ds);
                        t.a.push(pv);
                        t.b.push(qv);
                    }
                    _ => unreachable!(),
                }
            }
            t.a.resize(xa.lines + PAD, 0.0);
            if matches!(kernel, KernelPlan::Perlin { .. }) {
                t.b.resize(xa.lines + PAD, 0.0);
            }
        }
        KernelPlan::Cellular(cp) => {
            let combos = 3usize.pow(D as u32 - 1);
            let stride = xa.lines + PAD;
            t.stride = stride;
            for buf in [&mut t.t, &mut t.o, &mut t.v] {
                buf.clear();
                buf.resize(combos * stride, 0.0);
            }
            for j in 0..combos {
                // Outer offsets of neighbour j, axis 1 fastest (as `cellular::eval` counts).
                let mut off = [0i32; D];
                let mut rest = j;
                for oa in off.iter_mut().skip(1) {
                    *oa = (rest % 3) as i32 - 1;
                    rest /= 3;
                }
                let mut pre = h.start::<Scalar>();
                for a in (1..D).rev() {
                    pre = h.step::<Scalar>(pre, p[a].cell(off[a]));
                }
                for k in 0..xa.lines {
                    let hh = h.step::<Scalar>(pre, xw(k));
                    let (tj, oj) = cellular::feature_outer::<Scalar, H, D>(cp, h, hh, &off, &p);
                    t.t[j * stride + k] = tj;
                    t.o[j * stride + k] = oj;
                    if matches!(cp.returns, CellularReturn::Cell) {
                        t.v[j * stride + k] = h.unit::<Scalar>(hh);
                    }
                }
            }
        }
        _ => unreachable!("only kernels with a row form get row tables"),
    }
    true
}

/// The table entries `table[cell + shift]` of every lane of batch `b`.
#[inline(always)]
fn look<L: Lane>(table: &[f32], xa: &XAxis, b: usize, lane: L::U, shift: usize) -> L::F {
    match xa.window[b] {
        Some(w) => {
            let w = w as usize + shift;
            L::gather_f(&table[w..w + L::N], lane)
        }
        None => L::gather_f(&table[shift..], lane),
    }
}

/// One fast octave over batch `b`: the kernel finished from the row tables (the same
/// operations, in the same order, as the kernel's per-point `eval` after its x-lines).
#[inline(always)]
fn octave<L: Lane, const D: usize>(kernel: &KernelPlan, xa: &XAxis, t: &Tables, b: usize) -> L::F {
    let i0 = b * L::N;
    let zero = L::splat(0.0);
    let fx = L::load(&xa.frac[i0..]);
    let lane = L::load_u(&xa.lane[i0..]);
    match kernel {
        KernelPlan::Value(_) => {
            let s = L::load(&xa.s[i0..]);
            let a0 = look::<L>(&t.a, xa, b, lane, 0);
            let a1 = look::<L>(&t.a, xa, b, lane, 1);
            blend_x::<L, D, false>((a0, [zero; D]), (a1, [zero; D]), s, zero).0
        }
        KernelPlan::Perlin { scale, .. } => {
            let s = L::load(&xa.s[i0..]);
            let p0 = look::<L>(&t.a, xa, b, lane, 0);
            let q0 = look::<L>(&t.b, xa, b, lane, 0);
            let p1 = look::<L>(&t.a, xa, b, lane, 1);
            let q1 = look::<L>(&t.b, xa, b, lane, 1);
            let n0 = perlin::at::<L, D, false>((p0, [zero; D]), (q0, [zero; D]), fx);
            let n1 =
                perlin::at::<L, D, false>((p1, [zero; D]), (q1, [zero; D]), fx - L::splat(1.0));
            blend_x::<L, D, false>(n0, n1, s, zero).0 * L::splat(*scale)
        }
        KernelPlan::Cellular(cp) => {
            let mut near = Nearest::<L>::new();
            for j in 0..3usize.pow(D as u32 - 1) {
                let row = j * t.stride;
                for off0 in -1i32..=1 {
                    let sh = (off0 + 1) as usize;
                    let tj = look::<L>(&t.t[row..], xa, b, lane, sh);
                    let oj = look::<L>(&t.o[row..], xa, b, lane, sh);
                    let dist = cellular::combine::<L>(
                        cp.metric,
                        oj,
                        cellular::feature_x::<L>(off0, tj) - fx,
                    );
                    let value = if matches!(cp.returns, CellularReturn::Cell) {
                        look::<L>(&t.v[row..], xa, b, lane, sh)
                    } else {
                        zero
                    };
                    near.insert(cp, dist, value);
                }
            }
            near.finish(cp)
        }
        _ => unreachable!("only kernels with a row form get row tables"),
    }
}
