//! The AVX2 backend of [`Lane`]: eight `f32` / `u32` samples per lane value.
//!
//! Each method is an exactly rounded instruction, or an exact integer sequence, so lane `i`
//! computes what [`crate::lanes::Scalar`] computes for sample `i`, to the bit:
//!
//! | method | instructions | why it equals the scalar reference |
//! | --- | --- | --- |
//! | `+ - *`, `div`, `sqrt` | `vaddps vsubps vmulps vdivps vsqrtps` | IEEE 754 correctly rounded, round-to-nearest-even (MXCSR default) |
//! | `-x`, `abs` | `vxorps` / `vandnps` with `-0.0` | sign-bit operations, as Rust's `-x` and `f32::abs` (NaN included) |
//! | `min(a, b)` | `vminps a, b` | the instruction is defined as `a < b ? a : b` (second operand on NaN or equal zeros), the documented semantics |
//! | `max(a, b)` | `vmaxps a, b` | `a > b ? a : b`, likewise |
//! | `lt` | `vcmpps` `LT_OQ` | ordered, quiet: false on NaN like Rust's `<` |
//! | `select` | `vblendvps` | picks by the mask's sign bit; masks are all-ones or all-zeros |
//! | `floor` | `vroundps` toward -inf, no exceptions | exact (an integral float is representable) |
//! | `add_u sub_u mul_u` | `vpaddd vpsubd vpmulld` | wrapping 32-bit, low half of the product |
//! | `shl_u shr_u` | `vpslld vpsrld` | logical shifts (counts are constants below 32) |
//! | `ge_u(a, b)` | `max_epu32(a, b) == a` | unsigned `a >= b` exactly when the unsigned max is `a` |
//! | `u_to_f` | `vcvtdq2ps` | exact for every integer below 2^24, the trait's contract |
//! | `rem_u(a, d)` | mask for powers of two; else Granlund-Montgomery multiply-high | exact quotient for every u32 `a` (see [`rem_u`](#method.rem_u)) |
//! | `gather_*` | `vpermps` for tables of at most 32 entries, else bounds-checked scalar loads | a lookup moves bits, it never rounds |
//! | `eq_u`, `and_m`, `all` | `vpcmpeqd`, `vandps`, `vmovmskps` | exact integer compare and mask logic |
//! | `split` | `vroundpd` (floor), `vsubpd`, `vcvtpd2ps`, the `1.5 * 2^52` bias, `vpermd` | floor and the subtraction are exact in f64, the one rounding to f32 is nearest-even like `as f32`; lanes at or beyond 2^51 fall back to the scalar split |
//!
//! Nothing here is FMA, `rcpps` or `rsqrtps`, and the `fma` target feature is never enabled, so
//! LLVM cannot contract a multiply and an add on its own either.
//!
//! The lane values wrap the intrinsic types so the kernels' operators (`a * b + c`) work. All
//! methods are `#[inline(always)]`; they only become single instructions when inlined into a
//! function compiled with AVX2 enabled, which [`run`] provides.

use crate::lanes::{FAST_SPLIT_MAX, Lane, LaneJob, interleave_by_lane};
use core::arch::x86_64::*;
use core::ops::Neg;

/// The AVX2 lane type (8 lanes). Only instantiated by [`run`], after the CPU check in
/// [`crate::simd::Backend::run`]; see the module documentation of [`crate::simd`] for why it is
/// not public.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Avx2;

/// Eight `f32` lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F32x8(__m256);

/// Eight `u32` lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct U32x8(__m256i);

/// Eight comparison results: each lane all ones (true) or all zeros (false), as `f32` bits.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct M32x8(__m256);

super::shape::entry_points!(Avx2, "avx2");

super::shape::lane_operators!(
    F32x8 {
        add: _mm256_add_ps,
        sub: _mm256_sub_ps,
        mul: _mm256_mul_ps
    },
    U32x8 {
        xor: _mm256_xor_si256,
        and: _mm256_and_si256,
        or: _mm256_or_si256
    }
);

