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


def test_thin_bed_is_pierced_and_pictured(tmp_path):
    """The sweep's machinery on a bed too thin to hold a jet: 0.5 g (two to three layers of
    seeds, top at ~3 mm) under 100 ml/min, 6 ms. The inflow leaves the orifice at 2.1 m/s;
    a 2.1 m/s jet rises (2.1 m/s)^2 / 2g = 0.2 m against gravity alone, and the few layers
    above it cannot stop it, so liquid reaches two diameters above the bed on the axis
    while none has reached the outer half of the floor: classified a jet. Snapshots come as
    text dumps with PNG side views and as VTK."""
    res = poppy_seed.run(Q=100.0, mgrain=0.5, tinject=0.006, tsettle=0.1, ndump=2, workdir=tmp_path)
    # the feed rounds to whole layers of the orifice's 4 columns: within one layer of Q t
    assert abs(res["injected_volume"] - res["q_t"]) <= 4 * (5e-4) ** 3, res
    assert res["regime"] == "jet", res
    assert res["jet_height"] > res["bed_top"] + 2 * 1.1e-3
    assert 0.0 <= res["lifted_fraction"] <= 1.0
    assert len(res["pictures"]) == 2 and all((tmp_path / p).exists() for p in res["pictures"])
    vtk = sorted(tmp_path.glob("cell.dat_[0-9]*.vtk"))
    assert len(vtk) == 2 and "POINTS" in vtk[0].read_text(errors="replace")


def test_dry_bed_holds_a_slow_jet(tmp_path):
    """Hard case: a dry bed being wetted. 4 g of seeds (bed top ~13 mm), 100 ml/min for 3 ms:
    Q t = 5.0e-9 m3, which would stand 6.4 mm high in the orifice's 1 mm column and, in the
    pores (eps ~ 0.4) of that column alone, 16 mm. The bed's drag must spread it: the jet
    height has to stay below the bed top less five seed diameters, ~7.5 mm (measured: 2.9 mm).
    A coupling that drops the drag of grains whose kernel is mostly dry (the old immersion
    ramp, chi = 0 for S < 1/4) let it through: 9.1 mm at 3 ms, 16 mm (above the bed) at 5 ms.
    (A millisecond later the run stops on the acceleration guard: docs/validation.md.)"""
    res = poppy_seed.run(Q=100.0, mgrain=4.0, tinject=0.003, ndump=0, workdir=tmp_path)
    assert res["jet_height"] < res["bed_top"] - 5 * 1.1e-3, res
    assert res["jet_height"] > 0.0, res      # liquid did enter
    assert abs(res["injected_volume"] - res["q_t"]) <= 4 * (5e-4) ** 3, res
