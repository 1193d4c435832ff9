"""SPH surface tension (pair_style sphdem surface_tension, issue 21 section 2): what holds at a CI
size. The bad-input cases are in test_errors.py; the full cases (sph-laplace over three radii,
sph-droplet-oscillation, sph-contact-angle in surface_tension.py) run through `validation/run.py`
(docs/validation.md, "Surface tension"). The continuum surface force (the default model) first,
then the pairwise cohesion's checks."""
import math

import numpy as np
import pytest

from common import run_liggghts
from small_box import script

import surface_tension
import virial


def test_small_box_with_the_continuum_surface_force_runs(tmp_path):
    """The grain-and-liquid small box (a floor of boundary particles, a grain, gravity) with the
    default surface-tension model, the continuum surface force, runs and says so."""
    (tmp_path / "in.st").write_text(script(pair="sphdem viscosity laminar surface_tension 0.072"))
    _, proc, _ = run_liggghts(tmp_path / "in.st", workdir=tmp_path)
    assert "Pair sphdem: surface tension 0.072 N/m, continuum surface force at the free surface" in proc.stdout


def test_resting_droplet_core_pressure_is_laplace():
    """A resting droplet of R = 8 dx (2,176 atoms, 20 ms, in.droplet): its core's mean pressure
    over the last 40% against 2 sigma/R, R from its volume (179.1 Pa). Measured -0.06%; the
    breathing ringing left in that window is 11 Pa peak to peak (6%), and 2% bounds its share of
    the window's mean."""
    d = surface_tension.droplet(8)
    p, spread = surface_tension._late_mean(d["t"], d["p"])
    exact = 2 * surface_tension.SIGMA / d["radius"]
    assert abs(p / exact - 1) < 0.02, (p, exact, spread)


def test_droplet_on_two_ranks_agrees_with_one():
    """The continuum surface force across a rank boundary (ghost normals and Omega): a droplet of
    R = 6 dx, 2 ms, seeded with the l = 2 flow so that it moves, on 1 and 2 ranks. The records
    (core pressure, moments) agree to the round-off of the summation order, grown over 800 steps:
    measured 6e-15 relative, 1e-12 allowed."""
    one = surface_tension.droplet(6, ranks=1, tend=0.002, vamp=0.05, mu=0.005, visc="stress")
    two = surface_tension.droplet(6, ranks=2, tend=0.002, vamp=0.05, mu=0.005, visc="stress")
    for key in ("p", "x2", "z2"):
        a, b = np.asarray(one[key]), np.asarray(two[key])
        assert a.shape == b.shape
        scale = np.max(np.abs(a))
        assert np.max(np.abs(a - b)) < 1e-12 * scale, (key, np.max(np.abs(a - b)) / scale)


def test_droplet_l2_oscillation_at_ci_size():
    """The l = 2 oscillation of a droplet of R = 8 dx (in.droplet: 4 ms damped relaxation of the
    lattice start, then the mode's potential flow at 5% of omega0 R at the poles, mu 0.005 with
    the stress viscosity, three Rayleigh periods): the mean half period from the deformation's
    zero crossings against Rayleigh's omega^2 = 8 sigma/(rho R^3), within the issue's 5%
    (measured +2.8%), and the amplitude decays (Lamb: at 5 nu/R^2 = 78 /s)."""
    R = 8 * surface_tension.DX
    w0 = math.sqrt(8 * surface_tension.SIGMA / (surface_tension.RHO0 * R ** 3))
    d = surface_tension.droplet(8, tend=3 * 2 * math.pi / w0, vamp=0.05 * w0 * R, mu=0.005, visc="stress",
                                trelax=surface_tension.OSC_TRELAX)
    w0 = math.sqrt(8 * surface_tension.SIGMA / (surface_tension.RHO0 * d["radius"] ** 3))
    t, D = d["t"], d["z2"] - 0.5 * (d["x2"] + d["y2"])
    y = D - np.mean(D)
    cross = [t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i]) for i in range(len(y) - 1) if y[i] * y[i + 1] < 0]
    assert len(cross) >= 4, cross
    omega = math.pi / np.mean(np.diff(cross))
    assert abs(omega / w0 - 1) < surface_tension.OSC_TOLERANCE, (omega / w0, cross)
    third = len(y) // 3
    assert np.max(np.abs(y[-third:])) < np.max(np.abs(y[:third])), "the oscillation grows"


