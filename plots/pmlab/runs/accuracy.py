"""The accuracy group (the speed-against-error study of
experiments/accuracy.toml): per scene, sample points (pmlab samples), their
path-traced reference (pmlab reference, cached in the user's cache
directory), and the study's sweeps scored against it, joined into
results/accuracy/SCENE.csv with a `study` column, and plotted; the bunny's
ears apart; and the test suite's analytic checks and hard cases.

accuracy.toml is not a sweep config: this module expands it into one sweep
config per scene and study. Which of a study's axes go to [build] and which
to [query] is the sweep's own knowledge, from `pmlab sweep --describe --json`."""
import math
import os
import subprocess
import sys

from .. import describe
from ..context import Failed
from ..csvio import read, write_dicts
from ..experiments import experiment
from ..figures import plot
from ..study_files import load, scene_spec, write_sweep_config

DEVNULL = subprocess.DEVNULL


def settings(study, scene=None):
    """{table: {key: value}} of [base], [samples] and [reference], with the
    scene's own table (e.g. [reference.cornell]) over them."""
    out = {}
    for table in ("base", "samples", "reference"):
        values = {k: v for k, v in study[table].items() if not isinstance(v, dict)}
        values.update(study[table].get(scene, {}))
        out[table] = values
    return out


def configs(study, name, scene, reference, out_dir, build_params):
    """Writes OUT_DIR/accuracy_NAME_STUDY.toml for every study (scene: the
    spec pmlab loads, reference: the scene's reference CSV) and returns the
    config names. build_params: the scene kind's build parameters; an axis of
    these goes to [build], any other to [query]."""
    names = []
    for sname, axes in study["study"].items():
        axes = dict(axes)
        fixed = dict(study["base"])
        fixed.update(axes.pop("fixed", {}))
        for key in axes:
            fixed.pop(key, None)
        fixed.update(scene=scene, reference=reference)
        repetitions = fixed.pop("repetitions")
        config = f"accuracy_{name}_{sname}"
        write_sweep_config(os.path.join(out_dir, config + ".toml"), config, "scene", repetitions,
                           f"speed against error on {name}: {sname}", fixed, axes, build_params)
        names.append(config)
    return names


def join(d, name, configs):
    """Joins the sweeps' D/CONFIG.csv into D/NAME.csv with a `study` column
    (the part of CONFIG after its last _), removing them, and moves each
    D/CONFIG.json to D/NAME_STUDY.json."""
    fields, rows = None, []
    for config in configs:
        study = config.rsplit("_", 1)[-1]
        for row in read(os.path.join(d, config + ".csv"), numbers=False):
            if fields is None:
                fields = ["study"] + list(row)
            rows.append(dict(row, study=study))
        os.replace(os.path.join(d, config + ".json"), os.path.join(d, f"{name}_{study}.json"))
    write_dicts(os.path.join(d, name + ".csv"), fields or [], rows)
    for config in configs:
        os.remove(os.path.join(d, config + ".csv"))


@experiment("accuracy")
def accuracy_scenes(ctx):
    """Speed against error per scene: sample points, their path-traced
    reference, and the sweeps of experiments/accuracy.toml scored against it
    (scenes other than the built-ins are experiments/scenes/NAME.toml over
    ../shared/scenes, PMLAB_SHARED overriding; skipped when it is absent)."""
    path = ctx.root / "experiments" / "accuracy.toml"
    study = load(path, ctx.quick)
    build_params = describe.build_params(describe.load(ctx.pmlab), "scene")
    out, tmp = ctx.out, ctx.tmp
    for name in study["scenes"]:
        spec = scene_spec(ctx, name)
        if spec is None:
            continue
        print(f"experiments/run: accuracy on {name}", file=sys.stderr, flush=True)
        s = settings(study, name)
        samples, reference = s["samples"], s["reference"]
        j = ctx.pmlab_json("scene", "--scene", spec, "--json")
        diag = math.dist(j["bbox_min"], j["bbox_max"])
        dist = samples["edge_dist"] * diag
        ctx.pmlab_run("samples", "--scene", spec, "--n", samples["n"], "--alpha", samples["alpha"],
                      "--edge-fraction", samples["edge_fraction"], "--edge-dist", dist,
                      "--out", out / f"{name}_samples.csv", "--json",
                      stdout=tmp / f"{name}_samples.json", stderr=DEVNULL)
        os.replace(tmp / f"{name}_samples.json", out / f"{name}_samples.json")
        ctx.pmlab_run("reference", "--scene", spec, "--queries", out / f"{name}_samples.csv",
                      "--paths", reference["paths"], "--seed", reference["seed"],
                      "--out", out / f"{name}_reference.csv", "--json",
                      stdout=tmp / f"{name}_reference.json")
        os.replace(tmp / f"{name}_reference.json", out / f"{name}_reference.json")
        os.makedirs(tmp / name, exist_ok=True)
        studies = configs(study, name, spec, str(out / f"{name}_reference.csv"), str(tmp / name),
                          build_params)
        for config in studies:
            ctx.sweep(config, config=tmp / name / f"{config}.toml")
        join(str(out), name, studies)
        plot("accuracy_scenes", out / f"{name}.csv", out / f"{name}.png")
        if name in study.get("ears", {}):
            ears(ctx, study, name, spec, dist)