impl Neg for F32x8 {
    type Output = F32x8;
    #[inline(always)]
    fn neg(self) -> F32x8 {
        F32x8(unsafe { _mm256_xor_ps(self.0, _mm256_set1_ps(-0.0)) })
    }
}
/// The high 32 bits of the 64-bit products `a[i] * m` (unsigned), per lane.
///
/// `vpmuludq` multiplies the even lanes (low words of each 64-bit half); the odd lanes are
/// shifted down and multiplied the same way; the high words are then interleaved back.
#[inline(always)]
unsafe fn mulhi_u32(a: __m256i, m: __m256i) -> __m256i {
    unsafe {
        let even = _mm256_mul_epu32(a, m);
        let odd = _mm256_mul_epu32(_mm256_srli_epi64::<32>(a), m);
        _mm256_blend_epi32::<0b1010_1010>(_mm256_srli_epi64::<32>(even), odd)
    }
}

/// Lanes `0..k` of a table register read from `p` (the others 0): `vmaskloadps` never touches
/// the masked-off memory. (A function, not a closure: a closure would not be compiled with AVX2
/// and its intrinsics would not inline.)
///
/// # Safety
///
/// AVX2 must be available; `p` must point to `min(k, 8)` readable 32-bit values.
#[inline(always)]
unsafe fn part(p: *const f32, k: usize) -> __m256 {
    unsafe {
        let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let mask = _mm256_cmpgt_epi32(_mm256_set1_epi32(k.min(8) as i32), lane);
        _mm256_maskload_ps(p, mask)
    }
}

/// `table[idx[i]]` per lane, moving the 32-bit patterns (never rounding).
///
/// Tables of at most 8, 16 or 32 entries are held in one, two or four registers and read with
/// `vpermps` (selecting by index bits 0-2) and `vblendvps` on bits 3 and 4: a few cycles instead
/// of a microcoded gather, and no memory access depends on an index, so an index out of range
/// cannot read outside the table (it returns some entry or 0, where the scalar reference would
/// panic; kernels never produce one). Larger tables are read with eight scalar loads after
/// checking every index against the length (a panic, like the scalar reference, instead of an
/// out-of-bounds read).
///
/// # Safety
///
/// AVX2 must be available; `ptr` must point to `len` readable 32-bit values.
#[inline(always)]
unsafe fn lookup(ptr: *const f32, len: usize, idx: __m256i) -> __m256 {
    unsafe {
        if len <= 8 {
            return _mm256_permutevar8x32_ps(part(ptr, len), idx);
        }
        let bit3 = _mm256_castsi256_ps(_mm256_slli_epi32::<28>(idx));
        if len <= 16 {
            let lo = _mm256_permutevar8x32_ps(_mm256_loadu_ps(ptr), idx);
            let hi = _mm256_permutevar8x32_ps(part(ptr.add(8), len - 8), idx);
            return _mm256_blendv_ps(lo, hi, bit3);
        }
        if len <= 32 {
            let t0 = _mm256_permutevar8x32_ps(_mm256_loadu_ps(ptr), idx);
            let t1 = _mm256_permutevar8x32_ps(_mm256_loadu_ps(ptr.add(8)), idx);
            let t2 = _mm256_permutevar8x32_ps(part(ptr.add(16), len - 16), idx);
            let t3 = _mm256_permutevar8x32_ps(part(ptr.add(24), len.saturating_sub(24)), idx);
            let bit4 = _mm256_castsi256_ps(_mm256_slli_epi32::<27>(idx));
            let a = _mm256_blendv_ps(t0, t1, bit3);
            let b = _mm256_blendv_ps(t2, t3, bit3);
            return _mm256_blendv_ps(a, b, bit4);
        }
        assert!(
            len <= i32::MAX as usize,
            "noisefield: lane tables are at most 2^31 entries"
        );
        let last = _mm256_set1_epi32((len - 1) as i32);
        let inside = _mm256_cmpeq_epi32(_mm256_max_epu32(idx, last), last);
        if _mm256_movemask_epi8(inside) != -1 {
            let mut i = [0u32; 8];
            _mm256_storeu_si256(i.as_mut_ptr().cast(), idx);
            panic!("noisefield: lane table index out of range: {i:?} for length {len}");
        }
        // Eight scalar loads assembled with `vpinsrd`: 5-20% faster than `vpgatherdd` on the
        // table-hash kernels on Zen 2 (where the gather is microcoded), and up to 7% on Zen 3
        // (docs/PERFORMANCE.md, Tried and not kept). Every index was checked just above, so each read is in the
        // table.
        let mut i = [0u32; 8];
        _mm256_storeu_si256(i.as_mut_ptr().cast(), idx);
        let p = ptr.cast::<i32>();
        let lo = _mm_cvtsi32_si128(*p.add(i[0] as usize));
        let lo = _mm_insert_epi32::<1>(lo, *p.add(i[1] as usize));
        let lo = _mm_insert_epi32::<2>(lo, *p.add(i[2] as usize));
        let lo = _mm_insert_epi32::<3>(lo, *p.add(i[3] as usize));
        let hi = _mm_cvtsi32_si128(*p.add(i[4] as usize));
        let hi = _mm_insert_epi32::<1>(hi, *p.add(i[5] as usize));
        let hi = _mm_insert_epi32::<2>(hi, *p.add(i[6] as usize));
        let hi = _mm_insert_epi32::<3>(hi, *p.add(i[7] as usize));
        _mm256_castsi256_ps(_mm256_inserti128_si256::<1>(_mm256_castsi128_si256(lo), hi))
    }
}

