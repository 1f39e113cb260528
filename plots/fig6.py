#!/usr/bin/python3
"""Figure 6: the time of one 500-nearest lookup against the map size, per back
end, with the paper's curve scaled to meet jensen at 1e6 points.
Usage: fig6.py fig6.csv fig6.png"""
import sys

import sweep_csv as sc


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    series = {index: [(r["points"], 1e6 * r["query_median_s"]) for r in rs]
              for index, rs in sc.group(sc.read(sys.argv[1]), "index").items()}
    sc.plot_against_size(series, sc.PAPER_LOOKUP_US, "photons in the map", "500-NN lookup (us)",
                         "Figure 6: lookup cost against map size", sys.argv[2])


if __name__ == "__main__":
    main()
