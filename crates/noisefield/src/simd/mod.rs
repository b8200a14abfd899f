//! SIMD backends of [`Lane`] and the one place that chooses between them at run time.
//!
//! Every kernel is written once over [`Lane`]; [`Scalar`] is the bit-exact reference. This module
//! adds wider lane types and a [`Backend`] value that runs *generic* code on the best of them:
//!
//! * [`Backend::Scalar`]: one sample per lane value, always available, the reference.
//! * [`Backend::Avx2`]: eight samples per lane value (`__m256` / `__m256i`), x86_64 CPUs with
//!   AVX2. Every [`Lane`] method is implemented with an exactly rounded instruction (add, sub,
//!   mul, div, sqrt, floor by `roundps`, compare, blend, 32-bit integer arithmetic), or with an
//!   exact integer sequence (the remainder by multiply-high, small-table lookups by `vpermps`).
//!   No FMA (the feature is not enabled, so LLVM cannot contract `a * b + c`), no `rcpps`, no
//!   `rsqrtps`. So each lane computes the same roundings as [`Scalar`], in the same order, and the
//!   outputs are bit-identical (`tests/simd.rs` checks every kernel, 1D to 4D, both hashes).
//! * [`Backend::Avx512`]: sixteen samples per lane value (`__m512` / `__m512i`, comparison
//!   results in `k` mask registers), x86_64 CPUs with AVX-512F. Written to the same exactness
//!   rules as the AVX2 backend (its module, `simd/avx512.rs`, has the instruction table:
//!   `vminps`/`vmaxps` keep the `a < b ? a : b` operand order, `vrndscaleps` floors,
//!   `vcvtudq2ps` converts, the remainder is the same multiply-high, tables of up to 16 / 32
//!   entries are read with `vpermps` / `vpermt2ps`; no FMA, no `vrcp14ps`/`vrsqrt14ps`). The
//!   test suite (every primitive, every kernel, the backend comparisons on random grids, the
//!   vectors) runs on it wherever the CPU has AVX-512F; [`Backend::detect`] picks it where the
//!   CPU has it, unless the environment
//!   variable `NOISEFIELD_AVX512` ([`AVX512_ENV`]) is `0` (for comparing backends, or on CPUs
//!   that lower their clock for 512-bit work). (The one deviation from the AVX2 rules: rustc's
//!   `avx512f` feature implies `fma`, so FMA cannot be left disabled; Rust never marks float
//!   operations contractable, so LLVM still does not fuse `a * b + c`.)
//! * [`Backend::Simd128`]: four samples per lane value (`v128`), wasm32. WebAssembly cannot
//!   detect features at run time: an engine without SIMD refuses to compile a module that
//!   holds one SIMD instruction anywhere. So the one module of the npm package compiles this
//!   backend's entry points with `#[target_feature(enable = "simd128")]` and the rest without,
//!   and its loader (`js/src/index.js`, `js/src/strip.js`) tells the module whether to run it
//!   ([`set_simd128`]): on an engine without SIMD it first replaces the bodies of the functions
//!   that hold SIMD instructions by `unreachable`, and [`Backend::detect`] then picks
//!   [`Backend::Scalar`]. A wasm32 build with `-C target-feature=+simd128` everywhere (the
//!   core's tests under WASI) starts with it enabled. The same exactness rules (its module,
//!   `simd/wasm.rs`, has the instruction table: `f32x4.pmin(b, a)` is `a < b ? a : b`, no
//!   relaxed SIMD, and WebAssembly has no fused multiply-add); the JavaScript package replays
//!   every vector on both backends of the module and compares grids of every kind between them.
//! * [`Backend::Neon`]: four samples per lane value (`float32x4_t` / `uint32x4_t`), aarch64.
//!   NEON is part of the AArch64 base architecture, so it needs no run-time check and
//!   [`Backend::detect`] picks it on every aarch64 build. The same exactness rules (its module,
//!   `simd/neon.rs`, has the instruction table: `min`/`max` are a compare and `bsl`, not
//!   `fmin`/`fmax`; `frintm` floors; `fcvtzu`/`ucvtf` convert like `as u32` / `as f32`; no
//!   `fmla`, no `frecpe`/`frsqrte`); `scripts/test-aarch64.sh` runs the backend tests for
//!   `aarch64-unknown-linux-gnu` under QEMU user mode in the test command.
//!
//! # How a driver uses it
//!
//! A driver writes its batch loop once, generic over the lane type, inside a [`LaneFn`], and
//! hands it to [`Backend::run`]:
//!
//! ```
//! use noisefield::lanes::Lane;
//! use noisefield::simd::{Backend, LaneFn};
//!
//! /// out[i] = 2 * x[i] + 1, `L::N` samples per step, the tail by the scalar reference.
//! struct Affine<'a> { x: &'a [f32], out: &'a mut [f32] }
//! impl LaneFn for Affine<'_> {
//!     type Output = ();
//!     #[inline(always)] // needed: see below
//!     fn call<L: Lane>(self) {
//!         let n = self.x.len() / L::N * L::N;
//!         for i in (0..n).step_by(L::N) {
//!             let v = L::load(&self.x[i..]) * L::splat(2.0) + L::splat(1.0);
//!             L::store(v, &mut self.out[i..]);
//!         }
//!         for i in n..self.x.len() {
//!             self.out[i] = self.x[i] * 2.0 + 1.0; // same roundings as the lanes
//!         }
//!     }
//! }
//! let x: Vec<f32> = (0..21).map(|i| i as f32).collect();
//! let mut out = vec![0.0; 21];
//! Backend::detect().run(Affine { x: &x, out: &mut out });
//! assert_eq!(out[20], 41.0);
//! ```
//!
//! [`Backend::detect`] is computed once per process: the best of [`Backend::available`]
//! (AVX-512 when opted in and present, else AVX2 when the CPU has it; NEON on aarch64), unless
//! the environment variable `NOISEFIELD_FORCE_SCALAR` is set to anything but `0` or the empty
//! string (CI sets it to run the reference path). [`Backend::run`] on AVX2 enters a function
//! compiled with `#[target_feature(enable = "avx2")]` and calls `f.call::<Avx2>()` from there
//! (AVX-512 the same with `avx512f`; NEON needs no such context, it is enabled for the whole
//! aarch64 build). Because the lane methods are `#[inline(always)]` wrappers around
//! intrinsics, they only become single instructions once they are inlined into that function;
//! so **`LaneFn::call` must be `#[inline(always)]`**, and so must every function it calls that
//! touches lane values (all the kernels, hashes, curves and `detmath::sin_turns` are). A
//! function in between that is not inlined still computes the right bits, only slowly (each
//! intrinsic becomes a call).
//! **Closures count:** a closure handed to library code, e.g. `core::array::from_fn(|a| ...)`,
//! may be compiled as its own function without AVX2, and then every lane operation inside it is
//! a call; measured, this makes perlin 2D 5x and perlin 3D 10x slower (docs/PERFORMANCE.md).
//! Fill lane arrays with plain loops instead.
//!
//! **The driver's tail.** A batch whose length is not a multiple of `L::N` can finish its last
//! samples with the same generic code at `L = Scalar` (call `f.call::<Scalar>()`-style code on
//! the rest, or pad the inputs): the bits do not depend on which lane type computed a sample.
//!
//! **Why the SIMD lane types are not public.** [`Lane`]'s methods are safe functions, and the
//! AVX2 ones execute AVX2 instructions; if code could name the type it could call them on a CPU
//! without AVX2. Inside `crate::simd` the types are only ever instantiated by [`Backend::run`]
//! after the feature check, which keeps the public API sound. (Inside the crate they are
//! `crate::simd::avx2::Avx2` and `crate::simd::avx512::Avx512` on x86_64.)
//!
//! # Not done yet
//!
//! Targets other than x86_64, aarch64 and wasm32 run [`Scalar`] only (32-bit Arm included).
//! (The driver does batch: `field.rs` fills points and grids through [`Backend::run`], `L::N`
//! samples at a time.)

