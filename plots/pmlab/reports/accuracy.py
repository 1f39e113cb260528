"""results/accuracy/report.md from experiments/run accuracy's outputs in
that folder: per scene its reference, the Pareto-optimal configurations
and the answers to issue 7's questions (topology against single, where each
is biased, what auto picks, where the paper's method does not pay, what
dropping the precomputed photons' normal costs), then the analytic checks
and the hard cases of the test suite. Every sentence is computed from the
data."""
import glob
import json
import math
import os
import statistics

from .. import accuracy as acc
from ..csvio import read
from ..markdown import table
from . import head, section

GROUP = "accuracy"

REGIONS = ["interior", "crease", "boundary"]


def pct(v, signed=False):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    return f"{100 * v:+.2f} %" if signed else f"{100 * v:.2f} %"


def secs(v):
    return "–" if v is None else (f"{v:.3g} s" if v >= 0.1 else f"{1e3 * v:.3g} ms")


def scenes(d):
    """Scene names in the order experiments/run wrote them (by the reference's time)."""
    names = [os.path.basename(p)[: -len("_reference.csv")]
             for p in glob.glob(os.path.join(d, "*_reference.csv"))]
    names = [n for n in names if os.path.exists(os.path.join(d, n + ".csv"))]
    return sorted(names, key=lambda n: os.path.getmtime(os.path.join(d, n + ".csv")))


def rows_of(d, name):
    return acc.scored(read(os.path.join(d, name + ".csv")))


def grid_middle(rows):
    """The grid's photons and k nearest the base configuration's (that of the
    one-factor studies, in log space): where the modes are compared."""
    g = [r for r in rows if r["study"] == "grid"]
    others = [r for r in rows if r["study"] != "grid"] or g
    out = []
    for key in ("photons", "k"):
        base = statistics.median_low([r[key] for r in others])
        out.append(min({r[key] for r in g}, key=lambda v: abs(math.log(v / base))))
    return tuple(out)


def pick(rows, **kv):
    out = [r for r in rows if all(r.get(k) == v for k, v in kv.items())]
    return out[0] if out else None


def reference_noise(d, name):
    """Per region, every point's se / E (its largest over the channels, as
    pmlab reference's median_rel_se) and its luminance."""
    rel, lum = {}, {}
    for row in read(os.path.join(d, name + "_reference.csv"), numbers=False):
        r = max(float(row[f"se_{c}"]) / float(row[f"e_{c}"]) if float(row[f"e_{c}"]) > 0
                else math.inf for c in "rgb")
        region = row.get("region", "all")
        rel.setdefault(region, []).append(r)
        lum.setdefault(region, []).append(sum(float(row[f"e_{c}"]) for c in "rgb"))
    return rel, lum


def median_rel_se(d, name, region):
    finite = [x for x in reference_noise(d, name)[0].get(region, []) if math.isfinite(x)]
    return statistics.median(finite) if finite else None


def reference_section(d, name):
    """The reference's noise per region."""
    j = json.load(open(os.path.join(d, name + "_reference.json")))
    rel, lum = reference_noise(d, name)
    body = []
    for region, v in rel.items():
        finite = sorted(x for x in v if math.isfinite(x))
        # Lit points: those above 1 % of the region's median (dark ones, such as
        # the floor under a bottomless block, have se / E near 1 at any count).
        floor = 0.01 * statistics.median(lum[region])
        lit = [x for x, e in zip(v, lum[region]) if e > floor]
        body.append([region, len(v), len(v) - len(finite),
                     pct(statistics.median(finite)) if finite else "–",
                     pct(finite[int(0.95 * (len(finite) - 1))]) if finite else "–",
                     sum(1 for x in finite if x < 0.01),
                     f"{sum(1 for x in lit if x < 0.01)} of {len(lit)}" +
                     (f" (max {pct(max(lit))})" if lit else "")])
    cache = j.get("cache", "?")
    t = j.get("time_s", {}).get("total")
    text = (f"Reference: {j.get('points', '?')} points, {j.get('paths', '?')} paths each, "
            f"cache {cache}" + (f", {secs(t)} this run" if t is not None else "") +
            (f" (computed in {secs(j['seconds'])} when it was missed)"
             if cache == "hit" and j.get("seconds") else "") + ".\n\n")
    return text + table(["region", "points", "E = 0 in a channel", "median se / E",
                         "95th pct se / E", "se < 1 %", "lit points with se < 1 %"], body)


