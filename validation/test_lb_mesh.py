"""fix lbm/fluid keyword mesh: LIGGGHTS meshes as lattice solids (validation/lb_mesh.py),
decomposition, and bad input (one LIGGGHTS error naming the style, the keyword and the value)."""
import numpy as np
import pytest

import lb_mesh
from common import error_line, run_liggghts


def test_pipe_flow_rate_and_sphere():
    # flow rate in the staircased pipe against Poiseuille at the staircase's area radius
    # within 4 * 0.075/R (the staircase's roughness, lb_mesh.PIPE_DELTA: measured -1.27% at
    # R = 16, -1.33% at R = 20); an STL sphere and a region sphere that put the same nodes
    # inside give the same flow bit for bit
    res = lb_mesh.pipe()
    assert res["passed"], res


@pytest.mark.validation
def test_pipe_full_set():
    res = lb_mesh.pipe(full=True)
    assert res["passed"], res


def test_pipe_one_and_two_ranks_agree(tmp_path):
    """A static mesh's nodes do not depend on the decomposition: the fields are bitwise equal."""
    a = lb_mesh.pipe_run(12, ranks=1, workdir=tmp_path / "np1")
    b = lb_mesh.pipe_run(12, ranks=2, workdir=tmp_path / "np2")
    for name in ("solid", "density", "velocity"):
        assert np.array_equal(a["field"][name], b["field"][name]), name


BAD = """
units        lj
atom_style   granular
atom_modify  map array sort 0 0
boundary     p p p
region       box block 0 16 0 16 0 16 units box
create_box   1 box
timestep     1.0
{pre}
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 {args}
{post}
run          3
"""


def bad_line(tmp_path, stl=None, ranks=1, **values):
    if stl:
        for name, tris in stl.items():
            lb_mesh.make_stl.write(tmp_path / name, tris)
    v = dict(pre="", post="", args="")
    v.update(values)
    (tmp_path / "in.bad").write_text(BAD.format(**v))
    _, proc, _ = run_liggghts(tmp_path / "in.bad", workdir=tmp_path, ranks=ranks, check=False, timeout=60)
    line = error_line(proc.stdout + proc.stderr)
    assert line is not None, (proc.stdout + proc.stderr)[-1500:]
    return line


SPHERE = {"ball.stl": lb_mesh.make_stl.sphere(4.0, (8.1, 7.9, 8.3), 16)}
DISK = {"disk.stl": [((4.2, 4.2, 8.3), (11.1, 4.2, 8.3), (11.1, 11.1, 8.3)),
                     ((4.2, 4.2, 8.3), (11.1, 11.1, 8.3), (4.2, 11.1, 8.3))]}


@pytest.mark.parametrize("ranks", [1, 2])
def test_mesh_fix_that_does_not_exist(tmp_path, ranks):
    line = bad_line(tmp_path, ranks=ranks, args="mesh nowhere")
    for w in ("Fix lbm/fluid (id lb)", "'mesh'", "'nowhere'", "does not exist"):
        assert w in line, line


def test_mesh_names_a_fix_that_is_not_a_mesh(tmp_path):
    line = bad_line(tmp_path, pre="fix g all gravity 1 vector 0 0 -1", args="mesh g")
    for w in ("Fix lbm/fluid (id lb)", "'mesh'", "'g'", "gravity", "not a fix mesh/surface"):
        assert w in line, line


def test_mesh_without_an_id(tmp_path):
    line = bad_line(tmp_path, args="mesh vtk 10 out")
    for w in ("Fix lbm/fluid (id lb)", "'mesh'", "needs the ID"):
        assert w in line, line


@pytest.mark.parametrize("ranks", [1, 2])
def test_open_mesh_that_does_not_divide_the_box(tmp_path, ranks):
    """An open square inside the box: one can walk around its rim, so nothing is behind it."""
    line = bad_line(tmp_path, DISK, ranks=ranks, pre="fix disk all mesh/surface file disk.stl type 1",
                    args="mesh disk")
    for w in ("Fix lbm/fluid (id lb)", "'mesh'", "fix disk is open", "does not divide the box", "close the mesh"):
        assert w in line, line


def test_mesh_with_flipped_triangles(tmp_path):
    tris = list(SPHERE["ball.stl"])
    a, b, c = tris[5]
    tris[5] = (a, c, b)
    line = bad_line(tmp_path, {"ball.stl": tris}, pre="fix ball all mesh/surface file ball.stl type 1",
                    args="mesh ball")
    for w in ("Fix lbm/fluid (id lb)", "'mesh'", "fix ball", "face opposite ways"):
        assert w in line, line


def test_couette_torque_between_stl_cylinders():
    # the torque on the turning inner cylinder against the exact Couette torque at the
    # staircases' radii, one-sided within the rise a wall displacement of 0.075 dx gives
    # (lb_mesh.py: 2.85% at R1, R2 = 8, 16; measured +1.12%), and steady
    res = lb_mesh.couette()
    assert res["passed"], res


