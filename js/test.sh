#!/usr/bin/env bash
# The JavaScript package's tests (docs/JAVASCRIPT.md): installs what it needs, builds the
# WebAssembly module, checks the types and runs vitest.
#   * rustup's wasm32-unknown-unknown target (added where missing);
#   * the npm packages of package-lock.json (`npm ci`: vitest, typescript, playwright-core),
#     from the registry;
#   * the debug CLI (target/debug/noisefield, which `cargo test --workspace` builds in
#     scripts/test.sh; built here where missing), whose .npy and PNG files the tests compare with;
#   * in CI (CI=true), Debian's `chromium` for the browser test (test/browser.test.js, skipped
#     elsewhere when it is missing), `wabt` and `binutils` (c++filt), which js/build.sh needs
#     (js/wasm-order.mjs lays out and checks the module; elsewhere js/build.sh stops with the
#     command to install them), by apt-get where missing (through sudo where not root).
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
if [ "${CI:-}" = true ]; then
  need=()
  command -v chromium >/dev/null 2>&1 || need+=(chromium)
  command -v wat2wasm >/dev/null 2>&1 || need+=(wabt)
  command -v c++filt >/dev/null 2>&1 || need+=(binutils)
  if [ ${#need[@]} -gt 0 ]; then
    # Through sudo where not root (as scripts/test-aarch64.sh); `env` so that sudo keeps the
    # variable. The package lists are fetched only when the install fails without them.
    sudo=()
    [ "$(id -u)" -eq 0 ] || sudo=(sudo)
    apt=("${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600)
    echo "js/test.sh: apt-get install ${need[*]}"
    t=$SECONDS
    "${apt[@]}" install -y -qq --no-install-recommends "${need[@]}" >/dev/null ||
      { "${apt[@]}" update -qq >/dev/null &&
        "${apt[@]}" install -y -qq --no-install-recommends "${need[@]}" >/dev/null; }
    echo "js/test.sh: installed in $((SECONDS - t)) s"
  fi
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
  # playwright-core (the browser test's driver) downloads no browser; it drives Debian's chromium.
  PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error
fi
echo "js/test.sh: tsc --noEmit --strict (src/index.d.ts, test/types.ts)"
npx --no-install tsc --noEmit -p tsconfig.json
echo "js/test.sh: vitest run"
npx --no-install vitest run
echo "js/test.sh: done in $((SECONDS - start)) s"
