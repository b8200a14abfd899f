#!/usr/bin/env bash
# Instructions per sample of whole grid fills, NEON (aarch64, under QEMU) against AVX2 (x86_64,
# under callgrind): docs/PERFORMANCE.md, "ARM (NEON), instruction counts". Not timings: QEMU's
# speed says nothing about an Arm core's.
#
# Both sides run examples/count_fill (WORKLOAD BACKEND REPS) with REPS = 1 and 2 and take the
# difference of the two whole-process counts divided by the samples, so the set-up and the
# first fill's one-time work cancel out.
#  * x86_64: `valgrind --tool=callgrind`, the "Collected" total of instructions executed.
#  * aarch64: Debian's qemu-user 7.2 is built with plugin support but ships no plugins (no
#    libinsn.so), so the count is QEMU's exec log with one guest instruction per translation
#    block: `-singlestep` (later QEMUs call it -one-insn-per-tb) makes every block one
#    instruction, `-d exec,nochain` logs a "Trace" line each time a block runs (nochain: blocks
#    are never chained, so none runs without passing the logger), and the lines are counted
#    from a pipe (`-D /dev/fd/3`), never written to disk. Exact: one line per executed
#    instruction.
# Needs what scripts/test-aarch64.sh needs (qemu-user, gcc-aarch64-linux-gnu, the rustup
# target) and valgrind. Release builds of the example for both targets (a few minutes each
# on 2 cores), then 3 to 10 minutes per single-octave workload on a busy 2-core machine, most of
# it the scalar column.
# QEMU's log runs at 10-20 million instructions a minute on 2 cores, so the scalar column of
# fbm8-simplex2d (8 octaves of about 420 scalar instructions per sample, 3 x 65536 samples over
# both runs) would take half an hour or more; SCALAR=0 leaves the scalar column out ("-").
# Usage: bash bench/arm_counts.sh [WORKLOAD ...]    (default: every workload of count_fill)
#        SCALAR=0 bash bench/arm_counts.sh fbm8-simplex2d
set -euo pipefail
cd "$(dirname "$0")/.."
target=aarch64-unknown-linux-gnu
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
dir=${CARGO_TARGET_DIR:-target}
nice -n 10 cargo build -q --release -p noisefield --example count_fill
nice -n 10 cargo build -q --release -p noisefield --example count_fill --target "$target"
x86="$dir/release/examples/count_fill"
arm="$dir/$target/release/examples/count_fill"

# Instructions executed by one run of the x86_64 binary (callgrind's total).
callgrind() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$x86" "$@" 2>&1 >/dev/null |
    sed -n 's/.*Collected : *\([0-9]*\).*/\1/p'
}
# Instructions executed by one run of the aarch64 binary (one exec-log line per instruction).
qemu_count() {
  { qemu-aarch64 -L /usr/aarch64-linux-gnu -singlestep -d exec,nochain -D /dev/fd/3 \
      "$arm" "$@" 3>&1 1>/dev/null 2>/dev/null; } | grep -c '^Trace'
}
per_sample() { # count-function workload backend samples
  local c1 c2
  c1=$("$1" "$2" "$3" 1)
  c2=$("$1" "$2" "$3" 2)
  awk -v a="$c1" -v b="$c2" -v n="$4" 'BEGIN { printf "%.1f", (b - a) / n }'
}

mapfile -t all < <("$x86" list)
want=("$@")
echo "| workload | samples | AVX2 (8 lanes), x86_64 | NEON (4 lanes), aarch64 | NEON / AVX2 | scalar, aarch64 |"
echo "| --- | ---: | ---: | ---: | ---: | ---: |"
for line in "${all[@]}"; do
  read -r w n <<<"$line"
  if [ ${#want[@]} -gt 0 ] && [[ ! " ${want[*]} " == *" $w "* ]]; then continue; fi
  avx2=$(per_sample callgrind "$w" avx2 "$n")
  neon=$(per_sample qemu_count "$w" neon "$n")
  scalar=-
  [ "${SCALAR:-1}" = 0 ] || scalar=$(per_sample qemu_count "$w" scalar "$n")
  ratio=$(awk -v a="$avx2" -v b="$neon" 'BEGIN { printf "%.2f", b / a }')
  echo "| $w | $n | $avx2 | $neon | $ratio | $scalar |"
done
