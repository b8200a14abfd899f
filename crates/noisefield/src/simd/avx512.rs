//! The AVX-512 backend of [`Lane`]: sixteen `f32` / `u32` samples per lane value.
//!
//! Written to the same exactness rules as the AVX2 backend and checked on AVX-512 hardware (the
//! whole test suite, see [`crate::simd`]); available where the CPU has AVX-512F, unless
//! `NOISEFIELD_AVX512=0`.
//!
//! Each method is an exactly rounded instruction, or an exact integer sequence, so lane `i`
//! computes what [`crate::lanes::Scalar`] computes for sample `i`, to the bit:
//!
//! | method | instructions | why it equals the scalar reference |
//! | --- | --- | --- |
//! | `+ - *`, `div`, `sqrt` | `vaddps vsubps vmulps vdivps vsqrtps` (zmm, no embedded rounding) | IEEE 754 correctly rounded, round-to-nearest-even (MXCSR default) |
//! | `-x`, `abs` | `vpxord` / `vpandnd` with the sign bit | sign-bit operations, as Rust's `-x` and `f32::abs` (NaN included) |
//! | `min(a, b)` | `vminps a, b` | Intel's pseudocode for the EVEX form is the SSE one: `a < b ? a : b`, the second operand on NaN (either) or on equal values (`±0`), the documented semantics |
//! | `max(a, b)` | `vmaxps a, b` | `a > b ? a : b`, likewise |
//! | `lt` | `vcmpps` `LT_OQ` into a `k` mask | ordered, quiet: false on NaN like Rust's `<` |
//! | `select`, `select_u` | `vblendmps` / `vpblendmd` by the `k` mask | one mask bit per lane, no sign-bit convention needed |
//! | `floor` | `vrndscaleps` imm 9 (scale 0, toward -inf, suppress precision exceptions) | exact (an integral float is representable) |
//! | `add_u sub_u mul_u` | `vpaddd vpsubd vpmulld` | wrapping 32-bit, low half of the product |
//! | `shl_u shr_u` | `vpslld vpsrld` | logical shifts (counts are constants below 32) |
//! | `rotl_u` | `vprold` / `vprolvd` | a rotation, equal to the default `shl | shr` for counts 1 to 31 |
//! | `ge_u(a, b)` | `vpcmpud` `NLT` | the unsigned compare exists in AVX-512F |
//! | `u_to_f` | `vcvtudq2ps` | unsigned, round-to-nearest-even: equal to `as f32` for *every* `u32` (the contract only asks below 2^24) |
//! | `rem_u(a, d)` | mask for powers of two; else Granlund-Montgomery multiply-high (`vpmuludq` on even and odd lanes) | exact quotient for every u32 `a` (see [`rem_u`](#method.rem_u)) |
//! | `split` | `vrndscalepd` floor, `vsubpd`, `vcvtpd2ps`, the `1.5 * 2^52` bias, `vpermt2d` | as the AVX2 override: floor and subtract are exact in f64, one rounding to f32 to nearest even, the carry of a fraction that rounded to 1.0 under a `k` mask |
//! | `gather_*` | `vpermps` for tables of at most 16 entries, `vpermt2ps` for at most 32, else bounds-checked `vgatherdps` | a lookup moves bits, it never rounds |
//! | `store_interleaved` (`D` 2, 3) | `vpermt2ps` by constant indices, then `vmovups` | data movement only |
//!
//! Nothing here is FMA, `vrcp14ps`, `vrsqrt14ps` or any other approximation. **FMA note:** the
//! AVX2 backend keeps the `fma` target feature off; here that is impossible, because rustc's
//! `avx512f` feature implies `avx2`, `fma` and `f16c` (LLVM requires it). What keeps LLVM from
//! contracting `a * b + c` is the same thing that protects the scalar reference when it is built
//! with `-C target-cpu=native`: Rust never attaches the `contract` fast-math flag to a float
//! operation, and without it LLVM does not fuse. The tests below compare every primitive with
//! the scalar reference, and a contraction would show there as a changed low bit.
//!
//! Target features: `avx512f` only (every intrinsic below is AVX-512F; none needs BW, DQ or VL).
//!
//! The lane values wrap the intrinsic types so the kernels' operators (`a * b + c`) work. All
//! methods are `#[inline(always)]`; they only become single instructions when inlined into a
//! function compiled with AVX-512F enabled, which [`run`] provides.
//!
//! **Toolchain:** the AVX-512 intrinsics and the `avx512f` target feature are stable since Rust
//! 1.89, so this module needs Rust 1.89 or newer (the workspace's `rust-version` must say so;
//! `#[clippy::msrv = "1.89"]` on the module declaration tells clippy).

use crate::lanes::{FAST_SPLIT_MAX, Lane, LaneJob, interleave_by_lane};
use core::arch::x86_64::*;
use core::ops::Neg;

/// The AVX-512 lane type (16 lanes). Only instantiated by [`run`], after the CPU check in
/// [`crate::simd::Backend::run`]; see the module documentation of [`crate::simd`] for why it is
/// not public.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Avx512;

