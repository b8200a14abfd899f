//! The NEON backend of [`Lane`]: four `f32` / `u32` samples per lane value (`float32x4_t` /
//! `uint32x4_t`), on `aarch64`.
//!
//! Advanced SIMD (NEON) is part of the AArch64 base architecture and enabled by every aarch64
//! target Rust ships for an OS (`target_feature = "neon"`), so every function may use the
//! instructions: [`run`] needs no check and no target-feature context, and
//! [`Backend::detect`](crate::simd::Backend::detect) picks this backend on aarch64 unless
//! `NOISEFIELD_FORCE_SCALAR` is set.
//!
//! Each method is an instruction that the Arm architecture defines exactly (IEEE 754 with
//! round-to-nearest-even, the FPCR default that Linux, macOS and Windows start threads with and
//! Rust assumes; flush-to-zero off), or an exact integer sequence, so lane `i` computes what
//! [`crate::lanes::Scalar`] computes for sample `i`, to the bit (the scalar reference on
//! aarch64 is the same instructions one lane wide, `fadd s0, s1, s2` and so on):
//!
//! | method | instructions | why it equals the scalar reference |
//! | --- | --- | --- |
//! | `+ - *`, `div`, `sqrt` | `fadd fsub fmul fdiv fsqrt` (`.4s`) | correctly rounded, round-to-nearest-even |
//! | `-x`, `abs` | `fneg`, `fabs` | sign-bit operations, as Rust's `-x` and `f32::abs` (NaN included) |
//! | `min(a, b)` | `fcmgt` (`b > a`, i.e. `a < b`) and `bsl` | exactly `a < b ? a : b`: equal zeros and NaN give `b`. `fmin` would not be (it propagates NaN and orders -0 below +0), nor `fminnm` |
//! | `max(a, b)` | `fcmgt` (`a > b`) and `bsl` | exactly `a > b ? a : b` |
//! | `lt` | `fcmgt` with the operands swapped | ordered: false on NaN like Rust's `<` |
//! | `select`, `select_u` | `bsl` | masks are all ones or all zeros per lane |
//! | `floor` | `frintm` | round toward -inf, exact (an integral float is representable); `-0.5` gives `-0.0` like `f32::floor` |
//! | `add_u sub_u mul_u` | `add sub mul` (`.4s`) | wrapping 32-bit, low half of the product |
//! | `shl_u shr_u` | `shl`, `ushr` by an immediate (`ushl` by a register where the count is not a constant) | logical shifts, counts below 32 |
//! | `ge_u`, `eq_u` | `cmhs`, `cmeq` | exact unsigned / integer compares |
//! | `and_m`, `all` | `and`, `uminv` | mask logic: every lane is all ones exactly when the unsigned minimum is |
//! | `u_to_f` | `ucvtf` | unsigned convert, rounded to nearest-even like `as f32` (for every u32, not only below 2^24) |
//! | `f_to_u` | `fcvtzu` | truncating, saturating, NaN to 0: exactly Rust's `as u32` for every f32 |
//! | `mulhi_u` | `umull`, `umull2`, `uzp2` | the exact 64-bit products, their high words in lane order |
//! | `gather_*` | `tbl` / `tbx` for tables of 4 to 32 entries (a multiple of 4), else four bounds-checked scalar loads | a lookup moves bits, it never rounds |
//! | `split` | `frintm` (`.2d`), `fsub`, `fcvtn`/`fcvtn2`, `fcvtzs` (`.2d`), `uzp1`/`uzp2` | floor and the subtraction are exact in f64, the one rounding to f32 is nearest-even like `as f32`, the integral cell converts exactly; lanes at or beyond 2^51 fall back to the scalar split |
//!
//! Nothing here is a fused multiply-add (`fmla`/`fmls`, `vfmaq_f32`, `vmlaq_f32`), an estimate
//! (`frecpe`, `frsqrte` and their Newton steps) or `fminnm`/`fmaxnm`; Rust never contracts
//! `a * b + c` on its own. NaN *payloads* follow the Arm rules (the first NaN operand,
//! quieted), which the scalar reference on aarch64 shares; no output of the kernels is NaN
//! inside the domain, and NaN outside it is the same "NaN" on every backend.
//!
//! `tests/simd.rs` (every primitive and kernel) and `tests/backends.rs` (whole fields) compare
//! this backend with the scalar reference; `scripts/test-aarch64.sh` runs them for
//! `aarch64-unknown-linux-gnu` under QEMU user mode as part of the test command.

