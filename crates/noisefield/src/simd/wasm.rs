//! The WebAssembly SIMD backend of [`Lane`]: four `f32` / `u32` samples per lane value
//! (`v128`), for `wasm32`.
//!
//! WebAssembly has no run-time feature detection inside a module, and an engine without SIMD
//! refuses to compile a module that holds one SIMD instruction anywhere. So [`run`] and
//! [`outline`] are compiled with `#[target_feature(enable = "simd128")]`, as the x86 backends
//! enter theirs, and everything else without: the SIMD instructions are all in functions
//! monomorphised for [`Simd128`] (the fills' row paths and the outlined kernels). The module's
//! embedder says whether to run them ([`set_simd128`](crate::simd::set_simd128)). The npm
//! package enables them in the module as shipped, which only an engine with SIMD compiles
//! (`js/src/core.js`); elsewhere its loader first replaces the body of every function that
//! holds a SIMD instruction by `unreachable` (`js/wasm-order.mjs` lists them in the module,
//! `js/src/strip.js` strips them), and fills run on [`crate::lanes::Scalar`] only. A build with
//! `-C target-feature=+simd128` everywhere (the core's tests under WASI,
//! `js/rust-tests-on-wasm.sh`) starts with them enabled.
//!
//! Each method is an instruction that the WebAssembly specification defines exactly (IEEE 754
//! round-to-nearest-even for the arithmetic; NaN *payloads* are not specified, but no output
//! of the kernels is NaN inside the domain and NaN outside it, whatever its payload, is the
//! same "NaN" on every backend), or an exact integer sequence, so lane `i` computes what
//! [`crate::lanes::Scalar`] computes for sample `i`, to the bit:
//!
//! | method | instructions | why it equals the scalar reference |
//! | --- | --- | --- |
//! | `+ - *`, `div`, `sqrt` | `f32x4.add sub mul div sqrt` | correctly rounded, like the scalar `f32` operations (which are the same instructions one lane wide) |
//! | `-x`, `abs` | `f32x4.neg`, `f32x4.abs` | sign-bit operations, as Rust's `-x` and `f32::abs` (NaN included) |
//! | `min(a, b)` | `f32x4.pmin(b, a)` | `pmin(x, y)` is defined as `y < x ? y : x`, so `pmin(b, a)` is `a < b ? a : b`, the documented semantics (equal zeros and NaN give `b`); `f32x4.min` would not be (it propagates NaN and orders -0 below +0) |
//! | `max(a, b)` | `f32x4.pmax(b, a)` | `pmax(x, y)` is `x < y ? y : x`, so `pmax(b, a)` is `b < a ? a : b` = `a > b ? a : b` |
//! | `lt` | `f32x4.lt` | ordered: false on NaN like Rust's `<` |
//! | `select` | `v128.bitselect` | masks are all ones or all zeros per lane |
//! | `floor` | `f32x4.floor` | exact (an integral float is representable) |
//! | `add_u sub_u mul_u` | `i32x4.add sub mul` | wrapping 32-bit, low half of the product |
//! | `shl_u shr_u` | `i32x4.shl`, `i32x4.shr_u` | logical shifts (counts below 32) |
//! | `ge_u`, `eq_u` | `i32x4.ge_u`, `i32x4.eq` | exact integer compares |
//! | `and_m`, `all` | `v128.and`, `i32x4.bitmask` | mask logic (a mask lane is all ones or all zeros, so its sign bit is the lane) |
//! | `u_to_f` | `f32x4.convert_i32x4_s` | exact below 2^24 (the trait's contract), where the signed convert is the unsigned one |
//! | `f_to_u` | `i32x4.trunc_sat_f32x4_s` | truncating, exact on whole floats in [0, 2^24) (the trait's contract), where the signed form is the unsigned one |
//! | `mulhi_u` | `i64x2.extmul_low/high_i32x4_u`, `i8x16.shuffle` | the exact 64-bit products, their high words |
//! | `gather_*` | four bounds-checked scalar loads into `i32x4.replace_lane` | a lookup moves bits, it never rounds; an index out of range panics like the scalar reference |
//! | `window_f` | `i8x16.swizzle` of the window's one to four registers | moves bits; an index out of range returns some entry or 0 (as the AVX2 permutes; the row windows' indices never are) |
//! | `split` | `f64x2.floor`, `f64x2.sub`, `f32x4.demote_f64x2_zero`, the `1.5 * 2^52` bias, `i8x16.shuffle` | floor and the subtraction are exact in f64, the one rounding to f32 is nearest-even like `as f32`; lanes at or beyond 2^51 fall back to the scalar split |
//!
//! Nothing here is relaxed SIMD (`f32x4.relaxed_madd` and friends, whose results an engine may
//! choose), and there is no fused multiply-add in WebAssembly's SIMD instruction set; Rust never
//! contracts `a * b + c` on its own.

