"""The poppy-seed cell (issue: SPH-DEM part 2, section 3): the CI span."""
import math
import re

import numpy as np
import pytest

import poppy_seed


@pytest.mark.long  # started first (conftest.py)
def test_quick_cell_on_one_and_two_ranks(tmp_path):
    """0.5 g of seeds settled dry, 20 ms at 100 ml/min: the injected liquid (in the cell plus
    what left through the top) is Q t within 1% (issue), no seed leaves, nothing is NaN; on
    2 ranks too. The dry bed is a DEM packing, chaotic in round-off, so 2 ranks settle a
    slightly different bed; the porosity at the orifice, hence the feed's phase, differs, and
    the fed volumes agree to within the same 1% of Q t (measured +0.72% and +0.25% with the
    lattice feed; -0.03% on 1 rank with the orifice's speed). The fed volume steps by whole
    layers, 0.9-1.5% of Q t at 20 ms, so two runs' end values differ by the phase of that
    sawtooth (+0.44% and -0.59% with the inlet's buffer out of the coupling: 1.03% apart); the
    two ranks' mean feed rates (least squares through the record) agree within 1% of Q
    (measured 0.02% apart)."""
    a = poppy_seed.quick(ranks=1, workdir=tmp_path / "np1")
    assert a["passed"], a
    b = poppy_seed.quick(ranks=2, workdir=tmp_path / "np2")
    assert b["passed"], b
    assert abs(a["fed_rate"] - b["fed_rate"]) <= 0.01 * a["q"], (a["fed_rate"], b["fed_rate"])
    assert a["seeds"] == b["seeds"]


@pytest.mark.long  # started first (conftest.py)
def test_quick_cell_with_the_wetting_submodels_on_one_and_two_ranks(tmp_path):
    """The CI span with the wetting sub-models on: the resolved surface tension (pair sphdem
    surface_tension 0.072, water), the pores' suction (capillary 0.072 at 45 degrees), the
    drag in partly saturated pores (relative_permeability irmay) and the pores' unfilled
    share (unfilled yes). The plain span's checks (Q t within 1%, no seed leaves, nothing
    NaN), and the whole 20 ms ran: the held drag's rate (half the step's) leaves the
    coupling's step limit at twice the step, so `adapt` (0.8 of the stable step) does not
    cut the step and end the span early. On 2 ranks the same, and the mean feed rates agree
    within the 1% of Q of the plain span's two beds (test_quick_cell_on_one_and_two_ranks:
    the rank counts settle slightly different beds, and the fed volume's layers make its end
    value a sawtooth sample)."""
    kw = dict(tension=0.072, sigma=0.072, angle=45.0, relperm="irmay", unfilled="yes")
    a = poppy_seed.quick(workdir=tmp_path / "np1", **kw)
    assert a["passed"] and a["t"] > 0.0195, a
    b = poppy_seed.quick(ranks=2, workdir=tmp_path / "np2", **kw)
    assert b["passed"] and b["t"] > 0.0195, b
    assert abs(a["fed_rate"] - b["fed_rate"]) <= 0.01 * a["q"], (a["fed_rate"], b["fed_rate"])
    assert a["seeds"] == b["seeds"]


def test_quick_cell_with_shifting_keeps_the_liquid_apart(tmp_path):
    """The CI span with the four wetting sub-models clumps: liquid at the floor (tension no,
    its unfilled share taking up the compression) piles up at the jet's head 5-9 mm up, where
    each fed layer catches the one before it (measured without shifting, 20 snapshots: 3.1-8.3%
    of the liquid within 0.1 dx of another from 5 ms on, the closest pair 0.04-0.08 dx). With
    fix sphdem/fluid `shifting 0.5` (in.cell's `shifting`) no atom lies within 0.1 dx of another
    at any snapshot (measured: the closest pair 0.455-0.49 dx, the parting distance 0.5 of the
    atoms' spacing (m/rho)^(1/3), 0.89-0.99 dx here), and the span's checks hold (Q t within 1%:
    measured -0.22% against -0.40% without; no seed leaves; the whole 20 ms)."""
    kw = dict(tension=0.072, sigma=0.072, angle=45.0, relperm="irmay", unfilled="yes")
    a = poppy_seed.quick(workdir=tmp_path, shifting=0.5, ndump=20, **kw)
    assert a["passed"] and a["t"] > 0.0195, a
    history = poppy_seed.clumping_history(tmp_path, 5e-4)
    assert len(history) >= 19, history
    assert max(h["liquid"] for h in history) > 200, history  # the liquid the off run clumped
    assert all(h["clumped"] == 0 for h in history), [(h["t"], h["clumped"]) for h in history]


