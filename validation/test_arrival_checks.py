"""Checks that follow the grains and the liquid during a run: grains inserted by a LIGGGHTS
insertion fix after step 0 meet the same resolution limits as the grains of the script
(error or warning on the step they arrive), an insertion into a region full of liquid is
explained, and fluid atoms lost through a fixed boundary are reported even under
`thermo_modify lost ignore`, while those an outlet removes are not."""
import re

import pytest

from common import error_line, run_liggghts
from small_box import DEFAULTS, script

# One grain type-1 template of radius R, inserted by fix insert/pack at step 5 into REGION
# (above the liquid: z = 2.2 .. 2.9 mm; the liquid fills 0 .. 2 mm). hc = h = 0.3 mm here.
INSERT = """region       top block 0 0.002 0 0.002 0.0022 0.0029 units box
region       wet block 0 0.002 0 0.002 0 0.002 units box
fix          pts grain particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant {r} volume_limit 1e-16
fix          pdd grain particledistribution/discrete 32452843 1 pts 1.0
fix          ins grain {style} seed 32452867 distributiontemplate pdd maxattempt 100 {rate}insert_every {every} overlapcheck yes all_in yes vel constant 0 0 0 start 5 region {region} {target}"""


def insert(r, region="top", target="particles_in_region 1", every=10, style="insert/pack", rate=""):
    return INSERT.format(r=r, region=region, target=target, every=every, style=style, rate=rate)


def run(tmp_path, ranks=1, **changes):
    path = tmp_path / "in.arrive"
    path.write_text(script(**changes))
    _, proc, _ = run_liggghts(path, workdir=tmp_path, check=False, timeout=120, ranks=ranks)
    return proc, proc.stdout + proc.stderr


@pytest.mark.parametrize("ranks", [1, 2])
def test_grain_too_large_for_hc_arriving_late_is_an_error(tmp_path, ranks):
    """A grain of d = 0.2 mm against hc = 0.3 mm (< 2 d = 0.4 mm), inserted at step 5: the
    setup saw only the 50 um grain of the script; the run stops at step 5."""
    proc, out = run(tmp_path, ranks, steps="30",
                    extra=insert("1e-4"))
    line = error_line(out)
    assert line is not None and proc.returncode != 0, out[-2000:]
    for w in ["Fix sphdem/couple (id cpl)", "hc = 0.0003", "below 2 d = 0.0004", "d = 0.0002", "at step 5",
              "arrived during the run"]:
        assert w in line, f"'{w}' missing from {line}"
    assert "inserted 1 particle templates" in out  # LIGGGHTS did insert it, at step 5


def test_two_way_warning_for_late_grains_prints_once(tmp_path):
    """d = 0.1 mm grains (2 d <= hc = 0.3 mm, 3 d), one inserted every 10 steps from step 5:
    the run goes on, with the dilute-coupling warning once, naming the step of the first."""
    # insert/rate/region: 1 grain per 10 steps of 10 us (1e4 per s), 3 in all
    proc, out = run(tmp_path, steps="40", extra=insert("5e-5", style="insert/rate/region", target="",
                                                       rate="nparticles 3 particlerate 1e4 "))
    assert proc.returncode == 0 and error_line(out) is None, out[-2000:]
    assert out.count("inserted 1 particle templates") >= 2, out[-2000:]
    warnings = [l for l in out.splitlines() if "two-way coupling with hc" in l]
    assert len(warnings) == 1, warnings
    # hc = 3 d in water: the isolated grain's self-induced error by 10 t_d, 0.23 (d/hc)
    # (1 - exp(-nu t/(0.39 hc^2))) = 2.5% (measured 2.51%, docs/validation.md), and the width
    # for 1%, 4.2 d
    for w in ["Fix sphdem/couple (id cpl)", "hc = 0.0003 (d = 0.0001)", "at step 5", "about 2.5% fast",
              "use hc >= 0.00042"]:
        assert w in warnings[0], f"'{w}' missing from {warnings[0]}"


def test_no_warning_for_grains_within_the_limits(tmp_path):
    """d = 50 um grains (hc >= 5 d) arriving late: no error, no coupling warning."""
    proc, out = run(tmp_path, steps="30",
                    extra=insert("2.5e-5"))
    assert proc.returncode == 0 and error_line(out) is None, out[-2000:]
    assert "inserted 1 particle templates" in out
    assert "Fix sphdem/couple" not in out


@pytest.mark.parametrize("target", ["particles_in_region 5", "volumefraction_region 0.1"])
def test_insertion_into_the_liquid_is_explained(tmp_path, target):
    """insert/pack into the region the liquid fills: LIGGGHTS counts the 1000 fluid atoms there
    against its target (and in its overlap check) and inserts nothing, silently; the
    coupling says why and what to do, once."""
    proc, out = run(tmp_path, steps="30", extra=insert("2.5e-5", region="wet", target=target))
    assert proc.returncode == 0, out[-2000:]
    warnings = [l for l in out.splitlines() if "inserted no grain" in l]
    assert len(warnings) == 1, out[-2000:]
    for w in ["Fix sphdem/couple (id cpl)", "fix ins insert/pack", "at step 5", "its region holds 1000 fluid atoms",
              "insert into a region free of fluid"]:
        assert w in warnings[0], f"'{w}' missing from {warnings[0]}"


