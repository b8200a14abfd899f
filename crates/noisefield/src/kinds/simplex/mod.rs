//! Simplex noise (Perlin 2001, as explained by Gustavson 2005), one implementation for 1D to 4D.
//!
//! The input lattice coordinate `u` is skewed, `v = u + c * sum(u)`, so that the simplices of the
//! regular simplex lattice become the Kuhn simplices of the unit cube. [`skewed_split`] does
//! this exactly at any distance: it splits each axis of `u` first and skews the integer cells
//! in integers and only the small fractions in float32, giving the skewed cell `k` and the
//! fraction `fv`. The point then lies in the
//! simplex whose vertices are reached from `k` by stepping along the axes in decreasing order of
//! `fv`. Vertex `j` (0..=D) contributes `max(0, r2 - |d_j|^2)^4 * (g_j . d_j)`, where `d_j` is the
//! offset from the vertex in unskewed space: `d_0 = fv - G * sum(fv)` (the unskew of the
//! fraction, so far-away points lose nothing), `d_j = d_0 - e_j + j * G`.
//!
//! Skews (Gustavson): `F = (sqrt(D + 1) - 1) / D`, `G = (1 - 1 / sqrt(D + 1)) / D`; without
//! tiling `c = F`. The kernel radius `r2 = 1/2` is the squared distance from a vertex to the
//! opposite face of the regular simplex, so every kernel is zero before it reaches a simplex that
//! does not contain its vertex and the field is continuous (C2 with the fourth power).
//! (Gustavson's 3D/4D code uses 0.6, which leaves small discontinuities; `compat =
//! "gustavson2005"` reproduces that.)
//!
//! **Tiling.** A translation by the period `P_a` along axis `a` of the input must be a lattice
//! translation. With the skew `c` it maps to `P_a e_a + c P_a (1, ..., 1)` in lattice space, an
//! integer vector exactly when `c P_a` is whole. So a tiling octave uses
//! `c = round(F g) / g` with `g = gcd(P_0, ..., P_{D-1})` ([`tiling_skew`]): the nearest skew that
//! keeps every period a lattice translation (with g = 4 in 2D, c = 1/4 instead of 0.366; the
//! field is the regular simplex field under a linear map within 15% of the identity, and the
//! error shrinks as periods grow, so higher octaves are nearly exact). The geometry stays the
//! regular one (G), so the field is as smooth as ever. Each vertex `k` is then reduced modulo
//! the period lattice exactly, in integers ([`canonical_cell`]): `u = M^-1 k` (rational), each
//! axis wrapped into [0, P_a), mapped back. That makes f(u + P_a e_a) = f(u) to the bit.
//! The reduction is a translation by a period-lattice vector that is the same for every cell
//! of one period box ([`PeriodBox`]): SIMD backends find it for a whole batch in f64 lane
//! arithmetic and hash the translated cell as an untiled one, or, for a cell on the box's
//! edge, translate each corner on all lanes; the scalar reference reduces every corner in
//! integers. All give the same cells.
//!
//! * Native range: signed [-1, 1], scaled by the reciprocal of the supremum ([`SUP`]).
//! * Domain: any finite point. Period: none (prime hash); `period` if set.
//! * Cost: 2 + (D - 1)(D + 1) hash steps for the D + 1 vertices' corners ([`vertex_hashes`]:
//!   2D 5, 3D 10, 4D 17, against 6, 14, 30 for all 2^D corners of the cell), O(D^2) for the
//!   ordering.
//! * Gradient: analytic, through the unskew and skew.

mod batch;

pub(crate) use batch::{
    CellCache, canonical_corner_hashes, cell_corner_grads, reduced_corner_hashes,
    splat_corner_grads,
};
pub use batch::{Simplex, SimplexOctave};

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

/// Reciprocal of the supremum of the unscaled sum ([`SUP`]). Tiling fields use the same
/// geometry, so the same bound.
pub fn scale(d: usize) -> f32 {
    (1.0 / SUP[d - 1]) as f32
}

/// Suprema of `sum_j max(0, r2 - |d_j|^2)^4 max_g (g . d_j)` over a simplex, D = 1..4: the
/// largest value any choice of vertex gradients can give. Found by a grid search refined with a
/// pattern search, raised by 0.05% against a missed peak; `tests/bounds.rs` repeats the search.
pub const SUP: [f64; 4] = [
    0.013_983_31 * 1.0005,
    0.010_080_20 * 1.0005,
    0.013_007_16 * 1.0005,
    0.015_929_22 * 1.0005,
];

/// The skew of a tiling octave with periods `p`: `c = j / g`, `j = round(F g)`,
/// `g = gcd(p)`. Returns `(j, g)`.
pub fn tiling_skew(p: &[u64]) -> (u64, u64) {
    fn gcd(a: u64, b: u64) -> u64 {
        if b == 0 { a } else { gcd(b, a % b) }
    }
    let g = p.iter().fold(0, |acc, &x| gcd(acc, x)).max(1);
    let f = skew(p.len()).0;
    ((f * g as f64).round() as u64, g)
}

/// The representative of lattice vertex `k` modulo the period lattice of a tiling octave with
/// skew `j / g` and periods `p` (see the module documentation). Exact in 128-bit integers:
/// with `den = g + D j` and `S = sum(k)`, `N_a = k_a den - j S` is `den` times the vertex's input
/// position; it is wrapped into `[0, P_a den)`; then `k'_a = (N'_a g + j sum(N')) / (den g)`.
///
/// That numerator reaches `P^3` (times up to 3), past 128 bits for octave periods beyond about
/// 2^42 cells, so the quotient is taken in parts: with `N'_a = A_a den + R_a` and
/// `j sum(A) = Q g + r` (all non-negative), `k'_a = A_a + Q + (r den + R_a g + j sum(R)) /
/// (den g)`, the same integer, with every term below 2^108 for periods up to 2^52.
pub fn canonical_cell<const D: usize>(k: &[i64; D], j: u64, g: u64, p: &[u64]) -> [i64; D] {
    let (j, g) = (j as i128, g as i128);
    let den = g + D as i128 * j;
    let s: i128 = k.iter().map(|&x| x as i128).sum();
    let mut n = [0i128; D];
    for a in 0..D {
        n[a] = (k[a] as i128 * den - j * s).rem_euclid(p[a] as i128 * den);
    }
    let whole: [i128; D] = core::array::from_fn(|a| n[a] / den);
    let rest: [i128; D] = core::array::from_fn(|a| n[a] % den);
    let js = j * whole.iter().sum::<i128>();
    let (q, r) = (js / g, js % g);
    let jr = j * rest.iter().sum::<i128>();
    core::array::from_fn(|a| (whole[a] + q + (r * den + rest[a] * g + jr) / (den * g)) as i64)
}

