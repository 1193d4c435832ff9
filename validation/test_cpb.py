"""Constant-porosity block: SPH-DEM coupling at finite porosity (issue: SPH-DEM part 2)."""
import re

import numpy as np
import pytest

import cpb
import sps
from common import SCRIPTS, run_liggghts


def test_reference_solution_matches_the_published_table():
    # docs/theory.md, "Reference cases" (constant-porosity block, water): u_t for eps = 0.6 ... 1.0
    # to the 4 digits printed there
    table = {0.6: 8.130e-4, 0.7: 1.635e-3, 0.8: 2.957e-3, 0.9: 4.912e-3, 0.95: 6.162e-3, 1.0: 7.609e-3}
    for eps, u in table.items():
        assert abs(cpb.terminal_velocity(eps) / u - 1) < 5e-4, eps


def test_dense_block_settles_at_the_di_felice_velocity():
    # within cpb.BLOCK_TOLERANCE (1e-3, its origin beside it) of the Di Felice solution at
    # eps = 0.6 (0.618 on the lattice that tiles the cube); the homogeneous periodic block has
    # no faces. Measured over 5-7 t_d: +3.2e-4 (still approaching terminal; 2e-7 over 5-15 t_d)
    res = cpb.run(0.6, hd=2.0, nrun=7)
    assert res["passed"], res
    # total momentum is zero: the fluid goes up as the block goes down, (1 - eps) rho_p v_p +
    # eps rho_f u_f = 0 per unit volume (the container's force balances the weights exactly).
    # Measured 2e-8 of either term: the fluid's mass is eps rho_f L^3 to the discrete porosity's
    # ~1e-7. 1e-6.
    eps = res["eps"]
    grains = (1 - eps) * cpb.RHO_P * res["block_velocity"]
    fluid = eps * cpb.RHO_F * res["fluid_velocity"]
    assert grains < 0 < fluid, res
    assert abs(grains + fluid) <= 1e-6 * fluid, (grains, fluid)


def test_dense_block_in_water_glycerol():
    """The paper's water-glycerol (1150 kg/m3, 8.9e-3 Pa s) at eps = 0.6 (0.618), nrun 15:
    within cpb.BLOCK_TOLERANCE of the Di Felice solution for that fluid (8.909e-5 m/s, Re =
    1.2e-3); measured +3.3e-4. The sound speed 10 m/s keeps the step at t_d/26 as in water
    (t_d = 0.156 ms; at 3 m/s the coupled-drag guard stops the run at step 1, 2e-5 > 1.88e-5 s)."""
    res = cpb.run(0.6, hd=2.0, rhof=1150.0, mu=8.9e-3, csound=10.0)
    assert res["passed"], res
    assert res["terminal_velocity_expected"] == pytest.approx(8.909e-5, rel=1e-3)
    # the same momentum balance as in water: zero total momentum
    grains = (1 - res["eps"]) * cpb.RHO_P * res["block_velocity"]
    fluid = res["eps"] * 1150.0 * res["fluid_velocity"]
    assert abs(grains + fluid) <= 1e-6 * fluid, (grains, fluid)


@pytest.mark.validation
def test_dense_block_in_air():
    """Air (1.18 kg/m3, 1.86e-5 Pa s), eps 0.8 (0.779), h/d = 2, c = 3 m/s (step 2e-5 s): the
    gas of a grain's cell weighs 1.7e-3 of the grain, so the slip relaxes on the reduced mass's
    time, cpb.slip_relaxation_time = 49 us (6.6e-4 t_d), not on t_d = 75 ms. nrun 0.134 t_d =
    10 ms (500 steps, 200 of those times), a record every 0.001 t_d and the mean from 2 ms on:
    within cpb.BLOCK_TOLERANCE of the Di Felice solution (0.1912 m/s, Re = 1.2); measured
    +2.1e-4, the records' spread 4.3e-4 about it (29 s at load 11 on two cores; 400 s at load 20)."""
    t_d = sps.relaxation_time(1.86e-5)
    assert cpb.slip_relaxation_time(0.779106766544466, 1.18, 1.86e-5) == pytest.approx(4.90e-5, rel=0.01)
    res = cpb.run(0.8, hd=2.0, rhof=1.18, mu=1.86e-5, nrun=0.134, every=0.001, window_from=0.002 / t_d)
    assert res["passed"], res
    assert res["t_end"] >= 0.00999, res
    # zero total momentum: the gas streams up through the block at 0.245 m/s and the block falls
    # at 0.41 mm/s. Their sum is 6.8e-4 of the gas's momentum but 2.8e-6 of the impulse the
    # grains' weight gives over the run (the gas carries 1.7e-3 of the weight): 1e-5 of it
    grains = (1 - res["eps"]) * cpb.RHO_P * res["block_velocity"]
    fluid = res["eps"] * 1.18 * res["fluid_velocity"]
    weight_impulse = (1 - res["eps"]) * cpb.RHO_P * cpb.G * res["t_end"]
    assert abs(grains + fluid) <= 1e-5 * weight_impulse, (grains, fluid)