def test_thin_bed_is_pierced_and_pictured(tmp_path):
    """The sweep's machinery on a bed too thin to hold a jet: 0.5 g (two to three layers of
    seeds, top at ~3 mm) under 100 ml/min, 8 ms. The inflow leaves the orifice at 2.1 m/s;
    a 2.1 m/s jet rises (2.1 m/s)^2 / 2g = 0.2 m against gravity alone, and the few layers
    above it cannot stop it, so liquid reaches two diameters above the bed on the axis
    (measured: 12.3 mm over a 2.6 mm bed top at 6 ms; 9 mm with the slower lattice feed before
    Dec 17). Snapshots come as text dumps with PNG side views and as VTK. (Not yet a jet by
    classify(): in 6 ms it had lifted 5 of 619 seeds, under 1%, while the inlet's buffer
    dragged the seeds over the orifice from the start; with the buffer out of the coupling
    the liquid reaches them once released, they rise at ~0.5 m/s from ~3.5 ms and the first
    stood 0.09 mm short of a diameter above the bed at 6 ms, so the span is 8 ms: measured
    jet 16.7 mm, 4 seeds lifted.) The jet lifts the seeds in its
    path: those whose centres lie over the orifice widened by a seed radius, a share
    ((R_in + d/2)/R_cell)^2 = 0.83% of a bed a few layers thick, 5.2 seeds; at least one and at
    most twice that (a count of 5 spreads by about 2.2 from one packing to another)."""
    res = poppy_seed.run(Q=100.0, mgrain=0.5, tinject=0.008, tsettle=0.1, ndump=2, workdir=tmp_path)
    # the feed rounds to whole layers of the orifice's 4 columns: within one layer of Q t
    assert abs(res["injected_volume"] - res["q_t"]) <= 4 * (5e-4) ** 3, res
    assert res["jet_height"] > res["bed_top"] + 2 * 1.1e-3, res
    footprint = res["seeds"] * ((0.5e-3 + 0.55e-3) / poppy_seed.R_CELL) ** 2  # in.cell's Rin, seed d/2
    lifted = round(res["lifted_fraction"] * res["seeds"])
    assert 1 <= lifted <= 2 * footprint, (lifted, footprint, res)
    assert len(res["pictures"]) == 2 and all((tmp_path / p).exists() for p in res["pictures"])
    vtk = sorted(tmp_path.glob("cell.dat_[0-9]*.vtk"))
    assert len(vtk) == 2 and "POINTS" in vtk[0].read_text(errors="replace")
    # the dry pour and settle hold no fluid atom (the liquid's walls come after), so they do no
    # SPH sums and no coupling: their reports read 0 s (a run with fluid reads more)
    reports = re.findall(r"Fix sphdem/fluid \(id \w+\): \d+ steps, SPH sums ([0-9.]+) s, grain coupling ([0-9.]+) s",
                         (tmp_path / "log.liggghts").read_text())
    assert len(reports) >= 3 and all(r == ("0.000", "0.000") for r in reports[:-1]), reports
    assert float(reports[-1][0]) > 0, reports


