"""The paper group's figures: Figures 5 to 8 from their sweeps' CSVs, with
the paper's published values overlaid, and Figures 9 and 10's images."""
import numpy as np

from .. import paper
from ..csvio import group, read
from ..pfm import read_pfm, srgb
from . import figure, plt, save


def plot_against_size(series, published, xlabel, ylabel, title, path):
    """series: {back end: [(size, value)]}, log-log, with the paper's values at
    paper.SIZES scaled to meet jensen at the largest size both have (the shape
    is what compares across 20 years of hardware)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    anchor = None
    for index, pts in series.items():
        pts = sorted(pts)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", ms=3, label=index)
        shared = [p for p in pts if p[0] in paper.SIZES]  # the largest size both have
        if str(index).startswith("jensen") and shared:
            anchor = (shared[-1][0], shared[-1][1] / published[paper.SIZES.index(shared[-1][0])])
    if anchor:
        ax.plot(paper.SIZES, [anchor[1] * v for v in published], "k--", marker="s", ms=4,
                label=f"paper (scaled to jensen at {anchor[0]:.0e})")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, path)


@figure("fig5")
def fig5(csv, png):
    """Figure 5: balance (build) time per point against the map size, per back
    end, with the paper's curve scaled to meet jensen at 1e6 points."""
    series = {index: [(r["points"], 1e6 * r["balance_median_s"] / r["points"]) for r in rs]
              for index, rs in group(read(csv), "index").items()}
    plot_against_size(series, paper.BALANCE_US_PER_PHOTON, "photons in the map",
                      "balance time per photon (us)", "Figure 5: balance cost against map size", png)


@figure("fig6")
def fig6(csv, png):
    """Figure 6: the time of one 500-nearest lookup against the map size, per
    back end, with the paper's curve scaled to meet jensen at 1e6 points."""
    series = {index: [(r["points"], 1e6 * r["query_median_s"]) for r in rs]
              for index, rs in group(read(csv), "index").items()}
    plot_against_size(series, paper.LOOKUP_US, "photons in the map", "500-NN lookup (us)",
                      "Figure 6: lookup cost against map size", png)


def ratio_axes(bal, look):
    """The paper's Figure 7 ratios to M = 1 on a balance and a lookup axis."""
    b0, q0 = paper.BALANCE_S[0], paper.LOOKUP_US[0]
    bal.plot(paper.MAPS, [v / b0 for v in paper.BALANCE_S], "k--", marker="s", label="paper")
    look.plot(paper.MAPS, [v / q0 for v in paper.LOOKUP_US], "k--", marker="s", label="paper")


@figure("fig7")
def fig7(csv, png):
    """Figure 7: 1e6 points split into M maps: total balance time and 500-NN
    lookup time as ratios to M = 1, per back end, queries spread over all
    maps (solid) and all in one map (dotted), with the paper's ratios (black
    dashed)."""
    rows = read(csv)
    fig, (bal, look) = plt.subplots(1, 2, figsize=(10, 4.2))
    for index, rs in group(rows, "index").items():
        for spread, style in (("all", "-"), ("one", ":")):
            s = sorted((r for r in rs if r["spread"] == spread), key=lambda r: r["maps"])
            if not s:
                continue
            x = [r["maps"] for r in s]
            if spread == "all":
                b0 = s[0]["balance_median_s"]
                bal.plot(x, [r["balance_median_s"] / b0 for r in s], marker="o", ms=3, label=index)
            q0 = s[0]["query_median_s"]
            look.plot(x, [r["query_median_s"] / q0 for r in s], style, marker="o", ms=3,
                      label=f"{index} ({spread})")
    ratio_axes(bal, look)
    points = rows[0]["points"] if rows else 0
    for ax, what in ((bal, "total balance time"), (look, "500-NN lookup time")):
        ax.set_xscale("log")
        ax.set_xlabel(f"maps M ({points:.3g} points in all)")
        ax.set_ylabel(f"{what} / its value at M = 1")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    bal.set_title("Figure 7: balance")
    look.set_title("Figure 7: lookup")
    save(fig, png)


@figure("fig8")
def fig8(csv, png):
    """Figure 8: a scene with 50,000 photons, one map against the paper's
    maps: balance and precompute times per back end and thread count, with
    the paper's ratios in the titles."""
    rows = read(csv)
    scenes = list(group(rows, "scene"))
    fig, axes = plt.subplots(len(scenes), 2, figsize=(10, 3.6 * len(scenes)), squeeze=False)
    for row, scene in zip(axes, scenes):
        rs = [r for r in rows if r["scene"] == scene]
        labels = sorted({(r["index"], int(r["threads"])) for r in rs})
        for ax, stage in zip(row, ("balance", "precompute")):
            for k, mode in enumerate(("single", "topology")):
                y = []
                for index, threads in labels:
                    m = [r for r in rs if r["index"] == index and int(r["threads"]) == threads
                         and r["maps"] == mode]
                    y.append(1e3 * m[0][f"{stage}_median_s"] if m else 0)
                ax.bar([i + 0.4 * k for i in range(len(labels))], y, width=0.4, label=mode)
            ax.set_xticks([i + 0.2 for i in range(len(labels))])
            ax.set_xticklabels([f"{i}\n{t} thr" for i, t in labels], fontsize=7)
            ax.set_ylabel(f"{stage} (ms)")
            single, several = paper.SCENE[stage]
            ax.set_title(f"{scene}: {stage} (paper: single / several = {single / several:.1f})",
                         fontsize=9)
            ax.legend(fontsize=8)
    save(fig, png)


def fig9_10_images(single_pfm, topology_pfm, prefix, reference_pfm=None):
    """The paper's Figures 9 and 10: a scene rendered with one photon map and
    with several, and their difference. Writes PREFIX-single.png,
    -topology.png, -difference.png (|a - b| scaled so that the largest
    difference is white) and returns the RMSE, the mean pixel value and the
    RMSE relative to it; given a path-traced reference (pmlab reference
    --image), also -reference.png and each image's RMSE against it (the
    reference's own noise adds the same to both MSEs)."""
    single, topology = read_pfm(single_pfm), read_pfm(topology_pfm)
    if single.shape != topology.shape:
        raise ValueError("fig9_10: the images differ in size")
    diff = np.abs(single - topology)
    rmse = float(np.sqrt(np.mean((single - topology) ** 2)))
    mean = float(np.mean(topology))
    plt.imsave(prefix + "-single.png", srgb(single))
    plt.imsave(prefix + "-topology.png", srgb(topology))
    peak = float(diff.max()) or 1.0
    plt.imsave(prefix + "-difference.png", srgb(diff / peak))
    out = {"rmse": rmse, "mean": mean, "relative_rmse": rmse / mean if mean else None,
           "max_difference": float(diff.max())}
    if reference_pfm is not None:
        reference = read_pfm(reference_pfm)
        if reference.shape != single.shape:
            raise ValueError("fig9_10: the reference differs in size")
        plt.imsave(prefix + "-reference.png", srgb(reference))
        ref_mean = float(np.mean(reference))
        for name, image in (("single", single), ("topology", topology)):
            e = float(np.sqrt(np.mean((image - reference) ** 2)))
            out[f"rmse_{name}_reference"] = e
            out[f"relative_rmse_{name}_reference"] = e / ref_mean if ref_mean else None
    return out
