#!/usr/bin/env bash
# The core's backend tests on WebAssembly: tests/simd.rs (every primitive and kernel), backends.rs
# (whole fields on random grids and points), rows.rs (the grid fast path), regressions.rs and
# vectors.rs, compiled for wasm32-wasip1 with -C target-feature=+simd128 and run under Node's
# WASI (js/wasi-run.mjs). There `Backend::available()` is [Scalar, Simd128], so every test that
# compares the backends with the scalar reference compares the simd128 lanes. Not part of the
# test command (the build takes about 4 minutes on 2 cores); js/test.sh's vector replay and grid
# comparison on the shipped .wasm (both backends) are.
# A failing test aborts its binary (WebAssembly panics abort): rerun with `-- --nocapture` to
# see the assertion's message. (Checked: a division written as a * (1 / b) fails backends.rs and
# rows.rs here.)
# Usage: bash js/rust-tests-on-wasm.sh [cargo test arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-wasip1; then
  rustup target add wasm32-wasip1
fi
export CARGO_TARGET_WASM32_WASIP1_RUNNER="node --no-warnings $PWD/js/wasi-run.mjs"
export CARGO_TARGET_WASM32_WASIP1_RUSTFLAGS="-C target-feature=+simd128"
nice -n 10 cargo test -p noisefield --target wasm32-wasip1 --target-dir "${CARGO_TARGET_DIR:-target}/wasi-simd128" \
  --test simd --test backends --test rows --test regressions --test vectors "$@"
