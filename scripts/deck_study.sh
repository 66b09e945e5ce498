#!/bin/bash
# The deck-motion study of issue 18 (reports/deck_motion/): ours on the three shipped worlds,
# RUNS landings each (seeds 9000.., never used in tuning), as flown and replayed camera-only, and
# the closed-loop ship-GPS-lost fault with ours' stack. Writes reports/deck_motion/<scenario>.json
# and README.md (scripts/plots/deck_study_table.py; reports/deck_motion/notes.md is appended), and
# cone.{csv,png}: the first ours_ss4 landing's heave forecast cone (scripts/plots/deck_study_cone.py).
# bench/sim/deck_study.cpp says what each number is. ~1 minute on one core at 200 runs.
#
#   bash scripts/deck_study.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-200}
SEED=9000
BIN=${FFIBVS_DECK_STUDY_BIN:-build/bin/deck_study}
OUT=reports/deck_motion
[ -x "$BIN" ] || cmake --build build --target deck_study >&2
mkdir -p "$OUT"
CMDS=()
for c in ours_ss4 ours_ss4_waves ours_ss5_8mps; do
  cmd="$BIN --config configs/$c.toml --runs $RUNS --seed $SEED --camera-only-replay"
  [ "$c" = ours_ss4 ] && cmd="$cmd --cone-csv $OUT/cone.csv"   # the figure: the first landing's forecast cone
  echo "== $cmd" >&2
  $cmd > "$OUT/$c.json"
  CMDS+=("$cmd > $OUT/$c.json")
done
cmd="$BIN --config configs/faults/ship_gps_lost_landing.toml --overlay configs/stacks/ours.toml --runs $RUNS --seed $SEED"
echo "== $cmd" >&2
$cmd > "$OUT/ship_gps_lost_landing_ours.json"
CMDS+=("$cmd > $OUT/ship_gps_lost_landing_ours.json")
/usr/bin/python3 scripts/plots/deck_study_cone.py "$OUT/cone.csv" "$OUT/cone.png" \
  "ours_ss4 (paper_ss4's world, model A), seed $SEED: true pad heave and its forecasts, 95 % bands"
/usr/bin/python3 scripts/plots/deck_study_table.py "$OUT" "$(date -u +%Y-%m-%d)" "bash scripts/deck_study.sh $RUNS" \
  "${CMDS[@]}" > "$OUT/README.md"
echo "report: $OUT/README.md" >&2