@pytest.mark.long  # started first (conftest.py)
def test_dry_bed_holds_a_slow_jet(tmp_path):
    """Hard case: a dry bed being wetted. 4 g of seeds (bed top ~14.8 mm), 100 ml/min for 20 ms:
    Q t = 3.3e-8 m3, which in the pores (eps ~ 0.4) of the orifice's 1 mm column alone would
    stand 0.1 m high. The bed's drag must spread it into a wetted bulb instead: the liquid on
    the axis stays below the bed top (measured: 7.3 mm; 6.8 mm with the lattice feed), and the bulb is compact. A hemisphere
    holding Q t in its pores at a saturation of 1/4 or more (measured 0.3-0.55 in the bulb)
    has a radius of at most (3 Q t/(2 pi eps S))^(1/3) = 5.4 mm, inside half the cell's
    radius (5.75 mm), where no liquid may be. With the published reaction (the grain's mean
    slip spread back, `reaction mean`) the liquid kept the jet's speed as a random motion,
    ~0.6 m/s, and sprayed 4 mm high past half the radius by 20 ms. A coupling that drops the
    drag of grains whose kernel is mostly dry (the old immersion ramp, chi = 0 for S < 1/4)
    let it through, 16 mm high at 5 ms; and with tension at the liquid's front in the dry
    pores the run stopped on the acceleration guard at 4 ms.
    The bed holds the asked mass to one seed (4 g / 0.808 mg = 4,948 seeds): a single
    insertion jams at ~32% solids and held 4,322 (3.5 g), so in.cell pours in passes."""
    res = poppy_seed.run(Q=100.0, mgrain=4.0, tinject=0.02, ndump=0, workdir=tmp_path)
    seed_mass = poppy_seed.RHO_SEED * math.pi / 6 * 1.1e-3 ** 3
    assert abs(res["seeds"] * seed_mass - 4.0e-3) <= seed_mass, res
    assert res["t"] > 0.0195, res            # the whole span ran
    assert 0.0 < res["jet_height"] < res["bed_top"], res
    assert res["rim_height"] == 0.0, res     # no liquid beyond half the cell radius
    assert res["regime"] == "bottom-up", res
    assert abs(res["injected_volume"] - res["q_t"]) <= 4 * (5e-4) ** 3, res


def test_sweep_runs_side_by_side_and_asks_for_the_flat_rise(tmp_path):
    """The sweep's machinery at its resolution (dx 0.7 mm) on a thin bed and a span too short
    for anything to level: two rates run side by side, each in its own folder, rows in rate
    order, the feed within one layer of Q t (4 columns of dx^3); and the sweep does not pass,
    since no rate at 100 ml/min or below has a flat rise yet (flat_linear_rise)."""
    res = poppy_seed.sweep(rates=(100.0, 200.0), tinject=0.004, mgrain=0.5, tsettle=0.05, ndump=0,
                           workdir=tmp_path, jobs=2)
    assert res["jobs"] == 2 and [r["flow_rate_ml_min"] for r in res["rows"]] == [100.0, 200.0]
    for r in res["rows"]:
        assert r["resolution"] == poppy_seed.SWEEP_DX
        assert abs(r["injected_volume"] - r["q_t"]) <= 4 * poppy_seed.SWEEP_DX ** 3, r
        assert (tmp_path / f"q{int(r['flow_rate_ml_min'])}" / "cell.dat").exists()
    assert not poppy_seed.flat_linear_rise(res["rows"][0]) and not res["passed"]


def synthetic_record(t, axis, rim, lifted, volume):
    n = len(t)
    rec = {c: np.zeros(n) for c in poppy_seed.COLUMNS}
    rec.update(t=np.asarray(t), jet_height=np.asarray(axis), axis_level=np.asarray(axis),
               rim_level=np.asarray(rim), rim_height=np.asarray(rim), lifted=np.asarray(lifted),
               liquid_volume=np.asarray(volume))
    return rec


