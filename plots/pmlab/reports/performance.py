"""results/performance/report.md from experiments/run performance's outputs
in that folder (performance_gather.csv, performance_lines.csv,
performance_floor.csv, time_vs_k.png): per data set a table of each back
end and k with the time per query beside the work counted, then what the
rows say. Every number is read from those files."""
import os

from .. import performance as perf
from ..csvio import read
from ..markdown import fnum, table
from . import head, section

GROUP = "performance"


def us(s):
    return "–" if s is None else f"{1e6 * s:.3g}"


def num(v, digits=3):
    return "–" if v is None else fnum(v, digits)


def ratio(a, b):
    return "–" if a is None or not b else f"{a / b:.2f}"


@head(GROUP)
def opening(d):
    out = ["# pmlab: k-NN queries against the work they count\n",
           "Written by `experiments/run performance` from the study in "
           "`experiments/performance.toml` (docs/experiments.md, \"The performance report\"). "
           "Per exact back end and k: the median time of a query on one thread, beside the "
           "work it counts: points examined (distances computed, against Friedman, Bentley and "
           "Finkel's expected E* = (k^(1/3) + 1)^3), tree nodes visited, data references and "
           "cache misses per query under cachegrind, and the selection floor: the time of "
           "choosing the k nearest alone, on the squared distances of the query's E nearest "
           "points met nearest first, E the back end's points examined.\n"]
    rs = perf.rows(d)
    if rs:
        r = rs[0]["row"]
        out.append(f"Machine: {r.get('cpu')}; {r.get('compiler')} {r.get('flags')}; revision "
                   f"{r.get('git')}; {r.get('date')}.\n")
    return out


def columns(with_lines):
    cols = ["back end", "k", "time (us)", "/ jensen", "points examined", "/ E*", "nodes"]
    if with_lines:
        cols += ["D1 refs", "D1 misses", "LL misses"]
    return cols + ["floor: heap (us)", "floor: buffer (us)", "floor: bucketkd (us)",
                   "floor at E* (us)", "time / floor"]


def body(rs, with_lines):
    out = []
    for r in sorted(rs, key=lambda r: (r["k"], r["index"])):
        cells = [r["index"], r["k"], us(r["time_s"]), num(r["vs_jensen"]),
                 num(r["examined"], 4), ratio(r["examined"], r["expected"]), num(r["nodes"], 4)]
        if with_lines:
            cells += [num(r["refs"], 4), num(r["d1_misses"], 4), num(r["ll_misses"], 3)]
        cells += [us(r["floor_heap_s"]), us(r["floor_buffer_s"]), us(r["floor_bucketkd_s"]),
                  us(r["floor_star_s"]), ratio(r["time_s"], r["floor_s"])]
        out.append(cells)
    return out


def findings(rs):
    """Sentences from the rows: per data set and largest k, each back end's
    time over its floor and its points examined over E*, and which way of
    selecting is the floor."""
    out = []
    for ds in dict.fromkeys(r["data_set"] for r in rs):
        g = [r for r in rs if r["data_set"] == ds]
        k = max(r["k"] for r in g)
        for r in sorted((r for r in g if r["k"] == k), key=lambda r: r["time_s"]):
            parts = [f"{us(r['time_s'])} us"]
            if r["examined"] is not None:
                parts.append(f"{r['examined'] / r['expected']:.2f} x E* points examined")
            if r["floor_s"]:
                how = min(("heap", "buffer", "bucketkd"),
                          key=lambda h: r[f"floor_{h}_s"] or float("inf"))
                parts.append(f"{r['time_s'] / r['floor_s']:.1f} x its selection floor "
                             f"({us(r['floor_s'])} us, the {how})")
            out.append(f"- {ds}, k = {k}, {r['index']}: " + "; ".join(parts) + ".")
    return "\n".join(out) + "\n" if out else ""


def caches(d):
    """The simulated caches and queries of performance_lines.csv, in words."""
    path = os.path.join(d, "performance_lines.csv")
    rs = read(path) if os.path.exists(path) else []
    if not rs:
        return "not run"
    r = rs[0]
    return (f"a {int(r['d1']) // 1024} KiB {int(r['d1_ways'])}-way L1 and a "
            f"{int(r['llc']) // 1024} KiB {int(r['llc_ways'])}-way last level, "
            f"{int(r['line'])}-byte lines; its own {int(r['queries']):,} queries, the first of "
            "the sweep's")


@section(GROUP, "performance_gather", also=("performance_lines", "performance_floor"))
def tables(d):
    rs = perf.rows(d)
    out = []
    for ds in dict.fromkeys(r["data_set"] for r in rs):
        g = [r for r in rs if r["data_set"] == ds]
        uniform = ds.startswith(perf.UNIFORM)
        r0 = g[0]["row"]
        where = ("uniform in the unit cube, queries uniform in it" if uniform else
                 f"the first stored photons of {os.path.basename(str(r0.get('scene')))}, "
                 f"queried at surface points, radius cap {r0.get('radius_cap')} "
                 f"(r = {num(r0.get('radius'), 4)})")
        out.append(f"## {ds}\n")
        out.append(f"{g[0]['points']:,} points, {where}; {g[0]['queries']:,} queries, the "
                   f"median of {g[0]['repetitions']} repetitions of the mean time per query.\n")
        lines = uniform and any(r["d1_misses"] is not None for r in g)
        out.append(table(columns(lines), body(g, lines)))
    out.append("## Columns\n")
    out.append(
        "- **time**: the index sweep's `query` timing (each query timed alone, the mean per "
        "repetition, the median over repetitions); **/ jensen** is that over jensen's time in "
        "the same run and data set.\n"
        "- **points examined**: distances computed per query (`QueryStats::distances`); "
        "**/ E\\***: over Friedman, Bentley and Finkel's expected count, an expectation for an "
        "idealised kd-tree, not a bound. **nodes**: tree nodes entered per query (– where "
        "the library hides them).\n"
        "- **D1 refs, D1 misses, LL misses** (uniform data only: the cache kernel draws "
        "uniform points): the cachesim sweep's `dr + dw`, `d1_misses` and `ll_misses` per "
        f"query (`pmlab-cache-kernel` under cachegrind, `PMLAB_SIMD=avx2`, {caches(d)}). "
        "D1 misses are the lines a query brings into the L1: the lines it touches less "
        "those still there from the queries before (the tree's top).\n"
        "- **floor**: `pmlab-bench` Select/heap (Jensen's bounded max-heap, "
        "`jensen_detail::KnnSink`), Select/buffer (append under the bound, `nth_element` "
        "to k at 2k) and Select/bucketkd (bucketkd's own selection, "
        "`bucketkd_select_only`) choosing the k smallest of the E nearest squared distances "
        "met nearest first (the cheapest order for each: no search examining E points "
        "selects for less), E the row's points examined, median over Google Benchmark's "
        "repetitions; the lowest is the floor, **time / floor** the query over it. "
        "**floor at E\\***: the same at E = E\\*. The photon rows' floors are measured on "
        "uniform data at their E (the cost depends on order and count, not on the "
        "distances' distribution).\n")
    f = findings(rs)
    if f:
        out += ["## What the rows say\n", f]
    if os.path.exists(os.path.join(d, "time_vs_k.png")):
        out.append("![time against k](time_vs_k.png)\n")
    return "\n".join(out)
