"""The figures and the reports on small real outputs of pmlab: each figure
writes its PNG, each report its sections for the outputs that are there."""
import json
import sys

import pytest

from conftest import ROOT, have_valgrind, is_png, run, sweep
from pmlab import bench, figures, reports
from pmlab.figures.paper import fig9_10_images
from pmlab.runs import accuracy as study


def test_index_figures_from_a_sweep(pmlab, tmp_path):
    d = str(tmp_path)
    # fig5 and fig6 read points x index; fig7 maps x index x spread.
    sweep(pmlab, d, "fig5", 'name = "fig5"\nkind = "index"\nrepetitions = 1\n[fixed]\nqueries = 20\n'
          'k = 5\n[build]\nindex = ["jensen", "nanoflann"]\npoints = [1000, 4000]\n')
    sweep(pmlab, d, "fig7", 'name = "fig7"\nkind = "index"\nrepetitions = 1\n[fixed]\npoints = 4000\n'
          'queries = 20\nk = 5\n[build]\nindex = ["jensen"]\nmaps = [1, 10]\n[query]\n'
          'spread = ["all", "one"]\n')
    for name, csv in (("fig5", "fig5"), ("fig6", "fig5"), ("fig7", "fig7")):
        assert figures.plot(name, tmp_path / f"{csv}.csv", tmp_path / f"{name}.png")
        assert is_png(tmp_path / f"{name}.png"), name
    # From the command line too; without arguments it says how to call it and fails.
    r = run([sys.executable, "-m", "pmlab.figures", "fig7", tmp_path / "fig7.csv", tmp_path / "cli.png"])
    assert is_png(tmp_path / "cli.png")
    r = run([sys.executable, "-m", "pmlab.figures"], check=False)
    assert r.returncode != 0 and "usage" in r.stderr
    assert not figures.plot("threads", tmp_path / "fig7.csv", tmp_path / "none.png")  # it has none


def test_scene_figures_and_the_paper_report(pmlab, pmlab_run, tmp_path):
    d = str(tmp_path)
    sweep(pmlab, d, "fig8", 'name = "fig8"\nkind = "scene"\nrepetitions = 1\n[fixed]\nphotons = 5000\n'
          'precompute = true\nqueries = 50\n[build]\nscene = ["cornell"]\n'
          'maps = ["single", "topology"]\nindex = ["jensen"]\nthreads = [1]\n')
    assert figures.plot("fig8", tmp_path / "fig8.csv", tmp_path / "fig8.png")
    assert is_png(tmp_path / "fig8.png")
    for mode in ("single", "topology"):
        pmlab_run("render", "--scene", "cornell", "--photons", "5000", "--maps", mode, "--width", "16",
                  "--height", "12", "--out", tmp_path / f"{mode}.pfm")
    pmlab_run("reference", "--scene", "cornell", "--image", tmp_path / "reference.pfm", "--width", "16",
              "--height", "12", "--paths", "4", "--no-cache")
    r = fig9_10_images(str(tmp_path / "single.pfm"), str(tmp_path / "topology.pfm"),
                       str(tmp_path / "fig9_10"), str(tmp_path / "reference.pfm"))
    assert r["rmse"] >= 0 and "relative_rmse_topology_reference" in r
    for part in ("single", "topology", "difference", "reference"):
        assert is_png(tmp_path / f"fig9_10-{part}.png"), part
    # The report writes a section for each experiment whose CSV is there.
    reports.write("paper", d)
    report = (tmp_path / "report.md").read_text()
    assert report.startswith("# pmlab: the paper's experiments on this machine")
    assert "## Figure 8" in report and "## Figure 7" not in report
    assert "Machine: " in report


def test_the_paper_report_from_the_drivers_own_csvs(tmp_path):
    (tmp_path / "fig3_4.csv").write_text("alpha,maps,largest_map_polygons\n1,40,1\n30,12,8\n")
    (tmp_path / "rebuild.csv").write_text(
        "rebuild,index,photons,maps_rebuilt,time_median_s,identical\n"
        "partial,jensen,20000,3,0.001,1\nall,jensen,20000,43,0.004,1\n")
    (tmp_path / "fig9_10.csv").write_text(
        "maps_mode,photons,maps,balance_s,precompute_s,render_s,rmse,relative_rmse,rmse_reference,"
        "relative_rmse_reference\nsingle,20000,1,0.01,0.1,0.2,0.002,0.03,0.01,0.2\n"
        "topology,20000,43,0.005,0.05,0.2,0.002,0.03,0.012,0.22\n")
    reports.write("paper", str(tmp_path))
    report = (tmp_path / "report.md").read_text()
    for part in ("## Figures 3 and 4", "| 30 | 12 | 8 |", "![alpha 30](fig3_4-partitions-alpha30.png)",
                 "## Figures 9 and 10", "| topology (43) | 0.005 | 0.05 | 0.2 |",
                 "The claim holds here: the images agree within 3.0 % RMSE",
                 "## Rebuilding only what moved", "| partial | 3 | 1 |",
                 "The partial rebuild is 4.0 x faster"):
        assert part in report, part
    assert report.index("## Figures 3 and 4") < report.index("## Figures 9 and 10") < \
        report.index("## Rebuilding")


