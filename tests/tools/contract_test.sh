#!/usr/bin/env bash
# The contract of every verb (docs/verbs.md; issue 17): each case is one numbered reproducer of
# the issue or one rule of the contract, run against the real ffibvs. A case prints
# "CASE: ok" when every probe in it behaved; the first probe that did not fails it, naming the
# probe, its exit code and its output.
# Usage: contract_test.sh CASE FFIBVS SOURCE_DIR WORKDIR
set -uo pipefail
case_name=$1 ff=$2 src=$3 work=$4/$1
rm -rf "$work"; mkdir -p "$work"
cfg=$src/configs/paper_ss4.toml
data=$src/tests/data
fail() { echo "FAIL ($case_name): $*" >&2; exit 1; }
digest() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 sha1sum); }

# expect CODE REGEX CMD...: CMD exits with CODE and its stdout+stderr matches REGEX (grep -E).
expect() {
  local code=$1 re=$2; shift 2
  "$@" >"$work/out.txt" 2>&1
  local rc=$?
  [ "$rc" -eq "$code" ] || fail "exit $rc (expected $code): $*"$'\n'"$(head -c 3000 "$work/out.txt")"
  [ -z "$re" ] || grep -Eq -- "$re" "$work/out.txt" ||
    fail "output does not match /$re/: $*"$'\n'"$(head -c 3000 "$work/out.txt")"
}
# refuses REGEX CMD...: exit 2 with the message.
refuses() { local re=$1; shift; expect 2 "$re" "$@"; }

# A recorded run to replay (2 datasets, a few ms each).
sim_run() { "$ff" sim --config "$cfg" --runs 2 --seed 1 --record 2 --threads 1 --out "$1" >/dev/null 2>&1 || fail "sim $1"; }

case "$case_name" in

item02_unknown_keys)  # replay --config and meta.json's config refuse unknown keys like sim does
  sim_run "$work/s"
  refuses "bad_unknown_key.toml:[0-9]+: unknown key ibvs.lamda" \
    "$ff" replay --log "$work/s/run_0000" --config "$data/bad_unknown_key.toml" --out "$work/r1"
  [ ! -e "$work/r1" ] || fail "a refused replay left $work/r1"
  python3 - "$work/s/run_0001/meta.json" <<'EOF' || fail "edit meta.json"
import json, sys
p = sys.argv[1]; j = json.load(open(p))
j["config"] = j["config"].replace("[ibvs]", "[ibvs]\nlamda = 3", 1)
json.dump(j, open(p, "w"))
EOF
  refuses "meta.json\[config\]:[0-9]+: unknown key ibvs.lamda" "$ff" replay --log "$work/s/run_0001" --out "$work/r2"
  refuses "unknown key ibvs.lamda" "$ff" sim --config "$data/bad_unknown_key.toml" --runs 1 --out "$work/s2"
  refuses "unknown key ibvs.lamda" "$ff" check --config "$data/bad_unknown_key.toml"
  expect 0 "" "$ff" replay --log "$work/s/run_0000" --out "$work/r3" --quiet
  ;;

item04_image_latency)  # replay --image-latency-s has detect's limits
  sim_run "$work/s"
  for v in nan -5 inf 11; do
    refuses "--image-latency-s" "$ff" replay --log "$work/s/run_0000" --image-latency-s "$v" --out "$work/r"
    refuses "--latency-s" "$ff" detect --config "$cfg" --images "$work" --times "$work/t.csv" --latency-s "$v" --out "$work/d.csv"
  done
  ;;

item05_meta)  # meta.json: format_version exactly 1, a config that is not a string is an error
  sim_run "$work/s"
  for v in 2 0 '"1"' 1.5 missing '{"config": 5}' '[]'; do
    rm -rf "$work/d"; cp -r "$work/s/run_0000" "$work/d"
    python3 - "$work/d/meta.json" "$v" <<'EOF' || fail "edit meta.json"
import json, sys
p, v = sys.argv[1], sys.argv[2]; j = json.load(open(p))
if v == "missing": del j["format_version"]
elif v.startswith("{"): j.update(json.loads(v))
elif v == "[]": j = []
else: j["format_version"] = json.loads(v)
json.dump(j, open(p, "w"))
EOF
    refuses "meta.json: (format_version|config = 5|not a JSON object)" "$ff" replay --log "$work/d" --out "$work/r_$RANDOM"
  done
  printf '{"format_version": 1, "config": ' >"$work/d/meta.json"
  refuses "meta.json: not valid JSON" "$ff" replay --log "$work/d" --out "$work/r"
  ;;

