//! The lane abstraction every kernel is written over.
//!
//! A kernel is written once, generic over [`Lane`], and evaluates one sample per lane. The scalar
//! backend [`Scalar`] (one `f32`/`u32` per lane) is the reference: it is always built, always
//! tested, and every SIMD backend added later must give bit-identical results to it. That is
//! possible because the trait only offers operations that IEEE 754 defines exactly (add, sub,
//! mul, div, sqrt, min/max, compare, convert) and wrapping integer arithmetic — no fused
//! multiply-add, no approximate reciprocal, no transcendental. Rust never contracts `a * b + c`
//! into an FMA on its own, so the scalar code is exactly the sequence of roundings written.
//!
//! Operator overloading on the associated types keeps kernels readable: `a * b + c` is written
//! as it reads and rounds after each operation, in the order written.

use core::ops::{Add, BitAnd, BitOr, BitXor, Mul, Neg, Sub};

/// Below this magnitude (2^51) [`Lane::split`] splits every lane at once: an integral f64 `c`
/// with `|c| < 2^51` plus `1.5 * 2^52` lies in [2^52, 2^53), where the spacing is 1, so the
/// sum is exact and its bit pattern minus that of `1.5 * 2^52` is `c` as a two's-complement
/// integer. Coordinates from 2^51 to 2^52 (still valid lattice positions) are split lane by lane.
pub const FAST_SPLIT_MAX: f64 = 2_251_799_813_685_248.0; // 2^51

/// A piece of generic code for one lane type, run by [`Lane::outline`] as a function of its own.
///
/// The kernels are `#[inline(always)]` so that every lane method becomes its instruction inside
/// the backend's target-feature context ([`crate::simd`]); but a kernel inlined at every call
/// site (main layer, warp layers, grid rows, points, with and without gradient) is compiled
/// once per site. A job marks a code-size boundary instead: its `call` (also
/// `#[inline(always)]`) is compiled once per lane type, inside that lane type's context, and
/// every caller calls that one copy.
pub trait LaneJob<L: Lane> {
    /// What `call` returns.
    type Output;
    /// Run the job.
    fn call(self) -> Self::Output;
}

/// A divisor `d >= 1` for [`Lane::rem_by`], with the constants of the SIMD backends'
/// multiply-high remainder computed once: Granlund and Montgomery (1994), figure 4.1,
/// `l = ceil(log2 d)` and `m = floor(2^32 (2^l - d) / d) + 1` (for `d` not a power of two).
/// Computing them costs a 64-bit division, which a remainder inside a branch (a gradient pick
/// on a cache miss) otherwise paid on every call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Divisor {
    d: u32,
    l: u32,
    m: u32,
}

impl Divisor {
    /// The divisor `d`; panics on 0 (like `%`). A `const fn`, so that a divisor known at
    /// compile time (a gradient count, [`crate::lattice::gradient_count`]) folds into the
    /// remainder's instructions.
    pub const fn new(d: u32) -> Divisor {
        assert!(d != 0, "noisefield: a remainder by zero");
        if d.is_power_of_two() {
            return Divisor { d, l: 0, m: 0 };
        }
        let l = 32 - (d - 1).leading_zeros(); // 2..=32 for d >= 3
        let m = ((((1u64 << l) - d as u64) << 32) / d as u64 + 1) as u32;
        Divisor { d, l, m }
    }
    /// `d`.
    pub const fn get(self) -> u32 {
        self.d
    }
    /// `(l, m)` above; `(0, 0)` for a power of two.
    pub const fn magic(self) -> (u32, u32) {
        (self.l, self.m)
    }
}

/// [`Lane::store_interleaved`] lane by lane through scratch arrays: the default, and the
/// backends' other `D`.
#[inline(always)]
pub(crate) fn interleave_by_lane<L: Lane, const D: usize>(v: [L::F; D], out: &mut [[f32; D]]) {
    let mut vs = [L::scratch(0.0f32); D];
    for a in 0..D {
        L::store(v[a], vs[a].as_mut());
    }
    for (i, oi) in out[..L::N].iter_mut().enumerate() {
        for a in 0..D {
            oi[a] = vs[a].as_ref()[i];
        }
    }
}

