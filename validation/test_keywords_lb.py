"""Keywords of fix lbm/fluid and pair_style lbm/lubricate, each against its documented effect
(docs/styles/fix_lbm_fluid.md, docs/styles/pair_lbm_lubricate.md): `every` and `substeps`
(dt_LB = every dt / substeps), `magic` (the TRT wall slip of Poiseuille flow), `machmax`,
restart on another number of ranks, and lbm/lubricate's `normal`, `tangential` and `delta`
against the formulas."""
import math
import re

import numpy as np
import pytest

import lb
from common import error_line, run_liggghts

HEAD = """
units        lj
atom_style   atomic
atom_modify  sort 0 0
boundary     p p f
region       box block 0 {lx} 0 {lx} 0 {H} units box
create_box   1 box
mass         1 1.0
"""


def channel(tmp_path, name, nz=8, dx=1.0, dt=1.0, steps=1000, fix_args="", vtk=True, thermo=0, check=True,
            ranks=1):
    """A channel of nz nodes between walls at z = 0 and z = nz dx (periodic in x, y)."""
    text = HEAD.format(lx=dx, H=nz * dx) + f"timestep {dt}\n"
    text += f"fix lb all lbm/fluid dx {dx} rho 1 {fix_args}" + (f" vtk {steps} {name}" if vtk else "") + "\n"
    text += "thermo_style custom step f_lb[1] f_lb[2] f_lb[5] f_lb[6]\nthermo_modify format float %.17g\n"
    text += f"thermo {thermo or steps}\nrun {steps}\n"
    wd = tmp_path / name
    wd.mkdir()
    (wd / "in.lb").write_text(text)
    _, proc, _ = run_liggghts(wd / "in.lb", workdir=wd, check=check, ranks=ranks)
    return wd, proc


def printed_lattice(stdout):
    """dt_LB and tau from the line fix lbm/fluid prints at setup."""
    m = re.search(r"dt_LB (\S+) \(every (\d+), substeps (\d+)\), tau (\S+)", stdout)
    return float(m.group(1)), int(m.group(2)), int(m.group(3)), float(m.group(4))


def test_every_and_substeps_give_the_same_physical_flow(tmp_path):
    """Couette-Poiseuille flow in script units (dx 0.5, 8 nodes, H = 4), TRT: one LB step per
    DEM step of 1, `every 2` with the DEM step halved, `substeps 2` with it doubled and
    `every 8 substeps 2` at a quarter of it all have dt_LB = every dt / substeps = 1, so
    after the same physical time the fields are bit for bit the same, and the exact profile
    g/(2 nu) z (H - z) + U z/H (TRT, Lambda = 3/16: exact) holds in script units. A step
    of 0.5 with `every 1` is another lattice (dt_LB 0.5, another tau) with the same flow."""
    dx, nz, nu, T = 0.5, 8, 0.025, 7680.0  # tau = 1/2 + 3 nu dt_LB/dx^2 = 0.8 at dt_LB = 1
    H = nz * dx
    umax, uw = 0.005, 0.002  # script units (lattice 0.01 and 0.004 at dt_LB = 1)
    g = 8 * nu * umax / H ** 2
    args = f"nu {nu} collision trt force {g} 0 0 wall_velocity zhi {uw} 0 0"
    z = (np.arange(nz) + 0.5) * dx
    exact = g / (2 * nu) * z * (H - z) + uw * z / H
    fields = {}
    for name, dt, extra in (("one", 1.0, ""), ("every2", 0.5, "every 2"), ("sub2", 2.0, "substeps 2"),
                            ("both", 0.25, "every 8 substeps 2"), ("half", 0.5, "")):
        wd, proc = channel(tmp_path, name, nz=nz, dx=dx, dt=dt, steps=int(round(T / dt)), fix_args=f"{args} {extra}")
        dt_lb, every, sub, tau = printed_lattice(proc.stdout)
        assert dt_lb == pytest.approx(every * dt / sub, rel=1e-12)
        assert tau == pytest.approx(0.5 + 3 * nu * dt_lb / dx ** 2, rel=1e-5)
        u = lb.last_pvti(wd, name)["velocity"][:, 0, 0, 0]
        fields[name] = u
        err = np.sqrt(np.sum((u - exact) ** 2) / np.sum(exact ** 2))
        assert err < 1e-9, (name, err)
    for name in ("every2", "sub2", "both"):
        assert np.array_equal(fields[name], fields["one"]), name
    assert not np.array_equal(fields["half"], fields["one"])  # dt_LB 0.5: a different lattice