/// [`canonical_cell`] of the `2^D` corners `k + e` of a skewed cell (corner `c` has
/// `e_a = (c >> a) & 1`), the same integers at a fraction of the cost.
///
/// The corners' wrapped numerators follow from the base corner's: `N_a(k + e) = N_a(k) +
/// e_a den - j |e|`, which lies within `den` of `[0, P_a den)` (as `D j < den <= P_a den`), so one
/// conditional add or subtract of `P_a den` wraps it; the base corner's is the one 128-bit
/// remainder per axis. Where `max(P) den < 2^50` and `den g < 2^48` (octave periods up to
/// about 2^23 cells) every later term (`j sum(A)`, the parts' numerator) is a whole number
/// below 2^52 and the quotients by the octave's constants `den`, `g` and `den g` are f64
/// products by their reciprocals, truncated and corrected by one (`floor_div_whole`): integer
/// divisions cost tens of cycles each, and a corner takes `2D + 2` of them. Where
/// `max(P) den < 2^60` they are 64-bit divisions; beyond it (octave periods past about 2^29
/// cells) each corner goes through [`canonical_cell`].
pub fn canonical_corners<const D: usize>(
    k: &[i64; D],
    j: u64,
    g: u64,
    p: &[u64],
) -> [[i64; D]; 16] {
    let mut out = [[0i64; D]; 16];
    let den = g as u128 + D as u128 * j as u128;
    let pmax = p[..D].iter().copied().max().unwrap_or(1) as u128;
    if pmax * den >= 1 << 60 {
        for (c, o) in out.iter_mut().enumerate().take(1 << D) {
            let kc: [i64; D] = core::array::from_fn(|a| k[a] + ((c >> a) & 1) as i64);
            *o = canonical_cell(&kc, j, g, p);
        }
        return out;
    }
    let (j, g, den) = (j as i64, g as i64, den as i64);
    let s: i128 = k.iter().map(|&x| x as i128).sum();
    let mut base = [0i64; D];
    let mut modulus = [0i64; D];
    for a in 0..D {
        modulus[a] = p[a] as i64 * den;
        // `k_a den - j S` in 64 bits where it fits (cells near the origin), else in 128.
        let n = i64::try_from(s)
            .ok()
            .and_then(|s| k[a].checked_mul(den)?.checked_sub(j.checked_mul(s)?));
        base[a] = match n {
            Some(n) => n.rem_euclid(modulus[a]),
            None => {
                (k[a] as i128 * den as i128 - j as i128 * s).rem_euclid(modulus[a] as i128) as i64
            }
        };
    }
    if pmax * (den as u128) < 1 << 50 && den * g < 1 << 48 {
        let (jf, gf, denf) = (j as f64, g as f64, den as f64);
        let dg = denf * gf;
        let (inv_g, inv_den, inv_dg) = (1.0 / gf, 1.0 / denf, 1.0 / dg);
        for (c, o) in out.iter_mut().enumerate().take(1 << D) {
            let step = jf * (c as u32).count_ones() as f64;
            let (mut whole_sum, mut rest_sum) = (0.0f64, 0.0f64);
            let mut whole = [0.0f64; D];
            let mut rest = [0.0f64; D];
            for a in 0..D {
                let m = modulus[a] as f64;
                let mut n = base[a] as f64 + ((c >> a) & 1) as f64 * denf - step;
                if n < 0.0 {
                    n += m;
                } else if n >= m {
                    n -= m;
                }
                (whole[a], rest[a]) = floor_div_whole(n, denf, inv_den);
                whole_sum += whole[a];
                rest_sum += rest[a];
            }
            let (q, r) = floor_div_whole(jf * whole_sum, gf, inv_g);
            let jr = jf * rest_sum;
            for a in 0..D {
                let (x, _) = floor_div_whole((r * denf + rest[a] * gf) + jr, dg, inv_dg);
                o[a] = (whole[a] + q + x) as i64;
            }
        }
        return out;
    }
    for (c, o) in out.iter_mut().enumerate().take(1 << D) {
        let step = j * (c as u32).count_ones() as i64;
        let (mut whole_sum, mut rest_sum) = (0i64, 0i64);
        let mut whole = [0i64; D];
        let mut rest = [0i64; D];
        for a in 0..D {
            let mut n = base[a] + ((c >> a) & 1) as i64 * den - step;
            if n < 0 {
                n += modulus[a];
            } else if n >= modulus[a] {
                n -= modulus[a];
            }
            (whole[a], rest[a]) = (n / den, n % den);
            whole_sum += whole[a];
            rest_sum += rest[a];
        }
        let js = j * whole_sum;
        let (q, r) = (js / g, js % g);
        let jr = j * rest_sum;
        for a in 0..D {
            o[a] = whole[a] + q + (r * den + rest[a] * g + jr) / (den * g);
        }
    }
    out
}