def test_sessile_droplet_at_ninety_degrees():
    """A hemisphere of R = 6 dx on three layers of boundary particles with contact_angle 90
    (in.sessile, 8 ms): it stays a hemisphere; the cap angle from its height and volume, mean of
    the last 40%, within the issue's 8 degrees of 90 (measured 92.9, +2.9 degrees with the walls
    at the liquid's density)."""
    res = surface_tension.sessile(90, nr=6, tend=0.008)
    assert abs(res["error"]) < surface_tension.CONTACT_TOLERANCE, res


def test_sessile_droplet_recedes_to_one_hundred_twenty_degrees():
    """The hemisphere of R = 6 dx with contact_angle 120 (15 ms): its contact line recedes (base
    radius 5.7 -> 3.1 dx; 1.5 dx asked) and the cap angle, mean of the last 40%, comes within the
    issue's 8 degrees of 120 (measured 120.4). With the walls' density by continuity the line was
    pinned (base 5.7-5.8 dx, 109.1 degrees): the wall particles the liquid had moved over kept
    their compression (docs/validation.md, "Contact angle")."""
    res = surface_tension.sessile(120, nr=6, tend=0.015)
    assert res["base_radius_start"] - res["base_radius"] > 1.5 * surface_tension.DX, res["base_radius"]
    assert abs(res["error"]) < surface_tension.CONTACT_TOLERANCE, res["measured"]


def test_sessile_droplet_on_two_ranks_agrees_with_one():
    """The walls at the liquid's density (wall_density liquid, the default with a contact angle)
    and the contact angle across a rank boundary: the R = 6 dx sessile drop at 120 degrees, 2 ms
    (the line moving), on 1 and 2 ranks. Height, atom count, kinetic energy and base radius agree
    to the round-off of the summation order (measured 7e-15 relative; 1e-12 allowed)."""
    one = surface_tension.sessile(120, ranks=1, nr=6, tend=0.002)
    two = surface_tension.sessile(120, ranks=2, nr=6, tend=0.002)
    for key in ("H", "n", "ke"):
        a, b = np.asarray(one[key]), np.asarray(two[key])
        assert a.shape == b.shape
        scale = np.max(np.abs(a))
        assert np.max(np.abs(a - b)) < 1e-12 * scale, (key, np.max(np.abs(a - b)) / scale)


def test_small_box_with_cohesion_and_contact_angle_runs(tmp_path):
    """The grain-and-liquid small box with the pairwise cohesion and a contact angle on its floor
    of boundary particles runs and reports the pair strength the mean-field relation gives:
    s = sigma dx/(C kappa^5), C = pi/15680, kappa = 3, wall pairs at (1 + cos 60)/2 = 0.75."""
    (tmp_path / "in.st").write_text(script(pair="sphdem viscosity laminar surface_tension 0.072 "
                                                "tension_model cohesion contact_angle 60"))
    _, proc, _ = run_liggghts(tmp_path / "in.st", workdir=tmp_path)
    line = next(l for l in proc.stdout.splitlines() if l.startswith("Pair sphdem: surface tension"))
    assert "0.072 N/m" in line and "contact angle 60" in line and "wall pairs x 0.75" in line, line
    assert "n_f/n_w" in line, line


def test_cohesion_adhesion_brackets_one_hundred_twenty_degrees():
    """The cohesion's adhesion at the floor (tension_model cohesion contact_angle 120: liquid-wall
    pairs at (1 + cos 120)/2 = 0.25 of the liquid's, Young-Dupre in the mean-field limit) moves the
    contact line towards 120 degrees from both sides (in.sessile, 12 ms, the R = 8 dx drop's
    volume; cap angle from height and volume, mean of the last 40%): from a 135 degree cap (a
    sphere of 6.5 dx, centre 4.6 dx above the floor) it spreads to within the issue's 8 degrees
    (measured 121 at 12 ms, 118.3 at 20 ms), from the hemisphere it dewets (base 8.1 -> 7.2 dx)
    but stops short, past 100 degrees (measured 104 at 12 ms, 105.4 at 20 ms): the liquid on the
    wall lattice has a contact-angle hysteresis of ~13 degrees (docs/validation.md)."""
    above = surface_tension.sessile(120, tend=0.012, model="cohesion", nr=6.5, zc=4.6)
    below = surface_tension.sessile(120, tend=0.012, model="cohesion")
    assert abs(above["error"]) < surface_tension.CONTACT_TOLERANCE, above["measured"]
    assert 100.0 < below["measured"] < 120.0 + surface_tension.CONTACT_TOLERANCE, below["measured"]
    assert below["base_radius"] < below["base_radius_start"] - 0.5 * surface_tension.DX, below["base_radius"]


