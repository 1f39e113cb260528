"""results/scale/report.md from experiments/run scale's outputs in that
folder (scale_counts.csv, scale_speedup.csv, scale_counts.png): per scene
the bytes each rank exchanges, the balance of the photons owned and the
largest rank's memory against N, the photons that would fit on N nodes,
and the speed-ups of 2 ranks. Every number is read from those files."""

from .. import scale
from ..markdown import fnum, table
from ..study_files import load
from . import head, section

GROUP = "scale"
MIB = 1024 ** 2


def photons(n):
    return f"{n:.3g}" if n < 1e3 else f"{n:.2e}".replace("e+0", "e").replace("e+", "e")


@head(GROUP)
def opening(d):
    return ["# pmlab: photon maps distributed by partition\n",
            "Written by `experiments/run scale` from the study in `experiments/scale.toml` "
            "(docs/pipeline.md, \"Distributed maps\"). `pmlab irradiance --distributed "
            "--precompute` on N MPI ranks of one thread each: every rank traces its share of "
            "the paths, the maps are dealt to ranks largest first to the rank with the fewest "
            "photons, each photon goes to its map's owner, and each owner balances and "
            "precomputes its maps and answers the queries on them. N = 1 is one process "
            "without a launcher. Beyond this machine's two cores the ranks are oversubscribed, "
            "so the figures below are counts, which carry over to N nodes, not times; the "
            "speed-ups at the end are the two this machine can time.\n"]


@section(GROUP, "scale_counts")
def counts(d):
    summaries = scale.runs(scale.count_rows(d))
    out = ["## Exchange, balance and memory against N\n",
           "Per run: bytes each rank sent plus received (mean and largest), the photons "
           "owned by the fullest rank over the mean (1 is perfect balance) beside its floor, "
           "N x the largest map's share of the photons (a map is never divided, so no rank "
           "can own less than it), the most maps a rank owns, and the largest rank's peak "
           "resident memory, against the one-process run's.\n"]
    notes = sorted({s["note"] for s in summaries.values() if s["note"]})
    out += [f"Note: {n}.\n" for n in notes]
    one = {(s["scene"], s["photons"]): s for s in summaries.values() if s["ranks"] == 1}
    body = []
    for s in summaries.values():
        base = one.get((s["scene"], s["photons"]))
        vs = f"{s['rss_max'] / base['rss_max']:.2f}" if base else "–"
        body.append([s["scene"], photons(s["stored"]), int(s["maps"]), s["ranks"],
                     fnum(s["exchanged_mean"] / MIB), fnum(s["exchanged_max"] / MIB),
                     "–" if s["balance"] is None else f"{s['balance']:.3f}",
                     f"{max(1.0, s['ranks'] * s['largest_share']):.3f}", int(s["maps_owned_max"]),
                     fnum(s["map_bytes_max"] / MIB), fnum(s["rss_max"] / MIB), vs])
    out.append(table(["scene", "stored photons", "maps", "N", "exchanged per rank, mean (MiB)",
                      "largest (MiB)", "owned max / mean", "floor: N x largest map",
                      "maps on a rank, max",
                      "largest rank's maps (MiB)", "largest rank's peak RSS (MiB)",
                      "/ one process"], body))
    worst = max((s["balance"] / max(1.0, s["ranks"] * s["largest_share"])
                 for s in summaries.values() if s["balance"]), default=None)
    if worst is not None:
        out.append(f"The fullest rank owns at most {worst:.3f} x its floor over every run: "
                   "where the balance falls short of 1, the largest map, which is never "
                   "divided, is the cause. Per scene, the largest map's share of the photons "
                   "at the largest count: " + "; ".join(
                       f"{scene} {100 * share:.0f} %" for scene, share in largest_shares(summaries))
                   + ".\n")
    out.append("![bytes exchanged, balance and memory against N](scale_counts.png)\n")
    study = load(scale.PATH, False)
    gib = study["node_memory_gib"]
    fits = scale.fits(summaries, gib)
    if fits:
        out += ["## Photons that would fit on N nodes\n",
                "The largest rank's peak memory as fixed + slope x stored photons, the line "
                "through the two photon counts at each N; the stored photons at which that "
                "rank fills a node of the stated size (each rank on its own node; the balance "
                "measured here assumed to hold).\n"]
        rows = []
        for scene, ranks, fixed, slope, fit in fits:
            rows.append([scene, ranks, fnum(fixed / MIB), fnum(slope),
                         *[("–" if fit[g] is None else photons(fit[g])) for g in gib]])
        out.append(table(["scene", "N", "fixed (MiB)", "bytes per stored photon",
                          *[f"photons on N nodes of {g} GiB" for g in gib]], rows))
    return "\n".join(out)