impl Lane for Avx2 {
    #[inline(always)]
    fn outline<J: LaneJob<Avx2>>(job: J) -> J::Output {
        // SAFETY: lane values of this type only exist inside `run`, after the CPU check.
        unsafe { outline(job) }
    }

    type F = F32x8;
    type U = U32x8;
    type M = M32x8;

    #[inline(always)]
    fn splat(x: f32) -> F32x8 {
        F32x8(unsafe { _mm256_set1_ps(x) })
    }
    #[inline(always)]
    fn splat_u(x: u32) -> U32x8 {
        U32x8(unsafe { _mm256_set1_epi32(x as i32) })
    }
    crate::simd::shape::one_intrinsic! {
        fn div(a: F32x8, b: F32x8) -> F32x8 = _mm256_div_ps;
        fn sqrt(a: F32x8) -> F32x8 = _mm256_sqrt_ps;
        /// `vminps a, b` is `a < b ? a : b` per lane (b on NaN and on equal zeros): the documented
        /// semantics, argument order included.
        fn min(a: F32x8, b: F32x8) -> F32x8 = _mm256_min_ps;
        /// `vmaxps a, b` is `a > b ? a : b` per lane.
        fn max(a: F32x8, b: F32x8) -> F32x8 = _mm256_max_ps;
        fn add_u(a: U32x8, b: U32x8) -> U32x8 = _mm256_add_epi32;
        fn sub_u(a: U32x8, b: U32x8) -> U32x8 = _mm256_sub_epi32;
        fn mul_u(a: U32x8, b: U32x8) -> U32x8 = _mm256_mullo_epi32;
        /// Exact for every lane below 2^24 (the trait's contract; `vcvtdq2ps` reads the lane as
        /// signed, so values of 2^31 and above would differ from the scalar conversion).
        fn u_to_f(a: U32x8) -> F32x8 = _mm256_cvtepi32_ps;
        fn f_to_u(a: F32x8) -> U32x8 = _mm256_cvttps_epi32;
        fn mulhi_u(a: U32x8, b: U32x8) -> U32x8 = mulhi_u32;
    }
    #[inline(always)]
    fn abs(a: F32x8) -> F32x8 {
        F32x8(unsafe { _mm256_andnot_ps(_mm256_set1_ps(-0.0), a.0) })
    }
    #[inline(always)]
    fn lt(a: F32x8, b: F32x8) -> M32x8 {
        M32x8(unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(a.0, b.0) })
    }
    #[inline(always)]
    fn select(m: M32x8, a: F32x8, b: F32x8) -> F32x8 {
        F32x8(unsafe { _mm256_blendv_ps(b.0, a.0, m.0) })
    }
    #[inline(always)]
    fn select_u(m: M32x8, a: U32x8, b: U32x8) -> U32x8 {
        U32x8(unsafe {
            _mm256_castps_si256(_mm256_blendv_ps(
                _mm256_castsi256_ps(b.0),
                _mm256_castsi256_ps(a.0),
                m.0,
            ))
        })
    }
    #[inline(always)]
    fn floor(a: F32x8) -> F32x8 {
        F32x8(unsafe { _mm256_round_ps::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(a.0) })
    }
    /// `a << n`; `n` below 32 (constants in every kernel, folded to `vpslld imm`).
    #[inline(always)]
    fn shl_u(a: U32x8, n: u32) -> U32x8 {
        debug_assert!(n < 32);
        U32x8(unsafe { _mm256_sll_epi32(a.0, _mm_cvtsi32_si128(n as i32)) })
    }
    /// `a >> n` (logical); `n` below 32.
    #[inline(always)]
    fn shr_u(a: U32x8, n: u32) -> U32x8 {
        debug_assert!(n < 32);
        U32x8(unsafe { _mm256_srl_epi32(a.0, _mm_cvtsi32_si128(n as i32)) })
    }
    #[inline(always)]
    fn ge_u(a: U32x8, b: U32x8) -> M32x8 {
        M32x8(unsafe { _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_max_epu32(a.0, b.0), a.0)) })
    }
    #[inline(always)]
    fn eq_u(a: U32x8, b: U32x8) -> M32x8 {
        M32x8(unsafe { _mm256_castsi256_ps(_mm256_cmpeq_epi32(a.0, b.0)) })
    }
    #[inline(always)]
    fn and_m(a: M32x8, b: M32x8) -> M32x8 {
        M32x8(unsafe { _mm256_and_ps(a.0, b.0) })
    }
    #[inline(always)]
    fn all(m: M32x8) -> bool {
        unsafe { _mm256_movemask_ps(m.0) == 0xff }
    }
    #[inline(always)]
    fn gather_u(table: &[u32], idx: U32x8) -> U32x8 {
        // SAFETY: the pointer and length come from a slice; AVX2 as everywhere here.
        U32x8(unsafe { _mm256_castps_si256(lookup(table.as_ptr().cast(), table.len(), idx.0)) })
    }
    #[inline(always)]
    fn gather_f(table: &[f32], idx: U32x8) -> F32x8 {
        F32x8(unsafe { lookup(table.as_ptr(), table.len(), idx.0) })
    }

    const N: usize = 8;
    type Scratch<T: Copy> = [T; 8];
    #[inline(always)]
    fn scratch<T: Copy>(fill: T) -> [T; 8] {
        [fill; 8]
    }
    #[inline(always)]
    fn load(s: &[f32]) -> F32x8 {
        let s = &s[..8];
        F32x8(unsafe { _mm256_loadu_ps(s.as_ptr()) })
    }
    #[inline(always)]
    fn store(v: F32x8, out: &mut [f32]) {
        let out = &mut out[..8];
        unsafe { _mm256_storeu_ps(out.as_mut_ptr(), v.0) }
    }
    /// `D` 2: `vunpcklps`/`vunpckhps` pair the lanes within each 128-bit half and two
    /// `vperm2f128` put the halves in order. `D` 3: per 128-bit half, two unpacks and seven
    /// `vshufps` form `[x0 y0 z0 x1]`, `[y1 z1 x2 y2]`, `[z2 x3 y3 z3]`, and three `vperm2f128`
    /// order the halves. Others: the default.
    #[inline(always)]
    fn store_interleaved<const D: usize>(v: [F32x8; D], out: &mut [[f32; D]]) {
        let flat = out[..8].as_flattened_mut();
        // SAFETY: every store is within `flat` (8 D floats); AVX2 as everywhere here.
        unsafe {
            match D {
                2 => {
                    let (x, y) = (v[0].0, v[1].0);
                    let lo = _mm256_unpacklo_ps(x, y);
                    let hi = _mm256_unpackhi_ps(x, y);
                    let p = flat.as_mut_ptr();
                    _mm256_storeu_ps(p, _mm256_permute2f128_ps::<0x20>(lo, hi));
                    _mm256_storeu_ps(p.add(8), _mm256_permute2f128_ps::<0x31>(lo, hi));
                }
                3 => {
                    let (x, y, z) = (v[0].0, v[1].0, v[2].0);
                    // `_MM_SHUFFLE(d, c, b, a)`: lanes `a`, `b` of the first operand, `c`, `d`
                    // of the second, within each half.
                    const fn sh(d: i32, c: i32, b: i32, a: i32) -> i32 {
                        (d << 6) | (c << 4) | (b << 2) | a
                    }
                    let xy = _mm256_unpacklo_ps(x, y); // x0 y0 x1 y1
                    let xy_hi = _mm256_unpackhi_ps(x, y); // x2 y2 x3 y3
                    let zx = _mm256_shuffle_ps::<{ sh(1, 1, 0, 0) }>(z, x); // z0 z0 x1 x1
                    let t0 = _mm256_shuffle_ps::<{ sh(2, 0, 1, 0) }>(xy, zx); // x0 y0 z0 x1
                    let yz = _mm256_shuffle_ps::<{ sh(1, 1, 1, 1) }>(y, z); // y1 y1 z1 z1
                    let t1 = _mm256_shuffle_ps::<{ sh(1, 0, 2, 0) }>(yz, xy_hi); // y1 z1 x2 y2
                    let zx3 = _mm256_shuffle_ps::<{ sh(3, 3, 2, 2) }>(z, x); // z2 z2 x3 x3
                    let yz3 = _mm256_shuffle_ps::<{ sh(3, 3, 3, 3) }>(y, z); // y3 y3 z3 z3
                    let t2 = _mm256_shuffle_ps::<{ sh(2, 0, 2, 0) }>(zx3, yz3); // z2 x3 y3 z3
                    let p = flat.as_mut_ptr();
                    _mm256_storeu_ps(p, _mm256_permute2f128_ps::<0x20>(t0, t1));
                    _mm256_storeu_ps(p.add(8), _mm256_permute2f128_ps::<0x30>(t2, t0));
                    _mm256_storeu_ps(p.add(16), _mm256_permute2f128_ps::<0x31>(t1, t2));
                }
                _ => interleave_by_lane::<Self, D>(v, out),
            }
        }
    }
    #[inline(always)]
    fn load_u(s: &[u32]) -> U32x8 {
        let s = &s[..8];
        U32x8(unsafe { _mm256_loadu_si256(s.as_ptr().cast()) })
    }
    #[inline(always)]
    fn store_u(v: U32x8, out: &mut [u32]) {
        let out = &mut out[..8];
        unsafe { _mm256_storeu_si256(out.as_mut_ptr().cast(), v.0) }
    }

    /// Four f64 lanes per register, twice. `vroundpd` toward -inf is the exact floor (`+ 0.0`
    /// turns a `-0.0` floor into the `+0.0` that the scalar `c as f64` gives, so `v - floor`
    /// keeps the scalar sign of zero); `vsubpd` is exact here; `vcvtpd2ps` rounds once to
    /// nearest-even like Rust's `as f32`. The cell becomes an integer by the `1.5 * 2^52` bias
    /// of [`FAST_SPLIT_MAX`], and `vpermd` sorts the 64-bit lanes into low and high words.
    #[inline(always)]
    fn split(v: &[f64; 8]) -> Option<(F32x8, U32x8, U32x8)> {
        unsafe {
            let v0 = _mm256_loadu_pd(v.as_ptr());
            let v1 = _mm256_loadu_pd(v.as_ptr().add(4));
            let abs = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
            let lim = _mm256_set1_pd(FAST_SPLIT_MAX);
            let ok0 = _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_and_pd(v0, abs), lim);
            let ok1 = _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_and_pd(v1, abs), lim);
            if _mm256_movemask_pd(_mm256_and_pd(ok0, ok1)) != 0xf {
                return None;
            }
            let zero = _mm256_setzero_pd();
            const FLOOR: i32 = _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC;
            let c0 = _mm256_add_pd(_mm256_round_pd::<FLOOR>(v0), zero);
            let c1 = _mm256_add_pd(_mm256_round_pd::<FLOOR>(v1), zero);
            let frac = _mm256_set_m128(
                _mm256_cvtpd_ps(_mm256_sub_pd(v1, c1)),
                _mm256_cvtpd_ps(_mm256_sub_pd(v0, c0)),
            );
            let bias = _mm256_set1_pd(6_755_399_441_055_744.0); // 1.5 * 2^52
            let bias_bits = _mm256_castpd_si256(bias);
            let i0 = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(c0, bias)), bias_bits);
            let i1 = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(c1, bias)), bias_bits);
            // Even 32-bit lanes (low words) to the low half, odd (high words) to the high half.
            let order = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
            let p0 = _mm256_permutevar8x32_epi32(i0, order);
            let p1 = _mm256_permutevar8x32_epi32(i1, order);
            let lo = _mm256_permute2x128_si256::<0x20>(p0, p1);
            let hi = _mm256_permute2x128_si256::<0x31>(p0, p1);
            // A fraction that rounded up to 1.0: the next cell, fraction 0 (carry into hi).
            let up = _mm256_cmp_ps::<_CMP_GE_OQ>(frac, _mm256_set1_ps(1.0));
            let frac = _mm256_andnot_ps(up, frac);
            let up = _mm256_castps_si256(up); // all ones = -1
            let lo = _mm256_sub_epi32(lo, up);
            let carry = _mm256_and_si256(up, _mm256_cmpeq_epi32(lo, _mm256_setzero_si256()));
            let hi = _mm256_sub_epi32(hi, carry);
            Some((F32x8(frac), U32x8(lo), U32x8(hi)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::Scalar;
    use crate::simd::LaneFn;

    /// Evaluate a lane primitive on 8 lanes with AVX2 and lane by lane with Scalar.
    struct Prim<'a> {
        a: &'a [u32; 8],
        d: u32,
        out: &'a mut [u32; 8],
    }
    impl LaneFn for Prim<'_> {
        type Output = ();
        #[inline(always)]
        fn call<L: Lane>(self) {
            for i in (0..8).step_by(L::N) {
                let a = L::load_u(&self.a[i..]);
                L::store_u(L::rem_u(a, self.d), &mut self.out[i..]);
            }
        }
    }

    /// `gather_f` on a table of the given length at indices `idx`, on the AVX2 lanes.
    struct Gather<'a> {
        table: &'a [f32],
        idx: [u32; 8],
    }
    impl LaneFn for Gather<'_> {
        type Output = [f32; 8];
        #[inline(always)]
        fn call<L: Lane>(self) -> [f32; 8] {
            let mut out = [0.0; 8];
            for i in (0..8).step_by(L::N) {
                let v = L::gather_f(self.table, L::load_u(&self.idx[i..]));
                L::store(v, &mut out[i..]);
            }
            out
        }
    }

    #[test]
    #[should_panic(expected = "index out of range")]
    fn large_table_index_out_of_range_panics_like_scalar() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            panic!("index out of range (skipped: no AVX2 on this CPU)");
        }
        let table: Vec<f32> = (0..100).map(|i| i as f32).collect();
        let mut idx = [99u32; 8];
        idx[5] = 100;
        unsafe { run(Gather { table: &table, idx }) };
    }

    #[test]
    fn large_table_lookup_matches_scalar() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("skipped: no AVX2 on this CPU");
            return;
        }
        for len in [33usize, 64, 100, 257, 4096] {
            let table: Vec<f32> = (0..len).map(|i| (i * 7 % len) as f32 - 0.5).collect();
            let idx: [u32; 8] = core::array::from_fn(|l| ((l * 131 + len / 3) % len) as u32);
            let got = unsafe { run(Gather { table: &table, idx }) };
            let want = Gather { table: &table, idx }.call::<Scalar>();
            assert_eq!(got, want, "table of {len}");
        }
    }

    #[test]
    fn remainder_is_exact() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("skipped: no AVX2 on this CPU");
            return;
        }
        let edge = [
            0u32,
            1,
            2,
            3,
            u32::MAX,
            u32::MAX - 1,
            1 << 31,
            (1 << 31) - 1,
        ];
        let mut x = 0x1234_5678u32;
        let mut divisors: Vec<u32> = (1..=1100).collect();
        divisors.extend([
            65535,
            65536,
            65537,
            1 << 20,
            (1 << 31) - 1,
            1 << 31,
            (1 << 31) + 1,
            u32::MAX - 1,
            u32::MAX,
        ]);
        for &d in &divisors {
            for round in 0..40 {
                let mut a = [0u32; 8];
                for (i, ai) in a.iter_mut().enumerate() {
                    x ^= x << 13;
                    x ^= x >> 17;
                    x ^= x << 5;
                    *ai = match round {
                        0 => edge[i],
                        // Just below and at multiples of d, where a quotient error shows.
                        1 => (d.wrapping_mul(x % 1000)).wrapping_sub(i as u32 & 1),
                        2 => u32::MAX - (i as u32) * d.min(1 << 28),
                        _ => x,
                    };
                }
                let mut got = [0u32; 8];
                unsafe {
                    run(Prim {
                        a: &a,
                        d,
                        out: &mut got,
                    })
                };
                let mut want = [0u32; 8];
                Prim {
                    a: &a,
                    d,
                    out: &mut want,
                }
                .call::<Scalar>();
                assert_eq!(got, want, "{a:?} % {d}");
            }
        }
    }
}
