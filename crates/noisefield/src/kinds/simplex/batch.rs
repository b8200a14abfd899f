//! Simplex noise over a batch of lanes: the [`Kernel`] impl, the skewed split of a batch, the
//! cell cache of SIMD backends and the exact vertex reduction of tiling octaves. The kernel
//! itself, per split point, is [`super::eval`].

use super::{Corners, PeriodBox, SimplexPlan, Skew, floor_div};
use crate::error::Error;
use crate::hash::{Cell, LatticeHash};
use crate::kinds::{Batch, Kernel, LayerSpec, Octave, RowForm, words_mode};
use crate::lanes::{Lane, Scalar};
use crate::lattice::{Axis, Gradients, Words, corner_hashes, neighbour_words, words};
use crate::recipe::OutputRange;
use std::sync::Arc;

/// A compiled simplex layer: the unskew and scale of its dimension, its gradient set and each
/// octave's skew.
#[derive(Clone, Debug)]
pub struct Simplex {
    /// Unskew factor and scale.
    pub sp: SimplexPlan,
    /// The gradient set of the dimension.
    pub grads: Arc<Gradients>,
    /// Per octave (`Octave::index`), its skew.
    pub octaves: Vec<SimplexOctave>,
}

/// One simplex octave's skew.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimplexOctave {
    /// The skew: `F` as float32 over 2^25 ([`Skew::regular`]), or a tiling octave's `j / g`.
    pub sk: Skew,
    /// On a tiling field, `(j, g)` of the skew, for the exact vertex reduction; tiling is told
    /// by this, never by the skew's denominator, which a tiling octave with a period gcd of
    /// 2^25 shares with the untiled skew.
    pub canon: Option<(u64, u64)>,
    /// On a tiling field, the octave's period lattice for translating whole batches of cells
    /// to their representatives ([`PeriodBox::translate`]); `None` untiled or where the
    /// periods are too large for it.
    pub wrap: Option<PeriodBox>,
}

impl Kernel for Simplex {
    const GRADIENT: bool = true;
    const BATCH_CACHE: bool = true;

    fn compile(s: &LayerSpec) -> Result<Self, Error> {
        Ok(Simplex {
            sp: SimplexPlan {
                g: super::skew(s.dims).1 as f32,
                scale: super::scale(s.dims),
            },
            grads: Arc::new(Gradients::new(s.dims)),
            octaves: Vec::new(),
        })
    }

    /// Each octave's skew: the float32 `F` untiled, the octave's periods' skew when tiling
    /// ([`super::tiling_skew`]).
    fn prepare(&mut self, spec: &LayerSpec, octaves: &[Octave]) -> Result<(), Error> {
        let d = spec.dims;
        self.octaves = octaves
            .iter()
            .map(|o| match spec.period {
                None => SimplexOctave {
                    sk: Skew::regular(d),
                    canon: None,
                    wrap: None,
                },
                Some(_) => {
                    let (j, g) = super::tiling_skew(&o.period[..d]);
                    SimplexOctave {
                        sk: Skew::tiling(j, g),
                        canon: Some((j, g)),
                        wrap: PeriodBox::new(j, g, &o.period[..d]),
                    }
                }
            })
            .collect();
        Ok(())
    }

