"""The libraries group's figures: exact back ends as query time against k,
one panel per data set; approximate ones as recall against queries per
second with their Pareto fronts, ann-benchmarks style."""
import os

from .. import libraries as lib
from ..csvio import read
from . import figure, plt, save


def _panels(n):
    cols = min(n, 2)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 4.3 * rows), squeeze=False)
    flat = [ax for row in axes for ax in row]
    for ax in flat[n:]:
        ax.axis("off")
    return fig, flat


@figure("libraries_exact")
def libraries_exact(csv, png):
    """libraries_exact: median query time against k per exact back end, one panel
    per data set, one thread, no radius cap; solid at the back end's
    defaults, dotted at the setting the tuning found fastest."""
    rows = [r for r in read(csv) if r["part"] == "exact" and int(r["threads"]) == 1
            and lib.cap(r) == "none"]
    sets = list(lib.by(rows, lib.dataset))
    fig, axes = _panels(max(1, len(sets)))
    names = sorted({lib.backend(r) for r in rows})
    colour = {n: f"C{i % 10}" for i, n in enumerate(names)}
    for ax, name in zip(axes, sets):
        rs = [r for r in rows if lib.dataset(r) == name]
        for spec in sorted({r["index"] for r in rs}):
            s = sorted((r for r in rs if r["index"] == spec), key=lambda r: r["k"])
            tuned = ":" in spec
            ax.plot([r["k"] for r in s], [1e6 * r["query_median_s"] for r in s],
                    ":" if tuned else "-", marker="s" if tuned else "o", ms=3,
                    color=colour[lib.backend(s[0])], label=spec)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("k")
        ax.set_ylabel("median query time (us)")
        ax.set_title(name, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
    fig.suptitle("exact back ends, 1 thread, no radius cap (dotted: the tuned setting)",
                 fontsize=10)
    save(fig, png)


def recall_figure(rows, png, title):
    """Recall against queries per second, one panel per (data set, k) that
    has approximate runs, one thread, no radius cap: every approximate
    setting a dot, each back end's Pareto front a line, the exact back ends
    (defaults and tuned) at recall 1 as crosses."""
    rows = [r for r in rows if int(r["threads"]) == 1 and lib.cap(r) == "none"
            and r["part"] in ("exact", "recall")]
    panels = list(lib.by([r for r in rows if r["part"] == "recall"],
                         lambda r: (lib.dataset(r), int(r["k"]))))
    fig, axes = _panels(max(1, len(panels)))
    names = sorted({lib.backend(r) for r in rows})
    colour = {n: f"C{i % 10}" for i, n in enumerate(names)}
    for ax, (name, k) in zip(axes, panels):
        rs = [r for r in rows if lib.dataset(r) == name and int(r["k"]) == k]
        for b in names:
            mine = [r for r in rs if lib.backend(r) == b]
            exact = [r for r in mine if r["part"] == "exact"]
            approx = [(r["recall"], lib.qps(r)) for r in mine if r["part"] == "recall"]
            if approx:
                ax.scatter([p[0] for p in approx], [p[1] for p in approx], s=10,
                           color=colour[b], alpha=0.5)
                front = lib.pareto(approx)
                ax.plot([p[0] for p in front], [p[1] for p in front], color=colour[b], label=b)
            if exact:
                ax.scatter([1.0] * len(exact), [lib.qps(r) for r in exact], marker="x", s=25,
                           color=colour[b], label=None if approx else b)
        ax.set_yscale("log")
        ax.set_xlabel("recall")
        ax.set_ylabel("queries per second (1 thread)")
        ax.set_title(f"{name}, k = {k}", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    save(fig, png)


@figure("libraries_recall")
def libraries_recall(csv, png):
    """libraries_recall: the approximate back ends' knobs as recall against
    queries per second with each one's Pareto front (up and right is
    better), the exact back ends of libraries_exact.csv beside the CSV, when
    it is there, at recall 1."""
    rows = read(csv)
    exact = os.path.join(os.path.dirname(str(csv)), "libraries_exact.csv")
    if os.path.exists(exact):
        rows += read(exact)
    recall_figure(rows, png, "approximate searches: recall against speed (up and right is "
                  "better; lines: each back end's Pareto front)")