def pareto_section(rows):
    front = acc.pareto(rows)
    body = [[r["study"], acc.label(r), secs(r["cost_s"]), pct(r["err_rel_rmse"]),
             pct(r["err_rel_bias"], True), pct(r["err_p95"]), int(r["map_count"])] for r in front]
    return table(["study", "configuration", "cost", "rel. RMSE", "rel. bias", "p95 rel. error",
                  "maps"], body)


def single_vs_topology(rows):
    """Ratios of topology's error to single's over the grid's (photons, k)."""
    g = [r for r in rows if r["study"] == "grid"]
    ratios = []
    for r in g:
        if r["maps"] != "topology":
            continue
        s = pick(g, photons=r["photons"], k=r["k"], maps="single")
        if s and s["err_rel_rmse"] > 0:
            ratios.append(r["err_rel_rmse"] / s["err_rel_rmse"])
    return ratios


def bias_table(rows, photons, k):
    g = [r for r in rows if r["study"] == "grid" and r["photons"] == photons and r["k"] == k]
    body = []
    for mode in ("single", "topology", "auto"):
        r = pick(g, maps=mode)
        if r:
            body.append([mode, int(r["map_count"]), pct(r["err_rel_rmse"])] +
                        [pct(r.get(f"err_rel_bias_{x}"), True) for x in REGIONS] +
                        [pct(r.get(f"err_rel_rmse_{x}")) for x in REGIONS] +
                        [secs(r["cost_s"])])
    return table(["maps", "maps built", "rel. RMSE"] + [f"bias {x}" for x in REGIONS] +
                 [f"RMSE {x}" for x in REGIONS] + ["cost"], body)


AREAS = ("disc", "hull", "surface")
SPLIT = ("topology", "merged")  # the modes with several maps that issue 17 compares


def area_table(rows):
    """The area study: every map mode with every area method."""
    a = [r for r in rows if r["study"] == "area"]
    body = []
    for mode in ("single",) + SPLIT:
        for area in AREAS:
            r = pick(a, maps=mode, area=area)
            if r:
                body.append([mode, area, int(r["map_count"]), pct(r["err_rel_rmse"])] +
                            [pct(r.get(f"err_rel_bias_{x}"), True) for x in REGIONS] +
                            [pct(r.get(f"err_rel_rmse_{x}")) for x in REGIONS] +
                            [secs(r["cost_s"])])
    if not body:
        return ""
    return table(["maps", "area", "maps built", "rel. RMSE"] + [f"bias {x}" for x in REGIONS] +
                 [f"RMSE {x}" for x in REGIONS] + ["cost"], body)


def precompute_table(rows):
    p = [r for r in rows if r["study"] == "precompute"]
    body = []
    for mode in ("single", "topology"):
        off, on = pick(p, maps=mode, precompute="false"), pick(p, maps=mode, precompute="true")
        if off and on:
            body.append([mode, pct(off["err_rel_rmse"]), pct(on["err_rel_rmse"]),
                         pct(off["err_p95"]), pct(on["err_p95"]),
                         f"{on['err_rel_rmse'] / off['err_rel_rmse']:.2f}x",
                         secs(off["cost_s"]), secs(on["cost_s"])])
    if not body:
        return ""
    return table(["maps", "RMSE direct", "RMSE precomputed", "p95 direct", "p95 precomputed",
                  "RMSE ratio", "cost direct", "cost precomputed"], body)


