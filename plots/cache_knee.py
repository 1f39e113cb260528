#!/usr/bin/python3
"""cache_knee: balance time per photon, the same per tree level (the n log n
taken out) and 500-NN time against map size, one curve per record layout,
the machine's caches drawn at N = cache / bytes per point (dotted, the
layout's colour) and each fitted curve's knee (plots/knee.py) with its 90 %
interval as a band. Usage: cache_knee.py cache_knee.csv OUT.png"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import cache_common as cc
import sweep_csv as sc

# (timing, y label, value of a row, bytes per point for the cache lines,
# fitted for a knee, smallest N of the fit as a multiple of k)
PANELS = [("balance", "balance time per photon (ns)",
           lambda r: 1e9 * r["balance_median_s"] / r["points"], lambda spec: cc.BALANCE_ITEM_BYTES,
           False, 0),
          ("balance", "balance per photon per tree level (ns)",
           lambda r: 1e9 * cc.balance_per_level(r), lambda spec: cc.BALANCE_ITEM_BYTES, True, 0),
          ("query", "500-NN lookup time (us)", lambda r: 1e6 * r["query_median_s"],
           cc.record_bytes, True, cc.LOOKUP_MIN_POINTS_PER_K)]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = sc.read(sys.argv[1])
    caches = cc.machine_caches(rows[0]) if rows else []
    fig, axes = plt.subplots(1, 3, figsize=(17, 4.6))
    for ax, (timing, ylabel, value, footprint, fit, min_per_k) in zip(axes, PANELS):
        for i, (spec, rs) in enumerate(sc.group(rows, "index").items()):
            colour = f"C{i}"
            pts = sorted((r["points"], value(r)) for r in rs)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", ms=3, color=colour,
                    label=cc.layout_name(spec))
            k = cc.knee_of(pts, min_per_k * rs[0]["k"]) if fit else None
            if k and k["significant"]:
                ax.axvspan(k["lo"], k["hi"], color=colour, alpha=0.12)
                ax.axvline(k["knee"], color=colour, lw=1.2)
            b = footprint(spec)
            for name, size in caches if b else []:
                ax.axvline(size / b, color=colour, ls=":", lw=1)
                if i == 0:
                    ax.text(size / b, 1.0, f" {name}", transform=ax.get_xaxis_transform(),
                            va="top", fontsize=8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("photons in the map")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, title="record", title_fontsize=8)
    axes[0].set_title("balance (caches at N = cache / 16 B items)", fontsize=10)
    axes[1].set_title("balance / log2 N: the n log n taken out", fontsize=10)
    axes[2].set_title(f"lookup (caches at N = cache / record bytes; knee fit from N = "
                      f"{cc.LOOKUP_MIN_POINTS_PER_K} k)", fontsize=10)
    fig.suptitle("cache_knee: solid line = knee, band = its 90 % interval", fontsize=10)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
