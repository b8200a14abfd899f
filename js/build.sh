#!/usr/bin/env bash
# Build the two WebAssembly modules the npm package ships, from the same Rust sources:
#   js/dist/noisefield-simd128.wasm   compiled with -C target-feature=+simd128 (the Simd128 lanes)
#   js/dist/noisefield-scalar.wasm    compiled without it (the Scalar lanes), for engines without SIMD
# The loader (js/src/index.js) picks one by validating a tiny SIMD module.
#
# Each build has a target directory of its own (target/wasm-simd128, target/wasm-scalar), so the
# two sets of flags never rebuild each other or the host's builds. Both use the workspace's
# `wasm-release` profile (fat LTO, one codegen unit: Cargo.toml), under which each module holds
# the kernels of its own lane type only, and Rust's v0 symbol mangling, whose names spell out
# the generic arguments; js/wasm-order.mjs then sorts the functions so that near copies sit side
# by side for gzip (with wabt's wasm2wat/wat2wasm, Debian's `wabt`, where installed) and drops
# the names. No wasm-opt: binaryen's -O3 and -Oz made the files 7% smaller raw but 3% larger
# gzipped, and the simd128 build slower, at 2 to 5 minutes a file (docs/PERFORMANCE.md,
# "JavaScript package size").
# Usage: bash js/build.sh     (from anywhere)
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
mkdir -p js/dist
for build in simd128 scalar; do
  flags="-C symbol-mangling-version=v0"
  [ "$build" = simd128 ] && flags="$flags -C target-feature=+simd128"
  echo "js/build.sh: cargo build -p noisefield-wasm --target wasm32-unknown-unknown --profile wasm-release ($build)"
  CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUSTFLAGS="$flags" \
    nice -n 10 cargo build -q -p noisefield-wasm --target wasm32-unknown-unknown --profile wasm-release \
    --target-dir "$target/wasm-$build"
  out="js/dist/noisefield-$build.wasm"
  node js/wasm-order.mjs "$target/wasm-$build/wasm32-unknown-unknown/wasm-release/noisefield_wasm.wasm" "$out"
  echo "js/build.sh: $out ($(wc -c <"$out") bytes, $(gzip -9 <"$out" | wc -c) gzipped)"
done
