"""Rayleigh-Taylor instability: the reference dispersion relation (issue: SPH-DEM part 2)."""
import math

import numpy as np
import pytest

import rti

# The CI runs of in.rti and in.rti_fluid take half the columns' width along y (wy 5e-4: 4
# liquid spacings dx instead of 8). The wave is uniform along y and both lattices have period
# dx there (the grains' sy = dx), so the full width is two copies of the half, and the half
# width, wider than the coupling's support 2 h_c = 3 dx, gives no atom its own image: the same
# run to round-off at half the cost (docs/validation.md, "CI runs at half the width"). The
# validation runs and the recorded runs keep the full width.
HALF_WIDTH = {"wy": 5e-4}


@pytest.mark.parametrize("mu1,mu2", [(1e-6, 1e-6), (1e-6, 5e-6)])
def test_inviscid_limit(mu1, mu2):
    # nu k^2 / n ~ 1e-4: the viscous correction is of order sqrt(nu k^2 / n) ~ 1%
    # (Chandrasekhar sec. 94), so n must be within 2% of sqrt(g k A), and below it
    k, rho1, rho2 = 3000.0, 1000.0, 1300.0
    inviscid = math.sqrt(rti.G * k * (rho2 - rho1) / (rho1 + rho2))
    n = rti.growth_rate(k, rho1, rho2, mu1, mu2)
    assert 0.98 * inviscid < n < inviscid


@pytest.mark.parametrize("mu1,mu2", [(1e4, 1e4), (1e4, 5e4), (3e4, 1e4)])
def test_viscous_limit(mu1, mu2):
    # Stokes limit n = g (rho2 - rho1) / (2 k (mu1 + mu2)) for any viscosity ratio; at
    # k = 10, n / (nu k^2) ~ 1e-4 and the relation agrees to 1e-5 (measured)
    k, rho1, rho2 = 10.0, 1000.0, 1300.0
    stokes = rti.G * (rho2 - rho1) / (2 * k * (mu1 + mu2))
    assert rti.growth_rate(k, rho1, rho2, mu1, mu2) == pytest.approx(stokes, rel=1e-4)


def test_layer_reference_values():
    # the default layer (eps 0.79, L = 4 mm): inviscid 45.4 /s; water's viscosity takes
    # 11% off, the Krieger viscosity (x1.87) a little more
    k = 2 * math.pi / 4e-3
    n_k, n_w = rti.layer_growth_rate(0.7936, k), rti.layer_growth_rate(0.7936, k, krieger=False)
    assert rti.krieger_viscosity(0.7936) / rti.MU == pytest.approx(1.87, rel=0.01)
    assert n_k < n_w < 45.5
    assert n_w == pytest.approx(40.4, rel=0.01)


def test_stable_stratification_is_rejected():
    with pytest.raises(ValueError):
        rti.growth_rate(1000.0, 1300.0, 1000.0, 1e-3, 1e-3)


def test_body_force_relation_limits():
    # equal inertia: n^2 = g k extra / 2 without viscosity; water's viscosity at k = 1571
    # (nu k^2 = 2.2 /s) takes 11.6% off at extra = 0.315 (the viscous boundary layer at the
    # interface, as for the layer above)
    k = 2 * math.pi / 4e-3
    assert rti.body_force_growth_rate(k, 0.315, mu=1e-9) == pytest.approx(math.sqrt(rti.G * k * 0.315 / 2), rel=1e-3)
    assert rti.body_force_growth_rate(k, 0.315) == pytest.approx(43.5, rel=0.005)


@pytest.mark.long  # started first (conftest.py)
def test_heavy_water_grows_at_the_viscous_rate(tmp_path):
    """The SPH water alone (in.rti_fluid, difference form): growth rate within
    rti.FLUID_TOLERANCE of Chandrasekhar's relation (the tolerance's reasons are beside it)."""
    res = rti.run_fluid(workdir=tmp_path, **HALF_WIDTH)
    assert res["passed"], res


# session scope: under pytest-xdist the two tests that share it run on one worker (their
# xdist_group), maybe with other modules' tests between them, which would end a module scope
@pytest.fixture(scope="session")
def suspension_one_rank(tmp_path_factory):
    return rti.run_record(workdir=tmp_path_factory.mktemp("rti1"), **HALF_WIDTH)


@pytest.mark.long  # started first (conftest.py)
@pytest.mark.xdist_group("rti_suspension")  # one worker runs the shared 1-rank run
def test_suspension_layer_grows_at_the_mixtures_rate(suspension_one_rank):
    """The particle-laden layer above clear water (in.rti, the issue's case) in the record's
    configuration (rti.RECORD: the eigenmode seed, the residual reaction, the mixture's
    continuity): growth rate over 22-60 ms within rti.LINEAR_TOLERANCE of the mixture's linear
    problem of the same column, seed and window (measured 43.14 against 43.57 /s, -1.0%;
    docs/validation.md, "Sixth round"; with the published reaction, the fifth round's record,
    43.37, -0.5%). Krieger's relation (39.32 /s) is not the model's continuum: the model has no
    particle stress."""
    res = suspension_one_rank
    print(f"rti: {res['growth_rate']:.2f} /s against {res['growth_rate_expected']:.2f} ({res['signed_error']:+.2%})")
    assert res["passed"], res


