"""fix lbm/fluid with Shan-Chen components: surface tension (Laplace and the flat
interface's pressure tensor), mass, decomposition independence, restart, the stability
guard and bad input (validation/shanchen.py holds the cases)."""
import numpy as np
import pytest

import lb
import shanchen
from common import SCRIPTS, error_line, run_liggghts


@pytest.mark.long  # started first (conftest.py)
@pytest.mark.xdist_group("sc-laplace")
def test_laplace_law():
    # dp = 2 sigma / R over R = 8..14 at G = 6: linear-fit residual under 2% (the issue's
    # bound; measured 0.33%), and Laplace's sigma within 2% of the flat interface's
    # pressure-tensor sigma (measured -1.4%); sigma grows with G (5.5, 6, 6.5).
    res = shanchen.laplace()
    assert res["passed"], res
    sig = [res["by_G"][str(G)]["sigma_flat"] for G in shanchen.QUICK["G"]]
    assert sig[0] < sig[1] < sig[2], sig


@pytest.mark.validation
def test_crosscheck_with_lbmpy():
    # the same flat interfaces (psi exponential at G = 6 and 4.5, psi density at 3.6) and a
    # droplet (G = 6, R = 10) run with lbmpy's kernels (validation/lbmpy_shanchen.py): bulk
    # densities, sigma and the droplet's pressure jump and radius within 1% (the issue's
    # bound; measured: 7e-7 at G = 6 after 6000 steps, 1e-11 at 4.5 after 60000, the droplet's
    # dp 1.6e-5 and R 2.1e-4, what is left of the two codes' different first steps)
    pytest.importorskip("lbmpy", reason="make validate installs requirements-bench.txt")
    res = shanchen.crosscheck()
    assert res["passed"], res


def test_flat_interface_is_symmetric_and_segregated():
    # two components with equal tau and mirrored starting densities: the coexisting phases
    # mirror each other (bitwise: the arithmetic is symmetric), and at G = 6 the minority
    # density is under 4% of the majority (measured 0.0388 / 1.0473 = 3.7%)
    r = shanchen.flat(6.0, nsteps=3000)
    assert r["symmetry"] < 1e-12, r
    assert r["rho_B_minor"] / r["rho_A_major"] < 0.04, r


THREE = """
units        lj
atom_style   atomic
atom_modify  sort 0 0
boundary     p p f
region       box block 0 4 0 4 0 48 units box
create_box   1 box
mass         1 1.0
timestep     1.0
region       low block INF INF INF INF INF 16 units box
region       mid block INF INF INF INF 16 32 units box
region       top block INF INF INF INF 32 INF units box
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt component A rho 0.04 component B rho 0.04 &
             component C rho 0.04 shanchen A B 6 shanchen B C 6 shanchen A C 6 &
             init region low component A rho 1.05 init region mid component B rho 1.05 &
             init region top component C rho 1.05 wall_velocity zhi 0.01 0 0 vtk 3000 three
thermo_style custom step f_lb[7] f_lb[8] f_lb[9]
thermo_modify format float %.17g
thermo       500
run          3000
"""


def test_three_components_separate_and_keep_their_masses(tmp_path):
    # three layers, every pair at G = 6, walls below and above (the top one moving): each
    # layer stays its component's (majority over 10x the others there; measured 30x), and
    # each component's mass is constant to round-off (1e-12 relative; lb-mass's bound)
    (tmp_path / "in.three").write_text(THREE)
    wd, proc, _ = run_liggghts(tmp_path / "in.three", workdir=tmp_path)
    rows = [[float(v) for v in l.split()[1:]] for l in proc.stdout.splitlines()
            if l.strip() and l.split()[0].isdigit() and len(l.split()) == 4]
    for c in range(3):
        assert max(abs(r[c] / rows[0][c] - 1) for r in rows) < 1e-12, rows
    f = lb.last_pvti(wd, "three")
    for name, z in (("A", 8), ("B", 24), ("C", 40)):
        others = [o for o in "ABC" if o != name]
        mine = f[f"density_{name}"][z, 0, 0]
        assert all(mine > 10 * f[f"density_{o}"][z, 0, 0] for o in others), (name, mine)


