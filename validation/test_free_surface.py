"""Free surface of SPH water (issue: SPH-DEM part 2, boundaries): a resting pool stays at rest."""
import numpy as np
import pytest

from common import SCRIPTS, run_liggghts

H_SMOOTH = 1.5 * 6.6667e-4  # h of in.pool's default spacing


def test_resting_pool_stays_at_rest(tmp_path):
    """10 mm of water on a floor of boundary particles, free surface on top, hydrostatic
    start, 1 s: the surface layer moves less than 1% of h (issue), as a whole (no clumping:
    the spread of its displacements below 1% of h too). Measured: 2.4e-7 m = 0.02% of h,
    largest speed 1.4e-4 m/s, the column's acoustic breathing."""
    wd, _, _ = run_liggghts(SCRIPTS / "free_surface" / "in.pool", {}, workdir=tmp_path)
    data = np.loadtxt(wd / "pool_surface.dat", comments="#")
    t, dz_min, dz_max, speed = data[:, 0], data[:, 2], data[:, 3], data[:, 4]
    assert t[-1] > 0.99
    assert np.all(np.isfinite(data))
    assert max(np.abs(dz_min).max(), np.abs(dz_max).max()) < 0.01 * H_SMOOTH
    assert (dz_max - dz_min).max() < 0.01 * H_SMOOTH
    assert speed.max() < 1e-2  # far below sqrt(g H) = 0.31 m/s, the speed of any real motion


@pytest.mark.long  # started first (conftest.py)
def test_water_in_a_cylindrical_cup_stays_inside_and_at_rest(tmp_path):
    """Walls of boundary particles cut from the lattice with regions (a floor and a
    cylinder, the cell's geometry): after the 0.1 s in which the surface next to the
    staircased wall adjusts (about 2% of h), no particle leaves the cup and the surface
    layer creeps by less than 2% of h over 0.4 s (measured 1.1%: the staircase, not the
    free surface, which holds 0.02% in the periodic pool). Speeds stay below 1e-3 m/s,
    0.4% of sqrt(g H)."""
    wd, _, _ = run_liggghts(SCRIPTS / "free_surface" / "in.cylinder", {}, workdir=tmp_path)
    data = np.loadtxt(wd / "cylinder_surface.dat", comments="#")
    dz, speed, rmax = data[:, 1:3], data[:, 3], data[:, 4]
    h = 1.5 * 5e-4
    assert np.all(np.isfinite(data))
    assert rmax.max() < 3e-3  # inside the wall's inner radius
    assert np.abs(dz).max() < 0.02 * h
    assert speed.max() < 1e-3


def test_standing_gravity_wave_has_the_linear_frequency(tmp_path):
    """A standing gravity wave, L = 4 mm in 4.5 mm of water (in.wave: the column and the
    wave of the Rayleigh-Taylor scene), seeded with its linear mode: the period from the
    zero crossings of the mode's amplitude is 2 pi / sqrt(g k tanh(kH)) (Lamb, section 227)
    within 1%. What the model adds to the linear theory: the weak compressibility,
    (omega/(c k))^2 = 0.3% at c = 1.5 m/s, and the amplitude, (k a)^2 = 0.2% at a =
    V/omega = 24 um; the rest is the discretisation at k h = 0.31. Measured: -0.005%.

    The same run's damping (the amplitude's rate, fitted with the frequency as a damped cosine):
    the Morris viscosity dissipates mu |grad u|^2, half of the stress-free surface's 2 mu e:e for
    this potential flow, so it damps at nu k^2 = 2.20 /s, not Lamb's 3.98 /s (2 nu k^2 = 4.39 less
    the surface's vorticity layer; docs/validation.md). Measured 2.05 /s over 70 ms (2.13 over
    100 ms, the fit window's spread): within 10% of nu k^2."""
    import viscosity
    wd, proc, _ = run_liggghts(SCRIPTS / "free_surface" / "in.wave", {"tend": 0.07}, workdir=tmp_path)
    data = np.loadtxt(wd / "wave_amplitude.dat", comments="#")
    t, w = data[:, 0], data[:, 1]
    assert np.all(np.isfinite(w))
    cross = [t[i] - w[i] * (t[i + 1] - t[i]) / (w[i + 1] - w[i]) for i in range(len(w) - 1) if w[i] * w[i + 1] < 0]
    assert len(cross) >= 3, cross   # three crossings: two half periods
    half = np.diff(cross)
    omega = np.pi / half.mean()
    k = 2 * np.pi / 4e-3
    H = round(4.5e-3 / 1.3333333e-4) * 1.3333333e-4
    expected = np.sqrt(9.81 * k * np.tanh(k * H))
    assert abs(omega / expected - 1) < 0.01, (omega, expected, cross)
    gamma, _ = viscosity.fit_damped_cosine(t, w)
    nu = 8.9e-4 / 1000
    assert abs(gamma / (nu * k * k) - 1) < 0.1, gamma


