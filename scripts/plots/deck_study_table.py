#!/usr/bin/python3
"""reports/deck_motion/README.md from the JSON of bench/sim/deck_study (scripts/deck_study.sh).

    deck_study_table.py DIR DATE COMMAND... > DIR/README.md

Reads DIR/ours_ss4.json, ours_ss4_waves.json, ours_ss5_8mps.json (as flown + camera-only replay)
and DIR/ship_gps_lost_landing_ours.json (closed loop, ship GPS/INS lost from IBVS 1 on), writes
every target of issue 18 beside the measured figure (met / SHORT and by how much), then the
detail tables, then DIR/notes.md (hand-written analysis) verbatim. Pure formatting: every number
comes from the JSON.
"""
import json
import os
import sys

WORLDS = [("ours_ss4", "paper_ss4 (model A)", "A"), ("ours_ss4_waves", "ss4_waves (model B)", "B"),
          ("ours_ss5_8mps", "ss5_8mps (model B)", "B")]
FAULT = "ship_gps_lost_landing_ours"
STATES = ["Rendezvous", "Ibvs1", "Ibvs2", "Ibvs3", "Hold", "Rising", "Terminal", "Landing_no_live_estimate", "all"]


def f(x, nd=3):
    return "–" if x is None else f"{x:.{nd}f}"


def verdict_max(x, target):
    if x is None:
        return "no data"
    if x <= target:
        return "met"
    return f"**SHORT** ({x / target:.1f}× the bound, +{x - target:.3g})"


def verdict_band(x, lo, hi):
    if x is None:
        return "no data"
    if lo <= x <= hi:
        return "met"
    side = f"{lo - x:.3g} below" if x < lo else f"{x - hi:.3g} above"
    return f"**SHORT** ({side})"


