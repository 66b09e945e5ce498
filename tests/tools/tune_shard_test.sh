#!/usr/bin/env bash
# The held-out validation of `ffibvs tune` in shards, through the binary: one real tuning (two
# scenarios, 1 Ceres iteration), then `tune --validate-only DIR/tuned.toml` whole and in 3 shards
# (run out of order), merged in shuffled order: heldout.json's `heldout` equals the tuning's
# report.json `heldout` in every key but wall_seconds (statistics, costs, per scenario). Refused
# with exit 2, naming the option, key, shard or file: --shard without --validate-only, N > R, a
# shard of another tuned config, a tuned config edited after the shards, --min-success, --threads
# without --validate-only.
# Usage: tune_shard_test.sh FFIBVS SOURCE_DIR WORKDIR
set -euo pipefail
ff=$1 src=$2 work=$3
rm -rf "$work"; mkdir -p "$work"
cd "$work"
cat > tune.toml <<EOT
[tune]
config = "$src/tests/data/calm.toml"
threads = 2
[tune.closed_loop]
scenarios = ["$src/tests/data/calm.toml", "$src/configs/paper_ss4.toml"]
train_runs = 2
heldout_seed = 1001
heldout_runs = 5
max_iterations = 1
[[tune.closed_loop.params]]
key = "ibvs.k_per_px"
lower = 0.001
upper = 0.1
EOT
t0=$(date +%s.%N)
"$ff" tune --config tune.toml --out full >/dev/null 2>&1
t1=$(date +%s.%N)
"$ff" tune --config tune.toml --validate-only full/tuned.toml --out whole >/dev/null 2>&1
t2=$(date +%s.%N)
for k in 2 0 1; do
  "$ff" tune --config tune.toml --validate-only full/tuned.toml --shard $k/3 --threads 1 --out s$k >/dev/null 2>&1
done
t3=$(date +%s.%N)
"$ff" merge s1 s2 s0 --out merged >/dev/null
t4=$(date +%s.%N)
test -f s0/shard.json && test -f s0/heldout_tuned_001.outcomes.csv
heldout() { jq -S 'del(.heldout.wall_seconds) | .heldout' "$1"; }
diff <(heldout full/report.json) <(heldout merged/heldout.json)
diff <(heldout full/report.json) <(heldout whole/heldout.json)
test "$(jq '.heldout.tuned.runs' merged/heldout.json)" = 10
test "$(jq '.threads' merged/heldout.json)" = 1  # every shard ran --threads 1 (the whole: 2)
test "$(jq '.heldout.tuned.per_scenario | length' merged/heldout.json)" = 2
# The tuned stack is not the defaults' (a swapped or ignored tuned config would be seen).
test "$(jq '.heldout.tuned.cost == .heldout.defaults.cost' merged/heldout.json)" = false

expect2() {  # expect2 PATTERN CMD...: exit code 2 and PATTERN in stderr
  local pat=$1; shift
  local rc=0
  "$@" >out.txt 2>err.txt || rc=$?
  if [ $rc -ne 2 ] || ! grep -q -F -- "$pat" err.txt; then
    echo "expected exit 2 and '$pat' from: $*; got $rc:"; cat err.txt out.txt; exit 1
  fi
}
expect2 "--shard 0/2: only the held-out validation is sharded" "$ff" tune --config tune.toml --shard 0/2 --out bad1
expect2 "--threads 1: only with --validate-only" "$ff" tune --config tune.toml --threads 1 --out bad1b
expect2 "--shard 0/6: N = 6 shards for --runs 5" \
  "$ff" tune --config tune.toml --validate-only full/tuned.toml --shard 0/6 --out bad2
expect2 "--min-success: not for tune validation shards" "$ff" merge s0 s1 s2 --min-success 0.5 --out bad3
# Shard 1 of another tuned config.
sed 's/^k_per_px = .*/k_per_px = 0.01/' full/tuned.toml > other.toml
grep -q '^k_per_px = 0.01' other.toml
"$ff" tune --config tune.toml --validate-only other.toml --shard 1/3 --out o1 >/dev/null 2>&1
expect2 "o1: mismatched shard: it does not belong with s0: tuned config other.toml vs full/tuned.toml" \
  "$ff" merge s0 o1 s2 --out bad4
# The tuned config edited after the shards ran.
cp full/tuned.toml tuned.bak
echo "# edited" >> full/tuned.toml
expect2 "full/tuned.toml: changed since the shards ran" "$ff" merge s0 s1 s2 --out bad5
cp tuned.bak full/tuned.toml
"$ff" merge s0 s1 s2 --out merged2 >/dev/null
diff <(heldout merged/heldout.json) <(heldout merged2/heldout.json)
printf 'timings: tune %.2f s, validate-only %.2f s, 3 shards %.2f s, merge %.2f s\n' \
  "$(echo "$t1 - $t0" | bc)" "$(echo "$t2 - $t1" | bc)" "$(echo "$t3 - $t2" | bc)" "$(echo "$t4 - $t3" | bc)"
echo "merged 3 tune validation shards equal one ffibvs tune's heldout section"