def test_cohesion_sessile_drop_on_two_ranks_agrees_with_one():
    """The adhesion across a rank boundary: the R = 6 dx drop with the cohesion at 120 degrees,
    2 ms (the line moving), on 1 and 2 ranks. Height, atom count and kinetic energy agree to the
    round-off of the summation order (1e-12 allowed)."""
    one = surface_tension.sessile(120, ranks=1, nr=6, tend=0.002, model="cohesion")
    two = surface_tension.sessile(120, ranks=2, nr=6, tend=0.002, model="cohesion")
    for key in ("H", "n", "ke"):
        a, b = np.asarray(one[key]), np.asarray(two[key])
        assert a.shape == b.shape
        scale = np.max(np.abs(a))
        assert np.max(np.abs(a - b)) < 1e-12 * scale, (key, np.max(np.abs(a - b)) / scale)


@pytest.mark.validation
def test_flat_layer_bulk_pressure_settles_below_the_lattice_virial():
    """A flat periodic layer with the pairwise cohesion (in.slab, 20 layers of the simple cubic
    lattice, dx = 0.1 mm, sigma = 0.072; 50 ms, ~1 min): the EOS takes up the cohesion's bulk
    virial, -(n/6) sum_r r F(r) = -0.5615 sigma/dx = -404.3 Pa on the ideal lattice (0 in the
    continuum), as a compression. It does not hold the ideal lattice's value: settled over
    30-50 ms its core pressure is 0.79 of it (319-323 Pa), between the relaxed drops' cores
    (0.75) and the lattice (1): see FLAT_SETTLED_RANGE. A missing or doubled cohesion is far
    outside."""
    res = surface_tension.flat_layer(tend=surface_tension.FLAT_TEND)
    lo, hi = surface_tension.FLAT_SETTLED_RANGE
    assert lo < res["p_settled"] / res["lattice_prediction"] < hi, res


@pytest.mark.validation
def test_droplet_core_virial_pressure_is_the_stress_balance():
    """The measurement sph-laplace now uses (validation/virial.py): the resting droplet's core
    pressure from the atoms' virial (SPH pressure pairs + cohesion pairs + kinetic) against the
    pressure jump that the same per-atom stresses carry across the surface by the radial
    balance, 2 int (P_N - P_T)/r dr. Both are the mechanical pressure; they agree to the
    ringing's share (measured R = 8 dx: 216 Pa mean against 222 Pa, 2.6%; tolerance 5%). The
    droplet itself misses 2 sigma/R by +21% (docs/validation.md): not asserted here."""
    d = surface_tension.droplet(8, ndump=6, keep_snapshots=True, model="cohesion")
    jumps = [virial.drop_tension(s, surface_tension.SIGMA)[2] for s in d["snapshots"]]
    assert abs(d["virial"]["total"] / np.mean(jumps) - 1) < 0.05, (d["virial"], jumps)


def test_capillary_rise_set_up_holds_its_level_at_ninety_degrees():
    """The capillary-rise scene (in.capillary_rise: gap 8 dx, g 90 m/s^2, Jurin's height 10 dx at
    60 degrees) with contact_angle 90, 8 ms: no capillary force along the plates, so the column
    between them stays at the reservoir's level, and the level from the reservoir's pressure
    (z + p/(rho g)) stays at the start's 0.8 mm: checks the case's two measures, as the case takes
    them (means over the last 30%). Within 1 dx, a tenth of the Jurin height the 60 degree case
    asks for (the issue's 10%). Measured: the height within +-0.5 dx of 0 to 7 ms, then +0.6 and
    +1.8 dx in the last two samples as the level from the last snapshots dips to 6.6 and 5.5 dx
    (unexplained; the late mean of the height is ~0.2 dx). The case's second measure, by volume
    (the gap's and the outer compartments' liquid areas, no menisci at 90 degrees), holds the same
    1 dx: measured 0.0 dx to 6.5 ms, then -0.25 / -0.5 / -0.75 dx in the last three snapshots
    (late mean -0.25 dx). Those figures are the boundary particles' walls'; the case's face walls
    with the Laplace bound (RISE) hold it flat: by volume 0.0 dx to 8 ms (+0.32 dx at most over
    20 ms), the level 7.6-8.7 dx. The 60 degree rise itself does not pass yet (docs/validation.md)."""
    r = surface_tension.capillary_rise(theta=90, tend=0.008)
    late = r["t"] >= r["t"][-1] * 0.7
    assert abs(np.mean(r["height"][late])) < surface_tension.DX, r["height"][late]
    assert abs(np.mean(r["level"][late]) - surface_tension.RISE["zlevel"]) < surface_tension.DX, r["level"][late]
    late_v = r["t_snap"] >= r["t_snap"][-1] * 0.7
    assert abs(np.mean(r["height_volume"][late_v])) < surface_tension.DX, r["height_volume"][late_v]


