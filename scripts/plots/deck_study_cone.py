#!/usr/bin/python3
"""One landing's heave forecast cone (reports/deck_motion/cone.png): the pad's true heave and the
forecasts made h = 1, 2, 3 s earlier, each drawn at the time it forecasts with its 95 % band
(mean +- 1.96 sigma of the displacement).

    /usr/bin/python3 scripts/plots/deck_study_cone.py CONE.csv OUT.png [TITLE]

CONE.csv: written by `deck_study --cone-csv` (bench/sim/deck_study.cpp, write_cone). Heave is
drawn up positive (minus the W-down displacement).
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import ffplot  # noqa: E402  (sets the Agg backend before pyplot)
import matplotlib.pyplot as plt  # noqa: E402


def main():
    src, out, title, rows = ffplot.csv_figure_args(__doc__)
    t = [float(r["t_s"]) for r in rows]
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(t, [-float(r["d_true_m"]) for r in rows], "k-", lw=1.2, label="true heave")
    for h, colour in ((1, "tab:green"), (2, "tab:blue"), (3, "tab:red")):
        tt, m, lo, hi = [], [], [], []
        for r, ti in zip(rows, t):
            d, s = float(r[f"fc{h}_d_m"]), float(r[f"fc{h}_sigma_m"])
            if math.isnan(d):
                continue
            tt.append(ti + h)
            m.append(-d)
            lo.append(-d - 1.96 * s)
            hi.append(-d + 1.96 * s)
        if tt:
            ax.plot(tt, m, "-", color=colour, lw=0.9, label=f"forecast made {h} s before")
            ax.fill_between(tt, lo, hi, color=colour, alpha=0.15, lw=0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("pad heave, up from the first tick [m]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