/// A tiling octave's period lattice in the terms of [`canonical_cell`], in f64, for the
/// translation of whole batches of cells ([`PeriodBox::translate`]).
///
/// [`canonical_cell`] wraps `N_a(k) = k_a den - j S` into `[0, M_a)`, `M_a = P_a den`, by
/// subtracting `m_a M_a` with `m_a = floor(N_a / M_a)`, and maps back; the result is
/// `k - T(m)` with `T_a(m) = m_a P_a + j (m_0 P_0 + ... + m_{D-1} P_{D-1}) / g`, a whole number
/// because `g` divides every `P_b`. The corners `k + e` of the cell have `N_a(k + e) = N_a(k) +
/// e_a den - j |e|`, between `N_a - (D - 1) j` and `N_a + den - j`; where that range stays inside
/// one box `[m_a M_a, (m_a + 1) M_a)` on every axis, every corner has the same `m` and the
/// reduced corners are the corners of the one reduced cell `k - T(m)`: the cell can be hashed
/// as an untiled one, with no reduction per corner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodBox {
    j: f64,
    g: f64,
    inv_g: f64,
    den: f64,
    period: [f64; 4],
    modulus: [f64; 4],
    inv_modulus: [f64; 4],
    /// The largest `|k_a|` for which every number formed is a whole number below 2^51.
    cell_max: f64,
}

impl PeriodBox {
    /// The box of an octave with skew `j / g` and periods `p` (`D = p.len()` axes), or `None`
    /// where a modulus `P_a den` reaches 2^48 (octave periods past about 2^21 cells), which
    /// [`canonical_corners`] then handles corner by corner.
    pub fn new(j: u64, g: u64, p: &[u64]) -> Option<PeriodBox> {
        let d = p.len() as u64;
        let den = g.checked_add(d.checked_mul(j)?)?;
        let mut period = [0.0; 4];
        let mut modulus = [0.0; 4];
        let mut inv_modulus = [0.0; 4];
        for (a, &pa) in p.iter().enumerate() {
            let m = pa.checked_mul(den).filter(|&m| m < 1 << 48)?;
            period[a] = pa as f64;
            modulus[a] = m as f64;
            inv_modulus[a] = 1.0 / m as f64;
        }
        Some(PeriodBox {
            j: j as f64,
            g: g as f64,
            inv_g: 1.0 / g as f64,
            den: den as f64,
            period,
            modulus,
            inv_modulus,
            // |N_a| <= |k| (den + D j) < 2^50, and |j sum(m P)| <= D j (|k| + max P) < 2^51.
            cell_max: (1u64 << 50) as f64 / (den + d * j) as f64,
        })
    }

    /// Per axis and lane the box `m_a = floor(N_a / M_a)` of the cell `k` and the remainder
    /// `N_a - m_a M_a`; `None` when a lane is beyond the exact range (or NaN).
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn boxes<L: Lane, const D: usize>(
        &self,
        k: &[L::Scratch<f64>; D],
    ) -> Option<([L::Scratch<f64>; D], [L::Scratch<f64>; D])> {
        let mut ok = true;
        let mut sum = L::scratch(0.0f64);
        for ka in k.iter() {
            for (s, &x) in sum.as_mut().iter_mut().zip(ka.as_ref()) {
                ok &= x.abs() < self.cell_max; // false for NaN
                *s += x;
            }
        }
        if !ok {
            return None;
        }
        let mut m = [L::scratch(0.0f64); D];
        let mut rest = [L::scratch(0.0f64); D];
        for a in 0..D {
            for i in 0..L::N {
                let n = k[a].as_ref()[i] * self.den - self.j * sum.as_ref()[i];
                let (q, r) = floor_div(n, self.modulus[a], self.inv_modulus[a]);
                m[a].as_mut()[i] = q;
                rest[a].as_mut()[i] = r;
            }
        }
        Some((m, rest))
    }

    /// `out = k + e - T(m)` on every lane, `T_a(m) = m_a P_a + j (m_0 P_0 + ...) / g`.
    #[inline(always)]
    fn shift<L: Lane, const D: usize>(
        &self,
        k: &[L::Scratch<f64>; D],
        e: usize,
        m: &[L::Scratch<f64>; D],
        out: &mut [L::Scratch<f64>; D],
    ) {
        let mut common = L::scratch(0.0f64);
        for (a, ma) in m.iter().enumerate() {
            for (t, &q) in common.as_mut().iter_mut().zip(ma.as_ref()) {
                *t += q * self.period[a];
            }
        }
        for t in common.as_mut().iter_mut() {
            *t = floor_div(self.j * *t, self.g, self.inv_g).0;
        }
        for a in 0..D {
            let (pa, ea) = (self.period[a], ((e >> a) & 1) as f64);
            for i in 0..L::N {
                out[a].as_mut()[i] =
                    (k[a].as_ref()[i] + ea) - (m[a].as_ref()[i] * pa + common.as_ref()[i]);
            }
        }
    }

    /// Translate the cells `k` (per axis, one per lane, whole numbers in f64) to their
    /// representatives `k - T(m)` ([`canonical_cell`]) where every corner of every lane's cell
    /// reduces by the same `T` (see the type's documentation). Returns `false`, with `k`
    /// unchanged, when a lane's cell is not inside one box or beyond the exact range; the
    /// caller then reduces corner by corner. The loops run lane-wise, which the compiler
    /// vectorises; every number is a whole number below 2^52, so each result is exact.
    #[inline(always)]
    pub fn translate<L: Lane, const D: usize>(&self, k: &mut [L::Scratch<f64>; D]) -> bool {
        let Some((m, rest)) = self.boxes::<L, D>(k) else {
            return false;
        };
        let low = (D as f64 - 1.0) * self.j;
        let high = self.den - self.j;
        let mut ok = true;
        for (a, ra) in rest.iter().enumerate() {
            for &r in ra.as_ref() {
                ok &= r >= low && r + high < self.modulus[a];
            }
        }
        if ok {
            let base = *k;
            self.shift::<L, D>(&base, 0, &m, k);
        }
        ok
    }

