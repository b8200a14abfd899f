//! The grid fast path: lattice work shared along the rows of a grid.
//!
//! Along a grid row only the x coordinate changes. The value, perlin and cellular kernels are
//! written so that axis 0 enters last (see [`crate::lattice::blend`], [`crate::kinds::perlin::eval`],
//! [`crate::kinds::cellular::feature_outer`]): everything they compute from the outer axes and from
//! the hashes of an *x-line* (the corners or neighbour cells of one x cell) is a number that
//! depends only on the row and the x cell. So a grid fill, per octave:
//!
//! 1. splits the x coordinates once for the whole fill (they are the same on every row): the
//!    f32 fraction, the curve weight, and the x cell as an index from the lowest cell;
//! 2. per row, splits the outer coordinates once and builds a **row table**, one entry per x
//!    cell the row touches: value: the outer blend `A` of the x-line ([`value::line`]); perlin:
//!    `P` and `Q` ([`perlin::line`]); cellular: per outer neighbour, the axis-0 jitter `t`, the
//!    metric over the outer axes, and the cell value ([`cellular::feature_outer`]). The x-line
//!    corners' hashes and lattice values or gradients (value, perlin) and the neighbours'
//!    feature points (cellular) depend only on the cells, so they are kept from row to row
//!    while the row's outer cells stay the same ([`value::line_values`],
//!    [`perlin::line_gradients`], [`cellular::feature_point`]), and a row redoes only the
//!    blends or the outer metric;
//! 3. per batch of `L::N` samples, reads the table entries of each lane's cell with `vpermps`
//!    (`i8x16.swizzle` on simd128: [`Lane::window_f`]) from a window of `N`, `2N` or `4N`
//!    entries (one, two or four permutes; a per-lane gather when the batch spans more cells;
//!    the common window of `N` has its own copy of the batch code with the length a constant)
//!    and finishes the kernel: value one blend, perlin two multiply-adds and a blend, cellular
//!    up to 3^D distance updates (the outer neighbours in an order of their own, and none of
//!    those whose distances are all at least the one the return needs: [`cellular_bounds`]).
//!
//! Every number is computed by the same function, from the same inputs, as on the per-point
//! path ([`super::eval_octave`]), only once instead of once per sample; the output is the same
//! to the bit (`tests/rows.rs` compares grid fills with point fills of the same coordinates,
//! which never use row tables, on every backend).
//!
//! **Simplex** rows share the skew ([`simplex_batch`]). The skewed split
//! ([`simplex::skewed_split`]) skews the integer cells exactly, `j S = j c_0 + j (c_1 + ...)`:
//! the first part is split into `n_0 2^25 + t_0` once per fill (per x sample), the second once
//! per row, and a batch adds them in 32-bit words, then finishes the float32 fractions and
//! runs [`simplex::eval`]. The corner gradients of the last cell are kept from batch to batch
//! in a [`RowCache`] (cells told apart by their low words, exact within a row; emptied at each
//! row's start). Only on SIMD backends, for octaves that do not tile and for table sizes that
//! are powers of two. Octaves whose batches span more than `ROW_CACHE_SPAN` x cells (fine fBm
//! octaves) hash every batch's vertices lane by lane ([`simplex::vertex_hashes`]), with the
//! cells' high words scrambled once per batch where the batch's bounds show them the same on
//! every lane ([`uniform_hi`]).
//!
//! An octave takes the fast path when `|step_x * frequency| <= 3` (at most 3 x cells per
//! sample, so a row table is at most 3 times as long as the row) and every x coordinate splits; other
//! octaves of the same fill (the fine octaves of an fBm, say) use the per-point path batch by
//! batch. A row whose outer coordinates cannot be split (beyond 2^52 cells) is filled by the
//! per-point path, which gives NaN there. Value's and perlin's gradient grids take the same
//! tables with their gradients beside them ([`fill_gradient`]; not in WebAssembly builds);
//! simplex gradients, warps and the other kinds always use the per-point path.
//!
//! Cost, measured with callgrind at frequency 0.01 (AVX2 instructions per sample, whole fills:
//! `examples/count_fill WORKLOAD avx2 REPS SHAPE`, reps 3 minus reps 1, at 1024 x 1024 or
//! 128^3): value 2D 4.3, perlin 2D 6.5, cellular 2D 17.3 (3D 46.4), 8-octave perlin fBm 111, perlin 3D
//! 10.8, simplex 2D 20.4 (512 x 512) (the per-point perlin 2D path: about 190). Per row and x
//! cell add the outer blends (value, perlin) or the `3^(D-1)` outer metrics (cellular), and
//! the `2^(D-1)` or `3^(D-1)` hash steps only where the outer cells change, on `N` lanes.

use super::{Field, eval_octave, store_lanes};
use crate::fractal::Acc;
use crate::grid::Grid;
use crate::hash::{Cell, Hasher, LatticeHash, PrimeHash};
use crate::interp;
use crate::kinds::cellular::{self, Nearest};
use crate::kinds::perlin::{self, Perlin};
use crate::kinds::simplex::{self, Corners, Simplex, SimplexOctave, SimplexPlan};
use crate::kinds::value::{self, Value};
use crate::kinds::{Octave, RowForm, words_mode};
use crate::lanes::clamp;
use crate::lanes::{Lane, LaneJob, Scalar};
use crate::lattice::Gradients;
use crate::lattice::{Axis, Words, blend_x, neighbour_words, split, words};
use crate::recipe::{CellularReturn, FractalKind};
use std::cell::RefCell;

/// The x axis of one octave, split once for the whole fill. Per-lane vectors hold
/// `batches * N` entries; lanes past the end of the row repeat its last sample.
struct XAxis<L: Lane> {
    /// Per batch of `L::N` samples, what the finishing step reads (one record, so a batch
    /// costs one bounds check and its loads are plain vector loads).
    batches: Vec<XBatch<L>>,
    /// The x cell of table entry 0 (value, perlin: the lowest cell; cellular: one below).
    first: i64,
    /// Table entries per row: the x-lines from `first` to one past the highest cell.
    lines: usize,
    /// Per batch the curve's slope at the fraction (value, perlin), for gradient fills only
    /// ([`fill_gradient`]; empty otherwise).
    ds: Vec<L::F>,
}

/// One batch of an octave's x axis.
#[derive(Clone, Copy)]
struct XBatch<L: Lane> {
    /// Fraction in the cell.
    frac: L::F,
    /// Curve weight of the fraction (value, perlin; 0 for cellular).
    s: L::F,
    /// Per lane: the x cell's index in the row table, from the batch's window start when the
    /// batch has a window, else from the table start.
    lane: L::U,
    /// The window start and length (`N`, `2N` or `4N` entries: one, two or four `vpermps` per
    /// lookup), when the batch's cells fit one; a length of [`GATHER`] for a per-lane gather.
    /// (Two plain numbers rather than an `Option`: the batch loop tests the length alone, the
    /// common `N` first with one comparison, `length <= N`.)
    win: (u32, u32),
}

/// [`XBatch::win`]'s length for a batch without a window (a per-lane gather).
const GATHER: u32 = u32::MAX;

/// How one octave is filled.
enum Plan<L: Lane> {
    /// Per point ([`super::eval_octave`]).
    General,
    /// From row tables.
    Fast(XAxis<L>),
    /// Simplex, batch by batch without the per-point driver ([`simplex_batch`]).
    Simplex(SimplexX<L>),
}

/// The x axis of a simplex octave, split once for the whole fill: per batch what
/// [`simplex::skewed_split`] computes from axis 0 alone (see [`simplex_batch`]).
struct SimplexX<L: Lane> {
    batches: Vec<SimplexXBatch<L>>,
    /// The octave's skew.
    octave: SimplexOctave,
    /// Whether batches mostly lie in one or two skewed cells, so that the corner gradients
    /// are worth keeping from batch to batch ([`RowCache`]); else every batch hashes.
    cached: bool,
    /// A tiling octave's periods and skew ([`RowTiling`]; boxed, as it is large and rare).
    tiling: Option<Box<RowTiling>>,
}

/// A tiling octave in the row form. Each axis' cell `c_a` of the split is reduced modulo the
/// octave's period first, `c'_a = c_a mod P_a` (axis 0 once per fill, the outer axes once per
/// row). That moves the cell sum by `sum m_a P_a`, whose skew `j sum(m_a P_a) / g` is whole
/// (`g` divides every period), so the skew's fraction `r` and with it every float32 step of
/// [`simplex::skewed_split`] are unchanged, and the skewed cell moves by a vector of the period
/// lattice ([`simplex::PeriodBox`]): the reduced cell has the same representative. All the
/// numbers are then small and non-negative (`k_a < (1 + D c) max(P) + 4 < 2^28`), so the high
/// words are 0. A cell whose corners are all their own representatives (every cell not within
/// about two cells of the period box's faces) hashes as an untiled one; the others reduce
/// their corners ([`simplex::canonical_corner_hashes`], [`simplex::reduced_corner_hashes`]).
#[derive(Clone)]
struct RowTiling {
    /// The skew `j / g` and the octave's periods.
    j: u64,
    g: u64,
    period: [u64; 4],
    wrap: simplex::PeriodBox,
    /// The face test and the face batches' corner reduction on 32-bit lanes, where their
    /// numbers fit.
    lanes: Option<LaneCorners>,
    /// The octave's hash, for the face batches ([`TiledEdgeJob`]), which are compiled once for
    /// both hash modes.
    hasher: Hasher,
}

/// [`simplex::PeriodBox::holds`] and [`simplex::canonical_corner_hashes`] of every lane's
/// reduced cell `k` ([`RowTiling`]) in 32-bit lane arithmetic: which batches are at the period
/// box's faces, and their corners' hashes. The hashes' cost: per corner and axis about 14 lane
/// operations and one hash step; with the kernel, about 750 AVX2 instructions per simplex 2D
/// face batch (callgrind), against about 2,060 through the f64 reduction on half-width lanes
/// ([`simplex::PeriodBox`]), which serves the periods past this one's range (past about 28,000
/// cells for equal periods in 2D, where `3 P den` reaches 2^32).
///
/// With `S = sum(k)`, `N_a(k) = k_a den - j S` and `M_a = P_a den`, [`simplex::canonical_cell`]
/// wraps `N_a` into `[0, M_a)` by `m_a = floor(N_a / M_a)` and the representative is `k - T(m)`,
/// `T_a(m) = m_a P_a + sum_b m_b q_b`, `q_b = j P_b / g` (whole: `g` divides every period). Here
/// `X_a = N_a + M_a` of each corner `k + e` (`N_a(k) + e_a den - j |e|`) is formed in wrapping
/// 32-bit arithmetic; where `[0, 3 M_a)` holds it on every lane, `N_a` lies in `[-M_a, 2 M_a)`
/// and `m_a` is -1, 0 or 1 by two comparisons. The bounds [`LaneCorners::new`] checks make that
/// test exact: the true `X_a` lies in `[M_a - j D (k_max + 1), M_a + (k_max + 1) den]`, below
/// 2^32, and a negative one wraps to at least `3 M_a`. A lane outside it sends the batch to
/// the f64 reduction; with periods of 3 cells or more none is, as the corners of the row
/// split's cells lie within 2.001 cells of the box ([`inside_period`]), `2.001 den <= M_a`.
///
/// The cell's corners are all their own representatives when `N_a(k) >= (D - 1) j` and
/// `N_a(k) + den - j < M_a` on every axis ([`simplex::PeriodBox::holds`]), that is when
/// `M_a + (D - 1) j <= X_a(k) < 2 M_a - den + j`, a range inside `[0, 3 M_a)`, so a wrapped
/// negative `X_a` fails it too.
#[derive(Clone, Copy)]
struct LaneCorners {
    j: u32,
    den: u32,
    modulus: [u32; 4],
    period: [u32; 4],
    shift: [u32; 4],
}

impl LaneCorners {
    /// The tests of an octave with skew `j / g` and `D = period.len()` periods, where their
    /// numbers fit (see the type).
    fn new(j: u64, g: u64, period: &[u64]) -> Option<LaneCorners> {
        let d = period.len() as u128;
        let (j, g) = (j as u128, g as u128);
        let den = g + d * j;
        let pmax = period.iter().copied().max()? as u128;
        let psum: u128 = period.iter().map(|&p| p as u128).sum();
        // The largest reduced cell: c'_a < P_a, n <= j sum(P) / g, carry + o_a <= 4. A corner
        // of a reduced cell is at most `k_max + 1` on every axis.
        let kmax = pmax + (j * psum).div_ceil(g) + 4;
        let (mmax, low) = (pmax * den, j * d * (kmax + 1));
        if 3 * mmax >= 1 << 32 || mmax + (kmax + 1) * den >= 1 << 32 || low + 2 * mmax > 1 << 32 {
            return None;
        }
        let mut c = LaneCorners {
            j: j as u32,
            den: den as u32,
            modulus: [0; 4],
            period: [0; 4],
            shift: [0; 4],
        };
        for (a, &p) in period.iter().enumerate() {
            let p = p as u128;
            c.modulus[a] = (p * den) as u32;
            c.period[a] = p as u32;
            c.shift[a] = (j * p / g) as u32;
        }
        Some(c)
    }

    /// The hashes of the reduced corners of every lane's cell `k` (corner `c` has `e_a = (c >>
    /// a) & 1`), hashed innermost axis first as [`simplex::canonical_corner_hashes`] hashes
    /// them; `None` where a lane is outside the exact range (see the type). The table hash's
    /// size must be a power of two (the row form's condition).
    #[inline(always)]
    fn corner_hashes<L: Lane, H: LatticeHash, const D: usize>(
        &self,
        h: &H,
        k: &[L::U; D],
        wm: Words,
    ) -> Option<[L::U; 16]> {
        let mask = match wm {
            Words::Prime => None,
            Words::Table(m) => Some(L::splat_u(m - 1)),
        };
        let zero = L::splat_u(0);
        let base = self.base_x::<L, D>(k);
        let mut out = [zero; 16];
        let mut ok = true;
        for (c, o) in out.iter_mut().enumerate().take(1 << D) {
            let ones = (c as u32).count_ones();
            // Per axis `k_a + e_a - m_a P_a`, and the shift all axes share, `-sum_b m_b q_b`.
            let mut own = [zero; D];
            let mut common = zero;
            for a in 0..D {
                let ea = ((c >> a) & 1) as u32;
                let step = (ea * self.den).wrapping_sub(ones * self.j);
                let x = L::add_u(base[a], L::splat_u(step));
                let m = self.modulus[a];
                ok &= L::all(L::ge_u(L::splat_u(3 * m - 1), x));
                let below = L::ge_u(L::splat_u(m - 1), x); // m_a = -1
                let above = L::ge_u(x, L::splat_u(2 * m)); // m_a = 1
                let (p, q) = (L::splat_u(self.period[a]), L::splat_u(self.shift[a]));
                let ka = L::add_u(k[a], L::splat_u(ea));
                own[a] = L::sub_u(
                    L::add_u(ka, L::select_u(below, p, zero)),
                    L::select_u(above, p, zero),
                );
                common = L::sub_u(
                    L::add_u(common, L::select_u(below, q, zero)),
                    L::select_u(above, q, zero),
                );
            }
            let mut s = h.start::<L>();
            for a in (0..D).rev() {
                let r = L::add_u(own[a], common);
                s = match mask {
                    None => h.step_hi::<L>(s, r, 0),
                    Some(mk) => h.step::<L>(
                        s,
                        Cell {
                            lo: r & mk,
                            hi: zero,
                        },
                    ),
                };
            }
            *o = s;
        }
        ok.then_some(out)
    }

    /// `X_a = k_a den + M_a - j S` of every lane's cell `k` (its base corner), per axis.
    #[inline(always)]
    fn base_x<L: Lane, const D: usize>(&self, k: &[L::U; D]) -> [L::U; D] {
        let mut sum = k[0];
        for &ka in k.iter().skip(1) {
            sum = L::add_u(sum, ka);
        }
        let js = L::mul_u(L::splat_u(self.j), sum);
        let mut x = [L::splat_u(0); D];
        for (a, xa) in x.iter_mut().enumerate() {
            let kd = L::mul_u(k[a], L::splat_u(self.den));
            *xa = L::sub_u(L::add_u(kd, L::splat_u(self.modulus[a])), js);
        }
        x
    }

    /// Whether every corner of every lane's cell `k` is its own representative (see the type).
    #[inline(always)]
    fn holds<L: Lane, const D: usize>(&self, k: &[L::U; D]) -> bool {
        let x = self.base_x::<L, D>(k);
        let low = (D as u32 - 1) * self.j;
        let mut ok = true;
        for (&xa, &m) in x.iter().zip(&self.modulus) {
            let lowest = L::splat_u(m + low);
            let highest = L::splat_u(2 * m - self.den + self.j - 1);
            ok &= L::all(L::and_m(L::ge_u(xa, lowest), L::ge_u(highest, xa)));
        }
        ok
    }
}

/// Whether tiling octaves take the row form. Not in WebAssembly builds: there every copy of
/// the row code is download size, and the tiling rows' copies would add about 250 KB gzipped
/// to the npm package (past its size limit, `js/test/package.test.js`), so tiling simplex
/// grids take the per-point path there, as point fills do everywhere (the same bits, 5-10x
/// slower than the rows).
const TILED_ROWS: bool = !cfg!(target_arch = "wasm32");

/// Whether simplex grids on the scalar lanes take the row form. Not in WebAssembly builds,
/// where the scalar lanes are the fallback for engines without SIMD (`simd::set_simd128`) and
/// every copy of the row code is download size: there simplex grids on the scalar lanes are
/// filled per point (the same bits, 3-6% slower with `field::COMPACT_SCALAR`'s kernels;
/// docs/PERFORMANCE.md, "JavaScript package size"). The table kinds' scalar rows stay: without
/// them value, perlin and cellular grids took 4 to 17 times as long.
const SCALAR_SIMPLEX_ROWS: bool = !cfg!(target_arch = "wasm32");

