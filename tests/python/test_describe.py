"""pmlab sweep --describe --json: the roles the Python side takes from it."""
import json
import stat

import pytest

from pmlab import describe


def test_the_scene_kinds_build_parameters(description):
    assert describe.build_params(description, "scene") == {
        "repetitions", "scene", "photons", "seed", "maps", "alpha", "seams", "min_photons",
        "merge_below", "index", "threads"}
    roles = describe.roles(description, "scene")
    assert roles["k"] == "query" and roles["precompute"] == "query"


def test_every_kind_has_its_parameters(description):
    assert describe.kinds(description) == ["index", "scene", "cachesim"]
    assert describe.roles(description, "cachesim")["k"] == "build"  # every cachesim parameter
    assert describe.params(description, "index")["points"]["default"] == 100000


def test_common_parameters_apply_to_every_kind():
    d = describe.parse(json.dumps({"kinds": [{"name": "x", "params": [
        {"name": "a", "type": "int", "default": 1, "role": "query", "doc": ""}]}],
        "common": [{"name": "repetitions", "type": "int", "default": 3, "role": "build",
                    "doc": ""}]}))
    assert describe.roles(d, "x") == {"repetitions": "build", "a": "query"}


def test_an_unknown_kind_names_the_kinds(description):
    with pytest.raises(KeyError, match="index, scene, cachesim"):
        describe.params(description, "nope")


def test_a_malformed_description_is_refused():
    with pytest.raises(ValueError):
        describe.parse("{}")
    with pytest.raises(ValueError, match="role"):
        describe.parse(json.dumps({"kinds": [{"name": "x", "params": [{"name": "a",
                                                                          "role": "both"}]}]}))


def test_load_runs_the_binary(tmp_path, description):
    (tmp_path / "describe.json").write_text(json.dumps(description))
    fake = tmp_path / "pmlab"
    fake.write_text("#!/bin/sh\n[ \"$*\" = 'sweep --describe --json' ] || exit 2\n"
                    f"cat '{tmp_path / 'describe.json'}'\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    assert describe.load(fake) == description
    bad = tmp_path / "bad"
    bad.write_text("#!/bin/sh\necho 'no --describe' >&2\nexit 109\n")
    bad.chmod(bad.stat().st_mode | stat.S_IEXEC)
    with pytest.raises(describe.DescribeError, match="exit 109"):
        describe.load(bad)


def test_the_fixture_matches_pmlab(live_description, description):
    """The recorded description still says what pmlab says (names, types'
    roles and defaults), so tests that use it test what runs."""
    for kind in describe.kinds(description):
        live, recorded = describe.params(live_description, kind), describe.params(description, kind)
        assert set(live) == set(recorded), kind
        for name, p in recorded.items():
            assert live[name]["role"] == p["role"], (kind, name)
            assert live[name]["default"] == p["default"], (kind, name)
