"""Bad input to the lattice styles (fix lbm/fluid, fix lbm/couple/ladd, pair_style
lbm/lubricate) gives one LIGGGHTS error naming the style, the keyword and the value, on one
rank and on two: never a crash, a hang, a bare abort or a silent run.

Classes checked: missing and malformed values (non-numbers, non-finite numbers, negative
sizes, unknown words), parameters that cannot be stable (tau near 1/2, Mach above machmax),
geometry the lattice cannot hold (dx not dividing the box, shrink-wrapped faces, a subdomain
without nodes, walls on periodic faces, grains as wide as the periodic box or reaching through
a wall), duplicated fixes (two lattices, two couplings of one lattice), the order of fixes the
implicit update needs, and grains the coupling cannot resolve (below 2 dx, too light)."""
import pytest

from common import SCRIPTS, error_line, run_liggghts

FLUID = """
units        lj
atom_style   atomic
atom_modify  sort 0 0
boundary     {boundary}
{pre}
region       box block 0 10 0 10 0 {zhi} units box
create_box   1 box
mass         1 1.0
timestep     {dt}
fix          lb all lbm/fluid {args}
{post}
run          10
"""

OK = "dx 1 nu 0.1 rho 1"

FLUID_CASES = [
    # (what, template values, ranks, words in the ERROR line)
    ("dx does not divide the box", dict(args="dx 3 nu 0.1 rho 1"), 1, ["Fix lbm/fluid (id lb)", "dx must divide", "in x"]),
    ("missing nu", dict(args="dx 1 rho 1"), 1, ["Fix lbm/fluid (id lb)", "'nu' is required"]),
    ("negative dx", dict(args="dx -1 nu 0.1 rho 1"), 1, ["Fix lbm/fluid (id lb)", "'dx'", "-1"]),
    ("unknown collision", dict(args=OK + " collision mrt2"), 1, ["Fix lbm/fluid (id lb)", "'mrt2'"]),
    ("tau near 1/2", dict(args="dx 1 nu 0.001 rho 1"), 1, ["Fix lbm/fluid (id lb)", "tau = 0.503", "bgk", "trt"]),
    ("Mach too high", dict(args=OK + " wall_velocity zhi 0.9 0 0"), 1, ["Fix lbm/fluid (id lb)", "Mach number", "machmax"]),
    ("normal wall velocity", dict(args=OK + " wall_velocity zhi 0 0 0.1"), 1, ["Fix lbm/fluid (id lb)", "tangential", "0.1"]),
    ("wall on a periodic face", dict(args=OK + " wall_velocity xlo 0 0.1 0"), 1, ["Fix lbm/fluid (id lb)", "periodic in x"]),
    ("unknown region", dict(args=OK + " solid nowhere"), 1, ["Fix lbm/fluid (id lb)", "'nowhere'"]),
    ("unknown keyword", dict(args=OK + " colour red"), 1, ["Fix lbm/fluid (id lb)", "'colour'"]),
    ("non-numeric viscosity", dict(args="dx 1 nu water rho 1"), 1, ["Fix lbm/fluid (id lb)", "'nu'", "water"]),
    ("every not whole", dict(args=OK + " every 1.5"), 1, ["Fix lbm/fluid (id lb)", "'every'", "1.5"]),
    ("unknown wall face", dict(args=OK + " wall_velocity top 0.01 0 0"), 1, ["Fix lbm/fluid (id lb)", "'top'"]),
    ("vtk without prefix", dict(args=OK + " vtk 10"), 1, ["Fix lbm/fluid (id lb)", "'vtk'", "N PREFIX"]),
    ("shrink-wrapped face", dict(boundary="p p s"), 1, ["Fix lbm/fluid (id lb)", "'s' in z", "shrink-wrapped", "fixed box"]),
    ("two lattices", dict(post="fix lb2 all lbm/fluid " + OK), 1, ["Fix lbm/fluid (id lb)", "lb2", "second lbm/fluid"]),
    # one node in z over two ranks split in z: the empty rank and the full one stop together
    ("a subdomain without nodes (2 ranks)", dict(zhi=1, pre="processors 1 1 2"), 2,
     ["Fix lbm/fluid (id lb)", "holds no lattice node in z", "1 nodes over 2 processors"]),
    # non-finite numbers are refused where they are read, with the keyword and the value
    ("infinite dx", dict(args="dx inf nu 0.1 rho 1"), 1, ["Fix lbm/fluid (id lb)", "'dx'", "inf"]),
    ("NaN viscosity", dict(args="dx 1 nu nan rho 1"), 1, ["Fix lbm/fluid (id lb)", "'nu'", "nan"]),
    ("NaN force", dict(args=OK + " force nan 0 0"), 1, ["Fix lbm/fluid (id lb)", "'force'", "nan"]),
    ("infinite wall speed", dict(args=OK + " wall_velocity zhi inf 0 0"), 1, ["Fix lbm/fluid (id lb)", "inf"]),
    ("NaN viscosity (2 ranks)", dict(args="dx 1 nu nan rho 1"), 2, ["Fix lbm/fluid (id lb)", "'nu'", "nan"]),
    ("dx does not divide the box (2 ranks)", dict(args="dx 3 nu 0.1 rho 1"), 2, ["Fix lbm/fluid (id lb)", "dx must divide"]),
]


