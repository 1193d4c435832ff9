"""The poppy-seed cell (issue: SPH-DEM part 2, section 3): the CI span."""
import poppy_seed


def test_quick_cell_on_one_and_two_ranks(tmp_path):
    """0.5 g of seeds settled dry, 20 ms at 100 ml/min: the injected liquid (in the cell plus
    what left through the top) is Q t within 1% (issue), no seed leaves, nothing is NaN; on
    2 ranks too. The dry bed is a DEM packing, chaotic in round-off, so 2 ranks settle a
    slightly different bed; the porosity at the orifice, hence the feed's phase, differs, and
    the fed volumes agree to within the same 1% of Q t (measured +0.72% and +0.25%)."""
    a = poppy_seed.quick(ranks=1, workdir=tmp_path / "np1")
    assert a["passed"], a
    b = poppy_seed.quick(ranks=2, workdir=tmp_path / "np2")
    assert b["passed"], b
    assert abs(a["fed_volume"] - b["fed_volume"]) <= 0.01 * a["q_t"]
    assert a["seeds"] == b["seeds"]