def test_classify_and_surface_rise_on_made_up_records():
    """The regimes as the review describes them, on records made up for the purpose (bed top
    13 mm, 4 g: pores 1.95e-6 m3, a bed porosity of 0.36). A jet breaks through and disperses seeds before the bed is
    immersed; a bed pierced without lifting seeds, or seeds lifted only once the liquid
    fills the pores, is not a jet. A layer rising at 10 mm/s everywhere has R^2 = 1 and
    flatness 0."""
    top, t = 0.013, np.linspace(0.0, 0.1, 11)
    pores = poppy_seed.pore_volume(top, 4.0)
    assert 1.9e-6 < pores < 2.0e-6
    small = np.full(11, 1e-7)
    jet = synthetic_record(t, np.linspace(0, 0.03, 11), np.full(11, 0.002), np.linspace(0, 0.1, 11), small)
    assert poppy_seed.classify(jet, top, 4.0) == "jet"
    pierced_only = synthetic_record(t, np.linspace(0, 0.03, 11), np.full(11, 0.002), np.zeros(11), small)
    assert poppy_seed.classify(pierced_only, top, 4.0) == "bottom-up"
    late = synthetic_record(t, np.linspace(0, 0.03, 11), np.full(11, 0.002), np.linspace(0, 0.1, 11),
                            np.full(11, 1.1 * pores))
    assert poppy_seed.classify(late, top, 4.0) == "bottom-up"
    level = 0.01 * t + 1e-4
    flat = synthetic_record(t, level, level, np.zeros(11), small)
    rise = poppy_seed.surface_rise(flat, top)
    assert abs(rise["r2"] - 1.0) < 1e-12 and rise["flatness"] == 0.0
    assert rise["t_flat"] == 0.0 and abs(rise["rate"] - 0.01) < 1e-12 and abs(rise["flat_span"] - 0.1) < 1e-12
    # a dome first: the axis 3 mm (23% of the top) above the rim, closing at 50 mm/s: 1 mm
    # (7.7%) at 40 ms, 0.5 mm (3.8%) at 50 ms, level from 60 ms: the flat phase starts at 50 ms
    dome = synthetic_record(t, level + np.clip(0.003 - 0.05 * t, 0.0, None), level, np.zeros(11), small)
    rise = poppy_seed.surface_rise(dome, top)
    assert abs(rise["t_flat"] - 0.05) < 1e-12 and abs(rise["flatness"] - 0.003 / top) < 1e-12
    assert abs(rise["rate"] - 0.01) < 1e-12
    # a dome that never levels has no flat phase
    never = synthetic_record(t, level + 0.003, level, np.zeros(11), small)
    assert poppy_seed.surface_rise(never, top)["t_flat"] is None


def test_levels_plot_joins_continued_records(tmp_path):
    """plot_levels draws a run and its continuation from a restart (time from 0 again) as
    one: the first record's rows past the restart give way to the continuation's."""
    rows = np.zeros((3, len(poppy_seed.COLUMNS)))
    rows[:, 0] = [0.0, 0.01, 0.02]
    rows[:, poppy_seed.COLUMNS.index("axis_level")] = [0.001, 0.002, 0.003]
    first, second = tmp_path / "a.dat", tmp_path / "b.dat"
    np.savetxt(first, rows, header=" ".join(poppy_seed.COLUMNS))
    np.savetxt(second, rows, header=" ".join(poppy_seed.COLUMNS))
    out, t = poppy_seed.plot_levels([first, (second, 0.015)], tmp_path / "levels.png", bed_top=0.0148)
    assert out.exists() and out.stat().st_size > 1000
    assert np.allclose(t, [0.0, 0.01, 0.015, 0.025, 0.035])


@pytest.mark.long  # started first (conftest.py)
def test_quick_cell_from_an_stl_is_the_region_cell(tmp_path):
    """in.cell's mesh variant (cellmesh 1: the liquid's walls behind the cell's STL from
    make_cell_stl.py, fix mesh/surface + fix sphdem/wall, instead of cut by regions): the quick
    span passes the same checks, and its record is the region cell's within the run-to-run
    noise (the fed volumes of 1 and 2 ranks differ by up to 1% of Q t): measured equal to
    every printed digit, since the liquid meets the floor and the orifice's channel only,
    whose nodes both make alike. The STL's walls have 808 more particles (35020 against
    34212: its rounded floor-side corner and the rim above the top, beyond the liquid's
    reach)."""
    region = poppy_seed.quick(workdir=tmp_path / "region")
    mesh = poppy_seed.quick(workdir=tmp_path / "mesh", mesh=True)
    assert mesh["passed"], mesh
    assert mesh["walls"] > region["walls"] > 30000, (mesh["walls"], region["walls"])
    assert abs(mesh["fed_volume"] - region["fed_volume"]) <= 0.01 * region["q_t"]
    assert abs(mesh["injected_volume"] - region["injected_volume"]) <= 0.01 * region["q_t"]
    for key in ("jet_height", "seed_zmax", "lifted"):
        a, b = region["_record"][key][-1], mesh["_record"][key][-1]
        assert abs(a - b) <= 0.01 * abs(a) + 1e-12, (key, a, b)


