#!/usr/bin/env bash
# A real single-node Slurm cluster on this machine, for the tests (docs/cluster.md, "Self-test").
#
#   bash scripts/slurm_selftest.sh [FFIBVS_BIN] [WORK_DIR]
#
# Starts munged (its own key and socket), slurmctld and slurmd on localhost from a minimal
# slurm.conf written into WORK_DIR (default: a fresh temporary directory), submits a 4-task job
# array of `ffibvs sim --shard K/4` and a `ffibvs merge` job that depends on it (afterok), waits,
# and checks the merged output against one local `ffibvs sim` of the same runs: runs.csv byte for
# byte, summary.json equal except the machine fields (docs/cluster.md). Then it submits the
# scripts `ffibvs sweep --slurm` writes for tests/data/sweep_selftest.toml (2 cells x 2 shards)
# and checks sweep.csv and every cell's runs.csv against a local `ffibvs sweep`. Then it stops every daemon
# it started (also on failure or Ctrl-C). If a daemon does not come up, or a job fails, it exits 1
# with the daemons' logs: it never skips. The packages come from scripts/install-deps.sh
# (slurm-wlm, munge). Environment: FFIBVS_SELFTEST_CONFIG (default configs/paper_ss4.toml),
# FFIBVS_SELFTEST_RUNS (default 200), FFIBVS_SELFTEST_SHARDS (default 4), FFIBVS_SELFTEST_TIMEOUT_S
# (default 240). It prints the wall time and landings/s of the Slurm campaign and of the local run.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
ffibvs=$(realpath "${1:-$here/build/bin/ffibvs}")
work=${2:-}
config=$(realpath "${FFIBVS_SELFTEST_CONFIG:-$here/configs/paper_ss4.toml}")
runs=${FFIBVS_SELFTEST_RUNS:-200}
seed=9000
shards=${FFIBVS_SELFTEST_SHARDS:-4}
timeout_s=${FFIBVS_SELFTEST_TIMEOUT_S:-240}
python=/usr/bin/python3

say() { echo "slurm_selftest: $*"; }
fail() { echo "slurm_selftest: FAILED: $*" >&2; dump_logs; exit 1; }
dump_logs() {
  [ -n "${work:-}" ] || return 0
  for f in "$work"/log/*.log "$work"/log/*.out "$work"/log/*.err; do
    [ -s "$f" ] || continue
    echo "----- $f (last 40 lines) -----" >&2
    tail -n 40 "$f" >&2
  done
}

[ -x "$ffibvs" ] || { echo "slurm_selftest: no ffibvs binary at $ffibvs (build first: scripts/build.sh)" >&2; exit 1; }
for b in munged munge slurmctld slurmd sbatch squeue scontrol sinfo; do
  command -v "$b" >/dev/null 2>&1 || {
    echo "slurm_selftest: $b not found: install slurm-wlm and munge (bash scripts/install-deps.sh)" >&2; exit 1; }
done

if [ -z "$work" ]; then work=$(mktemp -d "${TMPDIR:-/tmp}/ffibvs-slurm.XXXXXX"); fi
mkdir -p "$work"
work=$(realpath "$work")
rm -rf "$work/munge" "$work/state" "$work/spool" "$work/log" "$work/shards" "$work/merged" "$work/local"
mkdir -p "$work/munge" "$work/state" "$work/spool" "$work/log" "$work/shards"
chmod 700 "$work/munge"

# Ports of our own (derived from the PID, so two self-tests or a system Slurm do not collide).
base_port=$((20000 + ($$ % 2000) * 2))
ctld_port=$base_port
slurmd_port=$((base_port + 1))
node=$(hostname -s)
user=$(id -un)
export SLURM_CONF="$work/slurm.conf"
started_munge=0 started_ctld=0 started_slurmd=0

cleanup() {
  set +e
  if [ $started_ctld = 1 ] || [ $started_slurmd = 1 ]; then
    scontrol shutdown >/dev/null 2>&1
    for i in $(seq 1 50); do
      alive=0
      for p in "$work/slurmctld.pid" "$work/slurmd.pid"; do
        [ -s "$p" ] && kill -0 "$(cat "$p")" 2>/dev/null && alive=1
      done
      [ $alive = 0 ] && break
      sleep 0.2
    done
    for p in "$work/slurmctld.pid" "$work/slurmd.pid"; do
      [ -s "$p" ] && kill -9 "$(cat "$p")" 2>/dev/null
    done
  fi
  if [ $started_munge = 1 ]; then
    munged -s --socket="$work/munge/socket" >/dev/null 2>&1 || { [ -s "$work/munge/munged.pid" ] && kill "$(cat "$work/munge/munged.pid")"; }
  fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- munge: a key and socket of our own -------------------------------------------------------
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --force --socket="$work/munge/socket" --key-file="$work/munge/munge.key" \
  --log-file="$work/log/munged.log" --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/seed" \
  || fail "munged did not start"
started_munge=1
munge -S "$work/munge/socket" -n | unmunge -S "$work/munge/socket" >/dev/null || fail "munge credential round trip"

# --- slurm.conf: one node (this machine, its real hardware from slurmd -C), one partition -------
hw=$(slurmd -C | head -n 1 | sed -e "s/^NodeName=[^ ]*//")
cat >"$SLURM_CONF" <<EOF
# Written by scripts/slurm_selftest.sh: a single-node cluster on localhost (docs/cluster.md).
ClusterName=ffibvs-selftest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 $hw State=UNKNOWN
PartitionName=selftest Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
started_ctld=1
slurmd -f "$SLURM_CONF" -N "$node" || fail "slurmd did not start"
started_slurmd=1
for i in $(seq 1 60); do
  state=$(sinfo -h -N -o "%T" 2>/dev/null | head -n 1 || true)
  case "$state" in idle*|mixed*|allocated*) break ;; esac
  sleep 0.5
