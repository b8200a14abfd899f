#!/usr/bin/env bash
# Build the two WebAssembly modules the npm package ships, from the same Rust sources:
#   js/dist/noisefield-simd128.wasm   compiled with -C target-feature=+simd128 (the Simd128 lanes)
#   js/dist/noisefield-scalar.wasm    compiled without it (the Scalar lanes), for engines without SIMD
# The loader (js/src/index.js) picks one by validating a tiny SIMD module.
#
# Each build has a target directory of its own (target/wasm-simd128, target/wasm-scalar), so the
# two sets of flags never rebuild each other or the host's builds. wasm-opt (Debian's binaryen)
# shrinks them where it is installed; it is not needed.
# Usage: bash js/build.sh     (from anywhere)
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
mkdir -p js/dist
for build in simd128 scalar; do
  flags=""
  [ "$build" = simd128 ] && flags="-C target-feature=+simd128"
  echo "js/build.sh: cargo build -p noisefield-wasm --target wasm32-unknown-unknown --release ($build)"
  CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUSTFLAGS="$flags" \
    nice -n 10 cargo build -q -p noisefield-wasm --target wasm32-unknown-unknown --release \
    --target-dir "$target/wasm-$build"
  out="js/dist/noisefield-$build.wasm"
  cp "$target/wasm-$build/wasm32-unknown-unknown/release/noisefield_wasm.wasm" "$out"
  if command -v wasm-opt >/dev/null 2>&1; then
    wasm-opt -O3 --strip-debug "$out" -o "$out"
  fi
  echo "js/build.sh: $out ($(wc -c <"$out") bytes)"
done
