#!/usr/bin/python3
"""Figure 8: a scene with 50,000 photons, one map against the paper's maps:
balance and precompute times per back end and thread count, with the paper's
ratios in the titles. Usage: fig8.py fig8.csv fig8.png"""
import sys

import sweep_csv as sc
from sweep_csv import plt


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = sc.read(sys.argv[1])
    scenes = list(sc.group(rows, "scene"))
    fig, axes = plt.subplots(len(scenes), 2, figsize=(10, 3.6 * len(scenes)), squeeze=False)
    for row, scene in zip(axes, scenes):
        rs = [r for r in rows if r["scene"] == scene]
        labels = sorted({(r["index"], int(r["threads"])) for r in rs})
        for ax, stage in zip(row, ("balance", "precompute")):
            for k, mode in enumerate(("single", "topology")):
                y = []
                for index, threads in labels:
                    m = [r for r in rs if r["index"] == index and int(r["threads"]) == threads
                         and r["maps"] == mode]
                    y.append(1e3 * m[0][f"{stage}_median_s"] if m else 0)
                ax.bar([i + 0.4 * k for i in range(len(labels))], y, width=0.4, label=mode)
            ax.set_xticks([i + 0.2 for i in range(len(labels))])
            ax.set_xticklabels([f"{i}\n{t} thr" for i, t in labels], fontsize=7)
            ax.set_ylabel(f"{stage} (ms)")
            single, several = sc.PAPER_SCENE[stage]
            ax.set_title(f"{scene}: {stage} (paper: single / several = {single / several:.1f})",
                         fontsize=9)
            ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
