"""Figures of a simulated landing (one dataset directory) and of a Monte Carlo (runs.csv).
Every function takes what it plots and a ffplot.Figures to save into; columns are read by name
(lib/io/log_format.hpp and the sim verb's runs.csv)."""

import math
import os

import numpy as np

import ffplot
from ffplot import Table, no_data, shade_states

SECTION_RUN = "One landing"
SECTION_MC = "Monte Carlo"


def _dataset(dataset_dir):
    d = {}
    for name in ("truth", "commands", "events"):
        p = os.path.join(dataset_dir, name + ".csv")
        d[name] = Table(p) if os.path.exists(p) else None
    return d


def ship_motion(figs, truth, label):
    """Paper Fig. 10: the six ship motions. Surge and sway are along and across the mean course,
    with the mean forward motion removed (a straight-line fit); heave is up."""
    fig = figs.new(900, 720)
    axes = fig.subplots(3, 2, sharex=True)
    if truth is None or len(truth) < 3:
        for ax in axes.flat:
            no_data(ax, "no truth.csv")
    else:
        t = truth.num("t_s")
        n, e, dn = truth.num("ship_n_m"), truth.num("ship_e_m"), truth.num("ship_d_m")
        yaw = truth.num("ship_yaw_rad")
        psi = math.atan2(np.nanmean(np.sin(yaw)), np.nanmean(np.cos(yaw)))
        along = n * math.cos(psi) + e * math.sin(psi)
        across = -n * math.sin(psi) + e * math.cos(psi)

        def detrend(y):
            ok = np.isfinite(y)
            if ok.sum() < 2:
                return y
            c = np.polyfit(t[ok], y[ok], 1)
            return y - np.polyval(c, t)

        speed = np.polyfit(t, along, 1)[0] if len(t) > 1 else float("nan")
        series = [
            ("surge [m]", detrend(along)),
            ("roll [deg]", np.degrees(truth.num("ship_roll_rad"))),
            ("sway [m]", detrend(across)),
            ("pitch [deg]", np.degrees(truth.num("ship_pitch_rad"))),
            ("heave (up) [m]", -(dn - np.nanmean(dn))),
            ("yaw about course [deg]", np.degrees(np.unwrap(yaw) - psi)),
        ]
        for ax, (name, y) in zip(axes.flat, series):
            ax.plot(t, y, lw=1.0, color="#08519c")
            ax.set_ylabel(name)
            ax.grid(alpha=0.3)
        for ax in axes[-1]:
            ax.set_xlabel("t [s]")
        fig.suptitle("Ship motion (%s), mean speed %.2f m/s" % (label, speed))
    fig.tight_layout()
    figs.save(fig, "ship_motion.png", SECTION_RUN, "Ship motion (paper Fig. 10)",
              "Surge, sway, heave, roll, pitch and yaw of the ship during the landing (surge and sway "
              "about the mean course, forward motion removed).")


def altitude(figs, truth, commands, label):
    """Paper Fig. 11: UAV altitude and deck (pad) altitude, shaded by mission state."""
    fig = figs.new(900, 450)
    ax = fig.subplots()
    if truth is None or len(truth) == 0:
        no_data(ax, "no truth.csv")
    else:
        t = truth.num("t_s")
        if commands is not None and len(commands):
            shade_states(ax, commands.num("t_s"), commands.text("state"))
        ax.plot(t, -truth.num("uav_d_m"), color="#08306b", lw=1.3, label="UAV")
        ax.plot(t, -truth.num("pad_d_m"), color="#a50f15", lw=1.0, label="deck (pad centre)")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("altitude above sea level [m]")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8, ncol=3)
        ax.set_title("UAV and deck altitude (%s)" % label)
    fig.tight_layout()
    figs.save(fig, "altitude.png", SECTION_RUN, "UAV and deck altitude (paper Fig. 11)",
              "Altitude of the UAV and of the pad centre (ground truth); the background shows the "
              "mission state.")