@pytest.mark.xdist_group("rti_suspension")  # one worker runs the shared 1-rank run
def test_suspension_layer_is_the_same_on_two_ranks(suspension_one_rank, tmp_path):
    """The decomposition changes only the order of the sums: the first 10 ms on 2 ranks give
    the 1-rank wave of the record's configuration (the grains' displacement and velocity
    amplitudes, every output step) to 1e-9 of its largest value (measured over 20 ms 1.7e-14
    and 1.3e-13 with the residual reaction, 1.2e-14 and 1.7e-13 with the published one, at the
    full width; over 20 ms at the CI's half width 5.5e-14 and 2.0e-13, over 10 ms 4.9e-14 and
    1.8e-13: round-off, which the flow amplifies only slowly). 10 ms are 250 steps, each
    exchanging the reaction's columns and the mixture's flux across the decomposition, as
    the 2 mm column's 10 ms below. With the residual reaction each grain's fit sums run
    on its owner over the local and ghost liquid of its kernel, and its gradient and centroid
    (an offset from the grain, right for a periodic image) reach the ghost grains with the other
    reaction columns (the 2 mm column for 10 ms: 2.6e-14, 2.0e-13 and, for the liquid's largest
    speed, 3.2e-13)."""
    res = rti.run(ranks=2, workdir=tmp_path, tend=0.01, fit=False, **rti.RECORD, **HALF_WIDTH)
    one = suspension_one_rank["_series"]
    two = res["_series"]
    assert len(two) >= 17 and np.all(np.isfinite(two)), two
    np.testing.assert_array_equal(two[:, 0], one[:len(two), 0])
    for col in (1, 2):
        scale = np.abs(one[:len(two), col]).max()
        print(f"column {col}: largest 1-2 rank difference {np.abs(two[:, col] - one[:len(two), col]).max() / scale:.1e} of the largest")
        assert np.abs(two[:, col] - one[:len(two), col]).max() <= 1e-9 * scale, (col, two, one)


@pytest.mark.long  # started first (conftest.py)
def test_record_runs_past_the_late_runaway(tmp_path):
    """The late runaway (docs/validation.md, "The late failure"), in the 2 mm column
    (in.rti -var width 2e-3, k h = 0.63) in the fifth round's record configuration (the
    eigenmode seed, the published reaction, the mixture's continuity; the record's since the
    sixth round has the residual reaction, whose wave in this column is 0.905 of the linear
    problem's at 40 ms and its split 3.68 against 4.58: its coupling viscosity, 0.30 mu at this
    wavelength, grows as k^2; docs/validation.md, "Sixth round"), to 85 ms. With the
    liquid's continuity (the same seed and reaction) the liquid's largest speed passes 5 mm/s
    at 59 ms and 20 mm/s at 65 ms (the run stops at 100 ms, h past hmax) and its top rows'
    mode turns the wave's amplitude over by 42 ms; with the mixture's continuity the grains
    leaving the layer's top face change no pressure at zero mixture flux. Asked: (1) the
    liquid's largest speed over the wave's velocity amplitude |W| stays over 60-85 ms at or
    below its median over 35-45 ms (measured 3.25 against 4.63; the liquid's continuity
    3285 against 7.6); (2) the wave is the mixture's linear problem's of this column, A within
    10% of it at 20 and 40 ms (measured 0.953, 0.951: the column's k h is twice the full
    column's, where the record is within 1.2%; the liquid's continuity gives 0.05 at 40 ms),
    and the lower half's amplitude over the upper half's within 15% of the linear one's (4.24,
    4.13 against 4.38, 4.58: -3%, -10%). From ~90 ms (k A of the lower half 0.25) the liquid departs
    from the wave here too (docs/validation.md, "Fifth round")."""
    res = rti.run_record(workdir=tmp_path, width=2e-3, tend=0.085, reaction="mean", **HALF_WIDTH)
    series, (t_lin, lin) = res["_series"], res["_linear"]
    assert series[-1, 0] >= 0.0845 and np.all(np.isfinite(series)), series[-3:]
    t = series[:, 0]
    speed_over_wave = series[:, 4] / np.abs(series[:, 2])
    early = float(np.median(speed_over_wave[(t >= 0.035) & (t <= 0.045)]))
    late = float(speed_over_wave[t >= 0.06].max())
    print(f"liquid's largest speed over |W|: {late:.2f} over 60-85 ms, {early:.2f} over 35-45 ms")
    assert late <= early, series
    for time in (0.02, 0.04):
        row = series[np.argmin(np.abs(t - time))]
        ratio = row[1] / np.interp(row[0], t_lin, lin["A"])
        split = row[5] / row[6]
        split_linear = np.interp(row[0], t_lin, lin["A_lower_half"]) / np.interp(row[0], t_lin, lin["A_upper_half"])
        print(f"{row[0] * 1e3:.1f} ms: A over the linear problem's {ratio:.3f}; split {split:.2f} (linear {split_linear:.2f})")
        assert ratio == pytest.approx(1.0, abs=0.1), (time, ratio)
        assert split == pytest.approx(split_linear, rel=0.15), (time, split, split_linear)


