"""fix lbm/fluid: validation cases, decomposition independence, restart (bad input: test_lb_errors.py)."""
import numpy as np
import pytest

import lb
from common import SCRIPTS, error_line, run_liggghts


@pytest.mark.parametrize("case", sorted(lb.CASES))
def test_lb_case(case):
    # tolerances (issue: LB part 1; origins beside them in lb.py): BGK Poiseuille fitted order
    # 1.8-2.2 and TRT with Lambda = 3/16 exact (< 1e-12, measured 1.2e-13); Couette linear
    # profile < 5e-12 (measured 5.5e-13); Taylor-Green viscosity within 1% at 32 nodes per
    # wavelength and converging; mass conserved to 1e-12.
    res = lb.CASES[case]()
    assert res["passed"], res


def test_unstable_run_is_stopped_with_the_place(tmp_path):
    """TRT at tau = 0.502 and Mach 0.17 blows up: the guard names the node, step and remedy."""
    _, proc, _ = run_liggghts(SCRIPTS / "lb_taylor_green/in.taylor_green",
                              {"n": 16, "nzb": 16, "tau": 0.502, "u0": 0.1, "collision": "trt", "nsteps": 3000},
                              workdir=tmp_path, check=False)
    line = error_line(proc.stdout)
    assert line is not None and "not finite at node" in line and "regularized" in line, proc.stdout[-1500:]


def mass_scene_field(tmp_path, ranks, procs=("*", "*", "*"), steps=200):
    wd, _, _ = run_liggghts(SCRIPTS / "lb_mass/in.mass",
                            {"nsteps": steps, "vtkevery": steps, "px": procs[0], "py": procs[1], "pz": procs[2]},
                            ranks=ranks, workdir=tmp_path)
    return lb.last_pvti(wd, "mass")


@pytest.mark.parametrize("ranks,procs", [(2, ("*", "*", "*")), (4, ("*", "*", "*")), (2, ("1", "1", "2")),
                                         (2, ("2", "1", "1"))])
def test_decomposition_gives_bitwise_equal_fields(tmp_path, ranks, procs):
    """1, 2 and 4 ranks and processors layouts give the same fields, bit for bit."""
    ref = mass_scene_field(tmp_path / "np1", 1)
    other = mass_scene_field(tmp_path / "npN", ranks, procs)
    for name in ("density", "velocity"):
        assert np.array_equal(ref[name], other[name]), name


RESTART_HEAD = """
units        lj
atom_style   atomic
atom_modify  sort 0 0
"""
RESTART_BODY = """
region       ball sphere 6 4 8 2.5 units box
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt force 1e-5 0 0 &
             wall_velocity zhi 0.02 0 0 solid ball vtk 400 {prefix}
"""


def test_restart_continues_bitwise(tmp_path):
    """2N steps equal N steps + write_restart + read_restart + re-declared fix + N steps."""
    full = (RESTART_HEAD + "boundary p p f\nregion box block 0 12 0 8 0 16 units box\ncreate_box 1 box\nmass 1 1.0\n"
            "timestep 1.0\n" + RESTART_BODY.format(prefix="full") + "run 200\nwrite_restart lb.restart\nrun 200\n")
    (tmp_path / "in.full").write_text(full)
    run_liggghts(tmp_path / "in.full", workdir=tmp_path)
    cont = (RESTART_HEAD + "read_restart lb.restart\ntimestep 1.0\n" + RESTART_BODY.format(prefix="cont") + "run 200\n")
    (tmp_path / "in.cont").write_text(cont)
    run_liggghts(tmp_path / "in.cont", workdir=tmp_path)
    a, b = lb.last_pvti(tmp_path, "full"), lb.last_pvti(tmp_path, "cont")
    for name in ("density", "velocity"):
        assert np.array_equal(a[name], b[name]), name


def test_init_region_and_vtk_output(tmp_path):
    """`init region` sets density and velocity where the region is; the VTK output is
    well-formed XML with one piece per rank and holds that state."""
    import xml.etree.ElementTree as ET
    script = """
units lj
atom_style atomic
atom_modify sort 0 0
boundary p p f
region box block 0 8 0 4 0 6 units box
create_box 1 box
mass 1 1.0
timestep 1.0
region left block 0 4 INF INF INF INF units box
fix lb all lbm/fluid dx 1 nu 0.1 rho 2 init region left rho 3 vel 0.01 0 0 vtk 1 init
thermo_style custom step f_lb[1] f_lb[2]
thermo_modify format float %.17g
run 1
"""
    (tmp_path / "in.init").write_text(script)
    _, proc, _ = run_liggghts(tmp_path / "in.init", ranks=2, workdir=tmp_path)
    step0 = next(r for r in (l.split() for l in proc.stdout.splitlines()) if len(r) == 3 and r[0] == "0")
    # mass: 96 nodes at rho 3 (left half) + 96 at rho 2, script density units, dx^3 = 1
    assert float(step0[1]) == pytest.approx(96 * 3 + 96 * 2, rel=1e-14)
    # x momentum: 96 nodes of density 3 at 0.01 (the other half rests)
    assert float(step0[2]) == pytest.approx(96 * 3 * 0.01, rel=1e-12)
    root = ET.parse(tmp_path / "init_1.pvti").getroot()
    pieces = root.findall("./PImageData/Piece")
    assert len(pieces) == 2
    for p in pieces:
        ET.parse(tmp_path / p.get("Source"))  # each piece parses as XML
    fields = lb.read_pvti(str(tmp_path / "init_1.pvti"))
    assert fields["density"].shape == (6, 4, 8)
    # one step later, nodes next to neither a density jump (x = 0|8 and 4) nor a wall
    # (z = 0, 6) still hold the initial state: streaming reaches one node per step
    inner = fields["density"][1:5, :, :], fields["velocity"][1:5, :, :, 0]
    assert np.allclose(inner[0][:, :, 1:3], 3.0, rtol=1e-12)
    assert np.allclose(inner[1][:, :, 1:3], 0.01, rtol=1e-10)
    assert np.allclose(inner[0][:, :, 5:7], 2.0, rtol=1e-12)
    assert np.abs(inner[1][:, :, 5:7]).max() < 1e-15
