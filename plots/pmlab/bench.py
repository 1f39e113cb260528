"""Figures 5, 6 and 7 from Google Benchmark instead of a sweep: the JSON of
  build/pmlab-bench --benchmark_format=json --benchmark_out=bench.json
(Build/<index>/n:N, Query/<index>/n:N/k:500, Split/<index>/maps:M/total:N and
SplitQuery/<index>/maps:M/total:N/k:500) drawn as the sweep figures draw
them, so two builds' JSON files (compared with Google Benchmark's
tools/compare.py) give the same pictures. Usage:
  python3 -m pmlab.bench BENCH.json OUT_PREFIX   (writes OUT_PREFIX-fig5.png, -fig6.png, -fig7.png)"""
import json
import re
import sys

from . import paper
from .figures import plt, save
from .figures.paper import plot_against_size

UNIT = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def timings(path):
    """(run name, seconds) of every benchmark of a Google Benchmark JSON
    file: its median when it was repeated, else its one run. ValueError
    naming the benchmark when one stopped with an error."""
    medians = set()
    benchmarks = json.load(open(path))["benchmarks"]
    for b in benchmarks:
        if b.get("error_occurred"):
            raise ValueError(f"{path}: {b['name']}: {b.get('error_message', 'failed')}")
        if b.get("aggregate_name") == "median":
            medians.add(b["run_name"])
    out = []
    for b in benchmarks:
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") != "median":
                continue
        elif b["run_name"] in medians:
            continue  # one repetition of a repeated run: its median stands for it
        out.append((b["run_name"], b["real_time"] * UNIT[b.get("time_unit", "ns")]))
    return out


def runs(path):
    """(kind, index, n, k, seconds) of every Build, Query, Split and
    SplitQuery benchmark (timings())."""
    out = []
    for name, seconds in timings(path):
        m = re.match(r"(Build|Query)/([^/]+)/n:(\d+)(?:/k:(\d+))?", name)
        if m:
            out.append((m[1], m[2], int(m[3]), int(m[4]) if m[4] else None, seconds))
        m = re.match(r"(Split|SplitQuery)/([^/]+)/maps:(\d+)/total:\d+(?:/k:(\d+))?", name)
        if m:
            out.append((m[1], m[2], int(m[3]), int(m[4]) if m[4] else None, seconds))
    return out


def select_runs(path):
    """(how, n, k, E, seconds) of every Select/<how>/n:N/k:K/E:E benchmark
    (the selection floor; timings())."""
    out = []
    for name, seconds in timings(path):
        m = re.match(r"Select/([^/]+)/n:(\d+)/k:(\d+)/E:(\d+)$", name)
        if m:
            out.append((m[1], int(m[2]), int(m[3]), int(m[4]), seconds))
    return out


def fig7(split, split_query, path):
    """Ratios to M = 1 of the total build and of the lookup, with the paper's."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    for ax, series, published, what in ((axes[0], split, paper.BALANCE_S, "total build time"),
                                        (axes[1], split_query, paper.LOOKUP_US, "500-NN lookup")):
        for index, pts in series.items():
            pts = sorted(pts)
            ax.plot([p[0] for p in pts], [p[1] / pts[0][1] for p in pts], marker="o", ms=3,
                    label=index)
        ax.plot(paper.MAPS, [v / published[0] for v in published], "k--", marker="s", label="paper")
        ax.set_xscale("log")
        ax.set_xlabel("maps M")
        ax.set_ylabel(f"{what} / its value at M = 1")
        ax.set_title(f"Figure 7 (pmlab-bench): {what}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    save(fig, path)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        sys.exit(__doc__)
    rs = runs(argv[0])
    build, query, split, split_query = {}, {}, {}, {}
    for kind, index, n, k, s in rs:
        if kind == "Build":
            build.setdefault(index, []).append((n, 1e6 * s / n))
        elif kind == "Query" and k == 500:
            query.setdefault(index, []).append((n, 1e6 * s))
        elif kind == "Split":
            split.setdefault(index, []).append((n, s))
        elif kind == "SplitQuery" and k == 500:
            split_query.setdefault(index, []).append((n, s))
    if not (build or query or split or split_query):
        sys.exit(f"pmlab.bench: no Build/, Query/.../k:500, Split/ or SplitQuery/ runs in {argv[0]}")
    if split or split_query:
        fig7(split, split_query, argv[1] + "-fig7.png")
    if build:
        plot_against_size(build, paper.BALANCE_US_PER_PHOTON, "points in the map",
                          "build time per point (us)",
                          "Figure 5 (pmlab-bench): build cost against size", argv[1] + "-fig5.png")
    if query:
        plot_against_size(query, paper.LOOKUP_US, "points in the map", "500-NN query (us)",
                          "Figure 6 (pmlab-bench): query cost against size", argv[1] + "-fig6.png")


if __name__ == "__main__":
    main()