/// One SIMD width of float32 and uint32 lanes with the exact operations kernels may use.
pub trait Lane: Copy + 'static {
    /// `f32` lanes.
    type F: Copy
        + Add<Output = Self::F>
        + Sub<Output = Self::F>
        + Mul<Output = Self::F>
        + Neg<Output = Self::F>;
    /// `u32` lanes (wrapping arithmetic only through the methods below).
    type U: Copy + BitXor<Output = Self::U> + BitAnd<Output = Self::U> + BitOr<Output = Self::U>;
    /// Lane mask produced by comparisons.
    type M: Copy;

    /// Number of lanes.
    const N: usize;
    /// `N` values of `T` (`[T; N]`): per-lane scratch for drivers, which split coordinates and
    /// gather hash words lane by lane before loading them into lanes.
    type Scratch<T: Copy>: Copy + AsRef<[T]> + AsMut<[T]>;
    /// Scratch with every entry `fill`.
    fn scratch<T: Copy>(fill: T) -> Self::Scratch<T>;
    /// Lanes from the first `N` floats of `x`.
    fn load(x: &[f32]) -> Self::F;
    /// Write the lanes to the first `N` entries of `out`.
    fn store(v: Self::F, out: &mut [f32]);
    /// Integer lanes from the first `N` words of `x`.
    fn load_u(x: &[u32]) -> Self::U;
    /// Write the integer lanes to the first `N` entries of `out`.
    fn store_u(v: Self::U, out: &mut [u32]);

    /// Every lane `x`.
    fn splat(x: f32) -> Self::F;
    /// Every lane `x`.
    fn splat_u(x: u32) -> Self::U;

    /// Correctly rounded division (never an approximate reciprocal).
    fn div(a: Self::F, b: Self::F) -> Self::F;
    /// Correctly rounded square root (never an approximation).
    fn sqrt(a: Self::F) -> Self::F;
    /// `min`/`max` with the SSE semantics `if a < b { a } else { b }` so NaN handling is fixed.
    fn min(a: Self::F, b: Self::F) -> Self::F;
    /// `if a > b { a } else { b }`.
    fn max(a: Self::F, b: Self::F) -> Self::F;
    /// Absolute value (clears the sign bit).
    fn abs(a: Self::F) -> Self::F;
    /// `a < b` per lane.
    fn lt(a: Self::F, b: Self::F) -> Self::M;
    /// Per lane `if m { a } else { b }`.
    fn select(m: Self::M, a: Self::F, b: Self::F) -> Self::F;
    /// Per lane `if m { a } else { b }` on integer lanes.
    fn select_u(m: Self::M, a: Self::U, b: Self::U) -> Self::U;
    /// Round toward negative infinity to an integral float (exact).
    fn floor(a: Self::F) -> Self::F;

    /// Wrapping addition.
    fn add_u(a: Self::U, b: Self::U) -> Self::U;
    /// Wrapping subtraction.
    fn sub_u(a: Self::U, b: Self::U) -> Self::U;
    /// Wrapping multiplication (low 32 bits).
    fn mul_u(a: Self::U, b: Self::U) -> Self::U;
    /// Shift left by a constant below 32.
    fn shl_u(a: Self::U, n: u32) -> Self::U;
    /// Logical shift right by a constant below 32.
    fn shr_u(a: Self::U, n: u32) -> Self::U;
    /// `a >= b` (unsigned) per lane.
    fn ge_u(a: Self::U, b: Self::U) -> Self::M;
    /// `a == b` per lane.
    fn eq_u(a: Self::U, b: Self::U) -> Self::M;
    /// Per lane `a && b`.
    fn and_m(a: Self::M, b: Self::M) -> Self::M;
    /// Whether every lane of `m` is true.
    fn all(m: Self::M) -> bool;
    /// Exact conversion of an integer below 2^24 to float.
    fn u_to_f(a: Self::U) -> Self::F;
    /// Exact conversion of a whole float in [0, 2^24) to an integer.
    fn f_to_u(a: Self::F) -> Self::U;
    /// The high 32 bits of the 64-bit product `a * b` (unsigned).
    fn mulhi_u(a: Self::U, b: Self::U) -> Self::U;
    /// Unsigned remainder `a % b` (`b` is the same for every lane; never 0): [`Lane::rem_by`]
    /// with the divisor's constants derived here (one 64-bit division, which LLVM hoists when
    /// `b` is loop-invariant).
    #[inline(always)]
    fn rem_u(a: Self::U, b: u32) -> Self::U {
        Self::rem_by(a, Divisor::new(b))
    }
    /// Per-lane table lookup `table[idx]`; every index is in range by construction.
    fn gather_u(table: &[u32], idx: Self::U) -> Self::U;
    /// Per-lane float table lookup `table[idx]`.
    fn gather_f(table: &[f32], idx: Self::U) -> Self::F;
    /// [`Lane::gather_f`] of a row table's window (`rows::look`: `N`, `2N` or `4N` entries,
    /// every index in range by construction). A backend whose general gather is slow for
    /// tables of a few registers reads these differently (simd128: byte shuffles); for the
    /// others it is `gather_f`, whose small-table path is already a register permute.
    #[inline(always)]
    fn window_f(table: &[f32], idx: Self::U) -> Self::F {
        Self::gather_f(table, idx)
    }
    /// Store `D` vectors interleaved, `out[i][a] = v[a][i]` for every lane `i` (a full batch's
    /// gradients, `[f32; D]` per sample); `out` holds at least `N` entries. Data movement
    /// only, so the same bits on every backend. The default goes lane by lane through scratch
    /// arrays; AVX2, AVX-512 and NEON interleave in registers for `D` 2 and 3 (the gradient
    /// grids that shading reads).
    #[inline(always)]
    fn store_interleaved<const D: usize>(v: [Self::F; D], out: &mut [[f32; D]]) {
        interleave_by_lane::<Self, D>(v, out);
    }

    /// Split `N` f64 lattice coordinates at once, lane `i` exactly as
    /// [`split`](crate::lattice::exact::split) splits `v[i]`: the fraction `v - floor(v)` rounded once
    /// to f32 (the next cell with fraction 0 where that rounds to 1), and the low and high 32-bit
    /// words of the 64-bit cell `floor(v)`. `None` when some lane is NaN or not below
    /// [`FAST_SPLIT_MAX`] in magnitude; the caller then splits lane by lane.
    ///
    /// The default splits lane by lane; SIMD backends override it with f64 vector instructions
    /// (all exact: floor, subtract, one rounding to f32).
    #[inline(always)]
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // written negated so NaN is refused too
    fn split(v: &Self::Scratch<f64>) -> Option<(Self::F, Self::U, Self::U)> {
        let mut f = Self::scratch(0.0f32);
        let mut lo = Self::scratch(0u32);
        let mut hi = Self::scratch(0u32);
        for (i, &x) in v.as_ref().iter().enumerate() {
            if !(x.abs() < FAST_SPLIT_MAX) {
                return None;
            }
            let (c, fr) = crate::lattice::exact::split(x)?;
            f.as_mut()[i] = fr;
            lo.as_mut()[i] = c as u32;
            hi.as_mut()[i] = (c >> 32) as u32;
        }
        Some((
            Self::load(f.as_ref()),
            Self::load_u(lo.as_ref()),
            Self::load_u(hi.as_ref()),
        ))
    }

    /// Run `job` in a function of its own, never inlined into the caller, compiled with this
    /// lane type's target features so the lane methods inside it are single instructions. The
    /// cost is one call; the gain is that the job's code exists once per lane type rather than
    /// once per call site ([`LaneJob`]).
    fn outline<J: LaneJob<Self>>(job: J) -> J::Output;

    /// `a % d` per lane for every u32 `a`, without a divide, from the divisor's precomputed
    /// constants ([`Divisor`]). Powers of two: `a & (d - 1)`. Otherwise Granlund and Montgomery
    /// (1994), figure 4.1: `l = ceil(log2 d)`, `m = floor(2^32 (2^l - d) / d) + 1` (fits 32
    /// bits as `d > 2^(l-1)`), `t = mulhi(m, a)`, `q = (t + ((a - t) >> 1)) >> (l - 1)`, which
    /// is `floor(a / d)` for all `0 <= a < 2^32`; then `a - q d`. Cost: 4 multiplies (the
    /// multiply-high is two) and 8 simple operations.
    #[inline(always)]
    fn rem_by(a: Self::U, d: Divisor) -> Self::U {
        let (l, m) = d.magic();
        let d = d.get();
        if d.is_power_of_two() {
            return a & Self::splat_u(d - 1);
        }
        let t = Self::mulhi_u(a, Self::splat_u(m));
        let q = Self::shr_u(Self::add_u(t, Self::shr_u(Self::sub_u(a, t), 1)), l - 1);
        Self::sub_u(a, Self::mul_u(q, Self::splat_u(d)))
    }

    /// Rotate left by a constant.
    #[inline(always)]
    fn rotl_u(a: Self::U, n: u32) -> Self::U {
        Self::shl_u(a, n) | Self::shr_u(a, 32 - n)
    }
}