def ears_section(d, name):
    """The precompute question on the bunny's ears (experiments/run's ears step)."""
    runs = {}
    for maps in ("single", "topology"):
        for pre in ("direct", "precompute"):
            path = os.path.join(d, f"{name}_ears_{maps}_{pre}.json")
            if os.path.exists(path):
                runs[(maps, pre)] = json.load(open(path))
    if len(runs) < 4:
        return ""
    body = []
    for region in ("ears", "body"):
        row = [region]
        for key in (("single", "direct"), ("single", "precompute"), ("topology", "direct"),
                    ("topology", "precompute")):
            m = runs[key].get("regions", {}).get(region)
            row.append(f"{pct(m['rel_rmse'])} ({pct(m['rel_bias'], True)})" if m else "–")
        row.append(runs[("single", "direct")]["regions"].get(region, {}).get("points", "–"))
        body.append(row)
    ref = json.load(open(os.path.join(d, f"{name}_ears_reference.json")))
    return ("\n### The ears: precomputed irradiance without normals\n"
            f"Points on the bunny alone ({ref.get('points')} points, reference of "
            f"{ref.get('paths')} paths, median se / E {pct(ref.get('median_rel_se'))}); relative "
            "RMSE (bias) per part, at the base photon count, from `pmlab irradiance` and "
            "`pmlab compare`.\n" +
            table(["part", "single", "single + precompute", "topology",
                   "topology + precompute", "points"], body))


def scene_sections(d):
    out, summary = [], []
    for name in scenes(d):
        rows = rows_of(d, name)
        if not rows:
            continue
        photons, k = grid_middle(rows)
        out.append(f"## {name}\n")
        out.append(f"![{name}]({name}.png)\n")
        out.append(reference_section(d, name))
        out.append(f"\n### Pareto-optimal configurations ({len(rows)} in all)\n")
        out.append(pareto_section(rows))
        out.append(f"\n### By map mode at {int(photons):,} photons, k = {int(k)}\n")
        out.append("Bias and RMSE per region, relative to the reference's mean there.\n")
        out.append(bias_table(rows, photons, k))
        area = area_table(rows)
        if area:
            out.append("\n### Area methods and merged maps\n")
            out.append("The area the photons' power is divided by: the disc pi r^2, the "
                       "photons' convex hull, or the map's own polygons inside the search ball "
                       "(surface); merged: topology with maps of fewer than merge_below x k "
                       "photons merged across their smallest crease.\n")
            out.append(area)
        pre = precompute_table(rows)
        if pre:
            out.append("\n### Precomputed irradiance (Christensen), with and without normals\n")
            out.append("single keeps a normal per precomputed photon (normal_cos); topology "
                       "keeps none, trusting one map per orientation.\n")
            out.append(pre)
        out.append(ears_section(d, name))
        g = [r for r in rows if r["study"] == "grid" and r["photons"] == photons and r["k"] == k]
        a = [r for r in rows if r["study"] == "area"]
        areas = {(m, x): pick(a, maps=m, area=x) for m in ("single",) + SPLIT for x in AREAS}
        areas["se_interior"] = median_rel_se(d, name, "interior")
        summary.append((name, single_vs_topology(rows),
                        {m: pick(g, maps=m) for m in ("single", "topology", "auto")}, areas))
    return out, summary


def ratio(a, b):
    return a / b if a is not None and b else None


def x2(v):
    return "–" if v is None else f"{v:.2f}"


def ears_bias_text(rel):
    """The ears' bias without precomputation, against the body's; the
    mechanism named only when the data shows the ears darker."""
    text = []
    for mode in ("topology", "single"):
        ears, body = rel(mode, "direct", "ears", "rel_bias"), rel(mode, "direct", "body", "rel_bias")
        if ears is None or body is None:
            continue
        clause = f"{mode}: ears {pct(ears, True)}, body {pct(body, True)}"
        if mode == "topology" and ears < body - 0.05:
            clause += (" (darker, consistent with one map holding both sides of an ear: the k "
                       "nearest photons include the far side's, which the front-side filter "
                       "then drops)")
        text.append(clause)
    return ("Bias without precomputation: " + "; ".join(text) + ". ") if text else ""