def horizontal_error(figs, truth, commands, label):
    """Paper Fig. 12: horizontal position of the UAV relative to the pad centre."""
    fig = figs.new(900, 560)
    a1, a2 = fig.subplots(2, 1, sharex=True)
    if truth is None or len(truth) == 0:
        no_data(a1, "no truth.csv")
        no_data(a2, "no truth.csv")
    else:
        t = truth.num("t_s")
        dn = truth.num("uav_n_m") - truth.num("pad_n_m")
        de = truth.num("uav_e_m") - truth.num("pad_e_m")
        if commands is not None and len(commands):
            shade_states(a1, commands.num("t_s"), commands.text("state"), legend=False)
            shade_states(a2, commands.num("t_s"), commands.text("state"))
        a1.plot(t, dn, lw=1.1, label="north")
        a1.plot(t, de, lw=1.1, label="east")
        a1.set_ylabel("UAV - pad [m]")
        a1.legend(loc="upper right", fontsize=8)
        a1.grid(alpha=0.3)
        h = np.hypot(dn, de)
        a2.semilogy(t, np.maximum(h, 1e-3), color="k", lw=1.1, label="horizontal distance")
        a2.set_ylabel("horizontal error [m]")
        a2.set_xlabel("t [s]")
        a2.grid(alpha=0.3, which="both")
        a2.legend(loc="upper right", fontsize=8, ncol=4)
        a1.set_title("Horizontal error, UAV to pad centre (%s); final %.2f m" % (label, h[-1]))
    fig.tight_layout()
    figs.save(fig, "horizontal_error.png", SECTION_RUN, "Horizontal error (paper Fig. 12)",
              "North and east offset of the UAV from the pad centre, and the horizontal distance "
              "(log scale), ground truth.")


def timeline(figs, commands, events, label):
    """State-machine timeline: state per control tick, and which pad levels are visible."""
    fig = figs.new(900, 450)
    a1, a2 = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    if commands is None or len(commands) == 0:
        no_data(a1, "no commands.csv")
        no_data(a2, "no commands.csv")
    else:
        t = commands.num("t_s")
        st = commands.text("state")
        idx = np.array([ffplot.STATES.index(s) if s in ffplot.STATES else -1 for s in st], dtype=float)
        a1.step(t, idx, where="post", color="k", lw=1.2)
        for s, c in ffplot.STATE_COLORS.items():
            m = np.array([x == s for x in st])
            if m.any():
                a1.scatter(t[m], idx[m], s=6, color=c, zorder=3)
        a1.set_yticks(range(len(ffplot.STATES)))
        a1.set_yticklabels(ffplot.STATES)
        a1.set_ylim(-0.5, len(ffplot.STATES) - 0.5)
        a1.grid(alpha=0.3)
        if events is not None and len(events):
            for te, reason in zip(events.num("t_s"), events.text("reason")):
                a1.axvline(te, color="#999", lw=0.6, ls=":")
        a1.set_title("State machine (%s)" % label)
        for lvl in (1, 2, 3):
            col = "vis%d" % lvl
            if commands.has(col):
                v = commands.num(col) > 0.5
                a2.fill_between(t, lvl - 0.4, lvl + 0.4, where=v, step="post",
                                color=ffplot.LEVEL_COLORS[lvl], lw=0)
        a2.set_yticks([1, 2, 3])
        a2.set_yticklabels(["level 1", "level 2", "level 3"])
        a2.set_ylim(0.4, 3.6)
        a2.set_xlabel("t [s]")
        a2.set_ylabel("visible")
        a2.grid(alpha=0.3)
    fig.tight_layout()
    figs.save(fig, "timeline.png", SECTION_RUN, "State-machine timeline",
              "Mission state at each control tick (dotted lines: transitions in events.csv) and "
              "the pad levels whose four features are complete in the camera frame.")


def ship_velocity(figs, commands, truth, label):
    """Estimated (fused) against true ship (pad) velocity, with the filter's +-2 sigma."""
    fig = figs.new(900, 560)
    axes = fig.subplots(2, 1, sharex=True)
    if commands is None or len(commands) == 0:
        for ax in axes:
            no_data(ax, "no commands.csv")
    else:
        t = commands.num("t_s")
        for ax, comp, name in zip(axes, ("vn", "ve"), ("north", "east")):
            est = commands.num("est_%s_mps" % comp)
            var = commands.num("est_var_%s_m2s2" % comp)
            sd = np.sqrt(np.maximum(var, 0.0))
            ax.fill_between(t, est - 2 * sd, est + 2 * sd, color="#9ecae1", alpha=0.6, lw=0,
                            label="estimate +- 2 sigma")
            ax.plot(t, est, color="#08519c", lw=1.0, label="estimate (fused)")
            inside = float("nan")
            if truth is not None and len(truth):
                tt = truth.num("t_s")
                tv = np.interp(t, tt, truth.num("pad_%s_mps" % comp))
                ax.plot(t, tv, color="#a50f15", lw=0.9, label="truth (pad)")
                ok = np.isfinite(est) & np.isfinite(sd)
                if ok.any():
                    inside = 100.0 * np.mean(np.abs(est[ok] - tv[ok]) <= 2 * sd[ok])
            ax.set_ylabel("v %s [m/s]" % name)
            ax.grid(alpha=0.3)
            ax.legend(loc="upper right", fontsize=8, ncol=3,
                      title=None if math.isnan(inside) else "truth within 2 sigma: %.0f %%" % inside,
                      title_fontsize=8)
            ok = np.isfinite(est)
            if ok.any():  # keep the start-up transient from flattening the plot
                lo, hi = np.nanpercentile(est[ok], [1, 99])
                pad = max(0.5, 0.3 * (hi - lo))
                ax.set_ylim(lo - pad, hi + pad)
        axes[-1].set_xlabel("t [s]")
        axes[0].set_title("Ship velocity, estimated against true (%s)" % label)
    fig.tight_layout()
    figs.save(fig, "ship_velocity.png", SECTION_RUN, "Ship velocity: estimate against truth",
              "Fused ship velocity estimate (the feed-forward term) with +-2 sigma from its "
              "covariance, and the true pad velocity.")