@pytest.mark.validation
def test_couette_full_set():
    res = lb_mesh.couette(full=True)
    assert res["passed"], res


def test_couette_one_and_two_ranks_agree(tmp_path):
    a = lb_mesh.couette_run(8, 16, ranks=1, workdir=tmp_path / "np1")
    b = lb_mesh.couette_run(8, 16, ranks=2, workdir=tmp_path / "np2")
    # the link forces are summed over the ranks' parts in another order: round-off
    assert b["torque"] == pytest.approx(a["torque"], rel=1e-11, abs=0)


def test_moving_mesh_conserves_momentum_and_two_ranks_agree(tmp_path):
    """A sphere pushed through fluid covers and uncovers nodes every few steps: fluid plus
    mesh momentum is kept to round-off, and 2 ranks (the sphere crossing their boundary)
    give the same run."""
    drift, a, _, _ = lb_mesh.moving_sphere_run(workdir=tmp_path / "np1")
    assert drift < 1e-12, drift
    # it did cover and uncover: the fluid mass moved by more than round-off
    assert a[:, 0].max() - a[:, 0].min() > 1.0
    drift2, b, _, _ = lb_mesh.moving_sphere_run(ranks=2, workdir=tmp_path / "np2")
    assert drift2 < 1e-12, drift2
    np.testing.assert_allclose(b[:, 1:], a[:, 1:], rtol=1e-9, atol=1e-11 * np.abs(a[:, 1:4]).max())


def test_turning_paddle_conserves_momentum_and_two_ranks_agree(tmp_path):
    """A one-armed paddle turning about the box's axis sweeps nodes in and out at its corners
    (rotation, not only translation): the same bookkeeping, the same conservation."""
    drift, a, _, (updated, nodes) = lb_mesh.paddle_run(workdir=tmp_path / "np1")
    assert drift < 1e-12, drift
    covering = int((np.abs(np.diff(a[:, 0])) > 1e-9).sum())
    assert covering > 20, covering  # steps with a covering or uncovering (measured 54 of 600)
    assert a[-1, 7] < -0.1  # the fluid holds the paddle back: a torque against its turn
    # incremental: each LB step re-evaluates a shell around the paddle, not the lattice
    assert updated < 0.05 * nodes, (updated, nodes)
    drift2, b, _, _ = lb_mesh.paddle_run(ranks=2, workdir=tmp_path / "np2")
    assert drift2 < 1e-12, drift2
    np.testing.assert_allclose(b[:, 1:], a[:, 1:], rtol=1e-9, atol=1e-11 * np.abs(a[:, 1:4]).max())


BOTH = """
units        lj
atom_style   granular
atom_modify  map array sort 0 0
communicate  single vel yes
newton       off
boundary     p p p
region       box block 0 32 0 16 0 16 units box
create_box   1 box
timestep     1.0
neighbor     1.0 bin
create_atoms 1 single 24.3 8.1 7.7 units box
set          atom 1 diameter 8.0 density 3.0
fix          ball all mesh/surface file ball.stl type 1
fix          push all move/mesh mesh ball linear 0.02 0 0
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt mesh ball
fix          cpl all lbm/couple/ladd lb
thermo_style custom step f_lb[2] f_lb[3] f_lb[4] f_lb[7] f_lb[8] f_lb[9] f_cpl[1] f_cpl[2] f_cpl[3]
thermo_modify format float %.17g
thermo       1
run          400
"""


def test_moving_mesh_and_resolved_grain_in_one_lattice(tmp_path):
    """The mesh's hooks run first and hand on to the grain coupling: fluid momentum plus the
    impulses on the mesh and on a held grain downstream is conserved to round-off."""
    lb_mesh.make_stl.write(tmp_path / "ball.stl", lb_mesh.make_stl.sphere(4.3, (8.2, 7.9, 8.1), 24))
    (tmp_path / "in.both").write_text(BOTH)
    _, proc, _ = run_liggghts(tmp_path / "in.both", workdir=tmp_path)
    a = np.array(lb_mesh.thermo(proc.stdout))
    p, F = a[:, 0:3], a[:, 3:6] + a[:, 6:9]
    total = p + np.concatenate([np.zeros((1, 3)), np.cumsum(F[1:], axis=0)])
    assert np.abs(total - total[0]).max() < 1e-12 * np.abs(p).max()  # measured 8e-15
    assert a[-1, 6] > 0.1  # the mesh's wake reaches the grain


def test_moving_open_mesh_is_refused(tmp_path):
    tube = {"tube.stl": lb_mesh.make_stl.tube(4.0, 0.001, 15.999, "x", (8, 8), 32, inward=True)}
    line = bad_line(tmp_path, tube, pre="neighbor 1.0 bin\nfix tube all mesh/surface file tube.stl type 1\n"
                                        "fix push all move/mesh mesh tube linear 0.01 0 0", args="mesh tube")
    for w in ("Fix lbm/fluid (id lb)", "'mesh'", "fix tube moves", "is open", "close the mesh"):
        assert w in line, line


