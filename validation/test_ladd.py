"""fix lbm/couple/ladd: drag on periodic arrays, momentum, decomposition, bad input."""
import numpy as np
import pytest

import ladd
from common import SCRIPTS, error_line, error_of, run_liggghts


def test_drag_on_periodic_arrays():
    # Sangani & Acrivos with R_h = R + 0.0631 (TRT), c = 0.07-0.16, R = 4-8, each case within
    # its own tolerance (ladd.DRAG_CASES_QUICK: measured +0.04%, -0.26%, +1.78%, plus 0.25 points)
    res = ladd.drag_array()
    assert res["passed"], res


def test_torque_on_rotating_sphere():
    # 8 pi mu R_h^3 Omega/(1 - c) within 0.4% (ladd.TORQUE_CASES_QUICK): measured +0.13% at
    # R = 4 (the full set, test_drag_and_torque_full_sets: -0.38% at R = 6, +1.49% at R = 8)
    res = ladd.torque()
    assert res["passed"], res


@pytest.mark.validation
def test_drag_and_torque_full_sets():
    assert ladd.drag_array(full=True)["passed"]
    assert ladd.torque(full=True)["passed"]


@pytest.mark.parametrize("rhop,implicit", [(2.0, False), (0.5, True)])
def test_settling_in_a_closed_tube(rhop, implicit):
    # within 0.5% (ladd.TUBE_QUICK) of Stokes drag with the tube's wall correction (Bohlin),
    # the tube radius from its own Poiseuille flow; the quick tube (Rc 16, lambda = 0.25):
    # measured +0.23% for both, Re = 0.04
    res = ladd.settling_tube(rhop=rhop, implicit=implicit, full=False)
    assert res["passed"], res
    assert res["travel"] > 2  # it moved: nodes were covered and uncovered all along


@pytest.mark.validation
@pytest.mark.parametrize("rhop,implicit", [(2.0, False), (0.5, True)])
def test_settling_in_the_full_closed_tube(rhop, implicit):
    # the same at Rc 24, lambda = 0.17 (ladd.TUBE_FULL, 0.45%): measured +0.17% for both, Re = 0.025
    res = ladd.settling_tube(rhop=rhop, implicit=implicit)
    assert res["passed"], res
    assert res["travel"] > 2


def test_settling_sphere_reaches_the_periodic_box_terminal_velocity():
    # within 0.5% (ladd.SETTLING_TOLERANCE) of the slip that the periodic box's drag
    # correction predicts; measured +0.21% at R = 5, L = 32 with the grain covering and
    # uncovering nodes throughout
    res = ladd.settling()
    assert res["passed"], res
    assert res["terminal_velocity"] < 0


@pytest.mark.parametrize("rhop,tolerance", [(0.5, 0.005), (0.1, 0.01)])
def test_light_grain_settles_with_the_implicit_update(rhop, tolerance):
    # Below the explicit limit 2.6 dx/R (0.65 at R = 4) the implicit velocity update keeps
    # the grain stable. Measured at R = 4, L = 24: +0.21% (0.5), -0.73% (0.1); tolerances
    # the measured error plus 0.25 points (as in ladd.py); explicit at 0.5 gives -62%.
    res = ladd.settling(R=4, L=24, rhop=rhop, implicit=True, tolerance=tolerance)
    assert res["passed"], res


def test_implicit_update_does_not_depend_on_ranks():
    """The link sums of a grain split over two ranks meet at its owner: 2 ranks give the
    terminal velocity of 1 rank to 1e-10."""
    a = ladd.settling(R=4, L=24, rhop=0.1, implicit=True)
    b = ladd.settling(R=4, L=24, rhop=0.1, implicit=True, ranks=2)
    assert abs(a["terminal_velocity"] - b["terminal_velocity"]) <= 1e-10 * abs(a["terminal_velocity"])


def test_hydrodynamic_radius_of_trt_does_not_depend_on_tau():
    """The calibration is a function of tau: for TRT with Lambda = 3/16 a constant. Two
    tau values must give the same R_h to 0.005 lattice spacings (measured spread 0.0002)."""
    rh = [ladd.hydrodynamic_radius(24, *ladd.drag_run(24, 4, tau)[:2], tau) for tau in (0.7, 1.5)]
    assert abs(rh[0] - rh[1]) < 0.005, rh
    assert abs(rh[0] - 4 - ladd.DELTA_TRT) < 0.005, rh


