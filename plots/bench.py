#!/usr/bin/python3
"""Figures 5 and 6 from Google Benchmark instead of a sweep: the JSON of
  build/pmlab-bench --benchmark_format=json --benchmark_out=bench.json
(Build/<index>/n:N and Query/<index>/n:N/k:K) drawn as the sweep plots draw
them, so two builds' JSON files (compared with Google Benchmark's
tools/compare.py) give the same pictures. Usage:
  bench.py BENCH.json OUT_PREFIX   (writes OUT_PREFIX-fig5.png, OUT_PREFIX-fig6.png)"""
import json
import re
import sys

import sweep_csv as sc

UNIT = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def runs(path):
    """(kind, index, n, k, seconds) of every plain or median run."""
    out = []
    for b in json.load(open(path))["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        m = re.match(r"(Build|Query)/([^/]+)/n:(\d+)(?:/k:(\d+))?", b["run_name"])
        if not m:
            continue
        seconds = b["real_time"] * UNIT[b.get("time_unit", "ns")]
        out.append((m[1], m[2], int(m[3]), int(m[4]) if m[4] else None, seconds))
    return out


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rs = runs(sys.argv[1])
    build, query = {}, {}
    for kind, index, n, k, s in rs:
        if kind == "Build":
            build.setdefault(index, []).append((n, 1e6 * s / n))
        elif k == 500:
            query.setdefault(index, []).append((n, 1e6 * s))
    if not build and not query:
        sys.exit(f"bench.py: no Build/ or Query/.../k:500 runs in {sys.argv[1]}")
    if build:
        sc.plot_against_size(build, sc.PAPER_BALANCE_US_PER_PHOTON, "points in the map",
                             "build time per point (us)",
                             "Figure 5 (pmlab-bench): build cost against size",
                             sys.argv[2] + "-fig5.png")
    if query:
        sc.plot_against_size(query, sc.PAPER_LOOKUP_US, "points in the map", "500-NN query (us)",
                             "Figure 6 (pmlab-bench): query cost against size",
                             sys.argv[2] + "-fig6.png")


if __name__ == "__main__":
    main()
