"""`mpirun -np N pmlab sweep` (issue 18, item 1): the rows of one process at
N = 1, 2, 3; --resume across a different N; a rank killed mid-sweep loses
and duplicates nothing once resumed; a failing point on rank 1 is named with
its rank. Runs tests/mpirun (oversubscribed, unbound, root allowed) on
PMLAB_BINARY."""
import csv
import io
import os
import signal
import subprocess
import time

import pytest

from conftest import MPIRUN, ROOT


# Deterministic back ends only (FLANN's randomised trees differ run to run).
SMALL = """name = "small"
kind = "index"
repetitions = 1
[fixed]
points = 3000
queries = 50
threads = 1
[build]
index = ["jensen", "nanoflann:leaf=10"]
maps = [1, 4, 16]
[query]
k = [1, 8]
"""

# 30 points of about 0.17 s each here: a kill lands mid-sweep.
SLOW = """name = "slow"
kind = "index"
repetitions = 2
[fixed]
points = 200000
queries = 20000
threads = 1
[build]
index = ["jensen", "nanoflann"]
maps = [1, 2, 4, 8, 16]
[query]
k = [4, 16, 32]
"""

# Cells a rerun changes: times, measured resident memory, date, host, rank.
def varies(column):
    return column.endswith("_s") or column in ("resident_bytes", "date", "host", "rank")


def read_rows(path):
    """The CSV's rows as dicts, after checking every line is whole."""
    text = path.read_text()
    assert text.endswith("\n"), f"{path}: the last row is cut"
    rows = list(csv.DictReader(io.StringIO(text)))
    header = text.splitlines()[0].split(",")
    for r in rows:
        assert None not in r and all(v is not None for v in r.values()), f"{path}: a short row {r}"
        assert len(r) == len(header)
    return rows


def keyed(rows, params):
    """Rows by their parameters, without the cells that vary; no point twice."""
    out = {}
    for r in rows:
        key = tuple(r[c] for c in params)
        assert key not in out, f"point {key} twice"
        out[key] = {c: v for c, v in r.items() if c not in params and not varies(c)}
    return out


def params_of(path):
    """The parameter columns: those before the first timing column."""
    header = path.read_text().splitlines()[0].split(",")
    return header[:next(i for i, c in enumerate(header) if c.endswith("_median_s"))]


def write_config(tmp_path, text, name):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def test_rows_equal_one_process_at_1_2_3_ranks(pmlab_run, mpi, tmp_path):
    config = write_config(tmp_path, SMALL, "small")
    pmlab_run("sweep", config, "--out", tmp_path / "one")
    one = tmp_path / "one" / "small.csv"
    params = params_of(one)
    want = keyed(read_rows(one), params)
    assert len(want) == 12
    for n in (1, 2, 3):
        out = tmp_path / f"n{n}"
        mpi(n, "sweep", config, "--out", out)
        rows = read_rows(out / "small.csv")
        assert keyed(rows, params) == want, f"N = {n}"
        assert {r["rank"] for r in rows} <= {str(r) for r in range(n)}
        assert all(r["host"] for r in rows)
        assert (out / "small.json").read_text() == (tmp_path / "one" / "small.json").read_text()
    # The header is the one-process header.
    assert (tmp_path / "n3" / "small.csv").read_text().splitlines()[0] == \
        one.read_text().splitlines()[0]


def test_dry_run_over_ranks_prints_the_dispatch_once(mpi, pmlab_run, tmp_path):
    config = write_config(tmp_path, SMALL, "small")
    r = mpi(2, "sweep", config, "--out", tmp_path / "d", "--dry-run")
    lines = r.stdout.splitlines()
    assert sum(l.startswith("rank 0: ") for l in lines) == 1
    assert sum(l.startswith("rank 1: ") for l in lines) == 1
    assert sum(" -> rank " in l for l in lines) == 6  # one line per build
    assert not (tmp_path / "d").exists()
    # --ranks 2 previews the same dispatch without a launcher.
    assert pmlab_run("sweep", config, "--out", tmp_path / "d", "--dry-run",
                     "--ranks", "2").stdout == r.stdout