use crate::lanes::{Lane, Scalar};
use std::sync::OnceLock;

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2;
#[cfg(target_arch = "x86_64")]
mod shape;
// AVX-512 intrinsics and the `avx512f` target feature are stable since Rust 1.89, the
// workspace's rust-version.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512;
#[cfg(all(target_arch = "aarch64", target_feature = "neon"))]
pub(crate) mod neon;
#[cfg(target_arch = "wasm32")]
pub(crate) mod wasm;

/// Whether [`Backend::Simd128`] runs, on wasm32: the module's embedder says whether its engine
/// runs WebAssembly SIMD (see `simd/wasm.rs`; until called, only a build with the `simd128`
/// target feature everywhere runs it). Call it before the first fill, with `true` only where
/// the engine compiled the module's SIMD functions as they were built (the npm package's
/// loader does). A wrong `true` is not unsound: an engine without SIMD never compiles such a
/// module, and a SIMD function whose body the loader replaced by `unreachable` traps. No
/// effect on other targets, whose CPUs are asked ([`Backend::is_available`]).
pub fn set_simd128(enabled: bool) {
    #[cfg(target_arch = "wasm32")]
    wasm::set_enabled(enabled);
    #[cfg(not(target_arch = "wasm32"))]
    let _ = enabled;
}