@pytest.mark.parametrize("ranks", [1, 2])
def test_momentum_is_conserved(ranks):
    res = ladd.momentum(ranks=ranks)
    assert res["passed"], res


def trajectory(tmp_path, ranks, steps=150):
    text = (SCRIPTS / "lb_ladd/in.momentum").read_text().replace(
        "run          ${nsteps}",
        'dump d all custom ${nsteps} traj.dump id x y z vx vy vz\n'
        'dump_modify d sort id format "%d %.17g %.17g %.17g %.17g %.17g %.17g"\nrun          ${nsteps}')
    tmp_path.mkdir(parents=True, exist_ok=True)
    (tmp_path / "in.traj").write_text(text)
    run_liggghts(tmp_path / "in.traj", {"nsteps": steps}, ranks=ranks, workdir=tmp_path)
    lines = (tmp_path / "traj.dump").read_text().splitlines()
    last = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    return np.array([[float(v) for v in l.split()] for l in lines[last + 1:]])


@pytest.mark.parametrize("ranks", [2, 4])
def test_trajectories_do_not_depend_on_ranks(tmp_path, ranks):
    """Grains crossing subdomain boundaries: 2 and 4 ranks follow 1 rank to 1e-10."""
    a = trajectory(tmp_path / "np1", 1)
    b = trajectory(tmp_path / "npN", ranks)
    scale = np.abs(a[:, 4:]).max()
    assert np.abs(a[:, 1:4] - b[:, 1:4]).max() < 1e-10
    assert np.abs(a[:, 4:] - b[:, 4:]).max() / scale < 1e-10


BAD = """
units lj
atom_style granular
atom_modify map array sort 0 0
communicate single vel yes
boundary p p p
newton off
region box block 0 16 0 16 0 16 units box
create_box 1 box
create_atoms 1 single 8 8 8 units box
set atom 1 diameter {d} density 1.0
neighbor 1.0 bin
timestep 1.0
{fixes}
run 2
"""
LB = "fix lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt"


def test_small_radius_warns_with_expected_error(tmp_path):
    (tmp_path / "in.warn").write_text(BAD.format(d=6.0, fixes=LB + "\nfix cpl all lbm/couple/ladd lb"))
    _, proc, _ = run_liggghts(tmp_path / "in.warn", workdir=tmp_path)
    assert "3.00 lattice spacings" in proc.stdout and "WARNING" in proc.stdout


# --- hard cases (issue: LB part 2, section 4) -----------------------------------------
HARD = """
units lj
atom_style granular
atom_modify map array sort 0 0
communicate single vel yes
boundary {boundary}
newton off
region box block 0 {L} 0 {L} 0 {H} units box
create_box 1 box
{atoms}
set group all diameter 8.0 density {rhop}
{velocity}
fix m1 all property/global youngsModulus peratomtype 5.0
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
neighbor 1.0 bin
neigh_modify delay 0
{walls}
timestep 1.0
fix grav all gravity {gred} vector 0 0 -1
fix move all nve/sphere
fix lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt
fix cpl all lbm/couple/ladd lb implicit {implicit}
compute zc all reduce ave z
compute vz all reduce ave vz
thermo_style custom step f_lb[1] f_lb[5] c_zc c_vz f_lb[4]
thermo_modify format float %.12g
thermo 50
run {steps}
"""
WALLS = "\n".join(f"fix w{k} all wall/gran model hertz tangential history primitive type 1 {p}"
                  for k, p in enumerate(["zplane 0", "zplane 48"]))


def hard_run(tmp_path, ranks=1, **kw):
    values = dict(boundary="p p f", L=24, H=48, atoms="create_atoms 1 single 12 12 24 units box", rhop=2.0,
                  velocity="", walls=WALLS, gred=1e-4, steps=300, implicit="no")
    values.update(kw)
    tmp_path.mkdir(parents=True, exist_ok=True)
    (tmp_path / "in.hard").write_text(HARD.format(**values))
    _, proc, _ = run_liggghts(tmp_path / "in.hard", ranks=ranks, workdir=tmp_path, check=False)
    rows = [l.split() for l in proc.stdout.splitlines() if re.match(r"^\s*\d+\s+[-+0-9.eE]+\s", l)]
    return proc, np.array([[float(v) for v in r] for r in rows]) if rows else None


