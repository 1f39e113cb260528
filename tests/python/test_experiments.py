"""The experiments are listed in one place, the files: every name the
driver knows is a TOML file or a registered function, every figure and
report section is named after one, and the driver's help and errors come
from that list."""
import re
import sys
import tomllib

from conftest import ROOT, run
from pmlab import experiments, figures, reports


def all_experiments():
    return experiments.all_experiments()


def test_every_experiment_is_a_toml_file_or_a_registered_function():
    for name, e in all_experiments().items():
        if e.is_sweep:
            assert e.config == ROOT / "experiments" / f"{name}.toml"
            config = tomllib.loads(e.config.read_text())
            assert config["name"] == name and config["group"] == e.group
            assert e.run is None
        else:
            assert callable(e.run) and e.config is None
            assert not (ROOT / "experiments" / f"{name}.toml").exists()
        assert e.doc, f"{name} has no description"


def test_the_groups_and_their_order():
    exps = all_experiments()
    groups = ["paper", "cache", "accuracy", "libraries", "performance", "scale"]
    assert experiments.groups(exps.values()) == groups
    by_group = {g: [e.name for e in experiments.in_group(exps, g)] for g in groups}
    assert by_group == {
        "paper": ["fig3_4", "fig5", "fig6", "fig7", "fig8", "fig9_10", "backends", "threads",
                  "rebuild"],
        "cache": ["cache_knee", "cache_locality", "cache_sim", "cache_split", "cache_split_time",
                  "cache_perf"],
        "accuracy": ["accuracy_scenes", "accuracy_checks"],
        "libraries": ["libraries_exact", "libraries_recall"],
        "performance": ["performance_gather", "performance_lines", "performance_floor"],
        "scale": ["scale_counts", "scale_speedup", "scale_sweep"]}


def test_every_figure_and_section_is_named_after_an_experiment_of_its_group():
    exps = all_experiments()
    for name in figures.names():
        assert name in exps, f"figure {name}: no such experiment"
    for group in reports.groups():
        for name in reports.section_names(group):
            assert name in exps, f"{group} report section {name}: no such experiment"
            assert exps[name].group == group, name
    assert set(reports.groups()) == {e.group for e in exps.values()}


def test_sweep_experiments_without_a_group_are_not_listed():
    # The example configs and the accuracy and libraries studies' own files are not experiments.
    names = all_experiments()
    for path in (ROOT / "experiments").glob("*.toml"):
        config = tomllib.loads(path.read_text())
        assert (path.stem in names) == ("group" in config), path


def driver(*args):
    return run([sys.executable, "-m", "pmlab.run", *args], check=False)


def test_help_lists_every_group_and_experiment():
    r = driver("--help")
    assert r.returncode == 0, r.stderr
    assert "usage: experiments/run" in r.stdout and "--quick" in r.stdout
    for group in ("paper (the default):", "cache:", "accuracy:", "libraries:", "performance:"):
        assert group in r.stdout
    for name in all_experiments():
        assert re.search(rf"^  {name} ", r.stdout, re.M), name


def test_an_unknown_experiment_exits_2_with_the_known_list():
    r = driver("--quick", "nope")
    assert r.returncode == 2
    assert ("experiments/run: unknown experiment 'nope' (known: paper cache accuracy libraries "
            "performance scale fig3_4") in r.stderr
    assert ("accuracy_checks libraries_exact libraries_recall performance_gather "
            "performance_lines performance_floor scale_counts scale_speedup scale_sweep)") in r.stderr
    r = driver("--nope")
    assert r.returncode == 2


def test_the_run_script_is_a_short_front():
    text = (ROOT / "experiments" / "run").read_text()
    assert len(text.splitlines()) < 20
    assert "eval" not in text and "<<" not in text
    assert "python3 -m pmlab.run" in text


def test_one_package_one_csv_reader_no_path_hacks():
    plots = ROOT / "plots"
    assert [p.name for p in plots.iterdir() if p.suffix == ".py"] == []
    assert not list((ROOT / "experiments").glob("*.py"))
    for path in (plots / "pmlab").rglob("*.py"):
        text = path.read_text()
        assert "sys.path" not in text, path
        if path.name != "csvio.py":
            assert "DictReader" not in text and "csv.reader" not in text, path