def _finite_and_held(res, rec, through=False):
    """Nothing NaN, every seed still in the cell, and the liquid all fed: the inlet's fed volume
    is Q t to one layer of the orifice's 4 columns (the feed rounds to whole layers), and the
    cell holds it to one layer, or (through: a jet that reached the outlet) the cell and the
    outlet's removed volume together do."""
    assert all(np.all(np.isfinite(col)) for col in rec.values()), res
    assert np.all(rec["seeds"] == rec["seeds"][0]), res
    assert rec["seed_rmax"].max() < poppy_seed.R_CELL and rec["seed_zmax"].max() < poppy_seed.H_CELL, res
    layer = 4 * (5e-4) ** 3
    assert abs(rec["fed_volume"][-1] - res["q_t"]) <= layer, res
    if through:
        assert rec["removed_volume"][-1] > layer, res
        assert abs(rec["liquid_volume"][-1] + rec["removed_volume"][-1] - rec["fed_volume"][-1]) <= layer, res
    else:
        assert abs(rec["liquid_volume"][-1] - rec["fed_volume"][-1]) <= layer, res


def test_fast_jet_into_a_thin_dry_bed(tmp_path):
    """Hard case, CI size: 600 ml/min (12.7 m/s through the orifice, c = 127 m/s) into the
    0.5 g bed (619 seeds, top ~2.6 mm) for 4 ms: liquid entering dry pores at 12.7/eps m/s and
    hundreds of seeds in one coupling support (h_c = 2 d = 2.2 mm). Stable: nothing NaN, no seed
    leaves the cell, the feed is Q t, and the jet goes through the bed (liquid on the axis two
    seed diameters above it) and on to the outlet 30 mm up within 4 ms (12.7 m/s: 2.4 ms), which
    takes a third of the liquid (measured: 2.55e-8 of 3.99e-8 m3 left in the cell)."""
    res = poppy_seed.run(Q=600.0, mgrain=0.5, tinject=0.004, tsettle=0.1, ndump=0, workdir=tmp_path)
    rec, _ = poppy_seed.read_record(tmp_path)
    _finite_and_held(res, rec, through=True)
    assert res["t"] > 0.0039, res  # the whole span ran
    assert res["jet_height"] > res["bed_top"] + 2 * 1.1e-3, res


@pytest.mark.validation
def test_fast_jet_into_the_4g_dry_bed(tmp_path):
    """The issue's hard case at full bed: 600 ml/min into 4 g (4,948 seeds, top 14.8 mm, ~70
    seeds in one coupling support) for 6 ms (the jet reaches the bed's top at ~7 ms at dx
    0.7 mm, docs/validation.md). ~15 min on a shared core, most of it the dry pour and settle.
    Stable: nothing NaN, no seed lost, the feed Q t and in the cell (measured: 5.6 ms run, fed
    +0.41% of Q t, jet 13.7 mm under the 14.8 mm top, 1.3% of the seeds lifted)."""
    res = poppy_seed.run(Q=600.0, mgrain=4.0, tinject=0.006, ndump=0, workdir=tmp_path)
    rec, _ = poppy_seed.read_record(tmp_path)
    _finite_and_held(res, rec)
    assert res["t"] > 0.005, res  # adapt may end the span a little short (measured 5.6 ms)
    assert res["seeds"] == 4948, res


def _cubic_bed(d=1.1e-3, top=13.2e-3):
    """Seeds of diameter d touching on a simple cubic lattice inside the cell up to `top`:
    porosity 1 - pi/6 = 0.4764 away from the side wall."""
    n = int(poppy_seed.R_CELL / d) + 1
    k = np.arange(-n, n + 1) * d
    x, y, z = np.meshgrid(k, k, np.arange(int(top / d)) * d + 0.5 * d, indexing="ij")
    seeds = np.c_[x.ravel(), y.ravel(), z.ravel()]
    keep = np.hypot(seeds[:, 0], seeds[:, 1]) < poppy_seed.R_CELL - 0.5 * d
    return seeds[keep]


