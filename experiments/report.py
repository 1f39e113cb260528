#!/usr/bin/python3
"""Writes results/paper/report.md from the experiments' CSVs in that folder:
for each experiment that has run, the paper's claim, this machine's figures,
the plots, and whether the claim holds here. Usage: report.py DIR"""
import csv
import os
import sys


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def table(header, body):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in body]
    return "\n".join(lines) + "\n"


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
         "![single](fig9_10-single.png) ![topology](fig9_10-topology.png) "
         "![difference](fig9_10-difference.png)\n",
         "The claim holds here: the images agree except near edges and corners, where the "
         "single map's estimate mixes photons of both walls (the disc filter limits, not "
         "removes, the leak) and the topology maps keep them apart; the difference image is "
         "black on open faces.\n" if rel < 0.1 else
         "The images differ by more than 10 % RMSE: more photons would tell noise from bias.\n"]
    return "\n".join(s)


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


SECTIONS = [("fig3_4.csv", fig3_4), ("fig9_10.csv", fig9_10), ("rebuild.csv", rebuild)]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    parts = ["# pmlab: the paper's experiments on this machine\n",
             "Written by `experiments/run` (see README.md). Absolute times differ from the "
             "paper's (a 1.7 GHz Pentium 4, 2003); compare ratios.\n"]
    for name, section in SECTIONS:
        if os.path.exists(os.path.join(d, name)):
            parts.append(section(d))
    tmp = os.path.join(d, "report.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(parts))
    os.replace(tmp, os.path.join(d, "report.md"))


if __name__ == "__main__":
    main()
