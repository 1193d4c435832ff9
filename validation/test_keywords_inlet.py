"""Keywords of fix sphdem/inlet and fix sphdem/outlet that in.jet does not use by default,
each against the effect its page documents: rate in m3/s, the buffer's length, other axes,
the outlet's region form, and a jet continued from a restart."""
import re

import numpy as np

from common import SCRIPTS, run_liggghts

JET = (SCRIPTS / "inlet" / "in.jet").read_text()
DX = 2.0e-4


def jet_run(tmp_path, text, variables=None, name="in.j", ranks=1):
    tmp_path.mkdir(parents=True, exist_ok=True)
    (tmp_path / name).write_text(text)
    wd, proc, _ = run_liggghts(tmp_path / name, variables or {}, ranks=ranks, workdir=tmp_path, timeout=600)
    vol = np.loadtxt(wd / "jet_volume.dat", comments="#")
    lines = (wd / "jet_final.dump").read_text().splitlines()
    n = int(lines[3])
    atoms = np.array([[float(v) for v in l.split()] for l in lines[9:9 + n]]).reshape(-1, 7)
    return vol, atoms[np.argsort(atoms[:, 0])], proc  # in.jet writes them at full precision


def test_rate_in_m3_per_s_feeds_as_ml_per_min(tmp_path):
    """100 ml/min = 1.6667e-6 m3/s: the same particles, fed at the same speed (to the last
    digits of the rate as the script writes it)."""
    a_vol, a, _ = jet_run(tmp_path / "ml", JET, {"tend": 0.002})
    text = JET.replace("rate ${Q} ml/min", "rate 1.6666666666666667e-06 m3/s")
    b_vol, b, _ = jet_run(tmp_path / "m3", text, {"tend": 0.002})
    assert a.shape == b.shape and a.shape[0] > 0
    assert abs(b_vol[-1, 2] / a_vol[-1, 2] - 1) < 1e-12  # the fed volume
    assert np.abs(a[:, 1:4] - b[:, 1:4]).max() < 1e-12 * 0.012


def test_buffer_holds_the_inflow_over_its_length(tmp_path):
    """The particles within `buffer B` spacings of the orifice move at the inflow speed exactly
    (no force acts on them); past it, the jet's own forces act (gravity, pressure)."""
    for b in (3, 5):
        text = JET.replace("spacing ${dx} type 1", f"spacing ${{dx}} type 1 buffer {b}")
        _, atoms, _ = jet_run(tmp_path / f"b{b}", text, {"tend": 0.0015})
        z, vz, vxy = atoms[:, 3], atoms[:, 6], np.abs(atoms[:, 4:6]).max(axis=1)
        u_in = vz[np.argmin(z)]  # the newest particle: in the buffer
        held = (z > 0) & (z < (b - 0.5) * DX)
        free = (z > (b + 1) * DX) & (z < (b + 4) * DX)
        assert held.sum() > 10 and free.sum() > 10
        assert np.all(vz[held] == u_in) and np.all(vxy[held] == 0.0)
        assert np.abs(vz[free] - u_in).min() > 0.0


def test_liquid_back_in_the_buffer_is_swept_out_with_the_inflow(tmp_path):
    """A free liquid atom inside the buffer's cylinder (at rest, 1.2 spacings above the
    orifice, off its axis) joins the buffer (`sweep`, the default): 0.1 ms on (24 steps, the
    inflow's 0.21 mm, still inside the buffer's 0.6 mm) it moves exactly as the fed atoms do,
    at the inflow velocity and nowhere else, where it was put across the axis; after 1.5 ms it
    has been released past the buffer's end and moves up with the jet. The feed is the same
    particles as without it (the fed volume equal). Left free (`sweep no`) the held stream
    and gravity move it otherwise (it has a velocity of its own). On 2 ranks every atom
    ends where it does on 1, to 1e-12 of the box."""
    stray = ("create_atoms 1 single $(v_c+0.3*v_dx) $(v_c+0.2*v_dx) $(1.2*v_dx) units box\n"
             "group        stray type 1\n"
             "set          group stray diameter ${dx}\n"
             "set          group stray mass $(v_rhof*v_dx^3)\n"
             "group        water type 1\n"
             "timestep     ${dt}")
    text = JET.replace("timestep     ${dt}", stray, 1)
    assert text != JET
    c = 10 * DX  # in.jet's orifice centre, L/2
    for tend, name in ((0.0001, "early"), (0.0015, "late")):
        plain_vol, plain, _ = jet_run(tmp_path / f"plain_{name}", JET, {"tend": tend})
        vol, atoms, _ = jet_run(tmp_path / f"swept_{name}", text, {"tend": tend})
        assert abs(vol[-1, 2] / plain_vol[-1, 2] - 1) < 1e-12  # the fed volume
        assert len(atoms) == len(plain) + 1
        one = atoms[atoms[:, 0] == atoms[:, 0].min()][0]  # the stray: created before any fed atom
        if name == "early":
            u_in = atoms[np.argmin(atoms[:, 3]), 6]  # the newest fed atom: in the buffer
            assert one[4] == 0.0 and one[5] == 0.0 and one[6] == u_in, one
            assert abs(one[1] - (c + 0.3 * DX)) < 1e-15 and abs(one[2] - (c + 0.2 * DX)) < 1e-15, one
            assert 1.2 * DX < one[3] < 3 * DX, one
            _, kept, _ = jet_run(tmp_path / "kept", text.replace("spacing ${dx} type 1", "spacing ${dx} type 1 sweep no"),
                                 {"tend": tend})
            free = kept[kept[:, 0] == kept[:, 0].min()][0]
            assert free[4] != 0.0 or free[5] != 0.0 or free[6] != u_in, free
        else:
            _, two, _ = jet_run(tmp_path / "np2", text, {"tend": tend}, ranks=2)
            assert np.array_equal(two[:, 0], atoms[:, 0])
            assert np.abs(two[:, 1:4] - atoms[:, 1:4]).max() < 1e-12 * 0.012, np.abs(two[:, 1:4] - atoms[:, 1:4]).max()
            assert one[3] > 3 * DX and one[6] > 0.0, one


