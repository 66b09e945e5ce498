#!/usr/bin/env bash
# Interrupted runs (issue: hardening). `ffibvs sim` and `ffibvs replay` are killed (SIGKILL, no
# chance to clean up) at several moments while they write. Checked after every kill:
#  - earlier outputs in other directories are byte for byte intact;
#  - nothing that looks complete is half-written: a run directory with summary.json holds a
#    runs.csv with every run, and every run_NNNN dataset directory (not *.partial) holds all its
#    files, each ending in a newline; a replay output with scores.json has every replay.csv;
#  - a --force rerun into a complete directory, killed, leaves it either complete or without
#    its completion marker (summary.json / scores.json), never the old marker over new files.
# Usage: interrupted_run_test.sh FFIBVS CONFIG WORKDIR
set -euo pipefail
ff=$1 cfg=$2 work=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
digest() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 sha1sum) ; }

dataset_files="meta.json ship_nav.csv uav_nav.csv detections.csv truth.csv commands.csv events.csv touchdown.json"
check_sim_dir() {  # DIR RUNS: invariants of a (possibly interrupted) sim output directory
  local d=$1 runs=$2
  [ -d "$d" ] || return 0
  if [ -f "$d/summary.json" ]; then
    [ -f "$d/runs.csv" ] || fail "$d: summary.json without runs.csv"
    local n; n=$(($(wc -l < "$d/runs.csv") - 1))
    [ "$n" -eq "$runs" ] || fail "$d: summary.json but runs.csv has $n of $runs runs"
    grep -q "\"runs\": $runs" "$d/summary.json" || fail "$d: summary.json is not for $runs runs"
  fi
  for r in "$d"/run_*; do
    [ -e "$r" ] || continue
    case "$r" in *.partial) continue ;; esac
    for f in $dataset_files; do
      [ -s "$r/$f" ] || fail "$r looks complete but has no $f"
      case "$f" in *.csv) [ "$(tail -c1 "$r/$f" | od -An -c | tr -d ' ')" = '\n' ] || fail "$r/$f: truncated" ;; esac
    done
  done
}
check_replay_dir() {  # DIR LOGS
  local d=$1 logs=$2
  [ -f "$d/scores.json" ] || return 0
  local n; n=$(find "$d" -name replay.csv | wc -l)
  [ "$n" -eq "$logs" ] || fail "$d: scores.json but $n of $logs replay.csv"
  [ -f "$d/batch.csv" ] || fail "$d: scores.json without batch.csv"
}
kill_after() {  # SECONDS CMD...: start CMD, SIGKILL it after SECONDS (if still running)
  local s=$1; shift
  "$@" >/dev/null 2>&1 & local pid=$!
  sleep "$s"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
}

runs=24 rec=12
# A complete run: the "earlier output" that must survive everything below.
"$ff" sim --config "$cfg" --runs $runs --seed 1 --record $rec --threads 1 --out "$work/done" >/dev/null 2>&1 \
  || fail "the reference sim run failed"
check_sim_dir "$work/done" $runs
[ -f "$work/done/summary.json" ] || fail "reference run has no summary.json"
before=$(digest "$work/done")

interrupted=0
for delay in 0.05 0.15 0.3 0.6 1.0 1.5; do
  kill_after "$delay" "$ff" sim --config "$cfg" --runs $runs --seed 7 --record $rec --threads 1 --out "$work/new_$delay"
  check_sim_dir "$work/new_$delay" $runs
  [ -f "$work/new_$delay/summary.json" ] || interrupted=$((interrupted + 1))
  # A --force rerun into a copy of the complete directory, with other seeds (other files).
  rm -rf "$work/forced"; cp -r "$work/done" "$work/forced"
  kill_after "$delay" "$ff" sim --config "$cfg" --runs $runs --seed 100 --record $rec --threads 1 --force --out "$work/forced"
  check_sim_dir "$work/forced" $runs
  if [ -f "$work/forced/summary.json" ] && ! grep -q '"seed": 100' "$work/forced/summary.json"; then
    # The old marker: then nothing may have been replaced yet (killed before it started).
    [ "$(digest "$work/forced")" = "$before" ] || fail "forced: the old summary.json survived over new files"
  fi
  [ "$(digest "$work/done")" = "$before" ] || fail "the earlier complete run changed"
done

# Replay: a batch of the recorded logs, killed while it writes.
logs=$(find "$work/done" -maxdepth 1 -name 'run_*' -type d | sort)
nlogs=$(echo "$logs" | wc -l)
# shellcheck disable=SC2086
"$ff" replay --log $logs --out "$work/replay_done" --quiet >/dev/null 2>&1 || fail "reference replay failed"
check_replay_dir "$work/replay_done" "$nlogs"
rbefore=$(digest "$work/replay_done")
for delay in 0.02 0.05 0.1 0.2 0.4; do
  # shellcheck disable=SC2086
  kill_after "$delay" "$ff" replay --log $logs --out "$work/replay_$delay" --quiet
  check_replay_dir "$work/replay_$delay" "$nlogs"
  rm -rf "$work/rforced"; cp -r "$work/replay_done" "$work/rforced"
  # shellcheck disable=SC2086
  kill_after "$delay" "$ff" replay --log $logs --out "$work/rforced" --force --quiet --ticks grid
  check_replay_dir "$work/rforced" "$nlogs"
  if [ -f "$work/rforced/scores.json" ] && cmp -s "$work/rforced/scores.json" "$work/replay_done/scores.json"; then
    [ "$(digest "$work/rforced")" = "$rbefore" ] || fail "rforced: the old scores.json survived over new files"
  fi
  [ "$(digest "$work/replay_done")" = "$rbefore" ] || fail "the earlier replay output changed"
  [ "$(digest "$work/done")" = "$before" ] || fail "the replayed logs changed"
done
echo "interrupted runs: all invariants held ($interrupted of 6 sim runs killed before completion)"