def answers(summary, d):
    """The issue's five questions, answered at every scene's base grid point."""
    out = ["## Answers\n", "Per scene at the grid point nearest the base configuration "
           "(photons and k as in its section); ratios are topology's (or auto's) over "
           "single's.\n"]
    # 1. Is topology as accurate as single, and does it pay?
    body, same, worse, slow = [], [], [], []
    for name, ratios, mid, _ in summary:
        s, t = mid.get("single"), mid.get("topology")
        if not (s and t and ratios):
            continue
        body.append([name, f"{statistics.median(ratios):.2f} ({min(ratios):.2f} … {max(ratios):.2f})",
                     x2(ratio(t["err_rel_rmse"], s["err_rel_rmse"])),
                     x2(ratio(t.get("err_rel_rmse_interior"), s.get("err_rel_rmse_interior"))),
                     x2(ratio(t["cost_s"], s["cost_s"])),
                     x2(ratio(t["balance_median_s"], s["balance_median_s"])),
                     x2(ratio(t["estimate_median_s"], s["estimate_median_s"])),
                     int(t["map_count"]), f"{t['photons'] / t['map_count']:,.0f}"])
        (same if max(ratios) < 1.1 else worse).append(name)
        if t["cost_s"] > s["cost_s"] or (ratio(t["err_rel_rmse"], s["err_rel_rmse"]) or 0) > 1.1:
            slow.append(name)
    out.append("**1. Is topology as accurate as single?** Relative RMSE ratio over the whole "
               "grid (median and range) and at the middle, overall and at interior points; the "
               "cost, balance and lookup ratios; topology's maps and photons per map.\n")
    out.append(table(["scene", "RMSE ratio, grid", "RMSE ratio", "interior", "cost", "balance",
                      "lookup", "maps", "photons / map"], body))
    out.append(f"\nNo more than 10 % worse than single at every grid point: "
               f"{', '.join(same) or 'none'}; worse by 10 % or more somewhere: "
               f"{', '.join(worse) or 'none'}.\n")
    # 2. Where is each biased?
    body = []
    for name, _, mid, _ in summary:
        row = [name]
        for mode in ("single", "topology"):
            r = mid.get(mode)
            row += [pct(r.get(f"err_rel_bias_{x}") if r else None, True) for x in REGIONS]
        body.append(row)
    out.append("\n**2. Where is each biased?** Relative bias per region (positive: too bright, "
               "as leaking light would be; negative: too dark, as a disc that is partly empty "
               "of photons is).\n")
    out.append(table(["scene"] + [f"{m} {x}" for m in ("single", "topology") for x in REGIONS],
                     body))
    signs = {}
    for mode in ("single", "topology"):
        for x in ("crease", "boundary"):
            v = [mid[mode].get(f"err_rel_bias_{x}") for _, _, mid, _ in summary if mid.get(mode)]
            v = [b for b in v if b is not None]
            if v:
                signs[(mode, x)] = (sum(b < 0 for b in v), len(v), min(v), max(v))
    text = []
    for (mode, x), (neg, n, lo, hi) in signs.items():
        text.append(f"{mode} at {x.replace('y', 'ie')}s: negative in {neg} of {n} scenes ({pct(lo, True)} … "
                    f"{pct(hi, True)})")
    out.append("\n" + "; ".join(text) + ".\n")
    # 3. Does auto pick the faster without losing accuracy?
    body, good = [], []
    for name, _, mid, _ in summary:
        a, s, t = mid.get("auto"), mid.get("single"), mid.get("topology")
        if not (a and s and t):
            continue
        faster = s if s["cost_s"] <= t["cost_s"] else t
        better = s if s["err_rel_rmse"] <= t["err_rel_rmse"] else t
        chose = "single" if a["map_count"] == 1 else (
            "topology" if a["map_count"] == t["map_count"] else "mixed")
        c, e = ratio(a["cost_s"], faster["cost_s"]), ratio(a["err_rel_rmse"], better["err_rel_rmse"])
        body.append([name, int(a["map_count"]), chose, faster["maps"], x2(c),
                     x2(ratio(a["cost_s"], s["cost_s"])), better["maps"], x2(e)])
        if c is not None and e is not None and c <= 1.1 and e <= 1.05:
            good.append(name)
    out.append("\n**3. Does auto pick the faster of the two without losing accuracy?** Its "
               "maps, what that amounts to, and its cost over the faster mode's and error over "
               "the more accurate mode's.\n")
    out.append(table(["scene", "auto's maps", "amounts to", "faster", "auto's cost / faster's",
                      "auto's cost / single's", "more accurate", "auto's error / better's"],
                     body))
    out.append(f"\nWithin 10 % of the faster's cost and 5 % of the better error: "
               f"{', '.join(good) or 'none'} of {len(body)} scenes.\n")
    # 4. Where does the paper's method not pay?
    out.append(f"\n**4. Where does the paper's method not pay?** Topology costlier than single, "
               f"or 10 % less accurate, at the middle: {', '.join(slow) or 'nowhere'} (the "
               "photons per map in table 1 show how finely each scene splits).\n")
    # 5. Precomputed photons without a normal on thin curved objects.
    ears = [name for name, _, _, _ in summary
            if os.path.exists(os.path.join(d, f"{name}_ears_topology_precompute.json"))]
    for name in ears:
        runs = {(m, p): json.load(open(os.path.join(d, f"{name}_ears_{m}_{p}.json")))
                for m in ("single", "topology") for p in ("direct", "precompute")}
        def rel(m, p, region="ears", what="rel_rmse"):
            return runs[(m, p)]["regions"].get(region, {}).get(what)
        out.append(f"\n**5. What does dropping the precomputed photons' normal cost on thin "
                   f"curved objects?** On {name}'s ears, precomputation multiplies the relative "
                   f"RMSE by {x2(ratio(rel('topology', 'precompute'), rel('topology', 'direct')))} "
                   f"in topology (no normal) and by "
                   f"{x2(ratio(rel('single', 'precompute'), rel('single', 'direct')))} in single "
                   f"(a normal per precomputed photon); on the body by "
                   f"{x2(ratio(rel('topology', 'precompute', 'body'), rel('topology', 'direct', 'body')))} "
                   f"and {x2(ratio(rel('single', 'precompute', 'body'), rel('single', 'direct', 'body')))}. "
                   f"{ears_bias_text(rel)}"
                   f"Table in the {name} section.\n")
    out.append(surface_answer(summary))
    return "\n".join(out)


