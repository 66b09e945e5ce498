"""Prints JSON statistics of PNG files: size and pixel variance (0 for a blank image).
Usage: png_stats.py FILE.png... ; used by the report tests to check that figures are not blank."""

import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402


def stats(path):
    img = mpimg.imread(path)  # float in [0, 1] for PNG
    rgb = img[..., :3] if img.ndim == 3 else img
    if rgb.ndim == 3:
        chroma = rgb.max(axis=2) - rgb.min(axis=2)
        colored = float(np.mean(chroma > 0.1))
    else:
        colored = 0.0
    # variance: 0 for a uniform image; colored_fraction: share of pixels that are not grey, which
    # is 0 for empty axes (frames, ticks and text are grey) and > 0 once data is drawn in colour.
    return {"file": path, "width": int(img.shape[1]), "height": int(img.shape[0]),
            "variance": float(np.var(rgb)), "colored_fraction": colored}


if __name__ == "__main__":
    json.dump({"files": [stats(p) for p in sys.argv[1:]]}, sys.stdout, indent=1)
    sys.stdout.write("\n")