def trt_poiseuille(tmp_path, name, magic, nz=8, tau=0.8, umax=0.01):
    nu = (tau - 0.5) / 3
    g = 8 * nu * umax / nz ** 2
    steps = int(round(30 * nz * nz / nu))
    wd, _ = channel(tmp_path, name, nz=nz, steps=steps,
                    fix_args=f"nu {nu} collision trt force {g} 0 0" + (f" magic {magic}" if magic else ""))
    u = lb.last_pvti(wd, name)["velocity"][:, 0, 0, 0]
    z = np.arange(nz) + 0.5
    return u, g / (2 * nu) * z * (nz - z), g, nu


@pytest.mark.parametrize("magic", [None, 0.1875, 0.25, 1 / 12, 0.5])
def test_magic_sets_the_wall_slip_of_poiseuille_flow(tmp_path, magic):
    """TRT with halfway bounce-back solves force-driven Poiseuille flow as the exact parabola
    plus a uniform slip u_s = (16 Lambda - 3)/24 g dx^2/nu, i.e. the parabola of the effective
    width H_eff^2 = H^2 + (16 Lambda - 3)/3 dx^2 (Ginzburg & d'Humieres 2003): zero only for
    the default Lambda = 3/16; e.g. Lambda = 1/4 gives u_s = g/(24 nu), 0.53% of the
    centre-line speed at 8 nodes. The same slip at any tau (Lambda alone fixes it)."""
    for tau in (0.8, 1.4):
        u, exact, g, nu = trt_poiseuille(tmp_path, f"m{tau}".replace(".", "_"), magic, tau=tau)
        lam = 3 / 16 if magic is None else magic
        slip = (16 * lam - 3) / 24 * g / nu
        assert np.abs(u - exact - slip).max() < 1e-9 * exact.max(), (tau, (u - exact)[:3], slip)
        if lam != 3 / 16:
            assert abs(slip) > 1e-3 * exact.max()  # a real, visible error


def test_machmax_stops_a_flow_that_runs_with_the_default(tmp_path):
    """A force-driven channel accelerating from rest to Mach 0.087 (lattice speed 0.05) runs
    with the default machmax 0.3; with machmax 0.05 it stops at the first guard check past
    Mach 0.05, naming a Mach number above 0.05 and the lattice speed it came from
    (Mach = speed / c_s, c_s = 1/sqrt 3)."""
    nz, tau, umax = 8, 0.8, 0.05
    nu = (tau - 0.5) / 3
    g = 8 * nu * umax / nz ** 2
    args = f"nu {nu} force {g} 0 0 guard 10"
    _, ok = channel(tmp_path, "default", nz=nz, steps=3000, fix_args=args, vtk=False, thermo=50)
    rows = [l.split() for l in ok.stdout.splitlines()]
    mach = [(int(r[0]), float(r[4])) for r in rows if len(r) == 5 and r[0].isdigit()]
    assert mach[-1][1] > 0.08 and mach[-1][1] < 0.3  # the default lets it through
    # the step at which Mach first exceeded 0.05 (thermo every 50 steps brackets it)
    first_over = next(s for s, m in mach if m > 0.05)
    _, bad = channel(tmp_path, "low", nz=nz, steps=3000, fix_args=args + " machmax 0.05", vtk=False, check=False,
                     thermo=50)
    line = error_line(bad.stdout)
    m = re.search(r"Mach number (\S+) exceeds machmax 0.05 at step (\d+) at node .* \(lattice speed (\S+)\)", line or "")
    assert m, bad.stdout[-1500:]
    mach_err, step, speed = float(m.group(1)), int(m.group(2)), float(m.group(3))
    assert mach_err > 0.05 and mach_err == pytest.approx(speed * math.sqrt(3), rel=2e-3)
    assert step % 10 == 0 and first_over - 50 < step <= first_over
    # a lower bound stops even the initial state: a resting wall speed above it
    _, wall = channel(tmp_path, "wall", nz=nz, steps=10, vtk=False, check=False,
                      fix_args=f"nu {nu} wall_velocity zhi 0.02 0 0 machmax 0.03")
    assert "Mach number 0.0346 above machmax 0.03" in (error_line(wall.stdout) or ""), wall.stdout[-800:]


RESTART = """
region       ball sphere 6 4 8 2.5 units box
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt force 1e-5 0 0 &
             wall_velocity zhi 0.02 0 0 solid ball vtk 400 {prefix}
"""


