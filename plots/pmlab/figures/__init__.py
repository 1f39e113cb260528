"""The figures: plot functions found by the name of the experiment whose
CSV they draw (@figure(NAME): f(csv_path, png_path)); the driver draws one
after its experiment's sweep when there is one.

  python3 -m pmlab.figures NAME CSV PNG   draws one from a CSV"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

_FIGURES = {}


def figure(name):
    def register(f):
        if name in _FIGURES:
            raise ValueError(f"figure {name} registered twice")
        _FIGURES[name] = f
        return f
    return register


def names():
    return list(_FIGURES)


def plot(name, csv, png):
    """Draws experiment `name`'s figure from csv to png; False when it has none."""
    f = _FIGURES.get(name)
    if f is None:
        return False
    f(str(csv), str(png))
    return True


def save(fig, path, dpi=120):
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m pmlab.figures",
                                 description="Draws an experiment's figure from its CSV.")
    ap.add_argument("name", choices=names(), help="the experiment")
    ap.add_argument("csv")
    ap.add_argument("png")
    a = ap.parse_args(argv)
    plot(a.name, a.csv, a.png)


from . import paper, cache, accuracy, libraries, performance, scale  # noqa: E402,F401  (they register their figures)
