"""The cache group's parts that are not sweep configs: the heap its timed
sweeps run with, the hardware counters (cache_perf), and the machine's
description beside the report."""
import json
import os
import shutil
import subprocess
import sys

from ..context import Failed, environment
from ..csvio import read
from ..reports.cache import SPLIT_STATS
from ..experiments import before_report, experiment, sweep_environment

# Timed sweeps run with freed memory kept for the next build (glibc's
# tunables: blocks up to 32 MiB, glibc's largest mmap threshold, come from a
# heap that is never trimmed), so that first-touch page faults do not enter
# the knees; larger blocks are mapped afresh, and jensen offers them huge
# pages. experiments/RESULTS.md has the step this removes.
HEAP_POLICY = "glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=68719476736"


@sweep_environment("cache")
def timed_sweeps_keep_their_heap(e):
    """The timed sweeps' heap (cachesim counts are not timed)."""
    return {} if e.kind == "cachesim" else {"GLIBC_TUNABLES": HEAP_POLICY}


@before_report("cache")
def machine(ctx):
    """results/cache/machine.json: pmlab info --json (the report's machine
    section); and split_time_stats."""
    r = ctx.pmlab_run("info", "--json", stdout=ctx.tmp / "machine.json", check=False)
    if r.returncode == 0:
        os.replace(ctx.tmp / "machine.json", ctx.out / "machine.json")
    split_time_stats(ctx)


def split_time_stats(ctx):
    """results/cache/cache_split_time.stats.json: pmlab stats --json of the
    timed split, every M against the smallest, so that the report calls the
    split faster only beyond the repetitions' noise. Removed when the CSV is
    absent (a stale one would describe other times)."""
    csv = ctx.out / "cache_split_time.csv"
    out = ctx.out / SPLIT_STATS
    if not csv.exists():
        out.unlink(missing_ok=True)
        return
    maps = sorted({r["maps"] for r in read(str(csv), numbers=False)}, key=float)
    if not maps:
        return
    try:
        j = ctx.pmlab_json("stats", csv, "--by", "maps", "--baseline", maps[0], "--json")
    except Failed as e:  # a CSV from before the raw repetitions: the report says "not tested"
        print(f"experiments/run: cache_split_time: {e}", file=sys.stderr)
        out.unlink(missing_ok=True)
        return
    tmp = ctx.tmp / SPLIT_STATS
    tmp.write_text(json.dumps(j, indent=1) + "\n")
    os.replace(tmp, out)


EVENTS = ["cycles", "instructions", "cache-references", "cache-misses", "L1-dcache-load-misses",
          "LLC-load-misses"]
SIZES = [10000, 100000, 1000000, 10000000]


def perf_stat(cmd):
    """{event: count or None when not supported/counted}, perf's stderr."""
    cmd = ["perf", "stat", "-x", ",", "-e", ",".join(EVENTS), "--"] + cmd
    r = subprocess.run(cmd, capture_output=True, text=True, env=environment(cmd))
    counts = {}
    for line in r.stderr.splitlines():
        f = line.split(",")
        if len(f) >= 3 and f[2] in EVENTS:
            counts[f[2]] = float(f[0]) if f[0].replace(".", "", 1).isdigit() else None
    return counts, r.stderr


def perf_counts(kernel):
    """What perf stat counts of the kernel program's balance and lookup of one
    map at a few sizes; when perf is missing or the counters are not
    supported (as on many virtual machines), says so, with perf's own words,
    and holds no numbers."""
    result = {"events": EVENTS}
    if not shutil.which("perf"):
        result.update(supported=False, reason="perf not found (Debian package linux-perf)")
        return result
    probe, text = perf_stat([kernel, "--kernel", "balance", "--index", "jensen:record=40",
                             "--points", "10000"])
    supported = [e for e, v in probe.items() if v is not None]
    result["probe"] = text.strip().splitlines()[-len(EVENTS):]
    if not supported:
        result.update(supported=False,
                      reason="perf stat counts none of " + ", ".join(EVENTS) +
                      " here (it reports <not supported>: no hardware counters)")
        return result
    result.update(supported=True, counted=supported, runs=[])
    for kernel_name in ("balance", "lookup"):
        for n in SIZES:
            cmd = [kernel, "--kernel", kernel_name, "--index", "jensen:record=40",
                   "--points", str(n), "--queries", "1000", "--k", "500"]
            full, _ = perf_stat(cmd)
            setup, _ = perf_stat(cmd + ["--setup-only"])
            per = n if kernel_name == "balance" else 1000
            result["runs"].append({
                "kernel": kernel_name, "points": n,
                "per": "photon" if kernel_name == "balance" else "query",
                "counts": {e: (full[e] - setup[e]) / per
                           for e in supported if full.get(e) is not None
                           and setup.get(e) is not None}})
    return result


@experiment("cache", packages=("linux-perf",))
def cache_perf(ctx):
    """Hardware counters, when the machine has them: perf stat on the kernel
    program (pmlab-cache-kernel). Where it does not (virtual machines often),
    cache_perf.json says so and the report prints no numbers."""
    ctx.build_target("pmlab-cache-kernel")
    result = perf_counts(str(ctx.binary("pmlab-cache-kernel")))
    out = ctx.out / "cache_perf.json"
    tmp = str(out) + ".tmp"
    with open(tmp, "w") as f:
        json.dump(result, f, indent=1)
    os.replace(tmp, out)