/// Sixteen `f32` lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F32x16(__m512);

/// Sixteen `u32` lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct U32x16(__m512i);

/// Sixteen comparison results: bit `i` of a `k` mask register is lane `i`.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct M16(__mmask16);

/// The sign bit of an `f32`, as every lane of an integer register.
const SIGN: i32 = i32::MIN;

/// `vpermt2ps` indices of [`Lane::store_interleaved`] for `D` 2: output vector `k`, entry `j`
/// is float `p = 16 k + j` of the interleaved run, sample `p / 2`'s axis `p % 2`; index `i`
/// names lane `i` of `x`, `16 + i` lane `i` of `y`.
const INTERLEAVE2: [[u32; 16]; 2] = {
    let mut t = [[0u32; 16]; 2];
    let mut p = 0;
    while p < 32 {
        t[p / 16][p % 16] = (p / 2 + 16 * (p % 2)) as u32;
        p += 1;
    }
    t
};

/// The same for `D` 3, two steps per output vector: float `p = 16 k + j` is sample `p / 3`'s
/// axis `p % 3`. The first step takes `x` (`i`) and `y` (`16 + i`) entries, any entry where
/// `z` goes; the second keeps entry `j` of the first (`j`) or takes lane `i` of `z` (`16 + i`).
const INTERLEAVE3: [[[u32; 16]; 2]; 3] = {
    let mut t = [[[0u32; 16]; 2]; 3];
    let mut p = 0;
    while p < 48 {
        let (k, j, i, axis) = (p / 16, p % 16, (p / 3) as u32, p % 3);
        t[k][0][j] = match axis {
            0 => i,
            1 => 16 + i,
            _ => 0,
        };
        t[k][1][j] = if axis == 2 { 16 + i } else { j as u32 };
        p += 1;
    }
    t
};

super::shape::entry_points!(Avx512, "avx512f");

super::shape::lane_operators!(
    F32x16 {
        add: _mm512_add_ps,
        sub: _mm512_sub_ps,
        mul: _mm512_mul_ps
    },
    U32x16 {
        xor: _mm512_xor_si512,
        and: _mm512_and_si512,
        or: _mm512_or_si512
    }
);

impl Neg for F32x16 {
    type Output = F32x16;
    /// Flips the sign bit with an integer xor (`vxorps zmm` would need AVX-512DQ).
    #[inline(always)]
    fn neg(self) -> F32x16 {
        F32x16(unsafe {
            _mm512_castsi512_ps(_mm512_xor_si512(
                _mm512_castps_si512(self.0),
                _mm512_set1_epi32(SIGN),
            ))
        })
    }
}
/// The high 32 bits of the 64-bit products `a[i] * m` (unsigned), per lane.
///
/// `vpmuludq` multiplies the even lanes (low words of each 64-bit half); the odd lanes are
/// shifted down and multiplied the same way; the high words are then merged back by the mask
/// `0xAAAA` (odd lanes from the odd products, even lanes from the even products shifted down).
///
/// # Safety
///
/// AVX-512F must be available.
#[inline(always)]
unsafe fn mulhi_u32(a: __m512i, m: __m512i) -> __m512i {
    unsafe {
        let even = _mm512_mul_epu32(a, m);
        let odd = _mm512_mul_epu32(_mm512_srli_epi64::<32>(a), m);
        _mm512_mask_blend_epi32(0xAAAA, _mm512_srli_epi64::<32>(even), odd)
    }
}

/// The mask of lanes `0..min(k, 16)`.
#[inline(always)]
fn first(k: usize) -> __mmask16 {
    if k >= 16 {
        0xFFFF
    } else {
        ((1u32 << k) - 1) as __mmask16
    }
}

/// `table[idx[i]]` per lane, moving the 32-bit patterns (never rounding).
///
/// Tables of at most 16 entries are held in one register and read with `vpermps` (index bits
/// 0-3); tables of at most 32 in two, read with `vpermt2ps` (bits 0-4). The registers are loaded
/// with masked loads (`vmovups` with a `k` mask), which never touch the memory of masked-off
/// lanes, so no memory access depends on an index and an index out of range cannot read outside
/// the table (it returns some entry or 0, where the scalar reference would panic; kernels never
/// produce one). Larger tables are read with `vgatherdps` after checking every index against
/// the length (a panic, like the scalar reference, instead of an out-of-bounds read).
///
/// # Safety
///
/// AVX-512F must be available; `ptr` must point to `len` readable 32-bit values.
#[inline(always)]
unsafe fn lookup(ptr: *const f32, len: usize, idx: __m512i) -> __m512 {
    unsafe {
        if len <= 16 {
            return _mm512_permutexvar_ps(idx, _mm512_maskz_loadu_ps(first(len), ptr));
        }
        if len <= 32 {
            let lo = _mm512_loadu_ps(ptr);
            let hi = _mm512_maskz_loadu_ps(first(len - 16), ptr.add(16));
            return _mm512_permutex2var_ps(lo, idx, hi);
        }
        assert!(
            len <= i32::MAX as usize,
            "noisefield: lane tables are at most 2^31 entries"
        );
        let last = _mm512_set1_epi32((len - 1) as i32);
        if _mm512_cmpgt_epu32_mask(idx, last) != 0 {
            let mut i = [0u32; 16];
            _mm512_storeu_si512(i.as_mut_ptr().cast(), idx);
            panic!("noisefield: lane table index out of range: {i:?} for length {len}");
        }
        // Every index was checked just above, so each of the sixteen reads is in the table
        // (indices below 2^31 are non-negative as the signed offsets `vgatherdps` reads).
        // Not measured against sixteen scalar loads (the AVX2 backend's choice on Zen 2): that
        // needs AVX-512 hardware.
        _mm512_i32gather_ps::<4>(idx, ptr)
    }
}