    /// Whether every corner `k + e` of the one cell `k` is its own representative
    /// ([`canonical_cell`]): [`PeriodBox::translate`]'s test in box `m = 0`, `N_a(k) >= (D - 1)
    /// j` and `N_a(k) + den - j < M_a` on every axis, so that the cell hashes as an untiled
    /// one. Exact where `|k_a|` is below the box's range (beyond it, `false`).
    #[inline(always)]
    pub fn holds<const D: usize>(&self, k: &[i64; D]) -> bool {
        let sum: f64 = k.iter().map(|&x| x as f64).sum();
        let (low, high) = ((D as f64 - 1.0) * self.j, self.den - self.j);
        k.iter().zip(&self.modulus).all(|(&ka, &m)| {
            let x = ka as f64;
            let n = x * self.den - self.j * sum;
            x.abs() < self.cell_max && n >= low && n + high < m
        })
    }

    /// The representatives ([`canonical_cell`]) of the `2^D` corners `k + e` of every lane's
    /// cell (corner `c` has `e_a = (c >> a) & 1`) into `out[c]`, each corner with its own
    /// translation: `N_a(k + e)` leaves the base corner's box by at most one box on either side
    /// (`D j < den <= M_a`), so its `m_a` is the base corner's, or one more or less by a
    /// comparison. `false`, with `out` unset, beyond the exact range (see
    /// [`PeriodBox::translate`]). Lane-wise loops, which vectorise; exact as `translate`.
    #[inline(always)]
    pub fn corners<L: Lane, const D: usize>(
        &self,
        k: &[L::Scratch<f64>; D],
        out: &mut [[L::Scratch<f64>; D]; 16],
    ) -> bool {
        let Some((m, rest)) = self.boxes::<L, D>(k) else {
            return false;
        };
        for (c, oc) in out.iter_mut().enumerate().take(1 << D) {
            let step = self.j * (c as u32).count_ones() as f64;
            let mut mc = [L::scratch(0.0f64); D];
            for a in 0..D {
                let lift = ((c >> a) & 1) as f64 * self.den - step;
                for i in 0..L::N {
                    let n = rest[a].as_ref()[i] + lift;
                    let down = if n < 0.0 { 1.0 } else { 0.0 };
                    let up = if n >= self.modulus[a] { 1.0 } else { 0.0 };
                    mc[a].as_mut()[i] = m[a].as_ref()[i] - down + up;
                }
            }
            self.shift::<L, D>(k, c, &mc, oc);
        }
        true
    }
}

/// `(floor(a / b), a mod b)` of whole numbers in f64, `a >= 0` or not, with `|a| + b < 2^52`
/// and `inv_b` the float64 `1 / b`: the product `a inv_b` is within one of `a / b` (two
/// roundings of relative size 2^-53 each), so its floor is off by at most one, which the
/// remainder `a - q b` (exact: every term is a whole number below 2^53) shows and corrects.
/// The correction is written as selects of constants, with no branch, so that lane-wise loops
/// of it vectorise.
#[inline(always)]
pub(crate) fn floor_div(a: f64, b: f64, inv_b: f64) -> (f64, f64) {
    let q = (a * inv_b).floor();
    let r = a - q * b;
    let down = if r < 0.0 { 1.0 } else { 0.0 };
    let up = if r >= b { 1.0 } else { 0.0 };
    (q - down + up, r + (down - up) * b)
}

/// [`floor_div`] of a whole number `a >= 0`, the floor taken by a conversion to an integer:
/// this runs outside any SIMD context, where `f64::floor` of baseline x86-64 (no SSE4.1) is a
/// library call.
#[inline(always)]
fn floor_div_whole(a: f64, b: f64, inv_b: f64) -> (f64, f64) {
    let mut q = ((a * inv_b) as u64) as f64;
    let mut r = a - q * b;
    if r < 0.0 {
        q -= 1.0;
        r += b;
    } else if r >= b {
        q += 1.0;
        r -= b;
    }
    (q, r)
}

/// The skew of one octave as an exact fraction `j / g` (see [`skewed_split`]).
///
/// Without tiling it is the skew `F` rounded to float32, which for every D = 1..4 lies in
/// [1/4, 1/2) and so is `j / 2^25` with a 24-bit `j` ([`SKEW_BITS`]): `j` = 13898701,
/// 12281775, 11184811, 10368890. A tiling octave uses [`tiling_skew`]'s `j / g`. `c` is the
/// fraction rounded to float32 (for the untiled skew exactly `j / 2^25`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Skew {
    /// Numerator.
    pub j: u64,
    /// Denominator.
    pub g: u64,
    /// `j / g` as float32.
    pub c: f32,
}

/// The untiled skew's denominator is `2^SKEW_BITS` (see [`Skew`]).
pub const SKEW_BITS: u32 = 25;

impl Skew {
    /// The untiled skew of `d` dimensions: `F` as float32, as a fraction over `2^25`.
    pub fn regular(d: usize) -> Skew {
        let c = skew(d).0 as f32;
        let j = (c as f64 * (1u64 << SKEW_BITS) as f64) as u64;
        debug_assert_eq!(j as f64 / (1u64 << SKEW_BITS) as f64, c as f64);
        Skew {
            j,
            g: 1 << SKEW_BITS,
            c,
        }
    }

    /// The skew `j / g` of a tiling octave ([`tiling_skew`]).
    pub fn tiling(j: u64, g: u64) -> Skew {
        Skew {
            j,
            g,
            c: (j as f64 / g as f64) as f32,
        }
    }

