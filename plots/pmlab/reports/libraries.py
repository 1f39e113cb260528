"""results/libraries/report.md from experiments/run libraries' outputs in
that folder (libraries.csv, libraries_stats.json, libraries_tuned.json):
the versions measured, the headline table, the ranking of the exact back
ends per workload and where it changes (uniform against photon-shaped
data, small against large k, with and without the radius cap), build time
and memory, threads, the tuning, and the approximate back ends' recall
against speed. Every sentence is computed from the data; "faster" and
"slower" are pmlab stats' verdicts (Mann-Whitney U and a bootstrap interval
of the ratio of medians), never a bare ratio."""
import json
import os
import statistics

from .. import libraries as lib
from ..csvio import read
from ..markdown import table
from . import head, section

GROUP = "libraries"


def rows(d):
    """The rows of libraries_exact.csv and libraries_recall.csv, those there."""
    out = []
    for name in ("libraries_exact.csv", "libraries_recall.csv"):
        path = os.path.join(d, name)
        if os.path.exists(path):
            out += read(path)
    return out


def us(s):
    return f"{1e6 * s:.3g}"


def stats_of(d):
    """{(data set, A, B, k, radius_cap, threads): comparison of B against A}
    of libraries_stats.json (pmlab stats, every exact back end against every
    other)."""
    path = os.path.join(d, "libraries_stats.json")
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return {tuple(c["key"]): c for c in json.load(f)}


def verdict(stats, ds, r, fastest):
    """pmlab stats' verdict on r against the fastest of its workload."""
    c = stats.get((ds, fastest["index"], r["index"], int(r["k"]), str(r.get("radius_cap")),
                   int(r["threads"])))
    if not c:
        return "–"
    v = c["verdict"]
    if None in (c.get("ratio"), c.get("ratio_low"), c.get("ratio_high")):
        return f"{v} (p = {c['p']:.2g}; the ratio is undefined)"
    return f"{v} ({c['ratio']:.2f} x [{c['ratio_low']:.2f}, {c['ratio_high']:.2f}], p = {c['p']:.2g})"


def same_within_noise(stats, ds, a, b):
    """Whether pmlab stats found b no different from a (or did not compare them)."""
    c = stats.get((ds, a["index"], b["index"], int(a["k"]), str(a.get("radius_cap")),
                   int(a["threads"])))
    return c is None or c["verdict"] not in ("faster", "slower")


def order_text(stats, ds, g):
    """The specs fastest first, joined by < where pmlab stats says the next
    is slower and by ~ where the two are the same within noise."""
    out = g[0]["index"]
    for prev, r in zip(g, g[1:]):
        out += (" ~ " if same_within_noise(stats, ds, prev, r) else " < ") + r["index"]
    return out


@head(GROUP)
def opening(d):
    out = ["# pmlab: index libraries compared on photon-shaped data\n",
           "Written by `experiments/run libraries` from the study in "
           "`experiments/libraries.toml`. Times are medians over the repetitions; every "
           "\"faster\" or \"slower\" below is `pmlab stats`' verdict (Mann-Whitney U, p < 0.05, "
           "and a 95 % bootstrap interval of the ratio of medians that excludes 1).\n"]
    rs = rows(d)
    if rs:
        r = rs[0]
        out.append(f"Machine: {r.get('cpu')}; {r.get('compiler')} {r.get('flags')}; revision "
                   f"{r.get('git')}; {r.get('date')}.\n")
        libs = str(r.get("libraries"))
        out.append(f"Libraries measured, as their headers report them: {libs}." +
                   (" Debian 12 packages nanoflann as 1.4.3, whose header still says "
                    "1.4.2; newer releases add a concurrent build and a radius-capped k-NN "
                    "search, not measured here." if "nanoflann 1.4.2" in libs else "") + "\n")
        out += ["## The data sets\n", data_set_table(rs)]
    return out


