"""The accuracy group's figure: speed against error for one scene."""
import os

from .. import accuracy as acc
from ..csvio import group, read
from . import figure, plt, save


@figure("accuracy_scenes")
def scene(csv, png):
    """Speed against error for one scene (SCENE.csv of accuracy_scenes): every
    configuration's cost of a frame (pmlab.accuracy.cost_s) against its
    relative RMSE from the path-traced reference, the Pareto front marked."""
    rows = acc.scored(read(csv))
    if not rows:
        raise ValueError(f"{csv}: no row has both a time and an error")
    scene = os.path.splitext(os.path.basename(csv))[0]  # the study's name for it
    fig, ax = plt.subplots(figsize=(8, 5.5))
    markers = {"single": "o", "topology": "s", "auto": "^"}
    for study, rs in group(rows, "study").items():
        for mode, ms in group(rs, "maps").items():
            ax.scatter([r["cost_s"] for r in ms], [100 * r["err_rel_rmse"] for r in ms],
                       marker=markers.get(mode, "x"), s=22, alpha=0.7,
                       label=f"{study} ({mode})")
    front = acc.pareto(rows)
    ax.plot([r["cost_s"] for r in front], [100 * r["err_rel_rmse"] for r in front], "k-",
            lw=1, zorder=0, label="Pareto front")
    ax.scatter([r["cost_s"] for r in front], [100 * r["err_rel_rmse"] for r in front],
               facecolors="none", edgecolors="k", s=80, zorder=3)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"cost of a frame: build + {acc.LOOKUPS:,} lookups (s, this machine)")
    ax.set_ylabel("relative RMSE against the path-traced reference (%)")
    ax.set_title(f"{scene}: speed against error ({len(rows)} configurations)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6, ncol=2, loc="best")
    save(fig, png)
