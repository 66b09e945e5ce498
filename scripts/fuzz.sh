#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ with clang (-fsanitize=fuzzer,address,undefined) in
# build-fuzz/ and runs each one for FUZZ_SECONDS, then writes a summary to reports/fuzz.md
# (executions, crashes, corpus size). docs/hardening.md explains the harnesses and the results.
#
# Environment:
#   FUZZ_SECONDS    seconds per harness (default 600)
#   FUZZ_HARNESSES  space-separated harness names (default: every fuzz/fuzz_<name>.cpp)
#   FUZZ_PARALLEL   harnesses run at the same time (default 2)
#   FUZZ_MAX_LEN    libFuzzer -max_len (default 8192)
#   FUZZ_ARGS       extra libFuzzer arguments (fuzz/fuzz.dict is always passed as -dict)
#   BUILD_DIR       build directory (default build-fuzz; never build/)
#   REPORT          summary file (default reports/fuzz.md)
#   NICE            nice level of the build and the fuzzers (default 10); the build uses -j1
#   SKIP_BUILD=1    run the already built fuzzers
# The corpus each run grows lives in $BUILD_DIR/fuzz-run/<name>/corpus (seeded from
# fuzz/corpus/<name>, which is not modified); crashing inputs in $BUILD_DIR/fuzz-run/<name>/artifacts.
# Exit code: 0 when no harness found anything, 1 otherwise.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

BUILD_DIR=${BUILD_DIR:-build-fuzz}
FUZZ_SECONDS=${FUZZ_SECONDS:-600}
FUZZ_PARALLEL=${FUZZ_PARALLEL:-2}
FUZZ_MAX_LEN=${FUZZ_MAX_LEN:-8192}
REPORT=${REPORT:-reports/fuzz.md}
NICE=${NICE:-10}
if [ "$(basename "$BUILD_DIR")" = build ]; then
  echo "fuzz: refusing to use build/ (the normal build); pick another BUILD_DIR" >&2
  exit 2
fi
if [ -z "${FUZZ_HARNESSES:-}" ]; then
  FUZZ_HARNESSES=$(for f in fuzz/fuzz_*.cpp; do n=$(basename "$f" .cpp); echo -n "${n#fuzz_} "; done)
fi

# --- clang and the libFuzzer runtime (libclang-rt-14-dev), through scripts/install-deps.sh ----
if [ "${SKIP_BUILD:-0}" != 1 ]; then
  bash scripts/install-deps.sh clang libclang-rt-14-dev

  # -O1 -g with assertions on (no NDEBUG): Eigen's and csv.h's asserts are checks too.
  nice -n "$NICE" cmake -S . -B "$BUILD_DIR" -G Ninja \
    -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DFFIBVS_BUILD_FUZZ=ON -DFFIBVS_BUILD_TESTS=OFF -DFFIBVS_BUILD_BENCH=OFF >/dev/null
  targets=()
  for h in $FUZZ_HARNESSES; do targets+=("fuzz_$h"); done
  b0=$(date +%s)
  nice -n "$NICE" cmake --build "$BUILD_DIR" -j 1 --target "${targets[@]}"
  echo "fuzz: build took $(( $(date +%s) - b0 )) s"
fi

# --- run -------------------------------------------------------------------------------------
run_root="$BUILD_DIR/fuzz-run"
mkdir -p "$run_root"
run_one() {
  local h=$1 dir="$run_root/$1"
  rm -rf "$dir"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  local t0 t1
  t0=$(date +%s)
  # First directory: the growing corpus (written); second: the committed seeds (read only).
  local dict=()
  [ -f fuzz/fuzz.dict ] && dict=(-dict=fuzz/fuzz.dict)
  set +e
  # shellcheck disable=SC2086
  ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1} \
  UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:abort_on_error=1:print_stacktrace=1} \
    nice -n "$NICE" "$BUILD_DIR/bin/fuzz_$h" -max_total_time="$FUZZ_SECONDS" -timeout=10 \
      -rss_limit_mb=2560 -max_len="$FUZZ_MAX_LEN" -print_final_stats=1 \
      -artifact_prefix="$dir/artifacts/" "${dict[@]}" ${FUZZ_ARGS:-} "$dir/corpus" "fuzz/corpus/$h" \
      >"$dir/log.txt" 2>&1
  echo $? >"$dir/exit_code"
  set -e
  t1=$(date +%s)
  echo $((t1 - t0)) >"$dir/seconds"
  echo "fuzz: $h done after $((t1 - t0)) s (exit $(cat "$dir/exit_code"))"
}

