"""Distributed photon maps (issue 18, item 2): `irradiance` and `render`
with --distributed under tests/mpirun at N = 1, 2, 3 write the bytes of the
one-process run, with and without --precompute, for --maps topology and
auto; --maps single and a missing --distributed are refused at N = 2."""
import json

import pytest

from conftest import run

SCENE = ["--scene", "room", "--photons", "6000", "--min-photons", "200", "--threads", "1"]


@pytest.fixture(scope="module")
def queries(pmlab, tmp_path_factory):
    q = tmp_path_factory.mktemp("queries") / "q.csv"
    run([pmlab, "samples", "--scene", "room", "--n", "300", "--alpha", "30",
         "--edge-dist", "0.05", "--out", q])
    return q


@pytest.mark.parametrize("maps", ["topology", "auto"])
@pytest.mark.parametrize("precompute", [False, True])
def test_irradiance_same_bytes_at_1_2_3_ranks(pmlab, mpi, queries, tmp_path, maps, precompute):
    flags = [*SCENE, "--maps", maps, "--queries", queries] + (["--precompute"] if precompute else [])
    one = tmp_path / "one.csv"
    run([pmlab, "irradiance", *flags, "--out", one])
    want = one.read_bytes()
    assert want.count(b"\n") == 301
    # Without a launcher, --distributed runs the distributed code on one rank.
    alone = tmp_path / "alone.csv"
    run([pmlab, "irradiance", *flags, "--out", alone, "--distributed"])
    assert alone.read_bytes() == want
    for n in (1, 2, 3):
        out = tmp_path / f"d{n}.csv"
        r = mpi(n, "irradiance", *flags, "--out", out, "--distributed", "--json")
        assert out.read_bytes() == want, f"{n} ranks"
        d = json.loads(r.stdout)["distributed"]  # rank 0's only: one JSON object
        assert d["ranks"] == n and len(d["per_rank"]) == n
        ranks = d["per_rank"]
        assert [p["rank"] for p in ranks] == list(range(n))
        assert sum(p["photons_owned"] for p in ranks) == json.loads(r.stdout)["stored"]
        assert sum(p["photons_traced"] for p in ranks) == json.loads(r.stdout)["stored"]
        assert sum(p["maps_owned"] for p in ranks) == json.loads(r.stdout)["maps"]
        if n > 1:
            assert all(p["bytes_sent"] > 0 and p["photons_owned"] > 0 for p in ranks)
            assert d["photons_owned_max_over_mean"] >= 1


@pytest.mark.parametrize("maps", ["topology", "auto"])
@pytest.mark.parametrize("precompute", ["--precompute", "--no-precompute"])
def test_render_same_image_at_1_2_3_ranks(pmlab, mpi, tmp_path, maps, precompute):
    flags = [*SCENE, "--maps", maps, precompute, "--width", "40", "--height", "31",
             "--samples", "1", "--light-samples", "1"]
    one = tmp_path / "one.pfm"
    run([pmlab, "render", *flags, "--out", one])
    want = one.read_bytes()
    for n in (1, 2, 3):
        out = tmp_path / f"d{n}.pfm"
        mpi(n, "render", *flags, "--out", out, "--distributed")
        assert out.read_bytes() == want, f"{n} ranks"


def test_final_gather_png_same_at_2_ranks(pmlab, mpi, tmp_path):
    flags = [*SCENE, "--width", "24", "--height", "17", "--samples", "1", "--final-gather", "3"]
    one, two = tmp_path / "one.png", tmp_path / "two.png"
    run([pmlab, "render", *flags, "--out", one])
    mpi(2, "render", *flags, "--out", two, "--distributed")
    assert two.read_bytes() == one.read_bytes()


def test_photon_file_and_merged_maps_same_at_2_ranks(pmlab, mpi, queries, tmp_path):
    photons = tmp_path / "p.pmph"
    run([pmlab, "trace", "--scene", "room", "--photons", "6000", "--out", photons])
    flags = ["--scene", "room", "--photons-in", photons, "--maps", "merged", "--queries", queries]
    one, two = tmp_path / "one.csv", tmp_path / "two.csv"
    run([pmlab, "irradiance", *flags, "--out", one])
    mpi(2, "irradiance", *flags, "--out", two, "--distributed")
    assert two.read_bytes() == one.read_bytes()


def test_single_map_and_missing_flag_refused_at_2_ranks(mpi, queries, tmp_path):
    out = tmp_path / "out.csv"
    r = mpi(2, "irradiance", *SCENE, "--maps", "single", "--queries", queries, "--out", out,
            "--distributed", check=False)
    assert r.returncode == 2
    assert "--maps single cannot be distributed" in r.stderr
    r = mpi(2, "irradiance", *SCENE, "--queries", queries, "--out", out, check=False)
    assert r.returncode == 2
    assert "add --distributed" in r.stderr
    assert not out.exists()
    r = mpi(2, "render", *SCENE, "--maps", "single", "--out", tmp_path / "x.png",
            "--distributed", check=False)
    assert r.returncode == 2 and "cannot be split by partition" in r.stderr


def test_scene_warnings_printed_once_and_whole_at_2_ranks(pmlab, mpi, queries, tmp_path):
    # Every rank loads the scene; rank 0 alone says what is wrong with it.
    scene = tmp_path / "room.toml"
    scene.write_text('[[mesh]]\nbuiltin = "room"\n[materials.Nope]\nalbedo = 0.5\n')
    flags = ["--scene", scene, *SCENE[2:], "--queries", queries, "--distributed"]
    warning = f"{scene}:3: materials.Nope is not used\n"
    one = run([pmlab, "irradiance", *flags, "--out", tmp_path / "one.csv"])
    assert one.stderr.count(warning) == 1, one.stderr
    r = mpi(2, "irradiance", *flags, "--out", tmp_path / "two.csv")
    assert r.stderr.count("materials.Nope") == 1 and warning in r.stderr, r.stderr