impl Lane for Avx512 {
    #[inline(always)]
    fn outline<J: LaneJob<Avx512>>(job: J) -> J::Output {
        // SAFETY: lane values of this type only exist inside `run`, after the CPU check.
        unsafe { outline(job) }
    }

    type F = F32x16;
    type U = U32x16;
    type M = M16;

    #[inline(always)]
    fn splat(x: f32) -> F32x16 {
        F32x16(unsafe { _mm512_set1_ps(x) })
    }
    #[inline(always)]
    fn splat_u(x: u32) -> U32x16 {
        U32x16(unsafe { _mm512_set1_epi32(x as i32) })
    }
    crate::simd::shape::one_intrinsic! {
        fn div(a: F32x16, b: F32x16) -> F32x16 = _mm512_div_ps;
        fn sqrt(a: F32x16) -> F32x16 = _mm512_sqrt_ps;
        /// `vminps a, b` is `a < b ? a : b` per lane (b when either is NaN and on equal zeros): the
        /// documented semantics, argument order included. (`_mm512_min_ps` is LLVM's
        /// `x86.avx512.min.ps.512`, which keeps the operand order; it is not `minnum`.)
        fn min(a: F32x16, b: F32x16) -> F32x16 = _mm512_min_ps;
        /// `vmaxps a, b` is `a > b ? a : b` per lane.
        fn max(a: F32x16, b: F32x16) -> F32x16 = _mm512_max_ps;
        fn add_u(a: U32x16, b: U32x16) -> U32x16 = _mm512_add_epi32;
        fn sub_u(a: U32x16, b: U32x16) -> U32x16 = _mm512_sub_epi32;
        fn mul_u(a: U32x16, b: U32x16) -> U32x16 = _mm512_mullo_epi32;
        /// `vcvtudq2ps`: the unsigned conversion, rounded to nearest even, so equal to the scalar
        /// `a as f32` for every `u32` (the trait only asks for exactness below 2^24).
        fn u_to_f(a: U32x16) -> F32x16 = _mm512_cvtepu32_ps;
        fn f_to_u(a: F32x16) -> U32x16 = _mm512_cvttps_epi32;
        fn mulhi_u(a: U32x16, b: U32x16) -> U32x16 = mulhi_u32;
    }
    /// Clears the sign bit with an integer and-not (`vandnps zmm` would need AVX-512DQ).
    #[inline(always)]
    fn abs(a: F32x16) -> F32x16 {
        F32x16(unsafe {
            _mm512_castsi512_ps(_mm512_andnot_si512(
                _mm512_set1_epi32(SIGN),
                _mm512_castps_si512(a.0),
            ))
        })
    }
    #[inline(always)]
    fn lt(a: F32x16, b: F32x16) -> M16 {
        M16(unsafe { _mm512_cmp_ps_mask::<_CMP_LT_OQ>(a.0, b.0) })
    }
    /// `vblendmps`: lanes whose mask bit is set from `a`, the others from `b` (the intrinsic
    /// takes the *second* vector where the bit is set, hence the order).
    #[inline(always)]
    fn select(m: M16, a: F32x16, b: F32x16) -> F32x16 {
        F32x16(unsafe { _mm512_mask_blend_ps(m.0, b.0, a.0) })
    }
    #[inline(always)]
    fn select_u(m: M16, a: U32x16, b: U32x16) -> U32x16 {
        U32x16(unsafe { _mm512_mask_blend_epi32(m.0, b.0, a.0) })
    }
    /// `vrndscaleps` with scale 0 (keep no fraction bits), rounding toward -inf, precision
    /// exception suppressed: `floor`, NaN quieted as the scalar `floorf` / `roundss` does.
    #[inline(always)]
    fn floor(a: F32x16) -> F32x16 {
        F32x16(unsafe {
            _mm512_roundscale_ps::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(a.0)
        })
    }
    /// `a << n`; `n` below 32 (constants in every kernel, folded to `vpslld imm`).
    #[inline(always)]
    fn shl_u(a: U32x16, n: u32) -> U32x16 {
        debug_assert!(n < 32);
        U32x16(unsafe { _mm512_sll_epi32(a.0, _mm_cvtsi32_si128(n as i32)) })
    }
    /// `a >> n` (logical); `n` below 32.
    #[inline(always)]
    fn shr_u(a: U32x16, n: u32) -> U32x16 {
        debug_assert!(n < 32);
        U32x16(unsafe { _mm512_srl_epi32(a.0, _mm_cvtsi32_si128(n as i32)) })
    }
    /// One rotate (`vprold imm` for a constant `n`) instead of the default's two shifts and an
    /// or; the same bits for every `n` below 32.
    #[inline(always)]
    fn rotl_u(a: U32x16, n: u32) -> U32x16 {
        debug_assert!(n < 32);
        U32x16(unsafe { _mm512_rolv_epi32(a.0, _mm512_set1_epi32(n as i32)) })
    }
    #[inline(always)]
    fn ge_u(a: U32x16, b: U32x16) -> M16 {
        M16(unsafe { _mm512_cmpge_epu32_mask(a.0, b.0) })
    }
    #[inline(always)]
    fn eq_u(a: U32x16, b: U32x16) -> M16 {
        M16(unsafe { _mm512_cmpeq_epi32_mask(a.0, b.0) })
    }
    #[inline(always)]
    fn and_m(a: M16, b: M16) -> M16 {
        M16(a.0 & b.0)
    }
    #[inline(always)]
    fn all(m: M16) -> bool {
        m.0 == 0xffff
    }
    #[inline(always)]
    fn gather_u(table: &[u32], idx: U32x16) -> U32x16 {
        // SAFETY: the pointer and length come from a slice; AVX-512F as everywhere here.
        U32x16(unsafe { _mm512_castps_si512(lookup(table.as_ptr().cast(), table.len(), idx.0)) })
    }
    #[inline(always)]
    fn gather_f(table: &[f32], idx: U32x16) -> F32x16 {
        F32x16(unsafe { lookup(table.as_ptr(), table.len(), idx.0) })
    }