done
case "$state" in idle*|mixed*|allocated*) ;; *) fail "the node did not come up (state '${state:-none}')" ;; esac
say "cluster up: node $node ($state), ports $ctld_port/$slurmd_port, work dir $work"

# --- the campaign: 4 shards as a job array, the merge as a dependent job ------------------------
cat >"$work/shard.sbatch" <<EOF
#!/bin/bash
#SBATCH --job-name=ffibvs-shard
#SBATCH --array=0-$((shards - 1))
#SBATCH --cpus-per-task=1
#SBATCH --output=$work/log/shard_%a.out
#SBATCH --error=$work/log/shard_%a.err
set -euo pipefail
exec "$ffibvs" sim --config "$config" --runs $runs --seed $seed --threads 1 --record 0 \\
  --shard "\$SLURM_ARRAY_TASK_ID/$shards" --out "$work/shards/shard_\$SLURM_ARRAY_TASK_ID"
EOF
cat >"$work/merge.sbatch" <<EOF
#!/bin/bash
#SBATCH --job-name=ffibvs-merge
#SBATCH --output=$work/log/merge.out
#SBATCH --error=$work/log/merge.err
set -euo pipefail
exec "$ffibvs" merge $(for k in $(seq 0 $((shards - 1))); do printf '"%s" ' "$work/shards/shard_$k"; done)--out "$work/merged"
EOF
t0=$(date +%s.%N)
array_id=$(sbatch --parsable --chdir="$work" "$work/shard.sbatch") || fail "sbatch of the shard array"
merge_id=$(sbatch --parsable --chdir="$work" --dependency=afterok:"$array_id" --kill-on-invalid-dep=yes \
  "$work/merge.sbatch") || fail "sbatch of the merge job"
say "submitted array job $array_id (${shards} tasks) and merge job $merge_id (afterok)"

deadline=$(( $(date +%s) + timeout_s ))
while [ -n "$(squeue -h -j "$array_id,$merge_id" -o %i 2>/dev/null)" ]; do
  [ "$(date +%s)" -lt "$deadline" ] || { squeue >&2 || true; fail "jobs still queued after ${timeout_s} s"; }
  sleep 1