def nis(figs, commands, dof, label, name="nis.png", section=SECTION_RUN):
    """NIS of the GPS and camera filters at each update, with the two-sided 95 % chi-square band."""
    fig = figs.new(900, 560)
    axes = fig.subplots(2, 1, sharex=True)
    cols = (("nis_gps", "GPS filter", dof.get("gps", 4)), ("nis_cam", "camera filter", dof.get("cam", 2)))
    for ax, (col, title, k) in zip(axes, cols):
        if commands is None or not commands.has(col):
            no_data(ax, "no %s column" % col)
            continue
        t = commands.num("t_s")
        v = commands.num(col)
        ok = np.isfinite(v) & (v > 0)
        lo, hi = ffplot.chi2_quantile(0.025, k), ffplot.chi2_quantile(0.975, k)
        ax.axhspan(lo, hi, color="#c7e9c0", alpha=0.7, lw=0, label="95 %% band, %d dof" % k)
        if ok.any():
            inside = 100.0 * np.mean((v[ok] >= lo) & (v[ok] <= hi))
            ax.semilogy(t[ok], v[ok], ".", ms=2.5, color="#08519c",
                        label="NIS (%d updates, %.0f %% inside, mean %.2f)" % (ok.sum(), inside, np.mean(v[ok])))
            ax.axhline(k, color="#238b45", lw=0.8, ls="--")
        else:
            ax.set_yscale("log")
            ax.text(0.5, 0.5, "no updates", ha="center", va="center", transform=ax.transAxes, color="#b00")
        ax.set_ylabel("NIS, %s" % title)
        ax.grid(alpha=0.3, which="both")
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title("Normalised innovation squared (%s)" % label)
    fig.tight_layout()
    figs.save(fig, name, section, "NIS with its 95 % band",
              "Normalised innovation squared of each filter update; a consistent filter keeps 95 % "
              "of the points inside the band (dashed: the expected value, the degrees of freedom).")


def _pad_tags(pad_csv):
    tags = Table(pad_csv)
    return [dict(id=int(i), level=int(l), slot=int(s), x=x, y=y, size=z) for i, l, s, x, y, z in zip(
        tags.num("id"), tags.num("level"), tags.num("slot"), tags.num("x_D_m"), tags.num("y_D_m"),
        tags.num("size_m"))]