def data_set_table(rs):
    body = []
    for ds, g in lib.by(rs, lambda r: r["data_set"]).items():
        r = g[0]
        scene = os.path.basename(str(r.get("scene") or "–")).removesuffix(".toml")
        body.append([ds, f"{int(r['points']):,}", scene, r.get("data"),
                     f"{int(r['queries']):,} {r.get('query_data')}"])
    return table(["data set", "points", "scene", "points are", "queries"], body)


def headline(rs, k):
    """Exact back ends at their defaults and at their tuned settings (the
    specs with parameters), one thread, no cap: median query time at k per
    data set, and the rank."""
    exact = [r for r in rs if r["part"] == "exact" and int(r["threads"]) == 1
             and lib.cap(r) == "none" and int(r["k"]) == k]
    sets = list(lib.by(exact, lambda r: r["data_set"]))
    names = sorted({r["index"] for r in exact})
    ranks = {}
    for ds in sets:
        order = sorted((r for r in exact if r["data_set"] == ds), key=lambda r: r["query_median_s"])
        for i, r in enumerate(order):
            ranks[(ds, r["index"])] = (i + 1, r)
    body = []
    for name in sorted(names, key=lambda n: statistics.fmean(
            ranks[(ds, n)][0] for ds in sets if (ds, n) in ranks)):
        cells = []
        for ds in sets:
            rank, r = ranks.get((ds, name), (None, None))
            cells.append(f"{us(r['query_median_s'])} ({rank})" if r else "–")
        body.append([name] + cells)
    return table(["back end"] + [f"{ds}: us (rank)" for ds in sets], body)


def leader(stats, ds, g):
    """The fastest of a workload, with the runner-up when pmlab stats cannot
    tell them apart."""
    if len(g) > 1 and same_within_noise(stats, ds, g[0], g[1]):
        return f"{g[0]['index']} (~ {g[1]['index']}, within noise)"
    return g[0]["index"]


def where_ranking_changes(rs, stats):
    """Sentences: the fastest per workload, and Kendall's tau of the orders
    of the medians between uniform and photon data, small and large k, with
    and without the cap."""
    w = {}
    for r in rs:
        if r["part"] != "exact":
            continue
        w.setdefault((r["data_set"], int(r["k"]), lib.cap(r), int(r["threads"])), []).append(r)
    w = {key: sorted(g, key=lambda r: r["query_median_s"]) for key, g in w.items()}
    out = []
    sets = sorted({key[0] for key in w})
    ks = sorted({key[1] for key in w})
    uniform = [s for s in sets if s.startswith("uniform")]
    photon = [s for s in sets if s not in uniform]
    lines = []
    if uniform:
        u = uniform[0]
        for s in photon:
            taus, changed = [], []
            for k in ks:
                a, b = w.get((u, k, "none", 1)), w.get((s, k, "none", 1))
                if a and b:
                    taus.append(lib.kendall_tau(lib.ranking(a), lib.ranking(b)))
                    if a[0]["index"] != b[0]["index"]:
                        changed.append(f"k = {k}: {leader(stats, u, a)} on {u}, "
                                       f"{leader(stats, s, b)} here")
            if taus:
                lines.append(f"- **{u} against {s}** (1 thread, no cap): Kendall's tau of the "
                             f"orders {min(taus):.2f} to {max(taus):.2f}; "
                             + ("the fastest changes at " + "; ".join(changed) if changed
                                else "the same back end is fastest at every k") + ".")
    for s in sets if len(ks) > 1 else []:
        small, large = w.get((s, ks[0], "none", 1)), w.get((s, ks[-1], "none", 1))
        if small and large:
            tau = lib.kendall_tau(lib.ranking(small), lib.ranking(large))
            lines.append(f"- **k = {ks[0]} against k = {ks[-1]} on {s}**: fastest "
                         f"{leader(stats, s, small)} and {leader(stats, s, large)}; "
                         f"tau {tau:.2f}.")
    for s in sets:
        taus, changed = [], []
        for k in ks:
            a, b = w.get((s, k, "none", 1)), w.get((s, k, "estimate", 1))
            if a and b:
                taus.append(lib.kendall_tau(lib.ranking(a), lib.ranking(b)))
                if a[0]["index"] != b[0]["index"]:
                    changed.append(f"k = {k} ({leader(stats, s, a)} -> {leader(stats, s, b)})")
        if taus:
            lines.append(f"- **the radius cap on {s}**: tau {min(taus):.2f} to {max(taus):.2f}; "
                         + ("the fastest changes at " + ", ".join(changed) if changed
                            else "the fastest is the same with and without it") + ".")
    out.append("\n".join(lines) + "\n")
    return out