    fn row_form(&self) -> Option<RowForm<'_>> {
        Some(RowForm::Simplex(self))
    }

    const NATIVE: OutputRange = OutputRange::Signed;

    /// The skewed split of the batch ([`super::skewed_split`]), the vertices' corners (from the
    /// cell cache, hashed, or reduced modulo the period lattice when tiling), then the kernel.
    #[inline(always)]
    fn octave<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
        &self,
        b: Batch<'_, L, H, D>,
    ) -> (L::F, [L::F; D]) {
        let Batch {
            o,
            h,
            u: us,
            nan,
            cache,
        } = b;
        let w = words_mode(o);
        let so = &self.octaves[o.index];
        let mut ks = [L::scratch(0i64); D];
        let (p, reduced) = simplex_split::<L, D>(so, us, w, nan, &mut ks);
        // Initialised only on the paths that hash (a cache hit needs no scratch).
        let hashes: [L::U; 16];
        let corners = match so.canon {
            // A tiling octave whose batch the split could not translate to its reduced cells
            // (a cell on the edge of the period box) reduces each corner.
            Some(skew) if !reduced => {
                let bx = so.wrap.as_ref();
                hashes = reduced_corner_hashes::<L, H, D>(h, bx, skew, &o.period, &ks, w, cache);
                Corners::Hashes(&hashes)
            }
            // Untiled, or tiled and translated: the split's cell words name the (reduced)
            // cells, whose corners are hashed as untiled ones.
            _ => match cache {
                Some(c) => match c.corners::<H>(h, &self.grads, &p) {
                    Some(g) => Corners::Gradients(g),
                    None => Corners::Lattice(uniform_hi::<L, D>(&p)),
                },
                // The scalar reference hashes all the cell's corners and selects among
                // them: a second route to the same states that the SIMD backends (the
                // vertices' corners only) are tested against.
                None if L::N == 1 => {
                    hashes = corner_hashes::<L, H, D>(h, &p);
                    Corners::Hashes(&hashes)
                }
                None => Corners::Lattice(uniform_hi::<L, D>(&p)),
            },
        };
        super::eval::<L, H, D, GRAD>(&self.sp, so.sk.c, &self.grads, h, corners, &p)
    }
}

/// Each corner's gradient from its hash state `hs[c]` (corner `c` has offset `(c >> a) & 1` on
/// axis `a`), on every lane of entry `c`.
#[inline(always)]
pub(crate) fn splat_corner_grads<L: Lane, H: LatticeHash, const D: usize>(
    h: &H,
    grads: &Gradients,
    hs: &[u32; 16],
) -> [[L::F; D]; 16] {
    let mut fresh = [[L::splat(0.0); D]; 16];
    for (g, &c) in fresh.iter_mut().zip(hs.iter()).take(1 << D) {
        let gc = grads.pick::<Scalar, D>(h.bits::<Scalar>(c));
        for (ga, &x) in g.iter_mut().zip(gc.iter()) {
            *ga = L::splat(x);
        }
    }
    fresh
}

/// The gradients of the 2^D corners of one cell (`one[a]`: the cell's words on axis `a` at
/// offset 0, `cells[1]`, and +1, `cells[2]`), each on every lane of its entry, for the simplex
/// caches' misses. The same states as [`corner_hashes`]: on SIMD backends one corner per lane,
/// lane `i` of pass `p` taking corner `c = p N + i` and stepping its hash innermost axis first
/// with the words of offset `(c >> a) & 1`, so `D` steps a pass and `2^D / N` passes (2D and
/// 3D: one pass with AVX2); on the scalar backend [`corner_hashes`] itself, whose corners share
/// their prefixes (`2 + 4 + ... + 2^D` steps). A step is one MurmurHash3 block per word. Cost:
/// about 190 AVX2 instructions for a 2D miss, about 90 fewer than on one scalar lane
/// (at frequency 0.01 one simplex 2D row batch in seven misses; docs/PERFORMANCE.md, "Simplex,
/// coarse octaves").
#[inline(always)]
pub(crate) fn cell_corner_grads<L: Lane, H: LatticeHash, const D: usize>(
    h: &H,
    grads: &Gradients,
    one: &[Axis<Scalar>; D],
) -> [[L::F; D]; 16] {
    if L::N == 1 {
        return splat_corner_grads::<L, H, D>(h, grads, &corner_hashes::<Scalar, H, D>(h, one));
    }
    let corners = 1usize << D;
    let mut fresh = [[L::splat(0.0); D]; 16];
    let mut lane = L::scratch(0u32);
    for (i, x) in lane.as_mut().iter_mut().enumerate() {
        *x = i as u32;
    }
    let lane = L::load_u(lane.as_ref());
    let bit = L::splat_u(1);
    // A `while` over the passes and index loops: no iterator adapters or closures around lane
    // operations (compiled outside the backend's target-feature context, or as calls).
    let mut pass = 0;
    while pass < corners {
        let c = L::add_u(lane, L::splat_u(pass as u32));
        let mut st = h.start::<L>();
        for a in (0..D).rev() {
            let up = L::eq_u(L::shr_u(c, a as u32) & bit, bit);
            let (c0, c1) = (one[a].cell(0), one[a].cell(1));
            let cell = Cell {
                lo: L::select_u(up, L::splat_u(c1.lo), L::splat_u(c0.lo)),
                hi: L::select_u(up, L::splat_u(c1.hi), L::splat_u(c0.hi)),
            };
            st = h.step::<L>(st, cell);
        }
        let g = grads.pick::<L, D>(h.bits::<L>(st));
        for (a, &ga) in g.iter().enumerate() {
            let mut sc = L::scratch(0.0f32);
            L::store(ga, sc.as_mut());
            let got = sc.as_ref();
            let mut i = 0;
            while i < L::N && pass + i < corners {
                fresh[pass + i][a] = L::splat(got[i]);
                i += 1;
            }
        }
        pass += L::N;
    }
    fresh
}