AXIS_BOX = """
atom_style   granular
atom_modify  map array
communicate  single vel yes
boundary     f f f
newton       off
units        si
region       box block 0 4e-3 0 4e-3 0 4e-3 units box
create_box   1 box
group        water type 1
pair_style   sphdem viscosity laminar
pair_coeff   * *
neighbor     6e-5 bin
neigh_modify delay 0
fix          fl all sphdem/fluid rho0 1000 mu 1e-3 soundspeed 26 hmax 6e-4
fix          move water nve
fix          in water sphdem/inlet fl center {center} axis {axis} radius 5e-4 rate 100 ml/min spacing 2e-4 type 1
variable     along atom {along}
compute      far water reduce ave v_along
thermo_style custom step atoms f_in[1] c_far
thermo_modify format float %.15g
timestep     2e-6
run          400
"""


def test_inlets_along_other_axes_feed_the_same(tmp_path):
    """The same orifice on the floor (+z), on the x = 0 face (+x) and on the y = 4 mm face (-y):
    the same number of particles fed and the same mean advance along the axis (the feed is
    laid out on the disc relative to the axis)."""
    rows = {}
    for name, center, axis, along in (("z", "2e-3 2e-3 0", "0 0 1", "z"), ("x", "0 2e-3 2e-3", "1 0 0", "x"),
                                      ("y", "2e-3 4e-3 2e-3", "0 -1 0", "4e-3-y")):
        (tmp_path / f"in.{name}").write_text(AXIS_BOX.format(center=center, axis=axis, along=along))
        _, proc, _ = run_liggghts(tmp_path / f"in.{name}", workdir=tmp_path / name, timeout=300)
        last = [l.split() for l in proc.stdout.splitlines() if re.match(r"^\s+400\s", l)][-1]
        rows[name] = [float(v) for v in last[1:]]
    atoms, fed, advance = rows["z"]
    assert atoms > 50
    for name in ("x", "y"):
        assert rows[name][0] == atoms and abs(rows[name][1] / fed - 1) < 1e-12
        assert abs(rows[name][2] / advance - 1) < 1e-9, (name, rows[name], rows["z"])


def test_outlet_region_removes_as_the_plane_does(tmp_path):
    """`region R` removes what leaves the region: a block up to z = 10 mm is the plane
    z = 10 mm; the same particles removed, the same left."""
    a_vol, a, _ = jet_run(tmp_path / "plane", JET, {"tend": 0.0045})
    text = JET.replace("fix          out water sphdem/outlet fl plane 0 0 0.010 0 0 1",
                       "region       keep block INF INF INF INF INF 0.010 units box\n"
                       "fix          out water sphdem/outlet fl region keep")
    b_vol, b, _ = jet_run(tmp_path / "region", text, {"tend": 0.0045})
    assert a_vol[-1, 3] > 0  # the jet reached the outlet
    assert np.array_equal(a_vol[:, 3], b_vol[:, 3]) and np.array_equal(a, b)


def test_jet_continued_from_a_restart_feeds_and_removes_as_unbroken(tmp_path):
    """Written at 80% of a 4.5 ms run (the outlet removing since ~3.8 ms), read back with the
    styles re-declared: the inlet keeps its columns' progress and the outlet its count, so the
    fed and removed volumes and the particles agree with the unbroken run."""
    full = JET.replace("run          ${nsteps}",
                       "run          $(round(0.8*v_nsteps))\nwrite_restart jet.restart\n"
                       "run          $(v_nsteps-round(0.8*v_nsteps))")
    a_vol, a, _ = jet_run(tmp_path / "full", full, {"tend": 0.0045})
    lines = JET.splitlines()
    variables = [l for l in lines if l.startswith("variable")]
    body = lines[next(i for i, l in enumerate(lines) if l.startswith("neighbor")):]
    restart = tmp_path / "full" / "jet.restart"
    cont = "\n".join(variables + ["atom_style granular", "atom_modify map array", "communicate single vel yes",
                                  "newton off", f"read_restart {restart}"] + body) + "\n"
    cont = cont.replace("run          ${nsteps}", "run          $(v_nsteps-round(0.8*v_nsteps))")
    c_vol, b, _ = jet_run(tmp_path / "cont", cont, {"tend": 0.0045})
    assert a_vol[-1, 3] > 0  # the outlet had removed liquid by the end
    assert c_vol[-1, 2] == a_vol[-1, 2] and c_vol[-1, 3] == a_vol[-1, 3]
    assert a.shape == b.shape
    assert np.array_equal(a, b), np.abs(a - b).max(axis=0)
