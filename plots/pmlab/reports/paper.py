"""results/paper/report.md: for each experiment that has run, the paper's
claim, this machine's figures, the plots, and whether the claim holds here."""
import os

from .. import paper
from ..csvio import read
from ..markdown import fnum, table
from . import head, section

GROUP = "paper"


def rows(path):
    return read(path, numbers=False)


def environment(d):
    """The machine line, from the first sweep CSV found."""
    for name in ("fig7.csv", "fig5.csv", "fig6.csv", "fig8.csv", "backends.csv", "threads.csv"):
        path = os.path.join(d, name)
        if os.path.exists(path):
            r = rows(path)[0]
            l2 = int(r["l2"]) // 1024 if r["l2"] else 0
            l1 = int(r["l1d"]) // 1024 if r["l1d"] else 0
            return (f"Machine: {r['cpu']}, L1d {l1} KiB, L2 {l2} KiB ({r['cache_source']}); "
                    f"{r['compiler']} {r['flags']}; "
                    + (f"{r['libraries']}; " if r.get("libraries") else "")
                    + f"revision {r['git']}; {r['date']}.\n")
    return ""


@head(GROUP)
def opening(d):
    return ["# pmlab: the paper's experiments on this machine\n",
            "Written by `experiments/run` (see README.md). Absolute times differ from the "
            f"paper's ({paper.MACHINE}); compare ratios.\n", environment(d)]


@section(GROUP, "fig3_4")
def fig3_4(d):
    r = rows(os.path.join(d, "fig3_4.csv"))
    alphas = [x["alpha"] for x in r]
    s = ["## Figures 3 and 4: the partition\n",
         "The paper shows a room's polygons (Figure 3) and the photon maps its partitioner "
         "makes of them (Figure 4). Here: the `room` built-in, `pmlab partition` for the counts "
         "and `pmlab render --show wireframe|partitions` for the images.\n",
         table(["alpha (deg)", "maps", "largest map (polygons)"],
               [[x["alpha"], x["maps"], x["largest_map_polygons"]] for x in r]),
         "![wireframe](fig3_4-wireframe.png)\n"]
    s += [f"![alpha {a}](fig3_4-partitions-alpha{a}.png)\n" for a in alphas]
    s.append("At small alpha every face of a box is its own map; at 180 each connected "
             "component is one map. The room's walls meet at 90 degrees, so alpha 30 already "
             "gives one map per wall, as in the paper's Figure 4.\n")
    return "\n".join(s)


def by_index(rs):
    out = {}
    for r in rs:
        out.setdefault(r["index"], []).append(r)
    return out


@section(GROUP, "fig5")
def fig5(d):
    rs = rows(os.path.join(d, "fig5.csv"))
    sizes = sorted({int(r["points"]) for r in rs})
    idx = by_index(rs)
    head = ["photons"] + [f"{i} (us/photon)" for i in idx]
    published = paper.balance_us_per_photon_by_size()
    head.append("paper (us/photon)")
    body = []
    for n in sizes:
        row = [n]
        for i, r in idx.items():
            m = [x for x in r if int(x["points"]) == n]
            row.append(fnum(1e6 * float(m[0]["balance_median_s"]) / n) if m else "")
        row.append(published.get(n, ""))
        body.append(row)
    j = sorted(idx.get("jensen", []), key=lambda x: int(x["points"]))
    small, large = published[min(published)], published[max(published)]
    rise = f"{large / small:.0f}-fold"
    out = ["## Figure 5: balance time per photon against map size\n",
           f"The paper: balancing costs n log n, and per photon it grows {rise} from 1e3 to 1e6 "
           f"photons ({small:.2f} to {large:.2f} us), partly from cache misses once a map outgrows "
           f"the {paper.L2_BYTES >> 10} KB L2.\n",
           table(head, body), "![fig5](fig5.png)\n"]
    if len(j) > 1:
        per = [(int(x["points"]), float(x["balance_median_s"]) / int(x["points"])) for x in j]
        peak = max(per, key=lambda x: x[1])
        para = (f"Here jensen's cost per photon goes from {1e6 * per[0][1]:.3g} us at "
                f"{per[0][0]:,} photons to {1e6 * per[-1][1]:.3g} us at {per[-1][0]:,} "
                f"(a peak of {1e6 * peak[1]:.3g} us at {peak[0]:,}), against the paper's "
                f"{rise} rise.")
        # A step down between neighbouring sizes of more than 1.5 x: the allocator's.
        steps = [(a[0], b[0]) for a, b in zip(per, per[1:]) if b[1] < a[1] / 1.5]
        if steps:
            para += (f" The step down between {steps[0][0]:,} and {steps[0][1]:,} photons is the "
                     "allocator's: arrays of 2 MiB and more get transparent huge pages, smaller "
                     "ones fresh 4 KiB pages whose first touch faults (several us each on this "
                     "VM); with freed memory kept in the heap small maps cost what large ones "
                     "do (experiments/RESULTS.md).")
        out.append(para + "\n")
    return "\n".join(out)


