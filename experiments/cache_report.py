#!/usr/bin/python3
"""Writes results/cache/report.md from the cache experiments' outputs in that
folder: the machine's caches, the knees of the timed curves per record
layout, the simulated caches' knees, the split under each simulated cache,
locality, and whether the paper's explanation (40-byte photons filling a
512 KB L2 at about 13,000 photons) holds. Every sentence is computed from
the data. Usage: cache_report.py DIR"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "plots"))
import cache_common as cc  # noqa: E402
import sweep_csv as sc  # noqa: E402

PAPER_L2 = 512 << 10
PAPER_RECORD = 40
# A last-level miss's cost in instructions' time, for the split's model
# only (a DRAM access of about 80 ns at 4 instructions a ns): stated, not
# measured.
MISS_COST = 300


def table(header, body):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in body]
    return "\n".join(lines) + "\n"


def g3(v):
    return f"{v:.3g}"


def count(v):
    return f"{v:,.0f}"


def machine(d):
    out = ["## The machine\n"]
    path = os.path.join(d, "machine.json")
    if os.path.exists(path):
        m = json.load(open(path))
        out.append(f"{m.get('cpu_model', '?')}, {m.get('cores', '?')} cores "
                   "(`pmlab info --json`, saved as machine.json).\n")
        out.append(table(["level", "type", "size", "line (B)", "ways", "source"],
                         [[c.get("level"), c.get("type"),
                           cc.fmt_bytes(c["size_bytes"]) if c.get("size_bytes") else "unknown",
                           c.get("line_bytes") or "?", c.get("ways") or "?", c.get("source")]
                          for c in m.get("caches", [])]))
        notes = [c["note"] for c in m.get("caches", []) if c.get("note")]
        out += [n + "\n" for n in notes]
    path = os.path.join(d, "cache_perf.json")
    if os.path.exists(path):
        p = json.load(open(path))
        if p.get("supported"):
            out.append("Hardware counters: perf stat counts " + ", ".join(p["counted"]) +
                       "; cache_perf.json has them for the balance and lookup at "
                       "1e4 ... 1e7 photons.\n")
        else:
            out.append(f"Hardware counters: none. {p.get('reason', '')}. The cache figures "
                       "below are therefore timings and cachegrind's simulation, not counts "
                       "of this CPU's misses.\n")
    return "\n".join(out)


def knee_row(label, k, footprint, caches):
    if k is None:
        return [label, "too few points", "", "", "", ""]
    ratios = ", ".join(f"{name} {k['knee'] * footprint / size:.2g}" for name, size in caches)
    sig = "yes" if k["significant"] else f"no (p = {k['p']:.2g})"
    return [label, count(k["knee"]), f"{count(k['lo'])} ... {count(k['hi'])}",
            f"{k['slope_before']:.2f} -> {k['slope_after']:.2f}", sig, ratios]


KNEE_HEADER = ["layout", "knee (photons)", "90 % interval", "log-log slope", "significant",
               "knee x bytes / cache"]


def cache_knee(d):
    rows = sc.read(os.path.join(d, "cache_knee.csv"))
    caches = cc.machine_caches(rows[0])
    out = ["## cache_knee: map size against the caches\n",
           "One map of N random photons (uniform in the unit cube), N from "
           f"{count(min(r['points'] for r in rows))} to {count(max(r['points'] for r in rows))}, "
           "one thread, medians of the repetitions; balance = building the tree, lookup = one "
           "500-NN query (mean of the queries). The knee is where the log-log slope changes "
           "(plots/knee.py: a continuous two-segment fit, its 90 % interval by a residual "
           "bootstrap, significant when it beats a straight line at p < 0.01 and the slope "
           "changes by 0.15 or more). 'knee x bytes / cache' is the working set at the knee "
           "over each known cache: near 1 for the cache that explains it. The balance moves "
           "16-byte items whatever the record, so its working set is 16 B a photon; the "
           "lookup's is the record.\n",
           "![cache_knee](cache_knee.png)\n"]
    found = {}
    for timing, value, footprint in (
            ("balance", lambda r: r["balance_median_s"] / r["points"],
             lambda s: cc.BALANCE_ITEM_BYTES),
            ("lookup", lambda r: r["query_median_s"], cc.record_bytes)):
        body = []
        for spec, rs in sc.group(rows, "index").items():
            k = cc.knee_of([(r["points"], value(r)) for r in rs])
            found[(timing, spec)] = k
            body.append(knee_row(cc.layout_name(spec), k, footprint(spec), caches))
        out += [f"**{timing}**\n", table(KNEE_HEADER, body)]
    paper_knee = PAPER_L2 / PAPER_RECORD
    look = {s: k for (t, s), k in found.items() if t == "lookup" and k and k["significant"]}
    if len(look) >= 2:
        ks = sorted((cc.record_bytes(s), k["knee"], s) for s, k in look.items())
        spread_points = max(k for _, k, _ in ks) / min(k for _, k, _ in ks)
        spread_bytes = (max(b * k for b, k, _ in ks) / min(b * k for b, k, _ in ks))
        verdict = ("moves with the record size (its working set at the knee varies "
                   f"{spread_bytes:.2g} x across layouts, its photon count {spread_points:.2g} x)"
                   if spread_bytes < spread_points else
                   "does not move with the record size as a cache would make it "
                   f"(working set at the knee varies {spread_bytes:.2g} x, photon count "
                   f"{spread_points:.2g} x)")
        out.append(f"The lookup's knee {verdict}.\n")
    out.append(f"The paper's figure: 512 KB / 40 B = {count(paper_knee)} photons.\n")
    return "\n".join(out)


def cache_locality(d):
    rows = sc.read(os.path.join(d, "cache_locality.csv"))
    keys = sorted({(r["index"], str(r["payload"]), r["points"]) for r in rows},
                  key=lambda k: (k[0], k[1], k[2]))
    body = []
    for index, payload, n in keys:
        t = {r["locality"]: r["query_median_s"] for r in rows
             if r["index"] == index and str(r["payload"]) == payload and r["points"] == n}
        if "input" in t and "tree" in t:
            body.append([index, payload, count(n), g3(1e6 * t["input"]), g3(1e6 * t["tree"]),
                         f"{t['input'] / t['tree']:.2f}"])
    out = ["## cache_locality: input order against tree order\n",
           "500-NN lookups that also read each neighbour's payload record (power, and direction "
           "where the layout has one), as an estimate does. 'tree': the points and payloads "
           "permuted into the index's storage order before the timed build.\n",
           table(["index", "payload (B)", "photons", "input (us)", "tree (us)", "input / tree"],
                 body)]
    return "\n".join(out)


def sim_knees(rows, kernel):
    """{(spec, llc): knee} of the simulated curves (cache_common.sim_knee)."""
    out = {}
    for r in rows:
        if r["kernel"] == kernel:
            out.setdefault((r["index"], r["llc"]), []).append(r)
    return {key: cc.sim_knee(kernel, rs) for key, rs in out.items()}


def cache_sim(d):
    rows = sc.read(os.path.join(d, "cache_sim.csv"))
    q = [r["queries"] for r in rows if r["kernel"] == "lookup"]
    out = ["## cache_sim: simulated last-level caches (cachegrind)\n",
           "The same kernels under `valgrind --tool=cachegrind` (pmlab-cache-kernel, built for "
           "x86-64-v3), one simulated last-level cache per curve; counts are of the kernel "
           "alone (a run with the kernel minus a run that only sets it up), per photon for the "
           "balance and per query for the lookup"
           + (f" ({count(q[0])} queries a point)" if q else "") +
           ". Instruction counts do not depend on the machine's load. Knees: the balance's by "
           "the hinge fit of cache_knee (its misses rise from about one a photon, the "
           "compulsory ones); the lookup's where the last level stops serving half of the L1's "
           "misses (LL misses / L1 misses crosses 0.5, interpolated between the two sizes that "
           "bracket it, which are its interval): below it the lookup misses almost never.\n",
           "![cache_sim](cache_sim.png)\n"]
    for kernel in ("balance", "lookup"):
        knees = sim_knees(rows, kernel)
        if not knees:
            continue
        footprint = (lambda s: cc.BALANCE_ITEM_BYTES) if kernel == "balance" else cc.record_bytes
        body = []
        for (spec, llc), k in sorted(knees.items(), key=lambda kv: (kv[0][0], kv[0][1])):
            if k is None:
                body.append([cc.layout_name(spec), cc.fmt_bytes(llc), "beyond the grid", "",
                             "no", ""])
                continue
            b = footprint(spec)
            body.append([cc.layout_name(spec), cc.fmt_bytes(llc), count(k["knee"]),
                         f"{count(k['lo'])} ... {count(k['hi'])}",
                         "yes" if k["significant"] else "no", f"{k['knee'] * b / llc:.2g}"])
        out += [f"**{kernel}** (LL misses)\n",
                table(["layout", "simulated LL", "knee (photons)", "interval",
                       "significant", "knee x bytes / LL"], body)]
        # Does the knee follow the cache? The slope of log(knee) on log(LL)
        # over the significant knees, per layout (1: proportional).
        for spec in sorted({s for s, _ in knees}):
            pts = [(math.log(llc), math.log(k["knee"])) for (s, llc), k in knees.items()
                   if s == spec and k and k["significant"]]
            if len(pts) >= 3:
                mx = sum(p[0] for p in pts) / len(pts)
                my = sum(p[1] for p in pts) / len(pts)
                slope = (sum((p[0] - mx) * (p[1] - my) for p in pts) /
                         sum((p[0] - mx) ** 2 for p in pts))
                out.append(f"{kernel}, record {cc.layout_name(spec)}: the knee moves as "
                           f"LL^{slope:.2f} over {len(pts)} simulated sizes "
                           f"({'it follows the cache' if 0.5 < slope < 1.5 else 'it does not follow the cache'}).\n")
    return "\n".join(out)


def cache_split(d):
    rows = sc.read(os.path.join(d, "cache_split.csv"))
    out = ["## cache_split: does splitting help more when the cache is small?\n",
           "1e6 photons split into M maps (the paper's Figure 7), under each simulated "
           "last-level cache. The instruction ratio is the work splitting saves whatever the "
           "cache (n log n on smaller n); the misses are what a cache of that size adds. "
           f"'modelled speed-up' charges {MISS_COST} instructions' time per LL miss (a stated "
           "model, not a measurement).\n", "![cache_split](cache_split.png)\n"]
    timed = {}
    path = os.path.join(d, "cache_split_time.csv")
    if os.path.exists(path):
        for r in sc.read(path):
            timed[r["maps"]] = r
    for kernel in ("balance", "lookup"):
        rs = [r for r in rows if r["kernel"] == kernel]
        if not rs:
            continue
        maps = sorted({r["maps"] for r in rs})
        lo, hi = maps[0], maps[-1]
        body = []
        for llc in sorted({r["llc"] for r in rs}):
            at = {r["maps"]: r for r in rs if r["llc"] == llc}
            if lo not in at or hi not in at:
                continue
            a, b = at[lo], at[hi]
            ir = a["ir"] / b["ir"]
            model = (a["ir"] + MISS_COST * a["ll_misses"]) / (b["ir"] + MISS_COST * b["ll_misses"])
            body.append([cc.fmt_bytes(llc), g3(a["ll_misses"]), g3(b["ll_misses"]),
                         f"{ir:.2f}", f"{model:.2f}", f"{math.log(ir) / math.log(model):.0%}"
                         if model > 1.001 else "n/a"])
        out += [f"**{kernel}**, M = {int(lo)} against M = {int(hi)}\n",
                table(["simulated LL", f"LL misses M={int(lo)}", f"LL misses M={int(hi)}",
                       "instruction ratio", "modelled speed-up", "share of n log n"], body)]
        key = "balance_median_s" if kernel == "balance" else "query_median_s"
        if lo in timed and hi in timed:
            t = timed[lo][key] / timed[hi][key]
            ir_all = [r for r in rs if r["maps"] == lo][0]["ir"] / \
                [r for r in rs if r["maps"] == hi][0]["ir"]
            share = math.log(ir_all) / math.log(t) if t > 1.001 else float("nan")
            out.append(f"On this machine (timed, one thread, cache_split_time.csv) the {kernel} is "
                       f"{t:.2f} x faster at M = {int(hi)}; the instruction count falls "
                       f"{ir_all:.2f} x, so {share:.0%} of the speed-up (in log terms) is the work "
                       f"saved and {1 - share:.0%} is memory behaviour.\n")
    return "\n".join(out)


SECTIONS = [("cache_knee.csv", cache_knee), ("cache_locality.csv", cache_locality),
            ("cache_sim.csv", cache_sim), ("cache_split.csv", cache_split)]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    parts = ["# pmlab: cache-size sensitivity\n",
             "Written by `experiments/run cache`. The paper explains its balance-time knee by "
             "40-byte photons filling a 512 KB L2 at about 13,000 photons; these experiments "
             "test that on this machine's caches and on simulated ones.\n", machine(d)]
    for name, section in SECTIONS:
        if os.path.exists(os.path.join(d, name)):
            parts.append(section(d))
    tmp = os.path.join(d, "report.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(parts))
    os.replace(tmp, os.path.join(d, "report.md"))


if __name__ == "__main__":
    main()
