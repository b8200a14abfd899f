//! Simplex noise over a batch of lanes: the [`Kernel`] impl, the skewed split of a batch, the
//! cell cache of SIMD backends and the exact vertex reduction of tiling octaves. The kernel
//! itself, per split point, is [`super::eval`].

use super::{Corners, SimplexPlan, Skew};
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
                },
                Some(_) => {
                    let (j, g) = super::tiling_skew(&o.period[..d]);
                    SimplexOctave {
                        sk: Skew::tiling(j, g),
                        canon: Some((j, g)),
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
        let p = simplex_split::<L, D>(so, us, w, nan, &mut ks);
        // Initialised only on the paths that hash (a cache hit needs no scratch).
        let hashes: [L::U; 16];
        let corners = match so.canon {
            None => match cache {
                Some(c) => c.corners::<H>(h, &self.grads, &p),
                // The scalar reference hashes all the cell's corners and selects among
                // them: a second route to the same states that the SIMD backends (the
                // vertices' corners only) are tested against.
                None if L::N == 1 => {
                    hashes = corner_hashes::<L, H, D>(h, &p);
                    Corners::Hashes(&hashes)
                }
                None => Corners::Lattice(uniform_hi::<L, D>(&p)),
            },
            Some((j, g)) => {
                // The reduction is a function of the skewed cell alone, so on SIMD backends a
                // lane in the cell of the lane before it, or of the last batch (the cache),
                // takes that cell's hashes; the scalar reference reduces every lane.
                let mut memo = cache.as_ref().and_then(|c| c.tiled);
                let mut c = [L::scratch(0u32); 16];
                for i in 0..L::N {
                    let mut k = [0i64; D];
                    for a in 0..D {
                        k[a] = ks[a].as_ref()[i];
                    }
                    let ci = match memo {
                        Some((mk, mh)) if mk == k => mh,
                        _ => {
                            let ci = canonical_corner_hashes::<H, D>(h, &k, j, g, &o.period, w);
                            if L::N > 1 {
                                memo = Some((k, ci));
                            }
                            ci
                        }
                    };
                    for k in 0..(1 << D) {
                        c[k].as_mut()[i] = ci[k];
                    }
                }
                if let Some(cache) = cache {
                    cache.tiled = memo;
                }
                let mut lanes = [L::splat_u(0); 16];
                for (l, ck) in lanes.iter_mut().zip(c.iter()) {
                    *l = L::load_u(ck.as_ref());
                }
                hashes = lanes;
                Corners::Hashes(&hashes)
            }
        };
        super::eval::<L, H, D, GRAD>(&self.sp, so.sk.c, &self.grads, h, corners, &p)
    }
}

/// The corner gradients of one simplex cell, for one octave: the cell the last lane of the
/// last batch that missed fell in.
///
/// Consecutive batches of a grid row (or of a coherent point array) mostly lie in one cell when
/// the wavelength spans many samples; they then skip the 2 + 4 + ... + 2^D hash steps of the
/// cell's corners and their gradient picks. A batch that is not wholly in the cached cell
/// makes its last lane's cell the cached one, whose corner gradients are computed once, in
/// scalar code (every lane of them is the same number); where the batch lies in the old and
/// the new cell (a row crossing one cell boundary), each lane takes its cell's gradients by a
/// select, so that batch needs no per-lane hashing either. Only a batch over three or more
/// cells hashes its own vertices' corners lane by lane ([`super::vertex_hashes`]). A lane is in a cell when its cell words
/// (offset 0) on every axis equal the cell's; that fixes the +1 cells' words too, because the
/// cache is only used for octaves that do not tile (for table hashes `(c + 1) mod m` follows
/// from `c mod m`). The cached gradients are the very numbers the hashing would give, so the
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
    /// A tiling octave's last skewed cell and its corners' hashes, reduced modulo the period
    /// lattice ([`canonical_corner_hashes`]): the lanes of a coherent batch and the batches
    /// after it mostly lie in that cell and need no reduction of their own.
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

    /// The corners of the batch `p` (see the type's documentation). (No closure: it would be
    /// compiled outside the backend's target-feature context.)
    #[inline(always)]
    pub(crate) fn corners<'a, H: LatticeHash>(
        &'a mut self,
        h: &H,
        grads: &Gradients,
        p: &[Axis<L>; D],
    ) -> Corners<'a, L, D> {
        if self.tries >= Self::TRIAL && self.hits < Self::TRIAL / 4 {
            return Corners::Lattice(uniform_hi::<L, D>(p));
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
            return Corners::Gradients(&self.grads);
        }
        // The last lane's cell becomes the cached one: where a batch crosses a cell boundary,
        // the next batch of a row (in either direction of travel) usually lies wholly in the
        // cell its last lane reached. Its corners are hashed and picked once, on one lane.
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
        let hs = corner_hashes::<Scalar, H, D>(h, &one);
        let mut fresh = [[L::splat(0.0); D]; 16];
        for (g, &c) in fresh.iter_mut().zip(hs.iter()).take(1 << D) {
            let gc = grads.pick::<Scalar, D>(h.bits::<Scalar>(c));
            for (ga, &x) in g.iter_mut().zip(gc.iter()) {
                *ga = L::splat(x);
            }
        }
        let in_new = Self::lanes_in(&words, &key);
        let was_valid = self.valid;
        self.valid = true;
        self.key = key;
        if L::all(in_new) {
            self.hits += counting as u32;
            self.grads[..1 << D].copy_from_slice(&fresh[..1 << D]);
            return Corners::Gradients(&self.grads);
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
            return Corners::Gradients(&self.mixed);
        }
        self.grads[..1 << D].copy_from_slice(&fresh[..1 << D]);
        Corners::Lattice(uniform_hi::<L, D>(p))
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

