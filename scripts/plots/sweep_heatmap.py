"""Heat maps of a sweep (`ffibvs sweep`, docs/sweep.md): success rate (with its 95 % Clopper-Pearson
interval), mean touchdown error and p95 |vz_rel| at touchdown, over the sweep's first two axes
(rows: axis 1, columns: axis 2), each cell's value written in it. Further axes: one panel per
combination of their values, side by side. A sweep with one axis is drawn as a single row. A
list-form sweep is drawn over its keys' distinct values; a combination no cell ran is grey.

    sweep_heatmap.py --sweep DIR/sweep.json --out OUT_DIR     # standalone: OUT_DIR/figures.json
    (or from report_plots.py, kind "sweep", via sweep_figures())

Python 3, matplotlib and numpy only; Agg backend."""

import argparse
import itertools
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import ffplot  # noqa: E402
import numpy as np  # noqa: E402

SECTION = "Sweep heat maps"

# (sweep.json key, title, unit label, colour map, format of the value, scale, higher is better)
METRICS = (
    ("success_rate", "Success rate", "success rate [%]", "RdYlGn", "%.1f %%", 100.0, True),
    ("touchdown_error_mean_m", "Mean touchdown error", "mean touchdown error [m]", "viridis_r", "%.3f m", 1.0, False),
    ("touchdown_vz_rel_p95_mps", "p95 closing speed at touchdown", "p95 |vz_rel| at touchdown [m/s]", "magma_r",
     "%.2f m/s", 1.0, False),
)


def _label(sweep, key, toml_value):
    return toml_value if toml_value is not None else "base"


def _cell_value(cell, key):
    """The TOML literal a cell gave key (None: the base's value)."""
    return cell.get("assignments_toml", {}).get(key)


def layout(sweep):
    """(row axis, column axis, panel axes, panel combinations, lookup) of a sweep: lookup maps a
    tuple of TOML literals (one per axis, None = base) to the cell."""
    axes = sweep["axes"]
    keys = [a["key"] for a in axes]
    lookup = {}
    for c in sweep["cells"]:
        lookup[tuple(_cell_value(c, k) for k in keys)] = c
    # A list-form cell that leaves a key at the base's value sits in that axis's "base" row/column.
    axes = [dict(a, values_toml=list(a["values_toml"]) +
                 ([None] if any(_cell_value(c, a["key"]) is None for c in sweep["cells"]) else []))
            for a in axes]
    row = axes[0] if len(axes) >= 1 else None
    col = axes[1] if len(axes) >= 2 else None
    rest = axes[2:]
    combos = list(itertools.product(*[a["values_toml"] for a in rest])) or [()]
    return row, col, rest, combos, lookup


def _values(axis):
    return axis["values_toml"] if axis else [None]