def ranking_table(rs, stats):
    """Per data set and k (1 thread, no cap): the back ends fastest first,
    each with pmlab stats' verdict against the fastest."""
    body = []
    for r0 in sorted({(r["data_set"], int(r["k"])) for r in rs if r["part"] == "exact"}):
        ds, k = r0
        g = sorted((r for r in rs if r["part"] == "exact" and r["data_set"] == ds
                    and int(r["k"]) == k and int(r["threads"]) == 1 and lib.cap(r) == "none"),
                   key=lambda r: r["query_median_s"])
        if not g:
            continue
        second = verdict(stats, ds, g[1], g[0]) if len(g) > 1 else "–"
        body.append([ds, k, order_text(stats, ds, g), second])
    return table(["data set", "k", "order (fastest first; ~: the same within noise)",
                  "runner-up against the fastest"], body)


def build_memory_table(rs, k):
    g = [r for r in rs if r["part"] == "exact" and int(r["threads"]) == 1 and lib.cap(r) == "none"]
    body = []
    for (ds, index), x in sorted(lib.by(g, lambda r: (r["data_set"], r["index"])).items()):
        r = x[0]
        dist = [y.get("distances") for y in x if int(y["k"]) == k]
        body.append([ds, index, f"{1e3 * r['balance_median_s']:.3g}",
                     f"{r['memory_bytes']:.3g}" if r.get("memory_bytes") is not None else "–",
                     f"{r['resident_bytes']:.3g}" if r.get("resident_bytes") is not None else "–",
                     f"{dist[0]:.0f}" if dist and dist[0] is not None else "hidden"])
    return table(["data set", "back end", "build (ms)", "own count (B/point)",
                  "resident (B/point)", f"distances per {k}-NN query"], body)


def threads_table(rs, k):
    g = [r for r in rs if r["part"] == "exact" and lib.cap(r) == "none" and int(r["k"]) == k]
    body = []
    for (ds, index), x in sorted(lib.by(g, lambda r: (r["data_set"], r["index"])).items()):
        one = [r for r in x if int(r["threads"]) == 1]
        two = [r for r in x if int(r["threads"]) == 2]
        if one and two:
            # Throughput: threads / latency of a query timed alone.
            speed = 2 * one[0]["query_median_s"] / two[0]["query_median_s"]
            build = one[0]["balance_median_s"] / two[0]["balance_median_s"]
            note = "serialized" if two[0].get("serialized") else ""
            body.append([ds, index, f"{speed:.2f}", f"{build:.2f}", note])
    return table(["data set", "back end", "query throughput 2 / 1 threads",
                  "build speed-up", ""], body)


