"""What the performance group's figure and report share: E*, and the three
experiments' outputs (performance_gather.csv, performance_lines.csv,
performance_floor.csv) joined into one row per data set, back end and k."""
import os

from .csvio import read

UNIFORM = "uniform"  # the prefix of the uniform data set's name (uniform-1M)


def fbf_expected(k):
    """Friedman, Bentley and Finkel's expected count of points a kd-tree's
    k-NN search examines, (k^(1/3) + 1)^3: an expectation, not a bound."""
    return (k ** (1 / 3) + 1) ** 3


def rounded_e(e, k):
    """E as pmlab-bench's Select family takes it: an integer, at least k."""
    return max(int(k), round(e))


def _read(d, name):
    path = os.path.join(d, name)
    return read(path) if os.path.exists(path) else []


def floor_of(floors, k, e):
    """{how: median seconds} of the Select runs at k and E (E capped at n,
    as pmlab-bench caps it); {} when none was measured."""
    out = {}
    for r in floors:
        if int(r["k"]) == int(k) and int(r["E"]) == min(rounded_e(e, k), int(r["n"])):
            out[r["how"]] = r["median_s"]
    return out


def lines_of(lines, spec, k):
    """The cachesim row of a back end's spec at k, or None."""
    for r in lines:
        if r["index"] == spec and int(r["k"]) == int(k):
            return r
    return None


def rows(d):
    """One dict per performance_gather row (data set, back end, k): time,
    points examined, nodes, the cachesim counts (uniform data only), the
    floor at the back end's own E and at E*, and the time against jensen's
    in the same run. Empty when performance_gather.csv is absent."""
    gather = _read(d, "performance_gather.csv")
    lines, floors = _read(d, "performance_lines.csv"), _read(d, "performance_floor.csv")
    jensen = {(r["data_set"], int(r["k"])): r["query_median_s"] for r in gather
              if r["index"] == "jensen"}
    out = []
    for r in gather:
        k = int(r["k"])
        e, star = r["distances"], fbf_expected(k)
        own = floor_of(floors, k, e) if e is not None else {}
        at_star = floor_of(floors, k, star)
        line = lines_of(lines, r["index"], k) if r["data_set"].startswith(UNIFORM) else None
        base = jensen.get((r["data_set"], k))
        out.append({
            "data_set": r["data_set"], "index": r["index"], "k": k,
            "time_s": r["query_median_s"], "time_min_s": r["query_min_s"],
            "time_max_s": r["query_max_s"], "repetitions": int(r["repetitions"]),
            "queries": int(r["queries"]), "points": int(r["points"]),
            "examined": e, "expected": star, "nodes": r["nodes"],
            "refs": line["dr"] + line["dw"] if line else None,
            "d1_misses": line["d1_misses"] if line else None,
            "ll_misses": line["ll_misses"] if line else None,
            "floor_heap_s": own.get("heap"), "floor_buffer_s": own.get("buffer"),
            "floor_bucketkd_s": own.get("bucketkd"),
            "floor_s": min(own.values()) if own else None,
            "floor_star_s": min(at_star.values()) if at_star else None,
            "vs_jensen": r["query_median_s"] / base if base else None,
            "row": r})
    return out