/// The corner gradients of one simplex cell, for one octave: the cell the last lane of the
/// last batch that missed fell in.
///
/// Consecutive batches of a grid row (or of a coherent point array) mostly lie in one cell when
/// the wavelength spans many samples; they then skip the 2 + 4 + ... + 2^D hash steps of the
/// cell's corners and their gradient picks. A batch that is not wholly in the cached cell
/// makes its last lane's cell the cached one, whose corner gradients are computed once, one
/// corner per lane ([`cell_corner_grads`]; every lane of the result is the same number); where
/// the batch lies in the old and the new cell (a row crossing one cell boundary), each lane
/// takes its cell's gradients by a select, so that batch needs no per-lane hashing either.
/// Only a batch over three or more cells hashes its own vertices' corners lane by lane
/// ([`super::vertex_hashes`]). A lane is in a cell when its cell words
/// (offset 0) on every axis equal the cell's; that fixes the +1 cells' words too (for table
/// hashes `(c + 1) mod m` follows from `c mod m`). A tiling octave's batches come here only
/// when the split translated them to their reduced cells ([`PeriodBox::translate`]), whose
/// words then key the cache as an untiled cell's do. The cached gradients are the very numbers the hashing would give, so the
/// output does not depend on the cache. Octaves whose batches rarely share cells (fine octaves
/// of a fractal) stop trying after [`CellCache::TRIAL`] batches. Used on SIMD backends only,
/// so the scalar reference always hashes.
#[derive(Clone, Copy)]
pub(crate) struct CellCache<L: Lane, const D: usize> {
    valid: bool,
    /// Batches looked up so far, and how many of them needed no per-lane hashing (both stop
    /// counting at `TRIAL`).
    tries: u32,
    hits: u32,
    /// Per axis the words `cells[1].lo, cells[1].hi` of the cached cell, on every lane.
    key: [[L::U; 2]; D],
    /// Corner `c`'s gradient (see [`super::Corners`]), on every lane.
    grads: [[L::F; D]; 16],
    /// Per lane, the gradients of the old or the new cell, for a batch over both.
    mixed: [[L::F; D]; 16],
    /// A tiling octave's last skewed cell reduced corner by corner and its corners' hashes
    /// ([`tiled_lane_hashes`]): the lanes of a batch on the edge of the period box mostly lie
    /// in one or two cells, and the next such batch often in the same.
    tiled: Option<([i64; D], [u32; 16])>,
}

impl<L: Lane, const D: usize> CellCache<L, D> {
    /// After this many batches the cache stays in use only if at least a quarter of them
    /// needed no per-lane hashing.
    const TRIAL: u32 = 64;

    pub(crate) fn new() -> Self {
        CellCache {
            valid: false,
            tries: 0,
            hits: 0,
            key: [[L::splat_u(0); 2]; D],
            grads: [[L::splat(0.0); D]; 16],
            mixed: [[L::splat(0.0); D]; 16],
            tiled: None,
        }
    }

    /// The lanes whose cell words `words` are the cell `key`'s.
    #[inline(always)]
    fn lanes_in(words: &[[L::U; 2]; D], key: &[[L::U; 2]; D]) -> L::M {
        let mut m = L::eq_u(words[0][0], key[0][0]);
        for (w, k) in words.iter().zip(key.iter()) {
            for i in 0..2 {
                m = L::and_m(m, L::eq_u(w[i], k[i]));
            }
        }
        m
    }