def test_restart_written_on_two_ranks_continues_bitwise_on_one(tmp_path):
    """The side file is decomposition independent and so is the lattice: 200 steps on 2 ranks
    + write_restart, read on 1 rank, 200 more, equals the unbroken run on 2 ranks bit for bit
    (and on 4 ranks read back from the same file)."""
    full = ("units lj\natom_style atomic\natom_modify sort 0 0\nboundary p p f\n"
            "region box block 0 12 0 8 0 16 units box\ncreate_box 1 box\nmass 1 1.0\ntimestep 1.0\n" +
            RESTART.format(prefix="full") + "run 200\nwrite_restart lb.restart\nrun 200\n")
    (tmp_path / "in.full").write_text(full)
    run_liggghts(tmp_path / "in.full", workdir=tmp_path, ranks=2)
    head = "units lj\natom_style atomic\natom_modify sort 0 0\nread_restart lb.restart\ntimestep 1.0\n"
    for ranks, prefix in ((1, "one"), (4, "four")):
        (tmp_path / f"in.{prefix}").write_text(head + RESTART.format(prefix=prefix) + "run 200\n")
        run_liggghts(tmp_path / f"in.{prefix}", workdir=tmp_path, ranks=ranks)
    a = lb.last_pvti(tmp_path, "full")
    for prefix in ("one", "four"):
        b = lb.last_pvti(tmp_path, prefix)
        for name in ("density", "velocity"):
            assert np.array_equal(a[name], b[name]), (prefix, name)


# --- pair_style lbm/lubricate: the forces of two spheres against the documented formulas ---
LUB = """
units        lj
atom_style   granular
atom_modify  map array sort 0 0
communicate  single vel yes
boundary     p p {zb}
newton       off
read_data    two.data
{region}fix          lb all lbm/fluid dx 1 nu {nu} rho {rho} collision trt {wall}
pair_style   lbm/lubricate lb {args}
pair_coeff   * *
neighbor     1.0 bin
timestep     1.0
variable     f1x equal fx[1]
variable     f1y equal fy[1]
variable     f1z equal fz[1]
variable     f2x equal fx[2]
variable     f2y equal fy[2]
variable     f2z equal fz[2]
variable     t1x equal tqx[1]
variable     t1y equal tqy[1]
variable     t1z equal tqz[1]
variable     t2x equal tqx[2]
variable     t2y equal tqy[2]
variable     t2z equal tqz[2]
thermo_modify format float %.17g
run          0
print        "LUB ${{f1x}} ${{f1y}} ${{f1z}} ${{f2x}} ${{f2y}} ${{f2z}} ${{t1x}} ${{t1y}} ${{t1z}} ${{t2x}} ${{t2y}} ${{t2z}}"
"""
# atom_style granular: atoms "id type diameter density x y z", velocities "id vx vy vz wx wy wz"
DATA = """two spheres

2 atoms
1 atom types

0 40 xlo xhi
0 40 ylo yhi
0 40 zlo zhi

Atoms

1 1 {d!r} 1.0 {x1!r} 20.0 {z1!r}
2 1 {d!r} 1.0 {x2!r} 20.0 20.0

Velocities

1 {v1[0]!r} {v1[1]!r} {v1[2]!r} {w1[0]!r} {w1[1]!r} {w1[2]!r}
2 {v2[0]!r} {v2[1]!r} {v2[2]!r} 0.0 0.0 0.0
"""


def lub_run(tmp_path, name, gap, args="", delta=0.0, v1=(0, 0, 0), v2=(0, 0, 0), w1=(0, 0, 0), R=4.0, nu=0.1,
            rho=2.0, wall=None, fluid="", region="", ranks=1):
    """Two spheres of radius R on the x axis, surfaces `gap` apart (grain radii), or with
    `wall` one sphere at `gap` below the top wall (zhi moving with `wall`); returns the forces
    and torques on both, from `run 0` (the pair alone: no coupling to the lattice)."""
    c = 20.0
    if wall is None:
        x1, x2, z1, zb, wl = c - R - gap / 2, c + R + gap / 2, c, "p", ""
    else:
        x1, x2, z1, zb = 6.0, 30.0, 40.0 - R - gap, "f"
        wl = f"wall_velocity zhi {wall[0]} {wall[1]} 0"
    wd = tmp_path / name
    wd.mkdir()
    (wd / "two.data").write_text(DATA.format(d=2 * R, x1=float(x1), x2=float(x2), z1=float(z1),
                                             v1=[float(v) for v in v1], v2=[float(v) for v in v2],
                                             w1=[float(v) for v in w1]))
    (wd / "in.lub").write_text(LUB.format(zb=zb, nu=nu, rho=rho, args=args + f" delta {delta}", wall=wl + " " + fluid,
                                          region=region))
    _, proc, _ = run_liggghts(wd / "in.lub", workdir=wd, ranks=ranks)
    vals = next(l.split()[1:] for l in proc.stdout.splitlines() if l.startswith("LUB "))
    a = np.array([float(v) for v in vals])
    return a[0:3], a[3:6], a[6:9], a[9:12]


