"""The scale group (experiments/scale.toml, issue 18): photon maps
distributed by partition over MPI ranks. Two experiments, each writing
results/scale/NAME.csv:

  scale_counts   per scene, photon count and rank count N, each rank's
                 photons traced, received and owned, maps owned, map bytes,
                 bytes exchanged and peak memory (pmlab irradiance
                 --distributed --json; N > 1 under tests/mpirun,
                 oversubscribed beyond the cores: counts, not timings)
  scale_speedup  the wall seconds of each stage, trace to precompute, of 1
                 process of 1 thread and of 2 ranks of 1 thread, alternated
  scale_sweep    the wall seconds of a sweep (experiments/mpi_sweep.toml)
                 on 1 process and on 2 ranks of 1 thread, alternated

The report (pmlab.reports.scale) and scale_counts.png read them."""
import os
import shutil
import sys
import time

from ..csvio import write_table
from ..experiments import before_report, experiment
from ..figures import plot
from ..scale import PATH
from ..study_files import load, scene_spec

GROUP = "scale"
# The figure is trace + balance + precompute; the report also gives
# the stages' sum with the partition and the photons' exchange.
TARGET_STAGES = ("trace", "balance", "precompute")
STAGES = ("trace", "partition", "exchange", "balance", "precompute")
COUNT_COLUMNS = ["scene", "note", "photons", "ranks", "rank", "host", "stored", "maps",
                 "largest_map_photons",
                 "photons_traced", "photons_received", "maps_owned", "photons_owned",
                 "map_bytes", "bytes_sent", "bytes_received", "peak_rss_bytes", "stages_s"]


def scenes(ctx, study):
    """[(name, spec, note)]: the study's scenes, the fallback standing in
    (once) for those that need an absent ../shared."""
    out, fell_back = [], []
    for name in study["scenes"]:
        spec = scene_spec(ctx, name)
        if spec is not None:
            out.append((name, spec, ""))
        else:
            fell_back.append(name)
    if fell_back:
        fb = study["fallback"]
        note = f"{fb} stands in for {' and '.join(fell_back)} (../shared is absent)"
        print(f"experiments/run: {GROUP}: {note}", file=sys.stderr)
        out.append((fb, fb, note))
    return out


def irradiance(ctx, study, spec, queries, photons, ranks, out, extra=()):
    """pmlab irradiance --distributed's JSON: one process without a
    launcher at ranks = 1, else tests/mpirun -np RANKS."""
    args = ["irradiance", "--distributed", "--scene", spec, "--photons", photons,
            "--maps", study["maps"], "--alpha", study["alpha"], "--k", study["k"],
            "--precompute", "--queries", queries, "--out", out, "--threads", 1, "--json", *extra]
    if ranks == 1:
        return ctx.pmlab_json(*args)
    return ctx.launched_json(ranks, *args)


def stages_s(j, stages=STAGES):
    return sum(j["time_s"].get(s, 0.0) for s in stages)


@experiment(GROUP)
def scale_counts(ctx):
    """Bytes exchanged, photons owned (max / mean) and peak memory of every
    rank of pmlab irradiance --distributed --precompute at N = 1, 2, 4, 8
    ranks of 1 thread (tests/mpirun --oversubscribe: counts, not times) on
    room, the fireplace room and Sponza (terrain when ../shared is absent),
    at two photon counts, whose memory difference gives the bytes per photon
    of the largest rank; experiments/scale.toml."""
    study = load(PATH, ctx.quick)
    tmp = ctx.tmp / GROUP
    os.makedirs(tmp, exist_ok=True)
    rows = []
    for name, spec, note in scenes(ctx, study):
        queries = tmp / f"{name}_queries.csv"
        ctx.pmlab_run("samples", "--scene", spec, "--n", study["queries"], "--alpha",
                      study["alpha"], "--edge-dist", 1e-3, "--edge-fraction", 0, "--out", queries,
                      stdout=os.devnull)
        for photons in study["photons"]:
            for ranks in study["ranks"]:
                out = tmp / f"{name}_{photons}_{ranks}.csv"
                j = irradiance(ctx, study, spec, queries, photons, ranks, out)
                d = j["distributed"]
                if d["ranks"] != ranks:
                    raise RuntimeError(f"{name}: asked for {ranks} ranks, ran {d['ranks']}")
                for r in d["per_rank"]:
                    rows.append([name, note, photons, ranks, r["rank"], r["host"], j["stored"],
                                 j["maps"], j["largest_map_photons"], r["photons_traced"], r["photons_received"],
                                 r["maps_owned"], r["photons_owned"], r["map_bytes"],
                                 r["bytes_sent"], r["bytes_received"], r["peak_rss_bytes"],
                                 stages_s(j)])
                os.remove(out)
    write_table(str(ctx.out / "scale_counts.csv"), COUNT_COLUMNS, rows)