/// Whether the scalar lanes' row builds have their own loops for the prime hash's runs of x
/// cells ([`PrimeRun`]). Not in WebAssembly builds, for the same reason as
/// [`SCALAR_SIMPLEX_ROWS`]: there the scalar lanes hash every row's cells through
/// [`AnyCells`] (the same bits).
const SCALAR_PRIME_RUNS: bool = !cfg!(target_arch = "wasm32");

/// Whether this lane type skips the simplex rows ([`SCALAR_SIMPLEX_ROWS`]).
const fn no_simplex_rows<L: Lane>() -> bool {
    !SCALAR_SIMPLEX_ROWS && L::N == 1
}

/// Tiling octaves take the row form up to this period (and so skew denominator) on every
/// axis: the skew parts `t 2^24` stay below 2^48 and every sum of two parts below 2^32.
const ROW_TILING_MAX_PERIOD: u64 = 1 << 24;

/// The reduced cell `c'` (see [`RowTiling`]) of an axis whose cells' corners surely are their
/// own representatives: the corners of the skewed cell of a point `u` lie within
/// `(1 + eps)(1 + D j / den) < 2.001` of it on every axis in the unskewed space (each corner is
/// at most one cell, plus the float32 rounding of the split, from the skewed point, and the
/// unskew adds `j / den` times their sum), so `c'_a` in `[3, P_a - 4]` keeps them all in
/// `[0, P_a)`.
fn inside_period(c: i64, period: u64) -> bool {
    c >= 3 && c + 4 <= period as i64
}

/// One batch of a simplex octave's x axis: with `(c_0, f_0)` the split of `x * frequency` and
/// `j c_0 = n_0 2^25 + t_0` (the untiled skew, [`simplex::Skew`]).
#[derive(Clone, Copy)]
struct SimplexXBatch<L: Lane> {
    f0: L::F,
    t0: L::U,
    /// The low and high words of `c_0 + n_0` and of `n_0`.
    k0: [L::U; 2],
    n0: [L::U; 2],
    /// `c_0 + n_0` and `n_0` of the batch's first and last lanes (both are monotonic in x, so
    /// these bound every lane's; the last lane's is also the cell the row cache keeps).
    first: [i64; 2],
    last: [i64; 2],
    /// A tiling octave's skew, `j c'_0 = n_0 g + t_0` and `t_0 2^24 = e_0 g + s_0` (0
    /// untiled), and whether every lane's axis-0 cell is well inside the period
    /// ([`inside_period`]; untiled, `true`).
    e0: L::U,
    s0: L::U,
    inside: bool,
}

/// What a simplex octave's row adds to its x axis: with `(c_a, f_a)` the splits of the outer
/// axes, `S' = c_1 + ... + c_{D-1}` and `j S' = n' 2^25 + t'`.
#[derive(Clone, Copy, Default)]
struct SimplexRow {
    /// `(0 + f_1) + ... + f_{D-1}`.
    sigma: f32,
    f: [f32; 4],
    t: u32,
    /// A tiling octave's `t' 2^24 = e' g + s'` and whether every outer cell is well inside
    /// its period (see [`SimplexXBatch`]).
    e: u32,
    s: u32,
    inside: bool,
    /// Per axis the row's part of the skewed cell, `n'` on axis 0, `c_a + n'` on the outer
    /// axes, and its words.
    base64: [i64; 4],
    base: [[u32; 2]; 4],
}

/// One octave's row tables (reused from row to row).
#[derive(Default)]
struct Tables {
    /// Value: `A`; perlin: `P`.
    a: Vec<f32>,
    /// Perlin: `Q`.
    b: Vec<f32>,
    /// Gradient fills ([`fill_gradient`]): per outer axis `a = 1..D`, at `[a - 1]`, the
    /// derivative of `A` (value) or `P` (perlin) by the fraction on axis `a`, and of `Q`.
    ga: [Vec<f32>; 3],
    gb: [Vec<f32>; 3],
    /// Cellular's tables: the axis-0 jitter, the outer metric, the skip bound
    /// ([`cellular_bounds`]) and the cell value; in each, per outer neighbour in visiting order
    /// ([`cellular_order`]) its row at `[i * stride + k]`.
    cellular: [Vec<f32>; CELLULAR_TABLES],
    stride: usize,
    /// Simplex: the row's part of the skew.
    simplex: SimplexRow,
    /// Value, perlin: the x-line corners' values or gradients (see `build`), and the outer
    /// cells they belong to.
    corner: Vec<f32>,
    key: Option<CellKey>,
}

impl Tables {
    /// Make these tables a fresh octave's: every vector empty (its allocation kept) and no kept
    /// corners, so that nothing of an earlier fill, of this field or another, is read again.
    fn empty(&mut self) {
        for v in self.vectors() {
            v.clear();
        }
        // Every other field, by name: a new one fails to compile here until it is reset too.
        let Tables {
            stride,
            simplex,
            key,
            a: _,
            b: _,
            ga: _,
            gb: _,
            cellular: _,
            corner: _,
        } = self;
        (*stride, *simplex, *key) = (0, SimplexRow::default(), None);
    }

    /// The floats its vectors hold room for.
    fn capacity(&mut self) -> usize {
        self.vectors().map(|v| v.capacity()).sum()
    }

    /// Its vectors, every one.
    fn vectors(&mut self) -> impl Iterator<Item = &mut Vec<f32>> {
        let Tables {
            a,
            b,
            ga,
            gb,
            cellular,
            corner,
            stride: _,
            simplex: _,
            key: _,
        } = self;
        [a, b, corner]
            .into_iter()
            .chain(ga.iter_mut())
            .chain(gb.iter_mut())
            .chain(cellular.iter_mut())
    }
}

/// The most floats the spare [`Tables`] of a thread may hold room for together (1 MiB: the
/// tables of an 8-octave perlin fBm from frequency 0.01 over rows of about 16,000 samples); a
/// fill of wider rows frees its tables, their allocation being small against such a fill.
const SPARE_FLOATS: usize = 1 << 18;

std::thread_local! {
    /// The row tables of this thread's last fill, kept for the next. A small grid (a game's
    /// 16 x 16 chunk, a tile server's tile) takes some ten thousand instructions per octave;
    /// allocating and growing its octaves' tables in every fill would be 25 of an 8-octave
    /// fill's 46 allocations and 6% of its instructions (callgrind, 16^2 fBm-8 perlin).
    static SPARE: RefCell<Vec<Tables>> = const { RefCell::new(Vec::new()) };
}

/// One fill's row tables, one per octave: this thread's spare ones ([`SPARE`]) emptied, with
/// new ones for any octave beyond them, given back to the spares when the fill ends (on any
/// return). The tables are not moved: the vector of them is.
struct FillTables {
    tables: Vec<Tables>,
    octaves: usize,
}

impl FillTables {
    fn take(octaves: usize) -> FillTables {
        // `try_`: a thread that is ending, or a fill inside a fill, takes new tables.
        let mut tables = SPARE
            .try_with(|spare| spare.try_borrow_mut().map(|mut s| std::mem::take(&mut *s)))
            .ok()
            .and_then(Result::ok)
            .unwrap_or_default();
        for t in tables.iter_mut().take(octaves) {
            t.empty();
        }
        if tables.len() < octaves {
            tables.resize_with(octaves, Tables::default);
        }
        FillTables { tables, octaves }
    }
}

impl Drop for FillTables {
    fn drop(&mut self) {
        let mut tables = std::mem::take(&mut self.tables);
        if tables.iter_mut().map(Tables::capacity).sum::<usize>() > SPARE_FLOATS {
            return;
        }
        let _ = SPARE.try_with(|spare| {
            // Where a fill inside this one left its tables, the longer set stays.
            if let Ok(mut spare) = spare.try_borrow_mut()
                && spare.len() <= tables.len()
            {
                *spare = tables;
            }
        });
    }
}

impl std::ops::Deref for FillTables {
    type Target = [Tables];
    fn deref(&self) -> &[Tables] {
        &self.tables[..self.octaves]
    }
}

impl std::ops::DerefMut for FillTables {
    fn deref_mut(&mut self) -> &mut [Tables] {
        &mut self.tables[..self.octaves]
    }
}

/// The most x cells per sample for which an octave uses row tables: beyond it the tables grow
/// longer than the row and the per-point path is as fast. At 3, a batch of 8 samples spans at
/// most 22 cells, within a 32-entry window (4 `vpermps`).
const MAX_CELLS_PER_SAMPLE: f64 = 3.0;

/// Fill `out` with the grid by row tables. Returns `false`, having written nothing, when no
/// octave can use them (the caller then fills per point).
#[inline(always)]
pub(super) fn fill<L: Lane, const D: usize>(f: &Field, grid: &Grid, out: &mut [f32]) -> bool {
    let l = &f.main;
    let Some(form) = l.kernel.row_form() else {
        return false;
    };
    if no_simplex_rows::<L>() && matches!(form, RowForm::Simplex(_)) {
        return false;
    }
    if f.warp.is_some() {
        return false;
    }
    let shape = grid.shape();
    let n0 = shape[0];
    if n0 == 0 || out.is_empty() {
        return false;
    }
    let Some((xs, plans, general)) = plan_fill::<L>(f, form, grid, false) else {
        return false;
    };
    let mut kept = FillTables::take(plans.len());
    let tables: &mut [Tables] = &mut kept;
    let mut caches = row_caches::<L, D>(form, &plans);
    let rows = out.len() / n0;
    // One octave and no fractal: the octave's value is the layer's (`Acc` returns it as is);
    // a one-octave fBm's is `(0 + 1 v) 1`, which is `v + 0` ([`Finish::new`]).
    let single = l.octaves.len() == 1
        && match l.fractal.kind {
            None => true,
            Some(FractalKind::Fbm) => l.octaves[0].amp == 1.0 && l.fractal.norm == 1.0,
            Some(_) => false,
        };
    let fin_row = Finish::new(f, l.fractal.kind.is_some());
    let fin = Finish::new(f, false);
    let batches = n0.div_ceil(L::N);
    let mut accs: Vec<Acc<L, D>> = Vec::with_capacity(batches);
    let mut nans: Vec<L::Scratch<bool>> = Vec::with_capacity(batches);
    for r in 0..rows {
        let x = grid.row_coords::<D>(r);
        let row = &mut out[r * n0..(r + 1) * n0];
        let mut ok = true;
        for ((o, p), t) in l.octaves.iter().zip(&plans).zip(tables.iter_mut()) {
            ok &= match p {
                // One build for both hash modes (`Hasher` branches on the mode at each hash
                // step): a row's tables are hashed once per x cell and row, read by every
                // sample of the cell, so the branches cost little (callgrind, instructions per
                // sample: value, perlin and cellular 2D rows within 1, cellular 3D 228 -> 231),
                // and the builds are compiled once instead of twice.
                Plan::Fast(xa) => {
                    let h = &o.hasher;
                    let x = &x;
                    match form {
                        RowForm::Cellular(_) => L::outline(BuildJob::<L, Hasher, D, true> {
                            form,
                            o,
                            h,
                            x,
                            xa,
                            t,
                        }),
                        _ => L::outline(BuildJob::<L, Hasher, D, false> {
                            form,
                            o,
                            h,
                            x,
                            xa,
                            t,
                        }),
                    }
                }
                Plan::Simplex(_) if const { no_simplex_rows::<L>() } => {
                    unreachable!("no simplex rows")
                }
                Plan::Simplex(sx) => simplex_row::<L, D>(o, sx, &x, t),
                Plan::General => true,
            };
        }
        if !ok {
            // An outer coordinate beyond the lattice: the per-point path (NaN).
            f.fill_row::<L, D>(&xs, x, row, &mut []);
            continue;
        }
        if single && !general {
            let sink = &mut RowSink::Row(ToRow { fin: fin_row, row });
            run_octave::<L, D>(
                form,
                &l.octaves[0],
                &plans[0],
                &tables[0],
                caches.first_mut(),
                sink,
            );
            continue;
        }
        // Octave by octave over the whole row (the kernel's branch taken once per row), each
        // batch's fractal sum kept in `accs`.
        accs.clear();
        accs.resize(batches, Acc::<L, D>::new());
        if general {
            nans.clear();
            nans.resize(batches, L::scratch(false));
        }
        for (i, ((o, p), t)) in l.octaves.iter().zip(&plans).zip(tables.iter()).enumerate() {
            match p {
                Plan::Fast(_) | Plan::Simplex(_) => {
                    let mut sink = RowSink::Acc(ToAcc::new(l, o.amp, &mut accs));
                    run_octave::<L, D>(form, o, p, t, caches.get_mut(i), &mut sink);
                }
                Plan::General => general_octave::<L, D, false>(l, o, &xs, &x, &mut accs, &mut nans),
            }
        }
        let no_nan = L::scratch(false);
        for (b, (chunk, acc)) in row.chunks_mut(L::N).zip(&accs).enumerate() {
            let (v, _) = acc.finish::<false>(&l.fractal);
            let nan = if general { &nans[b] } else { &no_nan };
            finish_batch::<L>(&fin, v, nan, chunk, !general);
        }
    }
    true
}

/// Whether value, perlin and simplex gradient grids take the row form ([`fill_gradient`]): not
/// in WebAssembly builds, where value's and perlin's alone would take the npm package from 515
/// to 553 KB gzipped (docs/PERFORMANCE.md, "JavaScript package size"), which has a size target
/// of its own.
const GRADIENT_ROWS: bool = !cfg!(target_arch = "wasm32");

/// Whether lane type `L` in `D` dimensions has gradient rows: SIMD backends (the scalar
/// reference fills per point), 2D and 3D, the gradient grids that shading and normal maps read.
/// Each further instance is compiled code; 1D and 4D gradient grids, rarer, fill per point.
const fn gradient_rows<L: Lane, const D: usize>() -> bool {
    GRADIENT_ROWS && L::N > 1 && (D == 2 || D == 3)
}

/// Fill `out` with a value, perlin or simplex grid's values and `grad` with their gradients
/// (`grad[s * D + a]` = d value / d x_a at sample `s`) by the row form. Returns `false`, having
/// written nothing, where [`fill`] would, and for cellular (the caller then fills per point).
///
/// Value and perlin: per octave and row the tables hold, besides [`fill`]'s, the x-lines'
/// derivatives by each outer fraction ([`build_gradient`]); a batch blends them along axis 0
/// with the gradient rule ([`blend_x`], [`perlin::at`]). Simplex: [`fill`]'s row loop with the
/// kernel's gradient (`simplex::eval` with `GRAD`, from the same split and corners). Each
/// batch's gradient is then scaled to input units (times the octave's frequency) and added to
/// the fractal sum, then the range map and the clamp of `Field::eval_batch`: the per-point
/// path's operations in its order, so the same bits (`tests/rows.rs`). Only where
/// [`gradient_rows`]. Cost, AVX2 instructions per sample (docs/PERFORMANCE.md): value 2D 14.4
/// against 4.5 for its values, perlin 3D 37 against 11, simplex 2D 34 against 21, where the
/// per-point path takes 2.6x (simplex 2D) to 6x that, hashing every corner of every sample.
#[inline(always)]
pub(super) fn fill_gradient<L: Lane, const D: usize>(
    f: &Field,
    grid: &Grid,
    out: &mut [f32],
    grad: &mut [f32],
) -> bool {
    // (A constant condition of its own, so that the other instances compile no rows code.)
    if const { !gradient_rows::<L, D>() } {
        return false;
    }
    let l = &f.main;
    let Some(form) = l.kernel.row_form() else {
        return false;
    };
    // The perlin kernel's scale; value has none, and simplex's is the kernel's own.
    let scale = match form {
        RowForm::Value(_) | RowForm::Simplex(_) => None,
        RowForm::Perlin(Perlin { scale, .. }) => Some(*scale),
        RowForm::Cellular(_) => return false,
    };
    let n0 = grid.shape()[0];
    if f.warp.is_some() || n0 == 0 || out.is_empty() {
        return false;
    }
    // Only the per-point octaves can meet a coordinate beyond the lattice (NaN).
    let Some((xs, plans, general)) = plan_fill::<L>(f, form, grid, true) else {
        return false;
    };
    let mut kept = FillTables::take(plans.len());
    let tables: &mut [Tables] = &mut kept;
    let mut caches = row_caches::<L, D>(form, &plans);
    // The per-point path's `to_range` and `Field::eval_batch`'s clamp, read once per fill:
    // the value through `Finish` (the same bits), the gradient times the range map's scale
    // (`g * 1 = g` exactly where there is none).
    let fin = Finish::new(f, false);
    let gscale = L::splat(fin.scale);
    let batches = n0.div_ceil(L::N);
    let mut accs: Vec<Acc<L, D>> = Vec::with_capacity(batches);
    let mut nans: Vec<L::Scratch<bool>> = Vec::with_capacity(batches);
    for r in 0..out.len() / n0 {
        let x = grid.row_coords::<D>(r);
        let row = &mut out[r * n0..(r + 1) * n0];
        let grad_row = &mut grad[r * n0 * D..(r + 1) * n0 * D];
        let mut ok = true;
        for ((o, p), t) in l.octaves.iter().zip(&plans).zip(tables.iter_mut()) {
            ok &= match p {
                Plan::Fast(xa) => {
                    let x = &x;
                    L::outline(GradientBuildJob::<L, D> { form, o, x, xa, t })
                }
                Plan::Simplex(sx) => simplex_row::<L, D>(o, sx, &x, t),
                Plan::General => true,
            };
        }
        if !ok {
            // An outer coordinate beyond the lattice: the per-point path (NaN).
            f.fill_row_gradient::<L, D>(&xs, x, row, grad_row, &mut []);
            continue;
        }
        accs.clear();
        accs.resize(batches, Acc::<L, D>::new());
        nans.clear();
        nans.resize(batches, L::scratch(false));
        for (i, ((o, p), t)) in l.octaves.iter().zip(&plans).zip(tables.iter()).enumerate() {
            match p {
                Plan::Fast(xa) => {
                    let (accs, freq, amp) = (&mut accs[..], o.freq32, o.amp);
                    match scale {
                        None => L::outline(GradRowsJob::<L, D, false> {
                            xa,
                            t,
                            scale: 1.0,
                            freq,
                            amp,
                            l,
                            accs,
                        }),
                        Some(scale) => L::outline(GradRowsJob::<L, D, true> {
                            xa,
                            t,
                            scale,
                            freq,
                            amp,
                            l,
                            accs,
                        }),
                    }
                }
                Plan::Simplex(sx) => {
                    let (freq, amp) = (o.freq32, o.amp);
                    let sink = ToGradAcc {
                        l,
                        freq,
                        amp,
                        accs: &mut accs,
                    };
                    let cache = simplex_cache(caches.get_mut(i));
                    simplex_rows::<L, D, _, true>(form, o, sx, t, cache, sink);
                }
                Plan::General => general_octave::<L, D, true>(l, o, &xs, &x, &mut accs, &mut nans),
            }
        }
        // The gradients as `[f32; D]` per sample, written in place.
        let grad_row = grad_row.as_chunks_mut::<D>().0;
        let chunks = row.chunks_mut(L::N).zip(grad_row.chunks_mut(L::N));
        for ((chunk, grad_chunk), (acc, nan)) in chunks.zip(accs.iter().zip(&nans)) {
            let (v, mut g) = acc.finish::<true>(&l.fractal);
            let v = fin.apply::<L>(v);
            for ga in g.iter_mut() {
                *ga = *ga * gscale;
            }
            let n = chunk.len();
            store_lanes::<L, D, true>(v, g, nan, !general, n, chunk, grad_chunk);
        }
    }
    true
}