import re  # noqa: E402


def pushed_grain(tmp_path, rhop, implicit):
    """One grain (R = 4) at mid-height between walls, pushed down by a force per unit volume f
    (its buoyant weight, 2e-4 (rho_p - rho_f) g-units; the neutral grain, which has none, by the
    force of the rho_p = 2 grain): (f, vz at step 400)."""
    f = 2e-4 * (rhop - 1) if rhop != 1 else 2e-4
    proc, rows = hard_run(tmp_path, rhop=rhop, gred=f / rhop, steps=400, implicit=implicit)
    assert proc.returncode == 0 and rows is not None, proc.stdout[-1500:]
    assert np.all(np.isfinite(rows))
    return f, rows[-1, 4]


@pytest.fixture(scope="module")
def reference_mobility(tmp_path_factory):
    """-vz/f of the rho_p = 2 grain (explicit) at step 400."""
    f, vz = pushed_grain(tmp_path_factory.mktemp("mobility"), 2.0, "no")
    return -vz / f


@pytest.mark.parametrize("rhop,implicit", [(0.5, "yes"), (0.8, "no"), (1.0, "no"), (10.0, "no"), (10.0, "yes")])
def test_heavy_and_light_grains(tmp_path, rhop, implicit, reference_mobility):
    """rho_p/rho_f from 0.5 (R = 4: below the explicit-coupling limit 2.6 dx/R = 0.65, so
    implicit) to 10, between walls, each pushed by a force per unit volume f (pushed_grain).
    Stokes flow is linear in the force, so once a grain's inertia has relaxed it moves at the
    same mobility -vz/f whatever its density. Its relaxation time (rho_p + 1/2) 2 R^2/(9 nu)
    is 36-89 steps for rho_p <= 2, so at step 400 the light and neutral grains move at the
    rho_p = 2 grain's mobility (18.2 in lattice units), within 3% (measured +2.0% at 0.5,
    +0.3% at 0.8: the lighter grains' shorter memory of the start). The rho_p = 10 grain
    (373 steps) is still accelerating: without added mass and history force at
    1 - exp(-400/373) = 0.66 of it, with them between that and 1 (measured 0.81, explicit and
    implicit alike)."""
    f, vz = pushed_grain(tmp_path, rhop, implicit)
    ratio = -vz / f / reference_mobility
    if rhop <= 2:
        assert abs(ratio - 1) < 0.03, (ratio, vz, reference_mobility)
    else:
        assert 0.66 < ratio < 0.95, (ratio, vz, reference_mobility)


def test_heavy_grain_moves_alike_explicit_and_implicit(tmp_path):
    """rho_p/rho_f = 10, where both updates are stable: the implicit one solves the same
    equation of motion, so the velocities at step 400 agree to 0.5% (measured 0.22%: the
    implicit update's O(dt) difference in the coupling)."""
    _, a = pushed_grain(tmp_path / "explicit", 10.0, "no")
    _, b = pushed_grain(tmp_path / "implicit", 10.0, "yes")
    assert abs(b / a - 1) < 0.005, (a, b)


def test_too_light_grain_is_refused(tmp_path):
    """rho_p/rho_f = 0.5 at R = 4 dx is below the explicit stability limit, 0.03 below the
    implicit one (0.2 dx/R = 0.05): clear errors that say what to change, not a NaN."""
    proc, _ = hard_run(tmp_path / "explicit", rhop=0.5, gred=-2e-4, steps=50)
    line = error_line(proc.stdout)
    assert line is not None and "too light" in line and "0.65" in line and "implicit yes" in line, \
        proc.stdout[-1500:]
    proc, _ = hard_run(tmp_path / "implicit", rhop=0.03, gred=-2e-4, steps=50, implicit="yes")
    line = error_line(proc.stdout)
    assert line is not None and "too light even for the implicit" in line and "0.05" in line, proc.stdout[-1500:]