# a lone fluid atom above the liquid, moving up at 5 m/s: it leaves through the closed top
# (z = 3 mm) within 40 steps of 10 us, and LIGGGHTS deletes it
LOST = dict(steps="40", fluid=DEFAULTS["fluid"] + " guard 10",
            extra="create_atoms 2 single 0.0011 0.0011 0.0029 units box\nset          atom 1302 diameter 0.0002 mass 8e-9\n"
                  "group        fluid type 2\ngroup        sph type 2 3\ngroup        lone id 1302\n"
                  "velocity     lone set 0 0 5\nthermo_modify lost ignore")


def test_lost_fluid_atoms_are_reported_despite_lost_ignore(tmp_path):
    proc, out = run(tmp_path, **LOST)
    assert proc.returncode == 0 and error_line(out) is None, out[-2000:]
    warnings = [l for l in out.splitlines() if "fluid atoms" in l and "lost" in l]
    assert len(warnings) == 1, out[-2000:]
    m = re.search(r"lost (\d+) fluid atoms of group 'sph' by step (\d+)", warnings[0])
    assert m and m.group(1) == "1" and int(m.group(2)) in (10, 20, 30, 40), warnings[0]
    assert "thermo_modify lost ignore" in warnings[0] and "fix sphdem/outlet" in warnings[0]


def test_lost_fluid_atom_stops_the_run_with_lost_error(tmp_path):
    """fix sphdem/fluid `lost error`: the same lone atom leaving the box stops the run at the
    guard step that counts it (LIGGGHTS's `thermo_modify lost error` compares the atom count
    with the last thermo output's only, which an inlet feeding more than is lost hides)."""
    proc, out = run(tmp_path, **dict(LOST, fluid=LOST["fluid"] + " lost error"))
    line = error_line(out)
    assert line is not None and proc.returncode != 0, out[-2000:]
    m = re.search(r"lost (\d+) fluid atoms of group 'sph' by step (\d+)", line)
    assert m and m.group(1) == "1" and int(m.group(2)) in (10, 20, 30, 40), line
    for w in ["Fix sphdem/fluid (id fl)", "keyword 'lost error'", "fix sphdem/outlet"]:
        assert w in line, f"'{w}' missing from {line}"


@pytest.mark.parametrize("lost", ["warn", "error"])
def test_atoms_an_outlet_removes_are_not_lost(tmp_path, lost):
    """fix sphdem/outlet deletes the liquid's top layer (100 atoms above z = 1.8 mm): no
    lost-atom warning, with `thermo_modify lost ignore` or without, and no stop with the
    fluid fix's `lost error` (LIGGGHTS's own `lost error` reads such a removal as a loss)."""
    extra = "fix          out fluid sphdem/outlet fl plane 0 0 0.0018 0 0 1\nthermo_modify lost ignore"
    proc, out = run(tmp_path, steps="30", fluid=DEFAULTS["fluid"] + f" guard 10 lost {lost}", extra=extra)
    assert proc.returncode == 0 and error_line(out) is None, out[-2000:]
    assert "fluid atoms" not in out, out[-2000:]
    atoms = [int(l.split()[1]) for l in out.splitlines() if re.match(r"^\s+30\s", l)]
    assert atoms and atoms[-1] == 1301 - 100, out[-2000:]


def test_grains_arriving_in_a_fluid_group_are_refused_on_arrival(tmp_path):
    """The fluid fix on group 'all' without a coupling (a pure-SPH script that inserts grains
    later): the box starts with fluid only, which is valid; the grain that fix insert/pack adds
    at step 5 joins 'all' and pair sphdem stops the run at that step, naming the grains, instead
    of the fluid fix failing later on a misleading smoothing length."""
    text = script(fluidgroup="all", steps="20", extra=insert("2.5e-5"))
    text = text.replace("create_atoms 1 single 0.00105 0.00105 0.0015 units box\n", "")
    text = text.replace("fix          cpl grain sphdem/couple fl coupling two-way drag stokes\n", "")
    (tmp_path / "in.all").write_text(text)
    _, proc, _ = run_liggghts(tmp_path / "in.all", workdir=tmp_path, check=False, timeout=120)
    line = error_line(proc.stdout + proc.stderr)
    assert line is not None, proc.stdout[-2000:]
    for w in ["Pair sphdem", "1 mobile atoms (e.g. type 1)", "fix sphdem/fluid fl", "at step 5", "grains inserted later"]:
        assert w in line, f"'{w}' missing from {line}"