def test_saturation_front_of_a_saturated_dome_and_a_spray():
    """The measure of the wetted region (saturation behind the front, the front against a
    saturated one) on made-up snapshots in a simple cubic bed of 1.1 mm seeds (porosity
    1 - pi/6 = 0.4764; the grid's pores of a 5 mm hemisphere about the orifice: eps within 3%).
    A hemisphere of liquid atoms on a lattice of dx = 0.25 mm whose liquid fills that
    hemisphere's pores is saturated: 1 within 3% (the bed's planes of seeds at fixed heights
    against the inner hemisphere's radius: its pores scatter by a few %), and its front stands
    where a saturated front holding its liquid would (2%); measured: pores 1.015 eps,
    saturation 0.984, front 0.998 of the saturated one. The same liquid spread as a spray over
    a sphere of twice the radius fills an eighth of those pores: saturation 1/8 within the same
    3% (measured 0.1252), front 2x the saturated one (1.996).
    front_pace: a front that follows the saturated one exactly has pace 1; one twice as far
    out at every time, pace 2."""
    seeds = _cubic_bed()
    grid = poppy_seed.PoreGrid(seeds, 1.1e-3, 13.2e-3)
    eps = 1 - np.pi / 6
    # the pores of a hemisphere of 5 mm about the orifice, away from the side wall's gap
    hemisphere = 2 / 3 * np.pi * 5e-3 ** 3
    assert abs(grid.pores_within(5e-3) / hemisphere / eps - 1.0) < 0.03, grid.pores_within(5e-3) / hemisphere
    dx, radius = 2.5e-4, 5e-3
    k = (np.arange(-20, 21) + 0.5) * dx
    x, y, z = np.meshgrid(k, k, k[k > 0], indexing="ij")
    atoms = np.c_[x.ravel(), y.ravel(), z.ravel()]
    dome = atoms[np.linalg.norm(atoms, axis=1) < radius]
    vol = np.full(len(dome), grid.pores_within(radius) / len(dome))  # the liquid fills the dome's pores
    res = poppy_seed.saturation_front(grid, dome, vol)
    assert abs(res["saturation"] - 1.0) < 0.03, res
    assert abs(res["front"] / res["saturated_front"] - 1.0) < 0.02, res
    spray = 2 * dome
    res = poppy_seed.saturation_front(grid, spray, vol)
    assert abs(res["saturation"] / 0.125 - 1.0) < 0.03, res
    assert abs(res["front"] / res["saturated_front"] - 2.0) < 0.04, res
    t = np.linspace(0.01, 0.1, 5)
    sat = 5e-3 * (t / 0.1) ** (1 / 3)
    assert abs(poppy_seed.front_pace(t, sat, sat) - 1.0) < 1e-12
    assert abs(poppy_seed.front_pace(t, 2 * sat, sat) - 2.0) < 1e-12