    /// The skew of the cell sum `s`: `(n, r)` with `n = floor(j s / g)` and
    /// `r = floor(((j s) mod g) 2^24 / g) / 2^24`, the fraction of `j s / g` truncated to 24
    /// bits (so exactly a float32, in [0, 1)). Exact integer arithmetic at any `s`.
    #[inline(always)]
    pub fn of_sum(&self, s: i64) -> (i64, f32) {
        let js = self.j as i128 * s as i128;
        if self.g == 1 << SKEW_BITS {
            let t = (js & ((1 << SKEW_BITS) - 1)) as u32;
            (
                (js >> SKEW_BITS) as i64,
                (t >> (SKEW_BITS - 24)) as f32 * R24,
            )
        } else if let (Some(js), true) = ((self.j as i64).checked_mul(s), self.g < 1 << 39) {
            // The same integers in 64 bits where they fit (`t << 24` does for g < 2^39).
            let g = self.g as i64;
            let t = js.rem_euclid(g);
            (js.div_euclid(g), ((t << 24) / g) as f32 * R24)
        } else {
            let g = self.g as i128;
            let t = js.rem_euclid(g);
            (js.div_euclid(g) as i64, ((t << 24) / g) as f32 * R24)
        }
    }
}

/// 2^-24.
const R24: f32 = 1.0 / 16_777_216.0;

/// Split a point `u` (lattice coordinates, f64) into its skewed cell `k` and the skewed
/// fraction `fv` in [0, 1)^D, exactly at any distance from the origin:
///
/// 1. each axis is split as the other kinds split it, `u_a -> (c_a, f_a)` ([`crate::lattice::split`]);
/// 2. the cells' skew, `j / g` times `S = c_0 + ... + c_{D-1}`, is `n + r`
///    ([`Skew::of_sum`], integers);
/// 3. in float32, `sigma = ((0 + f_1) + ... + f_{D-1}) + f_0` (axis 0 last, so that a grid
///    row shares the outer part), `w_a = (f_a + r) + c * sigma`, `o_a = floor(w_a)`,
///    `fv_a = w_a - o_a` (exact), and `k_a = c_a + n + o_a`.
///
/// `k + fv` is the skewed point `u + c sum(u)` up to float32 rounding of the small terms; no
/// large number enters a float operation. `None` where an axis does not split.
#[inline(always)]
pub fn skewed_split<const D: usize>(u: &[f64; D], sk: &Skew) -> Option<([i64; D], [f32; D])> {
    let mut c = [0i64; D];
    let mut f = [0f32; D];
    for a in 0..D {
        (c[a], f[a]) = crate::lattice::split(u[a])?;
    }
    let (n, r) = sk.of_sum(c.iter().sum());
    let mut sigma = 0.0f32;
    for &x in f.iter().skip(1) {
        sigma += x;
    }
    sigma += f[0];
    let cs = sk.c * sigma;
    let mut k = [0i64; D];
    let mut fv = [0f32; D];
    for a in 0..D {
        let w = (f[a] + r) + cs;
        let o = w.floor();
        fv[a] = w - o;
        k[a] = c[a] + n + o as i64;
    }
    Some((k, fv))
}

/// Per-field simplex constants.
#[derive(Clone, Debug)]
pub struct SimplexPlan {
    /// Unskew factor G as f32.
    pub g: f32,
    /// 1 / supremum of the raw sum.
    pub scale: f32,
}

/// What the kernel knows of the 2^D corners of the point's cell (corner `c` has offset
/// `(c >> a) & 1` on axis `a`).
#[derive(Clone, Copy)]
pub enum Corners<'a, L: Lane, const D: usize> {
    /// Nothing yet: the kernel hashes the corners of the D + 1 vertices from the split point's
    /// cell words ([`vertex_hashes`]). With `Some(hi)`, the high word of every axis' cells at
    /// offsets 0 and +1 is `hi[a]` on every lane (the driver knows it), which saves work.
    Lattice(Option<[u32; 4]>),
    /// Their hash states, per lane.
    Hashes(&'a [L::U; 16]),
    /// Their gradients `grads.pick(h.bits(hash))`, per lane: a driver that finds a whole batch
    /// in one cell computes them once for consecutive batches in it.
    Gradients(&'a [[L::F; D]; 16]),
}

/// Evaluate at the split point `p` (fractions in lattice space) given its cell's `corners` and
/// the skew `c` of this octave (for the gradient's chain rule).
#[inline(always)]
pub fn eval<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
    sp: &SimplexPlan,
    skew_c: f32,
    grads: &Gradients,
    h: &H,
    corners: Corners<'_, L, D>,
    p: &[Axis<L>; D],
) -> (L::F, [L::F; D]) {
    let zero = L::splat(0.0);
    let one = L::splat(1.0);
    let g = L::splat(sp.g);
    // Loops rather than `array::from_fn` closures, which would be compiled outside a SIMD
    // backend's target-feature context (see `Gradients::pick`).
    let mut fv = [zero; D];
    for (x, pa) in fv.iter_mut().zip(p.iter()) {
        *x = pa.frac;
    }
    // From the first term: every fraction is +0 or positive, so `0 + fv_0` is `fv_0`.
    let mut sum = fv[0];
    for &x in fv.iter().skip(1) {
        sum = sum + x;
    }
    let gs = g * sum;
    let mut d0 = [zero; D];
    for (x, &f) in d0.iter_mut().zip(fv.iter()) {
        *x = f - gs;
    }
    // rank[a]: how many axes step before axis a (larger fraction first, ties by lower index).
    // In 2D only the middle vertex asks, and one compare answers: axis 1 steps first exactly
    // when `fv_0 < fv_1` (see `vertex`).
    let mut rank = [zero; D];
    let first1 = L::lt(fv[0], fv[D - 1]);
    if D > 2 {
        for a in 0..D {
            for b in 0..D {
                if b < a {
                    rank[a] = rank[a] + L::select(L::lt(fv[b], fv[a]), zero, one);
                } else if b > a {
                    rank[a] = rank[a] + L::select(L::lt(fv[a], fv[b]), one, zero);
                }
            }
        }
    }
    let vh = match corners {
        Corners::Lattice(hi) => vertex_hashes::<L, H, D>(h, p, &rank, first1, hi.as_ref()),
        _ => [L::splat_u(0); 5],
    };
    let mut value = zero;
    let mut grad = [zero; D];
    // The vertices in order, written out (D <= 4) so that each one's `j` is a constant: the
    // loop form was not unrolled and converted `j` to f32 at run time.
    let k = Kernel {
        sp,
        grads,
        h,
        corners,
        d0: &d0,
        rank: &rank,
        first1,
        vh: &vh,
    };
    vertex::<L, H, D, GRAD>(&k, 0, &mut value, &mut grad);
    vertex::<L, H, D, GRAD>(&k, 1, &mut value, &mut grad);
    if D >= 2 {
        vertex::<L, H, D, GRAD>(&k, 2, &mut value, &mut grad);
    }
    if D >= 3 {
        vertex::<L, H, D, GRAD>(&k, 3, &mut value, &mut grad);
    }
    if D >= 4 {
        vertex::<L, H, D, GRAD>(&k, 4, &mut value, &mut grad);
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
        // Back through v = u + c sum(u): grad_u = grad_v + c sum(grad_v).
        let mut vsum = zero;
        for &x in grad.iter() {
            vsum = vsum + x;
        }
        let cv = L::splat(skew_c) * vsum;
        for x in grad.iter_mut() {
            *x = (*x + cv) * s;
        }
    }
    (value * s, grad)
}