use crate::lanes::{FAST_SPLIT_MAX, Lane, LaneJob, interleave_by_lane};
use core::arch::aarch64::*;
use core::ops::Neg;

/// The NEON lane type (4 lanes). Only instantiated by [`run`]; NEON is mandatory on the
/// aarch64 targets this module is built for.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Neon;

/// Four `f32` lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F32x4(float32x4_t);

/// Four `u32` lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct U32x4(uint32x4_t);

/// Four comparison results: each lane all ones (true) or all zeros (false).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct M32x4(uint32x4_t);

/// Run `f` with the [`Neon`] lanes. NEON is enabled for the whole aarch64 build, so there is
/// no target-feature context to enter and nothing to check.
#[inline(always)]
pub(crate) fn run<F: crate::simd::LaneFn>(f: F) -> F::Output {
    f.call::<Neon>()
}

/// [`Lane::outline`] for these lanes: `job` as a function of its own.
#[inline(never)]
fn outline<J: LaneJob<Neon>>(job: J) -> J::Output {
    job.call()
}

macro_rules! binary {
    ($t:ident, $trait:ident, $method:ident, $op:ident) => {
        impl core::ops::$trait for $t {
            type Output = $t;
            #[inline(always)]
            fn $method(self, b: $t) -> $t {
                // SAFETY: NEON is enabled for the whole build (see `run`).
                $t(unsafe { $op(self.0, b.0) })
            }
        }
    };
}
binary!(F32x4, Add, add, vaddq_f32);
binary!(F32x4, Sub, sub, vsubq_f32);
binary!(F32x4, Mul, mul, vmulq_f32);
binary!(U32x4, BitXor, bitxor, veorq_u32);
binary!(U32x4, BitAnd, bitand, vandq_u32);
binary!(U32x4, BitOr, bitor, vorrq_u32);

impl Neg for F32x4 {
    type Output = F32x4;
    #[inline(always)]
    fn neg(self) -> F32x4 {
        F32x4(unsafe { vnegq_f32(self.0) })
    }
}

