#!/usr/bin/python3
"""Figure 7: 1e6 points split into M maps: total balance time and 500-NN
lookup time as ratios to M = 1, per back end, queries spread over all maps
(solid) and all in one map (dotted), with the paper's ratios (black dashed).
Usage: fig7.py fig7.csv fig7.png"""
import sys

import sweep_csv as sc
from sweep_csv import plt


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = sc.read(sys.argv[1])
    fig, (bal, look) = plt.subplots(1, 2, figsize=(10, 4.2))
    for index, rs in sc.group(rows, "index").items():
        for spread, style in (("all", "-"), ("one", ":")):
            s = sorted((r for r in rs if r["spread"] == spread), key=lambda r: r["maps"])
            if not s:
                continue
            x = [r["maps"] for r in s]
            if spread == "all":
                b0 = s[0]["balance_median_s"]
                bal.plot(x, [r["balance_median_s"] / b0 for r in s], marker="o", ms=3, label=index)
            q0 = s[0]["query_median_s"]
            look.plot(x, [r["query_median_s"] / q0 for r in s], style, marker="o", ms=3,
                      label=f"{index} ({spread})")
    b0, q0 = sc.PAPER_BALANCE_S[0], sc.PAPER_LOOKUP_US[0]
    bal.plot(sc.PAPER_MAPS, [v / b0 for v in sc.PAPER_BALANCE_S], "k--", marker="s", label="paper")
    look.plot(sc.PAPER_MAPS, [v / q0 for v in sc.PAPER_LOOKUP_US], "k--", marker="s", label="paper")
    points = rows[0]["points"] if rows else 0
    for ax, what in ((bal, "total balance time"), (look, "500-NN lookup time")):
        ax.set_xscale("log")
        ax.set_xlabel(f"maps M ({points:.3g} points in all)")
        ax.set_ylabel(f"{what} / its value at M = 1")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    bal.set_title("Figure 7: balance")
    look.set_title("Figure 7: lookup")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