/// A simplex octave's split of a batch, lane by lane ([`super::skewed_split`]): per axis the
/// skewed fraction and the words of the skewed cell (offset 0) and the next (+1), which is all
/// the simplex kernel reads, and the skewed cells themselves (for a tiling octave's exact
/// reduction, into `ks`, on the lane-by-lane path only). A lane that does not split is marked
/// in `nan`.
#[inline(always)]
pub(crate) fn simplex_split<L: Lane, const D: usize>(
    so: &SimplexOctave,
    us: &[L::Scratch<f64>; D],
    wm: Words,
    nan: &mut L::Scratch<bool>,
    ks: &mut [L::Scratch<i64>; D],
) -> [Axis<L>; D] {
    let vector_words = match wm {
        Words::Prime => true,
        Words::Table(m) => m.is_power_of_two(),
    };
    // The all-lanes split serves untiled octaves only: a tiling octave needs each lane's skewed
    // cell for the exact vertex reduction.
    if L::N > 1
        && so.canon.is_none()
        && vector_words
        && let Some(p) = simplex_split_lanes::<L, D>(&so.sk, us, wm)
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
    p
}

/// Below this bound on `|u_0| + ... + |u_{D-1}|` a batch's skewed split runs on all lanes at
/// once ([`simplex_split_lanes`]): every integer it forms is then exact in f64 and every
/// skewed cell `|k_a| < (1 + F) 2^50 + 3` is inside [`Lane::split`]'s range.
const SIMPLEX_LANES_MAX: f64 = 1_125_899_906_842_624.0; // 2^50

/// [`super::skewed_split`] on every lane at once, for the untiled skew `j / 2^25`, with the
/// integers held in f64 (lane-wise loops, which the compiler vectorises), exactly: with
/// `S = S_hi 2^25 + S_lo` (`S_hi = floor(S 2^-25)`), `j S_lo = q 2^25 + t` gives
/// `n = j S_hi + q` and the remainder `t`, every product below 2^53. The cell words then come
/// from [`Lane::split`] of the (whole) skewed cells. `None`, having changed nothing, when a
/// lane is not finite or beyond [`SIMPLEX_LANES_MAX`] (the caller splits lane by lane).
#[inline(always)]
fn simplex_split_lanes<L: Lane, const D: usize>(
    sk: &Skew,
    us: &[L::Scratch<f64>; D],
    wm: Words,
) -> Option<[Axis<L>; D]> {
    debug_assert_eq!(sk.g, 1 << super::SKEW_BITS, "an untiled octave's skew");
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
    for a in 0..D {
        let w = (f[a] + r) + cs;
        let ofl = L::floor(w);
        p[a].frac = w - ofl;
        let mut os = L::scratch(0.0f32);
        L::store(ofl, os.as_mut());
        // 4. The skewed cell `c_a + n + o_a`, a whole number below 2^51.
        let mut k = L::scratch(0.0f64);
        for i in 0..L::N {
            k.as_mut()[i] = cf[a].as_ref()[i] + nf.as_ref()[i] + os.as_ref()[i] as f64;
        }
        let (_, lo, hi) = L::split(&k)?;
        let c = neighbour_words::<L>(lo, hi, wm);
        p[a].cells[1] = c[1];
        p[a].cells[2] = c[2];
    }
    Some(p)
}

/// Corner hashes of the tiling simplex cell `base`: each corner reduced modulo the period
/// lattice first ([`super::canonical_corners`]), then hashed innermost axis first.
fn canonical_corner_hashes<H: LatticeHash, const D: usize>(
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
