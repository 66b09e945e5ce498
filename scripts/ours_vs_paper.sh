#!/bin/bash
# The paper's stack and ours side by side on the same seeds (issue "Land every time"): every
# shipped world, 1000 landings each (seeds 9000..9999, never used in tuning: configs/tune_ours.toml
# trains on 1.. and validates on 100001..), and the fault matrix with both stacks.
# Writes reports/ours_vs_paper/: README.md (tables), summaries/<stack>_<world>.json,
# faults_paper.md, faults_ours.md, timeline.{csv,png} (one landing). Takes ~5 minutes on 2 cores.
#
#   bash scripts/ours_vs_paper.sh [RUNS] [FAULT_RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-1000}
FAULT_RUNS=${2:-100}
BIN=${FFIBVS_BIN:-build/bin/ffibvs}
OUT=reports/ours_vs_paper
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
mkdir -p "$OUT/summaries"
for world in paper_ss4:ours_ss4 ss4_waves:ours_ss4_waves ss5_8mps:ours_ss5_8mps; do
  paper=${world%%:*}; ours=${world##*:}
  for c in "$paper" "$ours"; do
    echo "== $c" >&2
    "$BIN" sim --config "configs/$c.toml" --runs "$RUNS" --seed 9000 --record 0 --out "$TMP/$c" >&2
    cp "$TMP/$c/summary.json" "$OUT/summaries/$c.json"
    cp "$TMP/$c/runs.csv" "$TMP/$c.runs.csv"
  done
done
"$BIN" faults --dir configs/faults --runs "$FAULT_RUNS" --seed 9000 --skip-rate-checks --out "$TMP/faults_paper" >&2 || true
"$BIN" faults --dir configs/faults --stack configs/stacks/ours.toml --runs "$FAULT_RUNS" --seed 9000 --out "$TMP/faults_ours" >&2 || true
cp "$TMP/faults_paper/faults.md" "$OUT/faults_paper.md"; cp "$TMP/faults_paper/faults.json" "$OUT/faults_paper.json"
cp "$TMP/faults_ours/faults.md" "$OUT/faults_ours.md"; cp "$TMP/faults_ours/faults.json" "$OUT/faults_ours.json"
/usr/bin/python3 scripts/plots/ours_vs_paper_table.py "$OUT" "$RUNS" "$FAULT_RUNS" > "$OUT/tables.md"
# One landing's timeline (ours_ss4, seed 9000: a commit, a wave-off, a second commit, contact).
TL=${FFIBVS_TIMELINE_BIN:-build/bin/landing_timeline}
[ -x "$TL" ] || cmake --build build --target landing_timeline >&2
"$TL" --config configs/ours_ss4.toml --seed 9000 > "$OUT/timeline.csv"
/usr/bin/python3 scripts/plots/landing_timeline.py "$OUT/timeline.csv" "$OUT/timeline.png" \
  "ours_ss4 (the paper's world, ours' stack), seed 9000"
echo "tables: $OUT/tables.md" >&2