@section(GROUP, "fig6")
def fig6(d):
    rs = rows(os.path.join(d, "fig6.csv"))
    sizes = sorted({int(r["points"]) for r in rs})
    idx = by_index(rs)
    published = paper.lookup_us_by_size()
    head = ["photons"] + [f"{i} (us)" for i in idx] + ["paper (us)"]
    body = []
    for n in sizes:
        row = [n]
        for i, r in idx.items():
            m = [x for x in r if int(x["points"]) == n]
            row.append(fnum(1e6 * float(m[0]["query_median_s"])) if m else "")
        row.append(published.get(n, ""))
        body.append(row)
    j = sorted(idx.get("jensen", []), key=lambda x: int(x["points"]))
    small, large = published[min(published)], published[max(published)]
    out = ["## Figure 6: a 500-nearest lookup against map size\n",
           f"The paper: a lookup in a map of 1e3 photons takes {small / large:.2f} of one in 1e6 "
           f"({small} / {large} us).\n",
           table(head, body), "![fig6](fig6.png)\n"]
    if len(j) > 1:
        ratio = float(j[0]["query_median_s"]) / float(j[-1]["query_median_s"])
        out.append(f"Here jensen's smallest map ({int(j[0]['points']):,}) costs {ratio:.2f} of its "
                   f"largest ({int(j[-1]['points']):,}; paper, 1e3 against 1e6: "
                   f"{small / large:.2f}): "
                   + ("smaller maps answer faster, as the paper says.\n" if ratio < 0.8 else
                      "the gain is smaller than the paper's.\n"))
    return "\n".join(out)


def l2_text(row):
    return f"{int(row['l2']) // 1024} KiB" if row.get("l2") else "unknown"


def l2_records(row, record=16):
    return int(row["l2"]) // record if row.get("l2") else 0


def cache_sentence(idx, mmax):
    """What the `one` against `all` spread says about the cache, from jensen's times."""
    j = {y["spread"]: float(y["query_median_s"]) for y in idx.get("jensen", [])
         if int(y["maps"]) == mmax}
    if "one" not in j or "all" not in j:
        return "\n"
    if j["one"] < 0.9 * j["all"]:
        return (f"Queries all in one map are faster still ({1e6 * j['one']:.3g} against "
                f"{1e6 * j['all']:.3g} us at M = {mmax}): that map stays in cache, so part of the "
                "gain is the cache and part the shallower tree.\n")
    return ("Queries all in one map cost about the same as queries spread over all maps, so the "
            "gain is the shallower tree, not the cache.\n")


