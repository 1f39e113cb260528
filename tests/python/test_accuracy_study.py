"""accuracy.toml expanded into sweep configs: [quick], the scene's own
settings, and each axis in the table the sweep's roles say."""
import tomllib

from conftest import ROOT
from pmlab import describe
from pmlab.runs import accuracy as study

PATH = ROOT / "experiments" / "accuracy.toml"


def test_quick_merges_over_the_study():
    full, quick = study.load(PATH, False), study.load(PATH, True)
    assert quick["base"]["photons"] < full["base"]["photons"]
    assert quick["base"]["k"] == full["base"]["k"]  # not in [quick]: kept
    assert quick["study"]["grid"]["maps"] == full["study"]["grid"]["maps"]
    assert quick["ears"]["bunny"]["points"] < full["ears"]["bunny"]["points"]
    assert quick["ears"]["bunny"]["first_face"] == full["ears"]["bunny"]["first_face"]


def test_settings_take_the_scenes_own_values():
    s = study.settings(study.load(PATH, False), "cornell")
    assert s["reference"]["paths"] == 300000 and s["reference"]["seed"] == 1
    assert study.settings(study.load(PATH, False), "terrain")["reference"]["paths"] == 131072
    assert "cornell" not in s["reference"]


def test_configs_put_build_axes_in_build(tmp_path, description):
    plan = study.load(PATH, True)
    names = study.configs(plan, "room", "room", "results/accuracy/room_reference.csv",
                          str(tmp_path), describe.build_params(description, "scene"))
    assert names == [f"accuracy_room_{s}" for s in plan["study"]]
    grid = tomllib.loads((tmp_path / "accuracy_room_grid.toml").read_text())
    assert grid["name"] == "accuracy_room_grid" and grid["kind"] == "scene"
    assert grid["repetitions"] == plan["base"]["repetitions"]
    assert grid["build"] == {"photons": [10000, 40000], "maps": ["single", "topology", "auto"]}
    assert grid["query"] == {"k": [50, 200]}
    assert grid["fixed"]["scene"] == "room"
    assert grid["fixed"]["reference"] == "results/accuracy/room_reference.csv"
    assert "photons" not in grid["fixed"] and "repetitions" not in grid["fixed"]
    disc = tomllib.loads((tmp_path / "accuracy_room_disc.toml").read_text())
    assert disc["fixed"]["maps"] == "single" and "build" not in disc  # [study.disc.fixed]
    checks = tomllib.loads((tmp_path / "accuracy_room_checks.toml").read_text())
    assert checks["fixed"]["index"] == "flann-kdtree:trees=4" and checks["fixed"]["brute_check"]


def test_join_adds_the_study_column(tmp_path):
    for config, rows in (("accuracy_x_grid", "1,2\n3,4\n"), ("accuracy_x_alpha", "5,6\n")):
        (tmp_path / f"{config}.csv").write_text("a,b\n" + rows)
        (tmp_path / f"{config}.json").write_text("{}")
    study.join(str(tmp_path), "x", ["accuracy_x_grid", "accuracy_x_alpha"])
    assert (tmp_path / "x.csv").read_bytes() == b"study,a,b\r\ngrid,1,2\r\ngrid,3,4\r\nalpha,5,6\r\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.csv", "x_alpha.json", "x_grid.json"]


def test_scenes_over_shared_are_written_with_its_path(tmp_path, monkeypatch):
    from pmlab.context import Context

    ctx = Context(ROOT, "build", True, tmp_path)
    ctx.out = tmp_path / "out"
    ctx.out.mkdir()
    assert study.scene_spec(ctx, "cornell") == "cornell"  # a built-in
    monkeypatch.setenv("PMLAB_SHARED", str(tmp_path / "absent"))
    assert study.scene_spec(ctx, "bunny") is None
    (tmp_path / "shared" / "scenes").mkdir(parents=True)
    monkeypatch.setenv("PMLAB_SHARED", str(tmp_path / "shared"))
    spec = study.scene_spec(ctx, "bunny")
    assert spec == str(ctx.out / "scenes" / "bunny.toml")
    text = (ctx.out / "scenes" / "bunny.toml").read_text()
    assert "@SHARED@" not in text and f"{tmp_path}/shared/scenes/stanford-bunny" in text
    assert (ctx.out / "scenes" / "box.obj").exists() and (ctx.out / "scenes" / "box.mtl").exists()