@pytest.mark.validation
def test_record_runs_to_160_ms(tmp_path):
    """The issue's span: the full column in the record's configuration (the residual reaction)
    to 160 ms. Asked: (1) it runs to the end with a finite record; (2) the growth rate over
    22-60 ms within rti.LINEAR_TOLERANCE of the mixture's linear problem (measured 43.14 against
    43.57 /s, -1.0%); (3) the liquid's largest speed follows the wave: over |W| it stays over
    60-150 ms at or below its median over 35-45 ms (measured 4.36 against 6.67; with the
    published reaction the liquid of the layer's compacted top rows runs away from ~80 ms and
    the run stops at 93.8 ms). Past 150 ms, with k A of the layer's lower half above 0.6, the
    heavy fingers' particle-scale motion is not tested (docs/validation.md, "Sixth round").
    Cost: 12 min on a loaded core (`validation/run.py rti --tend 0.16`)."""
    res = rti.run_record(workdir=tmp_path, tend=0.16)
    series = res["_series"]
    assert series[-1, 0] >= 0.1595 and np.all(np.isfinite(series)), series[-3:]
    print(f"rti to 160 ms: {res['growth_rate']:.2f} /s against {res['growth_rate_expected']:.2f} "
          f"({res['signed_error']:+.2%})")
    assert res["passed"], {k: v for k, v in res.items() if not k.startswith("_")}
    t = series[:, 0]
    speed_over_wave = series[:, 4] / np.abs(series[:, 2])
    early = float(np.median(speed_over_wave[(t >= 0.035) & (t <= 0.045)]))
    late = float(speed_over_wave[(t >= 0.06) & (t <= 0.15)].max())
    print(f"liquid's largest speed over |W|: {late:.2f} over 60-150 ms, {early:.2f} over 35-45 ms")
    assert late <= early, series


def test_suspension_starts_in_equilibrium(tmp_path):
    """fix sphdem/fluid `suspended yes`: the liquid starts carrying the grains' buoyant weight.
    At the floor its pressure exceeds the plain hydrostatic start by exactly that weight per
    area (all grains lie above; to the 8 digits of the thermo output), and the column does not
    ring: without it the grains load the liquid within their relaxation time (1.6 ms, far
    below the column's acoustic period of ~20 ms), a step of dP = 6.3 Pa that rings at about
    dP/(rho c) = 4.2 mm/s (measured: 5.0 mm/s within 10 ms). With it what moves is the seed
    (0.3 mm/s) and the liquid around the settling grains (measured: 1.5 mm/s): below half the
    ringing's estimate."""
    plain = rti.start("no", workdir=tmp_path / "no", **HALF_WIDTH)
    held = rti.start("yes", workdir=tmp_path / "yes", **HALF_WIDTH)
    w = held["grain_weight"]
    assert held["floor_pressure"] - plain["floor_pressure"] == pytest.approx(w, rel=1e-6), (held, plain)
    ringing = w / (rti.RHO_F * 1.5)  # in.rti's sound speed 1.5 m/s
    assert plain["max_speed"] > 0.75 * ringing, plain
    assert held["max_speed"] < 0.5 * ringing, held


def test_pressure_diffusion_is_the_same_on_two_ranks(tmp_path):
    """pair_style sphdem diffusion: each atom's term uses its own gradient of the last force
    evaluation (it travels with exchanged atoms) and its neighbours' pressures (ghosts carry
    rho and eps), so a decomposition changes only the order of the sums. in.rti_fluid with
    diffusion 0.001 for 10 ms on 1 and 2 ranks: the wave's amplitudes agree to 1e-9 of their
    largest value at every output step (measured 8e-14 and 3e-13 at the full width, 2.7e-13 and
    2.8e-13 at the CI's half width: round-off)."""
    from common import SCRIPTS, run_liggghts
    series = []
    for ranks in (1, 2):
        wd, _, _ = run_liggghts(SCRIPTS / "rti" / "in.rti_fluid", {"tend": 0.01, "diffusion": 0.001, **HALF_WIDTH}, ranks=ranks,
                                workdir=tmp_path / f"np{ranks}")
        series.append(np.loadtxt(wd / "rti_fluid.dat", comments="#"))
    one, two = series
    assert one.shape == two.shape and len(one) >= 15 and np.all(np.isfinite(two)), (one.shape, two.shape)
    for col in (1, 2):
        scale = np.abs(one[:, col]).max()
        assert np.abs(two[:, col] - one[:, col]).max() <= 1e-9 * scale, (col, one, two)



def test_mixture_continuity_is_the_same_on_two_ranks(tmp_path):
    """fix sphdem/fluid `continuity mixture`: the grains' volume flux at each liquid atom is
    summed by its owner and sent to the ghosts with the porosity, so a decomposition changes
    only the order of the sums. The 2 mm column (in.rti -var width 2e-3) for 10 ms on 1 and 2
    ranks: the wave's amplitudes agree to 1e-9 of their largest value at every output step
    (measured 6e-14 and 4e-13 at the full width, 5.0e-14 and 5.3e-13 at the CI's half width:
    round-off)."""
    from common import SCRIPTS, run_liggghts
    series = []
    for ranks in (1, 2):
        wd, _, _ = run_liggghts(SCRIPTS / "rti" / "in.rti", {"width": 2e-3, "tend": 0.01, "continuity": "mixture", **HALF_WIDTH},
                                ranks=ranks, workdir=tmp_path / f"np{ranks}")
        series.append(np.loadtxt(wd / "rti_amplitude.dat", comments="#"))
    one, two = series
    assert one.shape == two.shape and len(one) >= 15 and np.all(np.isfinite(two)), (one.shape, two.shape)
    for col in (1, 2):
        scale = np.abs(one[:, col]).max()
        print(f"column {col}: largest 1-2 rank difference {np.abs(two[:, col] - one[:, col]).max() / scale:.1e} of the largest")
        assert np.abs(two[:, col] - one[:, col]).max() <= 1e-9 * scale, (col, one, two)


