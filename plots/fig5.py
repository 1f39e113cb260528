#!/usr/bin/python3
"""Figure 5: balance (build) time per point against the map size, per back
end, with the paper's curve (scaled to meet jensen at 1e6 points: the shape is
what compares across 20 years of hardware). Usage: fig5.py fig5.csv fig5.png"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import sweep_csv as sc


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = sc.read(sys.argv[1])
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    anchor = None
    for index, rs in sc.group(rows, "index").items():
        rs.sort(key=lambda r: r["points"])
        x = [r["points"] for r in rs]
        y = [1e6 * r["balance_median_s"] / r["points"] for r in rs]
        ax.plot(x, y, marker="o", ms=3, label=index)
        if str(index).startswith("jensen"):
            anchor = y[-1] / sc.PAPER_BALANCE_US_PER_PHOTON[0] if x[-1] == 1e6 else None
    if anchor:
        ax.plot(sc.PAPER_SIZES, [anchor * v for v in sc.PAPER_BALANCE_US_PER_PHOTON], "k--",
                marker="s", ms=4, label="paper (scaled to jensen at 1e6)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("photons in the map")
    ax.set_ylabel("balance time per photon (us)")
    ax.set_title("Figure 5: balance cost against map size")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
