"""What the libraries group's figures and report share: a row's data set,
workload and back end, queries per second, the Pareto front of recall
against speed, and the rankings of exact back ends per workload."""
import math

from .csvio import group


def backend(r):
    """The library's name: the spec before its parameters (ann:eps=1 -> ann)."""
    return str(r["index"]).split(":")[0]


def variant(r):
    """The back end with its build and query parameters, as the row names them."""
    q = r.get("index_query")
    return r["index"] + (f" [{q.split(':', 1)[1]}]" if q and ":" in str(q) else "")


def dataset(r):
    """The data set's name (the runner's `data_set` column), ann-benchmarks
    style: uniform-1M, cornell-photons-1M."""
    return r["data_set"]


def cap(r):
    """'none' or 'estimate' (the estimate's default radius cap)."""
    return "estimate" if r.get("radius_cap") == "estimate" else "none"


def qps(r):
    """Queries per second of one thread: the sweep's time is the mean latency
    of a query timed alone, `threads` of them at once."""
    return 1.0 / r["query_median_s"]


def pareto(points):
    """The (recall, qps) points no other beats in both, by recall falling."""
    front, best = [], -math.inf
    for rec, q in sorted(points, key=lambda p: (-p[0], -p[1])):
        if q > best:
            front.append((rec, q))
            best = q
    return front


def ranking(rs):
    """The specs of rows already in order."""
    return [r["index"] for r in rs]


def kendall_tau(a, b):
    """Kendall's tau between two orders of the same names (1: the same order)."""
    common = [x for x in a if x in b]
    pos = {x: i for i, x in enumerate(b)}
    n = len(common)
    if n < 2:
        return 1.0
    s = 0
    for i in range(n):
        for j in range(i + 1, n):
            s += 1 if pos[common[i]] < pos[common[j]] else -1
    return s / (n * (n - 1) / 2)


def by(rows, key):
    return group([dict(r, _key=key(r)) for r in rows], "_key")
