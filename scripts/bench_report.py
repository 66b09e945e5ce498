#!/usr/bin/env python3
"""Writes reports/bench.md from Google Benchmark JSON files (scripts/bench.sh runs both).

Every row is a figure and the baseline it is compared with, both from the same run; the ratio
says how many times better the figure is (for times: baseline / figure; for rates: figure /
baseline). Standard library only.
"""
import argparse
import json
import os
import platform
import sys
import tempfile
import time


def load(json_dir, name):
    path = os.path.join(json_dir, name + ".json")
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        sys.exit(f"bench_report: {path} missing (did scripts/bench.sh run {name}?)")


def find(doc, prefix, aggregate="median"):
    """The benchmark whose name starts with prefix (its median when repeated)."""
    rows = [b for b in doc["benchmarks"] if b["name"].startswith(prefix)]
    agg = [b for b in rows if b.get("aggregate_name") == aggregate]
    rows = agg or [b for b in rows if b.get("run_type", "iteration") == "iteration"]
    if not rows:
        sys.exit(f"bench_report: no benchmark named {prefix}* in the JSON")
    if any(b.get("error_occurred") for b in rows):
        sys.exit(f"bench_report: {prefix} reported an error: {rows[0].get('error_message')}")
    return rows[0]


def ns(b, which="cpu_time"):
    scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[b.get("time_unit", "ns")]
    return b[which] * scale


