"""The libraries study: its file names only what exists, its pure parts
give known answers, and the whole runner, on a study of a few thousand
points, writes the CSV, the comparisons, the figures and a report whose
sentences come from them."""
import json
import math

import pytest

from conftest import ROOT, binary_path, is_png, run
from pmlab import libraries as lib
from pmlab import reports
from pmlab.runs import libraries as runner
from pmlab.study_files import load

PATH = ROOT / "experiments" / "libraries.toml"


def test_pareto_front_keeps_what_nothing_beats():
    pts = [(0.5, 100.0), (0.9, 50.0), (0.8, 40.0), (0.99, 10.0), (0.7, 120.0)]
    assert lib.pareto(pts) == [(0.99, 10.0), (0.9, 50.0), (0.7, 120.0)]
    assert lib.pareto([]) == []


def test_kendall_tau_of_orders():
    assert lib.kendall_tau(["a", "b", "c"], ["a", "b", "c"]) == 1.0
    assert lib.kendall_tau(["a", "b", "c"], ["c", "b", "a"]) == -1.0
    assert math.isclose(lib.kendall_tau(["a", "b", "c"], ["b", "a", "c"]), 1 / 3)
    assert lib.kendall_tau(["a"], ["a"]) == 1.0


def test_the_study_names_only_back_ends_and_parameters_that_exist(pmlab):
    listing = json.loads(run([pmlab, "knn", "--list", "--json"]).stdout)["backends"]
    build = {b["name"]: {p["key"] for p in b["build"]} for b in listing}
    query = {b["name"]: {p["key"] for p in b["query"]} for b in listing}
    exact = {b["name"] for b in listing if b["exact"]}
    for quick in (False, True):
        study = load(PATH, quick)
        for spec in study["exact"]["index"]:
            assert spec in exact, spec
        for b, specs in runner.tuning_specs(study).items():
            for spec in specs:
                assert spec.split(":")[1].split("=")[0] in build[b], spec
        for b, knobs in study["recall"].items():
            if isinstance(knobs, dict):
                (key, _), = knobs["query"].items()
                assert key in query[b], (b, key)
    quick = load(PATH, True)
    assert quick["points"] == 100000 and quick["repetitions"] >= 5  # pmlab stats' minimum


def test_the_runner_writes_the_study_and_its_report(tmp_path, monkeypatch, pmlab):
    from pmlab.context import Context

    study = tmp_path / "libraries.toml"
    study.write_text('''repetitions = 5
queries = 40
threads = [1, 2]
k = [4, 16]
radius_cap = ["max_dist", "estimate"]
[[data]]
name = "uniform"
points = 4000
[[data]]
name = "cornell-photons"
scene = "cornell"
points = 4000
[[data]]
name = "bunny-photons"
scene = "bunny"
fallback = "terrain"
points = 4000
[exact]
index = ["jensen", "nanoflann", "grid", "ann"]
[tuning]
k = 8
repetitions = 5
nanoflann = { leaf = [2, 10] }
grid = { cell = [0.7, 3] }
[recall]
k = [8]
[recall.flann-kdtree]
build = ["flann-kdtree:trees=2"]
query = { checks = [8, 64] }
''')
    monkeypatch.setattr(runner, "PATH", study)
    monkeypatch.setenv("PMLAB_SHARED", str(tmp_path / "absent"))  # terrain stands in
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    ctx = Context(ROOT, binary_path().parent, False, tmp_path / "tmp")
    ctx.tmp.mkdir()
    ctx.out = tmp_path / "out"
    ctx.out.mkdir()
    runner.libraries_exact(ctx)
    runner.libraries_recall(ctx)

    from pmlab.csvio import read
    rows = read(str(ctx.out / "libraries_exact.csv")) + read(str(ctx.out / "libraries_recall.csv"))
    assert {r["data_set"] for r in rows} == {"uniform-4k", "cornell-photons-4k",
                                            "terrain-photons-4k"}
    assert {r["part"] for r in rows} == {"tuning", "exact", "recall"}
    tuned = json.loads((ctx.out / "libraries_tuned.json").read_text())
    assert set(tuned["tuning"]) == {"nanoflann", "grid"}
    for spec in tuned["tuned"]:  # only settings that are not the default
        assert spec not in ("nanoflann:leaf=10", "grid:cell=0.7"), spec
    exact = [r for r in rows if r["part"] == "exact"]
    assert len(exact) == 3 * (4 + len(tuned["tuned"])) * 2 * 2 * 2
    for r in exact:
        assert r["recall"] is None
        assert (r["radius"] is None) == (r["radius_cap"] == "max_dist")
        assert r["serialized"] == (1 if r["index"].startswith("ann") and r["threads"] == 2 else 0)
    assert all(0 <= r["recall"] <= 1 for r in rows if r["part"] == "recall")

    comparisons = json.loads((ctx.out / "libraries_stats.json").read_text())
    verdicts = {c["verdict"] for c in comparisons}
    assert verdicts <= {"faster", "slower", "same within noise"}, verdicts
    assert {tuple(c["key"][:3]) for c in comparisons} >= {("uniform-4k", "jensen", "grid"),
                                                         ("uniform-4k", "grid", "jensen")}
    for name in ("libraries_exact", "libraries_recall"):
        assert is_png(ctx.out / f"{name}.png"), name

    reports.write("libraries", str(ctx.out))
    report = (ctx.out / "report.md").read_text()
    for part in ("# pmlab: index libraries", "## The data sets", "## Headline: 16-NN",
                 "## The ranking per workload", "## Where the ranking changes",
                 "## Build time, memory", "## Two threads", "### Tuning",
                 "## Approximate searches", "terrain-photons-4k", "ANN 1.1.2"):
        assert part in report, part
    assert "serialized" in report


@pytest.mark.parametrize("bad", ["fallback", "none"])
def test_an_absent_scene_falls_back_or_is_skipped(tmp_path, monkeypatch, bad):
    from pmlab.context import Context

    monkeypatch.setenv("PMLAB_SHARED", str(tmp_path / "absent"))
    ctx = Context(ROOT, "build", True, tmp_path)
    ctx.out = tmp_path
    data = {"name": "bunny-photons", "scene": "bunny", "points": 1000}
    if bad == "fallback":
        data["fallback"] = "terrain"
    sets = runner.data_sets(ctx, {"data": [{"name": "uniform", "points": 2000000}, data]})
    names = [name for name, _ in sets]
    assert names == (["uniform-2M", "terrain-photons-1k"] if bad == "fallback" else ["uniform-2M"])
