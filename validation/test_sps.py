"""Single-particle sedimentation against the exact Stokes / Di Felice solution.

Tolerance 1%: the paper's 0.3-1% after the onset (Robinson et al. 2014, section 3.2).
The default suite runs the resolutions that finish in seconds; the full sweep is
`make validate` (validation/sweep_sps.py, docs/validation.md)."""
import numpy as np
import pytest

import sps


# h_c/d: the coupling width. Two-way coupling spreads the grain's reaction over the
# coupling kernel, and the fluid it drags along lowers the slip by ~3% (3 d/h_c)^3
# (measured, docs/validation.md); h_c >= 5 d keeps that below 1%.
@pytest.mark.parametrize("coupling,drag,hd,hc_over_d", [
    ("one-way", "stokes", 3.0, 3.0),
    ("one-way", "difelice", 3.0, 3.0),
    ("two-way", "stokes", 6.0, 6.0),
    ("two-way", "stokes", 3.0, 5.0),
])
def test_sps_velocity_matches_exact(tmp_path, coupling, drag, hd, hc_over_d):
    res = sps.run(coupling, drag, hd, workdir=tmp_path, hcfactor=hc_over_d / hd)
    assert res["error"] <= sps.TOLERANCE, res
    # the fluid must be at rest at release: below 1% of u_t at the grain
    assert res["residual_fluid_speed_over_ut"] < 0.01, res
    # hydrostatic pressure within 1% of rho g depth
    assert res["hydrostatic_error"] <= sps.HYDRO_TOLERANCE, res


@pytest.mark.parametrize("ranks", [2, 4])
def test_sps_ranks_match_one(tmp_path, ranks):
    """The grain trajectory on 2 and 4 ranks equals 1 rank to 1e-10 relative."""
    one = sps.run("two-way", "stokes", 6.0, ranks=1, workdir=tmp_path / "np1")
    two = sps.run("two-way", "stokes", 6.0, ranks=ranks, workdir=tmp_path / "npN")
    v1, v2 = one["_series"][1], two["_series"][1]
    assert v1.shape == v2.shape
    rel = np.max(np.abs(v1 - v2) / np.abs(v1).max())
    assert rel <= 1e-10, rel


def read_dump(path):
    lines = path.read_text().splitlines()
    i = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS"))) + 1
    a = np.array([[float(x) for x in l.split()] for l in lines[i:]])
    return a[np.argsort(a[:, 0])]


def test_substeps_keep_the_settling_grain(tmp_path):
    """fix sphdem/fluid substeps 3: the fluid still steps at 0.3 h/c, the grain at a third of it.
    Every force on the liquid comes as an impulse at the fluid steps, so it moves as with the
    step 3 dt: its settled column at release (the same number of fluid steps) is the same per
    atom to the dump's 6 digits (pressure within 1e-5 of its largest value; gravity taken every
    step instead gave a 2.4% hydrostatic error, a setup that missed gravity's weight 1%).
    The grain's drag takes its mean velocity over the fluid step: the velocity at the fluid
    step would be (N - 1) dt g/2 = 2.1% of u_t too fast, and the grain that much slower;
    the grains' velocities at N = 3 and 1 agree within 0.5% of u_t (measured 0.001%)."""
    runs = {n: sps.run("two-way", "stokes", 6.0, workdir=tmp_path / f"n{n}", tsettle=0.0102, substeps=n)
            for n in (1, 3)}
    a, b = (read_dump(tmp_path / f"n{n}" / "sps_hydrostatic.dump") for n in (1, 3))
    assert a.shape == b.shape
    assert np.abs(a[:, 2] - b[:, 2]).max() <= 1e-5 * np.abs(a[:, 2]).max()   # pressure
    assert np.abs(a[:, 1] - b[:, 1]).max() <= 1e-6 * 0.006                   # z, column depth 6 mm
    res = runs[3]
    assert res["error"] <= sps.TOLERANCE and res["residual_fluid_speed_over_ut"] < 0.01, res
    v1, v3 = runs[1]["_series"][1], res["_series"][1]
    assert v1.shape == v3.shape
    assert np.abs(v3 - v1).max() <= 0.005 * res["v_exact_end"]


@pytest.mark.validation
@pytest.mark.parametrize("coupling,drag,hc_over_d", [
    ("one-way", "stokes", 2.0), ("two-way", "stokes", 5.0), ("two-way", "difelice", 5.0)])