/// A row fill's x coordinates and each octave's plan ([`x_axis`]; `grad`: with the curve
/// slopes of a gradient fill), and whether some octave is filled per point; `None` when every
/// one is.
fn plan_fill<L: Lane>(
    f: &Field,
    form: RowForm,
    grid: &Grid,
    grad: bool,
) -> Option<(Vec<f64>, Vec<Plan<L>>, bool)> {
    let xs: Vec<f64> = (0..grid.shape()[0]).map(|i| grid.coord(0, i)).collect();
    let plans: Vec<Plan<L>> = f
        .main
        .octaves
        .iter()
        .map(|o| x_axis::<L>(form, o, f.dims, &xs, grid.step()[0], grad))
        .collect();
    let general = plans.iter().filter(|p| matches!(p, Plan::General)).count();
    (general < plans.len()).then_some((xs, plans, general > 0))
}

/// A per-point octave (`Plan::General`) of a row over every batch: the octave at the batch's
/// points ([`eval_octave`]; lanes past the row's end repeat its last x), with its gradient
/// when `GRAD`, into the batch's fractal sum, the lanes outside the domain marked in `nans`.
#[inline(always)]
fn general_octave<L: Lane, const D: usize, const GRAD: bool>(
    l: &super::Layer,
    o: &Octave,
    xs: &[f64],
    x: &[f64; D],
    accs: &mut [Acc<L, D>],
    nans: &mut [L::Scratch<bool>],
) {
    let n0 = xs.len();
    let mut pts = [L::scratch(0.0f64); D];
    for a in 1..D {
        pts[a] = L::scratch(x[a]);
    }
    for (b, (acc, nan)) in accs.iter_mut().zip(nans.iter_mut()).enumerate() {
        for (i, p) in pts[0].as_mut().iter_mut().enumerate() {
            *p = xs[(b * L::N + i).min(n0 - 1)];
        }
        let (v, g) = eval_octave::<L, D, GRAD>(&l.kernel, o, &pts, nan, None);
        acc.add::<GRAD>(&l.fractal, l.kind_native, o.amp, v, g);
    }
}

/// Split the x coordinates of one octave for the whole fill, or `General` when the octave has
/// more than one cell per sample or a coordinate does not split.
fn x_axis<L: Lane>(
    form: RowForm,
    o: &Octave,
    dims: usize,
    xs: &[f64],
    step: f64,
    grad: bool,
) -> Plan<L> {
    if let RowForm::Simplex(simplex) = form {
        return simplex_x::<L>(o, simplex.octaves[o.index], dims, xs, step);
    }
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !((step * o.freq).abs() <= MAX_CELLS_PER_SAMPLE) {
        return Plan::General;
    }
    L::outline(XAxisJob {
        form,
        freq: o.freq,
        xs,
        grad,
    })
}

/// [`x_axis`] of a table kind as a function of its own per lane type ([`Lane::outline`]), so
/// that the splits and the curve weights run on the lanes: a fill's set-up, which a small grid
/// feels (docs/PERFORMANCE.md, "Small grids").
struct XAxisJob<'a> {
    form: RowForm<'a>,
    freq: f64,
    xs: &'a [f64],
    grad: bool,
}

impl<L: Lane> LaneJob<L> for XAxisJob<'_> {
    type Output = Plan<L>;
    #[inline(always)]
    fn call(self) -> Plan<L> {
        let XAxisJob {
            form,
            freq,
            xs,
            grad,
        } = self;
        let curve = match form {
            RowForm::Value(Value { interp }) | RowForm::Perlin(Perlin { interp, .. }) => {
                Some(*interp)
            }
            _ => None,
        };
        let n0 = xs.len();
        let nb = n0.div_ceil(L::N);
        // Per batch the fractions and the curve's weights (slopes for a gradient fill), and
        // per lane the cell; the lanes and windows once the row's lowest cell is known.
        let mut cells = vec![0i64; nb * L::N];
        let mut batches = Vec::with_capacity(nb);
        let mut ds = Vec::with_capacity(if grad && curve.is_some() { nb } else { 0 });
        for (b, cb) in cells.chunks_exact_mut(L::N).enumerate() {
            // The same f64 products as `eval_octave`; lanes past the row repeat its last x.
            let mut u = L::scratch(0.0f64);
            for (i, ui) in u.as_mut().iter_mut().enumerate() {
                *ui = xs[(b * L::N + i).min(n0 - 1)] * freq;
            }
            let frac = match L::split(&u) {
                Some((frac, lo, hi)) => {
                    let (mut los, mut his) = (L::scratch(0u32), L::scratch(0u32));
                    L::store_u(lo, los.as_mut());
                    L::store_u(hi, his.as_mut());
                    for ((c, &l), &h) in cb.iter_mut().zip(los.as_ref()).zip(his.as_ref()) {
                        *c = (u64::from(h) << 32 | u64::from(l)) as i64;
                    }
                    frac
                }
                // A lane beyond `Lane::split`'s range: the exact split lane by lane.
                None => {
                    let mut fs = L::scratch(0.0f32);
                    for ((c, f), &x) in cb.iter_mut().zip(fs.as_mut()).zip(u.as_ref()) {
                        let Some((ci, fi)) = split(x) else {
                            return Plan::General;
                        };
                        (*c, *f) = (ci, fi);
                    }
                    L::load(fs.as_ref())
                }
            };
            // The curve's weights, as `eval_octave` computes them. Cellular has no curve;
            // zeros keep the per-batch iteration uniform.
            let (s, slope) = match curve {
                Some(c) => interp::curve::<L>(c, frac),
                None => (L::splat(0.0), L::splat(0.0)),
            };
            if grad && curve.is_some() {
                ds.push(slope);
            }
            batches.push(XBatch {
                frac,
                s,
                lane: L::splat_u(0),
                win: (0, GATHER),
            });
        }
        let lowest = *cells.iter().min().expect("a non-empty row");
        let highest = *cells.iter().max().expect("a non-empty row");
        let (first, lines) = match form {
            // x-lines lowest ..= highest + 1.
            RowForm::Value(_) | RowForm::Perlin(_) => (lowest, highest - lowest + 2),
            // neighbour cells lowest - 1 ..= highest + 1.
            _ => (lowest - 1, highest - lowest + 3),
        };
        // Index of each lane's own cell in the table: value/perlin read entries `k` and
        // `k + 1`, cellular `k - 1 ..= k + 1` stored from `k` (the table starts one cell lower).
        for (xb, idx) in batches.iter_mut().zip(cells.chunks_exact(L::N)) {
            let lo = *idx.iter().min().expect("N >= 1") - lowest;
            let hi = *idx.iter().max().expect("N >= 1") - lowest;
            // Lane indices run from 0 to hi - lo within the window (the neighbour shifts move
            // the window's start, not the index).
            let span = (hi - lo) as usize + 1;
            let w = [L::N, 2 * L::N, 4 * L::N].into_iter().find(|&w| span <= w);
            let base = if w.is_some() { lo } else { 0 };
            xb.win = w.map_or((0, GATHER), |w| (base as u32, w as u32));
            let mut lane = L::scratch(0u32);
            for (l, &c) in lane.as_mut().iter_mut().zip(idx) {
                *l = (c - lowest - base) as u32;
            }
            xb.lane = L::load_u(lane.as_ref());
        }
        Plan::Fast(XAxis {
            batches,
            first,
            lines: lines as usize,
            ds,
        })
    }
}

/// The x axis of a simplex octave, or `General` on the scalar reference (which always takes
/// the per-point path), for a table hash whose size is not a power of two (reduced lane by
/// lane), for a tiling octave whose periods are too long for [`RowTiling`] and where an x
/// coordinate does not split.
fn simplex_x<L: Lane>(
    o: &Octave,
    so: SimplexOctave,
    dims: usize,
    xs: &[f64],
    step: f64,
) -> Plan<L> {
    let vector_words = match &o.hasher {
        Hasher::Prime(_) => true,
        Hasher::Table(t) => t.size().is_power_of_two(),
    };
    if L::N == 1 || !vector_words {
        return Plan::General;
    }
    let tiling = match (so.canon, so.wrap) {
        (None, _) if o.period.iter().all(|&p| p == 0) => None,
        (Some((j, g)), Some(wrap))
            if TILED_ROWS
                && o.period[..dims]
                    .iter()
                    .all(|&p| (1..=ROW_TILING_MAX_PERIOD).contains(&p)) =>
        {
            Some(Box::new(RowTiling {
                j,
                g,
                period: o.period,
                wrap,
                lanes: LaneCorners::new(j, g, &o.period[..dims]),
                hasher: o.hasher.clone(),
            }))
        }
        _ => return Plan::General,
    };
    debug_assert!(tiling.is_some() || so.sk.g == 1 << simplex::SKEW_BITS);
    let n0 = xs.len();
    let mut batches = Vec::with_capacity(n0.div_ceil(L::N));
    for b in 0..n0.div_ceil(L::N) {
        let mut f0 = L::scratch(0.0f32);
        let mut t0 = L::scratch(0u32);
        let mut e0 = L::scratch(0u32);
        let mut s0 = L::scratch(0u32);
        let mut k0 = [L::scratch(0u32); 2];
        let mut nw = [L::scratch(0u32); 2];
        let (mut first, mut last) = ([0i64; 2], [0i64; 2]);
        let mut inside = true;
        for i in 0..L::N {
            // The same f64 product and split as `octave_body` and `skewed_split`.
            let Some((mut c, f)) = split(xs[(b * L::N + i).min(n0 - 1)] * o.freq) else {
                return Plan::General;
            };
            let (n, t) = match &tiling {
                None => skew_parts(&so.sk, c),
                Some(tl) => {
                    c = c.rem_euclid(tl.period[0] as i64);
                    inside &= inside_period(c, tl.period[0]);
                    let (n, t, e, s) = tiled_skew_parts(tl, c);
                    (e0.as_mut()[i], s0.as_mut()[i]) = (e, s);
                    (n, t)
                }
            };
            f0.as_mut()[i] = f;
            t0.as_mut()[i] = t;
            let k = c + n;
            (k0[0].as_mut()[i], k0[1].as_mut()[i]) = (k as u32, (k >> 32) as u32);
            (nw[0].as_mut()[i], nw[1].as_mut()[i]) = (n as u32, (n >> 32) as u32);
            last = [k, n];
            if i == 0 {
                first = last;
            }
        }
        batches.push(SimplexXBatch {
            f0: L::load(f0.as_ref()),
            t0: L::load_u(t0.as_ref()),
            k0: [L::load_u(k0[0].as_ref()), L::load_u(k0[1].as_ref())],
            n0: [L::load_u(nw[0].as_ref()), L::load_u(nw[1].as_ref())],
            first,
            last,
            e0: L::load_u(e0.as_ref()),
            s0: L::load_u(s0.as_ref()),
            inside,
        });
    }
    // A batch spans about `N |step frequency|` cells along axis 0 (and fewer on the others).
    let cached = L::N as f64 * (step * o.freq).abs() <= ROW_CACHE_SPAN;
    Plan::Simplex(SimplexX {
        batches,
        cached,
        octave: so,
        tiling,
    })
}

/// Octaves whose batches span more x cells than this hash every batch lane by lane: the
/// [`RowCache`] would miss so often that hashing every batch's vertices is faster. Measured
/// (simplex 2D, 1024^2, `examples/bench_recipe`): with AVX-512 (N = 16) the two
/// break even near frequency 0.04 (span 0.64), with AVX2 (N = 8) above 0.06 (0.48).
const ROW_CACHE_SPAN: f64 = 0.6;

/// `(n, t)` with `j s = n 2^25 + t`, `0 <= t < 2^25`, for the untiled skew `j / 2^25`.
fn skew_parts(sk: &simplex::Skew, s: i64) -> (i64, u32) {
    let js = sk.j as i128 * s as i128;
    (
        (js >> simplex::SKEW_BITS) as i64,
        (js & ((1 << simplex::SKEW_BITS) - 1)) as u32,
    )
}

/// A tiling octave's `(n, t, e, s)` of the reduced cell sum `s >= 0` (see [`RowTiling`]):
/// `j s = n g + t` and `t 2^24 = e g + s`, `0 <= t, s < g`, so that the skew's fraction
/// truncated to 24 bits ([`simplex::Skew::of_sum`]) is `e 2^-24`.
fn tiled_skew_parts(tl: &RowTiling, s: i64) -> (i64, u32, u32, u32) {
    let (j, g) = (tl.j as i64, tl.g as i64);
    let js = j * s;
    let (n, t) = (js / g, js % g);
    let t24 = t << 24;
    (n, t as u32, (t24 / g) as u32, (t24 % g) as u32)
}

/// A row's outer axes for one octave ([`outer`]): the split axes, their curve weights and
/// slopes, and the key of the outer cells the row reads.
type OuterSplit<L, const D: usize> = (
    [Axis<L>; D],
    [<L as Lane>::F; D],
    [<L as Lane>::F; D],
    CellKey,
);

/// The outer axes of a row for one octave, split as `eval_octave` splits them (axis 0 is left
/// empty), with their curve weights, every lane the same; `None` when a coordinate does not
/// split.
#[inline(always)]
fn outer<L: Lane, const D: usize>(
    form: RowForm,
    o: &Octave,
    x: &[f64; D],
    wm: Words,
) -> Option<OuterSplit<L, D>> {
    let zero = L::splat(0.0);
    let empty = Cell {
        lo: L::splat_u(0),
        hi: L::splat_u(0),
    };
    let mut p = [Axis::<L> {
        frac: zero,
        cells: [empty; 3],
    }; D];
    let mut s = [zero; D];
    let mut ds = [zero; D];
    let mut key = [[0u32; 6]; 4];
    for a in 1..D {
        let (c, fr) = split(x[a] * o.freq)?;
        p[a].frac = L::splat(fr);
        for k in 0..3 {
            let w = words(c + k as i64 - 1, o.period[a], wm);
            p[a].cells[k] = Cell {
                lo: L::splat_u(w.lo),
                hi: L::splat_u(w.hi),
            };
            key[a][2 * k] = w.lo;
            key[a][2 * k + 1] = w.hi;
        }
        if let RowForm::Value(Value { interp: cv }) | RowForm::Perlin(Perlin { interp: cv, .. }) =
            form
        {
            (s[a], ds[a]) = interp::curve::<L>(*cv, p[a].frac);
        }
    }
    Some((p, s, ds, key))
}

/// The hash words (low, high) of a row's outer cells at offsets -1, 0 and +1 (axes 1..), all
/// that the x-line corners (offsets 0 and +1) and cellular's neighbours read, so rows with the
/// same key have the same hashes. Offset 0's words alone do not fix those of the others where a
/// table hash meets a period that the table size does not divide: the words are
/// `(c mod P) mod m`, and cells 0 and P - 1 can share them while their +1 cells do not.
type CellKey = [[u32; 6]; 4];

/// Whether a row's outer cells have the key `key` of the cells that `kept` belongs to: the
/// entries of the outer axes `1..D`, the rest being 0 in both. A comparison of constant length
/// per dimension, inlined: comparing the whole 96-byte key is a `memcmp` call per row and
/// octave, 2% of a 64 x 64 8-octave perlin fBm's AVX2 instructions (callgrind).
#[inline(always)]
fn same_key<const D: usize>(kept: Option<&CellKey>, key: &CellKey) -> bool {
    matches!(kept, Some(k) if k[1..D] == key[1..D])
}

/// Room past the last table entry: a window of up to 4N entries (N <= 16) may start at the
/// last entry, and the builder writes whole batches of N entries.
const PAD: usize = 4 * 16 + 2;

/// Cellular's tables per row ([`Tables::cellular`]).
const CELLULAR_TABLES: usize = 4;

