#!/usr/bin/env bash
# Build the one WebAssembly module the npm package ships, js/dist/noisefield.wasm, from the same
# Rust sources: both lane backends, the simd128 one (crates/noisefield/src/simd/wasm.rs, entered
# through `#[target_feature(enable = "simd128")]` functions) and the scalar reference.
#
# An engine without WebAssembly SIMD refuses a module with one SIMD instruction anywhere, so the
# SIMD instructions must all sit in functions that only the simd128 backend calls: the loader
# (js/src/strip.js) replaces those bodies by `unreachable` on such an engine, and the module
# runs its scalar lanes. LLVM compiles a WebAssembly module with the union of its functions'
# target features, so it would otherwise merge neighbouring stores into 128-bit ones in any
# function (without it, 141 functions outside the backend hold `v128` loads and stores: the
# set-up code, the scalar kernels). `-combiner-store-merging=false` leaves them out; it changes
# no arithmetic and no measured speed (docs/PERFORMANCE.md, "JavaScript package size").
# js/wasm-order.mjs then checks that every function holding a SIMD instruction belongs to
# the simd128 backend (by its name), places them last, lists them in the custom section
# `noisefield.simd`, and checks with wabt's `wasm-validate --disable-simd` that the stripped
# module is valid without SIMD.
#
# It builds in target/wasm with the workspace's `wasm-release` profile (fat LTO, one codegen
# unit: Cargo.toml) and Rust's v0 symbol mangling, whose names spell out the generic arguments;
# js/wasm-order.mjs sorts the functions so that near copies sit side by side for gzip and drops
# the names. It needs wabt (`wasm2wat`, `wat2wasm`, `wasm-validate`) and binutils (`c++filt`):
# Debian's `wabt` and `binutils`. No wasm-opt: binaryen's -O3 and -Oz made the files smaller raw
# but larger gzipped (docs/PERFORMANCE.md, "JavaScript package size").
# Usage: bash js/build.sh     (from anywhere)
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
for tool in wasm2wat wat2wasm wasm-validate c++filt; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "js/build.sh: $tool not found; the build needs wabt and binutils (Debian: apt-get install wabt binutils)" >&2
    exit 1
  fi
done
mkdir -p js/dist
flags="-C symbol-mangling-version=v0 -C llvm-args=-combiner-store-merging=false"
echo "js/build.sh: cargo build -p noisefield-wasm --target wasm32-unknown-unknown --profile wasm-release"
CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUSTFLAGS="$flags" \
  nice -n 10 cargo build -q -p noisefield-wasm --target wasm32-unknown-unknown --profile wasm-release \
  --target-dir "$target/wasm"
out="js/dist/noisefield.wasm"
node js/wasm-order.mjs "$target/wasm/wasm32-unknown-unknown/wasm-release/noisefield_wasm.wasm" "$out"
echo "js/build.sh: $out ($(wc -c <"$out") bytes, $(gzip -9 <"$out" | wc -c) gzipped)"
