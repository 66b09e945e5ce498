#!/usr/bin/env bash
# The main job: install what is missing, build, and run the demo end to end on the paper's
# scenario (configs/paper_ss4.toml, the bundled default scenario of the demo):
#   1. a Monte Carlo of closed-loop landings      (ffibvs sim)
#   2. a replay of one recorded run, scored       (ffibvs replay)
#   3. a short Ceres tuning with held-out seeds   (ffibvs tune, configs/tune_demo.toml)
#   4. a Markdown report with figures             (ffibvs report)
# Outputs: $DEMO_OUT (default build/demo) for the runs, reports/demo/ for the reports.
# RUNS=N sets the Monte Carlo size (default 100), SEED=S its first seed (default 1).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
TARGETS=ffibvs bash scripts/build.sh  # only what the demo runs (the test suite: scripts/test.sh)
BUILD_DIR=${BUILD_DIR:-build}
ffibvs="$BUILD_DIR/bin/ffibvs"
out=${DEMO_OUT:-$BUILD_DIR/demo}
reports=reports/demo
runs=${RUNS:-100}
seed=${SEED:-1}
rm -rf "$out" "$reports"
mkdir -p "$out" "$reports"

echo "== 1/4 sim: $runs landings of configs/paper_ss4.toml (seeds $seed..$((seed + runs - 1)))"
"$ffibvs" sim --config configs/paper_ss4.toml --runs "$runs" --seed "$seed" --record 1 --out "$out/sim"
echo "== 2/4 replay: run_0000 through the estimator and the controller"
"$ffibvs" replay --log "$out/sim/run_0000" --out "$out/replay"
echo "== 3/4 tune: configs/tune_demo.toml"
"$ffibvs" tune --config configs/tune_demo.toml --out "$out/tune"
echo "== 4/4 report"
"$ffibvs" report "$out/sim" --out "$reports/sim" >/dev/null
"$ffibvs" report "$out/replay" --out "$reports/replay" >/dev/null
"$ffibvs" report "$out/tune" --out "$reports/tune" >/dev/null
echo
echo "demo: reports written:"
echo "  $reports/sim/report.md      (Monte Carlo of the paper's scenario, paper figures 10-13)"
echo "  $reports/replay/report.md   (replay of run 0: estimator NIS, velocity, commands)"
echo "  $reports/tune/report.md     (tuning convergence, defaults vs tuned on held-out seeds)"