def test_fast_grain_trips_the_guard(tmp_path):
    """A grain at lattice speed 0.4 (Mach 0.69, above machmax 0.3): stopped with its speed."""
    proc, _ = run_liggghts_text(tmp_path, HARD.format(boundary="p p p", L=24, H=24, atoms="create_atoms 1 single 12 12 12 units box",
                                                      rhop=5.0, velocity="velocity all set 0.4 0 0", walls="", gred=0.0,
                                                      steps=300, implicit="no"))
    line = error_line(proc.stdout)
    assert line is not None and "Mach 0.693" in line, proc.stdout[-1500:]


def run_liggghts_text(tmp_path, text, ranks=1):
    tmp_path.mkdir(parents=True, exist_ok=True)
    (tmp_path / "in.t").write_text(text)
    _, proc, _ = run_liggghts(tmp_path / "in.t", ranks=ranks, workdir=tmp_path, check=False)
    return proc, None


def test_grains_touching_walls_and_each_other(tmp_path):
    """Two touching grains (R = 4, rho_p 2) resting on the floor: contacts, walls and the
    lattice together. Each rests on the floor with the Hertz overlap of its buoyant weight
    m g', delta = (3 m g'/(4 E* sqrt(R)))^(2/3), E* = E/(2 (1 - nu^2)): 0.0377 dx, to 1%
    (measured 6e-5 at step 400; the damped contact oscillation still moves it by 0.1% between
    outputs), so neither the background pressure (which once pushed grains into the floor with
    ~100 times their weight) nor the lattice adds a force at rest. Side by side they stay in
    touch: the centres 2R apart to 0.02 dx (measured 2R + 0.009: nudged apart on landing)."""
    atoms = "create_atoms 1 single 8 12 4 units box\ncreate_atoms 1 single 16 12 4 units box"
    walls = WALLS + ('\ndump d all custom 400 grains.dump id x y z\n'
                     'dump_modify d sort id format "%d %.17g %.17g %.17g"')
    proc, rows = hard_run(tmp_path, atoms=atoms, steps=400, walls=walls)
    assert proc.returncode == 0 and np.all(np.isfinite(rows)), proc.stdout[-1500:]
    R, rhop, gred, E, nu = 4.0, 2.0, 1e-4, 5.0, 0.3  # hard_run's defaults, the HARD materials
    weight = rhop * 4 / 3 * np.pi * R ** 3 * gred
    hertz = (3 * weight / (4 * E / (2 * (1 - nu * nu)) * np.sqrt(R))) ** (2 / 3)
    lines = (tmp_path / "grains.dump").read_text().splitlines()  # steps 0 and 400: the last
    xyz = np.array([[float(v) for v in l.split()[1:]] for l in lines[-2:]])
    assert np.all(np.abs((R - xyz[:, 2]) / hertz - 1) < 0.01), (R - xyz[:, 2], hertz)
    assert abs(np.linalg.norm(xyz[1] - xyz[0]) - 2 * R) < 0.02, xyz


def test_dense_packing(tmp_path):
    """Solid fraction 0.44 (cubic packing of 64 grains, gaps of 0.5 dx), periodic, the grains
    under gravity g' = 1e-4 and nothing holding the fluid: the only external force is the
    grains' weight, so fluid plus grain momentum grows as N m g' t, through the gaps' strong
    coupling and the covering and uncovering of nodes. Within half of one step's impulse
    N m g' (the fluid's and the grains' momenta are sampled at different points of the step;
    measured at most 0.23 of it, at steps 50-150: 0.4% to 0.1% of the total)."""
    atoms = ("lattice sc $(1/8.5^3) origin 0.5 0.5 0.5\nregion all block 0 34 0 34 0 34 units box\n"
             "create_atoms 1 region all")
    proc, rows = hard_run(tmp_path, boundary="p p p", L=34, H=34, atoms=atoms, walls="", gred=1e-4, steps=150)
    assert proc.returncode == 0 and rows is not None and np.all(np.isfinite(rows)), proc.stdout[-1500:]
    n, m, g = 4 ** 3, 2.0 * 4 / 3 * np.pi * 4.0 ** 3, 1e-4  # hard_run's defaults: R = 4, rho_p 2
    steps, vz, pfluid = rows[:, 0], rows[:, 4], rows[:, 5]
    assert len(steps) == 4 and np.all(pfluid[1:] < 0), rows  # the falling grains drag the fluid
    total = pfluid + n * m * vz
    assert np.all(np.abs(total + n * m * g * steps) <= 0.5 * n * m * g), (total, -n * m * g * steps)