# validation mark since the ninth session (`make validate`, or `python3 -m pytest -m validation
# validation/test_rti.py -k mixture_continuity_runs_past`): the same mechanism, the mixture's continuity
# carrying the 2 mm column past the late runaway, stays in CI in
# test_record_runs_past_the_late_runaway (the record's seed, the published reaction, to 85 ms)
@pytest.mark.validation
def test_mixture_continuity_runs_past_the_late_runaway(tmp_path):
    """The late runaway of in.rti (docs/validation.md, "The late failure"): in the 2 mm column
    the liquid's largest speed passes 5 mm/s at ~74 ms and 20 mm/s at ~77 ms with the
    liquid form (21 mm/s at 77.5 ms, 69 at 82.7 ms), driven by the odd-even row mode at the
    settling layer's top face. With `continuity mixture` the grains leaving that face change
    no pressure at zero mixture flux, and the column stays quiet to 90 ms: over 60-90 ms the
    liquid's largest speed stays within 1.5x of its largest over 10-40 ms (measured 0.94x; the
    liquid form: 39x by 82.7 ms, 64x by 90 ms), the bound of test_top_layer_contacts_are_resolved.
    With in.rti's default seed and local reaction the wave grows 38% slow with it
    (docs/validation.md, "Third round"); with the eigenmode seed and the published reaction it
    follows the mixture's linear problem (rti-linear, "The climb"). This is the option's record,
    not in.rti's default."""
    mixed = rti.run(workdir=tmp_path, width=2e-3, tend=0.09, fit=False, continuity="mixture")["_series"]
    assert mixed[-1, 0] >= 0.0895 and np.all(np.isfinite(mixed)), mixed[-3:]
    ratio = _health_ratio(mixed, 4, after=(0.06, None))
    print(f"liquid's largest speed over 60-90 ms / over 10-40 ms: {ratio:.2f}")
    assert ratio <= 1.5, mixed


def _health_ratio(series, column, before=(0.01, 0.04), after=(0.04, None)):
    """The largest value of a health column of in.rti's record (3: a grain's vertical velocity
    departure from the grains' mean, 4: the liquid's largest speed) after the top layer's
    first contacts (~43 ms) over its largest before them."""
    t = series[:, 0]
    early = (t >= before[0]) & (t < before[1])
    late = t >= after[0]
    if after[1] is not None:
        late &= t <= after[1]
    return float(series[late, column].max() / series[early, column].max())


@pytest.mark.long  # started first (conftest.py)
def test_top_layer_contacts_are_resolved(tmp_path):
    """in.rti's grain contacts: the top grain layer, in a half-empty coupling kernel
    (porosity 0.84 against 0.79), settles faster than the next and touches it at ~43 ms.
    With the default E = 1e4 the Hertz contact lasts 10-16 steps and the touch is gentle:
    over 40-60 ms the largest departure of a grain's vertical velocity from the grains' mean
    stays within 1.3x, and the liquid's largest speed within 1.5x, of their largest values
    over 10-40 ms (measured 1.10x and 1.0x when the test was written; in the ninth session
    1.199x and 1.109x, the same to four digits at the full and the CI's half width). With
    E = 1e7 the contact lasts ~1 step, which velocity Verlet does not resolve, and each touch
    kicks grains: 3.9x by 49 ms when written (and the liquid 6.8x by 59 ms, 11x by 62 ms; that
    run fails at 68 ms); in the ninth session 1.80x by 50 ms at the half width, 2.34x at the
    full width (the kicks amplify round-off, and the full width's two copies part), so the
    grain bound tells the two apart at either width. Half the wavelength (2 mm wide, the same
    layers and spacings), 60 and 50 ms."""
    from common import SCRIPTS, run_liggghts
    soft = rti.run(workdir=tmp_path / "e4", width=2e-3, tend=0.06, fit=False, **HALF_WIDTH)["_series"]
    assert soft[-1, 0] >= 0.0595 and np.all(np.isfinite(soft)), soft[-3:]
    assert _health_ratio(soft, 3) <= 1.3, soft
    assert _health_ratio(soft, 4) <= 1.5, soft
    wd, _, _ = run_liggghts(SCRIPTS / "rti" / "in.rti", {"width": 2e-3, "tend": 0.05, "E": 1e7, **HALF_WIDTH},
                            workdir=tmp_path / "e7")
    stiff = np.loadtxt(wd / "rti_amplitude.dat", comments="#")
    assert _health_ratio(stiff, 3) > 1.3, stiff