/// [`build`] as a function of its own per lane type, hash and dimension.
///
/// **Why the row path is cut into outlined jobs.** Everything a grid fill runs is inlined into
/// the backend's entry function, which is what makes the lane methods single instructions. But
/// one function holding the whole row path of every kind (table builds, each kind's batch loops
/// with their window variants, both sinks, four dimensions) is more than the optimiser handles
/// in reasonable time: its scalar-replacement and loop passes grow faster than linearly with the
/// function, and that one function took most of the crate's release build. So the table build
/// and each kind's octave over a row are jobs ([`Lane::outline`]): one call per octave and row,
/// nothing per batch.
///
/// `CELLULAR` picks [`build_cellular`] over [`build`] at compile time, so the cellular build is
/// a function of its own: in one function with the value and perlin builds, their blend loops
/// gained 5 instructions per batch. Each instance holds only its own build.
struct BuildJob<'a, L: Lane, H, const D: usize, const CELLULAR: bool> {
    form: RowForm<'a>,
    o: &'a Octave,
    h: &'a H,
    x: &'a [f64; D],
    xa: &'a XAxis<L>,
    t: &'a mut Tables,
}

impl<L: Lane, H: LatticeHash, const D: usize, const CELLULAR: bool> LaneJob<L>
    for BuildJob<'_, L, H, D, CELLULAR>
{
    type Output = bool;
    #[inline(always)]
    fn call(self) -> bool {
        let wm = words_mode(self.o);
        let Some(split) = outer::<L, D>(self.form, self.o, self.x, wm) else {
            return false;
        };
        if CELLULAR {
            let RowForm::Cellular(cp) = self.form else {
                unreachable!("a cellular build job holds a cellular form")
            };
            build_cellular::<L, H, D>(cp, self.o, self.h, wm, &split, self.xa, self.t);
        } else {
            build::<L, H, D>(self.form, self.o, self.h, wm, &split, self.xa, self.t);
        }
        true
    }
}

/// Build one octave's row table for the row whose outer coordinates split as `split`
/// ([`outer`]), `L::N` x-lines at a time (lane `i` computes x-line `k + i`, the same numbers
/// the per-point path computes for a sample in that cell).
#[inline(always)]
fn build<L: Lane, H: LatticeHash, const D: usize>(
    form: RowForm,
    o: &Octave,
    h: &H,
    wm: Words,
    split: &OuterSplit<L, D>,
    xa: &XAxis<L>,
    t: &mut Tables,
) {
    let (p, s, ds, _) = split;
    let per = corner_table::<L, H, D>(form, o, h, wm, split, xa, t);
    let len = xa.lines + PAD;
    t.a.resize(len, 0.0);
    t.b.resize(len, 0.0);
    // A loop per form (the form's branch outside the batches), over whole chunks (no bounds
    // checks in the batches): `t.corner` holds one chunk per batch, `t.a` and `t.b` at least
    // as many.
    let corner = t.corner.chunks_exact(per);
    match form {
        RowForm::Value(_) => {
            for (at, a) in corner.zip(t.a.chunks_exact_mut(L::N)) {
                let v = corner_values::<L, D>(at);
                L::store(value::line_with::<L, D>(&v, s), a);
            }
        }
        RowForm::Perlin(_) => {
            let ab = t.a.chunks_exact_mut(L::N).zip(t.b.chunks_exact_mut(L::N));
            for (at, (a, b)) in corner.zip(ab) {
                let g = corner_gradients::<L, D>(at);
                let ((pv, _), (qv, _)) = perlin::line_with::<L, D, false>(&g, p, s, ds);
                L::store(pv, a);
                L::store(qv, b);
            }
        }
        RowForm::Cellular(_) => unreachable!("cellular rows build in `build_cellular`"),
        RowForm::Simplex(_) => unreachable!("simplex rows have no row tables"),
    }
}

/// The x-line corners' lattice values (value) or gradients (perlin) of a row (`t.corner`),
/// and their count per x-line batch. They depend only on the cells: they are kept from row to
/// row while the outer cells stay the same (about 100 rows at a wavelength of 100 samples),
/// and only the blends over the outer fractions are redone ([`build`], [`build_gradient`]).
/// Per x-line batch `kb`, corner `m` and (perlin) axis `a`, one lane vector at
/// `((kb * M + m) * A + a) * N`.
#[inline(always)]
fn corner_table<L: Lane, H: LatticeHash, const D: usize>(
    form: RowForm,
    o: &Octave,
    h: &H,
    wm: Words,
    split: &OuterSplit<L, D>,
    xa: &XAxis<L>,
    t: &mut Tables,
) -> usize {
    let (p, _, _, key) = split;
    let key = *key;
    let corners = 1usize << (D - 1);
    let comps = if matches!(form, RowForm::Perlin(_)) {
        D
    } else {
        1
    };
    let per = corners * comps * L::N;
    let nb = xa.lines.div_ceil(L::N);
    if same_key::<D>(t.key.as_ref(), &key) && t.corner.len() == nb * per {
        return per;
    }
    // Hash prefixes of the x-line corners: outer axes, outermost first, as `corner_hashes`
    // builds them; corner m has offset (m >> (a - 1)) & 1 on axis a.
    let mut pre = [h.start::<L>(); 8];
    for (m, pm) in pre.iter_mut().enumerate().take(corners) {
        for a in (1..D).rev() {
            *pm = h.step::<L>(*pm, p[a].cell(((m >> (a - 1)) & 1) as i32));
        }
    }
    t.corner.resize(nb * per, 0.0);
    let chunks = t.corner.chunks_exact_mut(per);
    match prime_run::<L, H>(h, o, wm, xa, nb) {
        Some(run) => corner_batches::<L, _, D>(form, &run, &pre, chunks),
        None => corner_batches::<L, _, D>(form, &AnyCells::<L, H> { h, o, wm, xa }, &pre, chunks),
    }
    t.key = Some(key);
    per
}

/// How [`corner_table`] hashes a row's x cells, batch by batch: the x-lines `k .. k + N` on
/// top of a corner's outer-axes prefix `pre` (the same on every lane).
trait XCells<L: Lane> {
    /// The hash mode.
    type H: LatticeHash;
    /// The hash.
    fn hash(&self) -> &Self::H;
    /// The corners' states ([`x_step`]).
    fn step(&self, pre: L::U, k: usize) -> L::U;
    /// The corners' lattice values ([`x_unit`]).
    fn unit(&self, pre: L::U, k: usize) -> L::F;
}

/// Any hash mode and period: [`x_words`], then [`x_step`] or [`x_unit`], which branch on the
/// mode and the period in every batch.
struct AnyCells<'a, L: Lane, H> {
    h: &'a H,
    o: &'a Octave,
    wm: Words,
    xa: &'a XAxis<L>,
}

impl<L: Lane, H: LatticeHash> XCells<L> for AnyCells<'_, L, H> {
    type H = H;
    #[inline(always)]
    fn hash(&self) -> &H {
        self.h
    }
    #[inline(always)]
    fn step(&self, pre: L::U, k: usize) -> L::U {
        let w = x_words::<L>(self.xa, self.o, self.wm, k);
        x_step::<L, H>(self.h, self.o, pre, w)
    }
    #[inline(always)]
    fn unit(&self, pre: L::U, k: usize) -> L::F {
        let w = x_words::<L>(self.xa, self.o, self.wm, k);
        x_unit::<L, H>(self.h, self.o, pre, w)
    }
}

/// The prime hash over an untiled x axis whose row of cells keeps one high word: x-line `k`'s
/// words are `lo + k` and `hi` ([`words`] of `first + k`, since the low word does not wrap
/// within the row), and the high word is scrambled once ([`LatticeHash::step_hi`]). The same
/// states as [`AnyCells`], with no branch in the batches. It matters at a fine octave, where
/// the outer cells change in nearly every row and the row build is most of the octave's cost:
/// at frequency 1.28 cycles per sample (with [`build`]'s loops over whole chunks) value 2D
/// takes 20.6 AVX2 instructions per sample this way and 34.0 through [`AnyCells`], perlin 2D
/// 30.0 and 40.7.
struct PrimeRun<'a> {
    h: &'a PrimeHash,
    lo: u32,
    hi: u32,
}

impl<L: Lane> XCells<L> for PrimeRun<'_> {
    type H = PrimeHash;
    #[inline(always)]
    fn hash(&self) -> &PrimeHash {
        self.h
    }
    #[inline(always)]
    fn step(&self, pre: L::U, k: usize) -> L::U {
        let lo = L::add_u(L::splat_u(self.lo + k as u32), L::load_u(&IOTA[..]));
        self.h.step_hi::<L>(pre, lo, self.hi)
    }
    #[inline(always)]
    fn unit(&self, pre: L::U, k: usize) -> L::F {
        self.h.unit::<L>(XCells::<L>::step(self, pre, k))
    }
}

/// [`PrimeRun`] for a row of `nb` batches, where it applies.
#[inline(always)]
fn prime_run<'a, L: Lane, H: LatticeHash>(
    h: &'a H,
    o: &Octave,
    wm: Words,
    xa: &XAxis<L>,
    nb: usize,
) -> Option<PrimeRun<'a>> {
    if const { !SCALAR_PRIME_RUNS && L::N == 1 } {
        return None;
    }
    let prime = h.prime()?;
    if !matches!(wm, Words::Prime) || o.period[0] != 0 {
        return None;
    }
    let w = words(xa.first, 0, wm);
    // Every lane of every batch, the padding lanes of the last included.
    (u64::from(w.lo) + (nb * L::N) as u64 <= u64::from(u32::MAX)).then_some(PrimeRun {
        h: prime,
        lo: w.lo,
        hi: w.hi,
    })
}

/// [`corner_table`]'s batches: per x-line batch (`chunks`, one per batch) the corners' lattice
/// values (value) or gradients (perlin), from the corner prefixes `pre`. A loop per form (the
/// form's branch outside the batches).
#[inline(always)]
fn corner_batches<'t, L: Lane, X: XCells<L>, const D: usize>(
    form: RowForm,
    x: &X,
    pre: &[L::U; 8],
    chunks: impl Iterator<Item = &'t mut [f32]>,
) {
    let corners = 1usize << (D - 1);
    let batches = chunks.zip((0..).step_by(L::N));
    match form {
        // `value::line_values` of the corners' hashes, the step and the lookup fused where
        // the cells run on (`LatticeHash::unit_run`).
        RowForm::Value(_) => {
            for (at, k) in batches {
                for m in 0..corners {
                    L::store(x.unit(pre[m], k), &mut at[m * L::N..]);
                }
            }
        }
        RowForm::Perlin(Perlin { grads, .. }) => {
            // A copy the stores cannot touch, so its tables stay in registers.
            let grads = grads.clone();
            for (at, k) in batches {
                let mut hs = [L::splat_u(0); 8];
                for m in 0..corners {
                    hs[m] = x.step(pre[m], k);
                }
                let g = perlin::line_gradients::<L, X::H, D>(&grads, x.hash(), &hs);
                for m in 0..corners {
                    for a in 0..D {
                        L::store(g[m][a], &mut at[(m * D + a) * L::N..]);
                    }
                }
            }
        }
        _ => unreachable!("corner tables are value's and perlin's"),
    }
}

/// The lattice values of a batch of x-lines' corners, as [`build`] keeps them (value:
/// corner `m` at `m N`).
#[inline(always)]
fn corner_values<L: Lane, const D: usize>(at: &[f32]) -> [L::F; 8] {
    let mut v = [L::splat(0.0); 8];
    for (m, vm) in v.iter_mut().enumerate().take(1 << (D - 1)) {
        *vm = L::load(&at[m * L::N..]);
    }
    v
}

/// The gradients of a batch of x-lines' corners, as [`build`] keeps them (perlin: corner `m`'s
/// component `a` at `(m D + a) N`).
#[inline(always)]
fn corner_gradients<L: Lane, const D: usize>(at: &[f32]) -> [[L::F; D]; 8] {
    let mut g = [[L::splat(0.0); D]; 8];
    for (m, gm) in g.iter_mut().enumerate().take(1 << (D - 1)) {
        for (a, ga) in gm.iter_mut().enumerate() {
            *ga = L::load(&at[(m * D + a) * L::N..]);
        }
    }
    g
}

/// A gradient fill's row tables ([`fill_gradient`]): [`build`]'s with the gradient rule
/// ([`corner_table`], then [`build_gradient`]). A job of its own rather than a flag of
/// [`BuildJob`]: the gradient blends inside the value fills' builds would cost those about 15
/// AVX2 instructions per row (perlin 3D, callgrind).
struct GradientBuildJob<'a, L: Lane, const D: usize> {
    form: RowForm<'a>,
    o: &'a Octave,
    x: &'a [f64; D],
    xa: &'a XAxis<L>,
    t: &'a mut Tables,
}

impl<L: Lane, const D: usize> LaneJob<L> for GradientBuildJob<'_, L, D> {
    type Output = bool;
    #[inline(always)]
    fn call(self) -> bool {
        let (form, o, xa, t) = (self.form, self.o, self.xa, self.t);
        let wm = words_mode(o);
        let Some(split) = outer::<L, D>(form, o, self.x, wm) else {
            return false;
        };
        // One build for both hash modes, as `BuildJob`'s.
        let per = corner_table::<L, Hasher, D>(form, o, &o.hasher, wm, &split, xa, t);
        build_gradient::<L, D>(form, &split, xa, t, per);
        true
    }
}

/// The tables of [`build`] and, per outer axis `a`, the x-lines' derivatives by the fraction on
/// axis `a` (`Tables::ga`, `Tables::gb`), for the row whose outer coordinates split as `split`,
/// from the x-line corners' values or gradients in `t.corner` ([`corner_table`], `per` numbers
/// per x-line batch). The same functions as the per-point kernels' with their gradient
/// ([`value::line_with_gradient`], [`perlin::line_with`]), so the same bits.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // `a` indexes the gradients and their tables together
fn build_gradient<L: Lane, const D: usize>(
    form: RowForm,
    split: &OuterSplit<L, D>,
    xa: &XAxis<L>,
    t: &mut Tables,
    per: usize,
) {
    let (p, s, ds, _) = split;
    let len = xa.lines + PAD;
    for g in [&mut t.a, &mut t.b]
        .into_iter()
        .chain(&mut t.ga)
        .chain(&mut t.gb)
    {
        g.resize(len, 0.0);
    }
    for (kb, k) in (0..xa.lines).step_by(L::N).enumerate() {
        let at = &t.corner[kb * per..(kb + 1) * per];
        match form {
            RowForm::Value(_) => {
                let v = corner_values::<L, D>(at);
                let (av, ag) = value::line_with_gradient::<L, D>(&v, s, ds);
                L::store(av, &mut t.a[k..]);
                for a in 1..D {
                    L::store(ag[a], &mut t.ga[a - 1][k..]);
                }
            }
            RowForm::Perlin(_) => {
                let g = corner_gradients::<L, D>(at);
                let ((pv, pg), (qv, qg)) = perlin::line_with::<L, D, true>(&g, p, s, ds);
                L::store(pv, &mut t.a[k..]);
                L::store(qv, &mut t.b[k..]);
                for a in 1..D {
                    L::store(pg[a], &mut t.ga[a - 1][k..]);
                    L::store(qg[a], &mut t.gb[a - 1][k..]);
                }
            }
            _ => unreachable!("gradient rows are value's and perlin's"),
        }
    }
}

/// [`build`] for cellular: per outer neighbour in visiting order ([`cellular_order`]) its
/// axis-0 jitter, outer metric and cell value per x-line, and the skip bounds
/// ([`cellular_bounds`]), for the row whose outer coordinates split as `split` ([`outer`]).
#[inline(always)]
fn build_cellular<L: Lane, H: LatticeHash, const D: usize>(
    cp: &cellular::CellularPlan,
    o: &Octave,
    h: &H,
    wm: Words,
    split: &OuterSplit<L, D>,
    xa: &XAxis<L>,
    t: &mut Tables,
) {
    let (p, _, _, key) = split;
    let key = *key;
    let len = xa.lines + PAD;
    let combos = 3usize.pow(D as u32 - 1);
    t.stride = len;
    for buf in &mut t.cellular {
        buf.resize(combos * len, 0.0);
    }
    // The neighbours' feature points depend only on the cells: they are kept from row
    // to row while the row's outer cells stay the same, and only the outer metric is
    // redone ([`cellular::feature_point`], [`cellular::outer_metric`]). Per neighbour
    // `j` in count order, `D + 1` rows of `len`: the axis-0 jitter, the cell value and
    // the feature point's coordinates on axes 1.. (at `(j * (D + 1) + 1 + a) * len`).
    let per = (D + 1) * len;
    if !same_key::<D>(t.key.as_ref(), &key) || t.corner.len() != combos * per {
        t.corner.resize(combos * per, 0.0);
        for j in 0..combos {
            // Outer offsets of neighbour j, axis 1 fastest (as `cellular::eval` counts).
            let mut off = [0i32; D];
            let mut rest = j;
            for oa in off.iter_mut().skip(1) {
                *oa = (rest % 3) as i32 - 1;
                rest /= 3;
            }
            let mut pre = h.start::<L>();
            for a in (1..D).rev() {
                pre = h.step::<L>(pre, p[a].cell(off[a]));
            }
            let at = &mut t.corner[j * per..(j + 1) * per];
            for k in (0..xa.lines).step_by(L::N) {
                let hh = x_step::<L, H>(h, o, pre, x_words::<L>(xa, o, wm, k));
                let (tj, fj) = cellular::feature_point::<L, H, D>(cp, h, hh, &off);
                L::store(tj, &mut at[k..]);
                if matches!(cp.returns, CellularReturn::Cell) {
                    L::store(h.unit::<L>(hh), &mut at[len + k..]);
                }
                for a in 1..D {
                    L::store(fj[a], &mut at[(1 + a) * len + k..]);
                }
            }
        }
        t.key = Some(key);
    }
    let order = cellular_order::<L, D>(cp, p);
    for (at, &j) in order[..combos].iter().enumerate() {
        let from = &t.corner[j * per..(j + 1) * per];
        let row = at * len;
        for k in (0..xa.lines).step_by(L::N) {
            let mut fj = [L::splat(0.0); D];
            for a in 1..D {
                fj[a] = L::load(&from[(1 + a) * len + k..]);
            }
            let oj = cellular::outer_metric::<L, D>(cp, &fj, p);
            L::store(L::load(&from[k..]), &mut t.cellular[0][row + k..]);
            L::store(oj, &mut t.cellular[1][row + k..]);
            if matches!(cp.returns, CellularReturn::Cell) {
                L::store(L::load(&from[len + k..]), &mut t.cellular[3][row + k..]);
            }
        }
    }
    cellular_bounds(xa.lines.div_ceil(L::N) * L::N, combos, t);
}

