#!/usr/bin/env bash
# The JavaScript package's tests (docs/JAVASCRIPT.md): installs what it needs, builds both
# WebAssembly modules, checks the types and runs vitest.
#   * rustup's wasm32-unknown-unknown target (added where missing);
#   * the npm packages of package-lock.json (`npm ci`: vitest, typescript), from the registry;
#   * the debug CLI (target/debug/noisefield, which `cargo test --workspace` builds in
#     scripts/test.sh; built here where missing), whose .npy and PNG files the tests compare with.
# Usage: bash js/test.sh      (from anywhere; scripts/test.sh calls it)
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS

if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "js/test.sh: Node 20+ with npm is needed for the JavaScript tests (node and npm are not on PATH)" >&2
  exit 1
fi
if [ "$(node -p 'process.versions.node.split(".")[0]')" -lt 20 ]; then
  echo "js/test.sh: Node 20+ is needed; this is Node $(node --version)" >&2
  exit 1
fi

if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
  echo "js/test.sh: rustup target add wasm32-unknown-unknown"
  rustup target add wasm32-unknown-unknown
fi
cli="${NOISEFIELD_BIN:-${CARGO_TARGET_DIR:-target}/debug/noisefield}"
if [ ! -x "$cli" ]; then
  echo "js/test.sh: cargo build -p noisefield-cli (the CLI the tests compare with)"
  nice -n 10 cargo build -q -p noisefield-cli
fi
export NOISEFIELD_BIN="$PWD/${cli#"$PWD"/}"
[ "${cli:0:1}" = / ] && export NOISEFIELD_BIN="$cli"

bash js/build.sh

cd js
if [ ! -d node_modules ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  echo "js/test.sh: npm ci"
  npm ci --no-audit --no-fund --loglevel=error
fi
echo "js/test.sh: tsc --noEmit --strict (src/index.d.ts, test/types.ts)"
npx --no-install tsc --noEmit -p tsconfig.json
echo "js/test.sh: vitest run"
npx --no-install vitest run
echo "js/test.sh: done in $((SECONDS - start)) s"
