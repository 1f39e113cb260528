#!/usr/bin/python3
"""Hardware cache counters through `perf stat`, when this machine has them.
Runs the cache kernel program (pmlab-cache-kernel) for the balance and the
lookup of one map at a few sizes and writes what perf counted; when perf is
missing or the counters are not supported (as on many virtual machines), the
JSON says so, with perf's own words, and holds no numbers.
Usage: cache_perf.py KERNEL OUT.json"""
import json
import os
import shutil
import subprocess
import sys

EVENTS = ["cycles", "instructions", "cache-references", "cache-misses", "L1-dcache-load-misses",
          "LLC-load-misses"]
SIZES = [10000, 100000, 1000000, 10000000]


def perf_stat(cmd):
    """{event: count or None when not supported/counted}, perf's stderr."""
    r = subprocess.run(["perf", "stat", "-x", ",", "-e", ",".join(EVENTS), "--"] + cmd,
                       capture_output=True, text=True)
    counts = {}
    for line in r.stderr.splitlines():
        f = line.split(",")
        if len(f) >= 3 and f[2] in EVENTS:
            counts[f[2]] = float(f[0]) if f[0].replace(".", "", 1).isdigit() else None
    return counts, r.stderr


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    kernel, out = sys.argv[1], sys.argv[2]
    result = {"events": EVENTS}
    if not shutil.which("perf"):
        result.update(supported=False, reason="perf not found (Debian package linux-perf)")
    else:
        probe, text = perf_stat([kernel, "--kernel", "balance", "--index", "jensen:record=40",
                                 "--points", "10000"])
        supported = [e for e, v in probe.items() if v is not None]
        result["probe"] = text.strip().splitlines()[-len(EVENTS):]
        if not supported:
            result.update(supported=False,
                          reason="perf stat counts none of " + ", ".join(EVENTS) +
                          " here (it reports <not supported>: no hardware counters)")
        else:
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
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(result, f, indent=1)
    os.replace(tmp, out)


if __name__ == "__main__":
    main()
