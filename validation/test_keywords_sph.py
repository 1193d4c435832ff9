"""Keywords of fix sphdem/fluid (`gamma`, `hfactor`, `umax`) and pair_style sphdem (`kernel
cubicspline`, `viscosity artificial`), each against its documented effect
(docs/styles/fix_sphdem_fluid.md, docs/styles/pair_sphdem.md)."""
import math
import re

import numpy as np
import pytest

from common import SCRIPTS, run_liggghts

DX = 1e-3
POOL = """
atom_style   granular
atom_modify  map array
communicate  single vel yes
boundary     p p f
newton       off
units        si
region       box block 0 $(4*{dx}) 0 $(4*{dx}) $(-3*{dx}) $(16*{dx}) units box
create_box   2 box
lattice      sc {dx} origin 0.5 0.5 0.5
region       water block INF INF INF INF 0 $(10*{dx}) units box
region       floor block INF INF INF INF $(-3*{dx}) 0 units box
create_atoms 1 region water
create_atoms 2 region floor
group        water type 1
group        floor type 2
set          group all diameter {dx}
set          group all mass $(1000*{dx}^3)
neighbor     $(0.3*{dx}) bin
neigh_modify delay 0
pair_style   sphdem {pair}
pair_coeff   * *
fix          fl all sphdem/fluid rho0 1000 mu 1e-3 {fluid} init hydrostatic $(10*{dx}) 9.81 boundary floor
fix          grav water gravity 9.81 vector 0 0 -1
fix          move water nve
timestep     {dt}
thermo_style custom step f_fl[2] f_fl[3]
run          {steps}
write_dump   water custom pool.dump id z f_fl[1] f_fl[2] f_fl[3] mass modify sort id format "%d %.17g %.17g %.17g %.17g %.17g"
"""


def pool(tmp_path, name, fluid="soundspeed 3", pair="", steps=0, dt=2e-5):
    wd = tmp_path / name
    wd.mkdir()
    (wd / "in.pool").write_text(POOL.format(dx=DX, fluid=fluid, pair=pair, steps=steps, dt=dt))
    _, proc, _ = run_liggghts(wd / "in.pool", workdir=wd, timeout=300)
    m = re.search(r"h_min (\S+), sound speed c0 (\S+) \(B (\S+), gamma (\S+)\)", proc.stdout)
    atoms = np.loadtxt(wd / "pool.dump", skiprows=9)  # id z rho P h m
    return {"hmin": float(m.group(1)), "c0": float(m.group(2)), "B": float(m.group(3)), "gamma": float(m.group(4)),
            "z": atoms[:, 1], "rho": atoms[:, 2], "P": atoms[:, 3], "h": atoms[:, 4], "m": atoms[:, 5]}


@pytest.mark.parametrize("gamma", [7, 3, 1])
def test_gamma_sets_b_and_the_hydrostatic_profile(tmp_path, gamma):
    """`gamma G`: B = rho0 c0^2/G (printed at setup); the hydrostatic start follows that EOS,
    (rho/rho0)^(G-1) = 1 + (G-1) rho0 g d/(G B) (G = 1: rho = rho0 exp(rho0 g d/B)) at the
    depth d of each particle below the surface at 10 dx, and P = B ((rho/rho0)^G - 1). A soft
    liquid (c0 = 3 m/s) so that the exponent shows: at the floor rho/rho0 - 1 = 1.04e-2
    whatever G to first order, the second order differing by 3e-4 between G = 1 and 7."""
    c0, g, rho0 = 3.0, 9.81, 1000.0
    s = pool(tmp_path, f"g{gamma}", fluid=f"soundspeed {c0} gamma {gamma}")
    B = rho0 * c0 ** 2 / gamma
    assert s["gamma"] == gamma and s["B"] == pytest.approx(B, rel=1e-5) and s["c0"] == pytest.approx(c0, rel=1e-5)
    d = 10 * DX - s["z"]
    if gamma == 1:
        want = rho0 * np.exp(rho0 * g * d / B)
    else:
        want = rho0 * (1 + (gamma - 1) * rho0 * g * d / (gamma * B)) ** (1 / (gamma - 1))
    assert np.abs(s["rho"] / want - 1).max() < 1e-12
    assert np.abs(s["P"] - B * ((s["rho"] / rho0) ** gamma - 1)).max() < 1e-9 * s["P"].max()
    # the deepest layer against the expansion in x = g d/c0^2: rho/rho0 - 1 = x + (2 - G) x^2/2
    # + (2 - G)(3 - 2G) x^3/6: the exponent's share is visible (x^2 = 1e-4 of x = 0.0104)
    x = g * d.max() / c0 ** 2
    assert s["rho"].max() / rho0 - 1 == pytest.approx(x + (2 - gamma) * x * x / 2 +
                                                      (2 - gamma) * (3 - 2 * gamma) * x ** 3 / 6, rel=1e-4)


