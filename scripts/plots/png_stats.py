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
    return {"file": path, "width": int(img.shape[1]), "height": int(img.shape[0]),
            "variance": float(np.var(rgb)),
            "distinct_colors": int(len(np.unique((rgb.reshape(-1, rgb.shape[-1]) * 255).astype(np.uint8), axis=0)))
            if rgb.ndim == 3 else int(len(np.unique(rgb)))}


if __name__ == "__main__":
    json.dump({"files": [stats(p) for p in sys.argv[1:]]}, sys.stdout, indent=1)
    sys.stdout.write("\n")