item07_seeds)  # one seed rule: digits only, [0, 2^64 - 1], never wrapped or clamped
  for s in -5 18446744073709551616 1.5 1e3 +3 "" 0x10 "7 "; do
    refuses "seed is an integer in \[0, 2\^64 - 1\]" "$ff" sim --config "$cfg" --runs 1 --seed "$s" --out "$work/s"
  done
  [ ! -e "$work/s" ] || fail "a refused seed left output"
  refuses "seed is an integer" "$ff" synth --config "$cfg" --seed -5 --out "$work/y"
  refuses "seed is an integer" "$ff" faults --config "$src/configs/faults/nominal.toml" --seed -5 --out "$work/f"
  refuses "seed is an integer" "$ff" bands --config "$cfg" --seed -5
  refuses "seed is an integer" "$ff" demo --config "$data/calm.toml" --seed -5
  refuses "seed \+ 1, is <= 2\^64 - 1" "$ff" sim --config "$cfg" --runs 2 --seed 18446744073709551615 --out "$work/s"
  expect 0 "seeds 18446744073709551615\.\.18446744073709551615" \
    "$ff" sim --config "$cfg" --runs 1 --record 0 --seed 18446744073709551615 --out "$work/s"
  grep -q '"seed": 18446744073709551615' "$work/s/summary.json" || fail "summary.json does not record the seed"
  ;;

item08_batch_names)  # batch replay of A/run, B/run, C/run_2: three outputs, none lost
  sim_run "$work/s"
  mkdir -p "$work/A" "$work/B" "$work/C"
  cp -r "$work/s/run_0000" "$work/A/run"; cp -r "$work/s/run_0001" "$work/B/run"; cp -r "$work/s/run_0000" "$work/C/run_2"
  expect 0 "" "$ff" replay --log "$work/A/run" "$work/B/run" "$work/C/run_2" --out "$work/r" --quiet
  for n in run run_3 run_2; do [ -f "$work/r/$n/replay.csv" ] || fail "no $n/replay.csv"; done
  [ "$(($(wc -l <"$work/r/batch.csv") - 1))" -eq 3 ] || fail "batch.csv has not 3 rows"
  cmp -s "$work/r/run/replay.csv" "$work/r/run_2/replay.csv" || fail "A/run and C/run_2 (same data) differ"
  ;;

item09_no_mixing)  # sim into a directory holding anything: refused before it writes (also after SIGINT)
  mkdir -p "$work/s"; echo "run,seed" >"$work/s/runs.csv"; mkdir "$work/s/run_0000"
  before=$(digest "$work/s")
  refuses "not empty; use --force" "$ff" sim --config "$cfg" --runs 2 --seed 9 --out "$work/s"
  [ "$(digest "$work/s")" = "$before" ] || fail "a refused sim changed the directory"
  # A run stopped by SIGINT: no marker, and the next run is refused until --force cleans it.
  # (A background job of a script ignores SIGINT: restore its default before exec.)
  python3 -c 'import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execv(sys.argv[1], sys.argv[1:])' \
    "$ff" sim --config "$cfg" --runs 400 --seed 1 --record 3 --threads 1 --out "$work/i" >/dev/null 2>&1 &
  pid=$!
  for _ in $(seq 100); do  # until python has become ffibvs (a loaded machine may take a while)
    case "$(readlink "/proc/$pid/exe" 2>/dev/null)" in */ffibvs) break ;; esac; sleep 0.1
  done
  sleep 0.3; kill -INT "$pid" 2>/dev/null; wait "$pid"
  rc=$?; [ "$rc" -eq 130 ] || [ -f "$work/i/summary.json" ] || fail "sim after SIGINT: exit $rc"
  [ "$rc" -ne 130 ] || [ ! -f "$work/i/summary.json" ] || fail "an interrupted sim left summary.json"
  # Stopped in the Monte Carlo, it wrote nothing; stopped while writing, a rerun is refused.
  [ ! -e "$work/i" ] || refuses "not empty" "$ff" sim --config "$cfg" --runs 2 --seed 9 --out "$work/i"
  expect 0 "" "$ff" sim --config "$cfg" --runs 2 --seed 9 --record 1 --out "$work/i" --force
  [ "$(ls "$work/i" | tr '\n' ' ')" = "run_0000 runs.csv summary.json " ] || fail "forced rerun: $(ls "$work/i")"
  grep -q '^0,9,' "$work/i/runs.csv" || fail "runs.csv is not the new run's"
  ;;