@experiment(GROUP)
def scale_speedup(ctx):
    """The wall seconds of trace, partition, exchange, balance and
    precompute of pmlab irradiance --precompute on room at 1e6 photons: 1 process of 1
    thread against 2 ranks of 1 thread (--distributed, tests/mpirun),
    alternated, each stage as rank 0 timed it (waits for the other rank
    included)."""
    study = load(PATH, ctx.quick)
    s = study["speedup"]
    tmp = ctx.tmp / GROUP
    os.makedirs(tmp, exist_ok=True)
    queries = tmp / "speedup_queries.csv"
    ctx.pmlab_run("samples", "--scene", s["scene"], "--n", study["queries"], "--alpha",
                  study["alpha"], "--edge-dist", 1e-3, "--edge-fraction", 0, "--out", queries,
                  stdout=os.devnull)
    rows = []
    for rep in range(s["repetitions"]):
        for ranks in (1, 2):
            out = tmp / f"speedup_{ranks}.csv"
            j = irradiance(ctx, study, s["scene"], queries, s["photons"], ranks, out)
            rows.append([s["scene"], s["photons"], rep, ranks,
                         *(j["time_s"].get(st, 0.0) for st in STAGES),
                         stages_s(j, TARGET_STAGES), stages_s(j)])
            os.remove(out)
    write_table(str(ctx.out / "scale_speedup.csv"),
                ["scene", "photons", "repetition", "ranks", *[f"{st}_s" for st in STAGES],
                 "target_s", "stages_s"], rows)


@experiment(GROUP)
def scale_sweep(ctx):
    """Sweep throughput: experiments/mpi_sweep.toml (64 points of the index
    kind, one thread each, 16 builds) by one process and by pmlab sweep on 2
    ranks (tests/mpirun), alternated; each run's seconds as pmlab reports
    them (time_s.total: MPI's start-up left out) and as the driver timed it."""
    study = load(PATH, ctx.quick)
    s = study["sweep"]
    config = ctx.root / "experiments" / f"{s['config']}.toml"
    quick = ["--quick"] if ctx.quick else []
    rows = []
    for rep in range(s["repetitions"]):
        for ranks in (1, 2):
            out = ctx.tmp / GROUP / f"sweep_{ranks}"
            shutil.rmtree(out, ignore_errors=True)
            args = ["sweep", config, *quick, "--threads", 1, "--out", out, "--json"]
            start = time.monotonic()
            j = ctx.pmlab_json(*args) if ranks == 1 else ctx.launched_json(ranks, *args)
            wall = time.monotonic() - start
            rows.append([s["config"], rep, ranks, j["run"], j["time_s"]["total"], wall])
            shutil.rmtree(out)
    write_table(str(ctx.out / "scale_sweep.csv"),
                ["config", "repetition", "ranks", "points", "total_s", "wall_s"], rows)


@before_report(GROUP)
def scale_figure(ctx):
    """results/scale/scale_counts.png from scale_counts.csv."""
    csv = ctx.out / "scale_counts.csv"
    if csv.exists():
        plot("scale_counts", csv, ctx.out / "scale_counts.png")