def test_sps_h_over_d_2(tmp_path, coupling, drag, hc_over_d):
    res = sps.run(coupling, drag, 2.0, workdir=tmp_path, hcfactor=hc_over_d / 2.0)
    assert res["error"] <= sps.TOLERANCE, res
    assert res["residual_fluid_speed_over_ut"] < 0.01, res
    assert res["hydrostatic_error"] <= sps.HYDRO_TOLERANCE, res


# Water-glycerol as the paper ran it (1150 kg/m3, 8.9e-3 Pa s): t_d = 0.156 ms and
# u_t = 8.27e-4 m/s, ten times smaller than in water, so the step must resolve the shorter
# t_d as it does in water (t_d/dt = 26: c = 30 m/s at h/d = 6; at the default 3 m/s the step
# is t_d/2.6, the drag relaxation guard stops it, and at 6 m/s the onset is 3.5% off).
GLYCEROL = {"rhof": 1150.0, "mu": 8.9e-3, "csound": 30.0}


@pytest.mark.parametrize("coupling,drag", [("two-way", "stokes"), ("one-way", "stokes"), ("two-way", "difelice")])
def test_sps_in_water_glycerol(tmp_path, coupling, drag):
    """The paper's 1% in the viscous liquid (measured 0.91%, 0.93%, 0.86%, the onset's; at
    10 t_d +0.51% two-way against +0.16% one-way: the difference is the grain's own reaction,
    0.31% by core/sph/self_induced.h at h_c = 6 d)."""
    res = sps.run(coupling, drag, 6.0, workdir=tmp_path, **GLYCEROL)
    assert res["error"] <= sps.TOLERANCE, res
    assert res["residual_fluid_speed_over_ut"] < 0.01, res
    assert res["hydrostatic_error"] <= sps.HYDRO_TOLERANCE, res


def test_two_way_in_air_warns_with_what_to_change(tmp_path):
    """Air (1.18 kg/m3, 1.86e-5 Pa s): the kernel's viscous time h_c^2/nu = 23 ms is a third
    of t_d = 75 ms, so the grain's own reaction reaches its steady share, 0.23 d/h_c = 3.8%
    at h_c = 6 d (the issue's measurement: 3.8% Stokes); the coupling says so and names
    h_c = 22.9 d for 1%, or one-way coupling. (The fall itself is not run: 10 t_d at
    u_t = 0.73 m/s is half a metre, 90 columns.) Water at the same h_c: 0.36%, no warning."""
    from common import SCRIPTS, run_liggghts
    short = {"hd": 6.0, "tsettle": 2e-4, "nrelax": 0.002}
    _, air, _ = run_liggghts(SCRIPTS / "sedimentation" / "in.sps", dict(short, rhof=1.18, mu=1.86e-5),
                             workdir=tmp_path / "air")
    warnings = [l for l in air.stdout.splitlines() if "two-way coupling with hc" in l]
    assert len(warnings) == 1, air.stdout[-2000:]
    for w in ["Fix sphdem/couple (id cpl)", "hc = 0.0006 (d = 0.0001)", "about 3.8% fast", "t_d = 0.0746",
              "hc >= 0.0022", "= 22.9 d for 1%", "'coupling one-way'"]:
        assert w in warnings[0], (w, warnings[0])
    _, water, _ = run_liggghts(SCRIPTS / "sedimentation" / "in.sps", short, workdir=tmp_path / "water")
    assert "two-way coupling with hc" not in water.stdout


def test_grain_in_air_follows_the_derived_self_induced_slip(tmp_path):
    """Air (1.18 kg/m3, 1.86e-5 Pa s), h/d = h_c/d = 6, for the 0.3 t_d (22 ms) that the 6 mm
    column allows before the grain nears the floor. One-way coupling follows the exact Stokes
    fall within 0.15% over 0.1-0.3 t_d (measured -0.11% to -0.04%: the onset's lag). Two-way
    minus one-way is the grain's own reaction read back, which validation/self_induced.py
    derives with no fitted constant (the unsteady Stokes response of the periodic column to
    the reaction spread over the kernel, filtered by the grain's relaxation, read where the
    grain has moved to): 0.062, 0.177, 0.286% at 0.1, 0.2, 0.3 t_d against 0.067, 0.193,
    0.312% measured. Within 15% of the derived value (measured +8%, +9%, +9%; the derivation
    leaves out the floor and the free surface, 1.2 mm above the grain at release; read at the
    fixed point it gave 0.063, 0.191, 0.355%, -12% at 0.3 t_d, where the grain has fallen
    2.2 mm, 3.7 h_c)."""
    import self_induced
    from common import SCRIPTS, run_liggghts
    rho_f, mu = 1.18, 1.86e-5
    t_d = sps.relaxation_time(mu)
    at = np.array([0.1, 0.2, 0.3])
    fall = {}
    for coupling in ("one-way", "two-way"):
        wd, _, _ = run_liggghts(SCRIPTS / "sedimentation" / "in.sps",
                                {"hd": 6.0, "rhof": rho_f, "mu": mu, "nrelax": 0.31, "coupling": coupling},
                                workdir=tmp_path / coupling)
        data = np.loadtxt(wd / "sps_velocity.dat", comments="#")
        assert data[-1, 0] >= 0.3 * t_d, data[-3:]
        fall[coupling] = np.interp(at * t_d, data[:, 0], -data[:, 1])
    exact = sps.exact_velocity(at * t_d, "stokes", rho_f, mu)
    one_way = fall["one-way"] / exact - 1
    assert np.all(np.abs(one_way) <= 0.0015), one_way
    own = (fall["two-way"] - fall["one-way"]) / exact
    derived, _ = self_induced.grain_error(sps.D, 6 * sps.D, rho_f, mu, at)
    assert np.all(np.abs(own / derived - 1) <= 0.15), (own, derived)


