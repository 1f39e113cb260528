#!/usr/bin/python3
"""Figure 5: balance (build) time per point against the map size, per back
end, with the paper's curve scaled to meet jensen at 1e6 points.
Usage: fig5.py fig5.csv fig5.png"""
import sys

import sweep_csv as sc


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    series = {index: [(r["points"], 1e6 * r["balance_median_s"] / r["points"]) for r in rs]
              for index, rs in sc.group(sc.read(sys.argv[1]), "index").items()}
    sc.plot_against_size(series, sc.PAPER_BALANCE_US_PER_PHOTON, "photons in the map",
                         "balance time per photon (us)",
                         "Figure 5: balance cost against map size", sys.argv[2])


if __name__ == "__main__":
    main()
