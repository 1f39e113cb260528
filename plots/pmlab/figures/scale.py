"""The scale group's figure: scale_counts.png, three panels against the
rank count N at each scene's largest photon count: bytes exchanged per rank
(mean), the photons owned by the fullest rank over the mean, and the
largest rank's peak memory."""
import os

from .. import scale
from . import figure, plt, save


@figure("scale_counts")
def scale_counts(csv, png):
    summaries = scale.runs(scale.count_rows(os.path.dirname(str(csv)) or "."))
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.6))
    for i, scene in enumerate(sorted({s["scene"] for s in summaries.values()})):
        top = max(s["photons"] for s in summaries.values() if s["scene"] == scene)
        ss = sorted((s for s in summaries.values() if s["scene"] == scene and s["photons"] == top),
                    key=lambda s: s["ranks"])
        n = [s["ranks"] for s in ss]
        style = dict(marker="o", ms=4, color=f"C{i % 10}", label=f"{scene} ({s_label(ss)})")
        axes[0].plot(n, [s["exchanged_mean"] / 2 ** 20 for s in ss], **style)
        axes[1].plot(n, [s["balance"] or 1 for s in ss], **style)
        axes[2].plot(n, [s["rss_max"] / 2 ** 20 for s in ss], **style)
    for ax, label in zip(axes, ["exchanged per rank, mean (MiB)", "photons owned: max / mean",
                                "largest rank's peak RSS (MiB)"]):
        ax.set_xscale("log", base=2)
        ax.set_xlabel("ranks N")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[1].ticklabel_format(axis="y", useOffset=False)
    axes[1].set_ylim(bottom=1)
    axes[0].legend(fontsize=7)
    fig.suptitle("pmlab irradiance --distributed: counts against N", fontsize=10)
    save(fig, png)


def s_label(ss):
    return f"{ss[0]['stored']:.2g} photons" if ss else ""
