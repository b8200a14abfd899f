#!/usr/bin/env bash
# Run every test of the project: Rust (core + CLI), the spec vectors' --check, the core's backend
# tests on aarch64 under QEMU, Python, JavaScript.
# Usage: bash scripts/test.sh        (from the repository root)
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy -D warnings"
cargo clippy --workspace --all-targets -- -D warnings
echo "== cargo doc (warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc -q -p noisefield --no-deps
echo "== cargo test"
cargo test --workspace
echo "== spec vectors are up to date (noisefield-vectors --check)"
# The binary `cargo test --workspace` just built: `cargo run -p noisefield` would resolve the
# dependencies' features for the core alone and compile the core a second time.
"${CARGO_TARGET_DIR:-target}/debug/noisefield-vectors" --check spec/vectors
echo "== aarch64 (NEON) under QEMU"
# The backend tests (tests/simd.rs, backends.rs, vectors.rs) cross-compiled for
# aarch64-unknown-linux-gnu and run under QEMU user mode (scripts/test-aarch64.sh; with CI=true it
# installs qemu-user, the cross linker and the rustup target where missing).
bash scripts/test-aarch64.sh
echo "== fuzz smoke: each fuzz target a fixed number of runs on nightly (scripts/fuzz.sh; docs/FUZZING.md)"
bash scripts/fuzz.sh
if [ -f python/test.sh ]; then
  echo "== python"
  bash python/test.sh
fi
echo "== js"
bash js/test.sh
echo "== docs: every command in README.md and docs/*.md runs as written (scripts/doc_commands.py)"
# `noisefield` there is the debug CLI that `cargo test --workspace` built above; python3 is the
# virtual environment's, where python/test.sh installed the package.
PATH="$PWD/python/.venv/bin:$PATH" python3 scripts/doc_commands.py
echo "== all tests passed"
