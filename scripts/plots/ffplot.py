"""Shared helpers of the ffibvs plot scripts: CSV loading by column name, figure saving at a fixed
pixel size, state colours and chi-square quantiles. Python 3, matplotlib + numpy only."""

import csv
import json
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Figure sizes in pixels are figsize * DPI; saved without bbox cropping so the size is exact.
DPI = 100

STATES = ["Rendezvous", "Ibvs1", "Ibvs2", "Ibvs3", "Hold", "Rising", "Landing"]
STATE_COLORS = {
    "Rendezvous": "#bdbdbd",
    "Ibvs1": "#9ecae1",
    "Ibvs2": "#6baed6",
    "Ibvs3": "#2171b5",
    "Hold": "#fdae6b",
    "Rising": "#e6550d",
    "Landing": "#31a354",
}
LEVEL_COLORS = {1: "#1f77b4", 2: "#ff7f0e", 3: "#2ca02c"}


class Table:
    """A CSV file read by column name: numeric columns as float arrays (empty cell = NaN),
    the others as lists of strings."""

    def __init__(self, path):
        self.path = path
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        if not rows:
            raise ValueError("%s: empty file (no header)" % path)
        self.columns = rows[0]
        self.rows = rows[1:]
        self._cache = {}

    def __len__(self):
        return len(self.rows)

    def has(self, name):
        return name in self.columns

    def text(self, name):
        i = self._index(name)
        return [r[i] if i < len(r) else "" for r in self.rows]

    def num(self, name):
        if name not in self._cache:
            out = np.full(len(self.rows), np.nan)
            for k, s in enumerate(self.text(name)):
                if s.strip() != "":
                    try:
                        out[k] = float(s)
                    except ValueError:
                        pass
            self._cache[name] = out
        return self._cache[name]

    def _index(self, name):
        try:
            return self.columns.index(name)
        except ValueError:
            raise KeyError("%s: no column '%s' (columns: %s)" % (self.path, name, ", ".join(self.columns)))


def csv_figure_args(doc):
    """The arguments of a one-CSV figure script, `SCRIPT CSV PNG [TITLE]`, and the CSV's rows as
    dicts: (src, out, title, rows). Exits with `doc` (the script's usage) when arguments are
    missing and names the file when it has no rows."""
    import sys
    if len(sys.argv) < 3:
        sys.exit(doc)
    src, out = sys.argv[1], sys.argv[2]
    title = sys.argv[3] if len(sys.argv) > 3 else src
    with open(src, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{src}: no rows")
    return src, out, title, rows


def load_json(path):
    with open(path) as f:
        return json.load(f)


class Figures:
    """Collects the figures of a report and writes figures.json, the manifest the C++ side reads:
    [{file, section, title, caption, width_px, height_px}]."""

    def __init__(self, out_dir):
        self.out_dir = out_dir
        self.items = []
        os.makedirs(out_dir, exist_ok=True)

    def new(self, width_px, height_px, **kw):
        fig = plt.figure(figsize=(width_px / DPI, height_px / DPI), dpi=DPI, **kw)
        return fig

    def save(self, fig, name, section, title, caption):
        w, h = fig.get_size_inches() * DPI
        fig.savefig(os.path.join(self.out_dir, name), dpi=DPI)
        plt.close(fig)
        self.items.append({"file": name, "section": section, "title": title, "caption": caption,
                           "width_px": int(round(w)), "height_px": int(round(h))})

    def write_manifest(self):
        with open(os.path.join(self.out_dir, "figures.json"), "w") as f:
            json.dump({"figures": self.items}, f, indent=2)


def shade_states(ax, t, states, alpha=0.25, legend=True):
    """Shades the time axis of `ax` by mission state (t: times, states: state names per tick)."""
    if len(t) == 0:
        return
    seen = set()
    start = 0
    for k in range(1, len(t) + 1):
        if k == len(t) or states[k] != states[start]:
            s = states[start]
            t1 = t[k] if k < len(t) else t[-1]
            label = s if (legend and s not in seen) else None
            ax.axvspan(t[start], t1, color=STATE_COLORS.get(s, "#dddddd"), alpha=alpha, lw=0, label=label)
            seen.add(s)
            start = k


def _gamma_p(a, x):
    """Regularised lower incomplete gamma P(a, x) (series for x < a + 1, continued fraction else)."""
    if x <= 0:
        return 0.0
    gln = math.lgamma(a)
    if x < a + 1:
        term = 1.0 / a
        total = term
        n = a
        for _ in range(1000):
            n += 1
            term *= x / n
            total += term
            if abs(term) < abs(total) * 1e-15:
                break
        return total * math.exp(-x + a * math.log(x) - gln)
    # Lentz continued fraction for Q(a, x).
    b = x + 1 - a
    c = 1e300
    d = 1 / b
    h = d
    for i in range(1, 1000):
        an = -i * (i - a)
        b += 2
        d = an * d + b
        d = 1e-300 if abs(d) < 1e-300 else d
        c = b + an / c
        c = 1e-300 if abs(c) < 1e-300 else c
        d = 1 / d
        delta = d * c
        h *= delta
        if abs(delta - 1) < 1e-15:
            break
    return 1.0 - math.exp(-x + a * math.log(x) - gln) * h


def chi2_cdf(x, dof):
    return _gamma_p(0.5 * dof, 0.5 * x)


def chi2_quantile(p, dof):
    """Chi-square quantile by bisection on the CDF (dof > 0, 0 < p < 1)."""
    lo, hi = 0.0, max(10.0, 10.0 * dof)
    while chi2_cdf(hi, dof) < p:
        hi *= 2
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if chi2_cdf(mid, dof) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def no_data(ax, text):
    """Marks an axis that has nothing to show (so a figure is never silently blank)."""
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, fontsize=12, color="#b00")
    ax.set_xticks([])
    ax.set_yticks([])
