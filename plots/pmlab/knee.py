"""The knee of a cost curve: where its log-log slope changes.

Method: a continuous two-segment line (a hinge) is fitted by least squares to
log10(y) against log10(x), y = a + b x + c max(0, x - x0), for every x0 on a
fine grid between the third point and the third from last (each segment keeps
at least three points); the knee is the x0 of least squared error. Its
uncertainty is a residual bootstrap: the fit's residuals are resampled onto
the fitted curve (rescaled by sqrt(n / (n - 4))) and the knee found again,
`boots` times; lo and hi, the 5th and 95th percentiles of those knees, are
an approximate 90 % interval. A knee is `significant` when the
hinge beats one straight line by an F-test at p < 0.01 and the slope rises
or falls by at least `min_change` (a curve that merely bends with noise has
no knee worth naming). at_edge says the best knee is the first or last
allowed, so the true one may lie beyond the data.

A curve that rises from about zero, such as a lookup's last-level misses
once its tree no longer fits, has no straight first segment in log-log
space; for it, crossing() gives the size where a ratio first reaches a
level (interpolated in log x between the two grid points that bracket it,
which are its lo and hi).

Usage: python3 -m pmlab.knee CSV --x COLUMN --y COLUMN [--per COLUMN] [--group COLUMN...]
  prints one JSON object a group: the knee (in x's units), lo, hi, the
  slopes before and after, p and significant. --per divides y by a column
  (e.g. points, for a cost per photon)."""
import argparse
import json
import math
import sys

import numpy as np
from scipy import stats

from . import csvio


class _Hinges:
    """The hinge fits at every x0 of a grid, for any number of y vectors at
    once: the design matrices' pseudo-inverses are computed once."""

    def __init__(self, x, grid):
        ones = np.ones_like(x)
        self.grid = grid
        self.a = np.stack([np.column_stack([ones, x, np.maximum(0.0, x - x0)]) for x0 in grid])
        self.pinv = np.linalg.pinv(self.a)  # (grid, 3, n)

    def best(self, ys):
        """ys: (b, n). Per row: the index of the best x0, its coefficients
        and fitted values."""
        coef = np.einsum("gkn,bn->bgk", self.pinv, ys)
        fitted = np.einsum("gnk,bgk->bgn", self.a, coef)
        sse = np.sum((ys[:, None, :] - fitted) ** 2, axis=2)
        g = np.argmin(sse, axis=1)
        rows = np.arange(len(ys))
        return g, coef[rows, g], fitted[rows, g], sse[rows, g]


def find_knee(xs, ys, boots=400, seed=1, min_change=0.15, steps=200):
    """xs, ys: positive values (at least 6 points). Returns a dict with knee,
    lo, hi (in x's units), slope_before, slope_after, p, significant."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(ys)) and np.all(xs > 0) and np.all(ys > 0)):
        raise ValueError("a knee needs finite positive x and y")
    x, y = np.log10(xs), np.log10(ys)
    order = np.argsort(x)
    x, y = x[order], y[order]
    n = len(x)
    if n < 6:
        raise ValueError(f"a knee needs at least 6 points, got {n}")
    hinges = _Hinges(x, np.linspace(x[2], x[-3], steps))
    g, coef, fitted, sse = (v[0] for v in hinges.best(y[None, :]))
    x0, sse = hinges.grid[g], float(sse)
    line = np.polyfit(x, y, 1)
    sse_line = float(np.sum((y - np.polyval(line, x)) ** 2))
    # F-test of the hinge (4 parameters with x0) against one line (2).
    dof = n - 4
    if sse <= 0:
        p = 0.0
    else:
        f = ((sse_line - sse) / 2) / (sse / dof)
        p = float(stats.f.sf(f, 2, dof))
    rng = np.random.default_rng(seed)
    # Residuals rescaled for the fit's 4 parameters, else the interval is too
    # narrow (a 90 % interval covered a known knee 78 % of the time, 85 %
    # rescaled): an approximate interval still.
    residuals = (y - fitted) * math.sqrt(n / (n - 4))
    yb = fitted + rng.choice(residuals, size=(boots, n), replace=True)
    knees = hinges.grid[hinges.best(yb)[0]]
    lo, hi = np.percentile(knees, [5, 95])
    change = float(coef[2])
    return {
        "knee": 10 ** float(x0),
        "lo": 10 ** float(lo),
        "hi": 10 ** float(hi),
        "slope_before": float(coef[1]),
        "slope_after": float(coef[1] + coef[2]),
        "p": p,
        "significant": bool(p < 0.01 and abs(change) >= min_change),
        "points": n,
        # At the end of the grid x0 may take: the knee may lie beyond it.
        "at_edge": bool(g in (0, len(hinges.grid) - 1)),
    }


def crossing(xs, ratios, level=0.5):
    """The x where ratios (sorted by x) first reach `level`: a dict with knee,
    lo, hi and significant (True: the crossing lies inside the grid), or None
    when they never do; a first point already at the level gives knee = lo =
    hi = that x, not significant (the knee is at or below the grid)."""
    pts = sorted(zip(xs, ratios))
    for i, (x, r) in enumerate(pts):
        if r >= level:
            if i == 0:
                return {"knee": x, "lo": x, "hi": x, "significant": False}
            (x0, r0) = pts[i - 1]
            t = (level - r0) / (r - r0)
            knee = 10 ** (math.log10(x0) + t * (math.log10(x) - math.log10(x0)))
            return {"knee": knee, "lo": x0, "hi": x, "significant": True}
    return None


def main():
    ap = argparse.ArgumentParser(prog="python3 -m pmlab.knee", description=__doc__.split("\n\n")[0])
    ap.add_argument("csv")
    ap.add_argument("--x", required=True)
    ap.add_argument("--y", required=True)
    ap.add_argument("--per")
    ap.add_argument("--group", nargs="*", default=[])
    a = ap.parse_args()
    rows = csvio.read(a.csv, numbers=False)
    for col in [a.x, a.y] + ([a.per] if a.per else []) + a.group:
        if rows and col not in rows[0]:
            sys.exit(f"pmlab.knee: {a.csv}: no column '{col}'")
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r[g] for g in a.group), []).append(r)
    for key, rs in groups.items():
        out = dict(zip(a.group, key))
        try:
            xs = [float(r[a.x]) for r in rs]
            ys = [float(r[a.y]) / (float(r[a.per]) if a.per else 1.0) for r in rs]
            out.update(find_knee(xs, ys))
        except ValueError as e:
            out["error"] = str(e)
        print(json.dumps(out))


if __name__ == "__main__":
    main()