@section(GROUP, "fig7")
def fig7(d):
    rs = rows(os.path.join(d, "fig7.csv"))
    idx = by_index(rs)
    maps = sorted({int(r["maps"]) for r in rs})
    pb = paper.balance_s_by_maps()
    pl = paper.lookup_us_by_maps()
    points = int(rs[0]["points"])
    out = ["## Figure 7: one set of photons in M maps\n",
           f"{points:,} random points split into M maps, each uniform in its own unit cube, "
           "no radius limit; 500-NN lookups spread over all maps (`all`) or all in one (`one`). "
           "Ratios are to M = 1.\n"]
    head = ["M", "paper balance (s)", "ratio"] + [f"{i} balance (s)" for i in idx] + \
        [f"{i} ratio" for i in idx]
    body = []
    for m in maps:
        row = [m, pb.get(m, ""), fnum(pb[m] / pb[1]) if m in pb else ""]
        vals = {}
        for i, r in idx.items():
            x = [y for y in r if int(y["maps"]) == m and y["spread"] == "all"]
            x0 = [y for y in r if int(y["maps"]) == 1 and y["spread"] == "all"]
            vals[i] = (float(x[0]["balance_median_s"]), float(x0[0]["balance_median_s"])) if x and x0 else None
        row += [fnum(v[0]) if v else "" for v in vals.values()]
        row += [fnum(v[0] / v[1]) if v else "" for v in vals.values()]
        body.append(row)
    out.append(table(head, body))
    head = ["M", "paper lookup (us)", "ratio"] + [f"{i} {s} (us)" for i in idx for s in ("all", "one")]
    body = []
    ratios = {}
    for m in maps:
        row = [m, pl.get(m, ""), fnum(pl[m] / pl[1]) if m in pl else ""]
        for i, r in idx.items():
            for s in ("all", "one"):
                x = [y for y in r if int(y["maps"]) == m and y["spread"] == s]
                row.append(fnum(1e6 * float(x[0]["query_median_s"])) if x else "")
                x0 = [y for y in r if int(y["maps"]) == 1 and y["spread"] == s]
                if x and x0 and m == maps[-1]:
                    ratios[(i, s)] = float(x[0]["query_median_s"]) / float(x0[0]["query_median_s"])
        body.append(row)
    out.append(table(head, body))
    out.append("![fig7](fig7.png)\n")
    mmax = maps[-1]
    jl = ratios.get(("jensen", "all"))
    jb = [y for y in idx.get("jensen", []) if y["spread"] == "all"]
    jb = sorted(jb, key=lambda y: int(y["maps"]))
    bal = float(jb[-1]["balance_median_s"]) / float(jb[0]["balance_median_s"]) if len(jb) > 1 else None
    if jl is not None and mmax in pl:
        published = pl[mmax] / pl[1]
        out.append(f"Lookup at M = {mmax} against M = 1: jensen {jl:.2f} (queries spread over all "
                   f"maps), paper {published:.2f}, a factor {jl / published:.2f} apart: smaller maps "
                   "answer "
                   + ("faster, as in the paper, and by more here. " if jl < published else
                      "faster, as in the paper, but by less here. " if jl < 1 else
                      "no faster here: the paper's claim does not hold on this machine. ")
                   + cache_sentence(idx, mmax))
    if bal is not None and mmax in pb:
        out.append(f"Balance at M = {mmax} against M = 1: jensen {bal:.2f}, paper "
                   f"{pb[mmax] / pb[1]:.2f}"
                   + (": the gain is smaller here. " if bal > pb[mmax] / pb[1] else ": as large or larger. ")
                   + f"The paper's maps of {points // mmax:,} photons fit its "
                     f"{paper.L2_BYTES >> 10} KB L2 ({round(paper.l2_photons(), -3):,.0f} "
                     f"{paper.PHOTON_BYTES}-byte photons); this machine's L2 ({l2_text(rs[0])}) holds "
                     f"{l2_records(rs[0]):,} 16-byte records, so cache misses weigh less in the "
                     "one-map build, and the small maps' builds pay page faults (see Figure 5).\n")
    return "\n".join(out)