def main():
    d, date, cmds = sys.argv[1], sys.argv[2], sys.argv[3:]
    J = {}
    for name in [w for w, _, _ in WORLDS] + [FAULT]:
        p = os.path.join(d, name + ".json")
        if os.path.exists(p):
            with open(p) as fh:
                J[name] = json.load(fh)
    out = []
    w = out.append
    w("# Deck motion: the measured study (issue 18)\n")
    w(f"Produced {date} by `bash scripts/deck_study.sh` (bench/sim/deck_study.cpp; this file by "
      "scripts/plots/deck_study_table.py from the JSON beside it). Closed-loop landings of ours "
      "(`estimator.model = \"deck\"`, configs/stacks/ours.toml), each recorded, turned into a dataset "
      "(`io::dataset_from_world`) and replayed (`replay::run_replay`); every figure pools the squared "
      "errors and counts of every scored tick of every run (not a mean of per-run RMSEs). "
      "A benchmark-style study, not a timed test. Nothing was tuned for it.\n")
    w("![forecast cone](cone.png)\n")
    w("*The first ours_ss4 landing (seed 9000): the pad's true heave (black) and the forecasts made 1, 2, 3 s "
      "before, drawn at the time they forecast, with their 95 % bands (cone.csv, `--cone-csv`).*\n")
    w("Commands:\n")
    w("```")
    for c in cmds:
        w(c)
    w("```\n")
    any_j = next(iter(J.values()), None)
    if any_j:
        s = any_j["seeds"]
        w(f"Seeds {s['first']}–{s['last']} ({s['runs']} runs per scenario), the same for every scenario.\n")
    w("Modes: **as flown** = the recorded dataset (ship GPS/INS + camera + UAV navigation; the replay "
      "reproduces the flight's estimates bit for bit, `replay_mismatched_ticks` = 0 in every JSON); "
      "**camera-only replay** = the same datasets with `ship_nav` cleared (the UAV's recorded flight "
      "stays, the estimator runs on camera + UAV GPS/INS alone, from t = 0); **GPS lost (closed loop)** "
      "= `configs/faults/ship_gps_lost_landing.toml` + overlay `configs/stacks/ours.toml`, ship GPS/INS "
      "lost from the first entry into IBVS 1 to the end, flown (paper_ss4's world).\n")
    w("IBVS 2 and 3: ours has `mission.final_ibvs_level = 1`: after IBVS 1 the terminal phase (mission "
      "state Landing, `StackStep::terminal_active`) takes over, so IBVS 2 and 3 never run; the issue's "
      "\"IBVS 2 and 3\" rows are given here for **IBVS 1** and the **terminal phase**.\n")

    # ---------------------------------------------------------------- targets
    w("## Every target beside the measured figure\n")
    w("| target | scenario | mode | measured | verdict |")
    w("|---|---|---|---|---|")
    for name, label, model in WORLDS:
        if name not in J:
            continue
        fc = J[name]["as_flown"]["forecast"][1]
        bound = 0.3 if model == "A" else 0.5
        w(f"| forecast RMSE at h = 2 s ≤ {bound} × constant velocity (model {model}) | {label} | as flown | "
          f"{f(fc['ratio_to_const_velocity'])} ({f(fc['rmse_m'])} m vs {f(fc['const_velocity_rmse_m'])} m; "
          f"persistence {f(fc['persistence_rmse_m'])} m) | {verdict_max(fc['ratio_to_const_velocity'], bound)} |")
    for name, label, model in WORLDS:
        if name not in J:
            continue
        for fc in J[name]["as_flown"]["forecast"]:
            w(f"| 95 % interval holds the truth 90–98 %, h = {fc['h_s']:.0f} s | {label} | as flown | "
              f"{f(100 * fc['coverage_95'], 1)} % | {verdict_band(fc['coverage_95'], 0.90, 0.98)} |")
    for name, label, model in WORLDS:
        if name not in J:
            continue
        a = J[name]["as_flown"]["attitude"]["ins_live"]
        for ang in ("roll", "pitch"):
            x = a[f"{ang}_rmse_deg"]
            w(f"| deck {ang} RMSE ≤ 0.5° with the INS | {label} | as flown (INS live, {a['ticks']} ticks) | "
              f"{f(x)}° | {verdict_max(x, 0.5)} |")
    for name, label, mode, key in [(n, l, "camera-only replay", "camera_only_replay") for n, l, _ in WORLDS] + \
            [(FAULT, "paper_ss4, ship GPS lost", "GPS lost (closed loop)", "as_flown")]:
        if name not in J or key not in J[name]:
            continue
        a = J[name][key]["attitude"]["camera_only_below_5m"]
        for ang in ("roll", "pitch"):
            x = a[f"{ang}_rmse_deg"]
            w(f"| deck {ang} RMSE ≤ 1.5° camera-only below 5 m | {label} | {mode} ({a['ticks']} ticks) | "
              f"{f(x)}° | {verdict_max(x, 1.5)} |")
    for name, label, _ in WORLDS:
        if name not in J:
            continue
        v = J[name]["as_flown"]["velocity"]["all_valid_ticks"]
        for st, stl in (("Ibvs1", "IBVS 1"), ("Terminal", "terminal")):
            r = v.get(st)
            if not r:
                continue
            x = r["rmse_horizontal_mps"]
            w(f"| pad horizontal velocity RMSE ≤ 0.05 m/s, ship GPS + camera, {stl} | {label} | as flown "
              f"({r['ticks']} ticks) | {f(x)} m/s (N {f(r['rmse_N_mps'])}, E {f(r['rmse_E_mps'])}) | "
              f"{verdict_max(x, 0.05)} |")
    for name, label, mode, key, sub in [(FAULT, "paper_ss4, ship GPS lost", "GPS lost (closed loop), camera-only ticks",
                                         "as_flown", "camera_only_ticks")] + \
            [(n, l, "camera-only replay", "camera_only_replay", "camera_only_ticks") for n, l, _ in WORLDS]:
        if name not in J or key not in J[name]:
            continue
        v = J[name][key]["velocity"][sub] or {}
        for st, stl in (("Ibvs1", "IBVS 1"), ("Terminal", "terminal")):
            r = v.get(st)
            if not r:
                continue
            x = r["rmse_horizontal_mps"]
            w(f"| pad horizontal velocity RMSE ≤ 0.15 m/s camera-only, {stl} | {label} | {mode} ({r['ticks']} ticks) | "
              f"{f(x)} m/s (N {f(r['rmse_N_mps'])}, E {f(r['rmse_E_mps'])}) | {verdict_max(x, 0.15)} |")
    for name, label, _ in WORLDS + [(FAULT, "paper_ss4, ship GPS lost", "")]:
        if name not in J:
            continue
        m = J[name]["as_flown"]
        rows = [("NEES pad (p, v) north/east", m["nees"]["horizontal_p_v_NE"]),
                ("NEES pad down velocity", m["nees"]["pad_vd"]),
                ("NEES pad down position", m["nees"]["pad_d"]),
                ("NEES deck roll/pitch", m["attitude"]["all"]["nees"])]
        rows += [(f"NIS {k}", v) for k, v in sorted(m["nis"].items())]
        mode = "as flown" if name != FAULT else "GPS lost (closed loop)"
        for what, s in rows:
            w(f"| {what} mean within 0.5–2 × dof | {label} | {mode} | {f(s['mean'], 2)} / {f(s['dof'], 2)} dof = "
              f"{f(s['ratio_to_dof'], 2)} × | {verdict_band(s['ratio_to_dof'], 0.5, 2.0)} |")
    w("")
    w("Velocity: the bound is judged on the RMSE of the horizontal error vector, sqrt(mean(e_N² + e_E²)); "
      "the per-axis RMSEs (N, E) are beside it, each √2 smaller for an isotropic error. NIS dof: a step's "
      "summed updates' dof (ship GPS/INS: position + velocity axes; camera: north, east, down + attitude "
      "when the pose gives it), averaged; the ratio is mean NIS / mean dof.\n")

    # ---------------------------------------------------------------- details
    w("## Forecast of the heave displacement d(t + h) − d(t)\n")
    w("| scenario | mode | h [s] | ticks | RMSE [m] | persistence [m] | const. velocity [m] | ratio to CV | "
      "per-run ratio p10/p50/p90 | coverage 95 % | mean σ [m] |")
    w("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, label, mode, key in _modes(J):
        for fc in J[name][key]["forecast"]:
            q = fc["per_run_ratio_to_const_velocity"]
            qs = "–" if not q else f"{q['p10']:.3f}/{q['p50']:.3f}/{q['p90']:.3f}"
            w(f"| {label} | {mode} | {fc['h_s']:.0f} | {fc['ticks']} | {f(fc['rmse_m'])} | {f(fc['persistence_rmse_m'])} | "
              f"{f(fc['const_velocity_rmse_m'])} | {f(fc['ratio_to_const_velocity'])} | {qs} | "
              f"{f(100 * fc['coverage_95'] if fc['coverage_95'] is not None else None, 1)} % | {f(fc['sigma_mean_m'])} |")
    w("")
    w("### The forecast by the time since it first became valid in the run\n")
    w("Recomputed from the replayed steps (the same rule as replay's score; the totals equal the table above). "
      "The interval's empirical calibration (docs/deck-motion.md) starts from few past errors.\n")
    w("| scenario | mode | h [s] | age [s] | ticks | RMSE [m] | coverage 95 % | mean σ [m] |")
    w("|---|---|---|---|---|---|---|---|")
    for name, label, mode, key in _modes(J):
        for fc in J[name][key]["forecast"]:
            for a in fc.get("by_age_since_valid", []):
                age = f"{a['from_s']:.0f}–{a['to_s']:.0f}" if a["to_s"] is not None else f"≥ {a['from_s']:.0f}"
                cov = None if a["coverage_95"] is None else 100 * a["coverage_95"]
                w(f"| {label} | {mode} | {fc['h_s']:.0f} | {age} | {a['ticks']} | {f(a['rmse_m'])} | {f(cov, 1)} % | "
                  f"{f(a['sigma_mean_m'])} |")
    w("")
    w("## Deck roll and pitch\n")
    w("| scenario | mode | ticks class | ticks | roll RMSE [°] | pitch RMSE [°] | NEES (2 dof) |")
    w("|---|---|---|---|---|---|---|")
    for name, label, mode, key in _modes(J):
        for cls, a in J[name][key]["attitude"].items():
            if a["ticks"] == 0:
                continue
            w(f"| {label} | {mode} | {cls} | {a['ticks']} | {f(a['roll_rmse_deg'])} | {f(a['pitch_rmse_deg'])} | "
              f"{f(a['nees']['mean'], 2)} |")
    w("")
    w("## Pad horizontal velocity by the state flown\n")
    w("`Terminal`: the terminal phase ran (Landing, ours); `Landing_no_live_estimate`: Landing ticks where no "
      "source was live and the stack held on the last live velocity. Camera-only ticks: no ship GPS/INS "
      "sample within its timeout.\n")
    w("The ship GPS/INS velocity samples themselves against the truth at their time (the sensor's own "
      "error; white, `world.ship_nav.sigma_vel_mps`):\n")
    w("| scenario | samples | RMSE horiz. [m/s] | RMSE N [m/s] | RMSE E [m/s] |")
    w("|---|---|---|---|---|")
    for name, label, _ in WORLDS + [(FAULT, "paper_ss4, ship GPS lost", "")]:
        if name in J and "ship_gps_velocity_samples" in J[name]:
            r = J[name]["ship_gps_velocity_samples"]
            w(f"| {label} | {r['samples']} | {f(r['rmse_horizontal_mps'])} | {f(r['rmse_N_mps'])} | {f(r['rmse_E_mps'])} |")
    w("")
    w("| scenario | mode | ticks | state | n | RMSE horiz. [m/s] | RMSE N [m/s] | RMSE E [m/s] | NEES (4 dof) |")
    w("|---|---|---|---|---|---|---|---|---|")
    for name, label, mode, key in _modes(J):
        for sub, subl in (("all_valid_ticks", "all"), ("camera_only_ticks", "camera-only")):
            v = J[name][key]["velocity"][sub] or {}
            for st in STATES:
                r = v.get(st)
                if r:
                    w(f"| {label} | {mode} | {subl} | {st} | {r['ticks']} | {f(r['rmse_horizontal_mps'])} | "
                      f"{f(r['rmse_N_mps'])} | {f(r['rmse_E_mps'])} | {f(r['nees4']['mean'], 2)} |")
    w("")
    w("## NEES and NIS, every mode\n")
    w("| scenario | mode | statistic | n | mean | dof | ratio |")
    w("|---|---|---|---|---|---|---|")
    for name, label, mode, key in _modes(J):
        m = J[name][key]
        rows = [(f"NEES {k}", v) for k, v in m["nees"].items()] + [("NEES deck roll/pitch", m["attitude"]["all"]["nees"])]
        rows += [(f"NIS {k}", v) for k, v in sorted(m["nis"].items())]
        for what, s in rows:
            w(f"| {label} | {mode} | {what} | {s['n']} | {f(s['mean'], 2)} | {f(s['dof'], 2)} | {f(s['ratio_to_dof'], 2)} |")
    w("")
    w("## Outcomes of the flown landings\n")
    w("| scenario | runs | touchdowns | successes | commits | wave-offs | pad down-velocity RMSE as flown [m/s] |")
    w("|---|---|---|---|---|---|---|")
    for name, label, _ in WORLDS + [(FAULT, "paper_ss4, ship GPS lost", "")]:
        if name in J:
            o, s = J[name]["outcomes"], J[name]["seeds"]
            w(f"| {label} | {s['runs']} | {o['touchdowns']} | {o['successes']} | {o['commits']} | {o['wave_offs']} | "
              f"{f(J[name]['as_flown']['pad_vd_rmse_mps'])} |")
    w("")
    notes = os.path.join(d, "notes.md")
    if os.path.exists(notes):
        with open(notes) as fh:
            w(fh.read().rstrip() + "\n")
    print("\n".join(out))


def _modes(J):
    for name, label, _ in WORLDS:
        if name in J:
            yield name, label, "as flown", "as_flown"
            if "camera_only_replay" in J[name]:
                yield name, label, "camera-only replay", "camera_only_replay"
    if FAULT in J:
        yield FAULT, "paper_ss4, ship GPS lost", "GPS lost (closed loop)", "as_flown"


if __name__ == "__main__":
    main()