def test_cache_figures_and_the_report(pmlab, pmlab_run, tmp_path):
    d = str(tmp_path)
    sweep(pmlab, d, "cache_knee", 'name = "cache_knee"\nkind = "index"\nrepetitions = 1\n[fixed]\n'
          'threads = 1\nqueries = 20\nk = 20\n[build]\nindex = ["jensen:record=40", '
          '"jensen:record=soa"]\npoints = [500, 1000, 2000, 4000, 8000, 16000]\n')
    sweep(pmlab, d, "cache_locality", 'name = "cache_locality"\nkind = "index"\nrepetitions = 1\n'
          '[fixed]\nthreads = 1\nqueries = 20\nk = 20\n[build]\nindex = ["nanoflann"]\n'
          'payload = ["40"]\nlocality = ["input", "tree"]\npoints = [2000]\n')
    sim = have_valgrind()
    if sim:
        sweep(pmlab, d, "cache_sim", 'name = "cache_sim"\nkind = "cachesim"\n[fixed]\nqueries = 10\n'
              'k = 10\n[build]\nkernel = ["balance", "lookup"]\nindex = ["jensen:record=40"]\n'
              'llc = [262144, 1048576]\npoints = [500, 1000, 2000, 4000, 8000, 16000]\n')
        sweep(pmlab, d, "cache_split", 'name = "cache_split"\nkind = "cachesim"\n[fixed]\n'
              'points = 4000\nqueries = 10\nk = 10\n[build]\nkernel = ["balance", "lookup"]\n'
              'llc = [262144]\nmaps = [1, 10]\n')
    for name in ("cache_knee", "cache_sim", "cache_split"):
        if name != "cache_knee" and not sim:
            continue
        assert figures.plot(name, tmp_path / f"{name}.csv", tmp_path / f"{name}.png")
        assert is_png(tmp_path / f"{name}.png"), name
    (tmp_path / "machine.json").write_text(pmlab_run("info", "--json").stdout)
    reports.write("cache", d)
    report = (tmp_path / "report.md").read_text()
    for part in ("## The machine", "| L1d |", "## cache_knee", "knee x bytes / cache",
                 "## cache_locality", "input / tree"):
        assert part in report, part
    assert ("## cache_sim" in report) == sim
    assert ("## cache_split" in report) == sim


def test_google_benchmark_json(tmp_path):
    runs = []
    for index in ("jensen", "nanoflann"):
        for n in (1000, 10000, 1000000):
            for name in (f"Build/{index}/n:{n}", f"Query/{index}/n:{n}/k:500"):
                runs.append({"run_name": name, "run_type": "aggregate", "aggregate_name": "median",
                             "real_time": n / 10 + 100, "time_unit": "us"})
    for maps in (1, 10, 100):
        for name in (f"Split/jensen/maps:{maps}/total:100000",
                     f"SplitQuery/jensen/maps:{maps}/total:100000/k:500"):
            runs.append({"run_name": name, "real_time": 1000 / maps, "time_unit": "us"})
    (tmp_path / "bench.json").write_text(json.dumps({"benchmarks": runs}))
    bench.main([str(tmp_path / "bench.json"), str(tmp_path / "bench")])
    for fig in ("fig5", "fig6", "fig7"):
        assert is_png(tmp_path / f"bench-{fig}.png"), fig
    # A JSON without those runs is an error.
    (tmp_path / "empty.json").write_text('{"benchmarks": []}')
    r = run([sys.executable, "-m", "pmlab.bench", tmp_path / "empty.json", tmp_path / "none"],
            check=False)
    assert r.returncode != 0 and "no Build/" in r.stderr


