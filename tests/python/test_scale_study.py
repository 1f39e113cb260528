"""experiments/run scale's experiments on a tiny study: real pmlab runs at
1 and 2 ranks, the fallback scene when ../shared is absent, and the report
from what they wrote."""
from conftest import ROOT
from pmlab import reports, scale
from pmlab.context import Context
from pmlab.csvio import read
from pmlab.runs import scale as runs

STUDY = """scenes = ["room", "fireplace"]
fallback = "terrain"
ranks = [1, 2]
photons = [2000, 8000]
maps = "topology"
alpha = 30
k = 20
queries = 40
node_memory_gib = [64]
[speedup]
scene = "room"
photons = 4000
repetitions = 1
"""


def test_scale_counts_speedup_and_the_report(pmlab, tmp_path, monkeypatch):
    study = tmp_path / "scale.toml"
    study.write_text(STUDY)
    monkeypatch.setattr(runs, "PATH", study)
    monkeypatch.setattr(scale, "PATH", study)
    monkeypatch.setenv("PMLAB_SHARED", str(tmp_path / "absent"))
    ctx = Context(ROOT, pmlab.resolve().parent, False, tmp_path / "tmp")
    ctx.out = tmp_path / "out"
    ctx.out.mkdir()
    runs.scale_counts(ctx)
    runs.scale_speedup(ctx)

    rows = read(str(ctx.out / "scale_counts.csv"))
    assert {r["scene"] for r in rows} == {"room", "terrain"}  # terrain for the absent fireplace
    assert all("fireplace" in r["note"] for r in rows if r["scene"] == "terrain")
    runs_seen = {}
    for r in rows:
        runs_seen.setdefault((r["scene"], r["photons"], r["ranks"]), []).append(r)
    assert len(runs_seen) == 2 * 2 * 2
    for (scene, photons, ranks), rs in runs_seen.items():
        assert sorted(int(r["rank"]) for r in rs) == list(range(int(ranks))), (scene, photons, ranks)
        # Every stored photon is owned by exactly one rank and traced by one.
        assert sum(r["photons_owned"] for r in rs) == rs[0]["stored"]
        assert sum(r["photons_traced"] for r in rs) == rs[0]["stored"]
        assert sum(r["maps_owned"] for r in rs) == rs[0]["maps"]
        assert (ranks == 1) == all(r["bytes_sent"] == 0 for r in rs)
    speed = read(str(ctx.out / "scale_speedup.csv"))
    assert sorted(r["ranks"] for r in speed) == [1, 2]

    reports.write("scale", str(ctx.out))
    report = (ctx.out / "report.md").read_text()
    assert report.startswith("# pmlab: photon maps distributed by partition")
    assert "terrain stands in for fireplace (../shared is absent)" in report
    for heading in ("## Exchange, balance and memory against N", "## Photons that would fit on N nodes",
                    "## Speed-up of 2 ranks"):
        assert heading in report
    assert "## Sweep throughput" not in report  # scale_sweep did not run