def test_wetted_profile_and_cavity_share_of_a_bed_with_a_cavity():
    """Where the unfilled pores lie (wetted_profile) and how much of the deficit is room the
    seeds have left (cavity_share), on made-up snapshots: the simple cubic bed of 1.1 mm seeds
    (porosity 1 - pi/6 = 0.4764), then the same bed with the seeds whose centres lie within
    2.5 mm of the orifice taken out (a cavity: no seed reaches within 1.95 mm). Liquid atoms
    on a lattice of dx = 0.25 mm fill a 4 mm hemisphere uniformly with as much liquid as the
    undisturbed bed's pores there hold. In the cavity the shells are empty of seeds (porosity
    1 to the grid's points) and the liquid fills their room to the bed's porosity (saturation
    0.476 within 5%: the lattice's quadrature of 0.5 mm shells); in the undisturbed shells
    beyond it, porosity and saturation are the bed's and 1 within 5% (its planes of seeds
    against a 1 mm shell; the shell 4.5-6 mm is dry). Measured: 0.467-0.499 in the cavity,
    porosity 0.481 and saturation 1.023 at 3.0-3.9 mm, porosity 0.477 at 4.5-6 mm. Behind the
    front the deficit is then all cavity: cavity_share 1 within 5% (measured 1.005), the
    saturation on the undisturbed bed's pores 1 within 3% (1.003) and on the cavity's bed
    below the criterion's 0.8 (0.59); with the undisturbed bed as both, no room opened."""
    seeds = _cubic_bed()
    before = poppy_seed.PoreGrid(seeds, 1.1e-3, 13.2e-3)
    cavity = poppy_seed.PoreGrid(seeds[np.linalg.norm(seeds, axis=1) >= 2.5e-3], 1.1e-3, 13.2e-3)
    eps = 1 - np.pi / 6
    dx, radius = 2.5e-4, 4e-3
    k = (np.arange(-20, 21) + 0.5) * dx
    x, y, z = np.meshgrid(k, k, k[k > 0], indexing="ij")
    atoms = np.c_[x.ravel(), y.ravel(), z.ravel()]
    dome = atoms[np.linalg.norm(atoms, axis=1) < radius]
    vol = np.full(len(dome), before.pores_within(radius) / len(dome))
    edges = np.array([0.5, 1.0, 1.5, 1.9, 3.0, 3.9, 4.5, 6.0]) * 1e-3
    rows = poppy_seed.wetted_profile(cavity, dome, vol, edges, before=before)
    for row in rows[:3]:  # inside the cavity
        assert row["porosity"] == 1.0, rows
        assert abs(row["saturation"] / eps - 1.0) < 0.05, rows
    wide = rows[-1]  # 4.5-6 mm: undisturbed, dry
    assert abs(wide["porosity"] / eps - 1.0) < 0.05 and abs(wide["porosity_before"] / eps - 1.0) < 0.05, rows
    assert wide["saturation"] == 0.0 and abs(wide["unfilled"] - (cavity.pores_within(6e-3) - cavity.pores_within(4.5e-3))) < 1e-15
    undisturbed = rows[4]  # 3.0-3.9 mm: the bed's pores filled
    assert abs(undisturbed["saturation"] - 1.0) < 0.05, rows
    res = poppy_seed.cavity_share(cavity, before, dome, vol)
    assert abs(res["cavity_share"] - 1.0) < 0.05, res
    assert abs(res["saturation_before"] - 1.0) < 0.03, res
    assert res["saturation"] < 0.8, res
    assert poppy_seed.cavity_share(before, before, dome, vol)["cavity_room"] == 0.0


@pytest.mark.validation
def test_wetted_region_is_saturated_and_rises_at_q_over_a_eps(tmp_path):
    """The issue's criterion at 100 ml/min in the 4 g bed: the wetted region saturated (liquid
    over pore volume above 0.8 behind the front) and the front where, and advancing as fast
    as, a saturated front holding the same liquid would, within 20% (the level's Q/(A eps)
    once it is flat; before, the dome's radius (3 Q t/(2 pi eps))^(1/3)). With the resolved surface
    tension (water, 0.072 N/m), the pores' suction (0.072 N/m at 45 degrees), the drag in
    partly saturated pores (relative_permeability irmay) and the pores' unfilled share
    (unfilled yes); 0.15 s of injection, six snapshots,
    the saturation from the second on (the first, at 25 ms, is a bulb of ~4 mm, a few seeds
    across). 32 min beside other runs on this machine; with the inlet's buffer cured it reads
    s 0.61-0.74, the front 1.20-1.32x, pace 1.00 (docs/validation.md): still failing.
    in.cell stops on a liquid atom lost through the box (fix sphdem/fluid `lost error`).
    Since the buffer's sweep (fix sphdem/inlet, default): s 0.54 -> 0.34 over 50-150 ms, the
    front 1.40 -> 1.62x (42 min beside one other run; not attributed to the sweep alone).
    Not moved to dx 0.3 mm with shifting 0.5: there s > 0.8 over 12-27 ms counted liquid
    packed in the inlet's buffer (s 1.2-1.5 from 31 ms); with the buffer swept (fix
    sphdem/inlet `sweep`) s reads 0.80 -> 0.63 and the front 1.16 -> 1.33x over 27-87 ms
    (docs/validation.md, "The criterion run at dx 0.3 mm"). At dx 0.5 mm the sweep's twin
    (`sweep no`) is the same run to 20 ms, reads s 0.61 against 0.54 at 25 ms (liquid packed
    over the orifice) and loses a liquid atom at 25.7 ms; neither fix sphdem/fluid `retention`
    nor `unfilled kernel` lifts s by more than 0.03 (the deficit is the cavity's room;
    docs/validation.md, "The sweep's twin at dx 0.5 mm")."""
    res = poppy_seed.run(Q=100.0, mgrain=4.0, tinject=0.15, ndump=6, sigma=0.072, angle=45.0, tension=0.072,
                         relperm="irmay", unfilled="yes", wetting=True, workdir=tmp_path)
    rows = [r for r in res["wetting"] if r["saturation"] is not None]
    assert len(rows) >= 5, res["wetting"]
    for r in rows[1:]:
        assert r["saturation"] > poppy_seed.SATURATED, rows
        assert abs(r["front_ratio"] - 1.0) <= poppy_seed.FRONT_PACE_WITHIN, rows
    assert abs(res["front_pace"] - 1.0) <= poppy_seed.FRONT_PACE_WITHIN, (res["front_pace"], rows)