/// Generic code to run on a lane type chosen at run time (see the module documentation).
///
/// Implement it on a struct holding the inputs and outputs; `call` is monomorphised once per
/// backend. Mark `call` `#[inline(always)]` so it is compiled inside the backend's
/// target-feature context.
pub trait LaneFn {
    /// What `call` returns.
    type Output;
    /// Run with lane type `L` (`L::N` samples per lane value).
    fn call<L: Lane>(self) -> Self::Output;
}

/// A lane backend the CPU may offer. The variants exist on every target, so drivers need no
/// `cfg`; [`Backend::is_available`] says whether this CPU can run one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Backend {
    /// One sample per lane value: the reference, always available.
    Scalar,
    /// Eight samples per lane value with AVX2 (x86_64 only).
    Avx2,
    /// Sixteen samples per lane value with AVX-512F (x86_64 only); left out when
    /// `NOISEFIELD_AVX512=0` ([`AVX512_ENV`]).
    Avx512,
    /// Four samples per lane value with WebAssembly SIMD (wasm32 builds with the `simd128`
    /// target feature only).
    Simd128,
    /// Four samples per lane value with NEON (aarch64 only, where it is always present).
    Neon,
}

/// The environment variable that forces [`Backend::detect`] to [`Backend::Scalar`].
pub const FORCE_SCALAR_ENV: &str = "NOISEFIELD_FORCE_SCALAR";

/// The environment variable that leaves [`Backend::Avx512`] out: when it is exactly `0` the
/// backend is not available even on a CPU with AVX-512F (so [`Backend::detect`] picks AVX2).
/// Read once per process.
pub const AVX512_ENV: &str = "NOISEFIELD_AVX512";

impl Backend {
    /// Every backend, best last.
    pub const ALL: [Backend; 5] = [
        Backend::Scalar,
        Backend::Avx2,
        Backend::Avx512,
        Backend::Simd128,
        Backend::Neon,
    ];

    /// The best backend this CPU offers, or [`Backend::Scalar`] when `NOISEFIELD_FORCE_SCALAR`
    /// is set (to anything but `""` or `"0"`). Computed once per process (the environment is
    /// read on the first call), except on wasm32, where it follows [`set_simd128`]. Cost: an
    /// atomic load or two.
    pub fn detect() -> Backend {
        static FORCED: OnceLock<bool> = OnceLock::new();
        let forced = *FORCED.get_or_init(|| {
            std::env::var_os(FORCE_SCALAR_ENV)
                .is_some_and(|v| !v.is_empty() && v.as_os_str() != "0")
        });
        if forced {
            return Backend::Scalar;
        }
        #[cfg(target_arch = "wasm32")]
        {
            Self::best_available()
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            static BEST: OnceLock<Backend> = OnceLock::new();
            *BEST.get_or_init(Self::best_available)
        }
    }

    /// The best backend the CPU offers, ignoring `NOISEFIELD_FORCE_SCALAR`: the last available
    /// one of [`Backend::ALL`] (AVX-512 unless left out by [`AVX512_ENV`]).
    pub fn best_available() -> Backend {
        Self::ALL
            .into_iter()
            .rev()
            .find(|b| b.is_available())
            .unwrap_or(Backend::Scalar)
    }

    /// Every backend this CPU can run, reference first (tests compare each to the first).
    pub fn available() -> Vec<Backend> {
        Self::ALL.into_iter().filter(|b| b.is_available()).collect()
    }

