"""Checks of the lattice styles that follow the state: grains that fix insert/pack adds during
the run meet the same checks as grains present at setup (fix lbm/couple/ladd watches the atom
count), and what goes wrong during a run is reported at its cause."""
import pytest

from common import error_line, run_liggghts

INSERTED = """
units        lj
atom_style   granular
atom_modify  map array sort 0 0
communicate  single vel yes
boundary     p p f
newton       off
region       box block 0 16 0 16 0 24 units box
create_box   1 box
fix          m1 all property/global youngsModulus peratomtype 5.0
fix          m2 all property/global poissonsRatio peratomtype 0.3
fix          m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix          m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style   gran model hertz tangential history
pair_coeff   * *
neighbor     0.5 bin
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
    (tmp_path / "in.ins").write_text(INSERTED.format(R=R, rhop=rhop, implicit=implicit))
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
