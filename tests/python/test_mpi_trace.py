"""pmlab trace --distributed under tests/mpirun: the --out file of N = 1, 2, 3
ranks is the one-process file byte for byte (but for the header's tracing
time), wherever the stop lands: in the first, a middle or the last rank's
piece of the probe round, or in a later round; and the per-rank report adds
up to the run's counts."""
import json

import pytest

from conftest import run

SCENE = "cornell"
BATCH = "64"  # the probe round: 4 batches a rank, 256 paths (~270 photons here)
# The photon file's f64 tracing time (photon_file.h, LAYOUT): a timing field.
TIME_FIELD = slice(104, 112)


def trace_args(photons, seed, out):
    return ["trace", "--scene", SCENE, "--photons", str(photons), "--seed", str(seed), "--batch",
            BATCH, "--out", out]


def untimed(path):
    data = bytearray(path.read_bytes())
    data[TIME_FIELD] = bytes(TIME_FIELD.stop - TIME_FIELD.start)
    return bytes(data)


@pytest.fixture(scope="module")
def one_process(pmlab, tmp_path_factory):
    """The one-process file of (photons, seed), traced once."""
    files = {}
    directory = tmp_path_factory.mktemp("one")

    def get(photons, seed):
        if (photons, seed) not in files:
            out = directory / f"{photons}-{seed}.pmph"
            run([pmlab, *trace_args(photons, seed, out)])
            files[photons, seed] = out
        return files[photons, seed]

    return get


def distributed(mpi, ranks, photons, seed, out):
    r = mpi(ranks, *trace_args(photons, seed, out), "--distributed", "--json", "--threads", "1")
    return json.loads(r.stdout)


@pytest.mark.parametrize("ranks", [1, 2, 3])
@pytest.mark.parametrize("photons,seed", [(1, 1), (7, 2), (100, 1), (400, 3), (700, 1),
                                          (5000, 4)])
def test_out_file_equals_the_one_process_file(mpi, one_process, tmp_path, ranks,
                                              photons, seed):
    out = tmp_path / "d.pmph"
    j = distributed(mpi, ranks, photons, seed, out)
    one = one_process(photons, seed)
    assert untimed(out) == untimed(one)
    d = j["distributed"]
    assert d["ranks"] == ranks and [r["rank"] for r in d["per_rank"]] == list(range(ranks))
    assert sum(r["photons_traced"] for r in d["per_rank"]) == j["stored"]
    assert sum(r["paths_traced"] for r in d["per_rank"]) == j["emitted"]
    assert j["stored"] >= photons
    assert all(r["peak_rss_bytes"] > 0 for r in d["per_rank"])
    if ranks > 1:
        assert all(r["bytes_sent"] > 0 for r in d["per_rank"])


def test_the_stop_lands_in_every_ranks_piece(mpi, tmp_path):
    """At 3 ranks, counts inside the probe round end in rank 0's, 1's and 2's
    piece (the last rank holding photons), so the cases above cover each."""
    last = []
    for photons in (100, 400, 700):
        j = distributed(mpi, 3, photons, 1, tmp_path / f"{photons}.pmph")
        last.append(max(r["rank"] for r in j["distributed"]["per_rank"] if r["photons_traced"] > 0))
    assert last == [0, 1, 2]


def test_without_a_launcher_distributed_is_one_rank(pmlab_run, one_process, tmp_path):
    out = tmp_path / "d.pmph"
    r = pmlab_run(*trace_args(700, 1, out), "--distributed", "--json")
    assert untimed(out) == untimed(one_process(700, 1))
    j = json.loads(r.stdout)
    d = j["distributed"]
    assert d["ranks"] == 1 and d["per_rank"][0]["photons_traced"] == j["stored"]


def test_several_ranks_without_distributed_are_refused(mpi, tmp_path):
    out = tmp_path / "d.pmph"
    r = mpi(2, *trace_args(10, 1, out), check=False)
    assert r.returncode == 2
    assert "--distributed" in r.stderr
    assert not out.exists()


def test_photons_in_with_distributed_is_refused(pmlab_run, one_process):
    r = pmlab_run("trace", "--scene", SCENE, "--photons-in", one_process(7, 2), "--distributed",
                  check=False)
    assert r.returncode == 2
    assert "--photons-in" in r.stderr