def test_the_accuracy_pipeline(pmlab, pmlab_run, tmp_path, description):
    """The accuracy group's pipeline on cornell at toy sizes, as
    experiments/run runs it: sample points, their reference, the sweeps of
    accuracy.toml (--quick), joined, plotted and reported."""
    d = tmp_path
    samples, ref = d / "cornell_samples.csv", d / "cornell_reference.csv"
    pmlab_run("samples", "--scene", "cornell", "--n", "60", "--alpha", "30", "--edge-dist", "20",
              "--out", samples)
    r = pmlab_run("reference", "--scene", "cornell", "--queries", samples, "--paths", "64",
                  "--no-cache", "--out", ref, "--json")
    (d / "cornell_reference.json").write_text(r.stdout)
    plan = study.load(ROOT / "experiments" / "accuracy.toml", quick=True)
    names = study.configs(plan, "cornell", "cornell", str(ref), str(d),
                          study.describe.build_params(description, "scene"))
    assert "accuracy_cornell_grid" in names
    for name in names:
        pmlab_run("sweep", d / f"{name}.toml", "--out", d)
    study.join(str(d), "cornell", names)
    assert not (d / "accuracy_cornell_grid.csv").exists()  # joined into cornell.csv
    assert (d / "cornell_grid.json").exists()
    assert figures.plot("accuracy_scenes", d / "cornell.csv", d / "cornell.png")
    assert is_png(d / "cornell.png")
    reports.write("accuracy", str(d))
    report = (d / "report.md").read_text()
    for part in ("## Answers", "**3. Does auto", "## cornell", "Pareto-optimal",
                 "lit points with se < 1 %", "### Area methods and merged maps",
                 "**6. With the surface area", "- **cornell**: "):
        assert part in report, part
    assert "## Analytic checks" not in report  # no checks.json here


@pytest.mark.parametrize("quick", [False, True], ids=["full", "quick"])
def test_the_accuracy_configs_dry_run(pmlab_run, tmp_path, live_description, quick):
    """Every config the study writes, for a built-in scene, is one pmlab
    runs, its axes in the tables pmlab's own roles say."""
    plan = study.load(ROOT / "experiments" / "accuracy.toml", quick=quick)
    ref = tmp_path / "ref.csv"
    ref.write_text("x\n")  # a dry run does not read it
    names = study.configs(plan, "room", "room", str(ref), str(tmp_path),
                          study.describe.build_params(live_description, "scene"))
    for name in names:
        pmlab_run("sweep", tmp_path / f"{name}.toml", "--dry-run")


def test_the_cache_report_calls_the_split_faster_only_beyond_noise(pmlab, tmp_path):
    """The timed split goes through pmlab stats (runs.cache.split_time_stats),
    and the report's sentence follows its verdict."""
    from pmlab.context import Context
    from pmlab.reports import cache as report
    from pmlab.runs import cache as runs

    out, tmp = tmp_path / "out", tmp_path / "tmp"
    out.mkdir()
    tmp.mkdir()
    sweep(pmlab, str(out), "cache_split_time",
          'name = "cache_split_time"\nkind = "index"\nrepetitions = 5\n[fixed]\n'
          'index = "jensen:record=40"\npoints = 20000\nthreads = 1\nqueries = 200\nk = 50\n'
          '[build]\nmaps = [100, 1]\n')
    ctx = Context(ROOT, pmlab.parent, False, tmp)
    ctx.out = out
    runs.split_time_stats(ctx)
    j = json.loads((out / report.SPLIT_STATS).read_text())
    assert j["baseline"] == "1"  # the smallest M, though not the first in the file
    stats = report.split_time_stats(str(out))
    assert set(stats) == {(100.0, "balance"), (100.0, "query")}
    for c in stats.values():
        assert c["n_a"] == c["n_b"] == 5
        assert c["verdict"] in ("faster", "slower", "same within noise")

    # The sentence for each verdict (a comparison as pmlab stats writes it).
    def v(verdict, ratio=0.5, low=0.4, high=0.6, p=0.008):
        return {"verdict": verdict, "ratio": ratio, "ratio_low": low, "ratio_high": high, "p": p}
    assert report.share_text(2.0, 1.5, v("faster")).startswith("2.00 x faster and runs 1.50 x")
    assert "p = 0.008: faster)" in report.share_text(2.0, 1.5, v("faster"))
    noisy = report.share_text(1.1, 1.5, v("same within noise", 0.9, 0.7, 1.2, 0.4))
    assert noisy.startswith("no faster beyond noise (1.10 x by the medians)"), noisy
    assert "same within noise" in noisy
    few = report.share_text(2.0, 1.5, v("too few repetitions (n < 5)", 0.5, 0.3, 0.7, 0.1))
    assert few.startswith("2.00 x as fast by the medians, no verdict") and "too few" in few
    assert "not tested against the repetitions' noise" in report.share_text(2.0, 1.5)
    # Without the CSV, a stale stats file is removed.
    (out / "cache_split_time.csv").unlink()
    runs.split_time_stats(ctx)
    assert not (out / report.SPLIT_STATS).exists()
