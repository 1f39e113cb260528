"""results/cache/report.md from the cache experiments' outputs in that
folder: the machine's caches, the knees of the timed curves per record
layout, the simulated caches' knees, the split under each simulated cache,
locality, and whether the paper's explanation (40-byte photons filling a
512 KB L2 at about 13,000 photons) holds. Every sentence is computed from
the data."""
import json
import math
import os

from .. import cache as cc
from .. import paper
from ..csvio import group, read
from ..markdown import table
from . import head, section

GROUP = "cache"
PAPER_L2 = paper.L2_BYTES
PAPER_RECORD = paper.PHOTON_BYTES
PAPER_L2_TEXT = f"{PAPER_L2 >> 10} KB"

# A last-level miss's cost in instructions' time, for the split's model
# only (a DRAM access of about 80 ns at 4 instructions a ns): stated, not
# measured.
MISS_COST = 300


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
        out.append(table(["cache", "type", "size", "line (B)", "ways", "source"],
                         [[f"L{c.get('level')}" + ({"Data": "d", "Instruction": "i"}.get(
                             c.get("type"), "") if c.get("level") == 1 else ""), c.get("type"),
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


def knee_text(k):
    return count(k["knee"]) + (" (the fit's edge)" if k.get("at_edge") else "")


def knee_row(label, k, footprint, caches):
    if k is None:
        return [label, "too few points", "", "", "", ""]
    ratios = ", ".join(f"{name} {k['knee'] * footprint / size:.2g}" for name, size in caches)
    sig = "yes" if k["significant"] else f"no (p = {k['p']:.2g})"
    return [label, knee_text(k), f"{count(k['lo'])} ... {count(k['hi'])}",
            f"{k['slope_before']:.2f} -> {k['slope_after']:.2f}", sig, ratios]


KNEE_HEADER = ["layout", "knee (photons)", "~90 % interval", "log-log slope", "significant",
               "knee x bytes / cache"]


def threads_text(rows):
    t = sorted({int(r["threads"]) for r in rows})
    return "one thread" if t == [1] else "threads " + ", ".join(map(str, t))


def timed_knees(rows):
    """{(timing, spec): knee or None} of cache_knee's curves: the balance per
    photon per tree level, the lookup from N = 20 k."""
    k_nn = rows[0]["k"]
    found = {}
    for timing, value, xmin in (("balance", cc.balance_per_level, 0),
                                ("lookup", lambda r: r["query_median_s"],
                                 cc.LOOKUP_MIN_POINTS_PER_K * k_nn)):
        for spec, rs in group(rows, "index").items():
            found[(timing, spec)] = cc.knee_of([(r["points"], value(r)) for r in rs], xmin)
    return found


@section(GROUP, "cache_knee")
def cache_knee(d):
    rows = read(os.path.join(d, "cache_knee.csv"))
    caches = cc.machine_caches(rows[0])
    k_nn = rows[0]["k"]
    out = ["## cache_knee: map size against the caches\n",
           "One map of N random photons (uniform in the unit cube), N from "
           f"{count(min(r['points'] for r in rows))} to {count(max(r['points'] for r in rows))}, "
           f"{threads_text(rows)}, medians of the repetitions; balance = building the tree, "
           f"lookup = one {int(k_nn)}-NN query (mean of the queries). The knee is where the log-log slope changes "
           "(plots/pmlab/knee.py: a continuous two-segment fit, its approximate 90 % interval by a residual "
           "bootstrap, significant when it beats a straight line at p < 0.01 and the slope "
           "changes by 0.15 or more). The balance's knee is fitted to its time per photon per "
           "tree level, t / (N log2 N), which is flat while the caches serve it; the "
           f"lookup's from N = {cc.LOOKUP_MIN_POINTS_PER_K} k = {count(cc.LOOKUP_MIN_POINTS_PER_K * k_nn)} "
           "up (below, one query reads a large share of the map). "
           "'knee x bytes / cache' is the working set at the knee "
           "over each known cache: near 1 for the cache that explains it. The balance moves "
           "16-byte items whatever the record, so its working set is 16 B a photon; the "
           "lookup's is the record.\n",
           "The layouts (indexes/photon_records.h): 40 B, the paper's photon (position, power, "
           "direction as floats, axis and flags); 28 B, photonmap.cc's (direction as two bytes, "
           "within 0.8 degrees); 16 B, position and Ward's shared-exponent power (within 2^-7 "
           "of the largest component) and **no direction, so estimates from it cannot apply "
           "the direction (front-side) filter**; SoA, the positions as three float arrays "
           "(12 B a photon, the payload elsewhere). Every layout gives exactly brute force's "
           "neighbours (tests/jensen_test.cpp).\n",
           "![cache_knee](cache_knee.png)\n"]
    found = timed_knees(rows)
    for timing, footprint in (("balance", lambda s: cc.BALANCE_ITEM_BYTES),
                              ("lookup", cc.record_bytes)):
        body = [knee_row(cc.layout_name(spec), found[(timing, spec)], footprint(spec), caches)
                for spec in group(rows, "index")]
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
    out.append(f"The paper's figure: {PAPER_L2_TEXT} / {PAPER_RECORD} B = {count(paper_knee)} photons.\n")
    return "\n".join(out)


@section(GROUP, "cache_locality")
def cache_locality(d):
    rows = read(os.path.join(d, "cache_locality.csv"))
    def payload(r):
        v = r["payload"]
        return str(int(v)) if isinstance(v, float) else str(v)

    keys = sorted({(r["index"], payload(r), r["points"]) for r in rows})
    body = []
    for index, p, n in keys:
        t = {r["locality"]: r["query_median_s"] for r in rows
             if r["index"] == index and payload(r) == p and r["points"] == n}
        if "input" in t and "tree" in t:
            body.append([index, p, count(n), g3(1e6 * t["input"]), g3(1e6 * t["tree"]),
                         f"{t['input'] / t['tree']:.2f}"])
    out = ["## cache_locality: input order against tree order\n",
           f"{int(rows[0]['k'])}-NN lookups ({threads_text(rows)}) that also read each "
           "neighbour's payload record (power, and direction where the layout has one), as an "
           "estimate does. 'tree': the points and payloads "
           "permuted into the index's storage order before the timed build.\n",
           table(["index", "payload (B)", "photons", "input (us)", "tree (us)", "input / tree"],
                 body)]
    return "\n".join(out)


def sim_knees(rows, kernel):
    """{(spec, llc): knee} of the simulated curves (pmlab.cache.sim_knee)."""
    out = {}
    for r in rows:
        if r["kernel"] == kernel:
            out.setdefault((r["index"], r["llc"]), []).append(r)
    return {key: cc.sim_knee(kernel, rs) for key, rs in out.items()}


def follows(knees, spec):
    """(slope of log knee on log LL, number of sizes) over a layout's
    significant simulated knees (not those at the fit's edge), or None below
    three."""
    pts = [(math.log(llc), math.log(k["knee"])) for (s, llc), k in knees.items()
           if s == spec and k and k["significant"] and not k.get("at_edge")]
    if len(pts) < 3:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    return (sum((p[0] - mx) * (p[1] - my) for p in pts) /
            sum((p[0] - mx) ** 2 for p in pts), len(pts))


@section(GROUP, "cache_sim")
def cache_sim(d):
    rows = read(os.path.join(d, "cache_sim.csv"))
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
            body.append([cc.layout_name(spec), cc.fmt_bytes(llc), knee_text(k),
                         f"{count(k['lo'])} ... {count(k['hi'])}",
                         "yes" if k["significant"] else "no", f"{k['knee'] * b / llc:.2g}"])
        out += [f"**{kernel}** (LL misses)\n",
                table(["layout", "simulated LL", "knee (photons)", "interval",
                       "significant", "knee x bytes / LL"], body)]
        body = []
        for spec in sorted({s for s, _ in knees}):
            f = follows(knees, spec)
            body.append([cc.layout_name(spec), f"LL^{f[0]:.2f} ({f[1]} sizes)" if f else
                         "too few significant knees"])
        out += [f"How the {kernel}'s knee moves with the simulated cache (the slope of log knee "
                "on log LL over the significant knees; 1: in proportion):\n",
                table(["layout", "knee moves as"], body)]
    return "\n".join(out)


# pmlab stats --json on cache_split_time.csv (M = the smallest as A),
# written beside it before the report (pmlab.runs.cache).
SPLIT_STATS = "cache_split_time.stats.json"


def split_time_stats(d):
    """{(maps, timing): comparison} from SPLIT_STATS, {} when it is absent."""
    path = os.path.join(d, SPLIT_STATS)
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        j = json.load(f)
    return {(float(c["params_b"]["maps"]), c["timing"]): c for c in j["comparisons"]}


def split_data(d):
    """Per kernel: (lo, hi, [(llc, misses lo, misses hi, instruction ratio,
    modelled speed-up)], timed speed-up or None, pmlab stats' comparison of
    the two timings or None) from cache_split.csv, cache_split_time.csv and
    SPLIT_STATS."""
    rows = read(os.path.join(d, "cache_split.csv"))
    timed = {}
    path = os.path.join(d, "cache_split_time.csv")
    if os.path.exists(path):
        timed = {r["maps"]: r for r in read(path)}
    stats = split_time_stats(d)
    out = {}
    for kernel, key in (("balance", "balance_median_s"), ("lookup", "query_median_s")):
        rs = [r for r in rows if r["kernel"] == kernel]
        if not rs:
            continue
        maps = sorted({r["maps"] for r in rs})
        lo, hi = maps[0], maps[-1]
        per_llc = []
        for llc in sorted({r["llc"] for r in rs}):
            at = {r["maps"]: r for r in rs if r["llc"] == llc}
            if lo in at and hi in at:
                a, b = at[lo], at[hi]
                model = ((a["ir"] + MISS_COST * a["ll_misses"]) /
                         (b["ir"] + MISS_COST * b["ll_misses"]))
                per_llc.append((llc, a["ll_misses"], b["ll_misses"], a["ir"] / b["ir"], model))
        t = timed[lo][key] / timed[hi][key] if lo in timed and hi in timed else None
        out[kernel] = (lo, hi, per_llc, t, stats.get((hi, key[:-len("_median_s")])))
    return out


def noise_text(v):
    """What pmlab stats said of a timed ratio: its interval, p and verdict."""
    if v is None:
        return " (not tested against the repetitions' noise: no pmlab stats output)"
    if v["ratio_low"] is None or v["p"] is None:
        return f" ({v['verdict']})"
    return (f" (time ratio {v['ratio']:.3f}, 95 % interval {v['ratio_low']:.3f} … "
            f"{v['ratio_high']:.3f}, U test p = {v['p']:.2g}: {v['verdict']})")


def share_text(t, ir, v=None):
    """How much of a timed speed-up t the instruction ratio ir explains;
    v: pmlab stats' comparison of the two timings (faster only when it says
    so beyond noise)."""
    note = noise_text(v)
    if v is not None and v["verdict"] != "faster":
        if v["verdict"] == "same within noise" or v["verdict"] == "slower":
            return (f"{'no faster' if v['verdict'] == 'slower' else 'no faster beyond noise'} "
                    f"({t:.2f} x by the medians), though the instruction count falls "
                    f"{ir:.2f} x" + note)
        return f"{t:.2f} x as fast by the medians, no verdict" + note  # too few repetitions
    if t <= 1.001:
        return f"no faster, though the instruction count falls {ir:.2f} x" + note
    share = math.log(ir) / math.log(t)
    if share >= 1:
        return (f"{t:.2f} x faster, less than the {ir:.2f} x fewer instructions: all of it is the "
                "work saved (n log n on smaller n), and memory behaves no better per "
                "instruction" + note)
    return (f"{t:.2f} x faster and runs {ir:.2f} x fewer instructions: {share:.0%} of the "
            f"speed-up (in log terms) is the work saved, {1 - share:.0%} memory behaviour"
            + note)


@section(GROUP, "cache_split", also=("cache_split_time",))
def cache_split(d):
    out = ["## cache_split: does splitting help more when the cache is small?\n",
           "1e6 photons split into M maps (the paper's Figure 7), under each simulated "
           "last-level cache. The instruction ratio is the work splitting saves whatever the "
           "cache (n log n on smaller n); the misses are what a cache of that size adds. "
           f"'modelled speed-up' charges {MISS_COST} instructions' time per LL miss (a stated "
           "model, not a measurement).\n", "![cache_split](cache_split.png)\n"]
    for kernel, (lo, hi, per_llc, t, v) in split_data(d).items():
        body = [[cc.fmt_bytes(llc), g3(ma), g3(mb), f"{ir:.2f}", f"{model:.2f}"]
                for llc, ma, mb, ir, model in per_llc]
        out += [f"**{kernel}**, M = {int(lo)} against M = {int(hi)}\n",
                table(["simulated LL", f"LL misses M={int(lo)}", f"LL misses M={int(hi)}",
                       "instruction ratio", "modelled speed-up"], body)]
        if t and per_llc:
            out.append(f"On this machine (timed, cache_split_time.csv) the {kernel} "
                       f"at M = {int(hi)} is {share_text(t, per_llc[0][3], v)}.\n")
    return "\n".join(out)


def split_summary(d):
    if not os.path.exists(os.path.join(d, "cache_split.csv")):
        return ""
    parts = []
    for kernel, (lo, hi, per_llc, t, v) in split_data(d).items():
        if len(per_llc) < 2:
            continue
        small, large = per_llc[0], per_llc[-1]
        grows = small[4] > large[4] * 1.05
        parts.append(f"the {kernel}'s modelled speed-up from M = {int(lo)} to {int(hi)} is "
                     f"{small[4]:.2f} x under {cc.fmt_bytes(small[0])} and {large[4]:.2f} x under "
                     f"{cc.fmt_bytes(large[0])} ({'it grows as the cache shrinks' if grows else 'about the same'}; "
                     f"instructions alone: {small[3]:.2f} x)"
                     + (f"; timed here it is {share_text(t, small[3], v)}" if t else ""))
    if not parts:
        return ""
    return "- **Splitting:** " + "; ".join(parts) + "."


def verdict(d):
    """The answer first: does the paper's explanation hold, from the data."""
    out = ["## Does the paper's explanation hold?\n"]
    paper_knee = PAPER_L2 / PAPER_RECORD
    sim_path = os.path.join(d, "cache_sim.csv")
    if os.path.exists(sim_path):
        rows = read(sim_path)
        look, bal = sim_knees(rows, "lookup"), sim_knees(rows, "balance")
        # The paper's 512 KiB, or the simulated size nearest it.
        ref = min({r["llc"] for r in rows}, key=lambda l: abs(math.log(l / PAPER_L2)))
        ref_text = cc.fmt_bytes(ref)[:-1] + " " + cc.fmt_bytes(ref)[-1] + "iB" + (
            " (the paper's L2)" if ref == PAPER_L2 else "")
        k40 = look.get(("jensen:record=40", ref))
        f = [x for x in (follows(look, spec) for spec in sorted({s for s, _ in look})) if x]
        spread, by_bytes = record_spread(look)
        if k40 and k40["significant"] and f:
            fill = k40["knee"] * 40 / ref
            holds = by_bytes and all(0.5 < x[0] < 1.5 for x in f) and 0.5 < fill < 4
            out.append(f"- **Lookups: {'yes' if holds else 'no'}, in simulation.** Under a "
                       f"simulated {ref_text} last level the 40-byte tree's lookups "
                       f"start missing at N = {count(k40['knee'])} ({count(k40['lo'])} ... "
                       f"{count(k40['hi'])}), where its records fill "
                       f"{fill:.2g} x the cache; the paper's "
                       f"{count(paper_knee)} is where they fill it once. The knee moves with the "
                       f"cache as LL^{min(x[0] for x in f):.2f} to LL^{max(x[0] for x in f):.2f} "
                       f"across the layouts, {spread}.")
        b40 = bal.get(("jensen:record=40", ref))
        b16 = bal.get(("jensen:record=16", ref))
        fb = [x for x in (follows(bal, spec) for spec in sorted({s for s, _ in bal})) if x]
        if b40 and b16 and b40["significant"] and b16["significant"] and fb:
            same = max(b40["knee"], b16["knee"]) / min(b40["knee"], b16["knee"]) < 1.3
            cache = all(0.5 < x[0] < 1.5 for x in fb)
            out.append("- **Balancing: "
                       + ("the cache explains its knee" if cache else
                          "its knee does not follow the cache")
                       + (", but not the photon's size.** " if same else
                          ", and it moves with the record.** ")
                       + f"At {ref_text} the balance's misses rise from N = {count(b40['knee'])} "
                       f"with 40-byte records and {count(b16['knee'])} with 16-byte ones"
                       + (": this build partitions 16-byte items (position and row) and writes "
                          "each record once, so the items set the knee, at "
                          f"{b40['knee'] * cc.BALANCE_ITEM_BYTES / ref:.2g} x the cache in "
                          "items" if same else "")
                       + f"; it moves as LL^{min(x[0] for x in fb):.2f} to "
                       f"LL^{max(x[0] for x in fb):.2f}.")
    knee_path = os.path.join(d, "cache_knee.csv")
    if os.path.exists(knee_path):
        rows = read(knee_path)
        found = timed_knees(rows)
        sig = [(t, s) for (t, s), k in found.items() if k and k["significant"]]
        per_level = {spec: sorted((r["points"], 1e9 * cc.balance_per_level(r)) for r in rs)
                     for spec, rs in group(rows, "index").items()}
        p40 = per_level.get("jensen:record=40")
        text = (f"- **On this machine's own caches: " +
                ("no knee.** " if not sig else f"{len(sig)} significant knee(s).** ") +
                "Timed (cache_knee), ")
        if p40:
            text += (f"the 40-byte balance costs {p40[0][1]:.2g} ns per photon per tree level at "
                     f"N = {count(p40[0][0])} and {p40[-1][1]:.2g} ns at {count(p40[-1][0])}; ")
        text += ("knees found: " + ", ".join(
            f"{t} {cc.layout_name(s)} at {count(found[(t, s)]['knee'])} (log-log slope "
            f"{found[(t, s)]['slope_before']:.2f} -> {found[(t, s)]['slope_after']:.2f})"
            for t, s in sig)
                 if sig else "neither the balance nor the lookup has a significant knee")
        rising = [x for x in sig if found[x]["slope_after"] > found[x]["slope_before"]]
        if not rising:
            perf = os.path.join(d, "cache_perf.json")
            counters = os.path.exists(perf) and json.load(open(perf)).get("supported")
            text += (". What cachegrind counts does not show in the time here as a knee where "
                     "the cost rises: it grows smoothly (hardware prefetching and an L3 of "
                     "unreported size may hide the misses"
                     + ("; cache_perf.json has this CPU's counts" if counters else
                        "; this machine has no counters to tell") + ")")
        if len(rising) < len(sig):
            text += "; a knee whose slope falls is the cost levelling off, not a cache filling up"
        text += (". Timings on this shared machine vary between runs (experiments/RESULTS.md "
                 "compares two); the simulated counts do not.")
        out.append(text)
    split = split_summary(d)
    if split:
        out.append(split)
    return "\n".join(out) + "\n"


def record_spread(knees):
    """How the lookup's knee depends on the record, at the simulated size
    where most layouts have a significant knee: (a phrase, whether the knees
    agree better in bytes, records x photons, than in photons)."""
    by_llc = {}
    for (spec, llc), k in knees.items():
        b = cc.record_bytes(spec)
        if k and k["significant"] and b:
            by_llc.setdefault(llc, []).append((k["knee"], k["knee"] * b))
    if not by_llc:
        return "", False
    llc, ks = max(by_llc.items(), key=lambda kv: (len(kv[1]), -kv[0]))
    if len(ks) < 2:
        return "", False
    sp = max(k for k, _ in ks) / min(k for k, _ in ks)
    sb = max(b for _, b in ks) / min(b for _, b in ks)
    where = f"at {cc.fmt_bytes(llc)} the knees of the {len(ks)} layouts span {sp:.2g} x in photons"
    if sb < sp:
        return f"and with the record: {where} but only {sb:.2g} x in bytes", True
    return f"but not with the record: {where} and {sb:.2g} x in bytes", False


@head(GROUP)
def opening(d):
    return ["# pmlab: cache-size sensitivity\n",
            "Written by `experiments/run cache`. The paper explains its balance-time knee by "
            f"{PAPER_RECORD}-byte photons filling a {PAPER_L2_TEXT} L2 at about "
            f"{round(paper.l2_photons(), -3):,.0f} photons; these experiments "
            "test that on this machine's caches and on simulated ones.\n", verdict(d),
            machine(d)]