def test_column_relation_has_the_two_layer_limit():
    """rti.column_growth_rate, the viscous layered column on a floor under a free surface, with
    two layers 20 mm deep each (k L = 31): the semi-infinite two-layer relation's root to 1e-4
    (measured 2e-6), in water and in the ten times more viscous liquid."""
    k = 2 * math.pi / 4e-3
    for rho_f, mu in ((1000.0, 8.9e-4), (1150.0, 8.9e-3)):
        rho_m = rti.mixture_density(0.7936, rho_f)
        deep = rti.column_growth_rate(k, [0.0, 0.02, 0.04], [rho_f, rho_m], [mu, mu])
        assert deep == pytest.approx(rti.growth_rate(k, rho_f, rho_m, mu, mu), rel=1e-4)


def test_in_rti_column_is_slower_than_two_layers():
    """in.rti's finite column (floor 2 mm below the interface, the layer 2.07 mm thick, clear
    liquid 0.6 mm above it to the free surface): the floor and the thin layer take 0.25% off
    the two-layer rate in water (40.26 against 40.36 /s) and 1.6% in water-glycerol (24.08
    against 24.47 /s), where the viscous modes reach farther (q = 1.5 k). So the finite depths
    slow the wave: they do not explain a local rate above the two-layer one."""
    k, eps = 2 * math.pi / 4e-3, 0.793587545182106
    zi, zt, top = 0.002, 0.002 + 15 * 0.004 / 29, 35 * 0.004 / 30
    for rho_f, mu, expected in ((1000.0, 8.9e-4, 40.26), (1150.0, 8.9e-3, 24.08)):
        column = rti.rti_column_growth_rate(eps, k, zi, zt, top, rho_f, mu)
        two_layer = rti.layer_growth_rate(eps, k, krieger=False, rho_f=rho_f, mu=mu)
        assert column == pytest.approx(expected, abs=0.01)
        assert column < two_layer


def test_linear_column_has_the_column_relation_and_approaches_from_above():
    """rti.linear_column, the mixture's linear initial-value problem of in.rti's column (the
    reference for the measured local rates, docs/validation.md "Other fluids"): with sharp
    edges its fastest mode is rti.column_growth_rate's within 0.5% (a free-slip lid for the
    free surface 0.6 mm above the layer, 280 nodes: measured 24.12 against 24.08 /s in
    water-glycerol). Seeded as in.rti (velocity, no displacement), the layer's amplitude's
    local rate comes down onto that mode from above: over 60-100 ms within 3% above it
    (measured +2.7% with the kernel-smoothed edges, whose mode is 23.58 /s)."""
    k, eps = 2 * math.pi / 4e-3, 0.793587545182106
    z, _, a = rti.linear_column(1150.0, 8.9e-3)
    fastest = float(np.max(np.linalg.eigvals(a).real))
    column = rti.rti_column_growth_rate(eps, k, 0.002, 0.002 + 15 * 0.004 / 29, 35 * 0.004 / 30, 1150.0, 8.9e-3)
    assert fastest == pytest.approx(column, rel=0.005)
    z, _, a = rti.linear_column(1150.0, 8.9e-3, smooth=2e-4)
    mode = float(np.max(np.linalg.eigvals(a).real))
    t, amp = rti.linear_amplitudes(z, a, tend=0.1)
    window = t >= 0.06
    local = np.polyfit(t[window], np.log(np.abs(amp["A"][window])), 1)[0]
    assert mode < local <= 1.03 * mode, (local, mode)


def test_coupling_viscosity_of_the_suspension(tmp_path):
    """in.shear_suspension: a shear wave that liquid and grains carry alike in in.rti's
    suspension (eps 0.79, h/d = 2, Di Felice drag, the local reaction) decays at the two-phase
    relation with each phase dragged toward the other's kernel average (rti.coupled_shear_decay):
    measured +0.44% (h_c = h, 53.1 /s) and +0.54% (h_c = 1.25 h, 78.4 /s) over 2-10 ms, within
    rti.SHEAR_TOLERANCE (2%: the drag's 0.63 term at the wave's slip, +0.4%, and margin). The
    mixture without the coupling's viscosity would decay at 6.5 /s: the coupling adds
    mu_c = Gamma (1 - W(k)^2)/k^2 = 6.7 mu at h_c = h and 10.2 mu at 1.25 h (docs/theory.md,
    "The coupling's viscosity"), which is what slows in.rti's wave (docs/validation.md, "Fourth
    round"). The two widths' rates also scale as that viscosity (ratio 1.544 against 1.518
    predicted, 1.5625 for sigma_c^2 alone); grains and liquid decay together (0.02%)."""
    runs = [rti.suspension_shear(workdir=tmp_path / f"hc{f}", hcfactor=f) for f in (1.0, 1.25)]
    for r in runs:
        print(f"h_c = {r['hcfactor']} h: decay {r['decay_liquid']:.2f} /s (grains {r['decay_grains']:.2f}) against "
              f"{r['decay_expected']:.2f} ({r['signed_error']:+.2%}); without the coupling's viscosity "
              f"{r['decay_mixture_without_coupling_viscosity']:.2f}")
        assert r["passed"], r
        assert r["decay_liquid"] > 5 * r["decay_mixture_without_coupling_viscosity"], r