    /// The corner gradients of every lane of the batch `p` where the cache has them (see the
    /// type's documentation); `None` where the batch must hash (or, `tiling`, reduce) lane by
    /// lane. (No closure: it would be compiled outside the backend's target-feature context.)
    #[inline(always)]
    pub(crate) fn corners<'a, H: LatticeHash>(
        &'a mut self,
        h: &H,
        grads: &Gradients,
        p: &[Axis<L>; D],
    ) -> Option<&'a [[L::F; D]; 16]> {
        if self.tries >= Self::TRIAL && self.hits < Self::TRIAL / 4 {
            return None;
        }
        let mut words = [[L::splat_u(0); 2]; D];
        for (w, pa) in words.iter_mut().zip(p.iter()) {
            *w = [pa.cells[1].lo, pa.cells[1].hi];
        }
        let counting = self.tries < Self::TRIAL;
        self.tries += counting as u32;
        let in_old = Self::lanes_in(&words, &self.key);
        if self.valid && L::all(in_old) {
            self.hits += counting as u32;
            return Some(&self.grads);
        }
        // The last lane's cell becomes the cached one: where a batch crosses a cell boundary,
        // the next batch of a row (in either direction of travel) usually lies wholly in the
        // cell its last lane reached. Its corners are hashed and picked once, one per lane.
        let last = L::N - 1;
        let mut one = [Axis::<Scalar> {
            frac: 0.0,
            cells: [Cell { lo: 0, hi: 0 }; 3],
        }; D];
        let mut key = [[L::splat_u(0); 2]; D];
        for a in 0..D {
            // Offsets 0 and +1 (simplex reads no other).
            for c in 1..3 {
                let mut s = L::scratch(0u32);
                L::store_u(p[a].cells[c].lo, s.as_mut());
                one[a].cells[c].lo = s.as_ref()[last];
                L::store_u(p[a].cells[c].hi, s.as_mut());
                one[a].cells[c].hi = s.as_ref()[last];
            }
            key[a] = [
                L::splat_u(one[a].cells[1].lo),
                L::splat_u(one[a].cells[1].hi),
            ];
        }
        let fresh = cell_corner_grads::<L, H, D>(h, grads, &one);
        let in_new = Self::lanes_in(&words, &key);
        let was_valid = self.valid;
        self.valid = true;
        self.key = key;
        if L::all(in_new) {
            self.hits += counting as u32;
            self.grads[..1 << D].copy_from_slice(&fresh[..1 << D]);
            return Some(&self.grads);
        }
        // Lanes in the old or the new cell (no `or` of masks among the lane operations: a
        // select of flags).
        let flag = L::splat_u(1);
        let zero = L::splat_u(0);
        let either = L::eq_u(
            L::select_u(in_old, flag, L::select_u(in_new, flag, zero)),
            flag,
        );
        if was_valid && L::all(either) {
            self.hits += counting as u32;
            for ((m, g), f) in self
                .mixed
                .iter_mut()
                .zip(&self.grads)
                .zip(&fresh)
                .take(1 << D)
            {
                for ((ma, &ga), &fa) in m.iter_mut().zip(g).zip(f) {
                    *ma = L::select(in_old, ga, fa);
                }
            }
            self.grads[..1 << D].copy_from_slice(&fresh[..1 << D]);
            return Some(&self.mixed);
        }
        self.grads[..1 << D].copy_from_slice(&fresh[..1 << D]);
        None
    }
}

/// The high words of every axis' cells at offsets 0 and +1, when they are the same on every
/// lane (see [`super::Corners::Lattice`]); `None` otherwise.
#[inline(always)]
pub(crate) fn uniform_hi<L: Lane, const D: usize>(p: &[Axis<L>; D]) -> Option<[u32; 4]> {
    let mut hi = [0u32; 4];
    for (w, pa) in hi.iter_mut().zip(p.iter()) {
        let mut s = L::scratch(0u32);
        L::store_u(pa.cells[1].hi, s.as_mut());
        *w = s.as_ref()[0];
        let all = L::splat_u(*w);
        if !L::all(L::and_m(
            L::eq_u(pa.cells[1].hi, all),
            L::eq_u(pa.cells[2].hi, all),
        )) {
            return None;
        }
    }
    Some(hi)
}