item10_force_everywhere)  # detect, pad, faults refuse to overwrite; pad writes nothing before refusing
  echo "old" >"$work/d.csv"
  refuses "d.csv: exists; use --force" "$ff" detect --config "$cfg" --images "$work" --times "$work/t.csv" --out "$work/d.csv"
  [ "$(cat "$work/d.csv")" = "old" ] || fail "detect changed its earlier output"
  mkdir "$work/pad"
  expect 0 "" "$ff" pad --config "$cfg" --out "$work/pad/p.png"
  before=$(digest "$work/pad")
  refuses "p.png: exists; use --force" "$ff" pad --config "$cfg" --out "$work/pad/p.png"
  refuses "dpi" "$ff" pad --config "$cfg" --out "$work/pad/q.png" --dpi 0
  refuses "same file" "$ff" pad --config "$cfg" --out "$work/pad/q.png" --layout "$work/pad/q.png"
  refuses "--layout .*p.toml: exists" "$ff" pad --config "$cfg" --out "$work/pad/q.png" --layout "$work/pad/p.toml"
  [ ! -e "$work/pad/q.png" ] || fail "pad wrote q.png before refusing"
  [ "$(digest "$work/pad")" = "$before" ] || fail "a refused pad changed a file"
  expect 0 "" "$ff" pad --config "$cfg" --out "$work/pad/p.png" --force
  f="$src/configs/faults/nominal.toml"
  expect 0 "" "$ff" faults --config "$f" --runs 1 --skip-rate-checks --threads 1 --out "$work/f"
  echo "mine" >"$work/f/notes.md"
  refuses "faults.(json|md): exists; use --force" "$ff" faults --config "$f" --runs 1 --skip-rate-checks --out "$work/f"
  expect 0 "" "$ff" faults --config "$f" --runs 1 --skip-rate-checks --threads 1 --out "$work/f" --force
  [ "$(cat "$work/f/notes.md")" = "mine" ] || fail "faults --force removed another file"
  refuses "trace.csv: exists" sh -c "echo x >'$work/trace.csv'; '$ff' demo --config '$data/calm.toml' --runs 1 --trace '$work/trace.csv'"
  [ "$(cat "$work/trace.csv")" = x ] || fail "a refused demo changed its earlier --trace"
  expect 0 "" "$ff" demo --config "$data/calm.toml" --runs 1 --trace "$work/trace.csv" --force
  { head -n1 "$work/trace.csv" | grep -q '^t_s,state,' && [ "$(wc -l <"$work/trace.csv")" -gt 10 ]; } ||
    fail "demo --force: not a trace: $(head -c 200 "$work/trace.csv")"
  ;;

item11_force_exact)  # --force removes exactly the earlier output: no stale datasets, batch.csv, report.json
  "$ff" sim --config "$cfg" --runs 6 --record 6 --threads 1 --out "$work/s" >/dev/null 2>&1 || fail "sim"
  expect 0 "" "$ff" sim --config "$cfg" --runs 2 --record 2 --threads 1 --out "$work/s" --force
  [ "$(ls -d "$work"/s/run_* | wc -l)" -eq 2 ] || fail "stale datasets kept: $(ls "$work/s")"
  expect 0 "" "$ff" replay --log "$work/s/run_0000" "$work/s/run_0001" --out "$work/r" --quiet
  [ -f "$work/r/batch.csv" ] || fail "no batch.csv"
  expect 0 "" "$ff" replay --log "$work/s/run_0000" --out "$work/r" --quiet --force
  [ ! -e "$work/r/batch.csv" ] && [ ! -e "$work/r/run_0000" ] || fail "replay --force kept the old batch: $(ls "$work/r")"
  [ -f "$work/r/replay.csv" ] && [ -f "$work/r/scores.json" ] || fail "replay --force: $(ls "$work/r")"
  # tune --force killed early: the old report.json is gone before anything new is written.
  mkdir -p "$work/t"
  (cd "$work/t" && echo '{"old": true}' >report.json && echo old >trace.csv &&
    printf '# ffibvs tune\nreport.json\ntrace.csv\n' >.ffibvs-tune.manifest)
  "$ff" tune --config "$src/configs/tune_demo.toml" --out "$work/t" --force >/dev/null 2>&1 &
  pid=$!
  for _ in $(seq 300); do  # until it has started on the directory (its new manifest), then kill it
    grep -q "docs/verbs.md" "$work/t/.ffibvs-tune.manifest" 2>/dev/null && break; sleep 0.1
  done
  kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
  grep -q "docs/verbs.md" "$work/t/.ffibvs-tune.manifest" || fail "tune --force never started on its directory"
  [ ! -e "$work/t/report.json" ] || fail "tune --force killed early left the old report.json"
  [ ! -e "$work/t/trace.csv" ] || [ "$(cat "$work/t/trace.csv")" != old ] || fail "the old trace.csv survived"
  ;;