/// What every vertex of one evaluation reads.
struct Kernel<'a, L: Lane, H, const D: usize> {
    sp: &'a SimplexPlan,
    grads: &'a Gradients,
    h: &'a H,
    corners: Corners<'a, L, D>,
    /// The offset from vertex 0 in unskewed space.
    d0: &'a [L::F; D],
    /// Per axis, how many axes step before it (D > 2).
    rank: &'a [L::F; D],
    /// D = 2: whether axis 1 steps first.
    first1: L::M,
    /// With [`Corners::Lattice`], the hash state of each vertex's corner.
    vh: &'a [L::U; 5],
}

/// The hash state of the corner of each vertex `j = 0..=D` ([`Corners::Lattice`]): per lane,
/// the corner `k + (axes stepped by vertex j)`, hashed innermost axis first as every lattice
/// kind hashes a cell. Vertex 0 is corner 0 and vertex D the far corner; a middle vertex's
/// state is the one of its two candidates after the innermost axis (a select of two states),
/// then one step per further axis on its own word (a select of two words). So
/// `2 + (D - 1)(D + 1)` steps, fewer than the `2 + 4 + ... + 2^D` of all the cell's corners,
/// and the same states. `rank`/`first1`: the ordering of `eval`.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub fn vertex_hashes<L: Lane, H: LatticeHash, const D: usize>(
    h: &H,
    p: &[Axis<L>; D],
    rank: &[L::F; D],
    first1: L::M,
    hi: Option<&[u32; 4]>,
) -> [L::U; 5] {
    let mut st = [L::splat_u(0); 5];
    // Index loops and plain `if`s: no closure over lane operations, which would be compiled
    // outside the backend's target-feature context, and no `skip` (compiled as a call to
    // `nth`, seen in callgrind).
    for a in (0..D).rev() {
        let (c0, c1) = (p[a].cell(0), p[a].cell(1));
        let ha = hi.map(|w| w[a]); // a scalar closure: no lane operation in it
        if a == D - 1 {
            let start = h.start::<L>();
            let s0 = hash_step::<L, H>(h, start, c0, ha);
            let s1 = hash_step::<L, H>(h, start, c1, ha);
            st[0] = s0;
            st[D] = s1;
            for j in 1..D {
                st[j] = by_step::<L, D>(rank, first1, j, a, s0, s1);
            }
        } else {
            st[0] = hash_step::<L, H>(h, st[0], c0, ha);
            st[D] = hash_step::<L, H>(h, st[D], c1, ha);
            for j in 1..D {
                let lo = by_step::<L, D>(rank, first1, j, a, c0.lo, c1.lo);
                let c = match hi {
                    // The high words are not read.
                    Some(_) => Cell { lo, hi: c0.hi },
                    None => Cell {
                        lo,
                        hi: by_step::<L, D>(rank, first1, j, a, c0.hi, c1.hi),
                    },
                };
                st[j] = hash_step::<L, H>(h, st[j], c, ha);
            }
        }
    }
    st
}

/// One hash step, by [`LatticeHash::step_hi`] where the high word is known.
#[inline(always)]
fn hash_step<L: Lane, H: LatticeHash>(h: &H, s: L::U, c: Cell<L>, hi: Option<u32>) -> L::U {
    match hi {
        Some(w) => h.step_hi::<L>(s, c.lo, w),
        None => h.step::<L>(s, c),
    }
}

/// For a middle vertex `j` (`0 < j < D`), per lane `x1` where axis `a` has stepped by vertex
/// `j` and `x0` where it has not (the ordering of [`eval`]: in 2D, axis 1 steps first exactly
/// where `first1`; else axis `a` has stepped when `rank[a] < j`).
#[inline(always)]
fn by_step<L: Lane, const D: usize>(
    rank: &[L::F; D],
    first1: L::M,
    j: usize,
    a: usize,
    x0: L::U,
    x1: L::U,
) -> L::U {
    if D == 2 {
        if a == 1 {
            L::select_u(first1, x1, x0)
        } else {
            L::select_u(first1, x0, x1)
        }
    } else {
        L::select_u(L::lt(rank[a], L::splat(j as f32)), x1, x0)
    }
}

