"""Reading the CSV of a pmlab sweep: one dict a row, numbers as floats, empty
cells as None; the paper's published figures (Larsen 2003, Figure 7's table
and the scene test) that the plots overlay; and the plot against map size
that Figures 5 and 6 share."""
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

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


def plot_against_size(series, paper, xlabel, ylabel, title, path):
    """series: {back end: [(size, value)]}, log-log, with the paper's values at
    PAPER_SIZES scaled to meet jensen at the largest size both have (the shape
    is what compares across 20 years of hardware)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    anchor = None
    for index, pts in series.items():
        pts = sorted(pts)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", ms=3, label=index)
        shared = [p for p in pts if p[0] in PAPER_SIZES]  # the largest size both have
        if str(index).startswith("jensen") and shared:
            anchor = (shared[-1][0], shared[-1][1] / paper[PAPER_SIZES.index(shared[-1][0])])
    if anchor:
        ax.plot(PAPER_SIZES, [anchor[1] * v for v in paper], "k--", marker="s", ms=4,
                label=f"paper (scaled to jensen at {anchor[0]:.0e})")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