use crate::lanes::{FAST_SPLIT_MAX, Lane, LaneJob};
use core::arch::wasm32::*;
use core::ops::Neg;
use core::sync::atomic::{AtomicBool, Ordering};

/// The WebAssembly SIMD lane type (4 lanes). Only instantiated by [`run`]; it exists only in
/// builds with the `simd128` target feature, where every engine that loaded the module runs
/// its instructions.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Simd128;

/// Four `f32` lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F32x4(v128);

/// Four `u32` lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct U32x4(v128);

/// Four comparison results: each lane all ones (true) or all zeros (false).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct M32x4(v128);

/// Whether [`Backend::Simd128`](crate::simd::Backend::Simd128) runs: set by
/// [`set_simd128`](crate::simd::set_simd128); at first, whether the whole build has the
/// `simd128` target feature.
static ENABLED: AtomicBool = AtomicBool::new(cfg!(target_feature = "simd128"));

/// [`set_simd128`](crate::simd::set_simd128) on wasm32.
pub(crate) fn set_enabled(enabled: bool) {
    ENABLED.store(enabled, Ordering::Relaxed);
}

/// Whether the simd128 backend is enabled ([`set_simd128`](crate::simd::set_simd128)).
pub(crate) fn enabled() -> bool {
    ENABLED.load(Ordering::Relaxed)
}

/// Run `f` with the [`Simd128`] lanes, inside a `simd128` context so every lane method inlines
/// to its instruction.
///
/// # Safety
///
/// The engine must run WebAssembly SIMD: [`enabled`].
#[target_feature(enable = "simd128")]
pub(crate) unsafe fn run<F: crate::simd::LaneFn>(f: F) -> F::Output {
    f.call::<Simd128>()
}

/// [`Lane::outline`] for these lanes: `job` as its own function in the `simd128` context.
///
/// # Safety
///
/// As [`run`] (it holds wherever a lane value exists).
#[target_feature(enable = "simd128")]
#[inline(never)]
unsafe fn outline<J: LaneJob<Simd128>>(job: J) -> J::Output {
    job.call()
}

macro_rules! binary {
    ($t:ident, $trait:ident, $method:ident, $op:ident) => {
        impl core::ops::$trait for $t {
            type Output = $t;
            #[inline(always)]
            fn $method(self, b: $t) -> $t {
                $t($op(self.0, b.0))
            }
        }
    };
}
binary!(F32x4, Add, add, f32x4_add);
binary!(F32x4, Sub, sub, f32x4_sub);
binary!(F32x4, Mul, mul, f32x4_mul);
binary!(U32x4, BitXor, bitxor, v128_xor);
binary!(U32x4, BitAnd, bitand, v128_and);
binary!(U32x4, BitOr, bitor, v128_or);

impl Neg for F32x4 {
    type Output = F32x4;
    #[inline(always)]
    fn neg(self) -> F32x4 {
        F32x4(f32x4_neg(self.0))
    }
}

/// `table[idx[i]]` per lane as 32-bit patterns: four indexed loads, each bounds-checked like the
/// scalar reference's `table[idx]` (a panic instead of a read outside the table).
#[inline(always)]
fn lookup<T: Copy>(table: &[T], idx: v128, bits: impl Fn(T) -> u32) -> v128 {
    let at = |i: u32| bits(table[i as usize]);
    u32x4(
        at(u32x4_extract_lane::<0>(idx)),
        at(u32x4_extract_lane::<1>(idx)),
        at(u32x4_extract_lane::<2>(idx)),
        at(u32x4_extract_lane::<3>(idx)),
    )
}

/// [`Lane::window_f`]: a row table's window of 4, 8 or 16 entries in one to four registers,
/// read with `i8x16.swizzle`. Each lane's byte offsets `4 idx + (0, 1, 2, 3)`, less 16 per
/// register, pick its entry's bytes from the register that holds it and give 0 from the others
/// (a swizzle index of 16 or more reads 0), so the results `or` together. V8 lowers a swizzle
/// to two x86-64 instructions, against about 20 for [`lookup`]'s four extracts, bounds
/// checks, loads and inserts. No memory access depends on an index: one out of range returns
/// some entry or 0 (the windows' indices never are). Other lengths take [`lookup`].
#[inline(always)]
fn window(table: &[f32], idx: v128) -> v128 {
    let len = table.len();
    if !matches!(len, 4 | 8 | 16) {
        return lookup(table, idx, f32::to_bits);
    }
    // `4 idx` in every byte of its lane (idx < 64), plus the byte's place in the entry.
    let bytes = i32x4_add(
        i32x4_mul(idx, u32x4_splat(0x0404_0404)),
        u32x4_splat(0x0302_0100),
    );
    let mut out = u32x4_splat(0);
    for (j, part) in table.chunks_exact(4).enumerate() {
        let part = f32x4(part[0], part[1], part[2], part[3]);
        let from = i8x16_sub(bytes, u8x16_splat(16 * j as u8));
        out = v128_or(out, i8x16_swizzle(part, from));
    }
    out
}

