"""Entry point of `ffibvs report`: renders the figures of one run directory into OUT and writes
OUT/figures.json (the manifest the C++ side turns into report.md).

    report_plots.py --context CONTEXT.json

CONTEXT.json is written by the C++ side (lib/report/report.cpp) and holds: kind ("sim",
"dataset", "replay", "tune" or "sweep"), run_dir, out_dir, dataset (the dataset dir to detail, or null), label, pad_csv,
nis_dof {gps, cam} and paper (null, or the paper's numbers when the scenario is the paper's).
Python 3, matplotlib and numpy only; Agg backend."""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import ffplot  # noqa: E402
import replay_tune_plots  # noqa: E402
import sim_plots  # noqa: E402
import sweep_heatmap  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--context", required=True, help="context JSON written by ffibvs report")
    a = ap.parse_args()
    ctx = ffplot.load_json(a.context)
    figs = ffplot.Figures(ctx["out_dir"])
    kind = ctx["kind"]
    dof = ctx.get("nis_dof", {"gps": 4, "cam": 2})
    if kind == "sim":
        runs = ffplot.Table(os.path.join(ctx["run_dir"], "runs.csv"))
        if ctx.get("dataset"):
            sim_plots.dataset_figures(figs, ctx["dataset"], dof, ctx.get("label", ""))
        sim_plots.touchdowns(figs, runs, ctx["pad_csv"], ctx.get("paper"))
        sim_plots.histograms(figs, runs, ctx.get("paper"))
    elif kind == "dataset":
        sim_plots.dataset_figures(figs, ctx["run_dir"], dof, ctx.get("label", ""))
    elif kind == "replay":
        rep = ffplot.Table(os.path.join(ctx["run_dir"], "replay.csv"))
        replay_tune_plots.replay_figures(figs, rep, ctx.get("label", ""))
    elif kind == "sweep":
        sweep_heatmap.sweep_figures(figs, os.path.join(ctx["run_dir"], "sweep.json"))
    elif kind == "tune":
        trace = ffplot.Table(os.path.join(ctx["run_dir"], "trace.csv"))
        replay_tune_plots.tune_convergence(figs, trace, ctx.get("label", ""))
    else:
        sys.stderr.write("report_plots.py: unknown kind '%s'\n" % kind)
        return 2
    figs.write_manifest()
    return 0


if __name__ == "__main__":
    sys.exit(main())
