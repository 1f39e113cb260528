"""The paper's published figures, once: B. D. Larsen, "Optimizing Photon
Mapping Using Multiple Photon Maps for Irradiance Estimates" (WSCG 2003),
Figure 7's table and the scene test (Figure 8), measured on a 1.7 GHz
Pentium 4 with 40-byte photons and a 512 KB L2. The plots overlay them and
the reports quote them; everything else is derived from these."""

MACHINE = "a 1.7 GHz Pentium 4, 2003"
L2_BYTES = 512 << 10  # the Pentium 4's L2
PHOTON_BYTES = 40  # the paper's photon record

# Figure 7's table: 1e6 random photons split into M maps: the total balance
# time (s) and the time of one 500-nearest lookup (us).
MAPS = [1, 10, 100, 1000]
BALANCE_S = [5.05, 3.08, 0.70, 0.55]
LOOKUP_US = [332, 291, 213, 116]
TOTAL_PHOTONS = 1_000_000

# The same table read per map size (N / M photons a map), largest first:
# Figures 5 and 6. The total balance time of 1e6 photons in seconds is the
# time per photon in microseconds.
SIZES = [TOTAL_PHOTONS / m for m in MAPS]
BALANCE_US_PER_PHOTON = BALANCE_S

# The scene test (Figure 8), 50,000 photons: one map against the paper's
# maps, seconds (single, several), and the speed-ups as the paper states
# them.
SCENE_PHOTONS = 50_000
SCENE = {"balance": (0.56, 0.08), "precompute": (13.80, 5.88)}
SCENE_SPEEDUP = {"balance": 7.0, "precompute": 2.35}


def balance_us_per_photon_by_size():
    """{map size (int): balance us per photon}, as Figure 5 reads the table."""
    return {int(s): v for s, v in sorted(zip(SIZES, BALANCE_US_PER_PHOTON))}


def lookup_us_by_size():
    """{map size (int): 500-NN lookup us}, as Figure 6 reads the table."""
    return {int(s): v for s, v in sorted(zip(SIZES, LOOKUP_US))}


def balance_s_by_maps():
    return dict(zip(MAPS, BALANCE_S))


def lookup_us_by_maps():
    return dict(zip(MAPS, LOOKUP_US))


def l2_photons():
    """Photons that fill the paper's L2: 13,107 (the paper's "about 13,000")."""
    return L2_BYTES / PHOTON_BYTES