@pytest.mark.validation
@pytest.mark.parametrize("hd", [2.0, 6.0])
def test_block_sweep(hd):
    res = cpb.sweep(hd=hd)
    assert res["passed"], res


def held_slab_speeds(eps, workdir, reaction="local", tsettle=0.008):
    """in.cpb_slab's block of porosity eps held, the fluid undamped from the start (tsettle,
    no release): the thermo steps and the largest fluid speed at each."""
    _, proc, _ = run_liggghts(SCRIPTS / "cpb" / "in.cpb_slab",
                              {"eps": eps, "damp": 0, "tsettle": tsettle, "nramp": 0, "nmeasure": 0,
                               "reaction": reaction},
                              workdir=workdir)
    rows = [l.split() for l in proc.stdout.splitlines() if re.match(r"^\s+\d+\s+[-+0-9.eE]+\s+\d+\s", l)]
    return np.array([int(r[0]) for r in rows]), np.array([float(r[4]) for r in rows])


def test_held_dense_slab_stays_at_rest(tmp_path):
    """A slab of held grains at eps = 0.68 in a column, undamped for 400 steps: the fluid
    stays at rest. Fluid speeds must stay below 10% of the block's terminal velocity
    (1.4e-3 m/s); measured 2.5e-5. With the density form of the SPH pressure force the
    slab's faces ran away to 0.04 m/s in these steps (docs/theory.md)."""
    _, speeds = held_slab_speeds(0.7, tmp_path)
    assert np.all(np.isfinite(speeds))
    assert speeds.max() < 0.1 * cpb.terminal_velocity(0.678), speeds


@pytest.mark.long  # started first (conftest.py)
def test_shear_wave_in_a_held_pack_decays_at_the_drag_rate():
    """Water's shear wave through a held pack at eps 0.78 decays at lambda + nu k^2 (Stokes
    drag; cpb.PACK_WAVE_TOLERANCE, 2%, with its reasons): the reaction brakes each liquid atom
    by its own slip. Measured +0.27%. The published reaction (the grain's mean slip spread
    back) brakes it at lambda W(k h_c)^2 + nu k^2 = 0.66 of that, measured within 0.4%: the
    second call checks that this test tells the two apart. One drag time (ndecay 1, the fit
    over 0.2-1 of it): the wave is a single mode decaying at a constant rate from the first
    steps, so the shorter fit measures the same rate (363.6 /s, +0.27%, and 240.6 /s, +0.22%,
    as over two drag times) at half the cost."""
    local = cpb.pack_wave(ndecay=1)
    assert local["passed"], local
    mean = cpb.pack_wave(reaction="mean", ndecay=1)
    assert mean["passed"], mean
    assert mean["decay_rate"] < 0.75 * local["decay_rate"], (mean, local)


@pytest.mark.long  # started first (conftest.py)
@pytest.mark.parametrize("reaction", ["local", "residual"])
def test_held_pack_at_the_porosity_clamp_stays_at_rest(tmp_path, reaction):
    """Hard case: grains at the porosity clamp. A held slab at raw porosity 0.30 (the fluid
    sees the clamp, 0.37), undamped for 220 steps (tsettle 4 ms, 4.4 ms in all): the start
    transient (the clamped porosity and the grains' volume disagree) must decay, and the fluid
    stay slower than the slowest physical flow there, the block's terminal velocity at the
    clamp (8.7e-5 m/s). Measured: 1.17e-4 m/s at step 82, 4.8e-5 at step 220; with the
    residual reaction (its friction on the liquid's motion about its linear fit in each
    kernel) 1.32e-4 at step 82, 4.6e-5 at step 220, so fix sphdem/couple stops only the
    published form at the clamp. Over 440 steps (the span before) the speeds fall on to
    3.1e-5 (2.2e-5 after 30 ms): the transient has decayed to below half its peak and the
    bound by step 220, and the unstable mode shows by then. With the published reaction
    (`reaction mean`: the drag on the grains' mean slip only) it grew with an e-folding time
    of ~1 ms, 2.2e-4 m/s at 4 ms and 0.016 at step 440; fix sphdem/couple now stops it at the
    clamp (test_errors.py), and with the clamp lowered below the pack (epsmin 0.2, c = 9 m/s:
    the guard lets it run) it is at 1.6e-4 m/s by 4.4 ms, twice the bound, and growing (5.3e-4
    at 4.84 ms), so this span still fails it."""
    steps, speeds = held_slab_speeds(0.3, tmp_path, reaction, tsettle=0.004)
    assert np.all(np.isfinite(speeds))
    early = speeds[(steps > 0) & (steps <= 100)].max()
    assert speeds[-1] < early, speeds
    assert speeds[-1] < cpb.terminal_velocity(0.37), speeds
