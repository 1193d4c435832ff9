"""write_restart stores the SPH density; reading it back and re-declaring the fixes
continues the run: N + restart + N steps match 2N steps bit for bit on the same ranks (with
substeps too, and with several grains on 2 ranks), and to round-off on another number of
ranks: there the neighbour lists and the coupling's grain sums add the same terms in another
order, and the last-bit differences then grow with the flow (2.7e-11 of the velocity scale
after 100 steps of four settling grains, 2 ranks continued on 1)."""
import numpy as np
import pytest

from common import run_liggghts
from small_box import DEFAULTS, TEMPLATE

SETUP_END = "timestep     {dt}"


def split_template():
    head, tail = TEMPLATE.split("fix          m1", 1)
    return head, "fix          m1" + tail


def dump_cmd(name):
    fmt = "%d" + " %.17g" * 7
    return (f"dump d all custom 1 {name} id x y z vx vy vz f_fl[1]\ndump_modify d sort id format \"{fmt}\"\n"
            "run 0\nundump d\n")


GRAINS = ("create_atoms 1 single 0.0005 0.0005 0.0012 units box\ncreate_atoms 1 single 0.0015 0.0006 0.0009 units box\n"
          "create_atoms 1 single 0.0007 0.0014 0.0006 units box\ngroup grain type 1\nset group grain diameter 5e-5\n"
          "set group grain density 2500\n")


def full_and_continued(tmp_path, substeps=1, steps=20, extra="", ranks=(1, 1)):
    head, tail = split_template()
    v = dict(DEFAULTS, steps=str(steps), fluid=DEFAULTS["fluid"] + f" substeps {substeps}", extra=extra)
    full = head.format(**v) + tail.format(**v) + f"write_restart state.restart\nrun {steps}\n" + dump_cmd("full.dump")
    (tmp_path / "in.full").write_text(full)
    run_liggghts(tmp_path / "in.full", workdir=tmp_path, ranks=ranks[0])

    # continue from the restart: the same styles and fixes (with the same IDs), no init, no
    # new atoms; LIGGGHTS keeps neither the ghost velocities nor newton off in the file
    v2 = dict(v, fluid=v["fluid"].replace(" init hydrostatic 0.002 9.81", ""), extra="")
    cont = ("atom_style granular\natom_modify map array\ncommunicate single vel yes\nnewton off\n"
            "read_restart state.restart\n" + "group        grain type 1\ngroup        fluid type 2\n"
            "group        floor type 3\ngroup        sph type 2 3\n" + tail.format(**v2) + dump_cmd("cont.dump"))
    (tmp_path / "in.cont").write_text(cont)
    run_liggghts(tmp_path / "in.cont", workdir=tmp_path, ranks=ranks[1])

    def read(name):
        lines = (tmp_path / name).read_text().splitlines()
        i = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS"))) + 1
        return np.array([[float(x) for x in l.split()] for l in lines[i:]])

    a, b = read("full.dump"), read("cont.dump")
    assert a.shape == b.shape
    return a, b


# substeps 3: the restart at step 20 falls between two fluid steps (18 and 21), whose impulse
# and density rate must carry over, neither repeated nor lost
@pytest.mark.parametrize("substeps,steps,extra,ranks", [(1, 20, "", 1), (3, 20, "", 1), (1, 100, GRAINS, 2)],
                         ids=["one grain", "substeps 3", "four grains, 2 ranks"])
def test_restart_continues_run_bitwise(tmp_path, substeps, steps, extra, ranks):
    a, b = full_and_continued(tmp_path, substeps, steps, extra, (ranks, ranks))
    assert np.array_equal(a, b), np.abs(a - b).max(axis=0)


def test_restart_on_another_rank_count_agrees_to_round_off(tmp_path):
    a, b = full_and_continued(tmp_path, 1, 100, GRAINS, (2, 1))
    # measured 2.7e-11 of each column's scale (positions 1e-16, velocities 3e-11, density 2e-16)
    scale = np.abs(a[:, 1:]).max(axis=0) + 1e-300
    rel = np.abs(a[:, 1:] - b[:, 1:]).max(axis=0) / scale
    assert rel.max() < 1e-9, rel


@pytest.mark.parametrize("substeps,split", [(1, 21), (3, 21), (3, 20)],
                         ids=["one step", "substeps 3, split at a fluid step", "substeps 3, split between two"])
def test_a_second_run_gives_the_grains_their_fluid_force_from_its_first_step(tmp_path, substeps, split):
    """`run 2N` against `run N` + `run N`: a run's setup must hand the grains the coupling's
    force (buoyancy, drag) for the first half-kick, as the step before did. Without it every
    `run` command (and every restart) cost the grains half a step of it: the settling grain's
    velocity was 1.9e-5 m/s off (dt/2 x 0.4 g) after 20 more steps. What remains is LIGGGHTS's
    own: setup evaluates velocity-dependent forces (the liquid's viscosity and continuity, as
    the stock granular damping) with v(N) where the step had v(N - 1/2); measured 1.3e-10 m/s
    on the liquid, the same with the coupling off. Tolerance 1e-8 m/s, between the two. With
    substeps, a run split between two fluid steps adds nothing at setup (the last fluid step's
    impulse covers the steps to the next one)."""
    fluid = DEFAULTS["fluid"] + f" substeps {substeps}"
    dump = ("dump d all custom 1 {n} id x y z vx vy vz\ndump_modify d sort id format \"%d"
            + " %.17g" * 6 + "\"\nrun 0\nundump d\n")
    one = TEMPLATE.format(**dict(DEFAULTS, steps="42", fluid=fluid)) + dump.format(n="one.dump")
    two = (TEMPLATE.format(**dict(DEFAULTS, steps=str(split), fluid=fluid)) + f"run {42 - split}\n"
           + dump.format(n="two.dump"))
    for name, text in (("one", one), ("two", two)):
        (tmp_path / f"in.{name}").write_text(text)
        run_liggghts(tmp_path / f"in.{name}", workdir=tmp_path)

    def read(name):
        lines = (tmp_path / name).read_text().splitlines()
        i = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS"))) + 1
        return np.array([[float(x) for x in l.split()] for l in lines[i:]])

    a, b = read("one.dump"), read("two.dump")
    dv = np.abs(a[:, 4:7] - b[:, 4:7]).max()
    print(f"substeps {substeps}, split at {split}: largest velocity difference {dv:.2e} m/s")
    assert dv < 1e-8