def lub_expected(gap_h, u12, a1, a2, mu, hcn, hct, hmin=0.01):
    """The forces of docs/styles/pair_lbm_lubricate.md on sphere 1, n = +x (towards 2)."""
    h = max(gap_h, hmin)
    n = np.array([1.0, 0, 0])
    un = u12 @ n
    fn = np.zeros(3)
    ft = np.zeros(3)
    if h < hcn:
        beta = a1 * a2 / (a1 + a2)
        fn = -6 * math.pi * mu * beta ** 2 * (1 / h - 1 / hcn) * un * n
    if h < hct:
        k = a1 * a2 * (2 * a1 ** 2 + a1 * a2 + 2 * a2 ** 2) / (a1 + a2) ** 3
        ft = -(24 / 15) * math.pi * mu * k * math.log(hct / h) * (u12 - un * n)
    return fn, ft


def test_tangential_force_and_torques_follow_the_formula(tmp_path):
    """Sphere 1 slides past sphere 2 along y and spins about z, gap 0.3 dx, with both
    default cutoffs (normal 1.2, tangential 0.5) and delta 0: force F_t = -(24/15) pi mu
    a1 a2 (2a1^2 + a1 a2 + 2a2^2)/(a1+a2)^3 ln(h_c/h) U12_t with U12 the surfaces' relative
    velocity (translation and rotation), -F on sphere 2, torque a n x F_t on each; no normal
    force (no normal motion). To 1e-12."""
    R, nu, rho, gap = 4.0, 0.1, 2.0, 0.3
    v1, w1 = np.array([0, 0.01, 0]), np.array([0, 0, 0.002])
    f1, f2, t1, t2 = lub_run(tmp_path, "tang", gap, v1=v1, w1=w1, R=R, nu=nu, rho=rho)
    n = np.array([1.0, 0, 0])
    u12 = v1 + R * np.cross(w1, n)  # sphere 2 at rest
    fn, ft = lub_expected(gap, u12, R, R, nu * rho, 1.2, 0.5)
    assert np.abs(fn).max() == 0 and abs(ft[1]) > 0
    scale = abs(ft[1])
    assert np.abs(f1 - ft).max() < 1e-12 * scale, (f1, ft)
    assert np.abs(f2 + ft).max() < 1e-12 * scale
    assert np.abs(t1 - R * np.cross(n, ft)).max() < 1e-12 * scale * R
    assert np.abs(t2 - R * np.cross(n, ft)).max() < 1e-12 * scale * R  # (-a n) x (-F): the same
    # the magnitude itself, written out for equal spheres: k = 5a/8, so F = -pi mu a ln(hc/h) U
    assert ft[1] == pytest.approx(-math.pi * nu * rho * R * math.log(0.5 / gap) * u12[1], rel=1e-12)


@pytest.mark.parametrize("args,hcn,hct", [("", 1.2, 0.5), ("normal 2.0", 2.0, 0.5), ("tangential 0.9", 1.2, 0.9),
                                          ("normal 0.8 tangential 1.5", 0.8, 1.5)])
def test_normal_and_tangential_set_the_cutoffs(tmp_path, args, hcn, hct):
    """An oblique approach (normal and tangential relative velocity) at gaps across the
    cutoffs: each term follows its formula with h_c = the keyword x dx and is zero at and
    beyond it."""
    R, nu, rho = 3.0, 0.05, 1.5
    v1, v2 = np.array([0.004, 0.003, -0.002]), np.array([-0.002, 0, 0.001])
    for k, gap in enumerate((0.2, 0.45, 0.7, 1.0, 1.4, 1.9, 2.2)):
        f1, f2, _, _ = lub_run(tmp_path, f"c{k}", gap, args=args, v1=v1, v2=v2, R=R, nu=nu, rho=rho)
        fn, ft = lub_expected(gap, v1 - v2, R, R, nu * rho, hcn, hct)
        want = fn + ft
        tol = 1e-12 * max(np.abs(want).max(), 1e-30)
        assert np.abs(f1 - want).max() <= tol, (gap, f1, want)
        assert np.abs(f2 + want).max() <= tol
        assert (np.abs(fn).max() > 0) == (gap < hcn) and (np.abs(ft).max() > 0) == (gap < hct)


