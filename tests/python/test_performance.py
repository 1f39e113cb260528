"""The performance group: E* and the Select parsing give known answers, the
study names what exists, and the whole runner, on the shipped study's quick
form at a few thousand points, writes the CSVs, time_vs_k.png and a report
whose tables hold a row per back end and k (no timing is asserted)."""
import copy
import json
import math
import re

import pytest

from conftest import ROOT, binary_path, have_valgrind, is_png, run
from pmlab import bench, experiments, reports
from pmlab import performance as perf
from pmlab.runs import performance as runner
from pmlab.study_files import load


def test_fbf_expected_count():
    assert perf.fbf_expected(1) == pytest.approx(8)
    assert perf.fbf_expected(8) == pytest.approx(27)
    assert perf.fbf_expected(500) == pytest.approx(713.8, abs=0.1)
    assert perf.rounded_e(713.8, 500) == 714
    assert perf.rounded_e(3.2, 5) == 5  # never below k


def test_select_runs_take_the_median_and_refuse_errors(tmp_path):
    def b(name, t, **kw):
        return dict({"name": name, "run_name": name, "run_type": "iteration", "real_time": t,
                     "time_unit": "us"}, **kw)
    name = "Select/heap/n:1000/k:10/E:31"
    runs = [b(name, 9.0), b(name, 1.0),
            dict(b(name, 2.0), name=name + "_median", run_type="aggregate",
                 aggregate_name="median"),
            dict(b(name, 5.0), name=name + "_mean", run_type="aggregate", aggregate_name="mean"),
            b("Select/buffer/n:1000/k:10/E:31", 0.5), b("Query/jensen/n:1000/k:10", 3.0)]
    (tmp_path / "b.json").write_text(json.dumps({"benchmarks": runs}))
    assert bench.select_runs(tmp_path / "b.json") == [
        ("heap", 1000, 10, 31, pytest.approx(2e-6)), ("buffer", 1000, 10, 31, pytest.approx(5e-7))]
    runs.append(dict(b("Select/heap/n:1000/k:10/E:5", 0.0), error_occurred=True,
                     error_message="Select needs 1 <= k <= E <= n"))
    (tmp_path / "bad.json").write_text(json.dumps({"benchmarks": runs}))
    with pytest.raises(ValueError, match="E:5: Select needs"):
        bench.select_runs(tmp_path / "bad.json")


def test_the_study_asks_for_what_the_report_promises(pmlab):
    listing = json.loads(run([pmlab, "knn", "--list", "--json"]).stdout)["backends"]
    exact = {b["name"] for b in listing if b["exact"]}
    full = load(runner.PATH, False)
    assert {"jensen", "nanoflann"} <= set(full["index"])
    assert all(s in exact or s == "bucketkd" for s in full["index"]), full["index"]
    assert full["repetitions"] >= 5 and full["floor"]["repetitions"] >= 5
    assert {10, 50, 200, 500} <= set(full["uniform"]["k"])
    assert full["uniform"]["points"] == full["photons"]["points"] == 1000000
    assert full["photons"]["scenes"] == ["cornell", "room"]
    assert full["photons"]["k"] == 200 and full["photons"]["radius_cap"] == "estimate"
    quick = load(runner.PATH, True)
    assert quick["uniform"]["points"] < full["uniform"]["points"]
    assert len(quick["uniform"]["k"]) < len(full["uniform"]["k"])


def test_pmlab_bench_refuses_a_bad_select_pair():
    bench_bin = binary_path().parent / "pmlab-bench"
    if not bench_bin.exists():
        pytest.skip(f"{bench_bin} is absent")
    r = run([bench_bin, "--select=50:10"], check=False)
    assert r.returncode == 2
    assert "--select=50:10: expected K:E with 1 <= K <= E" in r.stderr


def table_rows(report, heading):
    """The first table's rows after `## heading`, as lists of cells."""
    text = report.split(f"## {heading}\n", 1)[1].split("\n## ", 1)[0]
    lines = [ln for ln in text.splitlines() if ln.startswith("|")]
    header = [c.strip() for c in lines[0].strip("|").split("|")]
    return header, [[c.strip() for c in ln.strip("|").split("|")] for ln in lines[2:]]


def test_the_runner_writes_the_report_and_its_figure(tmp_path, monkeypatch, pmlab):
    from pmlab.context import Context

    build = binary_path().parent
    for b in ("pmlab-bench", "pmlab-cache-kernel"):
        if not (build / b).exists():
            pytest.skip(f"{build / b} is absent")
    # The shipped quick form, at a few thousand points.
    study = load(runner.PATH, True)
    study["queries"], study["repetitions"] = 40, 2
    study["uniform"]["points"] = study["photons"]["points"] = 3000
    study["lines"]["queries"] = 10
    study["floor"].update(repetitions=2, min_time=0.001)
    monkeypatch.setattr(runner, "load", lambda path, quick: copy.deepcopy(study))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    ctx = Context(ROOT, build, True, tmp_path / "tmp")
    ctx.tmp.mkdir()
    ctx.out = tmp_path / "out"
    ctx.out.mkdir()
    monkeypatch.setattr(ctx, "build_target", lambda target: None)  # built by the suite's build

    listing = json.loads(run([pmlab, "knn", "--list", "--json"]).stdout)["backends"]
    specs = [s for s in study["index"] if s in {b["name"] for b in listing}]
    names = ["performance_gather", "performance_floor"]
    if have_valgrind():
        names.insert(1, "performance_lines")
    for e in experiments.in_group(experiments.all_experiments(), "performance"):
        if e.name in names:
            e.run(ctx)
    experiments.prepare_report(ctx, "performance")
    reports.write("performance", str(ctx.out))

    assert is_png(ctx.out / "time_vs_k.png")
    report = (ctx.out / "report.md").read_text()
    ks = study["uniform"]["k"]
    header, rows = table_rows(report, "uniform-3k")
    col = {c: i for i, c in enumerate(header)}
    assert sorted((r[0], int(r[1])) for r in rows) == sorted((s, k) for s in specs for k in ks)
    for r in rows:
        for c in ("time (us)", "points examined", "/ E*", "floor: heap (us)",
                  "floor: buffer (us)", "floor: bucketkd (us)", "floor at E* (us)",
                  "time / floor"):
            assert re.fullmatch(r"[0-9.e+]+", r[col[c]]), (c, r)
        if r[0] == "jensen":
            assert r[col["/ jensen"]] == "1" and r[col["nodes"]] != "–"
        if have_valgrind():
            assert float(r[col["D1 misses"]]) > 0 and float(r[col["D1 refs"]]) > 0, r
    for scene in study["photons"]["scenes"]:
        header, rows = table_rows(report, f"{scene}-photons-3k")
        assert sorted(r[0] for r in rows) == sorted(specs)
        assert {int(r[1]) for r in rows} == {study["photons"]["k"]}
        assert "D1 misses" not in header  # the cache kernel draws uniform points only
    assert "radius cap estimate" in report and "## What the rows say" in report

    # Every row's floor was measured at its own E and at E*, every way.
    from pmlab.csvio import read
    floors = {(r["how"], int(r["k"]), int(r["E"])) for r in read(str(ctx.out /
                                                                  "performance_floor.csv"))}
    for r in perf.rows(str(ctx.out)):
        for how in ("heap", "buffer", "bucketkd"):
            assert (how, r["k"], perf.rounded_e(r["examined"], r["k"])) in floors
            assert (how, r["k"], perf.rounded_e(perf.fbf_expected(r["k"]), r["k"])) in floors
        assert r["examined"] > 0 and not math.isnan(r["time_s"])