def test_touching_grains_across_a_processor_boundary(tmp_path):
    """Two grains in contact across the middle plane: 2 ranks follow 1 rank."""
    atoms = "create_atoms 1 single 12 12 20.5 units box\ncreate_atoms 1 single 12.5 12.5 27.6 units box"
    _, a = hard_run(tmp_path / "np1", atoms=atoms, steps=200)
    _, b = hard_run(tmp_path / "np2", ranks=2, atoms=atoms, steps=200)
    assert a is not None and b is not None
    assert np.abs(a[-1, 3] - b[-1, 3]) < 1e-10 and np.abs(a[-1, 4] - b[-1, 4]) < 1e-12


def test_lubrication_pair_is_equal_and_opposite(tmp_path):
    """Two spheres approaching at fixed speed: the force on each (lattice + lubrication) is
    equal and opposite, resists the approach, and grows as the gap closes."""
    wd, _, _ = run_liggghts(SCRIPTS / "lb_ladd/in.lubrication",
                            {"L": 40, "R": 5, "gap0": 2.4, "gapend": 0.3, "speed": 2e-3}, workdir=tmp_path)
    d = np.loadtxt(tmp_path / "lubrication.dat", comments="#")
    gap, f1, f2 = d[:, 0], d[:, 1], d[:, 2]
    assert np.all(f1[5:] < 0)                       # sphere 1 moves +x, is pushed back
    assert f1[-1] < 1.5 * f1[len(f1) // 2]         # stronger near contact (1/h)
    # the set-up is mirror symmetric on the lattice: equal and opposite to round-off
    assert np.abs(f1 + f2).max() < 1e-10 * np.abs(f1).max()


def test_squeeze_force_against_exact_two_sphere_solution():
    """Lattice + lubrication against the exact two-sphere squeeze (Brenner 1961 series),
    gaps 2 dx to 0.4 dx (0.07 R) at R = 6; the 10% scatter bound is explained in ladd.py."""
    res = ladd.lubrication()
    assert res["passed"], res


@pytest.mark.validation
def test_squeeze_force_at_radius_8():
    res = ladd.lubrication(R=8, L=64)
    assert res["passed"], res


def test_unfix_and_clear_leave_no_dangling_coupling(tmp_path):
    """unfix the coupling and run on; then clear and set everything up again."""
    body = BAD.format(d=8.0, fixes=LB + "\nfix cpl all lbm/couple/ladd lb").replace("run 2", "run 3\nunfix cpl\nrun 3")
    (tmp_path / "in.uc").write_text(body + "\nclear\n" + body)
    _, proc, _ = run_liggghts(tmp_path / "in.uc", workdir=tmp_path, check=False)
    assert proc.returncode == 0 and error_line(proc.stdout) is None, proc.stdout[-2000:]
    assert proc.stdout.count("Loop time") == 4


def test_shear_near_wall_resists_and_grows_as_the_gap_closes(tmp_path):
    """A sphere sliding along the floor: the force opposes the motion and grows as the gap
    closes (quantitative check against Goldman, Cox & Brenner is open, docs/validation.md)."""
    forces = []
    for gap in (2.0, 0.5):
        _, proc, _ = run_liggghts(SCRIPTS / "lb_ladd/in.shear_wall", {"L": 24, "R": 5, "gap": gap, "nsteps": 3000},
                                  workdir=tmp_path / f"g{gap}")
        last = [l.split() for l in proc.stdout.splitlines() if re.match(r"^\s*\d+\s+[-+0-9.eE]+\s", l)][-1]
        forces.append(float(last[1]))
    assert forces[0] < 0 and forces[1] < forces[0]