@pytest.mark.parametrize("hfactor", [None, 1.3, 1.8])
def test_hfactor_sets_the_smoothing_length(tmp_path, hfactor):
    """`hfactor F`: h = F (m/rho)^(1/3) per atom (f_fl[3]), default F = 1.5, and h_min printed
    at setup: F dx after the hydrostatic start (which gives each atom the mass of its density,
    m/rho = dx^3), then, as the density evolves over 50 steps, F (m/rho)^(1/3) still."""
    F = 1.5 if hfactor is None else hfactor
    fl = "soundspeed 3" + (f" hfactor {hfactor}" if hfactor else "")
    s0 = pool(tmp_path, f"h{F}", fluid=fl)
    assert np.abs(s0["h"] / (F * DX) - 1).max() < 1e-12 and s0["hmin"] == pytest.approx(F * DX, rel=1e-5)
    s = pool(tmp_path, f"h{F}_50", fluid=fl, steps=50)
    want = F * np.cbrt(s["m"] / s["rho"])
    assert np.abs(s["h"] / want - 1).max() < 1e-13
    assert np.abs(s["h"] / (F * DX) - 1).max() > 1e-7  # the density moved: h followed it


def test_umax_sets_the_sound_speed_to_ten_times_it(tmp_path):
    """`umax U`: c0 = 10 U, B = 100 rho0 U^2/gamma: the same liquid as `soundspeed 10 U`,
    after 50 steps too (to round-off: B is computed by another product)."""
    a = pool(tmp_path, "umax", fluid="umax 0.35", steps=50)
    b = pool(tmp_path, "cs", fluid="soundspeed 3.5", steps=50)
    assert a["c0"] == pytest.approx(3.5, rel=1e-5) and a["B"] == pytest.approx(100 * 1000 * 0.35 ** 2 / 7, rel=1e-5)
    assert np.abs(a["rho"] / b["rho"] - 1).max() < 1e-12 and np.abs(a["z"] - b["z"]).max() < 1e-15


@pytest.mark.parametrize("ranks", [1, 2])
def test_init_waits_for_the_first_run_that_has_liquid(tmp_path, ranks):
    """`init hydrostatic` on a fluid fix declared before its liquid exists (grains settled dry,
    then the liquid created; the fix needs its `hmax` then): a `run 0` with the group empty,
    the pool created and the groups re-issued, and the next run's setup gives it the same
    hydrostatic start as the pool whose fix came after it (the same densities and masses, to
    round-off). Before, the first (empty) run spent the init and the pool started at rho0
    without pressure (every atom at rho0, the deepest layer 1.0% below rho_h): its top fell
    freely at g t until the floor's compression reached it. The empty run's setup says that
    the group holds no liquid yet and that `init` waits. On 2 ranks the same (each atom's start
    is its own depth's)."""
    plain = pool(tmp_path, "plain")
    create = "create_atoms 1 region water\ncreate_atoms 2 region floor\n"
    regroup = ("group        water type 1\ngroup        floor type 2\n"
               "set          group all diameter {dx}\nset          group all mass $(1000*{dx}^3)\n")
    groups = "group        water type 1\ngroup        floor type 2\n"
    late = POOL.replace(create + regroup, groups).replace("fix          move water nve\n",
                                                          "fix          move water nve\nrun          0\n" + create + regroup)
    late = late.replace("init hydrostatic", "hmax $(1.65*{dx}) init hydrostatic")
    wd = tmp_path / "late"
    wd.mkdir()
    (wd / "in.pool").write_text(late.format(dx=DX, fluid="soundspeed 3", pair="", steps=0, dt=2e-5))
    _, proc, _ = run_liggghts(wd / "in.pool", ranks=ranks, workdir=wd, timeout=300)
    assert "Fix sphdem/fluid (id fl): group 'all' holds no mobile liquid yet" in proc.stdout, proc.stdout[-2000:]
    assert "'init' applied at the first run" in proc.stdout
    atoms = np.loadtxt(wd / "pool.dump", skiprows=9)
    assert len(atoms) == len(plain["z"])
    assert np.abs(atoms[:, 1] - plain["z"]).max() < 1e-15
    assert np.abs(atoms[:, 2] / plain["rho"] - 1).max() < 1e-12 and np.abs(atoms[:, 5] / plain["m"] - 1).max() < 1e-12


