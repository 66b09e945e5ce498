#!/usr/bin/env bash
# Runs every Google Benchmark of ffibvs and writes reports/bench.md: each figure beside a
# baseline measured in the same run, with the machine (CPU, cores, load) recorded.
# Usage: bash scripts/bench.sh [OUT.md]    (default reports/bench.md; raw JSON beside it in
#        build/bench-json/). Environment: BUILD_DIR (default build), JOBS, PYTHON (default python3;
#        only the standard library is used), BENCH_SKIP_BUILD=1 to use an existing build.
# Takes about 3 minutes on 2 idle cores (1000 landings twice, ~210 rendered frames per detector).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
BUILD_DIR=${BUILD_DIR:-build}
OUT=${1:-reports/bench.md}
PY=${PYTHON:-python3}
if [ "${BENCH_SKIP_BUILD:-0}" != 1 ]; then
  CMAKE_ARGS="${CMAKE_ARGS:-} -DFFIBVS_BUILD_BENCH=ON" bash scripts/build.sh
  cmake --build "$BUILD_DIR" -j "${JOBS:-$(nproc 2>/dev/null || echo 2)}" --target benchmarks
fi
bin="$BUILD_DIR/bin"
json="$BUILD_DIR/bench-json"
mkdir -p "$json"
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
run() {  # run NAME [ARGS...]: one benchmark binary, JSON into $json/NAME.json
  local name=$1; shift
  echo "bench: $name $*" >&2
  "$bin/$name" --benchmark_format=console --benchmark_out_format=json \
    --benchmark_out="$json/$name.json.partial" "$@" >&2
  mv "$json/$name.json.partial" "$json/$name.json"
}
run bench_estimation --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
run bench_ibvs --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
run bench_replay --benchmark_filter='CsvReader|Naive|ReadDataset|ReplayInMemory|ReplayEndToEnd'
run bench_sim
run bench_vision --benchmark_filter='DetectDefaults/1|DetectFast/threads:1/stage:2'
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
"$PY" scripts/bench_report.py --json-dir "$json" --out "$OUT" \
  --load-before "$load_before" --load-after "$load_after" \
  --commit "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet 2>/dev/null || echo '+dirty')"
echo "bench: wrote $OUT" >&2
