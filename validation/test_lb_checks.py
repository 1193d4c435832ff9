"""Checks of the lattice styles that follow the state: grains that fix insert/pack adds during
the run meet the same checks as grains present at setup (fix lbm/couple/ladd watches the atom
count), and what goes wrong during a run is reported at its cause."""
import pytest

from common import SCRIPTS, error_line, run_liggghts, thermo_rows

SCRIPTS_SI = SCRIPTS / "lb_ladd/in.settling_si"

# the parts every grain script here shares: a granular box of lattice units with LIGGGHTS's
# Hertz contacts (modulus E), filled into the templates below by grain_script()
HEAD = """units        lj
atom_style   granular
atom_modify  map array sort 0 0
communicate  single vel yes
boundary     {}
newton       off
"""
GRAN = """fix          m1 all property/global youngsModulus peratomtype {}
fix          m2 all property/global poissonsRatio peratomtype 0.3
fix          m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix          m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style   gran model hertz tangential history
pair_coeff   * *
"""
SHARED = {"head_ppf": HEAD.format("p p f"), "head_ppp": HEAD.format("p p p"), "gran_soft": GRAN.format("5.0"),
          "gran_stiff": GRAN.format("5e4")}


def grain_script(template, **values):
    return template.format(**SHARED, **values)


INSERTED = """
{head_ppf}region       box block 0 16 0 16 0 24 units box
create_box   1 box
{gran_soft}neighbor     0.5 bin
neigh_modify delay 0
timestep     1.0
fix          pts all particletemplate/sphere 15485863 atom_type 1 density constant {rhop} radius constant {R}
fix          pdd all particledistribution/discrete 32452843 1 pts 1.0
region       ins block 1 15 1 15 8 22 units box
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt
fix          cpl all lbm/couple/ladd lb implicit {implicit}
fix          move all nve/sphere
run          5
# the grains arrive during the second run, at its first step (6)
fix          ins all insert/pack seed 32452867 distributiontemplate pdd insert_every once &
             overlapcheck yes all_in yes particles_in_region 3 region ins
run          20
"""


def inserted_run(tmp_path, R, rhop, implicit="no", ranks=1):
    (tmp_path / "in.ins").write_text(grain_script(INSERTED, R=R, rhop=rhop, implicit=implicit))
    _, proc, _ = run_liggghts(tmp_path / "in.ins", workdir=tmp_path, ranks=ranks, check=False, timeout=120)
    return proc


@pytest.mark.parametrize("ranks", [1, 2])
def test_grain_too_light_for_explicit_coupling_is_refused_when_it_arrives(tmp_path, ranks):
    # rho_p/rho_f = 0.5 against the explicit limit 2.6 dx/R = 0.867 at R = 3: 0.577 of it
    proc = inserted_run(tmp_path, 3, 0.5, ranks=ranks)
    line = error_line(proc.stdout)
    assert line is not None, proc.stdout[-1500:]
    for w in ("Fix lbm/couple/ladd (id cpl)", "too light for explicit coupling", "arrived by step 6",
              "0.577", "use implicit yes"):
        assert w in line, line


def test_light_grain_that_arrives_runs_with_the_implicit_update(tmp_path):
    # the same grains with implicit yes: above its limit 0.2 dx/R = 0.067 (7.5x), so no error
    proc = inserted_run(tmp_path, 3, 0.5, implicit="yes")
    assert proc.returncode == 0 and error_line(proc.stdout) is None, proc.stdout[-1500:]
    assert "inserted 3 particle templates" in proc.stdout


def test_grain_below_two_spacings_is_refused_when_it_arrives(tmp_path):
    line = error_line(inserted_run(tmp_path, 1.5, 3).stdout)
    assert line is not None and "radius 1.5 is 1.50 lattice spacings" in line and "arrived by step 6" in line, line


def test_small_grain_that_arrives_is_warned_about_once(tmp_path):
    proc = inserted_run(tmp_path, 2.5, 3)
    assert proc.returncode == 0, proc.stdout[-1500:]
    warnings = [l for l in proc.stdout.splitlines() if l.startswith("WARNING: Fix lbm/couple/ladd")]
    assert len(warnings) == 1 and "2.50 lattice spacings" in warnings[0] and "step 6" in warnings[0], warnings


PAIR = """
{head_ppp}region       box block 0 24 0 16 0 16 units box
create_box   1 box
create_atoms 1 single 7.3 8.1 7.9 units box
create_atoms 1 single 16.6 {y2} {z2} units box
set          group all diameter 8 density 3
{gran_stiff}neighbor     0.5 bin
neigh_modify delay 0
timestep     1.0
group        a id 1
group        b id 2
{motion}
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt
fix          cpl all lbm/couple/ladd lb
variable     gap equal sqrt((x[2]-x[1])^2+(y[2]-y[1])^2+(z[2]-z[1])^2)-8
thermo_style custom step time v_gap f_lb[5]
thermo_modify format float %.10g
thermo       10
run          {steps}
"""