# two components of different viscosity, script units with rho 2: A at 2.0 (lattice 1) and
# B at 0.1 (lattice 0.05) fill the box; the slab around the gap (x 17-23) is B's instead
COMPONENTS = "component A nu 0.1 rho 2.0 component B nu 0.02 rho 0.1 shanchen A B 3.0"
B_SLAB = "region slab block 17 23 INF INF INF INF units box\n"


@pytest.mark.parametrize("ranks", [1, 2])
def test_the_gap_viscosity_is_the_mixture_found_there(tmp_path, ranks):
    """With components the lubrication uses the dynamic viscosity of the fluid in the gap,
    sum_c rho_c nu_c (docs/styles/pair_lbm_lubricate.md): in A with a little B,
    2.0 x 0.1 + 0.1 x 0.02 = 0.202; where the init region puts B (2.0, and A at 0.1),
    0.1 x 0.1 + 2.0 x 0.02 = 0.05; both against the formula with that mu to 1e-12 (the
    densities are the populations' sums, exact to round-off). On 2 ranks the gap lies on the
    subdomains' border (x = 20): each rank reads its halo and gets the same forces."""
    R, gap = 4.0, 0.3
    v1 = np.array([0.004, 0.003, 0.0])
    for name, mu, extra in (("A", 0.202, ""), ("B", 0.05, " init region slab component B rho 2.0 component A rho 0.1")):
        fluid = COMPONENTS + extra
        f1, f2, _, _ = lub_run(tmp_path, f"{name}{ranks}", gap, v1=v1, R=R, nu=0.1, rho=2.0, fluid=fluid,
                               region=B_SLAB, ranks=ranks)
        fn, ft = lub_expected(gap, v1, R, R, mu, 1.2, 0.5)
        want = fn + ft
        assert np.abs(f1 - want).max() < 1e-12 * np.abs(want).max(), (name, f1, want)
        assert np.abs(f2 + want).max() < 1e-12 * np.abs(want).max(), (name, f2, want)


def test_delta_widens_the_hydrodynamic_radius(tmp_path):
    """`delta D` adds D dx to each radius: gap h = r - 2(a + D), the formulas with a + D. With
    delta 0.25 a pair 0.8 apart (grain surfaces) has h = 0.3: the same force as a pair of
    radius a + 0.25 at grain gap 0.3 with delta 0; and a negative delta shrinks them."""
    v1 = np.array([0.003, 0.004, 0])
    R = 4.0
    for delta in (0.25, -0.1):
        gap = 0.3 + 2 * delta
        f_d, _, _, _ = lub_run(tmp_path, f"d{delta}", gap, delta=delta, v1=v1, R=R)
        fn, ft = lub_expected(0.3, v1, R + delta, R + delta, 0.2, 1.2, 0.5)
        assert np.abs(f_d - (fn + ft)).max() < 1e-12 * np.abs(fn + ft).max(), (delta, f_d, fn + ft)
        f_0, _, _, _ = lub_run(tmp_path, f"e{delta}", 0.3, delta=0.0, v1=v1, R=R + delta)
        assert np.abs(f_d - f_0).max() < 1e-12 * np.abs(f_0).max()


def test_moving_wall_is_the_infinite_sphere(tmp_path):
    """A sphere 0.25 dx below the lattice's moving top wall (zhi at 0.01 in x), resting: the
    wall limits a2 -> infinity of the formulas, beta = a and k = 2a, with the wall's velocity:
    F_t = +(24/15) pi mu 2a ln(h_c/h) U_wall on the sphere (dragged along), torque a n x F_t."""
    R, gap, uw = 4.0, 0.25, 0.01
    f1, _, t1, _ = lub_run(tmp_path, "wall", gap, R=R, wall=(uw, 0))
    mu = 0.2
    want = (24 / 15) * math.pi * mu * 2 * R * math.log(0.5 / gap) * uw
    assert f1[0] == pytest.approx(want, rel=1e-12) and abs(f1[1]) < 1e-18 and abs(f1[2]) < 1e-18
    n = np.array([0, 0, 1.0])
    assert np.abs(t1 - R * np.cross(n, f1)).max() < 1e-12 * R * want