def test_cubic_spline_pool_stays_at_rest(tmp_path):
    """`kernel cubicspline`: the hydrostatic pool (10 layers on 3 of boundary particles) stays
    at rest for 1000 steps (20 ms, 1.5 sound crossings): the particles on their lattice sites
    to 1% of dx, and the pressure at each depth from 2 dx down within 3% of rho0 g d (its
    acoustic ringing: measured 2.3%, Wendland 1.9%); and the kernel is in use: the run
    differs from Wendland's."""
    c = pool(tmp_path, "cubic", pair="kernel cubicspline", steps=1000)
    w = pool(tmp_path, "wendland", pair="kernel wendland", steps=1000)
    d = 10 * DX - c["z"]
    deep = d > 2 * DX
    assert np.abs(c["P"][deep] / (1000 * 9.81 * d[deep]) - 1).max() < 0.03
    assert np.abs(c["z"] - (np.round(c["z"] / DX - 0.5) + 0.5) * DX).max() < 0.01 * DX  # on the lattice
    assert not np.array_equal(c["rho"], w["rho"])


def wave_rate(tmp_path, name, pair, mu=0.0):
    """Decay rate and angular frequency of in.wave's standing gravity wave (L = 4 mm, 4.5 mm
    deep) at 15 particles per wavelength (k h = 0.63), 0.1 s: the least-squares fit
    A exp(-r t) cos(w t + phi) of its amplitude."""
    wd = tmp_path / name
    text = (SCRIPTS / "free_surface" / "in.wave").read_text()
    text, n = re.subn(r"^pair_style\s+sphdem.*$", f"pair_style   sphdem {pair}", text, flags=re.M)
    assert n == 1
    wd.mkdir()
    (wd / "in.wave").write_text(text)
    run_liggghts(wd / "in.wave", {"tend": 0.1, "dx": 2.6666667e-4, "wy": 8e-4, "mu": mu}, workdir=wd, timeout=300)
    data = np.loadtxt(wd / "wave_amplitude.dat", comments="#")
    t, a = data[:, 0], data[:, 1]
    best = None
    for om in np.linspace(90, 160, 141):
        for r in np.linspace(-5, 80, 171):
            e = np.exp(-r * t)
            M = np.c_[e * np.cos(om * t), e * np.sin(om * t)]
            coef = np.linalg.lstsq(M, a, rcond=None)[0]
            res = np.sum((M @ coef - a) ** 2)
            if best is None or res < best[0]:
                best = (res, r, om)
    return best[1], best[2]