/// The order in which a row's batches visit the outer neighbours, as indices `j` of
/// [`cellular::eval`]'s count (axis 1 fastest). `cell` keeps that order: its ties go to the
/// earlier cell. F1 and F2 are the two smallest distances with multiplicity, the same whatever
/// the order (`min` and `max` of numbers that are never NaN or -0), so a distance return visits
/// them nearest first ([`NEAREST_FIRST`]), with each outer axis' nearer neighbour cell the one
/// on the side of the row's fraction (below for `f < 1/2`). That makes F1 and F2 small early,
/// so that more neighbours are skipped ([`cellular_bounds`]); the order is a heuristic and the
/// bits do not depend on it. Cost: `3^(D-1) (D-1)` steps per row.
#[inline(always)]
fn cellular_order<L: Lane, const D: usize>(
    cp: &cellular::CellularPlan,
    p: &[Axis<L>; D],
) -> [usize; 27] {
    let mut order = [0usize; 27];
    for (j, at) in order.iter_mut().enumerate() {
        *at = j;
    }
    if matches!(cp.returns, CellularReturn::Cell) {
        return order;
    }
    // Per outer axis the offset digit (offset + 1) of rank 0, 1, 2: own, nearer, farther
    // (the row's fraction is the same on every lane).
    let mut digit = [[1usize, 0, 2]; 4];
    for a in 1..D {
        if !L::all(L::lt(p[a].frac, L::splat(0.5))) {
            digit[a] = [1, 2, 0];
        }
    }
    let combos = 3usize.pow(D as u32 - 1);
    for (at, ranks) in order.iter_mut().zip(&NEAREST_FIRST[D - 1]).take(combos) {
        let (mut j, mut place) = (0, 1);
        for a in 1..D {
            j += digit[a][ranks[a - 1] as usize] * place;
            place *= 3;
        }
        *at = j;
    }
    order
}

/// Per number `m` of outer axes (0 to 3), their `3^m` outer neighbours as per-axis ranks (0
/// the sample's own cell, 1 the nearer neighbour, 2 the farther) by their typical gap: the sum
/// over the axes of 0, 1 or 9 for the three ranks (the squares of a nearer gap of about 1/4
/// cell and a farther of about 3/4), ties in count order.
const NEAREST_FIRST: [[[u8; 3]; 27]; 4] = [
    nearest_first(0),
    nearest_first(1),
    nearest_first(2),
    nearest_first(3),
];

const fn nearest_first(axes: u32) -> [[u8; 3]; 27] {
    const WEIGHT: [u32; 3] = [0, 1, 9];
    let mut out = [[0u8; 3]; 27];
    let mut key = [0u32; 27];
    let count = 3usize.pow(axes);
    let mut n = 0;
    while n < count {
        let ranks = [(n % 3) as u8, ((n / 3) % 3) as u8, (n / 9) as u8];
        let weight =
            WEIGHT[ranks[0] as usize] + WEIGHT[ranks[1] as usize] + WEIGHT[ranks[2] as usize];
        let k = weight * 32 + n as u32;
        // Insertion into the sorted prefix.
        let mut at = n;
        while at > 0 && key[at - 1] > k {
            key[at] = key[at - 1];
            out[at] = out[at - 1];
            at -= 1;
        }
        key[at] = k;
        out[at] = ranks;
        n += 1;
    }
    out
}

/// Cellular's skip bounds into `t.cellular[2]`: per row `i` (in visiting order) and table
/// entry `k`, `bound_i[k] = min over rows i' >= i of min(o_i'[k], o_i'[k + 1], o_i'[k + 2])`.
///
/// A lane whose window entry is `k` reads the outer metric `o` of exactly the entries `k`,
/// `k + 1`, `k + 2` (one per axis-0 shift), and every distance through an entry is at least
/// its `o` (`o + x^2`, `o + |x|` or `max(o, |x|)`: a float sum or maximum of non-negative
/// numbers is at least each of them). So a lane's distances through row `i` and every row
/// after it are at least its `bound_i`. A batch stops at row `i` when the distance its return
/// needs (F1, or F2 for `f2` and `f2-f1`) is below that bound on every lane: inserting `d >=
/// F1` leaves F1 and the nearest cell as they are, and `d >= F2 >= F1` leaves both
/// ([`Nearest::below`]), so the output is the same to the bit. Only the first `written`
/// entries get bounds (every entry a lane of the row reads, `k + 2 < lines`), and row 0 none
/// (it is checked with F1 = F2 = `f32::MAX`, which no finite bound exceeds). Cost per row: one
/// pass over `3^(D-1) - 1` rows of `written` entries.
#[inline(always)]
fn cellular_bounds(written: usize, combos: usize, t: &mut Tables) {
    let len = t.stride;
    let [_, outer, bound, _] = &mut t.cellular;
    // `vminps` (the numbers are never NaN).
    let least = |a: f32, b: f32| if a < b { a } else { b };
    // Row 0 needs none: the batch checks it with F1 = F2 = f32::MAX, never below a bound.
    for i in (1..combos).rev() {
        let o = &outer[i * len..][..written + 2];
        let o3 = o.iter().zip(&o[1..]).zip(&o[2..]);
        let (this, after) = bound.split_at_mut((i + 1) * len);
        let b = &mut this[i * len..][..written];
        if i + 1 == combos {
            for (bk, ((o0, o1), o2)) in b.iter_mut().zip(o3) {
                *bk = least(least(*o0, *o1), *o2);
            }
        } else {
            for ((bk, next), ((o0, o1), o2)) in b.iter_mut().zip(&after[..written]).zip(o3) {
                *bk = least(least(least(*o0, *o1), *o2), *next);
            }
        }
    }
}

/// A simplex octave's row: the outer axes' part of the skewed split into `t.simplex` (a
/// tiling octave's outer cells reduced modulo their periods, [`RowTiling`]); `false` (the row
/// goes per point) when an outer coordinate does not split.
fn simplex_row<L: Lane, const D: usize>(
    o: &Octave,
    sx: &SimplexX<L>,
    x: &[f64; D],
    t: &mut Tables,
) -> bool {
    let mut c = [0i64; 4];
    let mut row = SimplexRow {
        inside: true,
        ..SimplexRow::default()
    };
    for a in 1..D {
        // The same f64 product and split as `octave_body`.
        let Some((ca, fa)) = split(x[a] * o.freq) else {
            return false;
        };
        (c[a], row.f[a]) = (ca, fa);
        if let Some(tl) = &sx.tiling {
            c[a] = ca.rem_euclid(tl.period[a] as i64);
            row.inside &= inside_period(c[a], tl.period[a]);
        }
        row.sigma += fa;
    }
    let (n, tt) = match &sx.tiling {
        None => skew_parts(&sx.octave.sk, c.iter().sum()),
        Some(tl) => {
            let (n, tt, e, s) = tiled_skew_parts(tl, c.iter().sum());
            (row.e, row.s) = (e, s);
            (n, tt)
        }
    };
    row.t = tt;
    for (a, (base, &ca)) in row.base.iter_mut().zip(c.iter()).take(D).enumerate() {
        let b = if a == 0 { n } else { ca + n };
        row.base64[a] = b;
        *base = [b as u32, (b >> 32) as u32];
    }
    t.simplex = row;
    true
}

/// Lane `i` holds `i`: the offsets of a batch's consecutive x cells (`N <= 16`).
const IOTA: [u32; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15];

/// The hash words of x-lines `k .. k + N`, lane `i` holding x-line `k + i`.
///
/// Without tiling and with the prime hash, consecutive cells have consecutive low words (unless
/// the low word wraps inside the batch), so the words are `lo + i` and `hi` for every lane: the
/// same numbers [`words`] gives, without a per-lane loop. Otherwise, lane by lane.
#[inline(always)]
fn x_words<L: Lane>(xa: &XAxis<L>, o: &Octave, wm: Words, k: usize) -> Cell<L> {
    let c = xa.first + k as i64;
    let w = words(c, o.period[0], wm);
    if matches!(wm, Words::Prime) && o.period[0] == 0 && w.lo <= u32::MAX - L::N as u32 {
        return Cell::<L> {
            lo: L::add_u(L::splat_u(w.lo), L::load_u(&IOTA[..])),
            hi: L::splat_u(w.hi),
        };
    }
    let mut lo = L::scratch(0u32);
    let mut hi = L::scratch(0u32);
    for i in 0..L::N {
        let w = words(c + i as i64, o.period[0], wm);
        lo.as_mut()[i] = w.lo;
        hi.as_mut()[i] = w.hi;
    }
    Cell::<L> {
        lo: L::load_u(lo.as_ref()),
        hi: L::load_u(hi.as_ref()),
    }
}

/// The hash step of axis 0 for a batch of a row table's x cells ([`x_words`]), from a state
/// `pre` that is the same on every lane (the outer axes'): where axis 0 does not wrap the
/// cells are consecutive ([`LatticeHash::step_run`]).
#[inline(always)]
fn x_step<L: Lane, H: LatticeHash>(h: &H, o: &Octave, pre: L::U, w: Cell<L>) -> L::U {
    if o.period[0] == 0 {
        h.step_run::<L>(pre, w)
    } else {
        h.step::<L>(pre, w)
    }
}

/// [`x_step`]'s lattice values ([`LatticeHash::unit`] of it), through
/// [`LatticeHash::unit_run`] where the cells are consecutive.
#[inline(always)]
fn x_unit<L: Lane, H: LatticeHash>(h: &H, o: &Octave, pre: L::U, w: Cell<L>) -> L::F {
    if o.period[0] == 0 {
        h.unit_run::<L>(pre, w)
    } else {
        h.unit::<L>(h.step::<L>(pre, w))
    }
}

/// Where a row octave's values go, batch by batch.
trait Sink<L: Lane, const D: usize> {
    /// Take the octave's value `v` (native range) of batch `b`. A row loop puts every batch of
    /// the row once, in order from 0 ([`ToRow`] relies on it).
    fn put(&mut self, b: usize, v: L::F);
    /// Take the octave's value `v` and its gradient `g` (lattice units) of batch `b`, from a
    /// gradient fill's loop ([`ToGradAcc`]); a value sink keeps the value.
    #[inline(always)]
    fn put_gradient(&mut self, b: usize, v: L::F, _g: [L::F; D]) {
        self.put(b, v);
    }
}

/// One batch of a table kind, with a copy per window length (`N`, `2N`, `4N`: each lookup
/// then one, two or four permutes with no branch on the length) and one for the per-lane
/// gather. A batch whose lanes all lie within `N` cells is the common case; a fine octave's
/// batches span `2N` (frequency 1.28 cycles per sample: 10 or 11 cells per batch of 8), and
/// there the constant length saved 3.9 of the octave's 29.7 AVX2 instructions per sample
/// against a length read at run time (perlin 2D, callgrind). The common window is tested
/// first, by one comparison (`n <= N`; windows are exactly `N`, `2N` or `4N` long and
/// [`GATHER`] is the largest length): written as a `match` on the lengths, the compiler
/// tested two others before it (value 2D at 0.01 cycles per sample, 5.12 AVX2 instructions
/// per sample against 4.62).
#[inline(always)]
fn row_batch<L: Lane, const D: usize, K: RowKind>(
    state: &K::State,
    xb: &XBatch<L>,
    t: &K::View<'_>,
) -> L::F {
    let (w, n) = xb.win;
    if n as usize <= L::N {
        return K::batch::<L, D>(state, xb, t, Some((w, L::N as u32)));
    }
    if n as usize == 2 * L::N {
        return K::batch::<L, D>(state, xb, t, Some((w, 2 * L::N as u32)));
    }
    if n == GATHER {
        return K::batch::<L, D>(state, xb, t, None);
    }
    K::batch::<L, D>(state, xb, t, Some((w, 4 * L::N as u32)))
}

/// Into the fractal sums of the batches.
struct ToAcc<'a, L: Lane, const D: usize> {
    l: &'a super::Layer,
    amp: f32,
    /// Whether the layer's fractal is fBm, a field of the sink (taken by value into the
    /// octave's loop), so the branch on the fractal kind leaves the batches; read through
    /// `l`, it would be a load and a branch in every batch.
    fbm: bool,
    accs: &'a mut [Acc<L, D>],
}

impl<'a, L: Lane, const D: usize> ToAcc<'a, L, D> {
    fn new(l: &'a super::Layer, amp: f32, accs: &'a mut [Acc<L, D>]) -> Self {
        let fbm = l.fractal.is_fbm();
        ToAcc { l, amp, fbm, accs }
    }

    /// The same sink for one row octave's loop, taken by value ([`run_octave`]).
    fn reborrow(&mut self) -> ToAcc<'_, L, D> {
        ToAcc {
            l: self.l,
            amp: self.amp,
            fbm: self.fbm,
            accs: &mut *self.accs,
        }
    }
}

impl<L: Lane, const D: usize> Sink<L, D> for ToAcc<'_, L, D> {
    #[inline(always)]
    fn put(&mut self, b: usize, v: L::F) {
        let zero = L::splat(0.0);
        if self.fbm {
            self.accs[b].add_fbm::<false>(self.amp, v, [zero; D]);
            return;
        }
        self.accs[b].add::<false>(&self.l.fractal, self.l.kind_native, self.amp, v, [zero; D]);
    }
}

/// A gradient fill's simplex octave into the fractal sums of the batches: each batch's
/// gradient scaled to input units (times the octave's frequency), then value and gradient
/// into the sum, as `OctaveJob` and [`general_octave`] do per point.
struct ToGradAcc<'a, L: Lane, const D: usize> {
    l: &'a super::Layer,
    /// The octave's frequency in float32 and its amplitude.
    freq: f32,
    amp: f32,
    accs: &'a mut [Acc<L, D>],
}

impl<L: Lane, const D: usize> Sink<L, D> for ToGradAcc<'_, L, D> {
    fn put(&mut self, _b: usize, _v: L::F) {
        unreachable!("a gradient fill's octave puts its gradients")
    }

    #[inline(always)]
    fn put_gradient(&mut self, b: usize, v: L::F, mut g: [L::F; D]) {
        let f = L::splat(self.freq);
        for ga in g.iter_mut() {
            *ga = *ga * f;
        }
        self.accs[b].add::<true>(&self.l.fractal, self.l.kind_native, self.amp, v, g);
    }
}

/// A single-octave layer straight into the output row: range, clamp, store, as
/// [`finish_batch`] does after a fractal sum of one octave (which returns the octave's value).
/// Its `put` takes the row's batches in order, from the first, each once (what every row loop
/// does), and stores each into the front of what is left of the row: a length test and a
/// pointer step per batch instead of the bounds of `b N..(b + 1) N`.
struct ToRow<'a> {
    fin: Finish,
    /// The samples after the batches put so far.
    row: &'a mut [f32],
}

impl ToRow<'_> {
    /// The same sink for one row octave's loop, taken by value ([`run_octave`]).
    fn reborrow(&mut self) -> ToRow<'_> {
        ToRow {
            fin: self.fin,
            row: &mut *self.row,
        }
    }
}

impl<L: Lane, const D: usize> Sink<L, D> for ToRow<'_> {
    #[inline(always)]
    fn put(&mut self, _b: usize, v: L::F) {
        let v = self.fin.apply::<L>(v);
        if self.row.len() >= L::N {
            let (chunk, rest) = core::mem::take(&mut self.row).split_at_mut(L::N);
            L::store(v, chunk);
            self.row = rest;
        } else {
            // The row's last, partial batch.
            let mut vs = L::scratch(0.0f32);
            L::store(v, vs.as_mut());
            let n = self.row.len();
            self.row.copy_from_slice(&vs.as_ref()[..n]);
            self.row = &mut [];
        }
    }
}

/// Either sink, chosen per row octave. A simplex octave's loops take it as it is: one copy of
/// each loop serves both sinks, for a well-predicted branch per batch (the choice does not
/// change within a loop) against a batch of some hundred instructions. A type parameter would
/// compile each simplex row loop once per sink, about half of the optimiser's time on the row
/// path (docs/PERFORMANCE.md, "Build"). The table kinds' loops, a few instructions a batch and
/// cheap to compile, keep one copy per sink. Both take the sink by value, a local of the loop
/// ([`RowSink::reborrow`]): the fractal sums' weights and the row's finish need not be reloaded
/// after each store (AVX2 instructions per sample, callgrind: 8-octave simplex fBm 2D 293.3 ->
/// 288.5, simplex 3D 44.6 -> 44.3, simplex 2D 20.23 -> 20.29).
enum RowSink<'a, L: Lane, const D: usize> {
    Acc(ToAcc<'a, L, D>),
    Row(ToRow<'a>),
}

impl<L: Lane, const D: usize> RowSink<'_, L, D> {
    /// The same sink for one simplex octave's loop, taken by value (see [`run_octave`]).
    fn reborrow(&mut self) -> RowSink<'_, L, D> {
        match self {
            RowSink::Acc(s) => RowSink::Acc(s.reborrow()),
            RowSink::Row(s) => RowSink::Row(s.reborrow()),
        }
    }
}

impl<L: Lane, const D: usize> Sink<L, D> for RowSink<'_, L, D> {
    #[inline(always)]
    fn put(&mut self, b: usize, v: L::F) {
        match self {
            RowSink::Acc(s) => s.put(b, v),
            RowSink::Row(s) => Sink::<L, D>::put(s, b, v),
        }
    }
}