    /// Whether this CPU can run the backend (a cached CPUID check). [`Backend::Avx512`] needs
    /// the CPU (and OS) to support AVX-512F, and `NOISEFIELD_AVX512` not to be `0` (read once
    /// per process).
    pub fn is_available(self) -> bool {
        match self {
            Backend::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            Backend::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Backend::Avx512 => {
                static USABLE: OnceLock<bool> = OnceLock::new();
                *USABLE.get_or_init(|| {
                    std::env::var_os(AVX512_ENV).is_none_or(|v| v != "0")
                        && std::arch::is_x86_feature_detected!("avx512f")
                })
            }
            #[cfg(not(target_arch = "x86_64"))]
            Backend::Avx2 | Backend::Avx512 => false,
            // What the embedder said ([`set_simd128`]): a module cannot test its engine.
            #[cfg(target_arch = "wasm32")]
            Backend::Simd128 => wasm::enabled(),
            #[cfg(not(target_arch = "wasm32"))]
            Backend::Simd128 => false,
            // Part of the AArch64 base architecture, enabled by every aarch64 OS target.
            Backend::Neon => cfg!(all(target_arch = "aarch64", target_feature = "neon")),
        }
    }

    /// A short name for `noisefield info` and benchmark labels: `"scalar"`, `"avx2"`,
    /// `"avx512"`, `"simd128"`, `"neon"`.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Scalar => "scalar",
            Backend::Avx2 => "avx2",
            Backend::Avx512 => "avx512",
            Backend::Simd128 => "simd128",
            Backend::Neon => "neon",
        }
    }

    /// Samples per lane value (`Lane::N` of the backend's lane type): 1, 8, 16, 4 or 4.
    pub fn lanes(self) -> usize {
        match self {
            Backend::Scalar => Scalar::N,
            Backend::Avx2 => 8,
            Backend::Avx512 => 16,
            Backend::Simd128 => 4,
            Backend::Neon => 4,
        }
    }

    /// Run `f` with this backend's lane type.
    ///
    /// Panics if the CPU does not offer the backend (check [`Backend::is_available`], or use
    /// [`Backend::detect`]). The result is bit-identical whichever backend runs it, as long as
    /// `f` itself does not branch on `L::N` in a way that changes arithmetic.
    #[inline]
    pub fn run<F: LaneFn>(self, f: F) -> F::Output {
        match self {
            Backend::Scalar => f.call::<Scalar>(),
            Backend::Avx2 => {
                assert!(
                    self.is_available(),
                    "noisefield: the AVX2 backend was asked for on a CPU without AVX2"
                );
                #[cfg(target_arch = "x86_64")]
                {
                    // SAFETY: the CPU has AVX2 (checked just above).
                    unsafe { avx2::run(f) }
                }
                #[cfg(not(target_arch = "x86_64"))]
                unreachable!("AVX2 is never available off x86_64")
            }
            Backend::Avx512 => {
                assert!(
                    self.is_available(),
                    "noisefield: the AVX-512 backend was asked for on a CPU without AVX-512F, or \
                     with {AVX512_ENV}=0"
                );
                #[cfg(target_arch = "x86_64")]
                {
                    // SAFETY: the CPU and OS support AVX-512F (checked just above).
                    unsafe { avx512::run(f) }
                }
                #[cfg(not(target_arch = "x86_64"))]
                unreachable!("AVX-512 is never available off x86_64")
            }
            Backend::Simd128 => {
                assert!(
                    self.is_available(),
                    "noisefield: the simd128 backend was asked for outside WebAssembly, or in a \
                     module whose embedder has not enabled it (set_simd128)"
                );
                #[cfg(target_arch = "wasm32")]
                {
                    // SAFETY: the embedder runs SIMD (checked just above).
                    unsafe { wasm::run(f) }
                }
                #[cfg(not(target_arch = "wasm32"))]
                unreachable!("simd128 is only available on wasm32")
            }
            Backend::Neon => {
                assert!(
                    self.is_available(),
                    "noisefield: the NEON backend was asked for outside an aarch64 build"
                );
                #[cfg(all(target_arch = "aarch64", target_feature = "neon"))]
                {
                    neon::run(f)
                }
                #[cfg(not(all(target_arch = "aarch64", target_feature = "neon")))]
                unreachable!("NEON is only available in aarch64 builds")
            }
        }
    }
}

impl core::str::FromStr for Backend {
    type Err = String;
    /// Parse a backend name as printed by [`Backend::name`] (`"scalar"`, `"avx2"`,
    /// `"avx512"`, `"simd128"`, `"neon"`), for command-line flags. Does not check availability
    /// ([`Backend::is_available`]).
    fn from_str(s: &str) -> Result<Backend, String> {
        Backend::ALL
            .into_iter()
            .find(|b| b.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Backend::ALL.iter().map(|b| b.name()).collect();
                format!("unknown backend {s:?}; allowed: {}", names.join(", "))
            })
    }
}

impl core::fmt::Display for Backend {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}
