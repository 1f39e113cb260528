"""The scale study's numbers (experiments/scale.toml), from
results/scale/scale_counts.csv (one row per scene, photon count, rank count
and rank) and scale_speedup.csv: what the report and the figure share."""
import os
import statistics

from .csvio import group, read
from .experiments import ROOT

PATH = ROOT / "experiments" / "scale.toml"
GIB = 1024 ** 3


def csv_rows(d, name):
    """The rows of d/NAME.csv ([] when absent)."""
    path = os.path.join(d, name + ".csv")
    return read(path) if os.path.exists(path) else []


def count_rows(d):
    return csv_rows(d, "scale_counts")


def medians_by_ranks(rows, columns):
    """{ranks: {column: median over that rank count's runs}}."""
    return {n: {c: statistics.median(r[c] for r in rs) for c in columns}
            for n, rs in group(rows, "ranks").items()}


def runs(rows):
    """{(scene, photons, ranks): summary} over the ranks of each run."""
    by = {}
    for r in rows:
        by.setdefault((r["scene"], int(r["photons"]), int(r["ranks"])), []).append(r)
    out = {}
    for key, rs in sorted(by.items()):
        owned = [r["photons_owned"] for r in rs]
        exchanged = [r["bytes_sent"] + r["bytes_received"] for r in rs]
        mean_owned = statistics.mean(owned)
        out[key] = {
            "scene": key[0], "photons": key[1], "ranks": key[2], "note": rs[0]["note"],
            "stored": rs[0]["stored"], "maps": rs[0]["maps"],
            # No rank owns less than the largest map: max / mean >= N x its share.
            "largest_share": rs[0]["largest_map_photons"] / rs[0]["stored"],
            "owned_max": max(owned), "owned_mean": mean_owned,
            "balance": max(owned) / mean_owned if mean_owned else None,
            "maps_owned_max": max(r["maps_owned"] for r in rs),
            "exchanged_mean": statistics.mean(exchanged), "exchanged_max": max(exchanged),
            "sent_max": max(r["bytes_sent"] for r in rs),
            "map_bytes_max": max(r["map_bytes"] for r in rs),
            "rss_max": max(r["peak_rss_bytes"] for r in rs),
        }
    return out


def fits(summaries, node_gib):
    """[(scene, ranks, fixed bytes, bytes per photon, {GiB: photons})]: the
    largest rank's peak memory as fixed + slope x stored photons, fitted
    through the two photon counts of each rank count (the smallest and the
    largest), and the stored photons whose largest rank fits one node."""
    out = []
    pairs = {}
    for (scene, _, ranks), s in summaries.items():
        pairs.setdefault((scene, ranks), []).append(s)
    for (scene, ranks), ss in sorted(pairs.items()):
        ss.sort(key=lambda s: s["stored"])
        lo, hi = ss[0], ss[-1]
        if hi["stored"] <= lo["stored"]:
            continue
        slope = (hi["rss_max"] - lo["rss_max"]) / (hi["stored"] - lo["stored"])
        fixed = lo["rss_max"] - slope * lo["stored"]
        fit = {g: (g * GIB - fixed) / slope if slope > 0 and g * GIB > fixed else None
               for g in node_gib}
        out.append((scene, ranks, fixed, slope, fit))
    return out