@section(GROUP, "fig8")
def fig8(d):
    rs = rows(os.path.join(d, "fig8.csv"))
    photons = int(rs[0]["photons"]) if rs else 0
    (b1, bn), (p1, pn) = paper.SCENE["balance"], paper.SCENE["precompute"]
    sb, sp = paper.SCENE_SPEEDUP["balance"], paper.SCENE_SPEEDUP["precompute"]
    out = [f"## Figure 8: a scene with {photons:,} photons\n",
           f"The paper ({paper.SCENE_PHOTONS:,} photons): balancing one map {b1:.2f} s against "
           f"{bn:.2f} s for its maps ({sb:.1f} x), the precomputed irradiance {p1:.2f} s against "
           f"{pn:.2f} s ({sp:.2f} x).\n"]
    head = ["scene", "index", "threads", "balance single (ms)", "balance topology (ms)", "x",
            "precompute single (ms)", "precompute topology (ms)", "x"]
    body, xs = [], []
    keys = sorted({(r["scene"], r["index"], r["threads"]) for r in rs})
    for scene, index, threads in keys:
        g = {r["maps"]: r for r in rs if (r["scene"], r["index"], r["threads"]) == (scene, index, threads)}
        if "single" not in g or "topology" not in g:
            continue
        s, t = g["single"], g["topology"]
        bs, bt = float(s["balance_median_s"]), float(t["balance_median_s"])
        ps, pt = float(s["precompute_median_s"]), float(t["precompute_median_s"])
        xs.append((index, threads, bs / bt, ps / pt, scene))
        body.append([scene, index, threads, fnum(1e3 * bs), fnum(1e3 * bt), fnum(bs / bt),
                     fnum(1e3 * ps), fnum(1e3 * pt), fnum(ps / pt)])
    out += [table(head, body), "![fig8](fig8.png)\n"]
    j = [x for x in xs if x[0] == "jensen" and str(x[1]) in ("1", "1.0")]
    for index, threads, b, p, scene in j:
        out.append(f"{scene}, jensen, 1 thread: topology balances {b:.2f} x and precomputes "
                   f"{p:.2f} x faster than one map (paper {sb:.1f} x and {sp:.2f} x). "
                   + ("The precomputation claim holds. " if p >= 0.75 * sp else
                      "The precomputation claim holds in part. " if p > 1.2 else
                      "The precomputation gain does not show here. ")
                   + ("The balance claim holds. " if b >= 0.75 * sb else
                      "The balance claim holds in part. " if b > 1.5 else
                      f"Balancing gains little: at {photons:,} photons one map ({photons * 16 / 1e6:.1f} MB "
                      f"of 16-byte records) is close to this machine's L2 ({l2_text(rs[0])}). ") + "\n")
    return "\n".join(out)


@section(GROUP, "fig9_10")
def fig9_10(d):
    r = {x["maps_mode"]: x for x in rows(os.path.join(d, "fig9_10.csv"))}
    single, topo = r["single"], r["topology"]
    rel = float(topo["relative_rmse"])
    s = ["## Figures 9 and 10: one map against several\n",
         "The paper renders its scene with one photon map and with one per partition and "
         "finds the images alike (with less leaking at corners with several maps). Here: "
         f"`room`, {topo['photons']} photons traced once, rendered from the same photons with "
         "`--maps single` and `--maps topology`.\n",
         table(["maps", "balance (s)", "precompute (s)", "render (s)"],
               [[f"{x['maps_mode']} ({x['maps']})", x["balance_s"], x["precompute_s"],
                 x["render_s"]] for x in (single, topo)]),
         f"RMSE between the images: {float(topo['rmse']):.4g} ({100 * rel:.1f} % of the mean "
         "pixel value).\n",
         (f"Against a path-traced reference (`pmlab reference --image`, fig9_10-reference.png): "
          f"single {100 * float(single['relative_rmse_reference']):.1f} %, topology "
          f"{100 * float(topo['relative_rmse_reference']):.1f} % relative RMSE; the reference's "
          "own noise adds the same to both images' mean squared errors.\n") if topo.get("relative_rmse_reference") else "",
         "![single](fig9_10-single.png) ![topology](fig9_10-topology.png) "
         "![difference](fig9_10-difference.png)\n",
         f"The claim holds here: the images agree within {100 * rel:.1f} % RMSE; the difference "
         "image shows where they do not (a single map mixes photons across corners, which "
         "the disc filter limits but does not remove).\n" if rel < 0.1 else
         "The images differ by more than 10 % RMSE: more photons would tell noise from bias.\n"]
    return "\n".join(s)