/// `table[idx[i]]` per lane as 32-bit patterns (`bits` turns an entry into its pattern).
///
/// Tables of 4, 8, ..., 32 entries (the gradient tables: 8, 16 or 32 per component) are held
/// in one to eight registers and read with the byte-table instructions: lane `i`'s four byte
/// indices are `4 idx + 0, 1, 2, 3` (one multiply by `0x04040404` and one add, exact for
/// `idx < 64`), `tbl` reads the first 64 bytes, `tbx` the next 64 (its indices shifted down by
/// 64; `tbx` leaves a lane whose index is out of its range as it was). No memory access
/// depends on an index, so an index out of range cannot read outside the table (it returns
/// some entry or 0, where the scalar reference would panic; kernels never produce one), as in
/// the AVX2 backend. Other tables are read with four scalar loads, each bounds-checked like the
/// scalar reference's `table[idx]` (a panic instead of a read outside the table).
#[inline(always)]
fn lookup<T: Copy>(table: &[T], idx: uint32x4_t, bits: impl Fn(T) -> u32) -> uint32x4_t {
    // SAFETY: NEON is enabled for the whole build; the loads are explained below.
    unsafe {
        let len = table.len();
        if len.is_multiple_of(4) && (4..=32).contains(&len) && size_of::<T>() == 4 {
            // `T` is 4 bytes (checked), so the table is `len` readable 32-bit words, and every
            // register below is loaded from 4 of them inside it.
            let word = |k: usize| vld1q_u8(table.as_ptr().add(4 * k).cast::<u8>());
            let b = vaddq_u8(
                vreinterpretq_u8_u32(vmulq_u32(idx, vdupq_n_u32(0x0404_0404))),
                vreinterpretq_u8_u32(vdupq_n_u32(0x0302_0100)),
            );
            let z = vdupq_n_u8(0);
            let lo = match len {
                4 => vqtbl1q_u8(word(0), b),
                8 => vqtbl2q_u8(uint8x16x2_t(word(0), word(1)), b),
                12 => vqtbl3q_u8(uint8x16x3_t(word(0), word(1), word(2)), b),
                _ => vqtbl4q_u8(uint8x16x4_t(word(0), word(1), word(2), word(3)), b),
            };
            let out = if len <= 16 {
                lo
            } else {
                let b = vsubq_u8(b, vdupq_n_u8(64));
                let w = |k: usize| if 4 * k < len { word(k) } else { z };
                vqtbx4q_u8(lo, uint8x16x4_t(w(4), w(5), w(6), w(7)), b)
            };
            return vreinterpretq_u32_u8(out);
        }
        let at = |i: u32| bits(table[i as usize]);
        let w = [
            at(vgetq_lane_u32::<0>(idx)),
            at(vgetq_lane_u32::<1>(idx)),
            at(vgetq_lane_u32::<2>(idx)),
            at(vgetq_lane_u32::<3>(idx)),
        ];
        vld1q_u32(w.as_ptr())
    }
}

impl Lane for Neon {
    #[inline(always)]
    fn outline<J: LaneJob<Neon>>(job: J) -> J::Output {
        outline(job)
    }

    type F = F32x4;
    type U = U32x4;
    type M = M32x4;

    const N: usize = 4;
    type Scratch<T: Copy> = [T; 4];
    #[inline(always)]
    fn scratch<T: Copy>(fill: T) -> [T; 4] {
        [fill; 4]
    }
    #[inline(always)]
    fn load(s: &[f32]) -> F32x4 {
        let s = &s[..4];
        // SAFETY: four readable floats (the slice above).
        F32x4(unsafe { vld1q_f32(s.as_ptr()) })
    }
    #[inline(always)]
    fn store(v: F32x4, out: &mut [f32]) {
        let out = &mut out[..4];
        // SAFETY: four writable floats.
        unsafe { vst1q_f32(out.as_mut_ptr(), v.0) }
    }
    /// `D` 2 and 3: `st2` and `st3`, the interleaving stores. Others: the default.
    #[inline(always)]
    fn store_interleaved<const D: usize>(v: [F32x4; D], out: &mut [[f32; D]]) {
        let flat = out[..4].as_flattened_mut();
        // SAFETY: each store writes 4 D floats, all of `flat`.
        unsafe {
            match D {
                2 => vst2q_f32(flat.as_mut_ptr(), float32x4x2_t(v[0].0, v[1].0)),
                3 => vst3q_f32(flat.as_mut_ptr(), float32x4x3_t(v[0].0, v[1].0, v[2].0)),
                _ => interleave_by_lane::<Self, D>(v, out),
            }
        }
    }
    #[inline(always)]
    fn load_u(s: &[u32]) -> U32x4 {
        let s = &s[..4];
        // SAFETY: four readable words.
        U32x4(unsafe { vld1q_u32(s.as_ptr()) })
    }
    #[inline(always)]
    fn store_u(v: U32x4, out: &mut [u32]) {
        let out = &mut out[..4];
        // SAFETY: four writable words.
        unsafe { vst1q_u32(out.as_mut_ptr(), v.0) }
    }