@pytest.fixture(scope="module")
def periodic_water(tmp_path_factory):
    """in.sps periodic in z (zperiodic yes) and walled, water, h/d = h_c/d = 6: the walled
    column two-way, the periodic one two-way and one-way."""
    root = tmp_path_factory.mktemp("sps_periodic")
    return {"walled": sps.run("two-way", "stokes", 6.0, workdir=root / "walled"),
            "two-way": sps.run("two-way", "stokes", 6.0, workdir=root / "tw", zperiodic=True),
            "one-way": sps.run("one-way", "stokes", 6.0, workdir=root / "ow", zperiodic=True)}


def test_periodic_column_in_water_matches_the_walled_one(periodic_water):
    """The column periodic in z too: no floor, no free surface, no hydrostatic pressure; the
    weight the floor carried is the mean pressure gradient, applied as forces, and the slip
    against the fluid's mean is compared with the exact fall of the reduced mass (1 - 1.4e-5
    of the grain's in water). Two-way it meets the 1% of the walled column (measured 0.44%
    over [t_d, 10 t_d], the walled 0.63%: the periodic grain's buoyancy is exact, the walled
    one's the discrete hydrostatic field's, 0.7% off at the grain's depth), and at 10 t_d the
    two agree within 0.2% (measured +0.12%: one-way +0.040% periodic against -0.054% walled,
    and the grain's own reaction 0.398% against 0.369%: its images in z, 6 mm apart, against
    the floor 4.8 mm below and the free surface 1.2 mm above)."""
    walled, periodic = periodic_water["walled"], periodic_water["two-way"]
    assert periodic["error"] <= sps.TOLERANCE, periodic
    assert periodic["residual_fluid_speed_over_ut"] < 0.01, periodic
    assert 0.9999 < periodic["reduced_mass_over_grain"] < 1.0, periodic
    assert abs(periodic["v_end"] / walled["v_end"] - 1) <= 0.002, (periodic, walled)


def test_periodic_column_reads_back_the_derived_own_reaction(periodic_water):
    """Two-way minus one-way at 10 t_d in the periodic water column is the grain's own reaction
    read back: validation/self_induced.py derives it with nothing fitted for this column
    (periodic in z with the height 6 mm, the grain's motion through the fluid included):
    0.435%; measured 0.398% (-8.5%). Within 15% of it. One-way follows the exact fall within
    0.15% over the window (measured 0.085%: the onset's lag)."""
    import self_induced
    one, two = periodic_water["one-way"], periodic_water["two-way"]
    assert one["error"] <= 0.0015, one
    own = (two["v_end"] - one["v_end"]) / one["v_exact_end"]
    derived, _ = self_induced.grain_error(sps.D, 6 * sps.D, sps.RHO_F, sps.MU, [10.0], height=6e-3)
    assert abs(own / derived[0] - 1) <= 0.15, (own, derived)


def test_periodic_column_ranks_match_one(tmp_path):
    """The periodic column on 2 ranks: the grain's slip equals 1 rank's to 1e-10 relative."""
    one = sps.run("two-way", "stokes", 6.0, ranks=1, workdir=tmp_path / "np1", zperiodic=True)
    two = sps.run("two-way", "stokes", 6.0, ranks=2, workdir=tmp_path / "np2", zperiodic=True)
    v1, v2 = one["_series"][1], two["_series"][1]
    assert v1.shape == v2.shape
    assert np.max(np.abs(v1 - v2) / np.abs(v1).max()) <= 1e-10


AIR = {"rhof": 1.18, "mu": 1.86e-5}


