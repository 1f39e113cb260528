"""The performance group's figure: time_vs_k.png, the median k-NN query
time against k on the uniform data set, log-log, one line per back end,
with the selection floor at each back end's own points examined (dashed,
its colour) and at E* = (k^(1/3) + 1)^3 (black)."""
import os

from .. import performance as perf
from . import figure, plt, save


@figure("performance_gather")
def time_vs_k(csv, png):
    """Reads performance_gather.csv and, beside it, performance_floor.csv
    (the floors are left out when it is absent)."""
    rows = [r for r in perf.rows(os.path.dirname(str(csv)) or ".")
            if r["data_set"].startswith(perf.UNIFORM)]
    fig, ax = plt.subplots(figsize=(6.8, 4.6))
    specs = sorted({r["index"] for r in rows})
    for i, spec in enumerate(specs):
        s = sorted((r for r in rows if r["index"] == spec), key=lambda r: r["k"])
        colour = f"C{i % 10}"
        ax.plot([r["k"] for r in s], [1e6 * r["time_s"] for r in s], "-o", ms=4, color=colour,
                label=f"{spec}: query")
        f = [r for r in s if r["floor_s"] is not None]
        if f:
            ax.plot([r["k"] for r in f], [1e6 * r["floor_s"] for r in f], "--", marker=".",
                    color=colour, label=f"{spec}: selection floor at its points examined")
    star = sorted({(r["k"], r["floor_star_s"]) for r in rows if r["floor_star_s"] is not None})
    if star:
        ax.plot([k for k, _ in star], [1e6 * s for _, s in star], "k-.", marker="x",
                label="selection floor at E* = (k^(1/3)+1)^3")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("k")
    ax.set_ylabel("median time per query (us)")
    data = rows[0]["data_set"] if rows else "no uniform rows"
    ax.set_title(f"k-NN query time against k, {data}, 1 thread", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, png)
