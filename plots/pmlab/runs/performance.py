"""The performance group (the study of experiments/performance.toml, issue
16): per exact back end and k, the time of a k-NN query beside the work it
counts. Three experiments, in this order, each writing
results/performance/NAME.csv:

  performance_gather  index sweeps: time, points examined and nodes visited
                      per query, on uniform points and on photons
  performance_lines   a cachesim sweep of the same back ends on the uniform
                      points: data references and misses per query
  performance_floor   pmlab-bench's Select family at each back end's points
                      examined (from performance_gather.csv) and at E*

The report (pmlab.reports.performance) joins them; time_vs_k.png is drawn
before it is written."""
import os
import sys

from .. import bench, describe
from ..performance import fbf_expected, rounded_e
from ..context import cores
from ..csvio import read, write_table
from ..experiments import ROOT, before_report, experiment
from ..figures import plot
from ..study_files import load, scene_spec, write_sweep_config
from .libraries import Sweeps, join, size_label

PATH = ROOT / "experiments" / "performance.toml"
GROUP = "performance"
NOT_IN_KERNEL = {"embree"}  # pmlab-cache-kernel is built without it (pmlab sweep --describe)


def registered_specs(ctx, study):
    """The study's back ends that this build registers (pmlab knn --list);
    the others are named on stderr and left out."""
    known = {b["name"] for b in ctx.pmlab_json("knn", "--list", "--json")["backends"]}
    specs = []
    for spec in study["index"]:
        if spec.split(":")[0] in known:
            specs.append(spec)
        else:
            print(f"experiments/run: {GROUP}: {spec} is not registered in this build: skipped",
                  file=sys.stderr)
    return specs


def data_sets(ctx, study):
    """[(name, {parameter: value}, {axis: values})]: the uniform set at every
    k, and each photon scene at its k with the estimate's radius cap."""
    u, p = study["uniform"], study["photons"]
    out = [(f"uniform-{size_label(u['points'])}",
            {"data": "random", "query_data": "random", "points": u["points"], "threads": 1},
            {"k": u["k"]})]
    for scene in p["scenes"]:
        spec = scene_spec(ctx, scene)
        if spec is None:
            continue
        out.append((f"{scene}-photons-{size_label(p['points'])}",
                    {"data": "photons", "scene": spec, "query_data": "surface",
                     "points": p["points"], "threads": 1, "k": p["k"],
                     "radius_cap": p["radius_cap"]}, {}))
    return out


@experiment(GROUP)
def performance_gather(ctx):
    """Time, points examined and nodes visited per k-NN query of the exact
    back ends, one thread, medians of 5 repetitions: 1e6 uniform points at
    k = 10 ... 500, and 1e6 photons of cornell and room queried at surface
    points (k = 200, the estimate's radius cap); experiments/performance.toml."""
    study = load(PATH, ctx.quick)
    specs = registered_specs(ctx, study)
    sweeps = Sweeps(ctx, study, prefix=GROUP)
    for ds, fixed, axes in data_sets(ctx, study):
        sweeps.run("gather", ds, fixed, dict(axes, index=specs))
    join(ctx.out, "performance_gather", sweeps.runs)


@experiment(GROUP)
def performance_lines(ctx):
    """Data references and cache misses per query (cachegrind, the cachesim
    kind's lookup kernel, pmlab-cache-kernel under valgrind with
    PMLAB_SIMD=avx2) of the same back ends on the same uniform points:
    this machine's 48 KiB L1 and a 1 MiB last level."""
    study = load(PATH, ctx.quick)
    specs = [s for s in registered_specs(ctx, study) if s.split(":")[0] not in NOT_IN_KERNEL]
    if not specs:
        print(f"experiments/run: {GROUP}: no back end the cache kernel holds", file=sys.stderr)
        return
    ctx.build_target("pmlab-cache-kernel")
    tmp = ctx.tmp / GROUP
    os.makedirs(tmp, exist_ok=True)
    lines = study["lines"]
    build_params = describe.build_params(describe.load(ctx.pmlab), "cachesim")
    fixed = {"kernel": "lookup", "points": study["uniform"]["points"], "maps": 1, "seed": 1,
             "queries": lines["queries"], "llc": lines["llc"], "threads": 1}
    write_sweep_config(tmp / "performance_lines.toml", "performance_lines", "cachesim", 1,
                       f"{GROUP}: cache lines per query", fixed,
                       {"index": specs, "k": study["uniform"]["k"]}, build_params)
    # Valgrind hides AVX-512: a back end that dispatches its SIMD level at run
    # time is pinned to one valgrind decodes. One valgrind a core.
    ctx.sweep("performance_lines", config=tmp / "performance_lines.toml", shards=cores(),
              env={"PMLAB_SIMD": "avx2"})


def select_pairs(ctx, study):
    """[(k, E)]: every k at E* (rounded), and each performance_gather row's
    k at its points examined per query (rounded), when that CSV is there."""
    ks = sorted(set(study["uniform"]["k"]) | {study["photons"]["k"]})
    pairs = {(k, rounded_e(fbf_expected(k), k)) for k in ks}
    gather = ctx.out / "performance_gather.csv"
    if gather.exists():
        for r in read(str(gather)):
            if r["distances"] is not None:
                pairs.add((int(r["k"]), rounded_e(r["distances"], r["k"])))
    else:
        print(f"experiments/run: {GROUP}: no performance_gather.csv: the floor at E* only",
              file=sys.stderr)
    return sorted(pairs)


@experiment(GROUP)
def performance_floor(ctx):
    """The selection floor: pmlab-bench's Select/heap (Jensen's bounded
    max-heap) and Select/buffer (a 2k buffer cut by nth_element) choosing the
    k smallest of a query's E nearest squared distances in a seeded random
    order, E each back end's points examined per query and E* =
    (k^(1/3) + 1)^3; medians of 5 Google Benchmark repetitions."""
    study = load(PATH, ctx.quick)
    floor = study["floor"]
    ctx.build_target("pmlab-bench")
    out_json = ctx.tmp / "performance_floor.json"
    cmd = [ctx.binary("pmlab-bench"), f"--max-n={study['uniform']['points']}",
           *[f"--select={k}:{e}" for k, e in select_pairs(ctx, study)],
           "--benchmark_filter=^Select/", f"--benchmark_repetitions={floor['repetitions']}",
           f"--benchmark_min_time={floor['min_time']}", "--benchmark_report_aggregates_only=true",
           f"--benchmark_out={out_json}", "--benchmark_out_format=json"]
    ctx.run(cmd, stdout=ctx.tmp / "performance_floor.txt")
    rows = [(how, n, k, e, seconds) for how, n, k, e, seconds in bench.select_runs(out_json)]
    write_table(str(ctx.tmp / "performance_floor.csv"), ["how", "n", "k", "E", "median_s"], rows)
    os.replace(out_json, ctx.out / "performance_floor.json")
    os.replace(ctx.tmp / "performance_floor.csv", ctx.out / "performance_floor.csv")


@before_report(GROUP)
def time_vs_k(ctx):
    """results/performance/time_vs_k.png from the gather (and floor) CSVs."""
    csv = ctx.out / "performance_gather.csv"
    if csv.exists():
        plot("performance_gather", csv, ctx.out / "time_vs_k.png")