    #[inline(always)]
    fn splat(x: f32) -> F32x4 {
        F32x4(unsafe { vdupq_n_f32(x) })
    }
    #[inline(always)]
    fn splat_u(x: u32) -> U32x4 {
        U32x4(unsafe { vdupq_n_u32(x) })
    }
    #[inline(always)]
    fn div(a: F32x4, b: F32x4) -> F32x4 {
        F32x4(unsafe { vdivq_f32(a.0, b.0) })
    }
    #[inline(always)]
    fn sqrt(a: F32x4) -> F32x4 {
        F32x4(unsafe { vsqrtq_f32(a.0) })
    }
    /// `a < b ? a : b` by a compare and a bit select (see the module's table: not `fmin`).
    #[inline(always)]
    fn min(a: F32x4, b: F32x4) -> F32x4 {
        F32x4(unsafe { vbslq_f32(vcltq_f32(a.0, b.0), a.0, b.0) })
    }
    /// `a > b ? a : b` by a compare and a bit select (not `fmax`).
    #[inline(always)]
    fn max(a: F32x4, b: F32x4) -> F32x4 {
        F32x4(unsafe { vbslq_f32(vcgtq_f32(a.0, b.0), a.0, b.0) })
    }
    #[inline(always)]
    fn abs(a: F32x4) -> F32x4 {
        F32x4(unsafe { vabsq_f32(a.0) })
    }
    #[inline(always)]
    fn lt(a: F32x4, b: F32x4) -> M32x4 {
        M32x4(unsafe { vcltq_f32(a.0, b.0) })
    }
    #[inline(always)]
    fn select(m: M32x4, a: F32x4, b: F32x4) -> F32x4 {
        F32x4(unsafe { vbslq_f32(m.0, a.0, b.0) })
    }
    #[inline(always)]
    fn select_u(m: M32x4, a: U32x4, b: U32x4) -> U32x4 {
        U32x4(unsafe { vbslq_u32(m.0, a.0, b.0) })
    }
    #[inline(always)]
    fn floor(a: F32x4) -> F32x4 {
        F32x4(unsafe { vrndmq_f32(a.0) })
    }

    #[inline(always)]
    fn add_u(a: U32x4, b: U32x4) -> U32x4 {
        U32x4(unsafe { vaddq_u32(a.0, b.0) })
    }
    #[inline(always)]
    fn sub_u(a: U32x4, b: U32x4) -> U32x4 {
        U32x4(unsafe { vsubq_u32(a.0, b.0) })
    }
    #[inline(always)]
    fn mul_u(a: U32x4, b: U32x4) -> U32x4 {
        U32x4(unsafe { vmulq_u32(a.0, b.0) })
    }
    /// `a << n`; `n` below 32 (`ushl` by a register shifts left for a positive count; LLVM
    /// turns a constant count into `shl #n`).
    #[inline(always)]
    fn shl_u(a: U32x4, n: u32) -> U32x4 {
        debug_assert!(n < 32);
        U32x4(unsafe { vshlq_u32(a.0, vdupq_n_s32(n as i32)) })
    }
    /// `a >> n` (logical); `n` below 32 (`ushl` by a negative count shifts right; a constant
    /// count becomes `ushr #n`).
    #[inline(always)]
    fn shr_u(a: U32x4, n: u32) -> U32x4 {
        debug_assert!(n < 32);
        U32x4(unsafe { vshlq_u32(a.0, vdupq_n_s32(-(n as i32))) })
    }
    #[inline(always)]
    fn ge_u(a: U32x4, b: U32x4) -> M32x4 {
        M32x4(unsafe { vcgeq_u32(a.0, b.0) })
    }
    #[inline(always)]
    fn eq_u(a: U32x4, b: U32x4) -> M32x4 {
        M32x4(unsafe { vceqq_u32(a.0, b.0) })
    }
    #[inline(always)]
    fn and_m(a: M32x4, b: M32x4) -> M32x4 {
        M32x4(unsafe { vandq_u32(a.0, b.0) })
    }
    #[inline(always)]
    fn all(m: M32x4) -> bool {
        unsafe { vminvq_u32(m.0) == u32::MAX }
    }
    #[inline(always)]
    fn u_to_f(a: U32x4) -> F32x4 {
        F32x4(unsafe { vcvtq_f32_u32(a.0) })
    }
    #[inline(always)]
    fn f_to_u(a: F32x4) -> U32x4 {
        U32x4(unsafe { vcvtq_u32_f32(a.0) })
    }
    /// The exact 64-bit products of the low and the high lane pairs, then their odd (high)
    /// 32-bit words in lane order.
    #[inline(always)]
    fn mulhi_u(a: U32x4, b: U32x4) -> U32x4 {
        unsafe {
            let lo = vmull_u32(vget_low_u32(a.0), vget_low_u32(b.0));
            let hi = vmull_high_u32(a.0, b.0);
            U32x4(vuzp2q_u32(
                vreinterpretq_u32_u64(lo),
                vreinterpretq_u32_u64(hi),
            ))
        }
    }
    #[inline(always)]
    fn gather_u(table: &[u32], idx: U32x4) -> U32x4 {
        U32x4(lookup(table, idx.0, |w| w))
    }
    #[inline(always)]
    fn gather_f(table: &[f32], idx: U32x4) -> F32x4 {
        F32x4(unsafe { vreinterpretq_f32_u32(lookup(table, idx.0, f32::to_bits)) })
    }

