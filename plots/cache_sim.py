#!/usr/bin/python3
"""cache_sim: last-level misses under cachegrind against map size, one curve
per simulated last-level cache, one panel per kernel (balance: misses per
photon; lookup: per query) and record layout. The dotted lines are the
simulated sizes at N = cache / bytes per point, in the curve's colour; the
solid lines are the knees (cache_common.sim_knee), bands their intervals.
If the paper's explanation holds, each knee sits near its dotted line.
Usage: cache_sim.py cache_sim.csv OUT.png"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import cache_common as cc
import sweep_csv as sc

KERNELS = {"balance": ("LL misses per photon", lambda spec: cc.BALANCE_ITEM_BYTES),
           "lookup": ("LL misses per query", cc.record_bytes)}


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = sc.read(sys.argv[1])
    kernels = [k for k in KERNELS if any(r["kernel"] == k for r in rows)]
    specs = list(sc.group(rows, "index"))
    fig, axes = plt.subplots(len(kernels), len(specs), figsize=(4.2 * len(specs), 3.8 * len(kernels)),
                             squeeze=False)
    for ki, kernel in enumerate(kernels):
        ylabel, footprint = KERNELS[kernel]
        for si, spec in enumerate(specs):
            ax = axes[ki][si]
            rs = [r for r in rows if r["kernel"] == kernel and r["index"] == spec]
            for i, (llc, ls) in enumerate(sorted(sc.group(rs, "llc").items())):
                pts = sorted((r["points"], r["ll_misses"]) for r in ls)
                ax.plot([p[0] for p in pts], [max(p[1], 1e-4) for p in pts], marker="o", ms=3,
                        color=f"C{i}", label=f"LL {cc.fmt_bytes(llc)}")
                ax.axvline(llc / footprint(spec), color=f"C{i}", ls=":", lw=1)
                k = cc.sim_knee(kernel, ls)
                if k and k["significant"]:
                    ax.axvspan(k["lo"], k["hi"], color=f"C{i}", alpha=0.12)
                    ax.axvline(k["knee"], color=f"C{i}", lw=1.2)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("photons in the map")
            ax.set_ylabel(ylabel)
            ax.set_title(f"{kernel}, record {cc.layout_name(spec)}", fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