@pytest.mark.validation
def test_standing_gravity_wave_damps_at_lambs_rate_with_the_stress_viscosity(tmp_path):
    """in.wave with `viscosity stress` (the viscous stress's own dissipation, 2 mu e:e), 100 ms:
    the amplitude damps at the exact linear rate of deep water (Lamb, sec. 349; the no-slip
    floor at k H = 7.1 adds 2e-5 /s) and oscillates at its frequency. Measured 3.90 /s against
    3.98 (-1.8%; 3.84 over 70 ms, the fit window's spread) and omega within 0.003%. Tolerance
    5% on the rate (the window's spread and margin), 0.5% on omega. 2.5 min on one core."""
    import viscosity
    wd, _, _ = run_liggghts(SCRIPTS / "free_surface" / "in.wave", {"tend": 0.1, "visc": "stress"}, workdir=tmp_path)
    data = np.loadtxt(wd / "wave_amplitude.dat", comments="#")
    gamma, omega = viscosity.fit_damped_cosine(data[:, 0], data[:, 1])
    g_exact, om_exact = viscosity.lamb_deep_water_root(8.9e-7, 2 * np.pi / 4e-3)
    assert abs(gamma / g_exact - 1) < 0.05, (gamma, g_exact)
    assert abs(omega / om_exact - 1) < 0.005, (omega, om_exact)


DAM_SCRIPT = """atom_style   granular
atom_modify  map array
communicate  single vel yes
boundary     f p f
newton       off
units        si
region       box block 0 0.02 0 0.002 -0.0006 0.012 units box
create_box   3 box
lattice      sc 0.0002 origin 0.5 0.5 0.5
region       water block 0 0.006 INF INF 0 0.006 units box
region       floor block INF INF INF INF -0.0006 0 units box
create_atoms 2 region water
create_atoms 3 region floor
group        fluid type 2
group        floor type 3
group        sph type 2 3
set          group sph diameter 0.0002
set          group sph mass 8e-9
fix          m1 all property/global youngsModulus peratomtype 1e7 1e7 1e7
fix          m2 all property/global poissonsRatio peratomtype 0.3 0.3 0.3
fix          m3 all property/global coefficientRestitution peratomtypepair 3 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5
fix          m4 all property/global coefficientFriction peratomtypepair 3 0.3 0.3 0.3 0.3 0.3 0.3 0.3 0.3 0.3
pair_style   sphdem viscosity laminar
pair_coeff   * *
neighbor     0.00005 bin
fix          fl sph sphdem/fluid rho0 1000 mu 8.9e-4 soundspeed 3 init hydrostatic 0.006 9.81 boundary floor
fix          grav all gravity 9.81 vector 0 0 -1
fix          move fluid nve
timestep     1e-5
run          0
write_dump   all custom p.dump id type x y z f_fl[2] modify sort id format "%d %d %.17g %.17g %.17g %.17g"
"""


def test_hydrostatic_start_of_a_column_beside_a_dry_floor(tmp_path):
    """init hydrostatic for a liquid that does not span the box: a 6 mm column of water over
    the left 6 mm of a 20 mm floor of boundary particles. The liquid and the floor under it
    carry the pressure of their depth below the column's surface; the floor beyond the
    kernel's reach of the column is dry, at zero pressure (it had the 6 mm column's ~60 Pa)."""
    import numpy as np
    from common import run_liggghts
    script = DAM_SCRIPT
    (tmp_path / "in.dam").write_text(script)
    run_liggghts(tmp_path / "in.dam", workdir=tmp_path, timeout=120)
    a = np.loadtxt(tmp_path / "p.dump", skiprows=9)  # id type x y z P
    floor, water = a[a[:, 1] == 3], a[a[:, 1] == 2]
    dry = floor[floor[:, 2] > 0.006 + 0.0012]  # beyond 2h = 0.6 mm plus a column of the bins
    assert len(dry) > 1000 and np.all(dry[:, 5] == 0.0)
    # under the column and in it: rho0 g depth <= P <= rho(P) g depth (Tait: rho/rho0 - 1 ~
    # P/(gamma B), B = rho0 c0^2/gamma = 1285.7 Pa): the relative excess lies in [0, P/(gamma B)]
    for part in (floor[floor[:, 2] < 0.005], water):
        depth = 0.006 - part[:, 4]
        excess = part[:, 5] / (1000 * 9.81 * depth) - 1
        assert np.all(excess >= -1e-12) and np.all(excess <= part[:, 5] / (7 * 1285.714) + 1e-12), excess.max()
