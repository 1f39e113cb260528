"""Every shipped sweep config dry-runs through pmlab, as it is and with
--quick, so a stale key fails here; and --quick makes the grid that its
[quick] tables describe: a key of [quick.X] leaves [fixed], [build] and
[query] and is set in [X] (in place when X had it, else after X's keys); a
top-level key of [quick] replaces the top-level one."""
import tomllib

import pytest

from conftest import ROOT

CONFIGS = sorted(p for p in (ROOT / "experiments").glob("*.toml")
                 if "kind" in tomllib.loads(p.read_text()))


def test_there_are_configs():
    names = {p.stem for p in CONFIGS}
    assert {"fig5", "fig7", "cache_sim", "example_scene"} <= names
    assert "accuracy" not in names  # the study's own file, not a sweep config


@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: p.stem)
@pytest.mark.parametrize("quick", [False, True], ids=["full", "quick"])
def test_dry_run(pmlab_run, config, quick):
    r = pmlab_run("sweep", config, "--dry-run", *(["--quick"] if quick else []))
    assert r.stdout.startswith("0: "), r.stdout[:200]


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return repr(v)


def quick_oracle(config):
    """The config with its [quick] applied, as TOML text (the semantics above)."""
    config = dict(config)
    quick = config.pop("quick", {})
    for table in ("", "fixed", "build", "query"):
        keys = {k: v for k, v in quick.items() if not isinstance(v, dict)} if table == "" \
            else quick.get(table, {})
        target = config if table == "" else config.setdefault(table, {})
        for key, v in keys.items():
            for other in ("fixed", "build", "query"):
                if other != table and key in config.get(other, {}):
                    del config[other][key]
            target[key] = v
    lines = [f"{k} = {toml_value(v)}" for k, v in config.items() if not isinstance(v, dict)]
    for table in ("fixed", "build", "query"):
        if config.get(table):
            lines += [f"[{table}]"] + [f"{k} = {toml_value(v)}" for k, v in config[table].items()]
    return "\n".join(lines) + "\n"


QUICK = [p for p in CONFIGS if "quick" in tomllib.loads(p.read_text())]


@pytest.mark.parametrize("config", QUICK, ids=lambda p: p.stem)
def test_quick_is_the_documented_merge(pmlab_run, config, tmp_path):
    expected = tmp_path / config.name
    expected.write_text(quick_oracle(tomllib.loads(config.read_text())))
    full = pmlab_run("sweep", config, "--dry-run").stdout
    quick = pmlab_run("sweep", config, "--dry-run", "--quick").stdout
    assert quick == pmlab_run("sweep", expected, "--dry-run").stdout
    assert quick != full


def test_every_experiment_has_quick_sizes():
    for p in CONFIGS:
        config = tomllib.loads(p.read_text())
        if "group" in config:
            assert "quick" in config, f"{p.name}: no [quick] for experiments/run --quick"


def test_a_stale_quick_key_fails_without_quick_too(pmlab_run, tmp_path):
    p = tmp_path / "stale.toml"
    p.write_text('name = "stale"\nkind = "index"\n[build]\npoints = [10, 20]\n'
                 "[quick.build]\npointz = [10]\n")
    for extra in ([], ["--quick"]):
        r = pmlab_run("sweep", p, "--dry-run", *extra, check=False)
        assert r.returncode == 2, r.stderr
        assert "pointz" in r.stderr
