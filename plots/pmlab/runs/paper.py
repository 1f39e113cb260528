"""The paper group's experiments that are not sweeps: Figures 3 and 4, 9
and 10, and the rebuild of what moved."""
import json
import subprocess

from ..csvio import write_table
from ..experiments import experiment
from ..figures.paper import fig9_10_images

DEVNULL = subprocess.DEVNULL

def sizes(ctx):
    """The images' and the traces' sizes, and the reference's paths a pixel."""
    if ctx.quick:
        return dict(width=240, height=180, photons=20000, reference_spp=64)
    return dict(width=480, height=360, photons=50000, reference_spp=256)

@experiment("paper")
def fig3_4(ctx):
    """Figures 3 and 4: the room's polygon edges, and its polygons coloured by
    photon map for several alpha."""
    s, tmp, out = sizes(ctx), ctx.tmp, ctx.out
    image = ["--width", s["width"], "--height", s["height"]]
    ctx.pmlab_run("trace", "--scene", "room", "--photons", s["photons"], "--out", tmp / "fig3_4.pmph",
                  stdout=DEVNULL)
    ctx.pmlab_run("render", "--scene", "room", "--photons-in", tmp / "fig3_4.pmph", "--show",
                  "wireframe", *image, "--out", out / "fig3_4-wireframe.png", stdout=DEVNULL)
    rows = []
    for alpha in (1, 30, 90, 180):
        ctx.pmlab_run("render", "--scene", "room", "--photons-in", tmp / "fig3_4.pmph", "--maps",
                      "topology", "--alpha", alpha, "--show", "partitions", *image,
                      "--out", out / f"fig3_4-partitions-alpha{alpha}.png", stdout=DEVNULL)
        j = ctx.pmlab_json("partition", "--scene", "room", "--alpha", alpha, "--json")
        rows.append(("%g,%d,%d" % (j["alpha"], j["maps"], j["largest_map_polygons"])).split(","))
    write_table(str(out / "fig3_4.csv"), ["alpha", "maps", "largest_map_polygons"], rows)

@experiment("paper")
def fig9_10(ctx):
    """Figures 9 and 10: the room with one photon map and with the paper's
    maps, from the same photons, their difference image and the RMSE between
    them."""
    s, tmp, out = sizes(ctx), ctx.tmp, ctx.out
    image = ["--width", s["width"], "--height", s["height"]]
    ctx.pmlab_run("trace", "--scene", "room", "--photons", s["photons"], "--out", tmp / "room.pmph",
                  stdout=DEVNULL)
    runs = {}
    for mode in ("single", "topology"):
        ctx.pmlab_run("render", "--scene", "room", "--photons-in", tmp / "room.pmph", "--maps", mode,
                      *image, "--out", tmp / f"fig9_10-{mode}.pfm", "--json",
                      stdout=tmp / f"fig9_10-{mode}.json", stderr=DEVNULL)
        runs[mode] = json.load(open(tmp / f"fig9_10-{mode}.json"))
    # The path-traced reference, cached in the user's cache directory after the first run.
    ctx.pmlab_run("reference", "--scene", "room", "--image", tmp / "fig9_10-reference.pfm", *image,
                  "--paths", s["reference_spp"], stdout=DEVNULL)
    r = fig9_10_images(str(tmp / "fig9_10-single.pfm"), str(tmp / "fig9_10-topology.pfm"),
                       str(out / "fig9_10"), str(tmp / "fig9_10-reference.pfm"))
    rows = []
    for mode in ("single", "topology"):
        j = runs[mode]
        t = j["time_s"]
        rows.append([mode, s["photons"], j["maps"], t["balance"], t["precompute"], t["render"],
                     r["rmse"], r["relative_rmse"], r[f"rmse_{mode}_reference"],
                     r[f"relative_rmse_{mode}_reference"]])
    write_table(str(out / "fig9_10.csv"),
                ["maps_mode", "photons", "maps", "balance_s", "precompute_s", "render_s", "rmse",
                 "relative_rmse", "rmse_reference", "relative_rmse_reference"], rows)

@experiment("paper")
def rebuild(ctx):
    """The paper's animation point: the room's crate moves between frames;
    only its maps are rebuilt, against building all maps again
    (pmlab-pipeline-bench)."""
    photons = sizes(ctx)["photons"]
    ctx.build_target("pmlab-pipeline-bench")
    ctx.run([ctx.binary("pmlab-pipeline-bench"), "--benchmark_filter=^Rebuild/", f"--photons={photons}",
             "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true",
             "--benchmark_format=json"], stdout=ctx.tmp / "rebuild.json", stderr=DEVNULL)
    rows = []
    for r in json.load(open(ctx.tmp / "rebuild.json"))["benchmarks"]:
        if r.get("aggregate_name") != "median":
            continue
        parts = r["run_name"].split("/")  # Rebuild/room/<partial|all>/<index>/...
        rows.append([parts[2], parts[3], photons, int(r["rebuilt"]), r["real_time"] / 1e3,
                     int(r["identical"])])
    write_table(str(ctx.out / "rebuild.csv"),
                ["rebuild", "index", "photons", "maps_rebuilt", "time_median_s", "identical"], rows)

