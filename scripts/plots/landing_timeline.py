#!/usr/bin/python3
"""One landing's timeline (issue "Land every time", item 6): the UAV's height above the deck, the
deck's vertical speed with its 2 s forecast (the cone: mean +- 1.96 sigma, drawn at the time it
forecasts), the deck's roll, and the terminal phase's commits and wave-offs.

    /usr/bin/python3 scripts/plots/landing_timeline.py TIMELINE.csv OUT.png [TITLE]

TIMELINE.csv: written by bench/sim/landing_timeline (its header comment lists the columns).
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import ffplot  # noqa: E402  (sets the Agg backend before pyplot)
import matplotlib.pyplot as plt  # noqa: E402


def main():
    src, out, title, rows = ffplot.csv_figure_args(__doc__)
    col = lambda k: [float(r[k]) for r in rows]  # noqa: E731
    t = col("t_s")
    term = [int(r["terminal_state"]) for r in rows]
    commits = [ti for ti, r in zip(t, rows) if r["committed"] == "1"]
    waveoffs = [ti for ti, r in zip(t, rows) if r["waved_off"] == "1"]
    t_term = next((ti for ti, s in zip(t, term) if s >= 0), None)

    fig, ax = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    h_true, h_est = col("h_true_m"), col("h_est_m")
    ax[0].plot(t, h_true, "k-", lw=1.2, label="true")
    ax[0].plot(t, h_est, "C0--", lw=1.0, label="estimate (deck estimator)")
    descend = [h if s == 1 else math.nan for h, s in zip(h_true, term)]
    ax[0].plot(t, descend, "C2-", lw=3, alpha=0.5, label="committed descent")
    ax[0].axhline(0.2, color="0.5", ls=":", lw=0.8)
    ax[0].set_ylabel("UAV above the pad [m]")
    ax[0].set_ylim(bottom=0.0, top=min(8.0, max(h for h in h_true if not math.isnan(h)) + 0.5))

    vd_true = col("vd_pad_true_mps")
    ax[1].plot(t, vd_true, "k-", lw=1.2, label="deck down speed, true")
    ax[1].plot(t, col("vd_pad_est_mps"), "C0--", lw=1.0, label="estimate")
    fc, sg = col("fc2_vd_mps"), col("fc2_sigma_vd_mps")
    t2 = [ti + 2.0 for ti in t]
    lo = [m - 1.96 * s for m, s in zip(fc, sg)]
    hi = [m + 1.96 * s for m, s in zip(fc, sg)]
    ax[1].fill_between(t2, lo, hi, color="C1", alpha=0.25, lw=0, label="2 s forecast, 95 % (drawn at t + 2 s)")
    ax[1].plot(t2, fc, "C1-", lw=0.8)
    ax[1].axhline(0.0, color="0.5", lw=0.5)
    ax[1].set_ylabel("deck down speed [m/s]")

    ax[2].plot(t, col("roll_true_deg"), "k-", lw=1.2, label="deck roll, true")
    ax[2].plot(t, col("roll_est_deg"), "C0--", lw=1.0, label="estimate")
    fr, fs = col("fc2_roll_deg"), col("fc2_sigma_roll_deg")
    ax[2].fill_between(t2, [m - 1.96 * s for m, s in zip(fr, fs)], [m + 1.96 * s for m, s in zip(fr, fs)],
                       color="C1", alpha=0.25, lw=0, label="2 s forecast, 95 %")
    ax[2].set_ylabel("deck roll [deg]")
    ax[2].set_xlabel("time [s]")

    for a in ax:
        for tc in commits:
            a.axvline(tc, color="C2", lw=1.0)
        for tw in waveoffs:
            a.axvline(tw, color="C3", lw=1.0, ls="--")
        if t_term is not None:
            a.axvline(t_term, color="0.3", lw=0.8, ls=":")
        a.grid(alpha=0.3)
    ax[0].plot([], [], color="C2", lw=1.0, label="commit")
    ax[0].plot([], [], color="C3", lw=1.0, ls="--", label="wave-off")
    ax[0].plot([], [], color="0.3", lw=0.8, ls=":", label="terminal phase starts")
    for a in ax:
        a.legend(loc="upper right", fontsize=7, ncol=2)
    ax[0].set_title(title, fontsize=9)
    ax[1].set_xlim(t[0], t[-1])
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