config_schema)  # every verb accepts every valid scenario config; check validates what verbs read
  for c in "$src/configs/faults/camera_lost_6s.toml" "$src/configs/default.toml"; do
    expect 0 "" "$ff" pad --config "$c" --out "$work/p_$(basename "$c" .toml).pdf"
    expect 0 "" "$ff" bands --config "$c" --views 1 --heights 2
    refuses "t.csv" "$ff" detect --config "$c" --images "$work" --times "$work/t.csv" --out "$work/d.csv"
  done
  expect 0 "touched down 1/1" "$ff" demo --config "$data/calm.toml" --runs 1
  expect 0 "a tune config" "$ff" check --config "$src/configs/tune_demo.toml"
  refuses "this is a tune config" "$ff" sim --config "$src/configs/tune_demo.toml" --out "$work/s"
  printf 'base = "%s"\n[demo]\nruns = -3\n' "$cfg" >"$work/runs.toml"
  refuses "runs.toml:3: demo.runs = -3" "$ff" check --config "$cfg" --config "$work/runs.toml"
  refuses "runs.toml:3: demo.runs = -3" "$ff" sim --config "$work/runs.toml" --out "$work/s"
  printf 'base = "%s"\n[pad]\ndictionary = "DICT_BOGUS"\n' "$cfg" >"$work/dict.toml"
  refuses "dict.toml:3: pad.dictionary" "$ff" check --config "$work/dict.toml"
  printf 'base = "%s"\n[world.cvode]\nmax_step_s = 1e-300\n' "$cfg" >"$work/cvode.toml"
  refuses "cvode.toml:3: world.cvode.max_step_s = 1e-300" "$ff" check --config "$work/cvode.toml"
  refuses "cvode.toml:3: world.cvode.max_step_s" "$ff" sim --config "$work/cvode.toml" --runs 1 --out "$work/s"
  printf 'base = "%s"\n[vision.detector]\nroi_margin = 1\n' "$cfg" >"$work/vis.toml"
  for v in "sim --runs 1 --out $work/s" "synth --out $work/y" "bands --views 1" "demo --runs 1" "pad --out $work/v.png"; do
    # shellcheck disable=SC2086
    refuses "vis.toml:3: unknown key vision.detector.roi_margin" "$ff" ${v%% *} --config "$work/vis.toml" ${v#* }
  done
  [ ! -e "$work/s" ] && [ ! -e "$work/y" ] || fail "a refused config left output"
  ;;

config_every_verb)  # every shipped scenario config (ours_* included) is accepted by every verb
  all=()
  for c in "$src"/configs/*.toml "$src"/configs/faults/*.toml; do
    case "$(basename "$c")" in tune_*) continue ;; esac  # tune configs: config_schema, tests/tune
    all+=(--config "$c")
  done
  [ "${#all[@]}" -ge 40 ] || fail "only $((${#all[@]} / 2)) shipped scenario configs found"
  expect 0 "" "$ff" check "${all[@]}"  # each config in turn (check takes several)
  [ "$(grep -c ': ok$' "$work/out.txt")" -eq $((${#all[@]} / 2)) ] || fail "check: not every config ok: $(grep ': ok' "$work/out.txt")"
  grep -q "ours_ss5_8mps.toml: ok$" "$work/out.txt" || fail "check did not check ours_ss5_8mps.toml"
  # faults runs each config as a Monte Carlo (sim's path), all of them in one process.
  expect 0 "$((${#all[@]} / 2)) faults, every expectation met" \
    "$ff" faults "${all[@]}" --runs 1 --skip-rate-checks --threads 2 --out "$work/f"
  sim_run "$work/s"
  # Every verb on the deck-synchronised configs (the paper's and the fault configs: the cases
  # above and config_schema).
  for c in "$src"/configs/ours_*.toml; do
    b=$(basename "$c" .toml)
    expect 0 "" "$ff" sim --config "$c" --runs 1 --record 1 --threads 1 --out "$work/s_$b"
    expect 0 "" "$ff" synth --config "$c" --duration 2 --out "$work/y_$b"
    expect 0 "" "$ff" replay --log "$work/s/run_0000" --config "$c" --out "$work/r_$b" --quiet
    expect 0 "" "$ff" pad --config "$c" --out "$work/p_$b.pdf"
    expect 0 "" "$ff" bands --config "$c" --views 1 --heights 2
    refuses "t.csv: no such times file" "$ff" detect --config "$c" --images "$work" --times "$work/t.csv" --out "$work/d.csv"
    # A demo landing that does not touch down is exit 1 (a result), never a refused config.
    "$ff" demo --config "$c" --runs 1 >"$work/out.txt" 2>&1
    rc=$?
    { [ "$rc" -le 1 ] && grep -q "touched down [01]/1" "$work/out.txt"; } || fail "demo $b: exit $rc: $(cat "$work/out.txt")"
  done
  ;;

exit_codes)  # 0/1/2 the same everywhere: an unusable output path is 2 in every verb
  sim_run "$work/s"
  echo x >"$work/file"
  bad="$work/file/sub"  # a path under a file: no directory can be made there
  nodir=".*/file/sub.*: cannot be created: .*/file is a file, not a directory"  # said before computing
  refuses "$nodir" "$ff" sim --config "$cfg" --runs 1 --out "$bad"
  refuses "$nodir" "$ff" synth --config "$cfg" --duration 5 --out "$bad"
  refuses "$nodir" "$ff" replay --log "$work/s/run_0000" --out "$bad"
  refuses "$nodir" "$ff" import nmea "$data/import/ship.nmea" --out "$bad"
  refuses "$nodir" "$ff" import detections "$data/import/detections_mc.csv" --out "$bad"
  refuses "$nodir" "$ff" import px4 --uav "$data/import/px4_uav" --out "$bad"
  refuses "$nodir" "$ff" faults --config "$src/configs/faults/nominal.toml" --runs 1 --out "$bad"
  refuses "$nodir" "$ff" tune --config "$src/configs/tune_demo.toml" --out "$bad"
  refuses "$nodir" "$ff" report "$work/s" --out "$bad"
  refuses "--out $nodir" "$ff" pad --config "$cfg" --out "$bad/p.png"
  refuses "--curve $nodir" "$ff" bands --config "$cfg" --curve "$bad/c.csv" --heights 1,2 --views 1
  refuses "--trace $nodir" "$ff" demo --config "$data/calm.toml" --runs 1 --trace "$bad/t.csv"
  refuses "--out $nodir" "$ff" detect --config "$cfg" --images "$work" --times "$work/t.csv" --out "$bad/d.csv"
  refuses "is a file, not a directory" "$ff" sim --config "$cfg" --runs 1 --out "$work/file"
  refuses "--heights" "$ff" bands --config "$cfg" --curve "$work/c.csv" --heights 5,abc
  # A Monte Carlo with failed landings is a result (0); --min-success makes it a test (1).
  printf 'base = "%s"\n[world]\ntimeout_s = 5.0\n' "$cfg" >"$work/short.toml"
  expect 0 "successes 0" "$ff" sim --config "$work/short.toml" --runs 2 --record 0 --out "$work/m0"
  expect 1 "below --min-success" "$ff" sim --config "$work/short.toml" --runs 2 --record 0 --out "$work/m1" --min-success 0.5
  [ -f "$work/m1/summary.json" ] || fail "--min-success: the run's outputs are still complete"
  expect 0 "" "$ff" sim --config "$cfg" --runs 1 --record 0 --out "$work/m2" --min-success 0
  for v in nan -0.1 1.5 abc; do refuses "--min-success" "$ff" sim --config "$cfg" --runs 1 --out "$work/m3" --min-success "$v"; done
  expect 1 "below --min-success" "$ff" faults --config "$src/configs/faults/nominal.toml" --config "$work/short.toml" \
    --runs 1 --skip-rate-checks --threads 1 --out "$work/f" --min-success 0.5
  ;;

