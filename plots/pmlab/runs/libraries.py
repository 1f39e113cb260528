"""The libraries group (the study of experiments/libraries.toml): every
index back end on uniform and photon-shaped data sets. The study is
expanded into sweeps of kind `index`, one per data set and part: tuning
and exact (libraries_exact: the tuning's fastest setting of each back end
joins the exact part beside its default; every pair compared by `pmlab
stats`, libraries_stats.json) and recall (libraries_recall), each joined
into results/libraries/NAME.csv with `data_set` and `part` columns and
drawn."""
import json
import math
import os
import statistics
import sys

from .. import describe
from ..csvio import read, write_dicts
from ..experiments import ROOT, experiment
from ..figures import plot
from ..study_files import load, scene_spec, write_sweep_config

PATH = ROOT / "experiments" / "libraries.toml"


def size_label(n):
    return f"{n / 1e6:g}M" if n >= 1e6 else f"{n / 1e3:g}k"


def data_sets(ctx, study):
    """[(name, {parameter: value})] of the study's [[data]]: a scene beyond
    the built-ins that is absent is replaced by its fallback, or skipped."""
    out = []
    for d in study["data"]:
        n = int(study.get("points", d["points"]))
        if "scene" not in d:
            out.append((f"{d['name']}-{size_label(n)}",
                        {"data": "random", "query_data": "random", "points": n}))
            continue
        scene, name = d["scene"], d["name"]
        spec = scene_spec(ctx, scene)
        if spec is None and d.get("fallback"):
            print(f"experiments/run: libraries: {d['fallback']} stands in for {scene}",
                  file=sys.stderr)
            scene, name = d["fallback"], name.replace(d["scene"], d["fallback"])
            spec = scene_spec(ctx, scene)
        if spec is None:
            continue
        out.append((f"{name}-{size_label(n)}",
                    {"data": "photons", "scene": spec, "query_data": "surface", "points": n}))
    return out


def tuning_specs(study):
    """{back end: [spec of each setting of its knob]}."""
    out = {}
    for b, knobs in study["tuning"].items():
        if isinstance(knobs, dict):
            (key, values), = knobs.items()
            out[b] = [f"{b}:{key}={v}" for v in values]
    return out


def fastest_settings(rows, specs, defaults):
    """Per back end, the setting whose median query time, as a geometric mean
    over the data sets, is lowest; only those not the default (which `exact`
    has anyway). defaults: backend_defaults()."""
    out = []
    for b, candidates in specs.items():
        def score(spec):
            times = [r["query_median_s"] for r in rows if r["index"] == spec]
            if not times or min(times) <= 0:
                return math.inf
            return statistics.geometric_mean(times)
        best = min(candidates, key=score)
        if score(best) < math.inf and not is_default(best, defaults):
            out.append(best)
    return out


def is_default(spec, defaults):
    """Whether the spec's parameters are its back end's defaults."""
    name, _, params = spec.partition(":")
    mine = defaults.get(name, {})
    return all(mine.get(k) == v for k, v in (p.split("=", 1) for p in params.split(",") if p))


def backend_defaults(ctx):
    """{back end: {parameter: default}}, from pmlab knn --list."""
    j = ctx.pmlab_json("knn", "--list", "--json")
    return {b["name"]: {p["key"]: p["default"] for p in b["build"] + b["query"]}
            for b in j["backends"]}


def exact_specs(study):
    return list(study["exact"]["index"])


class Sweeps:
    """The study's sweeps of one experiment: configs written to the run's
    temporary directory, run through ctx.sweep, remembered for the join.
    prefix: the study's name, which names the sweeps (PREFIX_PART_DATASET)."""

    def __init__(self, ctx, study, prefix="libraries"):
        self.ctx, self.study, self.prefix = ctx, study, prefix
        self.tmp = ctx.tmp / prefix
        os.makedirs(self.tmp, exist_ok=True)
        self.build_params = describe.build_params(describe.load(ctx.pmlab), "index")
        self.runs = []  # (config name, data set, part)

    def run(self, part, ds, fixed, axes, repetitions=None):
        name = f"{self.prefix}_{part}_{ds}".replace("-", "_").replace(".", "_")
        write_sweep_config(self.tmp / f"{name}.toml", name, "index",
                           repetitions or self.study["repetitions"], f"{self.prefix}: {name}",
                           dict(fixed, queries=self.study["queries"]), axes, self.build_params)
        print(f"experiments/run: {self.prefix}: {part} on {ds}", file=sys.stderr, flush=True)
        self.ctx.sweep(name, config=self.tmp / f"{name}.toml")
        self.runs.append((name, ds, part))
        return self.ctx.out / f"{name}.csv"


