#!/usr/bin/python3
"""Writes results/accuracy/report.md from experiments/run accuracy's outputs
in that folder: per scene its reference, the Pareto-optimal configurations
and the answers to issue 7's questions (topology against single, where each
is biased, what auto picks, where the paper's method does not pay, what
dropping the precomputed photons' normal costs), then the analytic checks
and the hard cases of the test suite. Every sentence is computed from the
data. Usage: accuracy_report.py DIR"""
import csv
import glob
import json
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "plots"))
import accuracy as acc  # noqa: E402
import sweep_csv as sc  # noqa: E402
from markdown import table, write_report  # noqa: E402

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
    return acc.scored(sc.read(os.path.join(d, name + ".csv")))


def grid_middle(rows):
    """The grid's middle photons and k (the base of its comparisons)."""
    g = [r for r in rows if r["study"] == "grid"]
    photons = sorted({r["photons"] for r in g})
    ks = sorted({r["k"] for r in g})
    return photons[len(photons) // 2], ks[len(ks) // 2]


def pick(rows, **kv):
    out = [r for r in rows if all(r.get(k) == v for k, v in kv.items())]
    return out[0] if out else None


def reference_section(d, name):
    j = json.load(open(os.path.join(d, name + "_reference.json")))
    rel = {}
    with open(os.path.join(d, name + "_reference.csv"), newline="") as f:
        for row in csv.DictReader(f):
            # As pmlab reference's median_rel_se: the largest se / e over the channels.
            r = max(float(row[f"se_{c}"]) / float(row[f"e_{c}"]) if float(row[f"e_{c}"]) > 0
                    else math.inf for c in "rgb")
            rel.setdefault(row.get("region", "all"), []).append(r)
    body = []
    for region, v in rel.items():
        v = sorted(v)
        body.append([region, len(v), pct(statistics.median(v)), pct(v[int(0.95 * (len(v) - 1))]),
                     sum(1 for x in v if x < 0.01)])
    cache = j.get("cache", "?")
    t = j.get("time_s", {}).get("total")
    text = (f"Reference: {j.get('points', '?')} points, {j.get('paths', '?')} paths each, "
            f"cache {cache}" + (f", {secs(t)} this run" if t is not None else "") +
            (f" (computed in {secs(j['computed_s'])})" if j.get("computed_s") else "") + ".\n\n")
    return text + table(["region", "points", "median se / E", "95th pct se / E",
                         "points with se < 1 %"], body)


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


def auto_text(rows, photons, k):
    g = [r for r in rows if r["study"] == "grid" and r["photons"] == photons and r["k"] == k]
    a, s, t = (pick(g, maps=m) for m in ("auto", "single", "topology"))
    if not (a and s and t):
        return ""
    chose = "single" if a["map_count"] == 1 else (
        "topology" if a["map_count"] == t["map_count"] else f"a mix ({int(a['map_count'])} maps)")
    faster = s if s["cost_s"] <= t["cost_s"] else t
    return (f"`auto` built {int(a['map_count'])} maps ({chose}); the faster of the two is "
            f"{faster['maps']} ({secs(faster['cost_s'])}). auto: {secs(a['cost_s'])}, "
            f"{a['cost_s'] / faster['cost_s']:.2f}x the faster's cost, rel. RMSE "
            f"{pct(a['err_rel_rmse'])} against {pct(s['err_rel_rmse'])} (single) and "
            f"{pct(t['err_rel_rmse'])} (topology).")


def pays_text(rows, photons, k):
    g = [r for r in rows if r["study"] == "grid" and r["photons"] == photons and r["k"] == k]
    s, t = pick(g, maps="single"), pick(g, maps="topology")
    if not (s and t):
        return None
    return (t["cost_s"] / s["cost_s"], t["err_rel_rmse"] / s["err_rel_rmse"],
            int(t["map_count"]), t["largest_map"] / max(1, s["largest_map"]),
            (t["balance_median_s"] or 0) / max(1e-12, s["balance_median_s"] or 0),
            t["estimate_median_s"] / s["estimate_median_s"])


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
    for region in ("ears", "body", "box"):
        row = [region]
        for key in (("single", "direct"), ("single", "precompute"), ("topology", "direct"),
                    ("topology", "precompute")):
            m = runs[key].get("regions", {}).get(region)
            row.append(f"{pct(m['rel_rmse'])} ({pct(m['rel_bias'], True)})" if m else "–")
        row.append(runs[("single", "direct")]["regions"].get(region, {}).get("points", "–"))
        body.append(row)
    return ("\n### The ears: precomputed irradiance without normals\n"
            "Relative RMSE (bias) per part of the scene, at the base photon count, from "
            "`pmlab irradiance` and `pmlab compare`.\n" +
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
        a = auto_text(rows, photons, k)
        if a:
            out.append("\n" + a + "\n")
        pre = precompute_table(rows)
        if pre:
            out.append("\n### Precomputed irradiance (Christensen), with and without normals\n")
            out.append("single keeps a normal per precomputed photon (normal_cos); topology "
                       "keeps none, trusting one map per orientation.\n")
            out.append(pre)
        out.append(ears_section(d, name))
        summary.append((name, single_vs_topology(rows), pays_text(rows, photons, k), rows))
    return out, summary


def answers(summary):
    out = ["## Answers\n"]
    body = []
    for name, ratios, pays, _ in summary:
        if not ratios or not pays:
            continue
        body.append([name, f"{statistics.median(ratios):.2f} ({min(ratios):.2f} … {max(ratios):.2f})",
                     f"{pays[1]:.2f}", f"{pays[0]:.2f}", f"{pays[4]:.2f}", f"{pays[5]:.2f}", pays[2]])
    out.append("**Is topology as accurate as single?** The ratio of topology's relative RMSE "
               "to single's over the grid (median, range), and at its middle point; with the "
               "cost ratio (cost, balance, lookup) and topology's map count there.\n")
    out.append(table(["scene", "RMSE ratio over the grid", "RMSE ratio (middle)", "cost ratio",
                      "balance ratio", "lookup ratio", "topology maps"], body))
    same = [n for n, r, p, _ in summary if r and max(r) < 1.1]
    worse = [n for n, r, p, _ in summary if r and statistics.median(r) >= 1.1]
    out.append(f"\nWithin 10 % of single's error at every grid point: {', '.join(same) or 'none'}. "
               f"Worse by 10 % or more (median): {', '.join(worse) or 'none'}.\n")
    slow = [n for n, r, p, _ in summary if p and (p[0] > 1 or p[1] > 1.1)]
    out.append(f"\n**Where the paper's method does not pay** (topology costlier, or 10 % less "
               f"accurate, at the grid's middle): {', '.join(slow) or 'nowhere'}.\n")
    return "\n".join(out)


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
        out.append(f"From `pmlab_tests --gtest_filter={suite['name']}*` (tests/), run by "
                   "experiments/run; each row is one test and its recorded figures.\n")
        out.append(table(["case", "expectation", "outcome", "result"], body))
    return "\n".join(out)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    sections, summary = scene_sections(d)
    head = ["# pmlab: speed against error\n",
            "Written by `experiments/run accuracy`. Every configuration's estimates at a scene's "
            "sample points (`pmlab samples`) are scored against path-traced indirect irradiance "
            "(`pmlab reference`) with `src/error_metrics.h` (luminance; relative figures over the "
            "reference's mean). Cost: trace + partition + balance + precompute + "
            f"{acc.LOOKUPS:,} lookups at the measured seconds per lookup, divided by the "
            "threads (plots/accuracy.py).\n"]
    if summary:
        head.append(answers(summary))
    head += sections
    write_report(d, head, [("checks.json", checks_section)])


if __name__ == "__main__":
    main()