def test_residual_reaction_removes_the_coupling_viscosity(tmp_path):
    """fix sphdem/couple `reaction residual` on in.shear_suspension's wave (liquid and grains
    carried alike, the local reaction's 52.9 and 78.0 /s at h_c = h, 1.25 h): the friction
    acts on the liquid's residual about its linear fit in each grain's kernel, and what is
    left of the coupling's viscosity is Gamma (1 - W^2 - W'^2/sigma_c^2)/k^2 (rti.
    coupled_shear_decay: 0.30 mu and 0.72 mu against the local form's 6.7 and 10.2 mu), a
    decay of 8.83 and 11.94 /s where the mixture alone decays at 6.47. Measured 8.82 and 11.94
    (-0.08%, -0.07%). Tolerance 1%: the prediction takes beta at Re -> 0 (the drag's 0.5% at the
    wave's slip moves this decay by ~0.15%, Gamma's share of it being a quarter) and the fit's
    spread; it is a tenth of the 24% by which the published reaction (6.72 /s) differs."""
    for hcfactor in (1.0, 1.25):
        res = rti.suspension_shear(workdir=tmp_path / f"hc{hcfactor}", hcfactor=hcfactor, reaction="residual")
        print(f"h_c = {hcfactor} h: {res['decay_liquid']:.3f} /s against {res['decay_expected']:.3f} "
              f"({res['signed_error']:+.2%}), grains {res['decay_grains']:.3f}")
        assert res["error"] <= 0.01, res
        assert abs(res["decay_grains"] / res["decay_liquid"] - 1) < 0.01, res


def test_divergent_seed_leaves_the_field_of_the_same_curl():
    """rti.seed_velocity: in.rti's default seed (u_x = +V sin(kx) e^(-k|z - z_i|) sign) is not
    divergence-free; the sound waves leave the divergence-free field of the same curl of
    rho u. In a uniform fluid that is w = -V k |z - z_i| e^(-k |z - z_i|) plus the
    harmonic e^(+-kz) that makes w vanish at the floor and the lid (derived in rti.py): the
    discrete solution on linear_column's 280 nodes is within 1e-3 of the peak V/e of it
    (measured 4.6e-4, a quarter of that on 560 nodes: second order). The solenoidal seed is
    left as it is."""
    k, vamp = 2 * math.pi / 4e-3, 3e-4
    z, rho0, _ = rti.linear_column(1000.0, 8.9e-4, eps=1.0 - 1e-12)
    inner, top = z[1:-1], z[-1]

    def infinite(x):
        return -vamp * k * np.abs(x - 0.002) * np.exp(-k * np.abs(x - 0.002))
    ends = np.array([[1.0, 1.0], [math.exp(k * top), math.exp(-k * top)]])
    a, b = np.linalg.solve(ends, [-infinite(0.0), -infinite(top)])
    exact = infinite(inner) + a * np.exp(k * inner) + b * np.exp(-k * inner)
    w = rti.seed_velocity(z, rho0, "divergent")
    assert np.max(np.abs(w - exact)) <= 1e-3 * vamp / math.e
    assert np.array_equal(rti.seed_velocity(z, rho0, "solenoidal"), -vamp * np.exp(-k * np.abs(inner - 0.002)))
    with pytest.raises(ValueError, match="seed"):
        rti.seed_velocity(z, rho0, "eigen")


def test_divergent_seed_spreads_the_linear_wave_over_the_layer():
    """The linear problem from the divergent seed (water-glycerol, the grains following the
    liquid through the adjustment: t_d = 0.16 ms): the layer's lower half over its upper half
    is 1.41 at 5 ms and 1.43 at 20 ms (the solenoidal seed: 4.76 and 4.25), as the model's
    record with this seed shows (1.21 and 1.40, docs/validation.md); both within 0.1 of those
    values (the grid moves them by less). Its rate over 40-60 ms is below the column's mode
    (measured 18.1 against 23.6 /s; asked: below 0.8 of it), where the solenoidal seed's
    comes down onto the mode from above."""
    z, rho0, a = rti.linear_column(1150.0, 8.9e-3, smooth=2e-4)
    t, div = rti.linear_amplitudes(z, a, tend=0.06, seed="divergent", rho0=rho0)
    _, sol = rti.linear_amplitudes(z, a, tend=0.06)
    at = {ms: int(round(ms * 1e-3 / 2e-4)) for ms in (5, 20)}
    ratio = {ms: div["A_lower_half"][i] / div["A_upper_half"][i] for ms, i in at.items()}
    assert ratio[5] == pytest.approx(1.41, abs=0.1) and ratio[20] == pytest.approx(1.43, abs=0.1), ratio
    assert sol["A_lower_half"][at[5]] / sol["A_upper_half"][at[5]] == pytest.approx(4.76, abs=0.1)
    window = (t >= 0.04) & (t <= 0.06)
    local = np.polyfit(t[window], np.log(np.abs(div["A"][window])), 1)[0]
    mode = float(np.max(np.linalg.eigvals(a).real))
    assert local < 0.8 * mode, (local, mode)


# The mixture's linear problem against in.rti with the seed that is the inviscid eigenmode and
# the published reaction (docs/validation.md, "RTI in water-glycerol: the seed and the
# reaction"); water-glycerol at half the width along y, as recorded.
EIGENMODE_MEAN = {"seed": "solenoidal", "reaction": "mean"}
FLUIDS = {"water": {}, "water-glycerol": {"rhof": 1150.0, "mu": 8.9e-3, "csound": 3, "wy": 5e-4}}