/// How a layer's value becomes the field's, as `Field::eval_batch` ends: the range map
/// `v * k + c` (see `to_range`) when the layer's native range is not the recipe's, then the
/// clamp to the range unless the fractal is unbounded. Read once per fill into plain numbers,
/// so the per-batch code does not reload the recipe, and with no branch per batch: every case
/// is one multiply, one add and the clamp (see [`Finish::new`]).
#[derive(Clone, Copy)]
struct Finish {
    /// The map `v * scale + offset`: the range map, or an identity to the bit.
    scale: f32,
    offset: f32,
    /// The clamp's bounds; `(-inf, inf)` for an unbounded fractal, where the clamp's two
    /// selects (`v < lo`, `hi < v`, both false for every `v`, NaN included) return `v` itself:
    /// the same bits as no clamp.
    clamp: (f32, f32),
}

impl Finish {
    /// The finish of `f`'s layer. `plus_zero`: whether an octave's value taken as the layer's
    /// is first added to 0, as a sum of octaves is (which turns -0 into +0): a one-octave fBm
    /// in the single-octave path.
    ///
    /// Each case as one `v * scale + offset`, the same bits as the operations it stands for
    /// (float32, round to nearest, NaN aside, which no row batch makes): `v * 1 = v` exactly;
    /// `v + (-0) = v` for every `v` (`+0 + -0 = +0`, `-0 + -0 = -0`), so `(1, -0)` is no map;
    /// `(1, +0)` is `v + 0`; and with a range map `(k, c)`, `(v + 0) k + c = v k + c`, since
    /// the two differ only at `v = -0`, where both are `+-0 + c = c` (`c` is never 0).
    fn new(f: &Field, plus_zero: bool) -> Finish {
        let l = &f.main;
        let (scale, offset) = match super::range_map(l.fractal.native, f.recipe.range) {
            Some(map) => map,
            None if plus_zero => (1.0, 0.0),
            None => (1.0, -0.0),
        };
        let clamp = if l.fractal.unbounded {
            (f32::NEG_INFINITY, f32::INFINITY)
        } else {
            f.range()
        };
        Finish {
            scale,
            offset,
            clamp,
        }
    }

    /// The map and the clamp.
    #[inline(always)]
    fn apply<L: Lane>(&self, v: L::F) -> L::F {
        let v = v * L::splat(self.scale) + L::splat(self.offset);
        clamp::<L>(v, self.clamp.0, self.clamp.1)
    }
}

/// Range, the clamp of the last rounding, NaN lanes, store: as `Field::eval_batch` ends (the
/// same operations as `to_range` and `clamp`; [`Finish::new`]).
#[inline(always)]
fn finish_batch<L: Lane>(
    fin: &Finish,
    v: L::F,
    nan: &L::Scratch<bool>,
    chunk: &mut [f32],
    no_nan: bool,
) {
    let v = fin.apply::<L>(v);
    if no_nan && chunk.len() == L::N {
        L::store(v, chunk);
        return;
    }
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

/// The table entries `table[cell + shift]` of every lane of a batch with window `win`, for
/// shifts `0..S`. The window's entries for every shift are one slice, so a batch pays one
/// bounds check per table, not one per shift (with the window's length a constant, the
/// shifted sub-slices are in bounds by construction).
#[inline(always)]
fn look<L: Lane, const S: usize>(table: &[f32], win: Option<(u32, u32)>, lane: L::U) -> [L::F; S] {
    let mut out = [L::splat(0.0); S];
    match win {
        Some((w, n)) => {
            let (w, n) = (w as usize, n as usize);
            let span = &table[w..w + n + S - 1];
            for (k, o) in out.iter_mut().enumerate() {
                *o = L::window_f(&span[k..k + n], lane);
            }
        }
        None => {
            for (k, o) in out.iter_mut().enumerate() {
                *o = L::gather_f(&table[k..], lane);
            }
        }
    }
    out
}

/// The row caches of a fill's octaves ([`RowCache`]): one per octave of a simplex layer, none
/// for the table kinds, which read none. A cache holds 2 x 16 corners' gradients, up to 8 KiB
/// for AVX-512 in 4D, which a fill would otherwise allocate and clear per octave (a 16 x 16
/// value grid: about 1,500 of its 16,800 AVX2 instructions, callgrind).
fn row_caches<L: Lane, const D: usize>(form: RowForm, plans: &[Plan<L>]) -> Vec<RowCache<L, D>> {
    match form {
        RowForm::Simplex(_) => plans.iter().map(|_| RowCache::new()).collect(),
        _ => Vec::new(),
    }
}

/// A simplex octave's row cache, which [`row_caches`] made.
#[inline(always)]
fn simplex_cache<L: Lane, const D: usize>(
    cache: Option<&mut RowCache<L, D>>,
) -> &mut RowCache<L, D> {
    cache.expect("every octave of a simplex layer has a row cache")
}

/// One octave of a row by its plan (`Fast` or `Simplex`), each batch's value into `sink`.
#[inline(always)]
fn run_octave<L: Lane, const D: usize>(
    form: RowForm,
    o: &Octave,
    plan: &Plan<L>,
    t: &Tables,
    cache: Option<&mut RowCache<L, D>>,
    sink: &mut RowSink<L, D>,
) {
    match plan {
        // The table kinds' batches are a few instructions, so each sink has its own loop,
        // and takes the sink by value: what `put` reads (the range map and clamp, the
        // fractal's weights) is then a field of the job, which nothing else can write, where
        // behind a reference the optimiser must reload it after every store to the row
        // (value 2D: 6.2 AVX2 instructions per sample this way, 7.0 the other, callgrind).
        Plan::Fast(xa) => match sink {
            RowSink::Acc(sink) => fast_octave::<L, D, _>(form, xa, t, sink.reborrow()),
            RowSink::Row(sink) => fast_octave::<L, D, _>(form, xa, t, sink.reborrow()),
        },
        Plan::Simplex(_) if const { no_simplex_rows::<L>() } => unreachable!("no simplex rows"),
        Plan::Simplex(sx) => {
            let cache = simplex_cache(cache);
            simplex_rows::<L, D, _, false>(form, o, sx, t, cache, sink.reborrow())
        }
        Plan::General => unreachable!("general octaves are filled per point"),
    }
}

/// One simplex octave over a row (`t.simplex` built by [`simplex_row`]), each batch's value,
/// with its gradient where `GRAD`, into `sink`.
#[inline(always)]
fn simplex_rows<L: Lane, const D: usize, S: Sink<L, D>, const GRAD: bool>(
    form: RowForm,
    o: &Octave,
    sx: &SimplexX<L>,
    t: &Tables,
    cache: &mut RowCache<L, D>,
    sink: S,
) {
    let RowForm::Simplex(Simplex { sp, grads, .. }) = form else {
        unreachable!("a simplex plan belongs to a simplex layer")
    };
    let row = &t.simplex;
    // Monomorphised per hash, unlike the table builds: a batch that misses the row cache
    // hashes its corners, and a branch on the mode at each step costs simplex 3D rows about
    // 15% more instructions (callgrind).
    match &o.hasher {
        Hasher::Prime(h) => L::outline(SimplexRowsJob::<L, _, D, _, GRAD> {
            o,
            sp,
            grads,
            h,
            sx,
            row,
            cache,
            sink,
        }),
        Hasher::Table(h) => L::outline(SimplexRowsJob::<L, _, D, _, GRAD> {
            o,
            sp,
            grads,
            h: h.as_ref(),
            sx,
            row,
            cache,
            sink,
        }),
    }
}

/// One octave of a kind with row tables over a row, each batch's value into `sink`.
#[inline(always)]
fn fast_octave<L: Lane, const D: usize, S: Sink<L, D>>(
    form: RowForm,
    xa: &XAxis<L>,
    t: &Tables,
    sink: S,
) {
    match form {
        RowForm::Value(_) => L::outline(RowsJob::<L, D, S, ValueRows> {
            form,
            xa,
            t,
            sink,
            kind: core::marker::PhantomData,
        }),
        RowForm::Perlin(_) => L::outline(RowsJob::<L, D, S, PerlinRows> {
            form,
            xa,
            t,
            sink,
            kind: core::marker::PhantomData,
        }),
        RowForm::Cellular(_) => L::outline(RowsJob::<L, D, S, CellularRows> {
            form,
            xa,
            t,
            sink,
            kind: core::marker::PhantomData,
        }),
        RowForm::Simplex(_) => unreachable!("simplex rows have no row tables"),
    }
}

/// A simplex octave over a row ([`simplex_octave`]) as a function of its own (see
/// [`BuildJob`] for why), with each batch's gradient where `GRAD` (a gradient fill's, into
/// [`ToGradAcc`]).
struct SimplexRowsJob<'a, L: Lane, H, const D: usize, S, const GRAD: bool> {
    o: &'a Octave,
    sp: &'a SimplexPlan,
    grads: &'a Gradients,
    h: &'a H,
    sx: &'a SimplexX<L>,
    row: &'a SimplexRow,
    cache: &'a mut RowCache<L, D>,
    sink: S,
}

impl<L: Lane, H: LatticeHash, const D: usize, S: Sink<L, D>, const GRAD: bool> LaneJob<L>
    for SimplexRowsJob<'_, L, H, D, S, GRAD>
{
    type Output = ();
    #[inline(always)]
    fn call(self) {
        simplex_octave::<L, H, D, S, GRAD>(
            self.o, self.sp, self.grads, self.h, self.sx, self.row, self.cache, self.sink,
        );
    }
}

/// A kind with a row form from its row tables: value, perlin or cellular. [`RowsJob`] runs
/// the one batch loop; a kind gives what its batches read from the layer (taken once per row
/// octave, so it is plainly loop-invariant to the optimiser) and one batch's value.
trait RowKind {
    /// What a batch reads besides the tables.
    type State;
    /// The state of a layer of this row form.
    fn state(form: RowForm) -> Self::State;
    /// How a batch reaches the row tables, taken once per row octave: the tables themselves,
    /// or a copy of the slices it reads, a local the optimiser keeps in registers (the
    /// tables' own headers it must reload after every store to the row): cellular's six
    /// tables per outer neighbour, value's `A`, perlin's `P` and `Q` cut to one length.
    type View<'t>;
    /// The view of this row's tables.
    fn view(t: &Tables) -> Self::View<'_>;
    /// One batch's value in the kind's native range, from the row tables (the same
    /// operations, in the same order, as the kernel's per-point `eval` after its x-lines).
    fn batch<L: Lane, const D: usize>(
        s: &Self::State,
        xb: &XBatch<L>,
        t: &Self::View<'_>,
        win: Option<(u32, u32)>,
    ) -> L::F;
}

/// The rows of cellular's four tables (jitter, outer metric, skip bound, cell value), outer
/// neighbour by outer neighbour ([`CellularView`]).
type CellularRowsIter<'t> = core::iter::Zip<
    core::iter::Zip<
        core::iter::Zip<core::slice::ChunksExact<'t, f32>, core::slice::ChunksExact<'t, f32>>,
        core::slice::ChunksExact<'t, f32>,
    >,
    core::slice::ChunksExact<'t, f32>,
>;

/// Cellular's row tables as rows per outer neighbour ([`RowKind::View`]): its batches read
/// seven entries per outer neighbour they visit.
struct CellularView<'t> {
    /// Per outer neighbour its rows of the four tables, each `stride` long (`chunks_exact`,
    /// so the optimiser knows their length; made once per row, as the iterator's set-up
    /// divides by the stride).
    rows: CellularRowsIter<'t>,
    stride: usize,
}

/// One kind's fast octave over a row as a function of its own (see [`BuildJob`] for why).
struct RowsJob<'a, L: Lane, const D: usize, S, K> {
    form: RowForm<'a>,
    xa: &'a XAxis<L>,
    t: &'a Tables,
    sink: S,
    kind: core::marker::PhantomData<K>,
}

impl<L: Lane, const D: usize, S: Sink<L, D>, K: RowKind> LaneJob<L> for RowsJob<'_, L, D, S, K> {
    type Output = ();
    /// The batches by iterator (no index check per batch).
    #[inline(always)]
    fn call(self) {
        let state = K::state(self.form);
        let t = K::view(self.t);
        let mut sink = self.sink;
        for (b, xb) in self.xa.batches.iter().enumerate() {
            sink.put(b, row_batch::<L, D, K>(&state, xb, &t));
        }
    }
}

/// One simplex octave over a row, batch by batch, with the gradients where `GRAD`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn simplex_octave<L: Lane, H: LatticeHash, const D: usize, S: Sink<L, D>, const GRAD: bool>(
    o: &Octave,
    sp: &SimplexPlan,
    grads: &Gradients,
    h: &H,
    sx: &SimplexX<L>,
    row: &SimplexRow,
    cache: &mut RowCache<L, D>,
    mut sink: S,
) {
    let wm = words_mode(o);
    // Locals, so the loop need not reload them after each store.
    let (skew32, sp, row) = (sx.octave.sk.c, sp.clone(), *row);
    // A row's cells are told apart by their low words only (see `RowCache`), so nothing is
    // kept from the row before.
    cache.valid = false;
    let tl = sx.tiling.as_deref();
    // (No closure for the batch: it would be compiled outside the backend's target-feature
    // context; a loop per case, so that each batch's code is specialised.)
    macro_rules! batches {
        ($tiled:literal, $cached:literal) => {
            for (b, xb) in sx.batches.iter().enumerate() {
                let c = if $cached { Some(&mut *cache) } else { None };
                let (v, g) = simplex_batch::<L, H, D, $tiled, GRAD>(
                    &sp, skew32, grads, h, wm, xb, &row, tl, c,
                );
                if GRAD {
                    sink.put_gradient(b, v, g);
                } else {
                    sink.put(b, v);
                }
            }
        };
    }
    // `TILED_ROWS` false (WebAssembly) makes the tiling loops dead code, compiled out.
    match (TILED_ROWS && tl.is_some(), sx.cached) {
        (false, true) => batches!(false, true),
        (false, false) => batches!(false, false),
        (true, true) => batches!(true, true),
        (true, false) => batches!(true, false),
    }
}

/// `a + b` on 64-bit numbers held as low and high words.
#[inline(always)]
fn add64<L: Lane>(a: [L::U; 2], b: [L::U; 2]) -> [L::U; 2] {
    let lo = L::add_u(a[0], b[0]);
    // A carry out of the low word exactly when the sum is below an addend.
    let carry = L::select_u(L::ge_u(lo, b[0]), L::splat_u(0), L::splat_u(1));
    [lo, L::add_u(L::add_u(a[1], b[1]), carry)]
}

/// The corner gradients of the skewed cell the last lane of the last batch that missed fell
/// in, for one simplex octave along one row: [`CellCache`](crate::kinds::simplex::CellCache)'s scheme, with the cells told apart
/// by the low words of their coordinates, which within one row is exact: the cached cell is
/// always within two batches' span of the lanes it is compared with (at most
/// `2 N ROW_CACHE_SPAN (1 + F D)` cells, far below 2^32), and the cache is emptied at each
/// row's start. The full 64-bit words are formed only on a miss.
#[derive(Clone)]
pub(super) struct RowCache<L: Lane, const D: usize> {
    valid: bool,
    /// Per axis the low word of the cached cell, on every lane.
    key: [L::U; D],
    grads: [[L::F; D]; 16],
    /// Per lane, the gradients of the old or the new cell, for a batch over both.
    mixed: [[L::F; D]; 16],
    /// A tiling octave's reduced cells near the period box's faces ([`RowTiling`]) and their
    /// reduced corners' hashes, direct-mapped by cell ([`EDGE_SLOTS`] slots, allocated at the
    /// first such cell) and kept from row to row: the rows of a fill cross the same few cells
    /// at the faces again and again, and reducing a cell's corners costs as much as a hundred
    /// samples' kernels.
    edge: Vec<Option<([i64; D], [u32; 16])>>,
}

/// Slots of [`RowCache`]'s edge memo: room for every reduced cell of a 2D octave with an
/// 8-cell period (where nearly every cell is at a face: `k_a < (1 + 2 c) P + 4 = 18`, so at most
/// 324 cells), and at longer periods for the cells at the faces that the next rows cross again.
/// A slot taken by another cell is reduced again; the result does not depend on the memo.
const EDGE_SLOTS: usize = 512;

impl<L: Lane, const D: usize> RowCache<L, D> {
    fn new() -> Self {
        RowCache {
            valid: false,
            key: [L::splat_u(0); D],
            grads: [[L::splat(0.0); D]; 16],
            mixed: [[L::splat(0.0); D]; 16],
            edge: Vec::new(),
        }
    }