/// What a tiling octave's vertex reduction needs: the batch's skewed cells (from
/// [`simplex_split`]), the skew `j / g`, the octave's periods and its hash words.
pub(crate) struct Tiling<'a, L: Lane, const D: usize> {
    ks: &'a [L::Scratch<i64>; D],
    j: u64,
    g: u64,
    period: &'a [u64; 4],
    words: Words,
}

impl<L: Lane, const D: usize> Tiling<'_, L, D> {
    /// Lane `i`'s skewed cell.
    #[inline(always)]
    fn cell(&self, i: usize) -> [i64; D] {
        let mut k = [0i64; D];
        for (ka, ks) in k.iter_mut().zip(self.ks.iter()) {
            *ka = ks.as_ref()[i];
        }
        k
    }
}

/// A tiling octave's corner hashes, lane by lane: each lane's cell reduced modulo the period
/// lattice ([`canonical_corner_hashes`]). The reduction is a function of the skewed cell alone,
/// so with a `cache` (SIMD backends) a lane in the cell of the lane before it, or of the last
/// batch, takes that cell's hashes; the scalar reference reduces every lane.
#[inline(always)]
fn tiled_lane_hashes<L: Lane, H: LatticeHash, const D: usize>(
    h: &H,
    t: &Tiling<'_, L, D>,
    cache: Option<&mut CellCache<L, D>>,
) -> [L::U; 16] {
    let mut memo = cache.as_ref().and_then(|c| c.tiled);
    let mut c = [L::scratch(0u32); 16];
    for i in 0..L::N {
        let k = t.cell(i);
        let ci = match memo {
            Some((mk, mh)) if mk == k => mh,
            _ => {
                let ci = canonical_corner_hashes::<H, D>(h, &k, t.j, t.g, t.period, t.words);
                if L::N > 1 {
                    memo = Some((k, ci));
                }
                ci
            }
        };
        for (ck, &x) in c.iter_mut().zip(ci.iter()).take(1 << D) {
            ck.as_mut()[i] = x;
        }
    }
    if let Some(cache) = cache {
        cache.tiled = memo;
    }
    let mut lanes = [L::splat_u(0); 16];
    for (l, ck) in lanes.iter_mut().zip(c.iter()) {
        *l = L::load_u(ck.as_ref());
    }
    lanes
}

/// A simplex octave's split of a batch, lane by lane ([`super::skewed_split`]): per axis the
/// skewed fraction and the words of the skewed cell (offset 0) and the next (+1), which is all
/// the simplex kernel reads, and, for a tiling octave's exact reduction, the skewed cells
/// themselves (into `ks`). A lane that does not split is marked in `nan`. The flag is `true`
/// where a tiling octave's cells were translated to their representatives on all lanes
/// ([`PeriodBox::translate`]), so that the words are those of the reduced cells; `false` for
/// an untiled octave and where the tiling octave's corners must be reduced one by one.
#[inline(always)]
pub(crate) fn simplex_split<L: Lane, const D: usize>(
    so: &SimplexOctave,
    us: &[L::Scratch<f64>; D],
    wm: Words,
    nan: &mut L::Scratch<bool>,
    ks: &mut [L::Scratch<i64>; D],
) -> ([Axis<L>; D], bool) {
    let vector_words = match wm {
        Words::Prime => true,
        Words::Table(m) => m.is_power_of_two(),
    };
    if L::N > 1
        && vector_words
        && let Some(p) = simplex_split_lanes::<L, D>(so, us, wm, ks)
    {
        return p;
    }
    let mut frac = [L::scratch(0.0f32); D];
    let mut lo = [[L::scratch(0u32); 2]; D];
    let mut hi = [[L::scratch(0u32); 2]; D];
    for i in 0..L::N {
        let mut u = [0.0f64; D];
        for a in 0..D {
            u[a] = us[a].as_ref()[i];
        }
        let Some((k, fv)) = super::skewed_split::<D>(&u, &so.sk) else {
            // The lane's value is discarded (NaN), but its words still reach the cell cache,
            // which keys on the offset-0 words and takes the +1 words from the same lane: the
            // lane is given cell 0's words on both offsets, as a lane split into cell 0 has,
            // so that cell 0 is never cached with the wrong +1 corners.
            nan.as_mut()[i] = true;
            for a in 0..D {
                for e in 0..2 {
                    let w = words(e as i64, 0, wm);
                    lo[a][e].as_mut()[i] = w.lo;
                    hi[a][e].as_mut()[i] = w.hi;
                }
            }
            continue;
        };
        for a in 0..D {
            frac[a].as_mut()[i] = fv[a];
            ks[a].as_mut()[i] = k[a];
            for e in 0..2 {
                let w = words(k[a] + e as i64, 0, wm);
                lo[a][e].as_mut()[i] = w.lo;
                hi[a][e].as_mut()[i] = w.hi;
            }
        }
    }
    let mut p = [Axis::<L>::zero(); D];
    for (a, pa) in p.iter_mut().enumerate() {
        pa.frac = L::load(frac[a].as_ref());
        for e in 0..2 {
            pa.cells[e + 1] = Cell {
                lo: L::load_u(lo[a][e].as_ref()),
                hi: L::load_u(hi[a][e].as_ref()),
            };
        }
    }
    (p, false)
}