def largest_shares(summaries):
    """[(scene, share)]: the largest map's share of the photons at each
    scene's largest photon count."""
    top = {}
    for s in summaries.values():
        if s["scene"] not in top or s["photons"] > top[s["scene"]]["photons"]:
            top[s["scene"]] = s
    return [(scene, s["largest_share"]) for scene, s in sorted(top.items())]


@section(GROUP, "scale_speedup")
def speedup(d):
    rows = scale.csv_rows(d, "scale_speedup")
    cols = [c for c in rows[0] if c.endswith("_s")] if rows else []
    med = scale.medians_by_ranks(rows, cols)
    if 1 not in med or 2 not in med:
        return "## Speed-up of 2 ranks\n\nscale_speedup.csv lacks a run of 1 or 2 ranks.\n"
    r0 = rows[0]
    names = {"target_s": "trace + balance + precompute (the issue's)",
             "stages_s": "all five stages"}
    body = [[names.get(c, c[:-2]), f"{med[1][c]:.3f}", f"{med[2][c]:.3f}",
             f"{med[1][c] / med[2][c]:.2f}" if med[1][c] and med[2][c] else "–"] for c in cols]
    ratio = med[1]["target_s"] / med[2]["target_s"]
    return "\n".join([
        "## Speed-up of 2 ranks\n",
        f"`pmlab irradiance --precompute` on {r0['scene']} at {photons(r0['photons'])} photons, "
        f"1 process of 1 thread against `--distributed` on 2 ranks of 1 thread, medians of "
        f"{sum(r['ranks'] == 1 for r in rows)} alternated runs (seconds as rank 0 timed each stage, waits included; "
        "one process has no exchange).\n",
        table(["stage", "1 process (s)", "2 ranks (s)", "speed-up"], body),
        f"Trace + balance + precompute: {ratio:.2f} x (the issue's target: at least 1.6 x); "
        f"all five stages: {med[1]['stages_s'] / med[2]['stages_s']:.2f} x.\n"])


@section(GROUP, "scale_sweep")
def sweep(d):
    rows = scale.csv_rows(d, "scale_sweep")
    med = scale.medians_by_ranks(rows, ("total_s", "wall_s"))
    if 1 not in med or 2 not in med:
        return "## Sweep throughput of 2 ranks\n\nscale_sweep.csv lacks a run of 1 or 2 ranks.\n"
    r0 = rows[0]
    body = [[what, f"{med[1][c]:.1f}", f"{med[2][c]:.1f}", f"{med[1][c] / med[2][c]:.2f}"]
            for what, c in (("pmlab's time_s.total", "total_s"), ("wall, mpirun included", "wall_s"))]
    return "\n".join([
        "## Sweep throughput of 2 ranks\n",
        f"`pmlab sweep experiments/{r0['config']}.toml --threads 1` ({int(r0['points'])} points) by one "
        f"process and on 2 ranks, medians of {sum(r['ranks'] == 1 for r in rows)} alternated runs.\n",
        table(["seconds", "1 process", "2 ranks", "speed-up"], body),
        f"Throughput of 2 ranks: {med[1]['total_s'] / med[2]['total_s']:.2f} x one process's "
        "(the issue's target: at least 1.8 x on a sweep of at least 50 points).\n"])