done
t1=$(date +%s.%N)
job_state() { scontrol -o show job "$1" 2>/dev/null | tr ' ' '\n' | grep '^JobState=' | cut -d= -f2 | sort -u | tr '\n' ' '; }
for j in "$array_id" "$merge_id"; do
  st=$(job_state "$j")
  [ "$st" = "COMPLETED " ] || fail "job $j ended in state '${st:-unknown}'"
done
say "Slurm: $shards-task array + merge of $runs landings in $("$python" -c "print(f'{$t1 - $t0:.1f} s, {$runs / ($t1 - $t0):.0f} landings/s')") (submit to merged)"

# --- the same campaign on this machine, and the comparison ---------------------------------------
t2=$(date +%s.%N)
"$ffibvs" sim --config "$config" --runs $runs --seed $seed --threads 2 --record 0 --out "$work/local" >/dev/null
t3=$(date +%s.%N)
say "local: ffibvs sim --threads 2 of $runs landings in $("$python" -c "print(f'{$t3 - $t2:.1f} s, {$runs / ($t3 - $t2):.0f} landings/s')")"
cmp "$work/local/runs.csv" "$work/merged/runs.csv" || fail "merged runs.csv differs from the local run's"
"$python" - "$work/local/summary.json" "$work/merged/summary.json" <<'EOF' || fail "merged summary.json differs"
import json, sys
machine = {"wall_seconds", "realtime_factor", "threads"}  # docs/cluster.md: the machine fields
a, b = (json.load(open(p)) for p in sys.argv[1:3])
ka, kb = set(a) - machine, set(b) - machine
if ka != kb:
    sys.exit(f"keys differ: only local {sorted(ka - kb)}, only merged {sorted(kb - ka)}")
bad = [k for k in sorted(ka) if a[k] != b[k]]
if bad:
    sys.exit("statistics differ: " + ", ".join(f"{k}: {a[k]} vs {b[k]}" for k in bad))
print(f"summary.json: {len(ka)} keys equal ({a['runs']} runs, success {a['successes']})")
EOF
say "$runs landings as $shards Slurm shards + merge equal one local run"

# --- a sweep through the scripts `ffibvs sweep --slurm` writes ---------------------------------
sweep_cfg="$here/tests/data/sweep_selftest.toml"
rm -rf "$work/sweep" "$work/sweep_local"
"$ffibvs" sweep --config "$sweep_cfg" --out "$work/sweep" --slurm --ffibvs "$ffibvs" >/dev/null \
  || fail "ffibvs sweep --slurm"
submitted=$(bash "$work/sweep/submit.sh") || fail "the sweep's submit.sh"
say "sweep: $submitted"
deadline=$(( $(date +%s) + timeout_s ))
while [ -n "$(squeue -h -o %i 2>/dev/null)" ]; do
  [ "$(date +%s)" -lt "$deadline" ] || { squeue >&2 || true; fail "sweep jobs still queued after ${timeout_s} s"; }
  sleep 1
done
for j in $(echo "$submitted" | grep -o 'job [0-9]*' | cut -d' ' -f2 | sort -u); do
  st=$(job_state "$j")
  [ "$st" = "COMPLETED " ] || { cat "$work"/sweep/logs/* >&2 2>/dev/null || true; fail "sweep job $j ended in state '${st:-unknown}'"; }
done
"$ffibvs" sweep --config "$sweep_cfg" --out "$work/sweep_local" --threads 2 >/dev/null || fail "the local sweep"
cmp "$work/sweep_local/sweep.csv" "$work/sweep/sweep.csv" || fail "the Slurm sweep's sweep.csv differs from the local sweep's"
for c in "$work"/sweep_local/cell_*/; do
  n=$(basename "$c")
  cmp "$c/runs.csv" "$work/sweep/$n/runs.csv" || fail "sweep $n: runs.csv differs from the local sweep's"
done
say "sweep: $(ls -d "$work"/sweep_local/cell_*/ | wc -l) cells through the Slurm array + merge equal the local sweep"
say "PASSED: $runs landings as $shards Slurm shards + merge, and a sweep, equal their local runs"
