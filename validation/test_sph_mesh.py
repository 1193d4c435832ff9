"""SPH walls from LIGGGHTS meshes (issue 22, section 1: fix sphdem/wall)."""
import sys

import numpy as np
import pytest

from common import SCRIPTS, error_of, run_liggghts
import sph_mesh

sys.path.insert(0, str(SCRIPTS / "lb_mesh"))
import make_stl  # noqa: E402


def test_mesh_hydrostatic_box_and_cylinder(tmp_path):
    """mesh-hydrostatic at CI size (its own size: a 10 x 10 x 15 box, a cylinder 18 across, 0.01 s damped +
    0.01 s free): the pressure profile within 1% of rho g depth in an STL box (measured 0.93%)
    and an STL cylinder (0.86%; its staircase gave 1.08% at 10 across), no particle
    leaves the container, none is lost."""
    r = sph_mesh.hydrostatic()
    for c in r["columns"]:
        assert c["error"] <= sph_mesh.TOLERANCES[c["shape"]], c
        assert c["leaked"] == 0 and c["liquid_end"] == c["liquid"], c
        assert c["max_speed"] < 1e-3, c
    assert r["passed"]


BAD = """atom_style   granular
atom_modify  map array
boundary     f f f
newton       off
units        si
region       box block -0.0006 0.0026 -0.0006 0.0026 -0.0006 0.0039 units box
create_box   2 box
lattice      sc 2e-4 origin 0.5 0.5 0.5
fix          vessel all mesh/surface file box.stl type 2 scale 2e-4
fix          grav all gravity 9.81 vector 0 0 -1
{walls}
"""


@pytest.mark.parametrize("walls, words", [
    ("fix walls all sphdem/wall mesh nothere type 2", ["Fix sphdem/wall (id walls)", "'mesh'", "'nothere' does not exist"]),
    ("fix walls all sphdem/wall mesh grav type 2", ["Fix sphdem/wall (id walls)", "'mesh'", "'grav' is a gravity fix"]),
    ("fix walls all sphdem/wall mesh vessel", ["Fix sphdem/wall (id walls)", "'type' is required"]),
    ("fix walls all sphdem/wall mesh vessel type 7", ["Fix sphdem/wall (id walls)", "'type'", "7"]),
    ("fix walls all sphdem/wall mesh vessel type 2 layers 0", ["Fix sphdem/wall (id walls)", "'layers'", "0"]),
    ("fix walls all sphdem/wall mesh vessel type 2 colour red", ["Fix sphdem/wall (id walls)", "unknown keyword 'colour'"]),
    ("fix walls all sphdem/wall mesh vessel type 2\nfix mv all move/mesh mesh vessel linear 0 0 0.01\nrun 1",
     ["Fix sphdem/wall (id walls)", "'mesh'", "vessel moves", "not supported"]),
    ("fix mv all move/mesh mesh vessel linear 0 0 0.01\nfix walls all sphdem/wall mesh vessel type 2",
     ["Fix sphdem/wall (id walls)", "'mesh'", "vessel moves", "not supported"]),
])
def test_sphdem_wall_errors(tmp_path, walls, words):
    make_stl.write(tmp_path / "box.stl", sph_mesh.container("box")[0])
    line = error_of(tmp_path, BAD.format(walls=walls))
    for w in words:
        assert w in line, line


def test_outward_container_is_refused_or_fills_the_inside(tmp_path):
    """A box with outward normals is an obstacle: its boundary particles lie inside it."""
    make_stl.write(tmp_path / "box.stl", make_stl.box((2, 2, 2), (8, 8, 8), 2))
    (tmp_path / "in.ok").write_text(BAD.format(walls="fix walls all sphdem/wall mesh vessel type 2\n"
                                               "write_dump all custom w.dump id type x y z"))
    _, proc, _ = run_liggghts(tmp_path / "in.ok", workdir=tmp_path)
    lines = (tmp_path / "w.dump").read_text().splitlines()
    a = np.array([[float(v) for v in l.split()] for l in lines[9:]])
    x = a[:, 2:5] / 2e-4
    assert np.all((x > 2) & (x < 8))          # inside the cube
    assert np.all(np.min(np.minimum(x - 2, 8 - x), axis=1) < 3)  # within 3 layers of a face
    assert len(a) == 6 ** 3 - 0              # a 6-node cube is all within 3 layers


def test_mesh_walls_on_two_ranks_are_those_of_one():
    """Each rank creates the wall nodes in its own subdomain: on 2 ranks the STL box gets the
    same boundary particles as on 1 (count), and the column the same hydrostatic profile to
    the round-off of a decomposition (SPH sums in another order: the profile's error differed
    by 3e-14 between 1 and 2 ranks)."""
    one = sph_mesh.hydrostatic(ranks=1, shapes=("box",))["columns"][0]
    two = sph_mesh.hydrostatic(ranks=2, shapes=("box",))["columns"][0]
    assert two["boundary_particles"] == one["boundary_particles"]
    assert two["leaked"] == 0 and two["liquid_end"] == two["liquid"]
    assert abs(two["error"] - one["error"]) < 1e-9, (one["error"], two["error"])


def test_mesh_walls_survive_a_restart_without_being_made_again(tmp_path):
    """write_restart holds the boundary particles fix sphdem/wall made, and the fix's count:
    read back (on 2 ranks) with the fix declared again, the run has the same atoms, no second
    set of walls, and f_ID still says how many it made. (Its restart record once gave its
    length in doubles instead of bytes: read_restart then lost most atoms.)"""
    tris, water, inside, bounds = sph_mesh.container("box")
    make_stl.write(tmp_path / "box.stl", tris)
    first = (SCRIPTS / "sph_mesh" / "in.column").read_text()
    # the column's set-up without its runs and dumps, then a few steps and a restart
    head = "\n".join(line for line in first.splitlines()
                     if not line.startswith(("run", "dump", "write_dump", "undump")))
    (tmp_path / "in.first").write_text(head + "\nrun 10\nwrite_restart state.restart\n")
    v = dict(bounds, stl="box.stl", water=water, Hw=sph_mesh.H * sph_mesh.DX, dx=sph_mesh.DX, tsettle=0.0003,
             tend=0.0003)
    _, proc, _ = run_liggghts(tmp_path / "in.first", v, workdir=tmp_path)
    made = int(next(l for l in proc.stdout.splitlines() if "created" in l and "sphdem/wall" in l)
               .split("created ")[1].split()[0])
    (tmp_path / "in.second").write_text(f"""atom_style granular
atom_modify map array
communicate single vel yes
newton off
read_restart state.restart
lattice sc {sph_mesh.DX} origin 0.5 0.5 0.5
fix vessel all mesh/surface file box.stl type 2 scale {sph_mesh.DX}
fix walls all sphdem/wall mesh vessel type 2 layers 3
variable n equal count(all)
variable w equal f_walls
print "AFTER RESTART ${{n}} ${{w}}"
""")
    _, proc2, _ = run_liggghts(tmp_path / "in.second", ranks=2, workdir=tmp_path)
    assert "created" not in proc2.stdout
    line = next(l for l in proc2.stdout.splitlines() if l.startswith("AFTER RESTART"))
    n, w = line.split()[2:4]
    assert int(n) == made + 1500 and int(float(w)) == made, line