    const N: usize = 16;
    /// The split of all 16 lanes at once, as the AVX2 override does it for 8: per half of
    /// eight f64 lanes, `vrndscalepd` floor plus +0.0 (so a -0.0 floor is the scalar's
    /// `c as f64`, +0.0), the exact `vsubpd`, one `vcvtpd2ps` rounding to nearest even like
    /// Rust's `as f32`; the cell as an integer by the `1.5 * 2^52` bias of [`FAST_SPLIT_MAX`],
    /// `vpermt2d` sorting the 64-bit lanes of both halves into low and high words; then the
    /// round-up-to-1.0 carry under `k` masks.
    #[inline(always)]
    fn split(v: &[f64; 16]) -> Option<(F32x16, U32x16, U32x16)> {
        unsafe {
            let v0 = _mm512_loadu_pd(v.as_ptr());
            let v1 = _mm512_loadu_pd(v.as_ptr().add(8));
            let lim = _mm512_set1_pd(FAST_SPLIT_MAX);
            // `LT_OQ`: false on NaN, so NaN lanes are refused too.
            let ok0 = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(_mm512_abs_pd(v0), lim);
            let ok1 = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(_mm512_abs_pd(v1), lim);
            if ok0 & ok1 != 0xff {
                return None;
            }
            let zero = _mm512_setzero_pd();
            const FLOOR: i32 = _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC;
            let c0 = _mm512_add_pd(_mm512_roundscale_pd::<FLOOR>(v0), zero);
            let c1 = _mm512_add_pd(_mm512_roundscale_pd::<FLOOR>(v1), zero);
            let f0 = _mm512_cvtpd_ps(_mm512_sub_pd(v0, c0));
            let f1 = _mm512_cvtpd_ps(_mm512_sub_pd(v1, c1));
            let frac = _mm512_castpd_ps(_mm512_insertf64x4::<1>(
                _mm512_castpd256_pd512(_mm256_castps_pd(f0)),
                _mm256_castps_pd(f1),
            ));
            let bias = _mm512_set1_pd(6_755_399_441_055_744.0); // 1.5 * 2^52
            let bias_bits = _mm512_castpd_si512(bias);
            let i0 = _mm512_sub_epi64(_mm512_castpd_si512(_mm512_add_pd(c0, bias)), bias_bits);
            let i1 = _mm512_sub_epi64(_mm512_castpd_si512(_mm512_add_pd(c1, bias)), bias_bits);
            // Even 32-bit lanes of (i0, i1) are the low words, odd ones the high words.
            let even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
            let odd = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
            let lo = _mm512_permutex2var_epi32(i0, even, i1);
            let hi = _mm512_permutex2var_epi32(i0, odd, i1);
            // A fraction that rounded up to 1.0: the next cell, fraction 0 (carry into hi).
            let up = _mm512_cmp_ps_mask::<_CMP_GE_OQ>(frac, _mm512_set1_ps(1.0));
            let frac = _mm512_maskz_mov_ps(!up, frac);
            let one = _mm512_set1_epi32(1);
            let lo = _mm512_mask_add_epi32(lo, up, lo, one);
            let carry = up & _mm512_cmpeq_epi32_mask(lo, _mm512_setzero_si512());
            let hi = _mm512_mask_add_epi32(hi, carry, hi, one);
            Some((F32x16(frac), U32x16(lo), U32x16(hi)))
        }
    }
    type Scratch<T: Copy> = [T; 16];
    #[inline(always)]
    fn scratch<T: Copy>(fill: T) -> [T; 16] {
        [fill; 16]
    }
    #[inline(always)]
    fn load(s: &[f32]) -> F32x16 {
        let s = &s[..16];
        F32x16(unsafe { _mm512_loadu_ps(s.as_ptr()) })
    }
    #[inline(always)]
    fn store(v: F32x16, out: &mut [f32]) {
        let out = &mut out[..16];
        unsafe { _mm512_storeu_ps(out.as_mut_ptr(), v.0) }
    }
    /// `D` 2: one `vpermt2ps` of the two vectors per 16 floats out. `D` 3: per 16 floats out,
    /// one `vpermt2ps` takes its `x` and `y` entries and a second puts in its `z` entries
    /// ([`INTERLEAVE3`]). Others: the default.
    #[inline(always)]
    fn store_interleaved<const D: usize>(v: [F32x16; D], out: &mut [[f32; D]]) {
        let flat = out[..16].as_flattened_mut();
        // SAFETY: every store is within `flat` (16 D floats), and the index vectors are read
        // from arrays of 16 `u32`; AVX-512F as everywhere here.
        // (Index loads written out, no closure: it would be compiled outside the backend's
        // target features.)
        unsafe {
            let p = flat.as_mut_ptr();
            match D {
                2 => {
                    let (x, y) = (v[0].0, v[1].0);
                    for (k, t) in INTERLEAVE2.iter().enumerate() {
                        let t = _mm512_loadu_si512(t.as_ptr().cast());
                        _mm512_storeu_ps(p.add(16 * k), _mm512_permutex2var_ps(x, t, y));
                    }
                }
                3 => {
                    let (x, y, z) = (v[0].0, v[1].0, v[2].0);
                    for (k, [xy, with_z]) in INTERLEAVE3.iter().enumerate() {
                        let xy = _mm512_loadu_si512(xy.as_ptr().cast());
                        let with_z = _mm512_loadu_si512(with_z.as_ptr().cast());
                        let t = _mm512_permutex2var_ps(x, xy, y);
                        _mm512_storeu_ps(p.add(16 * k), _mm512_permutex2var_ps(t, with_z, z));
                    }
                }
                _ => interleave_by_lane::<Self, D>(v, out),
            }
        }
    }
    #[inline(always)]
    fn load_u(s: &[u32]) -> U32x16 {
        let s = &s[..16];
        U32x16(unsafe { _mm512_loadu_si512(s.as_ptr().cast()) })
    }
    #[inline(always)]
    fn store_u(v: U32x16, out: &mut [u32]) {
        let out = &mut out[..16];
        unsafe { _mm512_storeu_si512(out.as_mut_ptr().cast(), v.0) }
    }
}