messages)  # a directory, FIFO or device named as such; a BOM reported as a BOM
  mkdir "$work/dir.toml"; mkfifo "$work/fifo.toml"
  refuses "dir.toml: is a directory, not a config file" "$ff" check --config "$work/dir.toml"
  refuses "fifo.toml: is a FIFO \(named pipe\), not a config file" timeout 10 "$ff" check --config "$work/fifo.toml"
  refuses "/dev/zero: is a character device, not a config file" timeout 10 "$ff" sim --config /dev/zero --out "$work/s"
  printf '\xEF\xBB\xBF[ibvs]\nk_per_px = 0.1\n' >"$work/bom.toml"
  refuses "bom.toml:1: starts with a UTF-8 byte order mark \(BOM\)" "$ff" check --config "$work/bom.toml"
  ;;

item01_replay_bounds)  # a far-away row: refused naming the row, in well under a second, not 1.5 GB
  sim_run "$work/s"
  d="$work/s/run_0000"; rm "$d/commands.csv"  # no logged ticks: the grid
  last=$(tail -n1 "$d/ship_nav.csv" | cut -d, -f3-)
  echo "100000,100000,$last" >>"$d/ship_nav.csv"
  start=$(date +%s%N)
  refuses "ship_nav.csv row [0-9]+ \(t_rx_s = 100000\): .* s without any measurement since .*max_gap_s = 60 s \(replay --max-gap-s\)" \
    "$ff" replay --log "$d" --out "$work/r"
  [ $(( ($(date +%s%N) - start) / 1000000 )) -lt 5000 ] || fail "the refusal took more than 5 s"
  refuses "the log spans 100000 s from t = 0, more than max_span_s = 14400 s" \
    "$ff" replay --log "$d" --out "$work/r" --max-gap-s 1e6
  refuses "--max-gap-s" "$ff" replay --log "$d" --out "$work/r" --max-gap-s nan
  [ ! -e "$work/r" ] || fail "a refused replay left output"
  # The importers refuse the inputs that cause it.
  refuses "--rx-latency-s" "$ff" import nmea "$data/import/ship.nmea" --rx-latency-s 1e308 --out "$work/i1"
  mkdir -p "$work/px4"; cp "$data"/import/px4_uav_* "$work/px4/"
  sed -i '3s/^1100000,1095000,/9223372036854775807,9223372036854775807,/' "$work/px4/px4_uav_vehicle_local_position_0.csv"
  refuses "px4_uav_vehicle_local_position_0.csv:3: .*not plausible" \
    "$ff" import px4 --uav "$work/px4/px4_uav" --out "$work/i2"
  [ ! -e "$work/i1/ship_nav.csv" ] && [ ! -e "$work/i2/uav_nav.csv" ] || fail "a refused import wrote a stream"
  ;;