def test_resume_with_another_number_of_ranks(pmlab_run, mpi, tmp_path):
    config = write_config(tmp_path, SMALL, "small")
    pmlab_run("sweep", config, "--out", tmp_path / "one")
    want = keyed(read_rows(tmp_path / "one" / "small.csv"), params_of(tmp_path / "one" / "small.csv"))
    out = tmp_path / "mixed"
    # Half the points (a shard) on 3 ranks, then the rest on 2.
    mpi(3, "sweep", config, "--out", out, "--shard", "1/2")
    assert len(read_rows(out / "small.csv")) == 6
    r = mpi(2, "sweep", config, "--out", out, "--resume", "--json")
    assert '"skipped": 6' in r.stdout and '"run": 6' in r.stdout
    assert keyed(read_rows(out / "small.csv"), params_of(out / "small.csv")) == want


def ranks_of(mpirun_pid):
    """{rank: pid} of the processes under mpirun_pid that an Open MPI launcher started."""
    found = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        pid = int(entry)
        try:
            environ = open(f"/proc/{pid}/environ", "rb").read().split(b"\0")
        except OSError:
            continue
        rank = [e for e in environ if e.startswith(b"OMPI_COMM_WORLD_RANK=")]
        if not rank:
            continue
        # Ours only: a descendant of this mpirun (the machine is shared).
        p = pid
        while p > 1 and p != mpirun_pid:
            try:
                p = int(open(f"/proc/{p}/stat").read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                break
        if p == mpirun_pid:
            found[int(rank[0].split(b"=")[1])] = pid
    return found


def test_killed_rank_then_resume_loses_and_duplicates_nothing(pmlab, pmlab_run, mpi, tmp_path):
    config = write_config(tmp_path, SLOW, "slow")
    out = tmp_path / "killed"
    csv_path = out / "slow.csv"
    proc = subprocess.Popen([str(MPIRUN), "-np", "2", str(pmlab), "sweep", str(config), "--out",
                             str(out)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            if csv_path.exists() and csv_path.read_text().count("\n") >= 4:  # header + 3 rows
                break
            time.sleep(0.05)
        else:
            pytest.fail("the sweep wrote no rows in 30 s")
        pids = ranks_of(proc.pid)
        assert 1 in pids, f"rank 1 not found under mpirun {proc.pid}: {pids}"
        os.kill(pids[1], signal.SIGKILL)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode != 0
    assert "ended by SIGTERM" in err and "in flight, not written" in err, err
    rows = read_rows(csv_path)
    assert 3 <= len(rows) < 30, "the kill did not land mid-sweep"
    params = params_of(csv_path)
    keyed(rows, params)  # no point twice
    mpi(3, "sweep", config, "--out", out, "--resume")
    resumed = read_rows(csv_path)
    assert len(resumed) == 30
    got = keyed(resumed, params)
    # The first rows are kept as they were written.
    assert resumed[:len(rows)] == rows
    pmlab_run("sweep", config, "--out", tmp_path / "one")
    assert got == keyed(read_rows(tmp_path / "one" / "slow.csv"), params)


def test_failing_point_on_rank_1_names_the_point_and_the_rank(mpi, tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 9\n")
    # Equal estimates: build 0 (cornell) goes to rank 0, build 1 (bad.obj) to rank 1.
    config = write_config(tmp_path, f"""name = "fail"
kind = "index"
repetitions = 1
[fixed]
points = 2000
queries = 20
threads = 1
query_data = "surface"
[build]
scene = ["cornell", "{bad}"]
[query]
k = [1, 4]
""", "fail")
    r = mpi(2, "sweep", config, "--out", tmp_path / "f", check=False)
    assert r.returncode == 1, r.stderr
    assert "point 2 (" in r.stderr and "failed on rank 1 (" in r.stderr, r.stderr
    assert "vertex index 9 out of range" in r.stderr
    if (tmp_path / "f" / "fail.csv").exists():
        assert all(row["scene"] == "cornell" for row in read_rows(tmp_path / "f" / "fail.csv"))