def _against_the_linear_problem(series, rho_f, mu, times):
    """The model's A over the linear problem's, and the lower half's A over the upper half's
    for both, at `times` (the model's output steps nearest them)."""
    z, rho0, a = rti.linear_column(rho_f, mu, smooth=2e-4)
    t, amp = rti.linear_amplitudes(z, a, tend=max(times) + 2e-3)
    out = []
    for time in times:
        row = series[np.argmin(np.abs(series[:, 0] - time))]
        lin = {g: np.interp(row[0], t, amp[g]) for g in ("A", "A_lower_half", "A_upper_half")}
        out.append((row[1] / lin["A"], row[5] / row[6], lin["A_lower_half"] / lin["A_upper_half"]))
    return out


def _follows_the_mixture(tmp_path, fluid, tend, times, **extra):
    res = rti.run(workdir=tmp_path, tend=tend, fit=False, **{**EIGENMODE_MEAN, **FLUIDS[fluid], **extra})
    series = res["_series"]
    assert np.all(np.isfinite(series)) and series[-1, 0] >= tend - 1e-3, series[-1]
    rho_f, mu = FLUIDS[fluid].get("rhof", rti.RHO_F), FLUIDS[fluid].get("mu", rti.MU)
    for ratio, split, split_linear in _against_the_linear_problem(series, rho_f, mu, times):
        assert ratio == pytest.approx(1.0, abs=0.03), (ratio, split, split_linear)
        assert split == pytest.approx(split_linear, abs=0.15), (ratio, split, split_linear)


@pytest.mark.parametrize("fluid", sorted(FLUIDS))
def test_eigenmode_seed_follows_the_mixture(tmp_path, fluid):
    """in.rti with `seed solenoidal` and `reaction mean`, 10 ms, in water and water-glycerol:
    the wave is the mixture's linear initial-value problem (the liquid's viscosity, the
    kernel-smoothed edges, the same seed). The amplitude within 3% of the linear one at 5 and
    10 ms (measured -0.6%, +0.1% in water; -1.5%, -1.3% in water-glycerol; the reference's own
    spread at 10 ms, sharp against smoothed edges, 0.3%, and in the window's rate 2.7%,
    rti.LINEAR_TOLERANCE), and the lower half's amplitude over the upper half's within 0.15 of
    the linear one (water 4.90 and 4.83 against 4.94; water-glycerol 4.74 against 4.76, 4.56
    against 4.57). In water-glycerol the default local reaction gives 0.88 and 0.77 of the
    linear amplitude and 3.84 and 3.32 in the ratio (its friction's damping), the divergent
    seed 1.32 in the ratio: both fail here."""
    _follows_the_mixture(tmp_path, fluid, 0.01, (0.005, 0.01), **HALF_WIDTH)


@pytest.mark.validation
def test_eigenmode_seed_follows_the_mixture_to_30_ms_in_water_glycerol(tmp_path):
    """The same in water-glycerol to 30 ms, at 5, 10, 20, 30 ms: measured 0.985, 0.987, 0.991,
    1.006 of the linear amplitude and the ratio within 0.03 of the linear one (4.74 ... 3.99
    against 4.76 ... 4.02). From ~30 ms the model's wave grows faster than the mixture's with
    the liquid's continuity used here (the climb, docs/validation.md), in water from ~20 ms;
    the mixture's continuity removes it (test_mixture_continuity_follows_the_linear_problem_to_60_ms)."""
    _follows_the_mixture(tmp_path, "water-glycerol", 0.03, (0.005, 0.01, 0.02, 0.03))


# The climb (docs/validation.md, "The climb"): with the liquid's continuity the top of the
# layer departs from the mixture's linear problem from ~20 ms (water) and ~30 ms (water-
# glycerol); with the mixture's continuity (rti-linear's default) it does not.
DX_RTI = 4e-3 / 30  # in.rti's liquid spacing (h = 1.5 dx = 2 d)


