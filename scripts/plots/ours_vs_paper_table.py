#!/usr/bin/env python3
"""Tables of reports/ours_vs_paper (scripts/ours_vs_paper.sh): the paper's stack and ours per
world from summaries/*.json, and both fault matrices from faults_*.json, against the targets of
the issue "Land every time"."""
import json
import os
import sys

out, runs, fault_runs = sys.argv[1], sys.argv[2], sys.argv[3]
WORLDS = [("paper_ss4", "ours_ss4", "paper's world (Table 1, SS4, 5.14 m/s, stern pad)", 0.995, 0.15, 0.50),
          ("ss4_waves", "ours_ss4_waves", "model B, SS4, 5.14 m/s", 0.995, 0.20, 0.60),
          ("ss5_8mps", "ours_ss5_8mps", "model B, SS5, 8 m/s", 0.98, 0.30, 0.80)]


def load(name):
    with open(os.path.join(out, "summaries", name + ".json")) as f:
        return json.load(f)


def f(v, nd=3):
    return "—" if v is None else f"{v:.{nd}f}"


def met(ok):
    return "met" if ok else "**short**"


print(f"Seeds 9000..{9000 + int(runs) - 1} ({runs} landings per row), `ffibvs sim` defaults otherwise.\n")
print("| world | stack | runs | success (95 % CI) | error mean / max [m] | \\|vz_rel\\| p95 / max [m/s] | time to land [s] | wave-offs (runs) | sea / collisions / timeouts |")
print("|---|---|---|---|---|---|---|---|---|")
checks = []
for paper, ours, label, s_min, e_mean, e_max in WORLDS:
    sp, so = load(paper), load(ours)
    for name, s in (("paper", sp), ("ours", so)):
        ci = s["success_rate_ci95"]
        print(f"| {label} | {name} | {s['runs']} | {100 * s['success_rate']:.1f} % [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}] | "
              f"{f(s['touchdown_error_mean_m'])} / {f(s['touchdown_error_max_m'])} | "
              f"{f(s['touchdown_vz_rel_p95_mps'], 2)} / {f(s['touchdown_vz_rel_max_mps'], 2)} | "
              f"{f(s['mean_time_to_land_s'], 1)} | {s.get('wave_offs', 0)} ({s.get('runs_with_wave_off', 0)}) | "
              f"{s['sea']} / {s['deck_collisions']} / {s['timeouts']} |")
    t_ratio = so["mean_time_to_land_s"] / sp["mean_time_to_land_s"] if sp["mean_time_to_land_s"] else float("nan")
    checks += [
        (f"{ours}: success ≥ {100 * s_min:.1f} %", f"{100 * so['success_rate']:.1f} %", so["success_rate"] >= s_min),
        (f"{ours}: error mean ≤ {e_mean} m", f(so["touchdown_error_mean_m"]), so["touchdown_error_mean_m"] <= e_mean),
        (f"{ours}: error max ≤ {e_max} m", f(so["touchdown_error_max_m"]), so["touchdown_error_max_m"] <= e_max),
        (f"{ours}: \\|vz_rel\\| p95 ≤ 0.5 m/s", f(so["touchdown_vz_rel_p95_mps"], 2), so["touchdown_vz_rel_p95_mps"] <= 0.5),
        (f"{ours}: \\|vz_rel\\| max ≤ 1.0 m/s", f(so["touchdown_vz_rel_max_mps"], 2), so["touchdown_vz_rel_max_mps"] <= 1.0),
        (f"{ours}: no sea, no deck collision", f"{so['sea']} / {so['deck_collisions']}", so["sea"] == 0 and so["deck_collisions"] == 0),
        (f"{ours}: time to land ≤ 1.3 × paper's", f"{t_ratio:.2f} ×", t_ratio <= 1.3),
    ]

print(f"\nFault matrix, {fault_runs} landings per fault (seeds 9000..), both stacks "
      "(`ffibvs faults --dir configs/faults [--stack configs/stacks/ours.toml]`):\n")
print("| fault | paper: success / error mean [m] | ours: success / error mean [m] / \\|vz_rel\\| p95 [m/s] |")
print("|---|---|---|")
fp = {r["name"]: r for r in json.load(open(os.path.join(out, "faults_paper.json")))["faults"]}
fo = {r["name"]: r for r in json.load(open(os.path.join(out, "faults_ours.json")))["faults"]}
for name in fo:
    a, b = fp.get(name, {}), fo[name]
    print(f"| {name} | {100 * a.get('success_rate', 0):.0f} % / {f(a.get('touchdown_error_mean_m'))} | "
          f"{100 * b['success_rate']:.0f} % / {f(b['touchdown_error_mean_m'])} / {f(b['touchdown_vz_rel_p95_mps'], 2)} |")
for name in ("ship_gps_lost_landing", "gusts_8mps"):
    if name in fo:
        b = fo[name]
        checks += [(f"faults, ours, {name}: success ≥ 95 %", f"{100 * b['success_rate']:.0f} %", b["success_rate"] >= 0.95),
                   (f"faults, ours, {name}: error mean ≤ 0.40 m", f(b["touchdown_error_mean_m"]),
                    b["touchdown_error_mean_m"] is not None and b["touchdown_error_mean_m"] <= 0.40)]

print("\nTargets of the issue:\n")
print("| target | measured | |")
print("|---|---|---|")
for what, value, ok in checks:
    print(f"| {what} | {value} | {met(ok)} |")