impl Lane for Simd128 {
    #[inline(always)]
    fn outline<J: LaneJob<Simd128>>(job: J) -> J::Output {
        // SAFETY: a Simd128 value exists only inside `run`, which requires the engine's SIMD.
        unsafe { outline(job) }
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
        F32x4(f32x4(s[0], s[1], s[2], s[3]))
    }
    #[inline(always)]
    fn store(v: F32x4, out: &mut [f32]) {
        let out = &mut out[..4];
        out[0] = f32x4_extract_lane::<0>(v.0);
        out[1] = f32x4_extract_lane::<1>(v.0);
        out[2] = f32x4_extract_lane::<2>(v.0);
        out[3] = f32x4_extract_lane::<3>(v.0);
    }
    #[inline(always)]
    fn load_u(s: &[u32]) -> U32x4 {
        let s = &s[..4];
        U32x4(u32x4(s[0], s[1], s[2], s[3]))
    }
    #[inline(always)]
    fn store_u(v: U32x4, out: &mut [u32]) {
        let out = &mut out[..4];
        out[0] = u32x4_extract_lane::<0>(v.0);
        out[1] = u32x4_extract_lane::<1>(v.0);
        out[2] = u32x4_extract_lane::<2>(v.0);
        out[3] = u32x4_extract_lane::<3>(v.0);
    }

    #[inline(always)]
    fn splat(x: f32) -> F32x4 {
        F32x4(f32x4_splat(x))
    }
    #[inline(always)]
    fn splat_u(x: u32) -> U32x4 {
        U32x4(u32x4_splat(x))
    }
    #[inline(always)]
    fn div(a: F32x4, b: F32x4) -> F32x4 {
        F32x4(f32x4_div(a.0, b.0))
    }
    #[inline(always)]
    fn sqrt(a: F32x4) -> F32x4 {
        F32x4(f32x4_sqrt(a.0))
    }
    /// `pmin(b, a)` = `a < b ? a : b` (see the module's table).
    #[inline(always)]
    fn min(a: F32x4, b: F32x4) -> F32x4 {
        F32x4(f32x4_pmin(b.0, a.0))
    }
    /// `pmax(b, a)` = `a > b ? a : b`.
    #[inline(always)]
    fn max(a: F32x4, b: F32x4) -> F32x4 {
        F32x4(f32x4_pmax(b.0, a.0))
    }
    #[inline(always)]
    fn abs(a: F32x4) -> F32x4 {
        F32x4(f32x4_abs(a.0))
    }
    #[inline(always)]
    fn lt(a: F32x4, b: F32x4) -> M32x4 {
        M32x4(f32x4_lt(a.0, b.0))
    }
    #[inline(always)]
    fn select(m: M32x4, a: F32x4, b: F32x4) -> F32x4 {
        F32x4(v128_bitselect(a.0, b.0, m.0))
    }
    #[inline(always)]
    fn select_u(m: M32x4, a: U32x4, b: U32x4) -> U32x4 {
        U32x4(v128_bitselect(a.0, b.0, m.0))
    }
    #[inline(always)]
    fn floor(a: F32x4) -> F32x4 {
        F32x4(f32x4_floor(a.0))
    }