/// `f32::clamp` over lanes as its definition, `if v < lo { lo }`, then `if hi < v { hi }`, so
/// that -0.0, NaN and the order of tests match the scalar reference exactly. Written with the
/// trait's `max(lo, v)` = `lo > v ? lo : v` and `min(hi, v)` = `hi < v ? hi : v`, which are
/// those two tests to the bit (NaN compares false either way and keeps `v`): one instruction
/// each on AVX2, AVX-512 and simd128, where a compare and a select take two to four.
#[inline(always)]
pub fn clamp<L: Lane>(v: L::F, lo: f32, hi: f32) -> L::F {
    let (lo, hi) = (L::splat(lo), L::splat(hi));
    L::min(hi, L::max(lo, v))
}

/// The scalar reference backend: one sample per lane.
#[derive(Clone, Copy, Debug, Default)]
pub struct Scalar;

impl Lane for Scalar {
    type F = f32;
    type U = u32;

    #[inline(never)]
    fn outline<J: LaneJob<Scalar>>(job: J) -> J::Output {
        job.call()
    }
    type M = bool;

    const N: usize = 1;
    type Scratch<T: Copy> = [T; 1];
    #[inline(always)]
    fn scratch<T: Copy>(fill: T) -> [T; 1] {
        [fill]
    }
    #[inline(always)]
    fn load(x: &[f32]) -> f32 {
        x[0]
    }
    #[inline(always)]
    fn store(v: f32, out: &mut [f32]) {
        out[0] = v;
    }
    #[inline(always)]
    fn load_u(x: &[u32]) -> u32 {
        x[0]
    }
    #[inline(always)]
    fn store_u(v: u32, out: &mut [u32]) {
        out[0] = v;
    }
    #[inline(always)]
    fn splat(x: f32) -> f32 {
        x
    }
    #[inline(always)]
    fn splat_u(x: u32) -> u32 {
        x
    }
    #[inline(always)]
    fn div(a: f32, b: f32) -> f32 {
        a / b
    }
    #[inline(always)]
    fn sqrt(a: f32) -> f32 {
        a.sqrt()
    }
    #[inline(always)]
    fn min(a: f32, b: f32) -> f32 {
        if a < b { a } else { b }
    }
    #[inline(always)]
    fn max(a: f32, b: f32) -> f32 {
        if a > b { a } else { b }
    }
    #[inline(always)]
    fn abs(a: f32) -> f32 {
        a.abs()
    }
    #[inline(always)]
    fn lt(a: f32, b: f32) -> bool {
        a < b
    }
    #[inline(always)]
    fn select(m: bool, a: f32, b: f32) -> f32 {
        if m { a } else { b }
    }
    #[inline(always)]
    fn select_u(m: bool, a: u32, b: u32) -> u32 {
        if m { a } else { b }
    }
    #[inline(always)]
    fn floor(a: f32) -> f32 {
        a.floor()
    }
    #[inline(always)]
    fn add_u(a: u32, b: u32) -> u32 {
        a.wrapping_add(b)
    }
    #[inline(always)]
    fn sub_u(a: u32, b: u32) -> u32 {
        a.wrapping_sub(b)
    }
    #[inline(always)]
    fn mul_u(a: u32, b: u32) -> u32 {
        a.wrapping_mul(b)
    }
    #[inline(always)]
    fn shl_u(a: u32, n: u32) -> u32 {
        a << n
    }
    #[inline(always)]
    fn shr_u(a: u32, n: u32) -> u32 {
        a >> n
    }
    #[inline(always)]
    fn ge_u(a: u32, b: u32) -> bool {
        a >= b
    }
    #[inline(always)]
    fn eq_u(a: u32, b: u32) -> bool {
        a == b
    }
    #[inline(always)]
    fn and_m(a: bool, b: bool) -> bool {
        a && b
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn u_to_f(a: u32) -> f32 {
        a as f32
    }
    #[inline(always)]
    fn f_to_u(a: f32) -> u32 {
        a as u32
    }
    #[inline(always)]
    fn mulhi_u(a: u32, b: u32) -> u32 {
        ((a as u64 * b as u64) >> 32) as u32
    }
    #[inline(always)]
    fn rem_u(a: u32, b: u32) -> u32 {
        a % b
    }
    #[inline(always)]
    fn gather_u(table: &[u32], idx: u32) -> u32 {
        table[idx as usize]
    }
    #[inline(always)]
    fn gather_f(table: &[f32], idx: u32) -> f32 {
        table[idx as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hash::SplitMix64;

    #[test]
    fn scalar_remainder_by_a_divisor_is_the_remainder() {
        let mut rng = SplitMix64::new(5);
        let mut ds: Vec<u32> = (1..=300).collect();
        ds.extend([
            (1 << 31) - 1,
            1 << 31,
            (1 << 31) + 1,
            3_000_000_007,
            u32::MAX - 1,
            u32::MAX,
        ]);
        ds.extend((0..200).map(|_| rng.next_u64() as u32 | 1));
        for &d in &ds {
            let div = Divisor::new(d);
            let edges = [0, 1, d - 1, d, d.wrapping_add(1), u32::MAX - 1, u32::MAX];
            let random = (0..200).map(|_| rng.next_u64() as u32);
            for a in edges.into_iter().chain(random) {
                assert_eq!(Scalar::rem_by(a, div), a % d, "{a} % {d}");
            }
        }
    }
}