def _row_alternating_pressure(dump, dx=DX_RTI):
    """RMS over the suspension's inner rows (their mean porosity below 0.8, the layer's 0.794)
    of the row-alternating part of the liquid rows' mean pressure,
    |P_j - (P_(j-1) + P_(j+1))/2| / 2, from the last frame of in.rti's liquid.dump."""
    lines = dump.read_text().splitlines()
    start = max(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    atoms = np.array([[float(v) for v in line.split()] for line in lines[start + 1:]])
    row = np.round(atoms[:, 3] / dx - 0.5)
    rows = np.unique(row)
    pressure = np.array([atoms[row == r, 7].mean() for r in rows])
    eps = np.array([atoms[row == r, 8].mean() for r in rows])
    inner = (eps[:-2] < 0.8) & (eps[1:-1] < 0.8) & (eps[2:] < 0.8)
    alternating = np.abs(pressure[1:-1] - 0.5 * (pressure[:-2] + pressure[2:])) / 2
    return float(np.sqrt(np.mean(alternating[inner] ** 2)))


def test_mixture_continuity_keeps_the_settling_layer_at_the_mixture_pressure(tmp_path):
    """in.rti in water-glycerol as rti-linear runs it (`seed solenoidal`, `reaction mean`,
    `continuity mixture`; half the width along y), 10 ms. The wave is the mixture's linear
    problem: its amplitude within 3% of the linear one at 5 and 10 ms and the halves' split
    within 0.15 (the bounds and reasons of test_eigenmode_seed_follows_the_mixture; measured
    0.986, 0.988 and 4.73, 4.53 against 4.76, 4.57). And the settling layer keeps the
    mixture's pressure: at zero mixture flux the grains leaving a row change no pressure, so
    the rows' mean pressures inside the layer stay on the hydrostatic line of the mixture, their
    row-alternating part (RMS) below 0.05 Pa (measured 0.024 Pa, 0.021-0.029 over 5-60 ms;
    1/60 of the hydrostatic rise per row, 1.50 Pa). With the liquid's continuity the same run
    holds 0.62 Pa at 10 ms, growing by ~0.05 Pa/ms to 3.2 Pa at 60 ms: the grains' passage
    through the liquid rows, which the liquid form hands to the pressure row by row, and with
    it the top rows' climb (docs/validation.md, "The climb")."""
    res = rti.run(workdir=tmp_path, tend=0.01, fit=False, continuity="mixture", dump=500, **EIGENMODE_MEAN,
                  **FLUIDS["water-glycerol"])
    series = res["_series"]
    assert np.all(np.isfinite(series)) and series[-1, 0] >= 0.0095, series[-1]
    for ratio, split, split_linear in _against_the_linear_problem(series, 1150.0, 8.9e-3, (0.005, 0.01)):
        print(f"A over the linear problem's {ratio:.3f}, lower over upper half {split:.2f} (linear {split_linear:.2f})")
        assert ratio == pytest.approx(1.0, abs=0.03), (ratio, split, split_linear)
        assert split == pytest.approx(split_linear, abs=0.15), (ratio, split, split_linear)
    alternating = _row_alternating_pressure(tmp_path / "liquid.dump")
    print(f"row-alternating pressure inside the layer at 10 ms: {alternating:.4f} Pa")
    assert alternating < 0.05, alternating


# Tolerances of the climb's test: the rates over rti-linear's window against the linear
# problem's, each within the linear problem's own spread (the layer's edges smoothed by h_c or
# sharp: the lower and upper halves +2.6%, +2.8% in water, +1.5%, +1.4% in water-glycerol; the
# top two rows +4.3% and +1.8%) and a margin: 3% for A and the halves (rti.LINEAR_TOLERANCE),
# 5% for the top two rows.
CLIMB_TOLERANCE = {"A": 0.03, "A_lower_half": 0.03, "A_upper_half": 0.03, "A_top_two_rows": 0.05}


@pytest.mark.validation
@pytest.mark.parametrize("fluid", sorted(FLUIDS))
def test_mixture_continuity_follows_the_linear_problem_to_60_ms(tmp_path, fluid):
    """rti-linear (the eigenmode seed, the published reaction, the mixture's continuity) to
    60 ms, in water (the recorded width) and water-glycerol (half the width along y): the
    growth rates over the window of A, of the layer's lower and upper halves and of its top two
    rows against the mixture's linear problem, within CLIMB_TOLERANCE (measured: water -0.46%,
    -1.1%, +1.5%, +3.9%; water-glycerol +0.24%, +0.04%, +0.8%, +2.3%; the column is uniform
    along y, and half its width gives the full width's rates to the printed digits). The
    liquid's continuity fails it (water-glycerol +16.4%, +12.8%, +26.3%, +56.8%; water's upper
    half +22% in the record, docs/validation.md)."""
    res = rti.run_linear(workdir=tmp_path, **FLUIDS[fluid])
    series = res["_series"]
    rho_f, mu = FLUIDS[fluid].get("rhof", rti.RHO_F), FLUIDS[fluid].get("mu", rti.MU)
    z, rho0, a = rti.linear_column(rho_f, mu, eps=res["eps"], smooth=1.5 * DX_RTI)
    t, amp = rti.linear_amplitudes(z, a, tend=res["fit_until"] + 1e-3, seed="solenoidal", rho0=rho0)
    from common import fit_growth
    window = (res["fit_from"], res["fit_until"])
    for group, column in (("A", 1), ("A_lower_half", 5), ("A_upper_half", 6), ("A_top_two_rows", 7)):
        measured = fit_growth(series[:, 0], series[:, column], *window)
        linear = fit_growth(t, amp[group], *window)
        print(f"{fluid} {group}: {measured:.2f} /s against {linear:.2f} ({measured / linear - 1:+.2%})")
        assert measured / linear - 1 == pytest.approx(0.0, abs=CLIMB_TOLERANCE[group]), (group, measured, linear)
    assert res["passed"], {k: v for k, v in res.items() if not k.startswith("_")}


def test_rti_options_are_checked_before_running():
    """A seed other than in.rti's two stops before LIGGGHTS starts (in the script it would stop
    at the jump with "Label wasn't found"), naming the option and the value; rti-linear refuses
    the options its linear problem does not follow (it follows the column's width and lattice
    from in.rti's header)."""
    with pytest.raises(ValueError, match="seed must be one of .*'eigen'"):
        rti.run(seed="eigen")
    for option in ({"cut": 1}, {"lid": 1}, {"vamp": 1e-4}):
        with pytest.raises(ValueError, match=f"rti-linear: .*{next(iter(option))} is not an option"):
            rti.run_linear(**option)