#[cfg(test)]
mod tests {
    //! Every primitive against [`Scalar`], lane by lane. Each test passes with a notice when the
    //! AVX-512 backend is not available (no AVX-512F, or `NOISEFIELD_AVX512=0`).

    use super::*;
    use crate::hash::SplitMix64;
    use crate::lanes::Scalar;
    use crate::simd::LaneFn;
    use crate::simd::{AVX512_ENV, Backend};

    /// Lanes per batch: the AVX-512 width.
    const W: usize = 16;

    /// True (with a notice) when the backend cannot run here.
    fn skip(test: &str) -> bool {
        if Backend::Avx512.is_available() {
            false
        } else {
            eprintln!(
                "{test}: skipped, the AVX-512 backend is not available (needs AVX-512F, and \
                 {AVX512_ENV} not 0)"
            );
            true
        }
    }

    #[test]
    fn available_with_the_cpu_unless_left_out() {
        let env = std::env::var_os(AVX512_ENV).is_none_or(|v| v != "0");
        let cpu = std::arch::is_x86_feature_detected!("avx512f");
        assert_eq!(Backend::Avx512.is_available(), env && cpu);
        assert_eq!(Backend::available().contains(&Backend::Avx512), env && cpu);
        if env && cpu {
            assert_eq!(Backend::best_available(), Backend::Avx512);
        }
    }

    #[test]
    #[should_panic(expected = "AVX-512 backend was asked for")]
    fn run_refuses_unless_available() {
        if Backend::Avx512.is_available() {
            panic!("AVX-512 backend was asked for (skipped: it is available here)");
        }
        Backend::Avx512.run(Rem { a: &[7; W], d: 3 });
    }