def scene_table(rs, extra):
    head = ["maps", "index", "threads"] + [h for h, _ in extra]
    body = [[r["maps"], r["index"], r["threads"]] + [f(r) for _, f in extra] for r in rs]
    return table(head, body)


def ms(key):
    return lambda r: fnum(1e3 * float(r[key])) if r[key] else ""


@section(GROUP, "backends")
def backends(d):
    rs = rows(os.path.join(d, "backends.csv"))
    extra = [("precompute", lambda r: r["precompute"]), ("balance (ms)", ms("balance_median_s")),
             ("precompute (ms)", ms("precompute_median_s")),
             ("estimate (us)", lambda r: fnum(1e6 * float(r["estimate_median_s"]))),
             ("rel RMSE vs brute", lambda r: fnum(r["rel_rmse"]) if r["rel_rmse"] else ""),
             ("rel RMSE vs single", lambda r: fnum(r["rel_rmse_single"]) if r["rel_rmse_single"] else ""),
             ("B/photon", lambda r: fnum(r["bytes_per_photon"]))]
    return "\n".join(["## All back ends on the same work\n",
                      "The room's photons, every back end, both modes, estimates and precomputed "
                      "lookups at the same surface points; errors against brute force in the "
                      "same mode and against the single map.\n", scene_table(rs, extra)])


@section(GROUP, "threads")
def threads(d):
    rs = rows(os.path.join(d, "threads.csv"))
    extra = [("trace (ms)", ms("trace_median_s")), ("balance (ms)", ms("balance_median_s")),
             ("precompute (ms)", ms("precompute_median_s"))]
    out = ["## 1 against 2 threads\n", scene_table(rs, extra)]
    for mode in ("single", "topology"):
        g = {str(r["threads"]): r for r in rs if r["maps"] == mode}
        one, two = g.get("1"), g.get("2")
        if one and two:
            sp = [float(one[k]) / float(two[k]) for k in ("trace_median_s", "balance_median_s", "precompute_median_s")]
            out.append(f"{mode}: 2 threads trace {sp[0]:.2f} x, balance {sp[1]:.2f} x, precompute "
                       f"{sp[2]:.2f} x as fast as 1.\n")
    return "\n".join(out)


@section(GROUP, "rebuild")
def rebuild(d):
    r = {x["rebuild"]: x for x in rows(os.path.join(d, "rebuild.csv"))}
    part, full = r["partial"], r["all"]
    ratio = float(full["time_median_s"]) / float(part["time_median_s"])
    same = part["identical"] == "1"
    s = ["## Rebuilding only what moved\n",
         "The paper's animation point: when an object moves, only the photon maps of its "
         "polygons need balancing again. Here the `room`'s crate (polygons 6-10) moves 0.5 m "
         f"between frames, its photons with it ({part['photons']} photons, `jensen`, topology "
         "maps at alpha 30), and `PhotonMapSet::update` rebuilds its maps; against building "
         "every map again (medians of 5 runs, `pmlab-pipeline-bench --benchmark_filter=Rebuild`).\n",
         table(["rebuild", "maps rebuilt", "time (ms)"],
               [[x["rebuild"], x["maps_rebuilt"], f"{1e3 * float(x['time_median_s']):.3g}"]
                for x in (part, full)]),
         f"The partial rebuild is {ratio:.1f} x faster and its estimates are "
         + ("bit-identical to the full rebuild's at 2,000 surface points: the claim holds.\n"
            if same else "NOT identical to the full rebuild's: a bug.\n")]
    return "\n".join(s)