item03_importers_write_what_replay_reads)  # bad latencies, zero quaternions, origins off Earth: refused
  for v in nan -1 inf 1e308; do
    refuses "--rx-latency-s" "$ff" import nmea "$data/import/ship.nmea" --rx-latency-s "$v" --out "$work/n"
    refuses "--rx-latency-s" "$ff" import detections "$data/import/detections_mc.csv" --rx-latency-s "$v" --out "$work/d"
    refuses "--link-latency-s" "$ff" import px4 --uav "$data/import/px4_uav" --link-latency-s "$v" --out "$work/p"
  done
  for v in nan inf 1e308 -2e9; do
    refuses "--ship-clock-offset-s: '$v': allowed a finite number" "$ff" import px4 --uav "$data/import/px4_uav" \
      --ship "$data/import/px4_ship" --ship-clock-offset-s "$v" --out "$work/p"
  done
  [ ! -e "$work/n" ] && [ ! -e "$work/d" ] && [ ! -e "$work/p" ] || fail "a refused import wrote its directory"
  mkdir -p "$work/q"; cp "$data"/import/px4_uav_* "$work/q/"
  sed -i '2s/^\([0-9]*,[0-9]*\),[^,]*,[^,]*,[^,]*,[^,]*,/\1,0,0,0,0,/' "$work/q/px4_uav_vehicle_attitude_0.csv"
  refuses "px4_uav_vehicle_attitude_0.csv:2: .*norm 0: not a rotation" "$ff" import px4 --uav "$work/q/px4_uav" --out "$work/p1"
  mkdir -p "$work/o"; cp "$data"/import/px4_uav_* "$work/o/"
  sed -i 's/,48.1173,11.5166667,545.4$/,95,11.5166667,545.4/' "$work/o/px4_uav_vehicle_local_position_0.csv"
  refuses "px4_uav_vehicle_local_position_0.csv:2: .*latitude 95 deg outside \[-90, 90\]" \
    "$ff" import px4 --uav "$work/o/px4_uav" --out "$work/p2"
  mkdir -p "$work/j"; echo '{"origin": {"lat_deg": 200, "lon_deg": 0, "alt_m": 0}}' >"$work/j/import.json"
  refuses "import.json: invalid: origin: latitude 200 deg" "$ff" import nmea "$data/import/ship.nmea" --out "$work/j"
  # What an import writes, replay reads.
  expect 0 "" "$ff" import px4 --uav "$data/import/px4_uav" --out "$work/ok"
  expect 0 "" "$ff" import detections "$data/import/detections_mc.csv" --out "$work/ok"
  expect 0 "" "$ff" replay --log "$work/ok" --out "$work/ok_replay" --quiet
  ;;