/// Below this bound on `|u_0| + ... + |u_{D-1}|` a batch's skewed split runs on all lanes at
/// once ([`simplex_split_lanes`]): every integer it forms is then exact in f64 and every
/// skewed cell `|k_a| < (1 + F) 2^50 + 3` is inside [`Lane::split`]'s range.
const SIMPLEX_LANES_MAX: f64 = 1_125_899_906_842_624.0; // 2^50

/// A tiling octave's skew denominator `g` up to this splits on all lanes
/// ([`simplex_split_lanes`]): `j S_lo < j g < 2^52` and `t 2^24 + g < 2^53` stay exact in f64.
const TILING_LANES_MAX_G: u64 = 1 << 26;

/// [`super::skewed_split`] on every lane at once, with the integers held in f64 (lane-wise
/// loops, which the compiler vectorises), exactly. With `S = S_hi g + S_lo`
/// (`0 <= S_lo < g`), `j S_lo = q g + t` (`0 <= t < g`) gives `n = j S_hi + q` and the
/// remainder `t`, every product below 2^53; `r = floor(t 2^24 / g) 2^-24`. For the untiled
/// skew `g = 2^25` the quotients are shifts (`floor` of a product by `2^-25`, exact); for a
/// tiling octave's `g` they are products by `1 / g`, floored and corrected by one
/// ([`super::floor_div`]), so the same integers as [`Skew::of_sum`]'s. The cell words
/// then come from [`Lane::split`] of the (whole) skewed cells; a tiling octave's cells go to
/// `ks`, and then, where [`PeriodBox::translate`] can, are translated to their representatives
/// before the words are formed (the flag, as [`simplex_split`]'s). `None` (the caller splits
/// lane by lane) when a lane is not finite or beyond [`SIMPLEX_LANES_MAX`], or `g` is beyond
/// [`TILING_LANES_MAX_G`].
#[inline(always)]
fn simplex_split_lanes<L: Lane, const D: usize>(
    so: &SimplexOctave,
    us: &[L::Scratch<f64>; D],
    wm: Words,
    ks: &mut [L::Scratch<i64>; D],
) -> Option<([Axis<L>; D], bool)> {
    let sk = &so.sk;
    let regular = sk.g == 1 << super::SKEW_BITS;
    if !regular && sk.g > TILING_LANES_MAX_G {
        return None;
    }
    let mut total = L::scratch(0.0f64);
    for ua in us.iter() {
        for (t, &u) in total.as_mut().iter_mut().zip(ua.as_ref()) {
            *t += u.abs();
        }
    }
    let mut ok = true;
    for &t in total.as_ref().iter() {
        ok &= t < SIMPLEX_LANES_MAX; // false for NaN
    }
    if !ok {
        return None;
    }
    // 1. The axis splits, as `lattice::split`: floor, the fraction rounded to f32, and a
    //    fraction that rounds up to 1 moved to the next cell.
    let mut cf = [L::scratch(0.0f64); D];
    let mut ff = [L::scratch(0.0f32); D];
    for a in 0..D {
        let (ua, ca, fa) = (us[a].as_ref(), cf[a].as_mut(), ff[a].as_mut());
        for i in 0..L::N {
            let c = ua[i].floor();
            let f = (ua[i] - c) as f32;
            let up = f >= 1.0;
            fa[i] = if up { 0.0 } else { f };
            ca[i] = if up { c + 1.0 } else { c };
        }
    }
    // 2. The skew of the cell sum, n and r.
    let j = sk.j as f64;
    const TWO25: f64 = (1u64 << super::SKEW_BITS) as f64;
    let mut nf = L::scratch(0.0f64);
    let mut rf = L::scratch(0.0f32);
    if regular {
        for i in 0..L::N {
            let mut s = 0.0f64;
            for ca in cf.iter() {
                s += ca.as_ref()[i];
            }
            let s_hi = (s * (1.0 / TWO25)).floor();
            let s_lo = s - s_hi * TWO25;
            let p = j * s_lo;
            let q = (p * (1.0 / TWO25)).floor();
            let t = p - q * TWO25;
            nf.as_mut()[i] = j * s_hi + q;
            rf.as_mut()[i] = ((t * 0.5).floor() * (1.0 / 16_777_216.0)) as f32;
        }
    } else {
        let g = sk.g as f64;
        let inv_g = 1.0 / g;
        for i in 0..L::N {
            let mut s = 0.0f64;
            for ca in cf.iter() {
                s += ca.as_ref()[i];
            }
            let (s_hi, s_lo) = floor_div(s, g, inv_g);
            let (q, t) = floor_div(j * s_lo, g, inv_g);
            nf.as_mut()[i] = j * s_hi + q;
            let (e, _) = floor_div(t * 16_777_216.0, g, inv_g);
            rf.as_mut()[i] = (e * (1.0 / 16_777_216.0)) as f32;
        }
    }
    // 3. The skewed fractions in f32, as `skewed_split` orders them.
    let r = L::load(rf.as_ref());
    let mut f = [L::splat(0.0); D];
    for (fa, s) in f.iter_mut().zip(ff.iter()) {
        *fa = L::load(s.as_ref());
    }
    let mut sigma = L::splat(0.0);
    for &fa in f.iter().skip(1) {
        sigma = sigma + fa;
    }
    sigma = sigma + f[0];
    let cs = L::splat(sk.c) * sigma;
    let mut p = [Axis::<L>::zero(); D];
    let mut kf = [L::scratch(0.0f64); D];
    for a in 0..D {
        let w = (f[a] + r) + cs;
        let ofl = L::floor(w);
        p[a].frac = w - ofl;
        let mut os = L::scratch(0.0f32);
        L::store(ofl, os.as_mut());
        // 4. The skewed cell `c_a + n + o_a`, a whole number below 2^51.
        for i in 0..L::N {
            kf[a].as_mut()[i] = cf[a].as_ref()[i] + nf.as_ref()[i] + os.as_ref()[i] as f64;
        }
        if so.canon.is_some() {
            for (kk, &x) in ks[a].as_mut().iter_mut().zip(kf[a].as_ref()) {
                *kk = x as i64;
            }
        }
    }
    // 5. A tiling octave's cells translated to their representatives where every corner of
    //    every lane reduces by one translation.
    let reduced = match &so.wrap {
        Some(bx) => bx.translate::<L, D>(&mut kf),
        None => false,
    };
    if so.canon.is_some() && !reduced {
        // The words are not read: the caller reduces each lane's corners from `ks`.
        return Some((p, false));
    }
    for (pa, k) in p.iter_mut().zip(kf.iter()) {
        let (_, lo, hi) = L::split(k)?;
        let c = neighbour_words::<L>(lo, hi, wm);
        pa.cells[1] = c[1];
        pa.cells[2] = c[2];
    }
    Some((p, reduced))
}

