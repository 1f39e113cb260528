#!/usr/bin/python3
"""The paper's Figures 9 and 10: a scene rendered with one photon map and with
several, and their difference. Usage:
  fig9_10.py SINGLE.pfm TOPOLOGY.pfm OUT_PREFIX
writes OUT_PREFIX-single.png, -topology.png, -difference.png (|a - b| scaled so
that the largest difference is white) and prints a JSON line with the RMSE,
the mean pixel value and the RMSE relative to it."""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from pfm import read_pfm, srgb


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    single, topology, prefix = read_pfm(sys.argv[1]), read_pfm(sys.argv[2]), sys.argv[3]
    if single.shape != topology.shape:
        sys.exit("fig9_10.py: the images differ in size")
    diff = np.abs(single - topology)
    rmse = float(np.sqrt(np.mean((single - topology) ** 2)))
    mean = float(np.mean(topology))
    plt.imsave(prefix + "-single.png", srgb(single))
    plt.imsave(prefix + "-topology.png", srgb(topology))
    peak = float(diff.max()) or 1.0
    plt.imsave(prefix + "-difference.png", srgb(diff / peak))
    print(json.dumps({"rmse": rmse, "mean": mean, "relative_rmse": rmse / mean if mean else None,
                      "max_difference": float(diff.max())}))


if __name__ == "__main__":
    main()
