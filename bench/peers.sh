#!/usr/bin/env bash
# Side-by-side benchmark of noisefield and its peers (see bench/README.md).
#
#   bash bench/peers.sh [--quick] [--runs N] [--avx2] [WORKLOAD...]
#
# --avx2 holds every library to 256-bit SIMD on a machine with AVX-512: noisefield by
# NOISEFIELD_AVX512=0, FastNoiseSIMD by a second pyfastnoisesimd built from its PyPI source with
# `setup.py build --with-avx512=no` (bench/.cache/fns-avx2); simdnoise has no AVX-512 code and
# the other peers are scalar.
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

avx2=0
for a in "$@"; do [ "$a" = "--avx2" ] && avx2=1; done
if [ "$avx2" = 1 ]; then
    export NOISEFIELD_AVX512=0
    fns="$cache/fns-avx2"
    if [ ! -d "$fns/pyfastnoisesimd" ]; then
        src="$cache/fns-src"
        rm -rf "$src" && mkdir -p "$src"
        if "$py" -m pip download -q --no-deps --no-binary :all: -d "$src" pyfastnoisesimd >>"$log" 2>&1 \
            && tar -xzf "$src"/pyfastnoisesimd-*.tar.gz -C "$src" \
            && (cd "$src"/pyfastnoisesimd-*/ && "$py" setup.py -q build --with-avx512=no \
                bdist_wheel -d "$src/wheel") >>"$log" 2>&1 \
            && "$py" -m pip install -q --no-deps --target "$fns" "$src"/wheel/*.whl >>"$log" 2>&1; then
            printf 'pyfastnoisesimd-avx2\tok\n' >> "$status"
        else
            rm -rf "$fns"
            printf 'pyfastnoisesimd-avx2\tfailed: its build without AVX-512 (see bench/.cache/install.log)\n' >> "$status"
        fi
    else
        printf 'pyfastnoisesimd-avx2\tok\n' >> "$status"
    fi
fi

export CARGO_TARGET_DIR="$cache/target"
if ! (cd "$here/peers-rs" && cargo build --release -q) >>"$log" 2>&1; then
    printf 'rust-peers\tfailed: cargo build in bench/peers-rs (see bench/.cache/install.log)\n' >> "$status"
fi
if ! (cd "$root" && cargo build --release -q -p noisefield --example bench_fields) >>"$log" 2>&1; then
    echo "peers.sh: noisefield's bench_fields example does not build (see $log)" >&2
    exit 1
fi
exec "$py" "$here/peers.py" --bin "$cache/target/release" --status "$status" "$@"