@experiment("libraries")
def libraries_exact(ctx):
    """The exact back ends on uniform and photon-shaped data sets (1e6
    points; 1e5 with --quick; experiments/libraries.toml): each one's size
    knob tuned, then build and query time, memory and points examined
    against k, the radius cap and threads, every pair compared by pmlab
    stats."""
    study = load(PATH, ctx.quick)
    defaults = backend_defaults(ctx)
    sweeps = Sweeps(ctx, study)
    sets = data_sets(ctx, study)
    tuning = tuning_specs(study)
    tuning_rows = []
    for ds, data in sets:
        csv = sweeps.run("tuning", ds, dict(data, threads=1, k=study["tuning"]["k"]),
                         {"index": [s for specs in tuning.values() for s in specs]},
                         study["tuning"].get("repetitions"))
        tuning_rows += read(str(csv))
    tuned = fastest_settings(tuning_rows, tuning, defaults)
    comparisons = []
    for ds, data in sets:
        specs = exact_specs(study) + tuned
        csv = sweeps.run("exact", ds, data, {"index": specs, "threads": study["threads"],
                                             "k": study["k"], "radius_cap": study["radius_cap"]})
        comparisons += compare(ctx, csv, ds, specs)
    join(ctx.out, "libraries_exact", sweeps.runs)
    write_json(ctx.out / "libraries_tuned.json", {"tuned": tuned, "tuning": tuning})
    write_json(ctx.out / "libraries_stats.json", comparisons)
    plot("libraries_exact", ctx.out / "libraries_exact.csv", ctx.out / "libraries_exact.png")


@experiment("libraries")
def libraries_recall(ctx):
    """The approximate back ends' knobs (FLANN's trees and checks, ANN's and
    CGAL's eps) on the same data sets, one thread: recall against queries
    per second, with each one's Pareto front (experiments/libraries.toml)."""
    study = load(PATH, ctx.quick)
    sweeps = Sweeps(ctx, study)
    for ds, data in data_sets(ctx, study):
        for b, knobs in study["recall"].items():
            if not isinstance(knobs, dict):
                continue
            (key, values), = knobs["query"].items()
            sweeps.run(f"recall_{b}", ds, dict(data, threads=1, radius_cap="max_dist"),
                       {"index": knobs["build"], "index_query": [f"{b}:{key}={v}" for v in values],
                        # largest first: the ground truth cached for it serves the smaller k
                        "k": sorted(study["recall"]["k"], reverse=True)})
    join(ctx.out, "libraries_recall", sweeps.runs)
    plot("libraries_recall", ctx.out / "libraries_recall.csv", ctx.out / "libraries_recall.png")


def write_json(path, value):
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as f:
        json.dump(value, f, indent=1)
    os.replace(tmp, path)


def compare(ctx, csv, ds, specs):
    """pmlab stats on one data set's exact sweep: every back end against
    every other, query times, per workload (k, radius cap, threads); each
    comparison keyed [data set, A, B, k, radius cap, threads]."""
    out = []
    for baseline in specs:
        j = ctx.pmlab_json("stats", csv, "--by", "index", "--baseline", baseline, "--timing",
                           "query", "--json")
        for c in j["comparisons"]:
            a, b = c["params"], c["params_b"]
            out.append(dict(c, key=[ds, a["index"], b["index"], int(a["k"]), a["radius_cap"],
                                    int(a["threads"])]))
    return out


def join(d, name, runs):
    """D/NAME.csv: every run's rows with its data set and part, the sweeps'
    CSVs and configs removed (the configs are kept in D/NAME.json)."""
    fields, rows, configs = None, [], {}
    for sweep, ds, part in runs:
        for row in read(str(d / f"{sweep}.csv"), numbers=False):
            if fields is None:
                fields = ["data_set", "part"] + list(row)
            rows.append(dict(row, data_set=ds, part=part.split("_")[0]))
        with open(d / f"{sweep}.json") as f:
            configs[sweep] = json.load(f)
        os.remove(d / f"{sweep}.csv")
        os.remove(d / f"{sweep}.json")
        png = d / f"{sweep}.png"
        if png.exists():
            os.remove(png)
    write_dicts(str(d / f"{name}.csv"), fields or [], rows)
    write_json(d / f"{name}.json", configs)