def heatmap(figs, sweep, metric, name):
    key, title, unit, cmap, fmt, scale, higher_better = metric
    row, col, rest, combos, lookup = layout(sweep)
    rows, cols = _values(row), _values(col)
    panels = len(combos)
    # Multiples of 25 px: w / DPI is exact in binary, so the PNG is exactly w x h.
    w = 25 * math.ceil(min(1800, 260 + panels * (140 + 120 * len(cols))) / 25)
    h = 25 * math.ceil((220 + 70 * len(rows)) / 25)
    fig = figs.new(w, h)
    axs = fig.subplots(1, panels, squeeze=False)[0]
    vals_all = []
    grids = []
    for combo in combos:
        g = np.full((len(rows), len(cols)), np.nan)
        ci = {}
        missing = set()
        for i, rv in enumerate(rows):
            for j, cv in enumerate(cols):
                t = tuple(v for v in ((rv,) if row else ()) + ((cv,) if col else ()) + tuple(combo))
                c = lookup.get(t)
                if c is None:
                    missing.add((i, j))
                    continue
                v = c.get(key)
                if isinstance(v, (int, float)):
                    g[i, j] = float(v) * scale
                if key == "success_rate" and c.get("success_rate_ci95"):
                    ci[(i, j)] = c["success_rate_ci95"]
                elif key != "success_rate" and isinstance(c.get("touchdowns"), int):
                    ci[(i, j)] = c["touchdowns"]
        grids.append((g, ci, missing))
        vals_all.extend(g[np.isfinite(g)].tolist())
    if key == "success_rate":
        vmin, vmax = 0.0, 100.0
    elif vals_all:
        vmin, vmax = min(vals_all), max(vals_all)
        if vmax <= vmin:
            vmax = vmin + 1e-9
    else:
        vmin, vmax = 0.0, 1.0
    im = None
    for ax, combo, (g, ci, missing) in zip(axs, combos, grids):
        masked = np.ma.masked_invalid(g)
        cm = ffplot.plt.get_cmap(cmap).copy()
        cm.set_bad("#d9d9d9")
        im = ax.imshow(masked, cmap=cm, vmin=vmin, vmax=vmax, aspect="auto", origin="upper")
        for i in range(len(rows)):
            for j in range(len(cols)):
                v = g[i, j]
                if not np.isfinite(v):
                    ax.text(j, i, "no cell" if (i, j) in missing else "no touchdown", ha="center", va="center",
                            fontsize=8, color="#555555")
                    continue
                text = fmt % v
                if (i, j) in ci and key == "success_rate":
                    lo, hi = ci[(i, j)]
                    text += "\n[%.1f, %.1f]" % (100.0 * lo, 100.0 * hi)
                elif (i, j) in ci:
                    text += "\n%d touchdown%s" % (ci[(i, j)], "" if ci[(i, j)] == 1 else "s")
                frac = (v - vmin) / (vmax - vmin) if vmax > vmin else 0.5
                # the reversed maps are dark at their high end, RdYlGn at both ends
                dark = (frac < 0.15 or frac > 0.85) if cmap == "RdYlGn" else frac > 0.6
                ax.text(j, i, text, ha="center", va="center", fontsize=9, color="white" if dark else "black")
        ax.set_xticks(range(len(cols)))
        ax.set_xticklabels([_label(sweep, None, v) for v in cols], fontsize=8)
        ax.set_yticks(range(len(rows)))
        ax.set_yticklabels([_label(sweep, None, v) for v in rows], fontsize=8)
        ax.set_xlabel(col["key"] if col else "")
        ax.set_ylabel(row["key"] if row else "")
        if rest:
            ax.set_title(", ".join("%s = %s" % (a["key"], v) for a, v in zip(rest, combo)), fontsize=8)
    if im is not None:
        cb = fig.colorbar(im, ax=list(axs), fraction=0.046 if panels == 1 else 0.02, pad=0.04)
        cb.set_label(unit, fontsize=8)
    runs = sweep.get("runs")
    fig.suptitle("%s (%s runs per cell, seeds %s-%s in every cell)" % (title, runs, sweep.get("seed"),
                                                                       sweep.get("seed_last")), fontsize=10)
    caption = ("%s of each cell of the sweep %s over %s%s. %s" %
               (title, sweep.get("sweep_file", "?"), row["key"] if row else "-",
                (" x " + col["key"]) if col else "",
                "Each cell: the rate and its 95 % Clopper-Pearson interval [%]." if key == "success_rate" else
                "Over the runs that touched down (their number under the value): a cell with few touchdowns "
                "says little; grey: no touchdown or no cell."))
    if rest:
        caption += " One panel per value of " + ", ".join(a["key"] for a in rest) + "."
    figs.save(fig, name, SECTION, title, caption)


def sweep_figures(figs, sweep_json):
    sweep = ffplot.load_json(sweep_json)
    for n, metric in enumerate(METRICS):
        heatmap(figs, sweep, metric, "sweep_%d_%s.png" % (n + 1, metric[0]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sweep", required=True, help="sweep.json written by ffibvs sweep")
    ap.add_argument("--out", required=True, help="directory for the PNGs and figures.json")
    a = ap.parse_args()
    figs = ffplot.Figures(a.out)
    sweep_figures(figs, a.sweep)
    figs.write_manifest()
    return 0


if __name__ == "__main__":
    sys.exit(main())
