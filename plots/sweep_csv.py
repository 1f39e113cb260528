"""Reading the CSV of a pmlab sweep: one dict a row, numbers as floats, empty
cells as None; and the paper's published figures (Larsen 2003, Figure 7's
table and the scene test) that the plots overlay."""
import csv

# 1e6 random photons in M maps (M = 1, 10, 100, 1000): total balance time (s)
# and the time of one 500-nearest lookup (us), Pentium 4 1.7 GHz, 40-byte photons.
PAPER_MAPS = [1, 10, 100, 1000]
PAPER_BALANCE_S = [5.05, 3.08, 0.70, 0.55]
PAPER_LOOKUP_US = [332, 291, 213, 116]
# The same read as per map size (N / M photons a map): Figures 5 and 6.
PAPER_SIZES = [1e6, 1e5, 1e4, 1e3]
PAPER_BALANCE_US_PER_PHOTON = [5.05, 3.08, 0.70, 0.55]
# The scene with 50,000 photons: one map against several (Figure 8).
PAPER_SCENE = {"balance": (0.56, 0.08), "precompute": (13.80, 5.88)}


def number(text):
    if text == "":
        return None
    try:
        return float(text)
    except ValueError:
        return text


def read(path):
    with open(path, newline="") as f:
        return [{k: number(v) for k, v in row.items()} for row in csv.DictReader(f)]


def group(rows, key):
    """Rows by the value of one column, in first-seen order."""
    out = {}
    for r in rows:
        out.setdefault(r[key], []).append(r)
    return out
