#!/usr/bin/python3
"""cache_split: 1e6 photons split into M maps (the paper's Figure 7) under
each simulated last-level cache: LL misses and instructions of the balance
(per photon) and of the lookup (per query) against M.
Usage: cache_split.py cache_split.csv OUT.png"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import cache_common as cc
import sweep_csv as sc


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = sc.read(sys.argv[1])
    kernels = [k for k in ("balance", "lookup") if any(r["kernel"] == k for r in rows)]
    fig, axes = plt.subplots(2, len(kernels), figsize=(5.6 * len(kernels), 7.2), squeeze=False)
    for ki, kernel in enumerate(kernels):
        rs = [r for r in rows if r["kernel"] == kernel]
        unit = "photon" if kernel == "balance" else "query"
        ax = axes[0][ki]
        for i, (llc, ls) in enumerate(sorted(sc.group(rs, "llc").items())):
            pts = sorted((r["maps"], r["ll_misses"]) for r in ls)
            ax.plot([p[0] for p in pts], [max(p[1], 1e-4) for p in pts], marker="o", ms=3,
                    color=f"C{i}", label=f"LL {cc.fmt_bytes(llc)}")
        ax.set_ylabel(f"LL misses per {unit}")
        ax.set_title(f"{kernel}: misses", fontsize=10)
        ax.legend(fontsize=7)
        ax = axes[1][ki]
        pts = sorted({(r["maps"], r["ir"]) for r in rs})
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", ms=3, color="k")
        ax.set_ylabel(f"instructions per {unit}")
        ax.set_title(f"{kernel}: instructions (any cache)", fontsize=10)
        for a in axes[:, ki]:
            a.set_xscale("log")
            a.set_yscale("log")
            a.set_xlabel("maps M (1e6 photons in all)")
            a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