def test_each_component_mass_is_conserved():
    res = shanchen.mass()
    assert res["passed"], res


def mass_scene(tmp_path, ranks, steps=300, extra=""):
    text = (SCRIPTS / "lb_shanchen/in.mass").read_text()
    tmp_path.mkdir(parents=True, exist_ok=True)
    (tmp_path / "in.scene").write_text(text + extra)
    wd, _, _ = run_liggghts(tmp_path / "in.scene", {"nsteps": steps, "vtkevery": steps}, ranks=ranks, workdir=tmp_path)
    return lb.last_pvti(wd, "mass")


@pytest.mark.parametrize("ranks", [2, 4])
def test_components_are_bitwise_equal_on_1_2_4_ranks(tmp_path, ranks):
    """Walls, a moving wall, an obstacle (their virtual fluid), a body force and a droplet:
    every field the same bit for bit on 1, 2 and 4 ranks."""
    ref = mass_scene(tmp_path / "np1", 1)
    other = mass_scene(tmp_path / f"np{ranks}", ranks)
    for name in ("density_A", "density_B", "velocity", "order"):
        assert np.array_equal(ref[name], other[name]), name


def grains_scene(tmp_path, ranks, steps=300):
    tmp_path.mkdir(parents=True, exist_ok=True)
    wd, _, _ = run_liggghts(SCRIPTS / "lb_shanchen/in.mass_grains", {"nsteps": steps, "vtkevery": steps},
                            ranks=ranks, workdir=tmp_path)
    return lb.last_pvti(wd, "mass")


@pytest.mark.parametrize("ranks", [2, 4])
def test_components_with_wetting_grains_are_bitwise_equal_on_1_2_4_ranks(tmp_path, ranks):
    """Two grains driven through the scene (one wetted by A, crossing the droplet): their
    covering, virtual fluid and bounce-back give the same fields bit for bit on any rank count
    (their motion is prescribed, so the grains' summed forces do not feed back)."""
    ref = grains_scene(tmp_path / "np1", 1)
    other = grains_scene(tmp_path / f"np{ranks}", ranks)
    for name in ("density_A", "density_B", "velocity", "solid"):
        assert np.array_equal(ref[name], other[name]), name


RESTART = """
units        lj
atom_style   atomic
atom_modify  sort 0 0
{setup}
region       ball sphere 8 6 10 2.5 units box
region       drop sphere 4 6 12 3.5 units box
timestep     1.0
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt force 1e-5 0 0 &
             component A rho 0.05 component B rho 1.0 nu 0.15 shanchen A B 5.0 &
             init region drop component A rho 1.0 component B rho 0.05 &
             wall_velocity zhi 0.02 0 0 solid ball vtk 400 {prefix}
{run}
"""
SETUP = "boundary p p f\nregion box block 0 16 0 12 0 20 units box\ncreate_box 1 box\nmass 1 1.0"


@pytest.mark.parametrize("ranks_first,ranks_second", [(1, 1), (2, 2), (2, 1)])
def test_restart_with_components_continues_bitwise(tmp_path, ranks_first, ranks_second):
    """400 steps equal 200 + write_restart + read_restart (any rank count) + 200."""
    (tmp_path / "in.full").write_text(RESTART.format(setup=SETUP, prefix="full",
                                                     run="run 200\nwrite_restart sc.restart\nrun 200"))
    (tmp_path / "in.cont").write_text(RESTART.format(setup="read_restart sc.restart", prefix="cont", run="run 200"))
    run_liggghts(tmp_path / "in.full", ranks=ranks_first, workdir=tmp_path)
    run_liggghts(tmp_path / "in.cont", ranks=ranks_second, workdir=tmp_path)
    full, cont = lb.last_pvti(tmp_path, "full"), lb.last_pvti(tmp_path, "cont")
    for name in ("density_A", "density_B", "velocity"):
        assert np.array_equal(full[name], cont[name]), name


@pytest.mark.long  # started first (conftest.py)
@pytest.mark.xdist_group("sc-contact-angle")
def test_contact_angle_from_the_wetting_shift():
    # a grain started 1.5 dx above the interface (24 x 24 x 40 nodes, 4000 steps): 90 degrees
    # at zero shift within 3 (the bound; measured 91.4, the grain still settling at
    # 7e-5 per step), a shift on B mirroring the same shift on A within 3 degrees (measured
    # 2.6), and theta falling with A's shift (A 0.2: 60.7 degrees)
    res = shanchen.contact_angle()
    assert res["passed"], res


