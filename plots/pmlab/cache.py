"""What the cache figures and the cache report share: the bytes a layout keeps
per photon, the machine's caches as the sweep rows record them, and the
knees of one CSV's curves."""
import math

from . import knee as kn

# Bytes a k-NN touches per point, by index spec: the record the tree stores
# (the 16-byte record keeps its split axis in a side array, half a byte a
# point; structure-of-arrays positions are three floats), or the caller's
# 12-byte float positions for back ends that reference them.
RECORD_BYTES = {"jensen:record=40": 40, "jensen:record=28": 28, "jensen:record=16": 16.5,
                "jensen:record=soa": 12.5, "jensen": 16.5, "nanoflann": 12}
# The balance moves 16-byte items (position and row) whatever the record:
# its working set per point (jensen.h).
BALANCE_ITEM_BYTES = 16


# The lookup's knees are fitted from N = 20 k up: below, a k-NN query reads
# a large share of the map, and its cost grows with N for that reason alone.
LOOKUP_MIN_POINTS_PER_K = 20


def balance_per_level(row):
    """Seconds of balance per photon per tree level, t / (N log2 N): what is
    left of the balance's cost once its n log n is taken out. Flat while the
    caches serve it, rising where they stop."""
    n = row["points"]
    return row["balance_median_s"] / (n * math.log2(n))


def record_bytes(spec):
    for key in (spec, spec.split(":")[0]):
        if key in RECORD_BYTES:
            return RECORD_BYTES[key]
    return None


def layout_name(spec):
    """'jensen:record=40' -> '40 B', 'jensen:record=soa' -> 'SoA'."""
    if spec.startswith("jensen:record="):
        r = spec.split("=", 1)[1]
        return "SoA" if r == "soa" else f"{r} B"
    return spec


def machine_caches(row):
    """[(name, bytes)] of the caches a sweep row recorded (unknown ones left out)."""
    out = []
    for name, col in (("L1d", "l1d"), ("L2", "l2"), ("L3", "l3")):
        v = row.get(col)
        if isinstance(v, float) and v > 0:
            out.append((name, v))
    return out


def fmt_bytes(b):
    for unit, size in (("M", 1 << 20), ("K", 1 << 10)):
        if b >= size and b % size == 0:
            return f"{int(b // size)}{unit}"
    return f"{b:g}"


def knee_of(points, xmin=0):
    """points: [(x, y)] with y > 0; the knee dict (knee.find_knee) over the
    points at x >= xmin, or None when there are too few."""
    pts = sorted(p for p in points if p[1] and p[1] > 0 and p[0] >= xmin)
    if len(pts) < 6:
        return None
    return kn.find_knee([p[0] for p in pts], [p[1] for p in pts])


def sim_knee(kernel, rows):
    """The knee of a simulated cache's curve (rows of one index and LL size):
    the balance's LL misses per photon by the hinge fit (they rise from the
    compulsory misses, about one a photon); the lookup's where the LL stops
    serving half of the L1's misses (ll_misses / d1_misses crosses 0.5),
    since below that they are about zero."""
    if kernel == "balance":
        return knee_of([(r["points"], r["ll_misses"]) for r in rows])
    return kn.crossing([r["points"] for r in rows],
                       [r["ll_misses"] / r["d1_misses"] if r["d1_misses"] else 0 for r in rows])


def nearest_cache(knee_bytes, caches):
    """The cache whose size is nearest the knee's footprint, in log terms,
    and the ratio footprint / cache."""
    if not caches:
        return None, None
    name, size = min(caches, key=lambda c: abs(math.log(knee_bytes / c[1])))
    return name, knee_bytes / size