def fmt(x, unit):
    if unit == "s":
        return f"{x:.2f} s"
    if unit == "time":
        if x >= 1e9:
            return f"{x / 1e9:.2f} s"
        if x >= 1e6:
            return f"{x / 1e6:.2f} ms"
        if x >= 1e3:
            return f"{x / 1e3:.2f} µs"
        return f"{x:.0f} ns"
    if unit == "rate":
        if x >= 1e6:
            return f"{x / 1e6:.2f} M/s"
        if x >= 1e3:
            return f"{x / 1e3:.1f} k/s"
        return f"{x:.1f} /s"
    if unit == "x":
        return f"{x:,.0f}×"
    return f"{x:.3g}"


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json-dir", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--load-before", default="?")
    ap.add_argument("--load-after", default="?")
    ap.add_argument("--commit", default="unknown")
    a = ap.parse_args()

    est = load(a.json_dir, "bench_estimation")
    ibvs = load(a.json_dir, "bench_ibvs")
    rep = load(a.json_dir, "bench_replay")
    sim = load(a.json_dir, "bench_sim")
    vis = load(a.json_dir, "bench_vision")

    rows = []  # (figure, measured, baseline name, baseline, ratio, target)

    def time_row(what, b, base_name, base, target, which="cpu_time"):
        t, tb = ns(b, which), ns(base, which)
        rows.append((what, fmt(t, "time"), base_name, fmt(tb, "time"), tb / t, target))

    def rate_row(what, r, unit, base_name, rb, target):
        rows.append((what, fmt(r, unit), base_name, fmt(rb, unit), r / rb, target))

    time_row("Fused ship-estimator step, per-axis filters, Paper rule (`BM_ShipEstimatorFusedStep/0/0`)",
             find(est, "BM_ShipEstimatorFusedStep/0/0"), "dense 12-state filter, same data (`BM_StackedFusedStep`)",
             find(est, "BM_StackedFusedStep"), "≤ 0.5 µs, ≥ 4×")
    time_row("IBVS 4-DOF command, 4 points, fixed-size (`BM_Command4dof<4>`)", find(ibvs, "BM_Command4dof<4>"),
             "same with dynamic-size Eigen (`BM_Command4dofDynamic<4>`)", find(ibvs, "BM_Command4dofDynamic<4>"), "–")
    time_row("IBVS 4-DOF command, 16 points (`BM_Command4dof<16>`)", find(ibvs, "BM_Command4dof<16>"),
             "dynamic-size (`BM_Command4dofDynamic<16>`)", find(ibvs, "BM_Command4dofDynamic<16>"), "–")
    ib = find(ibvs, "BM_IbvsStep")
    rows.append(("IBVS step, whole (`BM_IbvsStep`: square fit, SVD, gain, saturation)", fmt(ns(ib), "time"),
                 "the 100 ms control period", "100 ms", 1e8 / ns(ib), "–"))
    c1, c0 = find(rep, "BM_CsvReaderFromChars"), find(rep, "BM_NaiveIostream")
    rate_row("CSV parse, 11 columns, all checks (`BM_CsvReaderFromChars`)", c1["rows/s"], "rate",
             "naive getline + stringstream + stod, no checks (`BM_NaiveIostream`)", c0["rows/s"], "–")
    sa, sb = find(sim, "BM_ShipMotion/modelB:0"), find(sim, "BM_ShipMotion/modelB:1")
    rate_row("CVODE ship motion, model B, simulated s per CPU s (`BM_ShipMotion/modelB:1`)", sb["realtime_x"], "x",
             "real time", 1.0, "–")
    rows.append(("… the same against model A's closed form (`BM_ShipMotion/modelB:0`; below 1×: "
                 "integrating costs more than evaluating sinusoids)", fmt(sb["realtime_x"], "x"),
                 "Table 1 in closed form", fmt(sa["realtime_x"], "x"), sb["realtime_x"] / sa["realtime_x"], "–"))
    for arg, label in ((0, "model A, paper_ss4"), (1, "model B, ss4_waves")):
        b = find(sim, f"BM_OneLanding/modelB:{arg}")
        rate_row(f"Closed loop, one landing, {label}, per CPU s (`BM_OneLanding/modelB:{arg}`)", b["realtime_x"], "x",
                 "real time", 1.0, "≥ 5000×" if arg == 0 else "–")
    rate_row("… model A with ffibvs' serial vector kernels (`BM_OneLanding/modelB:0`)",
             find(sim, "BM_OneLanding/modelB:0")["realtime_x"], "x",
             "SUNDIALS' own kernels, as Debian builds them (`BM_OneLandingSundialsVectorOps`)",
             find(sim, "BM_OneLandingSundialsVectorOps")["realtime_x"], "–")
    m2, m1 = find(sim, "BM_MonteCarlo1000/threads:2"), find(sim, "BM_MonteCarlo1000/threads:1")
    rows.append(("1000 landings, paper_ss4, 2 threads, wall (`BM_MonteCarlo1000/threads:2`)", fmt(m2["wall_s"], "s"),
                 "1 thread (`BM_MonteCarlo1000/threads:1`)", fmt(m1["wall_s"], "s"), m1["wall_s"] / m2["wall_s"],
                 "< 30 s"))
    e2e, rd, mem = find(rep, "BM_ReplayEndToEnd"), find(rep, "BM_ReadDataset"), find(rep, "BM_ReplayInMemory")
    rate_row("Replay end to end: read a 300 s dataset + replay (`BM_ReplayEndToEnd`)", e2e["rows/s"], "rate",
             "parse only (`BM_ReadDataset`)", rd["rows/s"], "≥ 1 M rows/s")
    rate_row("… replay alone, dataset in memory (`BM_ReplayInMemory`)", mem["rows/s"], "rate",
             "end to end", e2e["rows/s"], "–")
    vd, vf = find(vis, "BM_DetectDefaults/1"), find(vis, "BM_DetectFast/threads:1/stage:2")
    rows.append(("ArUco, 2048×1536, fast path, CPU ms per frame (`BM_DetectFast/threads:1/stage:2`)",
                 f"{vf['cpu_ms_per_frame']:.1f} ms", "OpenCV defaults, full frame (`BM_DetectDefaults/1`)",
                 f"{vd['cpu_ms_per_frame']:.1f} ms", vd["cpu_ms_per_frame"] / vf["cpu_ms_per_frame"], "–"))

    ctx = est.get("context", {})
    lines = [
        "# ffibvs benchmarks",
        "",
        f"Generated by `bash scripts/bench.sh` on {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
        f"commit `{a.commit}`.",
        "",
        f"- CPU: {cpu_model()}; {ctx.get('num_cpus', os.cpu_count())} logical cores at "
        f"{ctx.get('mhz_per_cpu', '?')} MHz (as Google Benchmark reports them)",
        f"- Load average (1, 5, 15 min) before: {a.load_before}; after: {a.load_after}",
        f"- Build: ffibvs Release (-O3). Google Benchmark's library reports itself as a "
        f"{ctx.get('library_build_type', '?')} build (Debian's package); it only does the timing.",
        "",
        "Each figure is beside a baseline measured in the same run. **Ratio**: how many times better "
        "the figure is than its baseline (times: baseline / figure; rates: figure / baseline). "
        "CPU time unless the row says wall.",
        "",
        "| figure | measured | baseline | baseline value | ratio | target |",
        "|---|---|---|---|---|---|",
    ]
    for what, v, bn, bv, r, target in rows:
        lines.append(f"| {what} | {v} | {bn} | {bv} | {r:,.1f}× | {target} |")
    lines += [
        "",
        "Extra counters: landing success in the 1000-landing run "
        f"{m2.get('success_rate', float('nan')) * 100:.1f} %, mean touchdown error "
        f"{m2.get('error_mean_m', float('nan')):.3f} m; CVODE steps per 0.1 s tick "
        f"{find(sim, 'BM_OneLanding/modelB:0').get('cvode_steps_per_tick', float('nan')):.2f} (model A); "
        f"fast-path level-1/2/3 detection rates {vf.get('l1', float('nan')):.3f}/{vf.get('l2', float('nan')):.3f}/"
        f"{vf.get('l3', float('nan')):.3f} against {vd.get('l1', float('nan')):.3f}/{vd.get('l2', float('nan')):.3f}/"
        f"{vd.get('l3', float('nan')):.3f} with the defaults.",
        "",
        f"Raw JSON: `{a.json_dir}/*.json` (not committed).",
        "",
    ]
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(a.out)), suffix=".partial")
    with os.fdopen(fd, "w") as f:
        f.write("\n".join(lines))
    os.replace(tmp, a.out)


if __name__ == "__main__":
    main()
