#!/usr/bin/python3
"""Speed against error for one scene (experiments/run accuracy): every
configuration's cost against its relative RMSE from the path-traced
reference, the Pareto front marked. Usage: accuracy.py SCENE.csv SCENE.png

The cost (cost_s) is that of a frame of LOOKUPS irradiance lookups: trace +
partition + balance + precompute + LOOKUPS x (seconds per lookup) / threads,
from the sweep's medians. The same definitions serve the report
(experiments/accuracy_report.py imports this module)."""
import os
import sys

import sweep_csv as sc
from sweep_csv import plt

LOOKUPS = 1_000_000  # a one-megapixel frame, one lookup per pixel

# What tells the configurations apart in a table or a legend.
AXES = ["photons", "k", "maps", "alpha", "area", "disc", "precompute", "index", "index_query"]


def cost_s(r):
    build = sum(r[f"{t}_median_s"] or 0 for t in ("trace", "partition", "balance", "precompute"))
    return build + LOOKUPS * r["estimate_median_s"] / max(1.0, r["threads"])


def scored(rows):
    """Rows with an error figure and a cost, each with its cost_s."""
    out = []
    for r in rows:
        if r.get("err_rel_rmse") is not None and r.get("estimate_median_s") is not None:
            out.append(dict(r, cost_s=cost_s(r)))
    return out


def pareto(rows, x="cost_s", y="err_rel_rmse"):
    """The rows no other row beats on both x and y, by x (of rows equal in
    both, the first)."""
    front, best = [], float("inf")
    for r in sorted(rows, key=lambda r: (r[x], r[y])):
        if r[y] < best:
            front.append(r)
            best = r[y]
    return front


def label(r, base=None):
    """The configuration: every axis, or only those that differ from base."""
    parts = []
    for a in AXES:
        v = r.get(a)
        if v is None or (base is not None and base.get(a) == v):
            continue
        if a == "index_query" and v == "none":
            continue
        parts.append(f"{a}={int(v) if isinstance(v, float) and v.is_integer() else v}")
    return ", ".join(parts)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = scored(sc.read(sys.argv[1]))
    if not rows:
        sys.exit(f"{sys.argv[1]}: no row has both a time and an error")
    scene = os.path.splitext(os.path.basename(sys.argv[1]))[0]  # the study's name for it
    fig, ax = plt.subplots(figsize=(8, 5.5))
    markers = {"single": "o", "topology": "s", "auto": "^"}
    for study, rs in sc.group(rows, "study").items():
        for mode, ms in sc.group(rs, "maps").items():
            ax.scatter([r["cost_s"] for r in ms], [100 * r["err_rel_rmse"] for r in ms],
                       marker=markers.get(mode, "x"), s=22, alpha=0.7,
                       label=f"{study} ({mode})")
    front = pareto(rows)
    ax.plot([r["cost_s"] for r in front], [100 * r["err_rel_rmse"] for r in front], "k-",
            lw=1, zorder=0, label="Pareto front")
    ax.scatter([r["cost_s"] for r in front], [100 * r["err_rel_rmse"] for r in front],
               facecolors="none", edgecolors="k", s=80, zorder=3)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"cost of a frame: build + {LOOKUPS:,} lookups (s, this machine)")
    ax.set_ylabel("relative RMSE against the path-traced reference (%)")
    ax.set_title(f"{scene}: speed against error ({len(rows)} configurations)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6, ncol=2, loc="best")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