item05_touchdown)  # touchdown.json: a negative error (or an absurd one) is refused, not copied into scores
  sim_run "$work/s"
  for kv in '"touchdown_error_m": -5' '"touchdown_error_m": 1e300' '"t_touchdown_s": 1e300'; do
    rm -rf "$work/d"; cp -r "$work/s/run_0000" "$work/d"
    python3 -c 'import json, sys; p = sys.argv[1]; j = json.load(open(p)); j.update(json.loads("{" + sys.argv[2] + "}")); json.dump(j, open(p, "w"))' \
      "$work/d/touchdown.json" "$kv"
    refuses "touchdown.json: '(touchdown_error_m|t_touchdown_s)' = " "$ff" replay --log "$work/d" --out "$work/r_$RANDOM"
  done
  ;;

item06_plausible)  # finite but absurd measurements are refused naming file, line and column
  sim_run "$work/s"
  d="$work/d"; cp -r "$work/s/run_0000" "$d"
  # corrupt FILE LINE FIELD VALUE REGEX: with one cell changed the replay is refused with REGEX.
  corrupt() {
    awk -F, -v OFS=, -v n="$2" -v c="$3" -v v="$4" 'NR == n {$c = v} {print}' "$work/s/run_0000/$1" >"$d/$1"
    refuses "$5" "$ff" replay --log "$d" --out "$work/r_$1"
    cp "$work/s/run_0000/$1" "$d/"
  }
  corrupt ship_nav.csv 3 3 1e300 "ship_nav.csv:3: column 'n_m': 1e\+300 m is not plausible"
  corrupt uav_nav.csv 4 6 1e9 "uav_nav.csv:4: column 'vn_mps': 1000000000 m/s is not plausible"
  corrupt truth.csv 5 2 1e300 "truth.csv:5: column 'pad_n_m': 1e\+300 m is not plausible"
  corrupt commands.csv 5 5 1e300 "commands.csv:5: column 'cmd_vn_mps': 1e\+300 m/s is not plausible"
  n=$(awk -F, 'NR > 1 && $3 >= 0 {print NR; exit}' "$work/s/run_0000/detections.csv")  # the first tag row
  corrupt detections.csv "$n" 4 1e12 "detections.csv:$n: column 'u0_px': 1e\+12 px is not plausible"
  expect 0 "" "$ff" replay --log "$d" --out "$work/r6" --quiet  # the restored dataset replays
  # A ship track (model C): its file and line are named, for an absurd value.
  python3 -c '
import sys
with open(sys.argv[1], "w") as f:
    f.write("t_s,n_m,e_m,d_m,vn_mps,ve_mps,vd_mps,roll_rad,pitch_rad,yaw_rad\n")
    for i in range(400): f.write(f"{i},{5.0 * i},0,0,5,0,0,0,0,{1e300 if i == 7 else 0}\n")
' "$work/track.csv"
  printf 'base = "%s"\n[world]\nship_model = "recorded"\n[world.ship_c]\nfile = "track.csv"\n' "$cfg" >"$work/c.toml"
  refuses "c.toml:5: world.ship_c.file = .*track.csv:9: column 'yaw_rad': 1e\+300 rad is not plausible" \
    "$ff" check --config "$work/c.toml"
  ;;