def surface_answer(summary):
    """Issue 17's question: with the surface area, are several maps at least
    as accurate as one, at creases and overall, and at what cost? Against its
    targets: crease |bias| of topology or merged (the better) <= half of
    topology + hull's (and within 5 % on cornell and room), RMSE <= single's
    with the surface area, cost <= 1.3 x topology + disc on cornell and room,
    interior RMSE within 2 median reference se of topology + disc's."""
    body, lines = [], []
    for name, _, _, areas in summary:
        hull, disc = areas.get(("topology", "hull")), areas.get(("topology", "disc"))
        single = areas.get(("single", "surface"))
        split = {m: areas.get((m, "surface")) for m in SPLIT if areas.get((m, "surface"))}
        if not (hull and disc and single and split):
            continue

        def crease(r):
            v = r.get("err_rel_bias_crease")
            return None if v is None else abs(v)

        best_crease = min(split, key=lambda m: crease(split[m]) if crease(split[m]) is not None
                          else math.inf)
        best_rmse = min(split, key=lambda m: split[m]["err_rel_rmse"])
        c, h = crease(split[best_crease]), crease(hull)
        crease_ok = c is not None and h is not None and c <= h / 2 and (
            name not in ("cornell", "room") or c <= 0.05)
        rmse_ok = split[best_rmse]["err_rel_rmse"] <= single["err_rel_rmse"]
        cost = {m: ratio(r["cost_s"], disc["cost_s"]) for m, r in split.items()}
        se = areas.get("se_interior")
        d_int = {m: (r.get("err_rel_rmse_interior") or 0) - (disc.get("err_rel_rmse_interior") or 0)
                 for m, r in split.items()}
        int_ok = se is not None and all(v <= 2 * se for v in d_int.values())
        body.append([name, pct(hull.get("err_rel_bias_crease"), True)] +
                    [pct(split[m].get("err_rel_bias_crease"), True) if m in split else "–"
                     for m in SPLIT] +
                    [pct(single["err_rel_rmse"])] +
                    [pct(split[m]["err_rel_rmse"]) if m in split else "–" for m in SPLIT] +
                    [x2(cost.get(m)) for m in SPLIT] +
                    [" / ".join(pct(d_int[m], True) for m in SPLIT if m in d_int) +
                     (f" (2 se: {pct(2 * se)})" if se is not None else "")])
        several = "yes" if crease_ok and rmse_ok else (
            "overall yes, at creases not to the target" if rmse_ok else
            "at creases yes, overall no" if crease_ok else "no")
        lines.append(
            f"- **{name}**: {several}. Crease |bias| {best_crease} + surface {pct(c)} against "
            f"topology + hull's {pct(h)} ({'met' if crease_ok else 'missed'}: <= half"
            f"{', and <= 5 %' if name in ('cornell', 'room') else ''}); rel. RMSE {best_rmse} + "
            f"surface {pct(split[best_rmse]['err_rel_rmse'])} against single + surface's "
            f"{pct(single['err_rel_rmse'])} ({'met' if rmse_ok else 'missed'}); cost "
            + ", ".join(f"{m} {x2(v)} x" for m, v in cost.items()) +
            f" topology + disc's{' (target <= 1.3)' if name in ('cornell', 'room') else ''}; "
            f"interior RMSE {'within' if int_ok else 'beyond'} 2 reference se of today's.")
    if not body:
        return ""
    return ("\n**6. With the surface area, are several maps at least as accurate as one?** "
            "Crease bias of topology + hull and of the split modes with the surface area; "
            "relative RMSE with the surface area, single against the split modes; cost over "
            "topology + disc; interior RMSE over topology + disc's (issue 17's targets).\n" +
            table(["scene", "crease bias topology + hull"] +
                  [f"crease bias {m} + surface" for m in SPLIT] + ["RMSE single + surface"] +
                  [f"RMSE {m} + surface" for m in SPLIT] +
                  [f"cost {m} + surface / topology + disc" for m in SPLIT] +
                  ["interior RMSE change"], body) + "\n" + "\n".join(lines) + "\n")