def touchdowns(figs, runs, pad_csv, paper=None, name="touchdowns.png"):
    """Paper Fig. 13: touchdown points of all runs on the pad, drawn to scale in the pad frame
    (x bow up, y starboard right)."""
    from matplotlib.patches import Circle, Polygon, Rectangle

    fig = figs.new(720, 720)
    ax = fig.subplots()
    tags = _pad_tags(pad_csv)
    for tg in tags:
        c = ffplot.LEVEL_COLORS.get(tg["level"], "k")
        h = 0.5 * tg["size"]
        ax.add_patch(Rectangle((tg["y"] - h, tg["x"] - h), tg["size"], tg["size"], facecolor=c, alpha=0.25,
                               edgecolor=c, lw=1.2))
        ax.text(tg["y"], tg["x"], str(tg["id"]), ha="center", va="center", fontsize=7, color=c)
    for lvl in (1, 2):
        pts = sorted([t for t in tags if t["level"] == lvl], key=lambda t: t["slot"])
        if len(pts) == 4:
            side = math.hypot(pts[0]["x"] - pts[1]["x"], pts[0]["y"] - pts[1]["y"])
            ax.add_patch(Polygon([(t["y"], t["x"]) for t in pts], closed=True, fill=False, ls="--",
                                 edgecolor=ffplot.LEVEL_COLORS[lvl], lw=1.0,
                                 label="level %d features (%.2f m square)" % (lvl, side)))
    l3 = [t for t in tags if t["level"] == 3]
    if l3:
        ax.plot([], [], color=ffplot.LEVEL_COLORS[3], lw=3, alpha=0.5,
                label="level 3 tag (%.2f m, its corners)" % l3[0]["size"])
    x = runs.num("touchdown_x_D_m")
    y = runs.num("touchdown_y_D_m")
    ok = np.isfinite(x) & np.isfinite(y)
    succ = runs.num("success") > 0.5 if runs.has("success") else np.ones(len(runs), bool)
    reach = 1.6
    if ok.any():
        ax.scatter(y[ok & succ], x[ok & succ], s=28, marker="x", color="k", zorder=5,
                   label="touchdown, success (%d)" % (ok & succ).sum())
        if (ok & ~succ).any():
            ax.scatter(y[ok & ~succ], x[ok & ~succ], s=30, marker="o", facecolor="none", edgecolor="#d62728",
                       zorder=5, label="touchdown, failed check (%d)" % (ok & ~succ).sum())
        err = np.hypot(x[ok], y[ok])
        ax.add_patch(Circle((0, 0), np.mean(err), fill=False, color="k", ls=":", lw=1.0,
                            label="our mean error %.2f m" % np.mean(err)))
        reach = max(reach, min(6.0, 1.1 * float(np.max(np.abs(np.concatenate([x[ok], y[ok]]))))))
    else:
        ax.text(0, -1.3, "no touchdowns", ha="center", color="#b00")
    if paper:
        ax.add_patch(Circle((0, 0), paper["mean_m"], fill=False, color="#756bb1", ls="-.", lw=1.0,
                            label="paper mean error %.2f m" % paper["mean_m"]))
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)
    ax.set_aspect("equal")
    ax.set_xlabel("y_D, starboard [m]")
    ax.set_ylabel("x_D, bow [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=7)
    ax.set_title("Touchdown points on the pad, %d of %d runs" % (ok.sum(), len(runs)))
    fig.tight_layout()
    figs.save(fig, name, SECTION_MC, "Touchdown points (paper Fig. 13)",
              "Touchdown point of every run in the pad frame, the pad's tags and its level-1 and "
              "level-2 feature squares drawn to scale.")


def histograms(figs, runs, paper=None):
    """Monte-Carlo histograms: touchdown error, vertical impact speed, time to land, terminations."""
    fig = figs.new(900, 640)
    axes = fig.subplots(2, 2)
    specs = (("touchdown_error_m", "touchdown error [m]", "#3182bd"),
             ("vz_rel_mps", "|vertical speed rel. deck| at touchdown [m/s]", "#e6550d"),
             ("t_touchdown_s", "time to touchdown [s]", "#31a354"))
    for ax, (col, xl, c) in zip(axes.flat, specs):
        v = np.abs(runs.num(col)) if runs.has(col) else np.array([])
        v = v[np.isfinite(v)]
        if len(v) == 0:
            no_data(ax, "no touchdowns")
            ax.set_xlabel(xl)
            continue
        bins = max(5, min(30, int(math.sqrt(len(v))) + 3))
        ax.hist(v, bins=bins, color=c, alpha=0.8, edgecolor="white")
        ax.axvline(np.mean(v), color="k", lw=1.0, label="mean %.2f" % np.mean(v))
        if paper and col == "touchdown_error_m":
            ax.axvline(paper["mean_m"], color="#756bb1", ls="-.", lw=1.0, label="paper mean %.2f" % paper["mean_m"])
        ax.set_xlabel(xl)
        ax.set_ylabel("runs")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    ax = axes.flat[3]
    if runs.has("termination"):
        names = runs.text("termination")
        kinds = sorted(set(names))
        counts = [names.count(k) for k in kinds]
        ax.bar(range(len(kinds)), counts, color="#756bb1")
        ax.set_xticks(range(len(kinds)))
        ax.set_xticklabels(kinds, rotation=20, fontsize=8)
        ax.set_ylabel("runs")
        ax.set_title("how runs ended", fontsize=9)
    else:
        no_data(ax, "no termination column")
    fig.suptitle("Monte Carlo, %d runs" % len(runs))
    fig.tight_layout()
    figs.save(fig, "histograms.png", SECTION_MC, "Monte-Carlo histograms",
              "Distribution over runs of the touchdown error, the vertical speed relative to the "
              "deck at contact and the time to touchdown, and how the runs ended.")


def dataset_figures(figs, dataset_dir, dof, label):
    d = _dataset(dataset_dir)
    ship_motion(figs, d["truth"], label)
    altitude(figs, d["truth"], d["commands"], label)
    horizontal_error(figs, d["truth"], d["commands"], label)
    timeline(figs, d["commands"], d["events"], label)
    ship_velocity(figs, d["commands"], d["truth"], label)
    nis(figs, d["commands"], dof, label)