item12_streams)  # detect refuses times.csv that replay would refuse; report refuses a truncated stream
  mkdir -p "$work/img"
  expect 0 "" "$ff" pad --config "$src/configs/default.toml" --out "$work/img/a.png" --dpi 5
  cp "$work/img/a.png" "$work/img/b.png"; rm "$work/img/a.toml"
  printf 't_s\n0.1\n0.1\n' >"$work/t1.csv"
  refuses "t1.csv:3: t_s: 0.1 repeats the previous row's 0.1" \
    "$ff" detect --config "$src/configs/default.toml" --images "$work/img" --times "$work/t1.csv" --out "$work/d1.csv"
  printf 't_s,t_rx_s\n0.1,0.05\n0.2,0.3\n' >"$work/t2.csv"
  refuses "t2.csv:2: t_rx_s: 0.05 is before the frame's t_s 0.1" \
    "$ff" detect --config "$src/configs/default.toml" --images "$work/img" --times "$work/t2.csv" --out "$work/d2.csv"
  [ ! -e "$work/d1.csv" ] && [ ! -e "$work/d2.csv" ] || fail "a refused detect wrote its CSV"
  sim_run "$work/s"
  head -c -5 "$work/s/run_0000/uav_nav.csv" >"$work/u" && mv "$work/u" "$work/s/run_0000/uav_nav.csv"
  refuses "uav_nav.csv:[0-9]+: truncated last line" "$ff" report "$work/s/run_0000" --out "$work/rep"
  [ ! -e "$work/rep/report.md" ] || fail "report wrote report.md for a truncated dataset"
  # DIR.partial leftovers: a synth or sim killed while it writes its datasets leaves nothing
  # beside its --out and nothing that looks finished; --force then cleans every .partial.
  "$ff" synth --config "$cfg" --duration 3000 --out "$work/y" >/dev/null 2>&1 &
  pid=$!
  for _ in $(seq 500); do grep -qx ".synth-dataset" "$work/y/.ffibvs-synth.manifest" 2>/dev/null && break; sleep 0.01; done
  kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
  "$ff" sim --config "$cfg" --runs 40 --record 40 --threads 1 --out "$work/m" >/dev/null 2>&1 &
  pid=$!
  for _ in $(seq 500); do grep -qx "run_0001" "$work/m/.ffibvs-sim.manifest" 2>/dev/null && break; sleep 0.01; done
  kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
  [ "$(cd "$work" && ls -d y* m* | tr '\n' ' ')" = "m y " ] || fail "a killed run left $(cd "$work" && ls -d y* m*)"
  [ -f "$work/y/meta.json" ] || refuses "not empty" "$ff" synth --config "$cfg" --duration 5 --out "$work/y"
  [ -f "$work/m/summary.json" ] || refuses "not empty" "$ff" sim --config "$cfg" --runs 1 --out "$work/m"
  expect 0 "" "$ff" synth --config "$cfg" --duration 5 --out "$work/y" --force
  expect 0 "" "$ff" sim --config "$cfg" --runs 2 --record 1 --threads 1 --out "$work/m" --force
  [ -z "$(find "$work/y" "$work/m" -name '*.partial')" ] || fail "--force left $(find "$work" -name '*.partial')"
  [ "$(ls "$work/m" | tr '\n' ' ')" = "run_0000 runs.csv summary.json " ] || fail "sim --force: $(ls "$work/m")"
  ;;

messages_csv)  # CSV inputs: a directory, a FIFO, a device and a BOM named as such; video noise kept off
  sim_run "$work/s"
  d="$work/d"; cp -r "$work/s/run_0000" "$d"
  rm "$d/uav_nav.csv"; mkdir "$d/uav_nav.csv"
  refuses "uav_nav.csv: is a directory, not a CSV file" "$ff" replay --log "$d" --out "$work/r"
  rmdir "$d/uav_nav.csv"; mkfifo "$d/uav_nav.csv"
  refuses "uav_nav.csv: is a FIFO \(named pipe\), not a CSV file" timeout 10 "$ff" replay --log "$d" --out "$work/r"
  rm "$d/uav_nav.csv"; ln -s /dev/zero "$d/uav_nav.csv"
  refuses "uav_nav.csv: is a character device, not a CSV file" timeout 10 "$ff" replay --log "$d" --out "$work/r"
  rm "$d/uav_nav.csv"; { printf '\xEF\xBB\xBF'; cat "$work/s/run_0000/uav_nav.csv"; } >"$d/uav_nav.csv"
  refuses "uav_nav.csv:1: starts with a UTF-8 byte order mark \(BOM\)" "$ff" replay --log "$d" --out "$work/r"
  echo "hello" >"$work/notavideo.mp4"; printf 't_s\n0\n' >"$work/t.csv"
  "$ff" detect --config "$src/configs/default.toml" --images "$work/notavideo.mp4" --times "$work/t.csv" \
    --out "$work/v.csv" >"$work/out.txt" 2>&1
  [ "$?" -eq 2 ] || fail "detect on a non-video: exit code"
  [ "$(wc -l <"$work/out.txt")" -eq 1 ] && grep -q "notavideo.mp4: cannot open as a video" "$work/out.txt" ||
    fail "detect on a non-video: not one line of ours:"$'\n'"$(cat "$work/out.txt")"
  ;;

*) fail "no such case" ;;
esac
echo "$case_name: ok"
