"""Figures of `ffibvs replay` output (replay.csv, columns io/log_format.hpp kReplayColumns) and of
`ffibvs tune` output (trace.csv: iteration, cost, then Ceres and parameter columns). Columns are
read by name; a missing one gives a panel that says so, not a crash."""


import numpy as np

import ffplot
from ffplot import no_data, shade_states

SECTION_REPLAY = "Replay"
SECTION_TUNE = "Tuning"


def _t_states(rep):
    return rep.num("t_s"), rep.text("state") if rep.has("state") else None


def replay_velocity(figs, rep, label):
    """Fused, GPS and camera ship-velocity estimates against truth, with the fused +-2 sigma."""
    fig = figs.new(900, 560)
    axes = fig.subplots(2, 1, sharex=True)
    t, states = _t_states(rep)
    for ax, comp, name in zip(axes, ("vn", "ve"), ("north", "east")):
        if not rep.has("est_%s_mps" % comp):
            no_data(ax, "no est_%s_mps column" % comp)
            continue
        est = rep.num("est_%s_mps" % comp)
        if rep.has("est_var_%s_m2s2" % comp):
            sd = np.sqrt(np.maximum(rep.num("est_var_%s_m2s2" % comp), 0.0))
            ax.fill_between(t, est - 2 * sd, est + 2 * sd, color="#9ecae1", alpha=0.6, lw=0, label="fused +- 2 sigma")
        ax.plot(t, est, color="#08519c", lw=1.0, label="fused")
        for col, c, lab in (("gps_%s_mps" % comp, "#ff7f0e", "GPS filter"), ("cam_%s_mps" % comp, "#2ca02c", "camera filter")):
            if rep.has(col) and np.isfinite(rep.num(col)).any():
                ax.plot(t, rep.num(col), color=c, lw=0.7, alpha=0.8, label=lab)
        tc = "true_%s_mps" % comp
        if rep.has(tc) and np.isfinite(rep.num(tc)).any():
            ax.plot(t, rep.num(tc), color="#a50f15", lw=0.9, label="truth")
        ok = np.isfinite(est)
        if ok.any():
            lo, hi = np.nanpercentile(est[ok], [1, 99])
            pad = max(0.5, 0.3 * (hi - lo))
            ax.set_ylim(lo - pad, hi + pad)
        ax.set_ylabel("v %s [m/s]" % name)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=7, ncol=5)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title("Replayed ship velocity (%s)" % label)
    fig.tight_layout()
    figs.save(fig, "replay_velocity.png", SECTION_REPLAY, "Replayed ship velocity",
              "Fused estimate with +-2 sigma, the GPS and camera filters' own estimates, and the truth "
              "when the log has one.")


def replay_nis(figs, rep, label):
    """NIS of each source with the 95 % band of its own dof column (nis_gps_dof, nis_cam_dof)."""
    fig = figs.new(900, 560)
    axes = fig.subplots(2, 1, sharex=True)
    t = rep.num("t_s")
    for ax, src, title in zip(axes, ("gps", "cam"), ("GPS filter", "camera filter")):
        col = "nis_%s" % src
        if not rep.has(col):
            no_data(ax, "no %s column" % col)
            continue
        v = rep.num(col)
        dof = rep.num(col + "_dof") if rep.has(col + "_dof") else np.full(len(v), 4.0 if src == "gps" else 2.0)
        ok = np.isfinite(v) & np.isfinite(dof) & (dof > 0)
        if not ok.any():
            ax.set_yscale("log")
            ax.text(0.5, 0.5, "no updates", ha="center", va="center", transform=ax.transAxes, color="#b00")
            ax.set_ylabel("NIS, %s" % title)
            continue
        k = int(np.median(dof[ok]))
        lo, hi = ffplot.chi2_quantile(0.025, k), ffplot.chi2_quantile(0.975, k)
        ax.axhspan(lo, hi, color="#c7e9c0", alpha=0.7, lw=0, label="95 %% band, %d dof" % k)
        vv = np.maximum(v[ok], 1e-6)
        inside = 100.0 * np.mean((v[ok] >= lo) & (v[ok] <= hi))
        ax.semilogy(t[ok], vv, ".", ms=2.5, color="#08519c",
                    label="NIS (%d updates, %.0f %% inside, mean %.2f)" % (ok.sum(), inside, np.mean(v[ok])))
        ax.axhline(k, color="#238b45", lw=0.8, ls="--")
        ax.set_ylabel("NIS, %s" % title)
        ax.grid(alpha=0.3, which="both")
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title("Replayed NIS (%s)" % label)
    fig.tight_layout()
    figs.save(fig, "replay_nis.png", SECTION_REPLAY, "Replayed NIS with its 95 % band",
              "NIS of each filter update in the replay, with the two-sided 95 % chi-square band of "
              "the update's degrees of freedom.")