    /// The hashes of the reduced corners of the tiling octave's cell `k` (`canonical_cell` of
    /// each corner), from the memo or reduced and kept.
    #[inline(always)]
    fn edge_hashes<H: LatticeHash>(
        &mut self,
        h: &H,
        tl: &RowTiling,
        k: &[i64; D],
        wm: Words,
    ) -> [u32; 16] {
        if self.edge.is_empty() {
            self.edge = vec![None; EDGE_SLOTS];
        }
        // Reduced cells are small and non-negative: a multiplicative mix of them.
        let mut mix = 0u64;
        for &ka in k {
            mix = (mix ^ ka as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        }
        let slot = (mix >> 55) as usize % EDGE_SLOTS;
        if let Some((key, hs)) = &self.edge[slot]
            && key == k
        {
            return *hs;
        }
        let hs = simplex::canonical_corner_hashes::<H, D>(h, k, tl.j, tl.g, &tl.period, wm);
        self.edge[slot] = Some((*k, hs));
        hs
    }

    /// The lanes whose low words `id` are the cell `key`'s.
    #[inline(always)]
    fn lanes_in(id: &[L::U; D], key: &[L::U; D]) -> L::M {
        // An index loop: the iterator chain compiles as a call (seen in callgrind).
        let mut m = L::eq_u(id[0], key[0]);
        #[allow(clippy::needless_range_loop)]
        for a in 1..D {
            m = L::and_m(m, L::eq_u(id[a], key[a]));
        }
        m
    }
}

/// The most `small_a = carry + o_a` can be (see [`simplex_batch`]): `w_a = (f_a + r) + c
/// sigma` with `f_a, r < 1`, `sigma < D <= 4` and `c < 0.42`, so `w_a < 3.7`, `o_a <= 3` and
/// `small_a <= 4`.
const SMALL_MAX: i64 = 4;

/// The high words of every lane's cells at offsets 0 and +1 (`k_a`, `k_a + 1`) per axis, when
/// the batch has the same on every lane; `None` when a 2^32 boundary may lie between them.
/// From the batch's bounds: `k_a` lies in `[min + base_a, max + base_a + SMALL_MAX]`, with
/// `min`, `max` the smaller and larger of its first and last lanes' x parts. The table hash
/// reads no high word.
#[inline(always)]
fn uniform_hi<const D: usize>(
    xb: &SimplexXBatch<impl Lane>,
    row: &SimplexRow,
    wm: Words,
) -> Option<[u32; 4]> {
    if let Words::Table(_) = wm {
        return Some([0; 4]);
    }
    let mut hi = [0u32; 4];
    for (a, w) in hi.iter_mut().enumerate().take(D) {
        let i = (a != 0) as usize;
        let (x0, x1) = (xb.first[i], xb.last[i]);
        let low = x0.min(x1) + row.base64[a];
        let top = x0.max(x1) + row.base64[a] + SMALL_MAX + 1;
        if low >> 32 != top >> 32 {
            return None;
        }
        *w = (low >> 32) as u32;
    }
    Some(hi)
}

/// The hash words of every lane's skewed cell and the next, per axis: `k_a = x_a + base_a +
/// small_a` (`x` from the batch, `base` from the row), masked to a table. Where `low_only`
/// (the high words are known, [`uniform_hi`]) only the low words `id` and `id + 1`; else in
/// 64 bits.
#[inline(always)]
fn cell_words<L: Lane, const D: usize>(
    xb: &SimplexXBatch<L>,
    row: &SimplexRow,
    small: &[L::U; D],
    id: &[L::U; D],
    low_only: bool,
    wm: Words,
) -> [[Cell<L>; 2]; D] {
    let zero = L::splat_u(0);
    let mut out = [[Cell { lo: zero, hi: zero }; 2]; D];
    for (a, c) in out.iter_mut().enumerate() {
        if low_only {
            c[0].lo = id[a];
            c[1].lo = L::add_u(id[a], L::splat_u(1));
        } else {
            let x = if a == 0 { xb.k0 } else { xb.n0 };
            let base = [L::splat_u(row.base[a][0]), L::splat_u(row.base[a][1])];
            let k = add64::<L>(add64::<L>(x, base), [small[a], zero]);
            let k1 = add64::<L>(k, [L::splat_u(1), zero]);
            c[0] = Cell { lo: k[0], hi: k[1] };
            c[1] = Cell {
                lo: k1[0],
                hi: k1[1],
            };
        }
        if let Words::Table(m) = wm {
            let mask = L::splat_u(m - 1);
            for w in c.iter_mut() {
                *w = Cell {
                    lo: w.lo & mask,
                    hi: zero,
                };
            }
        }
    }
    out
}

/// One batch of a simplex octave: [`simplex::skewed_split`] from the x axis's and the row's
/// parts, then [`simplex::eval`], the same numbers as `octave_body`. With
/// `j c_0 = n_0 2^25 + t_0` and `j S' = n' 2^25 + t'`, the skew of the cell sum is
/// `j S = (n_0 + n' + carry) 2^25 + t`, where `t_0 + t' = carry 2^25 + t`; so
/// `r = (t >> 1) 2^-24` and `k_a = c_a + n_0 + n' + carry + o_a`. A tiling octave (`TILED`,
/// [`RowTiling`]) has `g` for `2^25`: `carry = [t_0 + t' >= g]`, and with `t_0 2^24 = e_0 g +
/// s_0` and `t' 2^24 = e' g + s'`, `floor(t 2^24 / g) = e_0 + e' + [s_0 + s' >= g] - carry
/// 2^24`, all in 32-bit lanes. The corners come from the row cache where given and the batch
/// lies in its cells, else every lane hashes its vertices' corners (a tiling octave's cells
/// near the period box's faces, their reduced corners: [`tiled_edge`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn simplex_batch<L: Lane, H: LatticeHash, const D: usize, const TILED: bool, const GRAD: bool>(
    sp: &SimplexPlan,
    skew32: f32,
    grads: &Gradients,
    h: &H,
    wm: Words,
    xb: &SimplexXBatch<L>,
    row: &SimplexRow,
    tiling: Option<&RowTiling>,
    cache: Option<&mut RowCache<L, D>>,
) -> (L::F, [L::F; D]) {
    let (carry, r) = match tiling {
        Some(tl) if TILED => {
            let (zero, one, g) = (L::splat_u(0), L::splat_u(1), L::splat_u(tl.g as u32));
            let tt = L::add_u(xb.t0, L::splat_u(row.t));
            let carry = L::select_u(L::ge_u(tt, g), one, zero);
            let ss = L::add_u(xb.s0, L::splat_u(row.s));
            let up = L::select_u(L::ge_u(ss, g), one, zero);
            let e = L::add_u(L::add_u(xb.e0, L::splat_u(row.e)), up);
            let e = L::sub_u(e, L::shl_u(carry, 24));
            (carry, L::u_to_f(e) * L::splat(1.0 / 16_777_216.0))
        }
        _ => {
            let tt = L::add_u(xb.t0, L::splat_u(row.t));
            let carry = L::shr_u(tt, simplex::SKEW_BITS);
            let t = tt & L::splat_u((1 << simplex::SKEW_BITS) - 1);
            let r = L::u_to_f(L::shr_u(t, simplex::SKEW_BITS - 24));
            (carry, r * L::splat(1.0 / 16_777_216.0))
        }
    };
    let sigma = L::splat(row.sigma) + xb.f0;
    let cs = L::splat(skew32) * sigma;
    let mut frac = [L::splat(0.0); D];
    let mut small = [L::splat_u(0); D];
    for (a, (fr, sa)) in frac.iter_mut().zip(small.iter_mut()).enumerate() {
        let fa = if a == 0 { xb.f0 } else { L::splat(row.f[a]) };
        let w = (fa + r) + cs;
        let o = L::floor(w);
        *fr = w - o;
        *sa = L::add_u(carry, L::f_to_u(o));
    }
    // The split point without cell words, for the kernel fed with cached gradients.
    let zero = L::splat_u(0);
    let no_cells = [[Cell { lo: zero, hi: zero }; 2]; D];
    // The low words of the cells, `k_a mod 2^32` (a tiling octave's reduced cells, whole).
    let mut id = [L::splat_u(0); D];
    for (a, (i, &sa)) in id.iter_mut().zip(small.iter()).enumerate() {
        let x = if a == 0 { xb.k0[0] } else { xb.n0[0] };
        *i = L::add_u(L::add_u(x, L::splat_u(row.base[a][0])), sa);
    }
    // No closures here or below: they would be compiled outside the backend's target features.
    let Some(cache) = cache else {
        let edge = face::<L, D, TILED>(tiling, xb, row, &id);
        let cells = Cells {
            small: &small,
            id: &id,
            frac: &frac,
        };
        return hashed_batch::<L, H, D, TILED, GRAD>(
            sp, skew32, grads, h, wm, xb, row, edge, cells,
        );
    };
    let in_old = RowCache::<L, D>::lanes_in(&id, &cache.key);
    if cache.valid && L::all(in_old) {
        let p = axes::<L, D>(&frac, &no_cells);
        let g = Corners::Gradients(&cache.grads);
        return simplex::eval::<L, H, D, GRAD>(sp, skew32, grads, h, g, &p);
    }
    // A miss: the last lane's cell becomes the cached one, its corners hashed once, one corner
    // per lane ([`simplex::cell_corner_grads`]).
    let last = L::N - 1;
    let mut one = [Axis::<Scalar> {
        frac: 0.0,
        cells: [Cell { lo: 0, hi: 0 }; 3],
    }; D];
    let mut cell = [0i64; D];
    let mut key = [L::splat_u(0); D];
    for a in 0..D {
        let mut sc = L::scratch(0u32);
        L::store_u(small[a], sc.as_mut());
        let x = if a == 0 { xb.last[0] } else { xb.last[1] };
        let b = (row.base[a][0] as u64 | (row.base[a][1] as u64) << 32) as i64;
        let k = x.wrapping_add(b).wrapping_add(sc.as_ref()[last] as i64);
        cell[a] = k;
        one[a].cells[1] = words(k, 0, wm);
        one[a].cells[2] = words(k.wrapping_add(1), 0, wm);
        key[a] = L::splat_u(k as u32);
    }
    let fresh = match tiling {
        Some(tl) if TILED && !tl.wrap.holds::<D>(&cell) => {
            let hs = cache.edge_hashes(h, tl, &cell, wm);
            simplex::splat_corner_grads::<L, H, D>(h, grads, &hs)
        }
        _ => simplex::cell_corner_grads::<L, H, D>(h, grads, &one),
    };
    let in_new = RowCache::<L, D>::lanes_in(&id, &key);
    let was_valid = cache.valid;
    cache.valid = true;
    cache.key = key;
    // Lanes in the old or the new cell (a select of flags: no `or` of masks among the lane
    // operations).
    let flag = L::splat_u(1);
    let either = L::eq_u(
        L::select_u(in_old, flag, L::select_u(in_new, flag, L::splat_u(0))),
        flag,
    );
    let mixed = !L::all(in_new) && was_valid && L::all(either);
    if mixed {
        // Index loops: iterator chains here risk being compiled as calls (see `lanes_in`).
        #[allow(clippy::needless_range_loop)]
        for c in 0..1 << D {
            for a in 0..D {
                cache.mixed[c][a] = L::select(in_old, cache.grads[c][a], fresh[c][a]);
            }
        }
    }
    cache.grads[..1 << D].copy_from_slice(&fresh[..1 << D]);
    if L::all(in_new) || mixed {
        let g = if mixed { &cache.mixed } else { &cache.grads };
        let p = axes::<L, D>(&frac, &no_cells);
        return simplex::eval::<L, H, D, GRAD>(sp, skew32, grads, h, Corners::Gradients(g), &p);
    }
    let edge = face::<L, D, TILED>(tiling, xb, row, &id);
    let cells = Cells {
        small: &small,
        id: &id,
        frac: &frac,
    };
    hashed_batch::<L, H, D, TILED, GRAD>(sp, skew32, grads, h, wm, xb, row, edge, cells)
}

/// The tiling of a batch some of whose lanes' cells `id` are not their own representatives
/// (near the period box's faces), for [`hashed_batch`]; `None` where every one is: untiled,
/// always; tiled, surely where the batch and the row are inside the period box, else by the
/// exact test on the lanes. Only the batches that hash take it: a row-cache hit reads the
/// cached cell's gradients, which were reduced when it missed.
#[inline(always)]
fn face<'a, L: Lane, const D: usize, const TILED: bool>(
    tiling: Option<&'a RowTiling>,
    xb: &SimplexXBatch<L>,
    row: &SimplexRow,
    id: &[L::U; D],
) -> Option<&'a RowTiling> {
    match tiling {
        Some(tl) if TILED && !(xb.inside && row.inside) => match &tl.lanes {
            Some(t) if t.holds::<L, D>(id) => None,
            _ => Some(tl),
        },
        _ => None,
    }
}

/// A batch's split cells: per axis the small part of every lane's cell (`k_a - x_a - base_a`),
/// the cells' low words and the fractions.
#[derive(Clone, Copy)]
struct Cells<'a, L: Lane, const D: usize> {
    small: &'a [L::U; D],
    id: &'a [L::U; D],
    frac: &'a [L::F; D],
}

/// A batch the row cache does not serve: every lane hashes its vertices' corners, a tiling
/// octave's batch at the period box's faces (`edge`) its reduced corners ([`tiled_edge`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn hashed_batch<L: Lane, H: LatticeHash, const D: usize, const TILED: bool, const GRAD: bool>(
    sp: &SimplexPlan,
    skew32: f32,
    grads: &Gradients,
    h: &H,
    wm: Words,
    xb: &SimplexXBatch<L>,
    row: &SimplexRow,
    edge: Option<&RowTiling>,
    c: Cells<'_, L, D>,
) -> (L::F, [L::F; D]) {
    if let Some(tl) = edge {
        return L::outline(TiledEdgeJob::<L, D> {
            sp,
            skew32,
            grads,
            wm,
            tl,
            frac: c.frac,
            id: c.id,
        });
    }
    // A tiling octave's reduced cells are small and non-negative: high words 0.
    let hi = if TILED {
        Some([0; 4])
    } else {
        uniform_hi::<D>(xb, row, wm)
    };
    let p = axes::<L, D>(
        c.frac,
        &cell_words::<L, D>(xb, row, c.small, c.id, hi.is_some(), wm),
    );
    simplex::eval::<L, H, D, GRAD>(sp, skew32, grads, h, Corners::Lattice(hi), &p)
}

/// [`tiled_edge`] as a function of its own per lane type ([`Lane::outline`]). It runs only for
/// the batches at a period box's faces, where its per-lane reductions in 64-bit numbers cost
/// far more than a call; inlined at its call sites in every tiling loop, it cost the optimiser
/// (scalar replacement of its per-lane arrays, mostly) about 25 of the crate's 116 seconds of
/// release build on the 2-core machine (docs/PERFORMANCE.md, Build). One copy serves both
/// hash modes ([`RowTiling::hasher`]: a branch on the mode per hash step, which these rare
/// batches do not feel; callgrind counts of tiling fills unchanged), and both value and
/// gradient fills: it always computes the gradient, which value fills drop.
struct TiledEdgeJob<'a, L: Lane, const D: usize> {
    sp: &'a SimplexPlan,
    skew32: f32,
    grads: &'a Gradients,
    wm: Words,
    tl: &'a RowTiling,
    frac: &'a [L::F; D],
    id: &'a [L::U; D],
}

impl<L: Lane, const D: usize> LaneJob<L> for TiledEdgeJob<'_, L, D> {
    type Output = (L::F, [L::F; D]);
    #[inline(always)]
    fn call(self) -> Self::Output {
        let j = self;
        let h = &j.tl.hasher;
        tiled_edge::<L, Hasher, D, true>(j.sp, j.skew32, j.grads, h, j.wm, j.tl, j.frac, j.id)
    }
}

/// A tiling octave's batch of reduced cells `id` ([`RowTiling`]) of which some may lie near
/// the period box's faces: each lane's corners reduced on 32-bit lanes ([`LaneCorners`])
/// where the octave's numbers fit; else the cells are translated to their representatives
/// where every corner of every lane allows it ([`simplex::PeriodBox::translate`]) and hashed
/// as untiled ones, or each corner is reduced ([`simplex::reduced_corner_hashes`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn tiled_edge<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
    sp: &SimplexPlan,
    skew32: f32,
    grads: &Gradients,
    h: &H,
    wm: Words,
    tl: &RowTiling,
    frac: &[L::F; D],
    id: &[L::U; D],
) -> (L::F, [L::F; D]) {
    // (A match, not a closure: see `simplex_batch`.)
    let reduced = match &tl.lanes {
        Some(c) => c.corner_hashes::<L, H, D>(h, id, wm),
        None => None,
    };
    if let Some(hashes) = reduced {
        let p = axes::<L, D>(frac, &no_words::<L, D>());
        let corners = Corners::Hashes(&hashes);
        return simplex::eval::<L, H, D, GRAD>(sp, skew32, grads, h, corners, &p);
    }
    let mut kf = [L::scratch(0.0f64); D];
    let mut ks = [L::scratch(0i64); D];
    for a in 0..D {
        let mut words = L::scratch(0u32);
        L::store_u(id[a], words.as_mut());
        for (i, &k) in words.as_ref().iter().enumerate() {
            kf[a].as_mut()[i] = k as f64;
            ks[a].as_mut()[i] = k as i64;
        }
    }
    if tl.wrap.translate::<L, D>(&mut kf) {
        // Representatives are whole numbers in [0, 2^28), which always split.
        let mut cells = no_words::<L, D>();
        let mut split_all = true;
        for (c, k) in cells.iter_mut().zip(kf.iter()) {
            match L::split(k) {
                Some((_, lo, hi)) => {
                    let w = neighbour_words::<L>(lo, hi, wm);
                    *c = [w[1], w[2]];
                }
                None => split_all = false,
            }
        }
        if split_all {
            let p = axes::<L, D>(frac, &cells);
            let corners = Corners::Lattice(None);
            return simplex::eval::<L, H, D, GRAD>(sp, skew32, grads, h, corners, &p);
        }
    }
    let skew = (tl.j, tl.g);
    let bx = Some(&tl.wrap);
    let hashes = simplex::reduced_corner_hashes::<L, H, D>(h, bx, skew, &tl.period, &ks, wm, None);
    let p = axes::<L, D>(frac, &no_words::<L, D>());
    simplex::eval::<L, H, D, GRAD>(sp, skew32, grads, h, Corners::Hashes(&hashes), &p)
}

/// Cell words of 0 on every axis, for a kernel given its corners' hashes or gradients.
#[inline(always)]
fn no_words<L: Lane, const D: usize>() -> [[Cell<L>; 2]; D] {
    let zero = L::splat_u(0);
    [[Cell { lo: zero, hi: zero }; 2]; D]
}

/// The split point from its fractions and the words of its cells at offsets 0 and +1 (simplex
/// reads no other; offset -1 repeats offset 0).
#[inline(always)]
fn axes<L: Lane, const D: usize>(frac: &[L::F; D], cells: &[[Cell<L>; 2]; D]) -> [Axis<L>; D] {
    let mut p = [Axis::<L> {
        frac: frac[0],
        cells: [cells[0][0], cells[0][0], cells[0][1]],
    }; D];
    for a in 1..D {
        p[a] = Axis {
            frac: frac[a],
            cells: [cells[a][0], cells[a][0], cells[a][1]],
        };
    }
    p
}