@pytest.mark.xdist_group("sc-adsorption")
def test_neutral_grain_is_captured_by_the_interface():
    # released 2 dx above the interface, it rests at the interface (|h| < R/4; measured
    # 0.03 R) and stays (|v| < 1e-3); its trapping energy outweighs a Ca = 0.1 shear's work
    # on it (ratio > 1; measured 32)
    res = shanchen.adsorption()
    assert res["passed"], res
    assert res["trap_over_shear"] > 1.0, res


GRAINS_HEAD = """
units        lj
atom_style   granular
atom_modify  map array sort 0 0
communicate  single vel yes
boundary     p p f
newton       off
region       box block 0 16 0 12 0 20 units box
create_box   2 box
create_atoms 1 single 3.0 0.5 10.0 units box
create_atoms 2 single 10.0 6.0 15.0 units box
set          group all diameter 5 density 3.0
"""
GRAINS_STYLES = """
region       ball sphere 8 6 10 2.5 units box
region       drop sphere 4 6 12 3.5 units box
neighbor     1.0 bin
timestep     1.0
fix          drive all move linear 0.01 0 0
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt force 1e-5 0 0 &
             component A rho 0.05 component B rho 1.0 nu 0.15 shanchen A B 5.0 &
             init region drop component A rho 1.0 component B rho 0.05 &
             wall_velocity zhi 0.02 0 0 solid ball vtk 400 {prefix}
fix          cpl all lbm/couple/ladd lb wetting A 0.1 type 2
thermo_style custom step f_cpl[8] f_cpl[9]
thermo_modify format float %.17g
thermo       100
"""


def test_restart_with_components_and_wetting_grains_continues_bitwise(tmp_path):
    """400 steps equal 200 + write_restart + read_restart + the styles again + 200, with the
    grains' covering, wetting and per-component mass bookkeeping (f_cpl[8], f_cpl[9])."""
    (tmp_path / "in.full").write_text(GRAINS_HEAD + GRAINS_STYLES.format(prefix="full")
                                      + "run 200\nwrite_restart sc.restart\nrun 200\n")
    (tmp_path / "in.cont").write_text("read_restart sc.restart\natom_modify sort 0 0\ncommunicate single vel yes\nnewton off\n"
                                      + GRAINS_STYLES.format(prefix="cont") + "run 200\n")
    _, full_proc, _ = run_liggghts(tmp_path / "in.full", workdir=tmp_path)
    _, cont_proc, _ = run_liggghts(tmp_path / "in.cont", workdir=tmp_path)
    full, cont = lb.last_pvti(tmp_path, "full"), lb.last_pvti(tmp_path, "cont")
    for name in ("density_A", "density_B", "velocity", "solid"):
        assert np.array_equal(full[name], cont[name]), name
    last = lambda out: [l.split() for l in out.splitlines() if l.strip().startswith("400 ")][-1]
    assert last(full_proc.stdout) == last(cont_proc.stdout)


def test_too_strong_interaction_is_stopped_with_the_place(tmp_path):
    # G = 9 drives the minority density below zero within 100 steps (measured at step 100)
    _, proc, _ = run_liggghts(SCRIPTS / "lb_shanchen/in.flat", {"G": 9.0, "nsteps": 1000}, workdir=tmp_path,
                              check=False)
    line = error_line(proc.stdout)
    assert line is not None and "went negative" in line and "at node" in line and "shanchen" in line, proc.stdout[-800:]


BAD = """
units        lj
atom_style   atomic
atom_modify  sort 0 0
boundary     p p f
{pre}
region       box block 0 8 0 8 0 8 units box
create_box   1 box
mass         1 1.0
timestep     1.0
region       r sphere 4 4 4 2 units box
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 {args}
{post}
run          10
"""
TWO = "component A rho 0.05 component B rho 1"