def _injection_rows(workdir):
    """The injection's thermo rows of in.cell's log (step, t, atoms, fed volume, largest liquid
    speed, highest seed, seeds' kinetic energy, largest liquid pressure) as float arrays."""
    return np.array([r for r in poppy_seed.injection_rows(workdir) if len(r) == 8])


def test_a_stopped_injection_resumes_from_its_restart_file(tmp_path):
    """in.cell's restart files (restartevery) continue a stopped injection (resume 1): the CI
    span's bed (0.5 g, dx 0.5 mm) with the four wetting sub-models and shifting 0.5, 4 ms
    unbroken against the same run resumed from its restart file in the middle. The seeds, the
    liquid and the fixes' state (inlet, outlet, fluid, coupling, the seeds' contacts) come
    back: at the file's step the resumed run's first row is the unbroken run's (the time,
    from tresume = poppy_seed.resume_time, to 1e-12 s; atoms, fed volume, highest seed, the
    seeds' kinetic energy, the largest liquid pressure to the log's 8 digits). It is not bit
    for bit after that (neighbour lists rebuilt at the resume sum in another order; the DEM
    contacts amplify the round-off: measured at the end, 142 steps on, the highest seed 0.39
    um and the seeds' kinetic energy 0.3% apart), so at the end: the same step and time, the
    same atoms and fed volume (the inlet's schedule: the record's time, the same variable as
    the rows' t, goes on), and the highest seed within 1e-3 of a seed diameter."""
    kw = {"Q": 100.0, "mgrain": 0.5, "tsettle": 0.1, "tension": 0.072, "sigma": 0.072, "angle": 45.0,
          "relperm": "irmay", "unfilled": "yes", "shifting": 0.5}
    script = poppy_seed.SCRIPTS / "poppy_seed" / "in.cell"
    first = tmp_path / "unbroken"
    poppy_seed.run_liggghts(script, {**kw, "tinject": 0.004, "restartevery": 100}, workdir=first, timeout=1800)
    a = _injection_rows(first)
    files = sorted(first.glob("cell.dat.*.restart"), key=lambda p: int(p.name.split(".")[2]))
    steps = [int(p.name.split(".")[2]) for p in files]
    assert len(steps) >= 3 and steps[0] > a[0, 0], (steps, a[0, 0])
    step = steps[len(steps) // 2]
    dt = (a[-1, 1] - a[0, 1]) / (a[-1, 0] - a[0, 0])  # the script's step (adapt did not trim it here)
    bed_top = float(poppy_seed.cell_line(first).split()[4])
    second = tmp_path / "resumed"
    second.mkdir()
    poppy_seed.run_liggghts(script, {**kw, "tinject": (a[-1, 0] - step) * dt, "resume": 1,
                                     "restartfile": files[len(steps) // 2], "bedtop": bed_top,
                                     "tresume": poppy_seed.resume_time(first, step)}, workdir=second, timeout=1800)
    b = _injection_rows(second)
    at = a[a[:, 0] == step][0]
    assert b[0, 0] == step and abs(b[0, 1] - at[1]) < 1e-12, (b[0], at)
    for k in (2, 3, 5, 6, 7):  # atoms, fed volume, highest seed, kinetic energy, largest pressure
        assert abs(b[0, k] - at[k]) <= 1e-7 * abs(at[k]), (k, b[0], at)
    assert b[-1, 0] == a[-1, 0] and abs(b[-1, 1] - a[-1, 1]) < 1e-9, (b[-1], a[-1])
    assert b[-1, 2] == a[-1, 2] and b[-1, 3] == a[-1, 3], (b[-1], a[-1])
    assert abs(b[-1, 5] - a[-1, 5]) <= 1e-3 * 1.1e-3, (b[-1], a[-1])