/// Vertex `j`'s contribution `max(0, r2 - |d_j|^2)^4 (g_j . d_j)` added to `value` (and its
/// gradient with respect to `d` to `grad`), vertices in order 0..=D.
#[inline(always)]
fn vertex<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
    k: &Kernel<'_, L, H, D>,
    j: usize,
    value: &mut L::F,
    grad: &mut [L::F; D],
) {
    let (sp, grads, h, corners, d0, rank) = (k.sp, k.grads, k.h, k.corners, k.d0, k.rank);
    let zero = L::splat(0.0);
    let one = L::splat(1.0);
    let r2 = L::splat(R2);
    let jf = L::splat(j as f32);
    let jg = L::splat(j as f32 * sp.g);
    // The vertex's corner: a chain of selects among the corners it can be (below), of the
    // corner hashes (then the gradient it selects) or of the corner gradients. Vertex 0 is corner 0 and
    // vertex D the far corner on every lane (no axis / every axis stepped), so those take
    // their corner and step directly: the same numbers without the selects.
    let mut d = [zero; D];
    let gv = if j == 0 || j == D {
        let (c, step) = if j == 0 {
            (0, zero)
        } else {
            ((1 << D) - 1, one)
        };
        if j == 0 {
            // `d0 - 0 + 0` but for the sign of a zero (see the sums below).
            d = *d0;
        } else {
            for a in 0..D {
                d[a] = d0[a] - step + jg;
            }
        }
        match corners {
            Corners::Lattice(_) => grads.pick::<L, D>(h.bits::<L>(k.vh[j])),
            Corners::Hashes(hs) => grads.pick::<L, D>(h.bits::<L>(hs[c])),
            Corners::Gradients(cg) => cg[c],
        }
    } else {
        // Per axis whether it has stepped by vertex j, and the step as 0 or 1.
        let mut stepped = [L::lt(zero, zero); D];
        let mut step = [zero; D];
        if D == 2 {
            // j = 1: axis 1 has stepped exactly when it steps first, axis 0 otherwise (its
            // mask is not needed: the mux below reads axis 1's).
            step[1] = L::select(k.first1, one, zero);
            step[0] = one - step[1];
            stepped[1] = k.first1;
        } else {
            for a in 0..D {
                stepped[a] = L::lt(rank[a], jf);
                step[a] = L::select(stepped[a], one, zero);
            }
        }
        for a in 0..D {
            d[a] = d0[a] - step[a] + jg;
        }
        // The vertex's corner has exactly j axes stepped, so it is one of the C(D, j) corners
        // with j bits set: a chain of selects over those, the last candidate the default.
        // Candidate `c` is the vertex's corner when all its j axes have stepped, or, for
        // j = D - 1, when its one missing axis has not.
        let mut idx = [0usize; 16];
        let mut n = 0;
        for c in 0..1usize << D {
            if c.count_ones() as usize == j {
                idx[n] = c;
                n += 1;
            }
        }
        match corners {
            Corners::Lattice(_) => grads.pick::<L, D>(h.bits::<L>(k.vh[j])),
            Corners::Hashes(hs) => {
                let mut out = hs[idx[n - 1]];
                for &c in idx[..n - 1].iter() {
                    if j == D - 1 {
                        let m = (!c & ((1 << D) - 1)).trailing_zeros() as usize;
                        out = L::select_u(stepped[m], out, hs[c]);
                    } else {
                        out = L::select_u(all_stepped::<L, D>(&stepped, c), hs[c], out);
                    }
                }
                grads.pick::<L, D>(h.bits::<L>(out))
            }
            Corners::Gradients(cg) => {
                let mut out = cg[idx[n - 1]];
                for &c in idx[..n - 1].iter() {
                    if j == D - 1 {
                        let m = (!c & ((1 << D) - 1)).trailing_zeros() as usize;
                        for a in 0..D {
                            out[a] = L::select(stepped[m], out[a], cg[c][a]);
                        }
                    } else {
                        let is = all_stepped::<L, D>(&stepped, c);
                        for a in 0..D {
                            out[a] = L::select(is, cg[c][a], out[a]);
                        }
                    }
                }
                out
            }
        }
    };
    // The sums start from their first term, not from 0: that differs only in the sign of a
    // zero sum, which the value and gradient accumulators (starting from +0) absorb, so the
    // output bits are the same either way.
    let mut dot = gv[0] * d[0];
    let mut dd = d[0] * d[0];
    for a in 1..D {
        dot = dot + gv[a] * d[a];
        dd = dd + d[a] * d[a];
    }
    let t = L::max(r2 - dd, zero);
    let t2 = t * t;
    let t4 = t2 * t2;
    *value = *value + t4 * dot;
    if GRAD {
        // d/dd [t^4 (g.d)] = t^4 g - 8 t^3 (g.d) d
        let k = L::splat(8.0) * t2 * t * dot;
        for a in 0..D {
            grad[a] = grad[a] + (t4 * gv[a] - k * d[a]);
        }
    }
}

