"""The knee finder on synthetic curves whose knee is known: a cost flat to
within noise up to a size, then rising, and a plain power law that has no
knee; and its command line."""
import json
import math
import sys

import numpy as np

from conftest import run
from pmlab import knee


def curve(truth, before, after, noise, seed=7):
    """(points, cost): 17 sizes from 1e3 to 1e7, 4 a decade, the log-log
    slope `before` up to `truth` and `after` beyond, times a relative noise."""
    rng = np.random.default_rng(seed)
    xs, ys = [], []
    for i in range(17):
        n = 10 ** (3 + i / 4)
        x, x0 = math.log10(n), math.log10(truth)
        y = before * (x - 3) + ((after - before) * (x - x0) if x > x0 else 0)
        xs.append(n)
        ys.append(1e-7 * 10 ** y * (1 + noise * (2 * rng.uniform() - 1)))
    return xs, ys


def test_finds_a_known_knee_within_its_interval():
    for truth in (2e4, 3e5):
        k = knee.find_knee(*curve(truth, 0.05, 0.4, 0.03))
        assert k["significant"], k
        assert k["lo"] <= k["knee"] <= k["hi"]
        # Within a quarter decade (the grid's spacing), and the interval is
        # not the whole range.
        assert abs(math.log10(k["knee"]) - math.log10(truth)) < 0.25, k
        assert math.log10(k["hi"] / k["lo"]) < 1.0, k
        assert abs(k["slope_before"] - 0.05) < 0.05, k
        assert abs(k["slope_after"] - 0.4) < 0.05, k


def test_a_power_law_has_none():
    assert not knee.find_knee(*curve(1e5, 0.2, 0.2, 0.03))["significant"]


def test_too_few_points():
    try:
        knee.find_knee([1, 2, 3], [1, 2, 3])
    except ValueError as e:
        assert "at least 6" in str(e)
    else:
        raise AssertionError("no error")


def test_crossing():
    c = knee.crossing([1000, 10000, 100000], [0.1, 0.3, 0.9])
    assert c["lo"] == 10000 and c["hi"] == 100000 and c["significant"]
    assert 10000 < c["knee"] < 100000
    assert knee.crossing([1, 2], [0.1, 0.2]) is None
    assert not knee.crossing([1, 2], [0.6, 0.7])["significant"]


def write_curve(tmp_path, xs, ys):
    p = tmp_path / "curve.csv"
    p.write_text("points,cost_s\n" + "".join(f"{x:.9g},{y:.9g}\n" for x, y in zip(xs, ys)))
    return p


def test_command_line(tmp_path):
    csv = write_curve(tmp_path, *curve(3e5, 0.05, 0.4, 0.03))
    r = run([sys.executable, "-m", "pmlab.knee", csv, "--x", "points", "--y", "cost_s"])
    k = json.loads(r.stdout)
    assert k["significant"]
    assert abs(math.log10(k["knee"]) - math.log10(3e5)) < 0.25


def test_command_line_names_a_missing_column(tmp_path):
    csv = write_curve(tmp_path, *curve(1e5, 0.1, 0.3, 0.0))
    r = run([sys.executable, "-m", "pmlab.knee", csv, "--x", "size", "--y", "cost_s"], check=False)
    assert r.returncode != 0
    assert "no column 'size'" in r.stderr