/// Value rows: one blend per batch ([`value_batch`]).
struct ValueRows;
/// Perlin rows: two multiply-adds and a blend per batch ([`perlin_batch`]).
struct PerlinRows;
/// Cellular rows: 3^D distance updates per batch ([`cellular_batch`]).
struct CellularRows;

impl RowKind for ValueRows {
    type State = ();
    fn state(_: RowForm) {}
    /// The table `A` as a slice of the job (its pointer and length in registers; behind
    /// `&Tables` they would be reloaded in every batch).
    type View<'t> = &'t [f32];
    fn view(t: &Tables) -> &[f32] {
        &t.a
    }
    #[inline(always)]
    fn batch<L: Lane, const D: usize>(
        _: &(),
        xb: &XBatch<L>,
        a: &&[f32],
        win: Option<(u32, u32)>,
    ) -> L::F {
        value_batch::<L, D>(xb, a, win)
    }
}

/// Perlin's tables `P` and `Q` of a row ([`PerlinRows`]), cut to one length, so that a
/// batch's window is checked against it once for both.
struct PerlinView<'t> {
    p: &'t [f32],
    q: &'t [f32],
}

impl RowKind for PerlinRows {
    /// The kernel's scale.
    type State = f32;
    type View<'t> = PerlinView<'t>;
    fn view(t: &Tables) -> PerlinView<'_> {
        let n = t.a.len().min(t.b.len());
        PerlinView {
            p: &t.a[..n],
            q: &t.b[..n],
        }
    }
    fn state(form: RowForm) -> f32 {
        let RowForm::Perlin(Perlin { scale, .. }) = form else {
            unreachable!("perlin rows belong to a perlin layer")
        };
        *scale
    }
    #[inline(always)]
    fn batch<L: Lane, const D: usize>(
        scale: &f32,
        xb: &XBatch<L>,
        t: &PerlinView,
        win: Option<(u32, u32)>,
    ) -> L::F {
        perlin_batch::<L, D>(xb, t, win) * L::splat(*scale)
    }
}

impl RowKind for CellularRows {
    /// A copy of the plan: its metric and return are then loop-invariant locals, and their
    /// branches leave the batch loop.
    type State = cellular::CellularPlan;
    type View<'t> = CellularView<'t>;
    fn view(t: &Tables) -> CellularView<'_> {
        let stride = t.stride.max(1);
        let [jitter, outer, bound, value] = &t.cellular;
        let rows = jitter.chunks_exact(stride).zip(outer.chunks_exact(stride));
        let rows = rows.zip(bound.chunks_exact(stride));
        CellularView {
            rows: rows.zip(value.chunks_exact(stride)),
            stride,
        }
    }
    fn state(form: RowForm) -> cellular::CellularPlan {
        let RowForm::Cellular(cp) = form else {
            unreachable!("cellular rows belong to a cellular layer")
        };
        cp.clone()
    }
    #[inline(always)]
    fn batch<L: Lane, const D: usize>(
        cp: &cellular::CellularPlan,
        xb: &XBatch<L>,
        t: &CellularView,
        win: Option<(u32, u32)>,
    ) -> L::F {
        cellular_batch::<L, D>(cp, xb, t, win)
    }
}

/// One batch of a value octave from the row tables: the x-line values of the lane's cell and
/// the next, blended as [`value::eval`] blends them.
#[inline(always)]
fn value_batch<L: Lane, const D: usize>(
    xb: &XBatch<L>,
    a: &[f32],
    win: Option<(u32, u32)>,
) -> L::F {
    let zero = L::splat(0.0);
    let (s, lane) = (xb.s, xb.lane);
    let [a0, a1] = look::<L, 2>(a, win, lane);
    blend_x::<L, D, false>((a0, [zero; D]), (a1, [zero; D]), s, zero).0
}

/// One batch of a perlin octave from the row tables, before the kernel's scale: the two x-line
/// partial sums of the lane's cell and the next, finished as [`perlin::eval`] finishes them.
#[inline(always)]
fn perlin_batch<L: Lane, const D: usize>(
    xb: &XBatch<L>,
    t: &PerlinView,
    win: Option<(u32, u32)>,
) -> L::F {
    let zero = L::splat(0.0);
    let one = L::splat(1.0);
    let (fx, s, lane) = (xb.frac, xb.s, xb.lane);
    let [p0, p1] = look::<L, 2>(t.p, win, lane);
    let [q0, q1] = look::<L, 2>(t.q, win, lane);
    let n0 = perlin::at::<L, D, false>((p0, [zero; D]), (q0, [zero; D]), fx);
    let n1 = perlin::at::<L, D, false>((p1, [zero; D]), (q1, [zero; D]), fx - one);
    blend_x::<L, D, false>(n0, n1, s, zero).0
}

/// One value (`PERLIN` false) or perlin octave of a gradient fill over a row
/// ([`fill_gradient`]): per batch the value and gradient from the row tables
/// ([`grad_batch`]), the kernel's scale, the gradient in input units (times the octave's
/// frequency, as `OctaveJob` does), into the batch's fractal sum.
struct GradRowsJob<'a, L: Lane, const D: usize, const PERLIN: bool> {
    xa: &'a XAxis<L>,
    t: &'a Tables,
    /// The perlin kernel's scale (1 for value, not applied).
    scale: f32,
    /// The octave's frequency in float32 and its amplitude.
    freq: f32,
    amp: f32,
    l: &'a super::Layer,
    accs: &'a mut [Acc<L, D>],
}

impl<L: Lane, const D: usize, const PERLIN: bool> LaneJob<L> for GradRowsJob<'_, L, D, PERLIN> {
    type Output = ();
    #[inline(always)]
    fn call(self) {
        let l = self.l;
        let t = GradView::new::<D, PERLIN>(self.t);
        let t = &t;
        let fbm = l.fractal.is_fbm();
        let (k, f) = (L::splat(self.scale), L::splat(self.freq));
        let batches = self.xa.batches.iter().zip(&self.xa.ds);
        for ((xb, &ds), acc) in batches.zip(self.accs.iter_mut()) {
            // The common window with its length a constant, as `row_batch`.
            let (mut v, mut g) = match xb.win {
                (w, n) if n as usize <= L::N => {
                    grad_batch::<L, D, PERLIN>(xb, ds, t, Some((w, L::N as u32)))
                }
                (_, GATHER) => grad_batch::<L, D, PERLIN>(xb, ds, t, None),
                win => grad_batch::<L, D, PERLIN>(xb, ds, t, Some(win)),
            };
            if PERLIN {
                v = v * k;
                for ga in g.iter_mut() {
                    *ga = *ga * k;
                }
            }
            for ga in g.iter_mut() {
                *ga = *ga * f;
            }
            if fbm {
                acc.add_fbm::<true>(self.amp, v, g);
            } else {
                acc.add::<true>(&l.fractal, l.kind_native, self.amp, v, g);
            }
        }
    }
}

/// The tables a gradient fill's batches read ([`grad_batch`]), as slices of the job cut to one
/// length (one window check for all of them; the pointers in registers), as [`PerlinView`]:
/// `A` or `P`, perlin's `Q`, and per outer axis their derivatives. The tables a kind does not
/// read are empty.
struct GradView<'t> {
    a: &'t [f32],
    b: &'t [f32],
    ga: [&'t [f32]; 3],
    gb: [&'t [f32]; 3],
}

impl<'t> GradView<'t> {
    fn new<const D: usize, const PERLIN: bool>(t: &'t Tables) -> Self {
        let outer = D - 1;
        let mut n = t.a.len();
        for g in &t.ga[..outer] {
            n = n.min(g.len());
        }
        if PERLIN {
            n = n.min(t.b.len());
            for g in &t.gb[..outer] {
                n = n.min(g.len());
            }
        }
        let cut = |v: &'t Vec<f32>, used: bool| if used { &v[..n] } else { &v[..0] };
        let mut view = GradView {
            a: &t.a[..n],
            b: cut(&t.b, PERLIN),
            ga: [&[]; 3],
            gb: [&[]; 3],
        };
        for i in 0..3 {
            view.ga[i] = cut(&t.ga[i], i < outer);
            view.gb[i] = cut(&t.gb[i], PERLIN && i < outer);
        }
        view
    }
}

/// One batch of a value (`PERLIN` false) or perlin octave's value and gradient (lattice
/// units, before perlin's scale) from the row tables, with the curve slopes `ds` of the
/// fractions: [`value_batch`] and [`perlin_batch`] with the gradient rule, as [`value::eval`]
/// and [`perlin::eval`] compute them (an x-line's derivative along axis 0 is 0 for value and
/// is not read for perlin).
#[inline(always)]
fn grad_batch<L: Lane, const D: usize, const PERLIN: bool>(
    xb: &XBatch<L>,
    ds: L::F,
    t: &GradView,
    win: Option<(u32, u32)>,
) -> (L::F, [L::F; D]) {
    let zero = L::splat(0.0);
    let (fx, s, lane) = (xb.frac, xb.s, xb.lane);
    let [a0, a1] = look::<L, 2>(t.a, win, lane);
    let (mut ga0, mut ga1) = ([zero; D], [zero; D]);
    for a in 1..D {
        [ga0[a], ga1[a]] = look::<L, 2>(t.ga[a - 1], win, lane);
    }
    if !PERLIN {
        return blend_x::<L, D, true>((a0, ga0), (a1, ga1), s, ds);
    }
    let [q0, q1] = look::<L, 2>(t.b, win, lane);
    let (mut gb0, mut gb1) = ([zero; D], [zero; D]);
    for a in 1..D {
        [gb0[a], gb1[a]] = look::<L, 2>(t.gb[a - 1], win, lane);
    }
    let n0 = perlin::at::<L, D, true>((a0, ga0), (q0, gb0), fx);
    let n1 = perlin::at::<L, D, true>((a1, ga1), (q1, gb1), fx - L::splat(1.0));
    blend_x::<L, D, true>(n0, n1, s, ds)
}

/// The entries `row[cell + shift]` of every lane: from the window's span (`row` holds the
/// window's `n + 2` entries) or, without a window, by a per-lane gather.
#[inline(always)]
fn shifted<L: Lane>(row: &[f32], shift: usize, win: Option<(u32, u32)>, lane: L::U) -> L::F {
    match win {
        Some((_, n)) => L::window_f(&row[shift..shift + n as usize], lane),
        None => L::gather_f(&row[shift..], lane),
    }
}

/// The window's `n + 2` entries of a row (all of it without a window).
#[inline(always)]
fn span(row: &[f32], win: Option<(u32, u32)>) -> &[f32] {
    match win {
        Some((w, n)) => &row[w as usize..w as usize + n as usize + 2],
        None => row,
    }
}

/// One batch of a cellular octave from the row tables: the 3^D neighbours with the same
/// operations as [`cellular::eval`], the outer neighbours in the order of [`cellular_order`],
/// stopping where no later one can change the result ([`cellular_bounds`]).
#[inline(always)]
fn cellular_batch<L: Lane, const D: usize>(
    cp: &cellular::CellularPlan,
    xb: &XBatch<L>,
    t: &CellularView,
    win: Option<(u32, u32)>,
) -> L::F {
    let (fx, lane) = (xb.frac, xb.lane);
    let mut near = Nearest::<L>::new();
    let cell = matches!(cp.returns, CellularReturn::Cell);
    // With a window, its entries for the three shifts: in bounds once the window is (checked
    // once per batch; the window's length is a constant and every row is `stride` long).
    if let Some((w, n)) = win {
        assert!(
            w as usize + n as usize + 2 <= t.stride,
            "the row tables hold every window"
        );
    }
    let needs_f2 = matches!(cp.returns, CellularReturn::F2 | CellularReturn::F2MinusF1);
    for (((tr, or), br), vr) in t.rows.clone() {
        if near.below(needs_f2, shifted::<L>(span(br, win), 0, win, lane)) {
            break;
        }
        let (ts, os) = (span(tr, win), span(or, win));
        // Each entry read where it is used: read at once, an outer neighbour's entries spill
        // (and reading the three shifts at once measured 5-10% slower on AVX-512).
        for (sh, off0) in (-1i32..=1).enumerate() {
            let tj = shifted::<L>(ts, sh, win, lane);
            let oj = shifted::<L>(os, sh, win, lane);
            let dist =
                cellular::combine::<L>(cp.metric, oj, cellular::feature_x::<L>(off0, tj) - fx);
            let value = if cell {
                shifted::<L>(span(vr, win), sh, win, lane)
            } else {
                L::splat(0.0)
            };
            near.insert(cp, dist, value);
        }
    }
    near.finish(cp)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `LaneCorners` against the 64-bit reduction corner by corner: for every cell of the
    /// reduced range (`k_a <= k_max` on every axis), `corner_hashes` answers exactly where
    /// every corner's `N_a` lies in `[-M_a, 2 M_a)` (in 128-bit integers here), and then with
    /// `canonical_corner_hashes`' hashes, and `holds` is `PeriodBox::holds`, for both hash
    /// modes and several period sets, tied (`g` = the period) and not (`g` smaller), 2D and 3D.
    #[test]
    fn lane_corners_are_the_canonical_corners() {
        fn check<H: LatticeHash, const D: usize>(h: &H, wm: Words, period: [u64; D]) -> usize {
            let (j, g) = simplex::tiling_skew(&period);
            let lc = LaneCorners::new(j, g, &period).expect("small periods fit");
            let den = (g + D as u64 * j) as i128;
            let pmax = *period.iter().max().unwrap();
            let kmax = pmax + (j * period.iter().sum::<u64>()).div_ceil(g) + 4;
            let wrap = simplex::PeriodBox::new(j, g, &period).unwrap();
            let mut p4 = [0u64; 4];
            p4[..D].copy_from_slice(&period);
            let (mut answered, mut k) = (0, [0i64; D]);
            loop {
                let id: [u32; D] = core::array::from_fn(|a| k[a] as u32);
                let got = lc.corner_hashes::<Scalar, H, D>(h, &id, wm);
                let in_range = (0..1usize << D).all(|c| {
                    let e: [i64; D] = core::array::from_fn(|a| ((c >> a) & 1) as i64);
                    let s: i128 = (0..D).map(|a| (k[a] + e[a]) as i128).sum();
                    (0..D).all(|a| {
                        let n = (k[a] + e[a]) as i128 * den - j as i128 * s;
                        let m = period[a] as i128 * den;
                        -m <= n && n < 2 * m
                    })
                });
                assert_eq!(got.is_some(), in_range, "cell {k:?}, periods {period:?}");
                let holds = lc.holds::<Scalar, D>(&id);
                assert_eq!(holds, wrap.holds::<D>(&k), "cell {k:?}, periods {period:?}");
                if let Some(hs) = got {
                    let want = simplex::canonical_corner_hashes::<H, D>(h, &k, j, g, &p4, wm);
                    assert_eq!(
                        &hs[..1 << D],
                        &want[..1 << D],
                        "cell {k:?}, periods {period:?}"
                    );
                    answered += 1;
                }
                // The next cell of [0, k_max]^D.
                let mut a = 0;
                while a < D && k[a] == kmax as i64 {
                    k[a] = 0;
                    a += 1;
                }
                if a == D {
                    return answered;
                }
                k[a] += 1;
            }
        }
        let prime = crate::hash::PrimeHash::new(0x1234_5678_9abc_def0);
        let perm: Vec<u32> = (0..256u32).map(|i| (i * 97 + 31) % 256).collect();
        let noise: Vec<f32> = (0..256).map(|i| i as f32 / 255.0).collect();
        let table = crate::hash::TableHash::from_tables(perm, noise).unwrap();
        for (wm, hasher) in [
            (Words::Prime, Hasher::Prime(prime)),
            (Words::Table(256), Hasher::Table(std::sync::Arc::new(table))),
        ] {
            for period in [[8, 8], [6, 9], [3, 12], [64, 64]] {
                assert!(check::<Hasher, 2>(&hasher, wm, period) > 0);
            }
            for period in [[4, 4, 4], [8, 8, 16]] {
                assert!(check::<Hasher, 3>(&hasher, wm, period) > 0);
            }
        }
    }

    /// The finish's one multiply-add gives, for every range and fractal, the bits of the
    /// operations it stands for: the per-point path's `to_range` and clamp, after the fractal
    /// sum's `0 + 1 v` where `plus_zero`; -0 and the other values a multiply or add could move.
    #[test]
    fn finish_is_the_per_point_finish_to_the_bit() {
        for recipe in [
            r#"{"kind": "perlin"}"#,
            r#"{"kind": "perlin", "range": "unit"}"#,
            r#"{"kind": "value"}"#,
            r#"{"kind": "value", "range": "unit"}"#,
            r#"{"kind": "perlin", "fractal": {"type": "fbm", "octaves": 1}}"#,
            r#"{"kind": "value", "fractal": {"type": "fbm", "octaves": 1}}"#,
        ] {
            let f = Field::from_json(recipe).unwrap();
            let (lo, hi) = f.range();
            for plus_zero in [false, true] {
                let fin = Finish::new(&f, plus_zero);
                for v in [
                    -0.0f32,
                    0.0,
                    -1.0,
                    1.0,
                    0.25,
                    -0.75,
                    f32::MIN_POSITIVE,
                    -1e-45,
                    1e-45,
                    3.0,
                    f32::INFINITY,
                    f32::NEG_INFINITY,
                ] {
                    let summed = if plus_zero { 0.0 + 1.0 * v } else { v };
                    let (mapped, _) = super::super::to_range::<Scalar, 1, false>(
                        f.main.fractal.native,
                        f.recipe.range,
                        summed,
                        [0.0],
                    );
                    let want = clamp::<Scalar>(mapped, lo, hi);
                    let got = fin.apply::<Scalar>(v);
                    assert_eq!(got.to_bits(), want.to_bits(), "{recipe} {plus_zero} {v}");
                }
            }
        }
    }
}
