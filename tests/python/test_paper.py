"""The paper's numbers: one table, read three ways, consistent with itself."""
import math

from pmlab import paper


def test_figure7_table_has_a_value_per_map_count():
    assert len(paper.MAPS) == len(paper.BALANCE_S) == len(paper.LOOKUP_US)
    assert paper.MAPS[0] == 1


def test_sizes_are_the_maps_of_one_million_photons():
    assert paper.SIZES == [1e6, 1e5, 1e4, 1e3]
    assert paper.balance_us_per_photon_by_size() == {1000: 0.55, 10000: 0.70, 100000: 3.08,
                                                     1000000: 5.05}
    assert paper.lookup_us_by_size() == {1000: 116, 10000: 213, 100000: 291, 1000000: 332}
    assert paper.balance_s_by_maps()[1000] == 0.55
    assert paper.lookup_us_by_maps()[1] == 332


def test_the_scene_speedups_are_its_times_ratios():
    for stage, (single, several) in paper.SCENE.items():
        stated = paper.SCENE_SPEEDUP[stage]
        assert math.isclose(single / several, stated, rel_tol=0.01), stage


def test_the_l2_holds_about_13000_photons():
    assert paper.l2_photons() == 512 * 1024 / 40
    assert round(paper.l2_photons(), -3) == 13000


def test_the_numbers_are_typed_once():
    # Nowhere else in the package do the table's values appear as literals.
    import pathlib

    root = pathlib.Path(paper.__file__).parent
    for path in root.rglob("*.py"):
        if path.name == "paper.py":
            continue
        text = path.read_text()
        for literal in ("5.05", "3.08", "0.55", "332", "291", "213", "13.80", "5.88", "0.56"):
            assert literal not in text, f"{path}: {literal}"
