"""The cache group's figures."""
from .. import cache as cc
from ..csvio import group, read
from . import figure, plt, save

# cache_knee's panels: (timing, y label, value of a row, bytes per point for
# the cache lines, fitted for a knee, smallest N of the fit as a multiple of k)
PANELS = [("balance", "balance time per photon (ns)",
           lambda r: 1e9 * r["balance_median_s"] / r["points"], lambda spec: cc.BALANCE_ITEM_BYTES,
           False, 0),
          ("balance", "balance per photon per tree level (ns)",
           lambda r: 1e9 * cc.balance_per_level(r), lambda spec: cc.BALANCE_ITEM_BYTES, True, 0),
          ("query", "500-NN lookup time (us)", lambda r: 1e6 * r["query_median_s"],
           cc.record_bytes, True, cc.LOOKUP_MIN_POINTS_PER_K)]


@figure("cache_knee")
def cache_knee(csv, png):
    """cache_knee: balance time per photon, the same per tree level (the n log
    n taken out) and 500-NN time against map size, one curve per record
    layout, the machine's caches drawn at N = cache / bytes per point (dotted,
    the layout's colour) and each fitted curve's knee (pmlab.knee) with its
    90 % interval as a band."""
    rows = read(csv)
    caches = cc.machine_caches(rows[0]) if rows else []
    fig, axes = plt.subplots(1, 3, figsize=(17, 4.6))
    for ax, (timing, ylabel, value, footprint, fit, min_per_k) in zip(axes, PANELS):
        for i, (spec, rs) in enumerate(group(rows, "index").items()):
            colour = f"C{i}"
            pts = sorted((r["points"], value(r)) for r in rs)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", ms=3, color=colour,
                    label=cc.layout_name(spec))
            k = cc.knee_of(pts, min_per_k * rs[0]["k"]) if fit else None
            if k and k["significant"]:
                ax.axvspan(k["lo"], k["hi"], color=colour, alpha=0.12)
                ax.axvline(k["knee"], color=colour, lw=1.2)
            b = footprint(spec)
            for name, size in caches if b else []:
                ax.axvline(size / b, color=colour, ls=":", lw=1)
                if i == 0:
                    ax.text(size / b, 1.0, f" {name}", transform=ax.get_xaxis_transform(),
                            va="top", fontsize=8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("photons in the map")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, title="record", title_fontsize=8)
    axes[0].set_title("balance (caches at N = cache / 16 B items)", fontsize=10)
    axes[1].set_title("balance / log2 N: the n log n taken out", fontsize=10)
    axes[2].set_title(f"lookup (caches at N = cache / record bytes; knee fit from N = "
                      f"{cc.LOOKUP_MIN_POINTS_PER_K} k)", fontsize=10)
    fig.suptitle("cache_knee: solid line = knee, band = its 90 % interval", fontsize=10)
    save(fig, png)


KERNELS = {"balance": ("LL misses per photon", lambda spec: cc.BALANCE_ITEM_BYTES),
           "lookup": ("LL misses per query", cc.record_bytes)}


@figure("cache_sim")
def cache_sim(csv, png):
    """cache_sim: last-level misses under cachegrind against map size, one
    curve per simulated last-level cache, one panel per kernel (balance:
    misses per photon; lookup: per query) and record layout. The dotted lines
    are the simulated sizes at N = cache / bytes per point, in the curve's
    colour; the solid lines are the knees (cache.sim_knee), bands their
    intervals. If the paper's explanation holds, each knee sits near its
    dotted line."""
    rows = read(csv)
    kernels = [k for k in KERNELS if any(r["kernel"] == k for r in rows)]
    specs = list(group(rows, "index"))
    fig, axes = plt.subplots(len(kernels), len(specs), figsize=(4.2 * len(specs), 3.8 * len(kernels)),
                             squeeze=False)
    for ki, kernel in enumerate(kernels):
        ylabel, footprint = KERNELS[kernel]
        for si, spec in enumerate(specs):
            ax = axes[ki][si]
            rs = [r for r in rows if r["kernel"] == kernel and r["index"] == spec]
            for i, (llc, ls) in enumerate(sorted(group(rs, "llc").items())):
                pts = sorted((r["points"], r["ll_misses"]) for r in ls)
                ax.plot([p[0] for p in pts], [max(p[1], 1e-4) for p in pts], marker="o", ms=3,
                        color=f"C{i}", label=f"LL {cc.fmt_bytes(llc)}")
                ax.axvline(llc / footprint(spec), color=f"C{i}", ls=":", lw=1)
                k = cc.sim_knee(kernel, ls)
                if k and k["significant"]:
                    ax.axvspan(k["lo"], k["hi"], color=f"C{i}", alpha=0.12)
                    ax.axvline(k["knee"], color=f"C{i}", lw=1.2)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("photons in the map")
            ax.set_ylabel(ylabel)
            ax.set_title(f"{kernel}, record {cc.layout_name(spec)}", fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
    save(fig, png, dpi=110)


@figure("cache_split")
def cache_split(csv, png):
    """cache_split: 1e6 photons split into M maps (the paper's Figure 7) under
    each simulated last-level cache: LL misses and instructions of the
    balance (per photon) and of the lookup (per query) against M."""
    rows = read(csv)
    kernels = [k for k in ("balance", "lookup") if any(r["kernel"] == k for r in rows)]
    fig, axes = plt.subplots(2, len(kernels), figsize=(5.6 * len(kernels), 7.2), squeeze=False)
    for ki, kernel in enumerate(kernels):
        rs = [r for r in rows if r["kernel"] == kernel]
        unit = "photon" if kernel == "balance" else "query"
        ax = axes[0][ki]
        for i, (llc, ls) in enumerate(sorted(group(rs, "llc").items())):
            pts = sorted((r["maps"], r["ll_misses"]) for r in ls)
            ax.plot([p[0] for p in pts], [max(p[1], 1e-4) for p in pts], marker="o", ms=3,
                    color=f"C{i}", label=f"LL {cc.fmt_bytes(llc)}")
        ax.set_ylabel(f"LL misses per {unit}")
        ax.set_title(f"{kernel}: misses", fontsize=10)
        ax.legend(fontsize=7)
        ax = axes[1][ki]
        pts = sorted({(r["maps"], r["ir"]) for r in rs})
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", ms=3, color="k")
        ax.set_ylabel(f"instructions per {unit}")
        ax.set_title(f"{kernel}: instructions (any cache)", fontsize=10)
        for a in axes[:, ki]:
            a.set_xscale("log")
            a.set_yscale("log")
            a.set_xlabel("maps M (1e6 photons in all)")
            a.grid(True, which="both", alpha=0.3)
    save(fig, png, dpi=110)