def test_grains_pressed_together_are_stopped_at_the_grains_with_the_cause(tmp_path):
    """Two R = 4 grains pushed into each other (force 1, lattice units) with a Hertz modulus whose
    contact the DEM step of 1 cannot resolve: they rebound at lattice speed 0.4. The run stops at
    the grain, naming it, the grain it touched and the remedies (the DEM step, lubrication),
    instead of the lattice guard's advice about forces and wall speeds."""
    motion = ("fix pa a addforce 1 0 0\nfix pb b addforce -1 0 0\nfix move all nve/sphere")
    (tmp_path / "in.pair").write_text(grain_script(PAIR, y2=8.1, z2=7.9, motion=motion, steps=300))
    _, proc, _ = run_liggghts(tmp_path / "in.pair", workdir=tmp_path, check=False, timeout=120)
    line = error_line(proc.stdout)
    assert line is not None, proc.stdout[-1500:]
    for w in ("Fix lbm/couple/ladd (id cpl)", "grain 1 at x = (", "above machmax 0.3", "grain 2 (gap",
              "fix check/timestep/gran", "add pair_style lbm/lubricate"):
        assert w in line, line


def test_grains_driven_through_contact_keep_the_fluid_calm(tmp_path):
    """The same grains moved into each other at 0.002 (fix move, no DEM forces), from a gap of
    1.3 dx to an overlap of 0.7 dx: the mapping, the refill and the link sums stay stable at
    every gap, the fastest fluid (squeezed out of the gap) within 1.5x the grains' speed
    (measured 1.47x at gap 0.2 dx). The growth seen with grains pressed together comes from
    their dynamics (a pressed pair is an unstable equilibrium that buckles sideways; an
    unresolved contact rebounds), not from the lattice at small gaps."""
    motion = "fix ma a move linear 0.002 0 0\nfix mb b move linear -0.002 0 0"
    (tmp_path / "in.pair").write_text(grain_script(PAIR, y2=7.7, z2=8.25, motion=motion, steps=500))
    _, proc, _ = run_liggghts(tmp_path / "in.pair", workdir=tmp_path, timeout=120)
    _, rows = thermo_rows(proc.stdout)  # step, time, gap, largest fluid speed
    assert min(r[2] for r in rows) < -0.6
    fastest = max(r[3] for r in rows)
    assert 0.002 < fastest < 1.5 * 0.002, fastest


def test_vtk_inside_grains_holds_the_grain_velocity_and_a_solid_flag(tmp_path):
    """The lattice's VTK writes, at nodes inside a grain, the grain's rigid velocity there, the
    reference density (not 0, which stretched the colour range) and solid = 2; fluid nodes
    solid = 0. Six beads of in.settling_si after 1000 steps (VTK and dump at the same step)."""
    import numpy as np
    import lb

    dump = ('write_dump all custom grains.dump id x y z vx vy vz omegax omegay omegaz modify sort id format "%d'
            + " %.17g" * 9 + '"\n')
    text = (SCRIPTS / "lb_ladd/in.settling_si").read_text() + dump
    (tmp_path / "in.si").write_text(text)
    run_liggghts(tmp_path / "in.si", {"nsteps": 1000, "out": "post/si"}, workdir=tmp_path, timeout=120)
    f = lb.last_pvti(tmp_path / "post", "si")
    g = np.loadtxt(tmp_path / "grains.dump", skiprows=9)
    solid, rho, u = f["solid"], f["density"], f["velocity"]
    assert set(np.unique(solid)) == {0.0, 2.0}
    # fluid within 2% of rho_ref (measured -1.2% .. +0.5%: the beads' start sends pressure waves)
    assert np.all(rho[solid == 2] == 1000.0) and np.abs(rho[solid == 0] / 1000.0 - 1).max() < 0.02
    dx = 1e-4
    z, y, x = np.meshgrid(*[(np.arange(n) + 0.5) * dx for n in solid.shape], indexing="ij")
    for row in g:
        c, v, w = row[1:4], row[4:7], row[7:10]
        dxv = np.stack([x - c[0], y - c[1], z - c[2]], axis=-1)
        dxv[..., :2] -= 1.6e-3 * np.round(dxv[..., :2] / 1.6e-3)  # periodic in x and y
        inside = (np.sum(dxv ** 2, axis=-1) < (3e-4 - 0.5 * dx) ** 2) & (solid == 2)
        rigid = v + np.cross(w, dxv[inside])
        # the lattice maps the grains at the step's forces, the dump after the last half
        # kick: they differ by F dt / 2m, 1e-5 of the speed here; 1% of the bead's speed
        assert np.abs(u[inside] - rigid).max() < 1e-2 * np.linalg.norm(v), row[0]