    /// Two f64 lanes per register, twice. `frintm` is the exact floor (`+ 0.0` turns a `-0.0`
    /// floor into the `+0.0` that the scalar `c as f64` gives, so `v - floor` keeps the scalar
    /// sign of zero); the subtraction is exact; `fcvtn` rounds once to nearest-even like Rust's
    /// `as f32`; `fcvtzs` converts the integral cell exactly (`|c| < 2^51`), and `uzp1`/`uzp2`
    /// sort the 64-bit lanes into low and high words.
    #[inline(always)]
    fn split(v: &[f64; 4]) -> Option<(F32x4, U32x4, U32x4)> {
        // SAFETY: NEON is enabled for the whole build; the loads read the four f64 of `v`.
        unsafe {
            let (v0, v1) = (vld1q_f64(v.as_ptr()), vld1q_f64(v.as_ptr().add(2)));
            let lim = vdupq_n_f64(FAST_SPLIT_MAX);
            // |v| < lim, false on NaN.
            let ok = vandq_u64(vcaltq_f64(v0, lim), vcaltq_f64(v1, lim));
            if vminvq_u32(vreinterpretq_u32_u64(ok)) != u32::MAX {
                return None;
            }
            let zero = vdupq_n_f64(0.0);
            let c0 = vaddq_f64(vrndmq_f64(v0), zero);
            let c1 = vaddq_f64(vrndmq_f64(v1), zero);
            let frac = vcvt_high_f32_f64(vcvt_f32_f64(vsubq_f64(v0, c0)), vsubq_f64(v1, c1));
            let i0 = vreinterpretq_u32_s64(vcvtq_s64_f64(c0));
            let i1 = vreinterpretq_u32_s64(vcvtq_s64_f64(c1));
            let lo = vuzp1q_u32(i0, i1);
            let hi = vuzp2q_u32(i0, i1);
            // A fraction that rounded up to 1.0: the next cell, fraction 0 (carry into hi).
            let up = vcgeq_f32(frac, vdupq_n_f32(1.0)); // all ones = -1
            let frac = vreinterpretq_f32_u32(vbicq_u32(vreinterpretq_u32_f32(frac), up));
            let lo = vsubq_u32(lo, up);
            let carry = vandq_u32(up, vceqzq_u32(lo));
            let hi = vsubq_u32(hi, carry);
            Some((F32x4(frac), U32x4(lo), U32x4(hi)))
        }
    }
}
