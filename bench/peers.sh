#!/usr/bin/env bash
# Side-by-side benchmark of noisefield and its peers (see bench/README.md).
#
#   bash bench/peers.sh [--quick] [--runs N] [WORKLOAD...]
#
# 1. Installs the Python peers from PyPI into bench/.cache/venv (once): numpy, setuptools and
#    wheel first, then pyfastnoisesimd (--no-build-isolation: its setup.py imports numpy; it
#    calls np.product at run time, which numpy 2 removed: peers.py restores it as np.prod),
#    pyfastnoiselite, opensimplex and numba (opensimplex's JIT). Each install's outcome goes to bench/.cache/install.tsv;
#    a peer that fails to install is reported in the table, never skipped in silence.
# 2. Builds the Rust peers (bench/peers-rs: noise, fastnoise-lite, simdnoise from crates.io)
#    and noisefield's bench_fields example, in release mode, into bench/.cache/target.
# 3. Runs bench/peers.py, which runs everything on the same workloads in this one run and
#    prints ns/sample and noisefield/peer ratios (also written to bench/.cache/results.jsonl).
set -u
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
cache="$here/.cache"
mkdir -p "$cache"
venv="$cache/venv"
status="$cache/install.tsv"
log="$cache/install.log"

if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv" || { echo "peers.sh: cannot create a venv" >&2; exit 1; }
fi
py="$venv/bin/python"
: > "$status"
install() { # name, pip arguments...
    local name="$1"; shift
    if "$py" -m pip install -q "$@" >>"$log" 2>&1; then
        printf '%s\tok\n' "$name" >> "$status"
    else
        printf '%s\tfailed: pip install %s (see bench/.cache/install.log)\n' "$name" "$*" >> "$status"
    fi
}
install build-deps numpy setuptools wheel
# pyfastnoisesimd's setup.py needs numpy at build time (a C++ build of about a minute).
install pyfastnoisesimd --no-build-isolation pyfastnoisesimd
install pyfastnoiselite pyfastnoiselite
install opensimplex opensimplex
# opensimplex runs its arrays through numba when present (pure Python without it).
install numba numba

export CARGO_TARGET_DIR="$cache/target"
if ! (cd "$here/peers-rs" && cargo build --release -q) >>"$log" 2>&1; then
    printf 'rust-peers\tfailed: cargo build in bench/peers-rs (see bench/.cache/install.log)\n' >> "$status"
fi
if ! (cd "$root" && cargo build --release -q -p noisefield --example bench_fields) >>"$log" 2>&1; then
    echo "peers.sh: noisefield's bench_fields example does not build (see $log)" >&2
    exit 1
fi
exec "$py" "$here/peers.py" --bin "$cache/target/release" --status "$status" "$@"