    #[inline(always)]
    fn add_u(a: U32x4, b: U32x4) -> U32x4 {
        U32x4(i32x4_add(a.0, b.0))
    }
    #[inline(always)]
    fn sub_u(a: U32x4, b: U32x4) -> U32x4 {
        U32x4(i32x4_sub(a.0, b.0))
    }
    #[inline(always)]
    fn mul_u(a: U32x4, b: U32x4) -> U32x4 {
        U32x4(i32x4_mul(a.0, b.0))
    }
    /// `a << n`; `n` below 32 (the instruction takes the count modulo 32).
    #[inline(always)]
    fn shl_u(a: U32x4, n: u32) -> U32x4 {
        debug_assert!(n < 32);
        U32x4(i32x4_shl(a.0, n))
    }
    /// `a >> n` (logical); `n` below 32.
    #[inline(always)]
    fn shr_u(a: U32x4, n: u32) -> U32x4 {
        debug_assert!(n < 32);
        U32x4(u32x4_shr(a.0, n))
    }
    #[inline(always)]
    fn ge_u(a: U32x4, b: U32x4) -> M32x4 {
        M32x4(u32x4_ge(a.0, b.0))
    }
    #[inline(always)]
    fn eq_u(a: U32x4, b: U32x4) -> M32x4 {
        M32x4(i32x4_eq(a.0, b.0))
    }
    #[inline(always)]
    fn and_m(a: M32x4, b: M32x4) -> M32x4 {
        M32x4(v128_and(a.0, b.0))
    }
    /// The sign bits of the four lanes, all set: a mask's lanes are all ones or all zeros, so
    /// this is `i32x4.all_true`, in fewer instructions (V8 on x86-64: `vmovmskps` and a
    /// compare, against five for `all_true`).
    #[inline(always)]
    fn all(m: M32x4) -> bool {
        i32x4_bitmask(m.0) == 0b1111
    }
    /// The signed convert: below 2^31 it is the unsigned one (the trait's inputs are below
    /// 2^24), in one x86-64 instruction (`cvtdq2ps`) where V8 spends seven on the unsigned.
    #[inline(always)]
    fn u_to_f(a: U32x4) -> F32x4 {
        F32x4(f32x4_convert_i32x4(a.0))
    }
    /// The signed truncation: on [0, 2^31) it is the unsigned one (the trait's inputs are whole
    /// floats in [0, 2^24)), in seven x86-64 instructions under V8 against twelve.
    #[inline(always)]
    fn f_to_u(a: F32x4) -> U32x4 {
        U32x4(i32x4_trunc_sat_f32x4(a.0))
    }
    /// The exact 64-bit products of the low and the high lane pairs, then their odd (high)
    /// 32-bit words in lane order.
    #[inline(always)]
    fn mulhi_u(a: U32x4, b: U32x4) -> U32x4 {
        let lo = u64x2_extmul_low_u32x4(a.0, b.0);
        let hi = u64x2_extmul_high_u32x4(a.0, b.0);
        U32x4(i32x4_shuffle::<1, 3, 5, 7>(lo, hi))
    }
    #[inline(always)]
    fn gather_u(table: &[u32], idx: U32x4) -> U32x4 {
        U32x4(lookup(table, idx.0, |w| w))
    }
    #[inline(always)]
    fn gather_f(table: &[f32], idx: U32x4) -> F32x4 {
        F32x4(lookup(table, idx.0, f32::to_bits))
    }
    #[inline(always)]
    fn window_f(table: &[f32], idx: U32x4) -> F32x4 {
        F32x4(window(table, idx.0))
    }

    /// Two f64 lanes per register, twice. `f64x2.floor` is the exact floor (`+ 0.0` turns a
    /// `-0.0` floor into the `+0.0` that the scalar `c as f64` gives, so `v - floor` keeps the
    /// scalar sign of zero); the subtraction is exact; `f32x4.demote_f64x2_zero` rounds once to
    /// nearest-even like Rust's `as f32`. The cell becomes an integer by the `1.5 * 2^52` bias
    /// of [`FAST_SPLIT_MAX`], and shuffles sort the 64-bit lanes into low and high words.
    #[inline(always)]
    fn split(v: &[f64; 4]) -> Option<(F32x4, U32x4, U32x4)> {
        let v0 = f64x2(v[0], v[1]);
        let v1 = f64x2(v[2], v[3]);
        let lim = f64x2_splat(FAST_SPLIT_MAX);
        let ok = v128_and(f64x2_lt(f64x2_abs(v0), lim), f64x2_lt(f64x2_abs(v1), lim));
        if !i64x2_all_true(ok) {
            return None;
        }
        let zero = f64x2_splat(0.0);
        let c0 = f64x2_add(f64x2_floor(v0), zero);
        let c1 = f64x2_add(f64x2_floor(v1), zero);
        let f0 = f32x4_demote_f64x2_zero(f64x2_sub(v0, c0));
        let f1 = f32x4_demote_f64x2_zero(f64x2_sub(v1, c1));
        let frac = i32x4_shuffle::<0, 1, 4, 5>(f0, f1);
        let bias = f64x2_splat(6_755_399_441_055_744.0); // 1.5 * 2^52
        let i0 = i64x2_sub(f64x2_add(c0, bias), bias);
        let i1 = i64x2_sub(f64x2_add(c1, bias), bias);
        let lo = i32x4_shuffle::<0, 2, 4, 6>(i0, i1);
        let hi = i32x4_shuffle::<1, 3, 5, 7>(i0, i1);
        // A fraction that rounded up to 1.0: the next cell, fraction 0 (carry into hi).
        let up = f32x4_ge(frac, f32x4_splat(1.0)); // all ones = -1
        let frac = v128_andnot(frac, up);
        let lo = i32x4_sub(lo, up);
        let carry = v128_and(up, i32x4_eq(lo, i32x4_splat(0)));
        let hi = i32x4_sub(hi, carry);
        Some((F32x4(frac), U32x4(lo), U32x4(hi)))
    }
}