def ears(ctx, study, name, spec, dist):
    """What dropping the precomputed photons' normal costs on thin curved
    parts: sample points on the mesh alone (accuracy.toml's [ears.NAME]: its
    polygons from first_face on, labelled ears above a height, else body),
    their reference, and estimates by pmlab irradiance with and without
    precompute in both modes, scored by pmlab compare per part."""
    part = study["ears"][name]
    s = settings(study, name)
    n, out, tmp = part["points"], ctx.out, ctx.tmp
    ctx.pmlab_run("samples", "--scene", spec, "--n", 20 * n, "--alpha", s["samples"]["alpha"],
                  "--edge-fraction", 0, "--edge-dist", dist, "--out", tmp / "ears_all.csv",
                  stdout=DEVNULL, stderr=DEVNULL)
    rows = [r for r in read(str(tmp / "ears_all.csv"), numbers=False)
            if int(r["face"]) >= part["first_face"]]
    if not rows:
        raise Failed(f"ears: no sample point on polygons {part['first_face']} and up")
    rows = [rows[i * len(rows) // n] for i in range(min(n, len(rows)))]
    for r in rows:
        r["region"] = "ears" if float(r["y"]) > part["above_y"] else "body"
    write_dicts(str(out / f"{name}_ears_samples.csv"), list(rows[0]), rows)
    ctx.pmlab_run("reference", "--scene", spec, "--queries", out / f"{name}_ears_samples.csv",
                  "--paths", s["reference"]["paths"], "--seed", s["reference"]["seed"],
                  "--out", tmp / "ears_reference.csv", "--json", stdout=tmp / "ears_reference.json")
    os.replace(tmp / "ears_reference.json", out / f"{name}_ears_reference.json")
    os.replace(tmp / "ears_reference.csv", out / f"{name}_ears_reference.csv")
    for maps in ("single", "topology"):
        for pre in ("direct", "precompute"):
            ctx.pmlab_run("irradiance", "--scene", spec, "--queries", out / f"{name}_ears_samples.csv",
                          "--photons", s["base"]["photons"], "--maps", maps,
                          *(["--precompute"] if pre == "precompute" else []),
                          "--out", tmp / "ears_e.csv", stdout=DEVNULL)
            ctx.pmlab_run("compare", "--estimate", tmp / "ears_e.csv",
                          "--reference", out / f"{name}_ears_reference.csv", "--json",
                          stdout=tmp / "ears.json", stderr=DEVNULL)
            os.replace(tmp / "ears.json", out / f"{name}_ears_{maps}_{pre}.json")


@experiment("accuracy")
def accuracy_checks(ctx):
    """The analytic checks and the hard cases of the test suite, their
    recorded expectations and outcomes to results/accuracy/checks.json."""
    ctx.run(["cmake", "-S", ".", "-B", ctx.build, "-DPMLAB_TESTS=ON"], stdout=DEVNULL)
    ctx.build_target("pmlab_tests_photon")
    r = ctx.run([ctx.binary("pmlab_tests_photon"), "--gtest_filter=Analytic*:HardCase*",
                 f"--gtest_output=json:{ctx.tmp / 'checks.json'}"],
                stdout=ctx.tmp / "checks.log", stderr=subprocess.STDOUT, check=False)
    if r.returncode != 0:
        print("experiments/run: some checks failed: results/accuracy/checks.json says which",
              file=sys.stderr)
    os.replace(ctx.tmp / "checks.json", ctx.out / "checks.json")