/// A tiling octave's corner hashes of a batch's skewed cells `ks`, each corner reduced modulo
/// the period lattice of the skew `(j, g)` and the periods: on all lanes at once
/// ([`box_corner_hashes`]) where the octave's [`PeriodBox`] `bx` allows; the scalar
/// reference, and cells beyond the box's exact range, corner by corner in integers
/// ([`tiled_lane_hashes`], which keeps its last cell in the `cache` where given).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn reduced_corner_hashes<L: Lane, H: LatticeHash, const D: usize>(
    h: &H,
    bx: Option<&PeriodBox>,
    (j, g): (u64, u64),
    period: &[u64; 4],
    ks: &[L::Scratch<i64>; D],
    w: Words,
    cache: Option<&mut CellCache<L, D>>,
) -> [L::U; 16] {
    match box_corner_hashes::<L, H, D>(h, bx, &whole::<L, D>(ks), w) {
        Some(hs) => hs,
        None => {
            let tiling = Tiling {
                ks,
                j,
                g,
                period,
                words: w,
            };
            tiled_lane_hashes::<L, H, D>(h, &tiling, cache)
        }
    }
}

/// A tiling octave's corner hashes on all lanes at once: each lane's cell `kf` (whole numbers
/// in f64), its corners reduced by [`PeriodBox::corners`] and hashed innermost axis first, as
/// [`canonical_corner_hashes`] hashes them. `None` on the scalar reference (which reduces in
/// integers), without a [`PeriodBox`] (`bx`), for a table hash whose size is not a power of
/// two, and beyond the box's exact range.
#[inline(always)]
fn box_corner_hashes<L: Lane, H: LatticeHash, const D: usize>(
    h: &H,
    bx: Option<&PeriodBox>,
    kf: &[L::Scratch<f64>; D],
    w: Words,
) -> Option<[L::U; 16]> {
    let bx = bx?;
    let mask = match w {
        _ if L::N == 1 => return None,
        Words::Prime => None,
        Words::Table(m) if m.is_power_of_two() => Some(L::splat_u(m - 1)),
        Words::Table(_) => return None,
    };
    let mut corners = [[L::scratch(0.0f64); D]; 16];
    if !bx.corners::<L, D>(kf, &mut corners) {
        return None;
    }
    let mut out = [L::splat_u(0); 16];
    for (o, kc) in out.iter_mut().zip(corners.iter()).take(1 << D) {
        let mut s = h.start::<L>();
        for a in (0..D).rev() {
            let (_, lo, hi) = L::split(&kc[a])?;
            let cell = match mask {
                None => Cell { lo, hi },
                Some(mk) => Cell {
                    lo: lo & mk,
                    hi: L::splat_u(0),
                },
            };
            s = h.step::<L>(s, cell);
        }
        *o = s;
    }
    Some(out)
}