def test_artificial_viscosity_damps_a_wave_in_proportion_to_alpha(tmp_path):
    """`viscosity artificial ALPHA` (Monaghan, on approaching pairs) with mu = 0: the standing
    wave, which keeps its amplitude with no viscosity (fitted rate below 1.5 /s), decays at a
    rate proportional to ALPHA, as a kinematic viscosity nu = K ALPHA c h would (rate
    2 nu k^2), with K = 0.037 here (Wendland kernel; measured 0.0365 at ALPHA 0.1, 0.034 at
    0.2: the ALPHA^2 of the slower frequency), between a quarter and a half of the 1/10 of
    Monaghan's continuum estimate for all pairs (which the approaching-only switch halves)."""
    k, c, h = 2 * math.pi / 4e-3, 1.5, 1.5 * 2.6666667e-4
    r0, om0 = wave_rate(tmp_path, "inviscid", "viscosity laminar")
    r1, om1 = wave_rate(tmp_path, "a01", "viscosity artificial 0.1")
    r2, _ = wave_rate(tmp_path, "a02", "viscosity artificial 0.2")
    assert abs(r0) < 1.5
    K1, K2 = (r1 - r0) / (2 * k * k * 0.1 * c * h), (r2 - r0) / (2 * k * k * 0.2 * c * h)
    assert 0.030 < K1 < 0.045 and 0.028 < K2 < 0.045, (K1, K2)
    assert abs(K2 / K1 - 1) < 0.15  # linear in ALPHA
    expected = math.sqrt(9.81 * k * math.tanh(k * 4.5e-3))
    assert abs(om0 / expected - 1) < 0.06 and abs(om1 / expected - 1) < 0.06, (om0, om1, expected)


def test_cubic_spline_wave_has_the_linear_frequency(tmp_path):
    """`kernel cubicspline` in motion: the standing wave's frequency is the linear one,
    sqrt(g k tanh kH), within 10% at this coarse 15 particles per wavelength (measured -7%,
    Wendland -3.7%), and it does not decay (no viscosity, fitted rate below 3 /s)."""
    k = 2 * math.pi / 4e-3
    r, om = wave_rate(tmp_path, "cubic", "kernel cubicspline viscosity laminar")
    expected = math.sqrt(9.81 * k * math.tanh(k * 4.5e-3))
    assert abs(om / expected - 1) < 0.10 and abs(r) < 3.0, (om, expected, r)


def test_per_atom_columns_hold_the_fill_and_the_sph_force(tmp_path):
    """fix sphdem/fluid's per-atom columns 6-10 (the kernel's fill by the neighbours, the
    unfilled share, the SPH sums' force): in the hydrostatic start the bulk's kernels are
    full (fill 1 to the lattice's quadrature of the kernel, h = 1.5 dx) and the top layer's
    about half empty; nothing is unfilled (tension yes); and the SPH force carries each bulk
    atom's weight (the start is the discrete equations' equilibrium there, docs/theory.md)."""
    wd = tmp_path / "cols"
    wd.mkdir()
    script = POOL.format(dx=DX, fluid="soundspeed 3", pair="", steps=0, dt=2e-5).replace(
        "f_fl[1] f_fl[2] f_fl[3] mass modify sort id format \"%d %.17g %.17g %.17g %.17g %.17g\"",
        "f_fl[6] f_fl[7] f_fl[8] f_fl[9] f_fl[10] mass modify sort id format \"%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g\"")
    (wd / "in.pool").write_text(script)
    run_liggghts(wd / "in.pool", workdir=wd, timeout=300)
    a = np.loadtxt(wd / "pool.dump", skiprows=9)  # id z fill unfilled fx fy fz m
    z, fill, unfilled, fs, m = a[:, 1], a[:, 2], a[:, 3], a[:, 4:7], a[:, 7]
    bulk = (z > 3 * DX) & (z < 7 * DX)
    top = z > 9 * DX
    print("bulk fill", fill[bulk].min(), fill[bulk].max(), "top", fill[top].mean(),
          "bulk fz/(m g)", (fs[bulk, 2] / (m[bulk] * 9.81)).min(), (fs[bulk, 2] / (m[bulk] * 9.81)).max())
    assert np.all(np.abs(fill[bulk] - 1.0) < 0.005)           # measured +3.6e-3
    assert np.all(np.abs(fill[top] - 0.72) < 0.01)            # the surface layer's 0.72 (docs/theory.md)
    assert np.all(unfilled == 0.0)
    assert np.abs(fs[bulk, 2] / (m[bulk] * 9.81) - 1.0).max() < 0.005  # measured -1.5e-3 to +3.1e-3
    assert np.abs(fs[bulk, :2]).max() < 1e-6 * (m[bulk] * 9.81).max()
