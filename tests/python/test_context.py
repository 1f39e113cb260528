"""A sweep as the driver runs it: sharded across processes, its CSVs joined
by pmlab sweep --join in point order, its config and figure beside it."""
import pathlib

from pmlab import csvio
from pmlab.context import Context, Failed

CONFIG = ('name = "shards"\nkind = "index"\nrepetitions = 1\n[fixed]\nqueries = 5\nk = 3\n'
          '[build]\nindex = ["brute", "jensen"]\npoints = [100, 200, 300]\n')
DETERMINISTIC = ["index", "points", "maps", "k", "queries", "memory_bytes"]


def run(pmlab, tmp_path, shards):
    out, tmp = tmp_path / f"out{shards}", tmp_path / f"tmp{shards}"
    out.mkdir()
    tmp.mkdir()
    config = tmp_path / "shards.toml"
    config.write_text(CONFIG)
    ctx = Context(pathlib.Path.cwd(), pmlab.parent, False, tmp)
    ctx.out = out
    ctx.sweep("shards", config=config, shards=shards)
    assert sorted(p.name for p in out.iterdir()) == ["shards.csv", "shards.json"]
    return [{k: r[k] for k in DETERMINISTIC} for r in csvio.read(str(out / "shards.csv"))]


def test_shards_join_in_point_order(pmlab, tmp_path):
    one = run(pmlab, tmp_path, 1)
    three = run(pmlab, tmp_path, 3)
    assert len(one) == 6
    # Shard i holds points i, i + 3; joined, the rows are as one process wrote them.
    assert three == one


def test_a_failing_sweep_stops_the_run(pmlab, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\nkind = "index"\n[build]\nnope = [1]\n')
    ctx = Context(pathlib.Path.cwd(), pmlab.parent, False, tmp_path)
    ctx.out = tmp_path
    try:
        ctx.sweep("bad", config=bad)
    except Failed as e:
        assert e.code == 2 and "bad" in str(e)
    else:
        raise AssertionError("no failure")
