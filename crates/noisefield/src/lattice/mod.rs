//! What every lattice kernel shares: the split point it receives, the nested corner hashes, the
//! multilinear blend with its gradient, and the gradient sets.
//!
//! Kernels never see a raw float coordinate. The driver ([`crate::field`]) splits each f64
//! coordinate into an integer lattice cell and a fraction in [0, 1) *before* any float32
//! arithmetic, wraps the cell by the tiling period, and hands over, per axis, the fraction and the
//! hash words of the cells at offsets -1, 0 and +1. So a field at x = 1e12 is computed from the
//! same small fractions as one at 0: the promise "exact far from the origin".

use crate::hash::{Cell, LatticeHash};
use crate::lanes::{Divisor, Lane, Scalar};

pub mod exact;

pub use exact::{MAX_LATTICE, split};

/// How the driver turns cells into hash words.
#[derive(Clone, Copy, Debug)]
pub enum Words {
    /// Low and high word of the 64-bit cell.
    Prime,
    /// `cell mod m`.
    Table(u32),
}

/// The hash words of cell `c`, wrapped by `period` first (0: no tiling).
#[inline(always)]
pub fn words(c: i64, period: u64, words: Words) -> Cell<Scalar> {
    let c = if period > 0 {
        c.rem_euclid(period as i64)
    } else {
        c
    };
    match words {
        Words::Prime => Cell {
            lo: c as u32,
            hi: (c >> 32) as u32,
        },
        Words::Table(m) => Cell {
            lo: c.rem_euclid(m as i64) as u32,
            hi: 0,
        },
    }
}

/// The hash words of cells `c - 1`, `c`, `c + 1` from the low and high words of `c` on every
/// lane, for an axis that does not wrap: what [`words`] gives lane by lane (a borrow or carry
/// crosses into the high word; table words are `cell mod m` for a power-of-two `m`, the low
/// bits).
#[inline(always)]
pub fn neighbour_words<L: Lane>(lo: L::U, hi: L::U, w: Words) -> [Cell<L>; 3] {
    let one = L::splat_u(1);
    let lo_m = L::sub_u(lo, one);
    let hi_m = L::select_u(L::ge_u(lo, one), hi, L::sub_u(hi, one));
    let lo_p = L::add_u(lo, one);
    let hi_p = L::select_u(L::ge_u(lo_p, one), hi, L::add_u(hi, one));
    let mut c = [
        Cell { lo: lo_m, hi: hi_m },
        Cell { lo, hi },
        Cell { lo: lo_p, hi: hi_p },
    ];
    if let Words::Table(m) = w {
        let mask = L::splat_u(m - 1);
        for x in c.iter_mut() {
            *x = Cell {
                lo: x.lo & mask,
                hi: L::splat_u(0),
            };
        }
    }
    c
}

/// Split a batch's lattice coordinates axis by axis: per axis the f32 fraction and the hash
/// words of the cells at offsets `first - 1 ..= 1` (`first` is 0 for kinds that read the cell
/// before the point's, 1 otherwise), each cell wrapped by its axis' `period` (0: none). A lane
/// whose coordinate does not split ([`split`]) is marked in `nan`.
///
/// SIMD backends split all lanes at once where the axis does not wrap and the words are plain
/// ([`Lane::split`], the same numbers as lane by lane); the scalar reference, wrapping axes,
/// table sizes that are not powers of two and coordinates beyond 2^51 split lane by lane.
/// Where every lane has the same coordinate (the outer axes along a grid row) that split is done
/// once and broadcast. Loops, not `array::from_fn` closures: a closure is compiled outside the
/// backend's target-feature context and its lane operations would become calls.
#[inline(always)]
pub fn split_axes<L: Lane, const D: usize>(
    us: &[L::Scratch<f64>; D],
    period: &[u64; 4],
    nan: &mut L::Scratch<bool>,
    first: usize,
    words_mode: Words,
) -> [Axis<L>; D] {
    let mut p = [Axis::<L>::zero(); D];
    let vector_words = match words_mode {
        Words::Prime => true,
        Words::Table(m) => m.is_power_of_two(),
    };
    for (a, pa) in p.iter_mut().enumerate() {
        let usr = us[a].as_ref();
        if L::N > 1
            && vector_words
            && period[a] == 0
            && let Some((f, lo, hi)) = L::split(&us[a])
        {
            pa.frac = f;
            pa.cells = neighbour_words::<L>(lo, hi, words_mode);
            continue;
        }
        let u0 = usr[0];
        let mut uniform = true;
        for &u in usr.iter() {
            uniform &= u == u0;
        }
        if uniform {
            match split(u0) {
                Some((c, f)) => {
                    pa.frac = L::splat(f);
                    for k in first..3 {
                        let w = words(c + k as i64 - 1, period[a], words_mode);
                        pa.cells[k] = Cell {
                            lo: L::splat_u(w.lo),
                            hi: L::splat_u(w.hi),
                        };
                    }
                }
                None => {
                    for n in nan.as_mut().iter_mut() {
                        *n = true;
                    }
                }
            }
            continue;
        }
        let mut frac = L::scratch(0.0f32);
        let mut lo = [L::scratch(0u32); 3];
        let mut hi = [L::scratch(0u32); 3];
        for (i, &u) in usr.iter().enumerate() {
            match split(u) {
                Some((c, f)) => {
                    frac.as_mut()[i] = f;
                    for k in first..3 {
                        let w = words(c + k as i64 - 1, period[a], words_mode);
                        lo[k].as_mut()[i] = w.lo;
                        hi[k].as_mut()[i] = w.hi;
                    }
                }
                None => nan.as_mut()[i] = true,
            }
        }
        pa.frac = L::load(frac.as_ref());
        for k in first..3 {
            pa.cells[k] = Cell {
                lo: L::load_u(lo[k].as_ref()),
                hi: L::load_u(hi[k].as_ref()),
            };
        }
    }
    p
}