@section(GROUP, "accuracy_scenes", needs=lambda d: bool(scene_sections(d)[0]))
def scenes_section(d):
    return "\n".join(scene_sections(d)[0])


@section(GROUP, "accuracy_checks", needs="checks.json")
def checks_section(d):
    path = os.path.join(d, "checks.json")
    j = json.load(open(path))
    out = []
    for suite in j.get("testsuites", []):
        body = []
        for t in suite.get("testsuite", []):
            failed = bool(t.get("failures"))
            status = "skipped" if t.get("result") == "SKIPPED" or t.get("status") == "NOTRUN" \
                else ("FAILED" if failed else "passed")
            body.append([t.get("case", t["name"]), t.get("expectation", ""), t.get("outcome", ""),
                         status])
        title = {"Analytic": "Analytic checks", "HardCase": "Numerical stability: hard cases"}
        out.append(f"## {title.get(suite['name'], suite['name'])}\n")
        out.append(f"From `pmlab_tests_photon --gtest_filter={suite['name']}*` (tests/photon/), run by "
                   "experiments/run; each row is one test and its recorded figures.\n")
        out.append(table(["case", "expectation", "outcome", "result"], body))
    return "\n".join(out)


@head(GROUP)
def opening(d):
    _, summary = scene_sections(d)
    out = ["# pmlab: speed against error\n",
           "Written by `experiments/run accuracy`. Every configuration's estimates at a scene's "
           "sample points (`pmlab samples`) are scored against path-traced indirect irradiance "
           "(`pmlab reference`) with `src/error_metrics.h` (luminance; relative figures over the "
           "reference's mean). Cost: trace + partition + balance + precompute + "
           f"{acc.LOOKUPS:,} lookups at the measured seconds per lookup, divided by the "
           "threads (plots/pmlab/accuracy.py).\n"]
    if summary:
        out.append(answers(summary, d))
    return out