    /// Floats where the semantics differ between plausible implementations: zeros of both signs,
    /// infinities, NaNs (quiet, signalling, negative, with payloads), subnormals, the extremes,
    /// halves (floor), and values at the edge of the integer range of `f32`.
    const SPECIAL: [u32; 34] = [
        0x0000_0000, // 0
        0x8000_0000, // -0
        0x3f80_0000, // 1
        0xbf80_0000, // -1
        0x3f00_0000, // 0.5
        0xbf00_0000, // -0.5
        0x3fc0_0000, // 1.5
        0xc020_0000, // -2.5
        0x3f7f_ffff, // largest below 1
        0xbf7f_ffff,
        0x7f80_0000, // inf
        0xff80_0000, // -inf
        0x7fc0_0000, // NaN
        0xffc0_0000, // -NaN (the x86 default NaN)
        0x7fc1_2345, // quiet NaN with a payload
        0x7f80_0001, // signalling NaN
        0xff80_0123, // negative signalling NaN
        0x0080_0000, // MIN_POSITIVE
        0x8080_0000,
        0x0000_0001, // smallest subnormal
        0x8000_0001,
        0x007f_ffff, // largest subnormal
        0x807f_ffff,
        0x7f7f_ffff, // MAX
        0xff7f_ffff, // MIN
        0x4b80_0000, // 2^24
        0x4b80_0001, // 2^24 + 2
        0x4aff_ffff, // 2^23 - 0.5
        0xcaff_ffff,
        0x4b00_0000, // 2^23
        0x3400_0000, // EPSILON
        0x7149_f2ca, // 1e30
        0x0da2_4260, // 1e-30
        0xbf40_0000, // -0.75
    ];

    /// Unsigned edge values: the extremes, the sign boundary, and the rounding boundaries of the
    /// unsigned-to-float conversion.
    const EDGE_U: [u32; 16] = [
        0,
        1,
        2,
        3,
        0x7fff_ffff,
        0x8000_0000,
        0x8000_0001,
        u32::MAX,
        u32::MAX - 1,
        0x00ff_ffff,
        0x0100_0000,
        0x0100_0001,
        0x0100_0003,
        0xffff_ff7f,
        0xffff_ff80,
        0x8000_0080,
    ];

    fn float(rng: &mut SplitMix64) -> f32 {
        match rng.below(4) {
            0 => f32::from_bits(SPECIAL[rng.below(SPECIAL.len() as u64) as usize]),
            1 => f32::from_bits(rng.next_u64() as u32),
            _ => (rng.unit_f64() * 200.0 - 100.0) as f32,
        }
    }