/// One axis of a split point.
#[derive(Clone, Copy)]
pub struct Axis<L: Lane> {
    /// Position inside the cell, in [0, 1).
    pub frac: L::F,
    /// Hash words of the cells at offsets -1, 0, +1 from the point's own cell.
    pub cells: [Cell<L>; 3],
}

impl<L: Lane> Axis<L> {
    /// An axis with fraction 0 and every cell word 0, to be filled in.
    #[inline(always)]
    pub fn zero() -> Self {
        let cell = Cell {
            lo: L::splat_u(0),
            hi: L::splat_u(0),
        };
        Axis {
            frac: L::splat(0.0),
            cells: [cell; 3],
        }
    }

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

/// Blend the 2^(D-1) corner values of one **x-line** (the corners of a cell that share their
/// offset on axis 0; entry `m` has offset `(m >> (a - 1)) & 1` on axis `a >= 1`) over the outer
/// axes, axis 1 first: `v = v0 + s (v1 - v0)` at each step, the lecture's `smerp(pct, a, b)`.
/// For D = 1 it returns `v[0]` unchanged.
///
/// With `GRAD` the gradients `g` (one D-vector per corner) are blended the same way and, along
/// the axis being reduced, gain `ds (v1 - v0)` (the product rule). The value does not depend on
/// `GRAD`.
///
/// This is the half of [`blend`] that depends only on the outer axes, so a grid fill can
/// compute it once per row and x cell and reuse it for every sample of that cell
/// (`field::rows`); both paths call this function, which is what keeps them bit-identical.
#[inline(always)]
pub fn blend_outer<L: Lane, const D: usize, const GRAD: bool>(
    mut v: [L::F; 8],
    mut g: [[L::F; D]; 8],
    s: &[L::F; D],
    ds: &[L::F; D],
) -> (L::F, [L::F; D]) {
    let mut n = 1usize << (D - 1);
    for a in 1..D {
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

/// The last blend step, along axis 0, of the two x-line values `a0` (offset 0) and `a1`
/// (offset 1): `a0 + s (a1 - a0)`, with the gradient rule of [`blend_outer`].
#[inline(always)]
pub fn blend_x<L: Lane, const D: usize, const GRAD: bool>(
    (a0, g0): (L::F, [L::F; D]),
    (a1, g1): (L::F, [L::F; D]),
    s: L::F,
    ds: L::F,
) -> (L::F, [L::F; D]) {
    let dv = a1 - a0;
    let mut g = g0;
    if GRAD {
        for b in 0..D {
            g[b] = g0[b] + s * (g1[b] - g0[b]);
        }
        g[0] = g[0] + ds * dv;
    }
    (a0 + s * dv, g)
}

/// Split 2^D per-corner items into the two x-lines: `(even, odd)` = corners with offset 0 / 1
/// on axis 0, each indexed by `c >> 1`.
#[inline(always)]
pub fn x_lines<T: Copy>(v: &[T; 16], fill: T, d: usize) -> ([T; 8], [T; 8]) {
    let mut e = [fill; 8];
    let mut o = [fill; 8];
    for m in 0..(1usize << (d - 1)) {
        e[m] = v[2 * m];
        o[m] = v[2 * m + 1];
    }
    (e, o)
}

/// Blend 2^D corner values (and, when `GRAD`, their gradients) with the weights `s[a]`: each
/// x-line over the outer axes first ([`blend_outer`]), then the two x-lines along axis 0
/// ([`blend_x`]). Axis 0 last is what lets a grid row reuse the outer blends.
#[inline(always)]
pub fn blend<L: Lane, const D: usize, const GRAD: bool>(
    v: [L::F; 16],
    g: [[L::F; D]; 16],
    s: &[L::F; D],
    ds: &[L::F; D],
) -> (L::F, [L::F; D]) {
    let zero = L::splat(0.0);
    let (ve, vo) = x_lines(&v, zero, D);
    let (ge, go) = x_lines(&g, [zero; D], D);
    let a0 = blend_outer::<L, D, GRAD>(ve, ge, s, ds);
    let a1 = blend_outer::<L, D, GRAD>(vo, go, s, ds);
    blend_x::<L, D, GRAD>(a0, a1, s[0], ds[0])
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
    debug_assert!(v.len() == gradient_count(d) as usize);
    (v.len() as u32, v)
}

/// The number of gradients in the set of dimension `d` ([`gradient_set`]): 16, 8, 12 and 32
/// for D = 1..4. A constant per dimension, so a pick's remainder is by a constant.
pub const fn gradient_count(d: usize) -> u32 {
    match d {
        1 => 16,
        2 => 8,
        3 => 12,
        _ => 32,
    }
}

/// The length of a dimension's gradient table as the lanes read it: the gradient count
/// ([`gradient_set`]: 16, 8, 12, 32 for D = 1..4) rounded up to a power of two, a constant
/// per dimension, so that a pick is a fixed permute (one `vpermps` of 8 or 16 entries, two
/// for 32) with no run-time length test or masked load. The padding is never read: indices
/// are remainders by the count.
pub const fn table_len(d: usize) -> usize {
    match d {
        1 => 16,
        2 => 8,
        3 => 16,
        _ => 32,
    }
}

/// A gradient set laid out per component for lane gathers.
#[derive(Clone, Debug)]
pub struct Gradients {
    /// Number of gradients.
    pub count: u32,
    /// `comp[a][i]`: component `a` of gradient `i`, zero past `count`.
    pub comp: [[f32; 32]; 4],
    /// The dimension the set was made for.
    dims: usize,
}

impl Gradients {
    /// The gradient set of dimension `d`.
    pub fn new(d: usize) -> Self {
        let (count, v) = gradient_set(d);
        assert!(v.len() <= table_len(d), "gradient table of {d}D");
        let mut comp = [[0.0f32; 32]; 4];
        for (i, g) in v.iter().enumerate() {
            for (a, c) in comp.iter_mut().enumerate() {
                c[i] = g[a];
            }
        }
        Gradients {
            count,
            comp,
            dims: d,
        }
    }

    /// The gradient selected by the hash state `h` (after the hash's `bits`).
    #[inline(always)]
    pub fn pick<L: Lane, const D: usize>(&self, bits: L::U) -> [L::F; D] {
        debug_assert_eq!(
            self.dims, D,
            "a {}D gradient set picked for {D}D",
            self.dims
        );
        // The remainder by the count, a constant of `D`: a mask in 1D, 2D and 4D, a
        // multiply-high by constants in 3D, with no branch or load.
        let i = L::rem_by(bits, const { Divisor::new(gradient_count(D)) });
        // A loop, not `array::from_fn`: a closure handed to library code is compiled outside
        // the SIMD backend's target-feature context, and every lane operation in it becomes a call.
        let mut g = [L::splat(0.0); D];
        for (a, ga) in g.iter_mut().enumerate() {
            *ga = L::gather_f(&self.comp[a][..table_len(D)], i);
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
        // The picks divide by the constant count (`Gradients::pick`).
        for d in 1..=4 {
            assert_eq!(gradient_count(d), gradient_set(d).0, "{d}D");
        }
        for g in gradient_set(3).1 {
            assert_eq!(g.iter().map(|x| x * x).sum::<f32>(), 2.0);
        }
    }
}
