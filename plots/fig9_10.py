#!/usr/bin/python3
"""The paper's Figures 9 and 10: a scene rendered with one photon map and with
several, and their difference. Usage:
  fig9_10.py SINGLE.pfm TOPOLOGY.pfm OUT_PREFIX [REFERENCE.pfm]
writes OUT_PREFIX-single.png, -topology.png, -difference.png (|a - b| scaled so
that the largest difference is white) and prints a JSON line with the RMSE,
the mean pixel value and the RMSE relative to it; given a path-traced
REFERENCE (pmlab reference --image), also -reference.png and each image's
RMSE against it (the reference's own noise adds the same to both MSEs)."""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from pfm import read_pfm, srgb


def main():
    if len(sys.argv) not in (4, 5):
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
    out = {"rmse": rmse, "mean": mean, "relative_rmse": rmse / mean if mean else None,
           "max_difference": float(diff.max())}
    if len(sys.argv) == 5:
        reference = read_pfm(sys.argv[4])
        if reference.shape != single.shape:
            sys.exit("fig9_10.py: the reference differs in size")
        plt.imsave(prefix + "-reference.png", srgb(reference))
        ref_mean = float(np.mean(reference))
        for name, image in (("single", single), ("topology", topology)):
            e = float(np.sqrt(np.mean((image - reference) ** 2)))
            out[f"rmse_{name}_reference"] = e
            out[f"relative_rmse_{name}_reference"] = e / ref_mean if ref_mean else None
    print(json.dumps(out))


if __name__ == "__main__":
    main()
