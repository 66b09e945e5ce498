#!/usr/bin/env bash
# `ffibvs sim --shard K/N` + `ffibvs merge` through the binary equal a plain `ffibvs sim`:
# runs.csv and the recorded datasets byte for byte, summary.json but for its machine fields
# (wall_seconds, realtime_factor, threads); shards given out of order; bad --shard values and
# bad shard sets refused with exit code 2, naming the option or the shard.
# The same for `ffibvs faults --shard` (three fault configs): faults.json and faults.md byte for
# byte, exit code 1 (a violated rate at 7 runs) in both.
# Usage: shard_merge_test.sh FFIBVS CONFIG FAULTS_DIR WORKDIR
set -euo pipefail
ff=$1 cfg=$2 faults=$3 work=$4
rm -rf "$work"; mkdir -p "$work"
common=(--config "$cfg" --runs 9 --record 4)
"$ff" sim "${common[@]}" --seed 11 --threads 2 --out "$work/plain" >/dev/null 2>&1
for k in 2 0 1; do
  "$ff" sim "${common[@]}" --seed 11 --threads 1 --shard $k/3 --out "$work/s$k" >/dev/null 2>&1
done
"$ff" merge "$work/s1" "$work/s2" "$work/s0" --out "$work/merged" >/dev/null
cmp "$work/plain/runs.csv" "$work/merged/runs.csv"
for r in run_0000 run_0001 run_0002 run_0003; do
  diff -r "$work/plain/$r" "$work/merged/$r"
done
test ! -e "$work/merged/run_0004"
strip() { grep -v -E '"(wall_seconds|realtime_factor|threads)"' "$1"; }
diff <(strip "$work/plain/summary.json") <(strip "$work/merged/summary.json")

# Refusals: exit 2 and a message naming the option or the shard.
expect2() {  # expect2 PATTERN CMD...: exit code 2 and PATTERN in stderr
  local pat=$1; shift
  local rc=0
  "$@" >"$work/out.txt" 2>"$work/err.txt" || rc=$?
  if [ $rc -ne 2 ] || ! grep -q -E -- "$pat" "$work/err.txt"; then
    echo "expected exit 2 and /$pat/ from: $*; got $rc:"; cat "$work/err.txt" "$work/out.txt"; exit 1
  fi
}
expect2 "--shard 3/2: K must be in 0..N-1" "$ff" sim "${common[@]}" --seed 11 --shard 3/2 --out "$work/bad1"
expect2 "--shard 0/0: N must be at least 1" "$ff" sim "${common[@]}" --seed 11 --shard 0/0 --out "$work/bad2"
expect2 "--shard a/b: expected K/N" "$ff" sim "${common[@]}" --seed 11 --shard a/b --out "$work/bad3"
expect2 "--shard 0/10: N = 10 shards for --runs 9" "$ff" sim "${common[@]}" --seed 11 --shard 0/10 --out "$work/bad4"
expect2 "--min-success with --shard" "$ff" sim "${common[@]}" --seed 11 --shard 0/3 --min-success 0.5 --out "$work/bad4b"
expect2 "1 of 3 shards missing \(K = 1\)" "$ff" merge "$work/s0" "$work/s2" --out "$work/bad5"
expect2 "s0: duplicated shard 0/3" "$ff" merge "$work/s0" "$work/s1" "$work/s2" "$work/s0" --out "$work/bad6"
"$ff" sim "${common[@]}" --seed 12 --shard 1/3 --out "$work/other_seed" >/dev/null 2>&1
expect2 "other_seed: mismatched shard.*seed 12 vs 11" "$ff" merge "$work/s0" "$work/other_seed" "$work/s2" --out "$work/bad7"
cp -r "$work/s1" "$work/s1_partial"; rm "$work/s1_partial/shard.json"
expect2 "s1_partial: partial shard: no shard.json" "$ff" merge "$work/s0" "$work/s1_partial" "$work/s2" --out "$work/bad8"
# A shard killed (SIGKILL) while it writes its datasets is partial: refused.
"$ff" sim --config "$cfg" --runs 30 --record 30 --seed 11 --threads 1 --shard 0/1 --out "$work/killed" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 200); do [ -e "$work/killed/.ffibvs-sim.manifest" ] && break; sleep 0.05; done
kill -9 $pid 2>/dev/null || true; wait $pid 2>/dev/null || true
test -e "$work/killed/.ffibvs-sim.manifest"
if [ -e "$work/killed/shard.json" ]; then  # the ~1 s window was missed (a very loaded machine)
  echo "note: the shard finished before the kill; partial-shard case not exercised"
else
  expect2 "killed: partial shard" "$ff" merge "$work/killed" --out "$work/bad10"
fi
expect2 "is the shard directory" "$ff" merge "$work/s0" "$work/s1" "$work/s2" --out "$work/s1" --force
test -e "$work/s1/shard.json"

# ffibvs faults: 3 shards merged equal one ffibvs faults.
fargs=(--config "$faults/camera_lost_6s.toml" --config "$faults/nan_ship_gps.toml"
       --config "$faults/nan_camera_corner.toml" --runs 7 --seed 3 --per-run --threads 1)
rc1=0; "$ff" faults "${fargs[@]}" --out "$work/f_one" >/dev/null 2>&1 || rc1=$?
for k in 0 1 2; do "$ff" faults "${fargs[@]}" --shard $k/3 --out "$work/f_s$k" >/dev/null 2>&1; done
rc2=0; "$ff" merge "$work/f_s2" "$work/f_s0" "$work/f_s1" --out "$work/f_merged" >/dev/null 2>&1 || rc2=$?
cmp "$work/f_one/faults.json" "$work/f_merged/faults.json"
cmp "$work/f_one/faults.md" "$work/f_merged/faults.md"
[ "$rc1" -eq "$rc2" ] || { echo "faults exit $rc1, merge exit $rc2"; exit 1; }
expect2 "f_s1: mismatched shard.*verb faults vs sim" "$ff" merge "$work/s0" "$work/f_s1" --out "$work/bad9"
echo "shards: merged 3 shards equal one ffibvs sim and one ffibvs faults; bad shards refused"