BAD_CASES = [
    ("unknown component in shanchen", TWO + " shanchen A C 5", 1, ["'shanchen A C 5'", "unknown component 'C'", "A B"]),
    ("one component", "component A", 1, ["one component 'A'", "two or more"]),
    ("shanchen without components", "shanchen A B 5", 1, ["'shanchen' needs components"]),
    ("shanchen without a strength", TWO + " shanchen A B", 1, ["'shanchen' needs A B G"]),
    ("non-numeric strength", TWO + " shanchen A B strong", 1, ["'shanchen'", "strong"]),
    ("NaN strength", TWO + " shanchen A B nan", 1, ["'shanchen'", "nan"]),
    ("component defined twice", TWO + " component A", 1, ["component 'A' is defined twice"]),
    ("negative component density", "component A rho -0.1 component B", 1, ["'component rho'", "-0.1"]),
    ("zero component viscosity", "component A nu 0 component B", 1, ["'component nu'", "0"]),
    ("component without a name", "component", 1, ["'component' needs a NAME"]),
    ("init region that does not exist", TWO + " init region nowhere component A rho 1", 1,
     ["'init region'", "region 'nowhere' does not exist"]),
    ("init of an unknown component", TWO + " init region r component C rho 1", 1,
     ["'init region r component C'", "unknown component 'C'"]),
    ("init of a component without components", "init region r component A rho 1", 1,
     ["unknown component 'A'", "has no components"]),
    ("one-fluid init with components", TWO + " init region r rho 1 vel 0 0 0", 1,
     ["'init region r rho 1'", "has components", "component NAME rho R"]),
    ("negative init density", TWO + " init region r component A rho -1", 1, ["'init region component rho'", "-1"]),
    ("init component without rho", TWO + " init region r component A 1", 1, ["'init region r component A' needs rho R"]),
    ("unknown psi", TWO + " psi cubic", 1, ["'psi'", "'cubic'", "exponential or density"]),
    ("tau of one component near 1/2", "component A nu 0.0001 component B", 1,
     ["tau of component A = 0.5003", "too close to 1/2", "bgk"]),
    ("wetting without components", "collision trt", 1, ["Fix lbm/couple/ladd (id cpl)", "'wetting'",
                                                         "several components"], "wetting A 0.1"),
    ("wetting an unknown component", TWO, 1, ["Fix lbm/couple/ladd (id cpl)", "'wetting C 0.1'", "no component 'C'"],
     "wetting C 0.1"),
    ("negative wetting shift", TWO, 1, ["Fix lbm/couple/ladd (id cpl)", "'wetting A -0.1'", "must not be negative",
                                        "another component"], "wetting A -0.1"),
    ("wetting of a type that does not exist", TWO, 1, ["Fix lbm/couple/ladd (id cpl)", "type 3", "1 atom types"],
     "wetting A 0.1 type 3"),
    ("unknown component in shanchen (2 ranks)", TWO + " shanchen A C 5", 2, ["unknown component 'C'"]),
    ("tau of one component near 1/2 (2 ranks)", "component A nu 0.0001 component B", 2, ["tau of component A"]),
]


@pytest.mark.parametrize("what,args,ranks,words,coupling", [c if len(c) == 5 else c + ("",) for c in BAD_CASES],
                         ids=[c[0] for c in BAD_CASES])
def test_component_bad_input(tmp_path, what, args, ranks, words, coupling):
    text = BAD.format(pre="", args=args, post="")
    if coupling:  # a grain coupling's keywords: atoms with radii, the coupling after the lattice
        text = text.replace("atomic", "granular\natom_modify map array").replace("mass         1 1.0\n", "").replace(
            "run          10", f"fix cpl all lbm/couple/ladd lb {coupling}\nrun 10")
    (tmp_path / "in.bad").write_text(text)
    _, proc, _ = run_liggghts(tmp_path / "in.bad", workdir=tmp_path, ranks=ranks, check=False, timeout=60)
    out = proc.stdout + proc.stderr
    line = error_line(out)
    assert line is not None, f"{what}: no ERROR line:\n{out[-1500:]}"
    assert "Fix lbm/fluid (id lb)" in line or "Fix lbm/couple/ladd" in line, line
    for w in words:
        assert w in line, f"{what}: '{w}' missing from: {line}"
