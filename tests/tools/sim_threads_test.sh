#!/usr/bin/env bash
# `ffibvs sim` gives the same results for any --threads: runs.csv, the recorded datasets and
# summary.json (its timing fields aside) are byte for byte identical with 1 and 2 threads.
# Usage: sim_threads_test.sh FFIBVS CONFIG WORKDIR
set -euo pipefail
ff=$1 cfg=$2 work=$3
rm -rf "$work"; mkdir -p "$work"
for k in 1 2; do
  "$ff" sim --config "$cfg" --runs 8 --seed 5 --record 2 --threads $k --out "$work/t$k" >/dev/null 2>&1
done
cmp "$work/t1/runs.csv" "$work/t2/runs.csv"
for r in run_0000 run_0001; do
  for f in "$work/t1/$r"/*; do cmp "$f" "$work/t2/$r/$(basename "$f")"; done
done
strip() { grep -v -E '"(wall_seconds|realtime_factor|threads)"' "$1"; }
diff <(strip "$work/t1/summary.json") <(strip "$work/t2/summary.json")
echo "sim: identical results for 1 and 2 threads"