/// Integer cells as f64 lanes (exact below 2^53, which every skewed cell the split forms is).
#[inline(always)]
fn whole<L: Lane, const D: usize>(ks: &[L::Scratch<i64>; D]) -> [L::Scratch<f64>; D] {
    let mut kf = [L::scratch(0.0f64); D];
    for (kfa, ka) in kf.iter_mut().zip(ks.iter()) {
        for (x, &y) in kfa.as_mut().iter_mut().zip(ka.as_ref()) {
            *x = y as f64;
        }
    }
    kf
}

/// Corner hashes of the tiling simplex cell `base`: each corner reduced modulo the period
/// lattice first ([`super::canonical_corners`]), then hashed innermost axis first.
pub(crate) fn canonical_corner_hashes<H: LatticeHash, const D: usize>(
    h: &H,
    base: &[i64; D],
    j: u64,
    g: u64,
    period: &[u64; 4],
    w: Words,
) -> [u32; 16] {
    let mut out = [0u32; 16];
    let corners = super::canonical_corners::<D>(base, j, g, &period[..D]);
    for (o, r) in out.iter_mut().zip(&corners).take(1 << D) {
        let mut s = h.start::<Scalar>();
        for a in (0..D).rev() {
            s = h.step::<Scalar>(s, words(r[a], 0, w));
        }
        *o = s;
    }
    out
}