@pytest.fixture(scope="module")
def air_in_periodic_columns(tmp_path_factory):
    """The grain in air (1.18 kg/m3, 1.86e-5 Pa s) to 10 t_d = 0.75 s, a fall of half a metre,
    in columns periodic in z: h/d = h_c/d = 6 in the 4 x 4 x 6 mm column (one-way Stokes and
    Di Felice, two-way Stokes; two-way also 12 mm high), and h_c = h = 23 d in a 12.27 mm cube (one-way and two-way
    Stokes; the kernel's support, 4.6 mm, does not fit the 4 mm column). c = 3 m/s."""
    root = tmp_path_factory.mktemp("sps_air")
    cube = {"width": 0.012267, "depth": 0.012267}
    runs = {"ow-stokes": ("one-way", "stokes", 6.0, {}), "ow-difelice": ("one-way", "difelice", 6.0, {}),
            "tw-stokes": ("two-way", "stokes", 6.0, {}), "tw-stokes-12": ("two-way", "stokes", 6.0, {"depth": 0.012}),
            "ow-23": ("one-way", "stokes", 23.0, cube), "tw-23": ("two-way", "stokes", 23.0, cube)}
    return {name: sps.run(c, drag, hd, workdir=root / name, zperiodic=True, **AIR, **extra)
            for name, (c, drag, hd, extra) in runs.items()}


def _relative_at(res, times):
    t, v, exact = res["_series"]
    t_d = res["t_d"]
    return np.interp(np.asarray(times) * t_d, t, v) / np.interp(np.asarray(times) * t_d, t, exact) - 1


@pytest.mark.validation
@pytest.mark.parametrize("name", ["ow-stokes", "ow-difelice", "ow-23"])
def test_grain_in_air_one_way_follows_the_exact_fall(air_in_periodic_columns, name):
    """One-way coupling in air over [t_d, 10 t_d]: the paper's 1%; measured 0.058% (Stokes),
    0.047% (Di Felice), 0.022% (h = 23 d). (1541, 1449 and 178 s on a shared core.)"""
    res = air_in_periodic_columns[name]
    assert res["error"] <= sps.TOLERANCE, res
    assert res["residual_fluid_speed_over_ut"] < 0.01, res


@pytest.mark.validation
@pytest.mark.parametrize("name,hc_over_d,width,height", [("tw-stokes", 6.0, 4e-3, 6e-3), ("tw-stokes-12", 6.0, 4e-3, 0.012),
                                                         ("tw-23", 23.0, 0.012267, 0.012267)])
def test_grain_in_air_two_way_reads_back_its_moving_reaction(air_in_periodic_columns, name, hc_over_d, width, height):
    """Two-way minus one-way at 1, 3 and 10 t_d is the grain's own reaction read back, which
    validation/self_induced.py derives with nothing fitted for the periodic column and the grain
    moving through the fluid (docs/theory.md, "The grain moves on"): at h_c = 6 d 0.80, 1.84,
    2.34% against 0.85, 2.04, 2.66% measured (+7, +11, +14%); in the column twice as high, where
    the grain meets its trail half as often, 0.60, 1.09, 1.36% against 0.62, 1.15, 1.40% (+4,
    +6, +3%); at h_c = 23 d in the 12.27 mm cube
    0.061, 0.32, 0.76% against 0.063, 0.35, 0.89% (+4, +10, +17%). Within 20% of it. The fixed
    point's derivation (the grain reading the fluid where its reaction acted: 1.74, 4.38,
    5.44% at 6 d) is twice the measurement: it must miss by more than 40%. At h_c = 23 d the
    two-way fall meets the paper's 1% (measured 0.92% over the window, the largest at 10 t_d).
    (1883, 1825 and 196 s on a shared core.)"""
    import self_induced
    times = [1.0, 3.0, 10.0]
    one = air_in_periodic_columns["ow-stokes" if hc_over_d == 6.0 else "ow-23"]
    two = air_in_periodic_columns[name]
    own = _relative_at(two, times) - _relative_at(one, times)
    moving, _ = self_induced.grain_error(sps.D, hc_over_d * sps.D, AIR["rhof"], AIR["mu"], times, width=width,
                                         height=height)
    assert np.all(np.abs(own / moving - 1) <= 0.2), (own, moving)
    if hc_over_d == 6.0:
        fixed, _ = self_induced.grain_error(sps.D, hc_over_d * sps.D, AIR["rhof"], AIR["mu"], times, width=width,
                                            height=height, moving=False)
        assert own[-1] < 0.6 * fixed[-1], (own, fixed)
    else:
        assert two["error"] <= sps.TOLERANCE, two