def test_setup_prints_the_derived_lattice_numbers(tmp_path):
    """in.settling_si: dx 1e-4 m, dt_LB 10 x 1e-5 s, nu 1e-5: tau = 1/2 + 3 nu dt/dx^2 = 0.8, one
    lattice speed 1 m/s, sound speed 1/sqrt(3), machmax 0.3 of it = 0.173 m/s."""
    _, proc, _ = run_liggghts(SCRIPTS_SI, {"nsteps": 10, "out": "post/s"}, workdir=tmp_path, timeout=120)
    line = next(l for l in proc.stdout.splitlines() if l.startswith("Fix lbm/fluid (id lb): 16 x 16 x 24 nodes"))
    for w in ("dt_LB 0.0001 (every 10, substeps 1)", "tau 0.8 (trt)", "lattice viscosity 0.1",
              "one lattice speed dx/dt_LB = 1,", "sound speed 0.57735", "speeds above 0.173205"):
        assert w in line, line


def test_progress_line_reports_time_rate_and_time_left(tmp_path):
    """`progress S` prints, every S wall seconds, the step, the simulated time, the simulated
    time per wall second and the wall time left in the run; `progress no` prints none."""
    import re
    text = SCRIPTS_SI.read_text()
    for interval, expect in (("0.02", True), ("no", False)):
        (tmp_path / "in.p").write_text(text.replace("collision trt vtk", f"collision trt progress {interval} vtk"))
        _, proc, _ = run_liggghts(tmp_path / "in.p", {"nsteps": 20000, "out": "post/p"}, workdir=tmp_path, timeout=300)
        lines = [l for l in proc.stdout.splitlines() if l.startswith("Fix lbm/fluid (id lb): step ")]
        if not expect:
            assert not lines
            continue
        assert lines, proc.stdout[-1500:]
        m = re.match(r".*step (\d+) of 20000 \((\d+)%\), simulated time ([-0-9.e]+), ([-0-9.e+]+) simulated per wall "
                     r"second, about (\d+) s left in this run", lines[-1])
        assert m, lines[-1]
        step, pct, t = int(m.group(1)), int(m.group(2)), float(m.group(3))
        assert 0 < step <= 20000 and pct == round(100 * step / 20000)
        assert abs(t - step * 1e-5) < 1e-12  # the DEM step is 10 us
        assert float(m.group(4)) > 0


ON_FLOOR = """
{head_ppf}region       box block 0 20 0 20 0 24 units box
create_box   1 box
create_atoms 1 single 10.3 9.8 4.5 units box
set          group all diameter 8 density 2
{gran_soft}neighbor     1.0 bin
neigh_modify delay 0
fix          zlo all wall/gran model hertz tangential history primitive type 1 zplane 0
fix          zhi all wall/gran model hertz tangential history primitive type 1 zplane 24
timestep     1.0
fix          grav all gravity 1.5e-4 vector 0 0 -1
fix          lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt
fix          cpl all lbm/couple/ladd lb implicit {implicit}
fix          move all nve/sphere
thermo_style custom step time f_lb[5]
thermo_modify format float %.10g
thermo       500
run          4000
"""


def test_grain_resting_on_a_wall_needs_the_implicit_update(tmp_path):
    """An R = 4 grain (rho_p/rho_f = 2, above explicit coupling's isolated-grain limit 0.65)
    settling onto the floor and resting there: with explicit coupling the fluid in the one-node
    film under it grows ~1.4x per 100 steps (a grain at rest in fluid that is not) until the
    Mach guard stops the run at step 2400; the coupling warns when the grain comes within a
    spacing of the wall and the guard names the cure. With implicit yes the same grain rests
    and the fluid stays below 1e-3 (measured 2.2e-4, the settling's residue)."""
    (tmp_path / "in.exp").write_text(grain_script(ON_FLOOR, implicit="no"))
    _, proc, _ = run_liggghts(tmp_path / "in.exp", workdir=tmp_path, check=False, timeout=120)
    assert any(l.startswith("WARNING: Fix lbm/couple/ladd (id cpl): grain 1 is within") and "use implicit yes" in l
               for l in proc.stdout.splitlines()), proc.stdout[-1500:]
    line = error_line(proc.stdout)
    assert line is not None and "next to grain 1" in line and "use implicit yes" in line, proc.stdout[-1500:]
    (tmp_path / "in.imp").write_text(grain_script(ON_FLOOR, implicit="yes"))
    _, proc, _ = run_liggghts(tmp_path / "in.imp", workdir=tmp_path, timeout=120)
    _, rows = thermo_rows(proc.stdout)
    assert len(rows) == 9 and max(r[2] for r in rows[2:]) < 1e-3, rows