def test_capillary_rise_climbs_with_face_walls():
    """The capillary-rise scene at 60 degrees (Jurin's height 10 dx) with the case's walls
    (`wall_force face surface_pressure laplace`: the walls at each liquid atom's own pressure,
    normal to their face, and the surface atoms bounded at their Laplace pressure), 7 ms at CI
    size: the column climbs, by volume, from the start's 2.67 dx (the flat start, menisci not
    yet formed) by more than 1 dx from 5 ms on (measured 4.05-4.62 dx over 5-7 ms, +1.38..+1.95
    dx), where the boundary particles' walls hold it at the start or below (2.35-3.5 dx with the
    same Laplace bound, docs/validation.md), and no atom is lost by then (the first 6 leave the
    side walls' menisci between 7 and 8 ms). The full rise (20-40 ms) is the case's."""
    r = surface_tension.capillary_rise(theta=60, tend=0.007, walls="face", spress="laplace")
    start, late = r["height_volume"][0], r["height_volume"][r["t_snap"] >= 0.005]
    assert abs(start / surface_tension.DX - 2.67) < 0.05, start / surface_tension.DX
    assert np.min(late) - start > surface_tension.DX, late / surface_tension.DX
    assert r["atoms"] == r["atoms_start"]


def test_face_walls_on_two_ranks_agree_with_one():
    """`wall_force face surface_pressure laplace` (one more state exchange after the bound)
    across a rank boundary: the capillary-rise scene at 60 degrees, 1 ms, on 1 and 2 ranks.
    The kinetic energy, the column's height from the record and the heights by volume from the
    snapshots agree to the round-off of the summation order (1e-12 relative allowed)."""
    over = dict(theta=60, tend=0.001, walls="face", spress="laplace")
    one = surface_tension.capillary_rise(ranks=1, **over)
    two = surface_tension.capillary_rise(ranks=2, **over)
    assert one["atoms"] == two["atoms"]
    for key in ("ke", "height", "height_volume"):
        a, b = np.asarray(one[key]), np.asarray(two[key])
        assert a.shape == b.shape
        scale = np.max(np.abs(a))
        assert scale > 0.0, key
        assert np.max(np.abs(a - b)) < 1e-12 * scale, (key, np.max(np.abs(a - b)) / scale)


def test_capillary_rise_meniscus_at_jurins_height_carries_its_weight():
    """Where the capillary rise's lift is (docs/validation.md, capillary rise, fifth round): the
    case's scene (face walls, Laplace bound, 60 degrees) started with the gap filled to Jurin's
    height (10 dx above the level the outer compartments' menisci leave, in.capillary_rise
    `zgap`), 4 ms at CI size. The menisci form without the column moving (by volume 9.67 ->
    9.67-9.73 dx, within 10% of Jurin's throughout), the gap's pressure is hydrostatic, and the
    surface tension's vertical force on the column above the plates' lower end is Jurin's
    2 sigma cos(theta) per unit depth: measured 1.05-1.09 x in the snapshots of 1-4 ms, mean
    1.07 (1.05 x over 1-11 ms of a longer run), held within the issue's 10% for the height (the
    lift sets the height in proportion), no atom lost (141 s on the loaded machine). The rising column from the flat start has 0.26 x of it once
    it tears (from 3 ms); that is the case's failure, not tested here."""
    par = surface_tension.RISE
    dx, jurin = surface_tension.DX, surface_tension.jurin_height(par["w"], par["g"], par["theta"])
    meniscus = surface_tension.SIGMA * math.cos(math.radians(par["theta"])) / (surface_tension.RHO0 * par["g"])
    level = par["zlevel"] - 2 * meniscus / (par["xres"] - par["w"] / 2 - 3 * dx)
    r = surface_tension.capillary_rise(theta=60, tend=0.004, ndump=8, zgap=level + jurin)
    assert r["atoms"] == r["atoms_start"]
    assert np.all(np.abs(r["height_volume"] / jurin - 1) < 0.10), r["height_volume"] / dx
    formed = r["t_snap"] >= 0.001
    lift = np.mean(r["lift"][formed]) / r["jurin_lift"]
    assert abs(lift - 1) < 0.10, r["lift"] / r["jurin_lift"]