def recall_table(rs):
    """Per data set and k: each approximate back end's fastest setting that
    reaches recall 0.9 and 0.99, in queries per second, beside the fastest
    exact back end's (one thread, no cap): what approximation buys."""
    g = [r for r in rs if r["part"] == "recall" and int(r["threads"]) == 1]
    exact = {}
    for r in rs:
        if r["part"] == "exact" and int(r["threads"]) == 1 and lib.cap(r) == "none":
            key = (r["data_set"], int(r["k"]))
            if key not in exact or lib.qps(r) > lib.qps(exact[key]):
                exact[key] = r
    body = []
    for (ds, k, b), x in sorted(lib.by(g, lambda r: (r["data_set"], int(r["k"]),
                                                       lib.backend(r))).items()):
        best_exact = exact.get((ds, k))
        cells = [f"{lib.qps(best_exact):,.0f} ({best_exact['index']})" if best_exact else "–"]
        for target in (0.9, 0.99):
            ok = [r for r in x if r.get("recall") is not None and r["recall"] >= target]
            best = max(ok, key=lib.qps) if ok else None
            cells.append(f"{lib.qps(best):,.0f} ({lib.variant(best)})" if best else "not reached")
        body.append([ds, k, b] + cells)
    return table(["data set", "k", "back end", "fastest exact: q/s", "q/s at recall >= 0.9",
                  "q/s at recall >= 0.99"], body)


def tuning_section(d, rs):
    path = os.path.join(d, "libraries_tuned.json")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        t = json.load(f)
    g = [r for r in rs if r["part"] == "tuning"]
    body = []
    for b, specs in t["tuning"].items():
        cells = []
        for spec in specs:
            times = [r["query_median_s"] for r in g if r["index"] == spec]
            if times:
                cells.append(f"{spec.split(':', 1)[1]}: {us(statistics.geometric_mean(times))}")
        body.append([b, "; ".join(cells), next((s for s in t["tuned"] if s.startswith(b + ":")),
                                                "the default")])
    k = int(g[0]["k"]) if g else 0
    return ["### Tuning each back end's size knob\n",
            f"{k}-NN, one thread, no cap; geometric mean over the data sets of the median query "
            "time (us). The fastest setting, where it is not the default, is measured beside "
            "the default in every table above.\n",
            table(["back end", "setting: us", "chosen"], body)]


@section(GROUP, "libraries_exact")
def exact_section(d):
    rs = rows(d)
    stats = stats_of(d)
    ks = sorted({int(r["k"]) for r in rs if r["part"] == "exact"})
    middle = min(ks, key=lambda k: abs(k - 50)) if ks else 50
    out = []
    for k in [k for k in (50, 500) if k in ks] or ks[-1:]:
        out += [f"## Headline: {k}-NN, exact back ends, one thread, no radius cap\n",
                "Median query time in microseconds and the rank on each data set.\n",
                headline(rs, k)]
    out += ["![exact back ends: time against k](libraries_exact.png)\n",
            "## The ranking per workload\n", ranking_table(rs, stats),
            "## Where the ranking changes\n",
            "Kendall's tau compares the orders of the medians (1: the same order, -1: "
            "reversed); a fastest back end whose lead pmlab stats cannot tell from noise is "
            "named with its runner-up.\n"] + where_ranking_changes(rs, stats)
    out += ["## Build time, memory and work per query\n",
            "Memory is measured the same way for every back end: the resident anonymous memory "
            "the build leaves (`/proc/self/smaps_rollup` after `malloc_trim`, docs/indexes.md); "
            "the back end's own count is shown beside it where its library has one. Distances "
            "are the points examined per query, where the library lets them be counted.\n",
            build_memory_table(rs, middle)]
    if any(int(r["threads"]) > 1 for r in rs):
        out += [f"## Two threads ({middle}-NN, no cap)\n",
                "Query throughput is threads over the latency of a query timed alone; a "
                "serialized back end (ANN, whose search state is global) cannot gain.\n",
                threads_table(rs, middle)]
    out += tuning_section(d, rs)
    return "\n".join(out)


@section(GROUP, "libraries_recall")
def recall_section(d):
    return "\n".join(["## Approximate searches: recall against speed\n",
                      "![recall against queries per second](libraries_recall.png)\n",
                      recall_table(rows(d))])
