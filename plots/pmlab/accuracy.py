"""What the accuracy study's figure and report share: the cost of a frame,
the configurations that have both a time and an error, the Pareto front,
and a configuration's label.

The cost (cost_s) is that of a frame of LOOKUPS irradiance lookups: trace +
partition + balance + precompute + LOOKUPS x (seconds per lookup) / threads,
from the sweep's medians."""

LOOKUPS = 1_000_000  # a one-megapixel frame, one lookup per pixel

# What tells the configurations apart in a table or a legend.
AXES = ["photons", "k", "maps", "alpha", "area", "disc", "precompute", "index", "index_query"]


def cost_s(r):
    build = sum(r[f"{t}_median_s"] or 0 for t in ("trace", "partition", "balance", "precompute"))
    return build + LOOKUPS * r["estimate_median_s"] / max(1.0, r["threads"])


def scored(rows):
    """Rows with an error figure and a cost, each with its cost_s."""
    out = []
    for r in rows:
        if r.get("err_rel_rmse") is not None and r.get("estimate_median_s") is not None:
            out.append(dict(r, cost_s=cost_s(r)))
    return out


def pareto(rows, x="cost_s", y="err_rel_rmse"):
    """The rows no other row beats on both x and y, by x (of rows equal in
    both, the first)."""
    front, best = [], float("inf")
    for r in sorted(rows, key=lambda r: (r[x], r[y])):
        if r[y] < best:
            front.append(r)
            best = r[y]
    return front


def label(r, base=None):
    """The configuration: every axis, or only those that differ from base."""
    parts = []
    for a in AXES:
        v = r.get(a)
        if v is None or (base is not None and base.get(a) == v):
            continue
        if a == "index_query" and v == "none":
            continue
        parts.append(f"{a}={int(v) if isinstance(v, float) and v.is_integer() else v}")
    return ", ".join(parts)