@pytest.mark.parametrize("ranks", [1, 2])
def test_mesh_faster_than_the_mach_guard(tmp_path, ranks):
    line = bad_line(tmp_path, SPHERE, ranks=ranks,
                    pre="neighbor 1.0 bin\nfix ball all mesh/surface file ball.stl type 1\n"
                        "fix push all move/mesh mesh ball linear 0.3 0 0", args="mesh ball")
    for w in ("Fix lbm/fluid (id lb)", "'mesh'", "fix ball moves at Mach 0.52", "machmax 0.3"):
        assert w in line, line


HELD = """
units        lj
atom_style   granular
atom_modify  map array sort 0 0
communicate  single vel yes
newton       off
boundary     p p p
region       box block 0 16 0 16 0 16 units box
create_box   1 box
neighbor     1.0 bin
timestep     1.0
fix          ball all mesh/surface file ball.stl type 1
{grain}
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt force 1e-5 0 0 {mesh}
{couple}
thermo_style custom step f_lb[2] {out}
thermo_modify format float %.17g
thermo       500
run          1000
"""


def test_force_on_a_static_mesh_equals_a_held_grains(tmp_path):
    """An STL sphere and a held resolved grain of the same centre and radius cover the same
    nodes (lb_mesh.sphere_margin) and bounce back alike: the same flow and the same force."""
    c, R = (8.1, 7.9, 8.3), 4.9
    lb_mesh.make_stl.write(tmp_path / "ball.stl", lb_mesh.make_stl.sphere(R, c, 64))
    runs = {}
    for name, v in {"mesh": dict(grain="", mesh="mesh ball", couple="", out="f_lb[7] f_lb[8] f_lb[9]"),
                    "grain": dict(grain=f"create_atoms 1 single {c[0]} {c[1]} {c[2]} units box\n"
                                        f"set atom 1 diameter {2 * R} density 3.0",
                                  mesh="", couple="fix cpl all lbm/couple/ladd lb",
                                  out="f_cpl[1] f_cpl[2] f_cpl[3]")}.items():
        (tmp_path / f"in.{name}").write_text(HELD.format(**v))
        _, proc, _ = run_liggghts(tmp_path / f"in.{name}", workdir=tmp_path)
        runs[name] = np.array(lb_mesh.thermo(proc.stdout)[-1])
    mesh, grain = runs["mesh"], runs["grain"]
    assert abs(mesh[1]) > 1e-3  # a drag of the size the body force gives
    np.testing.assert_allclose(mesh[1:], grain[1:], rtol=1e-11, atol=1e-13)


RESTART_HEAD = """
units        lj
atom_style   granular
atom_modify  map array sort 0 0
boundary     p p p
region       box block 0 32 0 16 0 16 units box
create_box   1 box
"""
RESTART_BODY = """
timestep     1.0
neighbor     1.0 bin
fix          ball all mesh/surface file ball.stl type 1
fix          push all move/mesh mesh ball linear 0.02 0 0
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt mesh ball
thermo_style custom step f_lb[1] f_lb[2] f_lb[7] f_lb[13]
thermo_modify format float %.17g
thermo       100
"""


def test_moving_mesh_restart_continues_bitwise(tmp_path):
    """LIGGGHTS keeps the mesh's position in the restart; the covering set up from it at init
    is the one the last step left: the run continues bit for bit. The fluid mass the mesh's
    covering created (f_lb[13], kept in the restart file, not zero) continues to round-off: it
    sums the nodes' masses in the order of the covered list, which the restart rebuilds in
    node order where the unbroken run grew it as the mesh moved (measured 1 ulp)."""
    lb_mesh.make_stl.write(tmp_path / "ball.stl", lb_mesh.make_stl.sphere(4.3, (8.2, 7.9, 8.1), 24))
    (tmp_path / "in.full").write_text(RESTART_HEAD + RESTART_BODY + "run 200\nwrite_restart s.restart\nrun 200\n")
    _, full, _ = run_liggghts(tmp_path / "in.full", workdir=tmp_path)
    (tmp_path / "in.cont").write_text("read_restart s.restart\natom_modify sort 0 0\n" + RESTART_BODY + "run 200\n")
    _, cont, _ = run_liggghts(tmp_path / "in.cont", workdir=tmp_path)
    a, b = lb_mesh.thermo(full.stdout), lb_mesh.thermo(cont.stdout)
    assert a[-1][:3] == b[-1][:3] and a[-2] == b[-2], (a[-2:], b[-2:])
    assert a[-1][3] != 0.0 and a[-1][3] == pytest.approx(b[-1][3], rel=1e-14, abs=0.0)


def test_mesh_that_starts_moving_after_the_first_run(tmp_path):
    line = bad_line(tmp_path, SPHERE, pre="neighbor 1.0 bin\nfix ball all mesh/surface file ball.stl type 1",
                    args="mesh ball", post="run 2\nfix push all move/mesh mesh ball linear 0.01 0 0")
    for w in ("Fix lbm/fluid (id lb)", "'mesh'", "fix ball moves since the lattice was set up", "before the first run"):
        assert w in line, line