@pytest.mark.parametrize("what,changes,ranks,words", FLUID_CASES, ids=[c[0] for c in FLUID_CASES])
def test_lb_fluid_bad_input(tmp_path, what, changes, ranks, words):
    values = dict(boundary="p p f", zhi=10, dt="1.0", pre="", post="", args=OK)
    values.update(changes)
    (tmp_path / "in.bad").write_text(FLUID.format(**values))
    _, proc, _ = run_liggghts(tmp_path / "in.bad", workdir=tmp_path, ranks=ranks, check=False, timeout=60)
    out = proc.stdout + proc.stderr
    line = error_line(out)
    assert line is not None, f"{what}: no ERROR line:\n{out[-1500:]}"
    for w in words:
        assert w in line, f"{what}: '{w}' missing from: {line}"
    if "nan" not in what.lower():  # an error about a value, never a NaN born later
        assert "nan" not in line.lower()


GRAINS = """
units lj
atom_style granular
atom_modify map array sort 0 0
communicate single vel yes
boundary {boundary}
newton off
region box block 0 16 0 16 0 16 units box
create_box 1 box
create_atoms 1 single {at} units box
set atom 1 diameter {d} density 3.0
neighbor 1.0 bin
timestep 1.0
{fixes}
run 2
"""
LB = "fix lb all lbm/fluid dx 1 nu 0.1 rho 1 collision trt"
CPL = LB + "\nfix cpl all lbm/couple/ladd lb"

COUPLE_CASES = [
    ("radius below 2 dx", dict(d=3.0, fixes=CPL), ["Fix lbm/couple/ladd (id cpl)", "1.50 lattice spacings"]),
    ("coupling before the fluid", dict(fixes="fix cpl all lbm/couple/ladd lb\n" + LB),
     ["Fix lbm/couple/ladd (id cpl)", "after fix lbm/fluid"]),
    ("not a lattice fix", dict(fixes=LB + "\nfix g all gravity 1 vector 0 0 -1\nfix cpl all lbm/couple/ladd g"),
     ["Fix lbm/couple/ladd (id cpl)", "'g'", "not lbm/fluid"]),
    ("unknown keyword", dict(fixes=LB + "\nfix cpl all lbm/couple/ladd lb sticky"), ["Fix lbm/couple/ladd (id cpl)", "'sticky'"]),
    ("implicit value", dict(fixes=LB + "\nfix cpl all lbm/couple/ladd lb implicit maybe"),
     ["Fix lbm/couple/ladd (id cpl)", "implicit", "'maybe'"]),
    ("implicit with a force after the lattice",
     dict(fixes=LB + "\nfix g all gravity 1 vector 0 0 -1\nfix cpl all lbm/couple/ladd lb implicit yes"),
     ["Fix lbm/couple/ladd (id cpl)", "fix g (gravity)", "before fix lbm/fluid"]),
    ("no lattice fix named", dict(fixes=LB + "\nfix cpl all lbm/couple/ladd"), ["Fix lbm/couple/ladd (id cpl)", "LBFIX"]),
    ("a lattice fix that does not exist", dict(fixes=LB + "\nfix cpl all lbm/couple/ladd water"),
     ["Fix lbm/couple/ladd (id cpl)", "'water'"]),
    ("two couplings of one lattice", dict(fixes=CPL + "\nfix cpl2 all lbm/couple/ladd lb"),
     ["Fix lbm/couple/ladd (id cpl2)", "already has fix lbm/couple/ladd cpl"]),
    ("too light for explicit coupling", dict(fixes=CPL + "\nfix move all nve/sphere", density=0.1),
     ["Fix lbm/couple/ladd (id cpl)", "too light for explicit coupling", "use implicit yes"]),
    ("grain as wide as the periodic box", dict(d=16.0, fixes=CPL), ["Fix lbm/couple/ladd (id cpl)", "as wide as the periodic box in x"]),
    ("grain reaching through a wall", dict(boundary="p p f", at="8 8 2", d=8.0, fixes=CPL),
     ["Fix lbm/couple/ladd (id cpl)", "through a wall"]),
    ("two couplings (2 ranks)", dict(fixes=CPL + "\nfix cpl2 all lbm/couple/ladd lb"), ["already has fix lbm/couple/ladd cpl"]),
]


@pytest.mark.parametrize("what,changes,words", COUPLE_CASES, ids=[c[0] for c in COUPLE_CASES])
def test_lb_couple_bad_input(tmp_path, what, changes, words):
    values = dict(boundary="p p p", at="8 8 8", d=8.0, density=3.0)
    values.update(changes)
    text = GRAINS.format(**values).replace("density 3.0", f"density {values['density']}")
    (tmp_path / "in.bad").write_text(text)
    ranks = 2 if "(2 ranks)" in what else 1
    _, proc, _ = run_liggghts(tmp_path / "in.bad", workdir=tmp_path, ranks=ranks, check=False, timeout=60)
    line = error_line(proc.stdout + proc.stderr)
    assert line is not None, f"{what}: no ERROR line:\n{(proc.stdout + proc.stderr)[-1500:]}"
    for w in words:
        assert w in line, f"{what}: '{w}' missing from {line}"


@pytest.mark.parametrize("lubargs,words", [
    ("hmin 0.9", ["Pair lbm/lubricate", "hmin 0.9"]),
    ("normal -1", ["Pair lbm/lubricate", "'normal'", "-1"]),
    ("sticky yes", ["Pair lbm/lubricate", "'sticky'"]),
])
def test_lubrication_bad_input(tmp_path, lubargs, words):
    _, proc, _ = run_liggghts(SCRIPTS / "lb_ladd/in.lubrication", {"lubargs": lubargs}, workdir=tmp_path, check=False,
                              timeout=60)
    line = error_line(proc.stdout)
    assert line is not None, proc.stdout[-1500:]
    for w in words:
        assert w in line, line
