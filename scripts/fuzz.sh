#!/usr/bin/env bash
# Fuzz smoke run: build the fuzz targets of fuzz/ on nightly Rust with libFuzzer's coverage
# instrumentation and run each one for a fixed number of executions. scripts/test.sh calls it;
# the long runs (cargo fuzz, AddressSanitizer, 10^6 executions and more) are in docs/FUZZING.md.
#
# Usage: bash scripts/fuzz.sh [-runs=N | SECONDS] [TARGET...]
#   -runs=N: N executions per target. Without an argument the smoke run: the counts below,
#   from the seeds alone (fuzz/seeds/TARGET, copied to a fresh corpus) with libFuzzer's
#   random seed fixed, so every run of it makes the same inputs and a pass or a failure
#   repeats on any machine. SECONDS, or -runs=N given: a longer run on fuzz/corpus/TARGET,
#   which grows from run to run (not in git), with a random libFuzzer seed.
#   Every target (recipe_json recipe_toml field_fill cli_args) unless some are named.
#
# It installs nightly itself (rustup toolchain install nightly --profile minimal) and skips,
# saying so, only where nightly cannot be installed. The targets are built with a plain
# `cargo +nightly build` and the flags cargo-fuzz passes, less AddressSanitizer and its one
# codegen unit: that needs no cargo-fuzz install and builds the crates in a fraction of the
# time (docs/FUZZING.md, Smoke run). Corpora grow in fuzz/corpus/, crashes land in
# fuzz/artifacts/TARGET/, logs in fuzz/target/smoke-TARGET.log.
set -euo pipefail
cd "$(dirname "$0")/.."

# Smoke-run executions per target: about 20 s each on the project's 2-core machine
# (docs/FUZZING.md, Smoke run, for the rates).
declare -A smoke_runs=([recipe_json]=400000 [recipe_toml]=300000 [field_fill]=150000 [cli_args]=15000)
limit=()
what=""
if [ $# -gt 0 ]; then
  case "$1" in
    -runs=*) limit=("$1"); what="${1#-runs=} runs"; shift ;;
    *[!0-9]*) ;;
    *) limit=(-max_total_time="$1"); what="$1 s"; shift ;;
  esac
fi
targets=(recipe_json recipe_toml field_fill cli_args)
[ $# -gt 0 ] && targets=("$@")

if ! command -v rustup >/dev/null 2>&1; then
  echo "fuzz smoke SKIPPED: no rustup to install nightly Rust with (the fuzz targets need nightly)"
  exit 0
fi
if ! rustup run nightly rustc --version >/dev/null 2>&1; then
  echo "installing nightly Rust (rustup toolchain install nightly --profile minimal)"
  if ! rustup toolchain install nightly --profile minimal; then
    echo "fuzz smoke SKIPPED: nightly Rust cannot be installed (the fuzz targets need nightly)"
    exit 0
  fi
fi

host="$(rustup run nightly rustc -vV | sed -n 's/^host: //p')"
# cargo-fuzz's flags (0.13): sanitizer coverage with comparison tracing for libFuzzer, the
# `fuzzing` cfg, debug assertions (overflow checks included) in the optimised build.
flags="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4"
flags+=" -Cllvm-args=-sanitizer-coverage-inline-8bit-counters"
flags+=" -Cllvm-args=-sanitizer-coverage-pc-table"
flags+=" -Cllvm-args=-sanitizer-coverage-trace-compares"
flags+=" -Cllvm-args=-sanitizer-coverage-stack-depth"
flags+=" -Cllvm-args=-simplifycfg-branch-fold-threshold=0"
flags+=" --cfg fuzzing -Cdebug-assertions"
dir=fuzz/target/smoke
start=$(date +%s)
# `--target` keeps the instrumentation out of build scripts and proc macros.
RUSTFLAGS="$flags" CARGO_TARGET_DIR="$dir" cargo +nightly build -q --release \
  --manifest-path fuzz/Cargo.toml --target "$host" --bins
echo "built the fuzz targets in $(($(date +%s) - start)) s"

bin="$dir/$host/release"
failed=()
for t in "${targets[@]}"; do
  mkdir -p "fuzz/artifacts/$t"
  if [ ${#limit[@]} -eq 0 ]; then
    # The smoke run: a fresh corpus of the seeds, a fixed libFuzzer seed, a fixed count.
    corpus="$dir/corpus-$t"
    rm -rf "$corpus" && mkdir -p "$corpus"
    [ -d "fuzz/seeds/$t" ] && cp fuzz/seeds/"$t"/* "$corpus"/
    inputs=("$corpus")
    opts=(-runs="${smoke_runs[$t]}" -seed=1)
    run_what="${smoke_runs[$t]} runs, seed 1"
  else
    mkdir -p "fuzz/corpus/$t"
    inputs=("fuzz/corpus/$t")
    [ -d "fuzz/seeds/$t" ] && inputs+=("fuzz/seeds/$t")
    opts=("${limit[@]}")
    run_what="$what"
  fi
  opts+=(-timeout=20 -print_final_stats=1 -artifact_prefix="fuzz/artifacts/$t/")
  [ -f "fuzz/dict/$t.dict" ] && opts+=(-dict="fuzz/dict/$t.dict")
  log="fuzz/target/smoke-$t.log"
  if "$bin/$t" "${opts[@]}" "${inputs[@]}" >"$log" 2>&1; then
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
    cov=$(grep -o 'cov: [0-9]* ft: [0-9]* corp: [0-9]*' "$log" | tail -1)
    echo "$t ($run_what): $runs runs, $rate exec/s, $cov inputs, no crash"
  else
    echo "$t: FAILED (log: $log; the input is in fuzz/artifacts/$t/):"
    tail -n 60 "$log"
    failed+=("$t")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz smoke: ${failed[*]} failed; reproduce with $bin/TARGET fuzz/artifacts/TARGET/crash-..."
  exit 1
fi