def replay_commands(figs, rep, label):
    """Replayed velocity commands against the logged ones, shaded by replayed state."""
    fig = figs.new(900, 720)
    axes = fig.subplots(4, 1, sharex=True)
    t, states = _t_states(rep)
    comps = (("vn_mps", "v north [m/s]"), ("ve_mps", "v east [m/s]"), ("vd_mps", "v down [m/s]"),
             ("yaw_rate_radps", "yaw rate [rad/s]"))
    for k, (ax, (c, yl)) in enumerate(zip(axes, comps)):
        if states is not None:
            shade_states(ax, t, states, legend=(k == 0))
        if rep.has("cmd_" + c):
            ax.plot(t, rep.num("cmd_" + c), color="k", lw=1.0, label="replayed")
        else:
            no_data(ax, "no cmd_%s column" % c)
        if rep.has("log_cmd_" + c) and np.isfinite(rep.num("log_cmd_" + c)).any():
            ax.plot(t, rep.num("log_cmd_" + c), color="#e6550d", lw=0.8, ls="--", label="logged")
        ax.set_ylabel(yl, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=7, ncol=5)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title("Replayed commands against the logged ones (%s)" % label)
    fig.tight_layout()
    figs.save(fig, "replay_commands.png", SECTION_REPLAY, "Replayed and logged commands",
              "The velocity and yaw-rate commands of the replayed stack (solid) and those in the log "
              "(dashed); the background shows the replayed mission state.")


STD_TRACE = {"iteration", "cost", "cost_change", "gradient_max_norm", "step_norm", "trust_region_radius",
             "step_is_successful", "runs_simulated"}


def tune_convergence(figs, trace, label):
    """Cost per Ceres iteration, and each tuned parameter relative to its first value."""
    fig = figs.new(900, 640)
    a1, a2 = fig.subplots(2, 1, sharex=True)
    it = trace.num("iteration") if trace.has("iteration") else np.arange(len(trace), dtype=float)
    if trace.has("cost") and np.isfinite(trace.num("cost")).any():
        cost = trace.num("cost")
        a1.semilogy(it, np.maximum(cost, 1e-300), "o-", color="#08519c", ms=3, label="cost")
        if trace.has("step_is_successful"):
            bad = trace.num("step_is_successful") < 0.5
            if bad.any():
                a1.semilogy(it[bad], np.maximum(cost[bad], 1e-300), "x", color="#d62728", label="step rejected")
        a1.set_ylabel("cost")
        a1.grid(alpha=0.3, which="both")
        a1.legend(fontsize=8)
        a1.set_title("Tuning convergence (%s): cost %.4g -> %.4g in %d iterations" % (
            label, cost[np.isfinite(cost)][0], cost[np.isfinite(cost)][-1], len(cost) - 1))
    else:
        no_data(a1, "no cost column")
    params = [c for c in trace.columns if c not in STD_TRACE]
    drawn = 0
    for p in params:
        v = trace.num(p)
        ok = np.isfinite(v)
        if not ok.any():
            continue
        v0 = v[ok][0]
        span = float(np.max(np.abs(v[ok] - v0)))
        # Relative to the initial value; a parameter starting at (numerically) zero is scaled by
        # its largest change instead, so the curve stays readable.
        scale = abs(v0) if abs(v0) > 1e-9 * max(span, 1e-300) and abs(v0) > 1e-12 else max(span, 1e-300)
        a2.plot(it, (v - v0) / scale, "o-", ms=2.5, lw=1.0,
                label="%s (%.4g -> %.4g)%s" % (p, v0, v[ok][-1], "" if scale == abs(v0) else ", / max change"))
        drawn += 1
    if drawn:
        a2.axhline(0, color="#999", lw=0.6)
        a2.set_ylabel("(value - initial) / |initial|")
        a2.grid(alpha=0.3)
        a2.legend(fontsize=7)
    else:
        no_data(a2, "no parameter columns in trace.csv")
    a2.set_xlabel("iteration")
    from matplotlib.ticker import MaxNLocator
    a2.xaxis.set_major_locator(MaxNLocator(integer=True))
    fig.tight_layout()
    figs.save(fig, "tune_convergence.png", SECTION_TUNE, "Tuning convergence",
              "Cost of each Ceres iteration (crosses: rejected steps) and the relative change of each tuned "
              "parameter from its initial value.")


def replay_figures(figs, rep, label):
    replay_velocity(figs, rep, label)
    replay_nis(figs, rep, label)
    replay_commands(figs, rep, label)