/// Whether every axis of corner `c` has stepped.
#[inline(always)]
fn all_stepped<L: Lane, const D: usize>(stepped: &[L::M; D], c: usize) -> L::M {
    let mut m: Option<L::M> = None;
    for (a, &st) in stepped.iter().enumerate() {
        if c >> a & 1 == 1 {
            m = Some(match m {
                None => st,
                Some(x) => L::and_m(x, st),
            });
        }
    }
    m.expect("a middle vertex's corner has an axis")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hash::SplitMix64;

    /// The corners' fast reduction gives `canonical_cell`'s integers: small and large periods
    /// (on both sides of the f64 and the 64-bit paths' bounds), cells near 0 and near 2^52,
    /// every dimension.
    #[test]
    fn canonical_corners_are_canonical_cells() {
        fn check<const D: usize>(rng: &mut SplitMix64) {
            for round in 0..4000 {
                let p: [u64; D] = core::array::from_fn(|_| match round % 5 {
                    0 => 1 + rng.below(12),
                    1 => 1 + rng.below(1 << 16),
                    // Across the f64 path's bound (`den g < 2^48`).
                    2 => (1 << 22) + rng.below(1 << 23),
                    3 => (1 << 29) + rng.below(1 << 29),
                    _ => 1 + (rng.next_u64() >> 12),
                });
                let p = if round % 8 == 0 { [p[0]; D] } else { p };
                let (j, g) = tiling_skew(&p);
                let k: [i64; D] = core::array::from_fn(|_| match rng.below(3) {
                    0 => rng.below(64) as i64 - 32,
                    1 => (rng.next_u64() >> 12) as i64 - (1 << 51),
                    _ => (rng.next_u64() >> 40) as i64,
                });
                let fast = canonical_corners::<D>(&k, j, g, &p);
                for (c, f) in fast.iter().enumerate().take(1 << D) {
                    let kc: [i64; D] = core::array::from_fn(|a| k[a] + ((c >> a) & 1) as i64);
                    assert_eq!(
                        *f,
                        canonical_cell(&kc, j, g, &p),
                        "corner {c} of {k:?}, P {p:?}"
                    );
                }
            }
        }
        let mut rng = SplitMix64::new(0xca_70);
        check::<1>(&mut rng);
        check::<2>(&mut rng);
        check::<3>(&mut rng);
        check::<4>(&mut rng);
    }

    /// [`PeriodBox::corners`] gives [`canonical_cell`] of every corner. Where
    /// [`PeriodBox::translate`] translates a cell, every corner of the translated cell is
    /// [`canonical_cell`] of the same corner of the original; it declines only cells with a
    /// corner across the box's edge (or beyond its exact range), and, for periods of 64 cells
    /// and more, translates most cells.
    #[test]
    fn period_box_translates_to_canonical_cells() {
        fn check<const D: usize>(rng: &mut SplitMix64) {
            let (mut translated, mut declined) = (0u32, 0u32);
            for round in 0..3000 {
                let p: [u64; D] = core::array::from_fn(|_| match round % 3 {
                    0 => 1 + rng.below(12),
                    1 => 1 + rng.below(1 << 10),
                    _ => (1 << 18) + rng.below(1 << 19),
                });
                let p = if round % 4 == 0 { [p[0]; D] } else { p };
                let (j, g) = tiling_skew(&p);
                let Some(bx) = PeriodBox::new(j, g, &p) else {
                    panic!("no box for P {p:?}");
                };
                let k: [i64; D] = core::array::from_fn(|_| match rng.below(3) {
                    0 => rng.below(64) as i64 - 32,
                    1 => rng.below(1 << 20) as i64 - (1 << 19),
                    _ => (rng.next_u64() >> 30) as i64 - (1 << 33),
                });
                let mut kf = [[0.0f64]; D];
                for a in 0..D {
                    kf[a][0] = k[a] as f64;
                }
                let large = p.iter().all(|&x| x >= 64);
                let mut corners = [[[0.0f64]; D]; 16];
                if bx.corners::<crate::lanes::Scalar, D>(&kf, &mut corners) {
                    for (c, oc) in corners.iter().enumerate().take(1 << D) {
                        let kc: [i64; D] = core::array::from_fn(|a| k[a] + ((c >> a) & 1) as i64);
                        let got: [i64; D] = core::array::from_fn(|a| oc[a][0] as i64);
                        assert_eq!(got, canonical_cell(&kc, j, g, &p), "corners: {c} of {k:?}");
                    }
                } else {
                    assert!(k.iter().any(|&x| x.unsigned_abs() as f64 >= bx.cell_max));
                }
                if !bx.translate::<crate::lanes::Scalar, D>(&mut kf) {
                    declined += large as u32;
                    for a in 0..D {
                        assert_eq!(kf[a][0], k[a] as f64, "declined {k:?} changed");
                    }
                    // Declined: some corner reduces by another translation, or `k` is past
                    // the exact range.
                    let t = |kc: &[i64; D]| {
                        let r = canonical_cell(kc, j, g, &p);
                        core::array::from_fn::<i64, D, _>(|a| kc[a] - r[a])
                    };
                    let t0 = t(&k);
                    let edge = (1..1usize << D).any(|c| {
                        let kc: [i64; D] = core::array::from_fn(|a| k[a] + ((c >> a) & 1) as i64);
                        t(&kc) != t0
                    });
                    let far = k.iter().any(|&x| x.unsigned_abs() as f64 >= bx.cell_max);
                    assert!(edge || far, "declined {k:?}, P {p:?}");
                    continue;
                }
                translated += large as u32;
                for c in 0..1usize << D {
                    let kc: [i64; D] = core::array::from_fn(|a| k[a] + ((c >> a) & 1) as i64);
                    let moved: [i64; D] =
                        core::array::from_fn(|a| kf[a][0] as i64 + ((c >> a) & 1) as i64);
                    assert_eq!(
                        moved,
                        canonical_cell(&kc, j, g, &p),
                        "corner {c} of {k:?}, P {p:?}"
                    );
                }
            }
            assert!(
                translated > 4 * declined,
                "{translated} translated, {declined} declined"
            );
        }
        let mut rng = SplitMix64::new(0xb0c5);
        check::<1>(&mut rng);
        check::<2>(&mut rng);
        check::<3>(&mut rng);
        check::<4>(&mut rng);
    }

    #[test]
    fn canonical_cells_are_periodic_representatives() {
        let p = [4u64, 8];
        let (j, g) = tiling_skew(&p);
        assert_eq!((j, g), (1, 4)); // c = 1/4, the nearest quarter to F = 0.366
        let c = j as f64 / g as f64;
        for kx in -20i64..20 {
            for ky in -20i64..20 {
                let k = [kx, ky];
                let r = canonical_cell(&k, j, g, &p);
                // Translating by a period (a lattice vector P e_a + c P 1) keeps the representative.
                let t0 = [kx + 4 + (c * 4.0) as i64, ky + (c * 4.0) as i64];
                let t1 = [kx + (c * 8.0) as i64, ky + 8 + (c * 8.0) as i64];
                assert_eq!(canonical_cell(&t0, j, g, &p), r);
                assert_eq!(canonical_cell(&t1, j, g, &p), r);
                // And it is a vertex of the same class (differs by a lattice translation).
                assert_eq!(canonical_cell(&r, j, g, &p), r);
            }
        }
    }
}