    /// Every primitive on `W` lanes, as bits: `[result][lane]`.
    struct Prims<'a> {
        a: &'a [f32; W],
        b: &'a [f32; W],
        ua: &'a [u32; W],
        ub: &'a [u32; W],
        d: u32,
        shift: u32,
        table: &'a [u32],
        ftable: &'a [f32],
    }

    /// Float results whose NaNs may differ in payload (arithmetic that makes a NaN: the result
    /// must be a NaN where the reference is, any NaN).
    const ARITH: usize = 7;
    /// Float results that move or select bits: exact, NaN payloads included.
    const MOVES: usize = 9;
    /// Integer results: exact.
    const INTS: usize = 18;
    const PRIMS: usize = ARITH + MOVES + INTS;

    impl LaneFn for Prims<'_> {
        type Output = [[u32; W]; PRIMS];
        #[inline(always)]
        fn call<L: Lane>(self) -> [[u32; W]; PRIMS] {
            let mut out = [[0u32; W]; PRIMS];
            let mut i = 0;
            while i < W {
                let (a, b) = (L::load(&self.a[i..]), L::load(&self.b[i..]));
                let (ua, ub) = (L::load_u(&self.ua[i..]), L::load_u(&self.ub[i..]));
                let idx = L::rem_u(ua, self.table.len() as u32);
                let m = L::lt(a, b);
                let n = self.shift;
                let f = [
                    // ARITH
                    a + b,
                    a - b,
                    a * b,
                    L::div(a, b),
                    L::sqrt(a),
                    L::floor(a),
                    L::floor(b),
                    // MOVES
                    -a,
                    L::abs(a),
                    L::min(a, b),
                    L::max(a, b),
                    L::select(m, a, b),
                    L::u_to_f(L::shr_u(ua, 8)),
                    L::u_to_f(ua),
                    L::gather_f(self.ftable, idx),
                    L::splat(self.a[0]),
                ];
                let one = L::splat_u(1);
                let zero = L::splat_u(0);
                let u = [
                    L::add_u(ua, ub),
                    L::sub_u(ua, ub),
                    L::mul_u(ua, ub),
                    L::shl_u(ua, n),
                    L::shr_u(ua, n),
                    L::rotl_u(ua, n.max(1)),
                    L::rotl_u(ua, 13),
                    L::select_u(L::ge_u(ua, ub), one, zero),
                    L::select_u(L::ge_u(ub, ua), ua, ub),
                    L::select_u(m, one, zero),
                    L::select_u(L::lt(b, a), ua, ub),
                    L::rem_u(ua, self.d),
                    idx,
                    L::gather_u(self.table, idx),
                    ua ^ ub,
                    ua & ub,
                    ua | ub,
                    L::splat_u(self.ua[0]),
                ];
                let mut tmp = [0.0f32; W];
                for (k, v) in f.iter().enumerate() {
                    L::store(*v, &mut tmp[i..]);
                    for l in 0..L::N {
                        out[k][i + l] = tmp[i + l].to_bits();
                    }
                }
                let mut t = [0u32; W];
                for (k, v) in u.iter().enumerate() {
                    L::store_u(*v, &mut t[i..]);
                    out[f.len() + k][i..i + L::N].copy_from_slice(&t[i..i + L::N]);
                }
                i += L::N;
            }
            out
        }
    }

    #[test]
    fn primitives_match_scalar() {
        if skip("primitives_match_scalar") {
            return;
        }
        let mut rng = SplitMix64::new(512);
        for round in 0..6000usize {
            let mut a: [f32; W] = [0.0; W];
            let mut b: [f32; W] = [0.0; W];
            for l in 0..W {
                a[l] = float(&mut rng);
                b[l] = match (round + l) % 5 {
                    0 => a[l],  // equal (min/max and compare on equal values)
                    1 => -a[l], // opposite: ±0 pairs, ±inf pairs
                    _ => float(&mut rng),
                };
            }
            if round < SPECIAL.len() {
                // Every special value against every other, on some lane.
                for l in 0..W {
                    a[l] = f32::from_bits(SPECIAL[round]);
                    b[l] = f32::from_bits(SPECIAL[(round + l * 3) % SPECIAL.len()]);
                }
            }
            let ua: [u32; W] = core::array::from_fn(|l| match rng.below(3) {
                0 => EDGE_U[(l + round) % EDGE_U.len()],
                _ => rng.next_u64() as u32,
            });
            let ub: [u32; W] = core::array::from_fn(|l| match l % 4 {
                0 => ua[l],
                1 => EDGE_U[rng.below(EDGE_U.len() as u64) as usize],
                _ => rng.next_u64() as u32,
            });
            let d = match round % 5 {
                0 => 1 + rng.below(40) as u32,
                1 => 1 + rng.below(70_000) as u32,
                2 => 1 << rng.below(32),
                3 => u32::MAX - rng.below(3) as u32,
                _ => rng.next_u64() as u32 | 1,
            };
            let len = 1 + round % 40;
            let len = match round % 47 {
                40 => 64,
                41 => 100,
                42 => 257,
                43 => 4096,
                _ => len,
            };
            let table: Vec<u32> = (0..len)
                .map(|k| match k % 5 {
                    0 => SPECIAL[k % SPECIAL.len()],
                    _ => rng.next_u64() as u32,
                })
                .collect();
            let ftable: Vec<f32> = table.iter().map(|&x| f32::from_bits(x)).collect();
            let shift = (round % 32) as u32;
            let prims = || Prims {
                a: &a,
                b: &b,
                ua: &ua,
                ub: &ub,
                d,
                shift,
                table: &table,
                ftable: &ftable,
            };
            let want = prims().call::<Scalar>();
            let got = Backend::Avx512.run(prims());
            for k in 0..PRIMS {
                for l in 0..W {
                    let (g, w) = (got[k][l], want[k][l]);
                    let both_nan =
                        k < ARITH && f32::from_bits(g).is_nan() && f32::from_bits(w).is_nan();
                    assert!(
                        g == w || both_nan,
                        "primitive {k}, lane {l}: {g:#010x} vs scalar {w:#010x}; a={a:?} b={b:?} \
                         ua={ua:?} ub={ub:?} d={d} shift={shift} table len {len}"
                    );
                }
            }
        }
    }

    /// `rem_u` on all 16 lanes.
    struct Rem<'a> {
        a: &'a [u32; W],
        d: u32,
    }
    impl LaneFn for Rem<'_> {
        type Output = [u32; W];
        #[inline(always)]
        fn call<L: Lane>(self) -> [u32; W] {
            let mut out = [0u32; W];
            let mut i = 0;
            while i < W {
                let a = L::load_u(&self.a[i..]);
                L::store_u(L::rem_u(a, self.d), &mut out[i..]);
                i += L::N;
            }
            out
        }
    }

    #[test]
    fn remainder_is_exact() {
        if skip("remainder_is_exact") {
            return;
        }
        let mut x = 0x1234_5678u32;
        let mut divisors: Vec<u32> = (1..=1100).collect();
        divisors.extend([
            65535,
            65536,
            65537,
            1 << 20,
            (1 << 24) - 1,
            (1 << 24) + 1,
            (1 << 31) - 1,
            1 << 31,
            (1 << 31) + 1,
            3 << 30,
            u32::MAX - 2,
            u32::MAX - 1,
            u32::MAX,
        ]);
        for &d in &divisors {
            for round in 0..40 {
                let mut a = [0u32; W];
                for (i, ai) in a.iter_mut().enumerate() {
                    x ^= x << 13;
                    x ^= x >> 17;
                    x ^= x << 5;
                    *ai = match round {
                        0 => EDGE_U[i],
                        // Just below and at multiples of d, where a quotient error shows.
                        1 => (d.wrapping_mul(x % 1000)).wrapping_sub(i as u32 & 1),
                        2 => u32::MAX - (i as u32) * d.min(1 << 27),
                        3 => d.wrapping_mul(i as u32 + 1).wrapping_sub(1),
                        _ => x,
                    };
                }
                let got = Backend::Avx512.run(Rem { a: &a, d });
                let want = Rem { a: &a, d }.call::<Scalar>();
                assert_eq!(got, want, "{a:?} % {d}");
            }
        }
    }

    /// `gather_u` and `gather_f` on a table at indices `idx`.
    struct Gather<'a> {
        table: &'a [u32],
        ftable: &'a [f32],
        idx: [u32; W],
    }
    impl LaneFn for Gather<'_> {
        type Output = ([u32; W], [u32; W]);
        #[inline(always)]
        fn call<L: Lane>(self) -> ([u32; W], [u32; W]) {
            let (mut u, mut f) = ([0u32; W], [0.0f32; W]);
            let mut i = 0;
            while i < W {
                let idx = L::load_u(&self.idx[i..]);
                L::store_u(L::gather_u(self.table, idx), &mut u[i..]);
                L::store(L::gather_f(self.ftable, idx), &mut f[i..]);
                i += L::N;
            }
            (u, f.map(f32::to_bits))
        }
    }

    #[test]
    fn every_table_entry_of_every_size() {
        if skip("every_table_entry_of_every_size") {
            return;
        }
        let mut rng = SplitMix64::new(40);
        let lens = (1..=40).chain([47, 48, 63, 64, 100, 257, 4096]);
        for len in lens {
            let table: Vec<u32> = (0..len)
                .map(|k| match k % 3 {
                    0 => SPECIAL[(k / 3) % SPECIAL.len()],
                    _ => rng.next_u64() as u32,
                })
                .collect();
            let ftable: Vec<f32> = table.iter().map(|&x| f32::from_bits(x)).collect();
            // Every index in every lane position, then random ones, then the last.
            for start in (0..len.max(W) + W).step_by(3) {
                let idx: [u32; W] = core::array::from_fn(|l| match start % 4 {
                    3 => rng.below(len as u64) as u32,
                    _ => ((start + l * 7) % len) as u32,
                });
                let g = || Gather {
                    table: &table,
                    ftable: &ftable,
                    idx,
                };
                let got = Backend::Avx512.run(g());
                let want = g().call::<Scalar>();
                assert_eq!(got, want, "table of {len} at {idx:?}");
            }
            let idx = [(len - 1) as u32; W];
            let g = || Gather {
                table: &table,
                ftable: &ftable,
                idx,
            };
            assert_eq!(
                Backend::Avx512.run(g()),
                g().call::<Scalar>(),
                "table of {len}"
            );
        }
    }

    #[test]
    #[should_panic(expected = "index out of range")]
    fn large_table_index_out_of_range_panics_like_scalar() {
        if skip("large_table_index_out_of_range_panics_like_scalar") {
            panic!("index out of range (skipped: the AVX-512 backend is not available)");
        }
        let table: Vec<u32> = (0..100).collect();
        let ftable: Vec<f32> = (0..100).map(|i| i as f32).collect();
        let mut idx = [99u32; W];
        idx[13] = 100;
        Backend::Avx512.run(Gather {
            table: &table,
            ftable: &ftable,
            idx,
        });
    }

    /// Scratch, load and store round-trip every bit pattern.
    struct RoundTrip<'a> {
        f: &'a [f32; W],
        u: &'a [u32; W],
    }
    impl LaneFn for RoundTrip<'_> {
        type Output = ([u32; W], [u32; W]);
        #[inline(always)]
        fn call<L: Lane>(self) -> ([u32; W], [u32; W]) {
            let (mut f, mut u) = ([0u32; W], [0u32; W]);
            let mut i = 0;
            while i < W {
                let mut s = L::scratch(0.0f32);
                let mut su = L::scratch(0u32);
                assert_eq!(s.as_ref().len(), L::N);
                s.as_mut().copy_from_slice(&self.f[i..i + L::N]);
                su.as_mut().copy_from_slice(&self.u[i..i + L::N]);
                let mut t = L::scratch(0.0f32);
                L::store(L::load(s.as_ref()), t.as_mut());
                for l in 0..L::N {
                    f[i + l] = t.as_ref()[l].to_bits();
                }
                L::store_u(L::load_u(su.as_ref()), &mut u[i..]);
                i += L::N;
            }
            (f, u)
        }
    }

    #[test]
    fn load_store_and_scratch_move_bits() {
        if skip("load_store_and_scratch_move_bits") {
            return;
        }
        for start in 0..SPECIAL.len() {
            let f: [f32; W] =
                core::array::from_fn(|l| f32::from_bits(SPECIAL[(start + l) % SPECIAL.len()]));
            let u: [u32; W] = core::array::from_fn(|l| EDGE_U[(start + l) % W]);
            let got = Backend::Avx512.run(RoundTrip { f: &f, u: &u });
            assert_eq!(got, RoundTrip { f: &f, u: &u }.call::<Scalar>());
            assert_eq!(got.1, u);
        }
    }
}