echo "fuzz: harnesses: $FUZZ_HARNESSES; $FUZZ_SECONDS s each, $FUZZ_PARALLEL at a time"
running=0
for h in $FUZZ_HARNESSES; do
  if [ ! -x "$BUILD_DIR/bin/fuzz_$h" ]; then
    echo "fuzz: $BUILD_DIR/bin/fuzz_$h missing" >&2
    exit 2
  fi
  run_one "$h" &
  running=$((running + 1))
  if [ "$running" -ge "$FUZZ_PARALLEL" ]; then
    wait -n
    running=$((running - 1))
  fi
done
wait

# --- summary ---------------------------------------------------------------------------------
stat() { grep -o "stat::$2: *[0-9]*" "$1" | tail -1 | grep -o '[0-9]*$' || echo "?"; }
found=0
mkdir -p "$(dirname "$REPORT")"
{
  echo "# Fuzzing summary"
  echo
  echo "Written by \`scripts/fuzz.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC') (commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')$(git diff --quiet 2>/dev/null || echo ', uncommitted changes')),"
  echo "$(clang++ --version | head -1), libFuzzer with ASan + UBSan, \`FUZZ_SECONDS=$FUZZ_SECONDS\`, $FUZZ_PARALLEL harnesses at a time"
  echo "on $(nproc) cores (nice $NICE), \`-max_len=$FUZZ_MAX_LEN -timeout=10 -rss_limit_mb=2560 -dict=fuzz/fuzz.dict\`. docs/hardening.md explains the harnesses."
  echo
  echo "| harness | time [s] | executions | exec/s | crashes / timeouts / OOMs | seed files | corpus at end (files, bytes) | coverage (cov / ft) |"
  echo "|---|---:|---:|---:|---|---:|---|---|"
  for h in $FUZZ_HARNESSES; do
    d="$run_root/$h"
    log="$d/log.txt"
    execs=$(stat "$log" number_of_executed_units)
    rate=$(stat "$log" average_exec_per_sec)
    crashes=$(find "$d/artifacts" -name 'crash-*' -o -name 'leak-*' -o -name 'deadly-*' 2>/dev/null | wc -l)
    timeouts=$(find "$d/artifacts" -name 'timeout-*' 2>/dev/null | wc -l)
    ooms=$(find "$d/artifacts" -name 'oom-*' 2>/dev/null | wc -l)
    seeds=$(find "fuzz/corpus/$h" -type f | wc -l)
    cfiles=$(find "$d/corpus" -type f | wc -l)
    cbytes=$(find "$d/corpus" -type f -printf '%s\n' | awk '{s+=$1} END {print s+0}')
    cov=$(grep -E '^#[0-9]+' "$log" | grep -o 'cov: [0-9]* ft: [0-9]*' | tail -1 | sed 's/cov: //; s/ ft: / \/ /')
    [ "$((crashes + timeouts + ooms))" -eq 0 ] || found=1
    [ "$(cat "$d/exit_code")" = 0 ] || found=1
    echo "| \`$h\` | $(cat "$d/seconds") | $execs | $rate | $crashes / $timeouts / $ooms | $seeds | $cfiles + seeds, $cbytes | ${cov:-?} |"
  done
  echo
  if [ "$found" = 0 ]; then
    echo "No crash, timeout, OOM or sanitizer report."
  else
    echo "Findings (inputs under \`$run_root/<harness>/artifacts/\`):"
    echo
    for h in $FUZZ_HARNESSES; do
      d="$run_root/$h"
      for a in "$d"/artifacts/*; do
        [ -e "$a" ] || continue
        echo "- \`$h\`: \`$(basename "$a")\`: $(grep -m1 -E 'ERROR: |runtime error|contract violation|invariant broken' "$d/log.txt" | sed 's/`/'"'"'/g' | cut -c1-200)"
      done
    done
  fi
} >"$REPORT"
cat "$REPORT"
exit $found
