#!/usr/bin/env bash
# The core's backend tests on aarch64, where `Backend::available()` is [Scalar, Neon]: tests/simd.rs
# (every lane primitive and kernel), tests/backends.rs (whole fields on random grids and points)
# and tests/vectors.rs (the spec vectors, through `Backend::detect`, i.e. NEON), compiled for
# aarch64-unknown-linux-gnu and run under QEMU user mode; then the vectors once more with
# NOISEFIELD_FORCE_SCALAR=1 (the aarch64 scalar reference against the vectors x86_64 wrote; the
# same binary, no rebuild). Called by scripts/test.sh.
#
# Needs `qemu-aarch64` (Debian: qemu-user), `aarch64-linux-gnu-gcc` (gcc-aarch64-linux-gnu, the
# linker and the aarch64 glibc QEMU loads from /usr/aarch64-linux-gnu) and the rustup target.
# With CI=true missing pieces are installed (apt-get through sudo where not root, rustup target
# add); otherwise the script says what is missing and skips.
# The linker and the runner are set here in the environment, not in a .cargo/config.toml that
# would change every build. Cross builds go to target/aarch64-unknown-linux-gnu (the workspace's
# test profile; the build scripts and proc macros are the host's, shared with native builds).
# Usage: bash scripts/test-aarch64.sh [cargo test arguments, e.g. -- --nocapture]
set -euo pipefail
cd "$(dirname "$0")/.."
target=aarch64-unknown-linux-gnu

packages=()
command -v qemu-aarch64 >/dev/null || packages+=(qemu-user)
command -v aarch64-linux-gnu-gcc >/dev/null || packages+=(gcc-aarch64-linux-gnu)
have_target() { rustup target list --installed 2>/dev/null | grep -qx "$target"; }

if [ "${CI:-}" = true ]; then
  if [ ${#packages[@]} -gt 0 ]; then
    sudo=()
    [ "$(id -u)" -eq 0 ] || sudo=(sudo)
    echo "== aarch64: installing ${packages[*]}"
    export DEBIAN_FRONTEND=noninteractive
    "${sudo[@]}" apt-get install -y -qq "${packages[@]}" ||
      { "${sudo[@]}" apt-get update -qq && "${sudo[@]}" apt-get install -y -qq "${packages[@]}"; }
  fi
  have_target || rustup target add "$target"
else
  missing=("${packages[@]}")
  have_target || missing+=("rustup target $target")
  if [ ${#missing[@]} -gt 0 ]; then
    echo "== aarch64 (NEON) tests SKIPPED: missing ${missing[*]}."
    echo "   Install: apt-get install qemu-user gcc-aarch64-linux-gnu; rustup target add $target"
    echo "   (with CI=true this script installs them itself)"
    exit 0
  fi
fi

export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="qemu-aarch64 -L /usr/aarch64-linux-gnu"
tests=(--test simd --test backends --test vectors)
nice -n 10 cargo test -p noisefield --target "$target" "${tests[@]}" "$@"
echo "== aarch64: the vectors on the scalar reference (NOISEFIELD_FORCE_SCALAR=1)"
NOISEFIELD_FORCE_SCALAR=1 nice -n 10 cargo test -p noisefield --target "$target" --test vectors "$@"
