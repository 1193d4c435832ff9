"""Restart of the lattice with resolved grains (fix lbm/couple/ladd): N steps, write_restart,
then read_restart and the styles re-declared as docs/styles/fix_lbm_fluid.md says, continue
bit for bit as 2N unbroken steps (explicit and implicit, 1 and 2 ranks, a restart between
two LB steps), and within round-off on another number of ranks.

The scene is input_scripts/lb_ladd/in.settling_si (six beads settling, SI units, one LB step
every 10 DEM steps). Before the lattice's side file kept which grain covers which node, the
first step after read_restart took every grain's inside (no fluid there) for fluid and
stopped with "density or velocity is not finite"."""
import numpy as np
import pytest

import lb
from common import SCRIPTS, run_liggghts

SCENE = SCRIPTS / "lb_ladd/in.settling_si"
MARK = "# ---- the grains' contacts"
DUMP = ('write_dump all custom {name} id x y z vx vy vz omegax omegay omegaz modify sort id format '
        '"%d' + " %.17g" * 9 + '"\n')
# docs/styles/fix_lbm_fluid.md, "Restart": what LIGGGHTS itself does not keep in the restart
# file (ghost velocities, newton off for gran), then every style of the run again, same IDs
RECIPE = "read_restart lb.restart\ncommunicate single vel yes\nnewton off\n"


def scripts(first, total):
    text = SCENE.read_text()
    head, body = text.split(MARK, 1)
    body = MARK + body
    variables = "".join(l + "\n" for l in head.splitlines() if l.startswith("variable"))
    full = text.replace("run          ${nsteps}", f"run {first}\nwrite_restart lb.restart\nrun {total - first}\n")
    cont = variables + RECIPE + body.replace("run          ${nsteps}", f"run {total - first}\n")
    return full + DUMP.format(name="full.dump"), cont + DUMP.format(name="cont.dump")


def run_pair(tmp_path, implicit, first, ranks_full, ranks_cont, total=6000):
    full, cont = scripts(first, total)
    (tmp_path / "in.full").write_text(full)
    (tmp_path / "in.cont").write_text(cont)
    variables = {"implicit": implicit}
    run_liggghts(tmp_path / "in.full", dict(variables, out="post/full"), ranks=ranks_full, workdir=tmp_path)
    run_liggghts(tmp_path / "in.cont", dict(variables, out="post/cont"), ranks=ranks_cont, workdir=tmp_path)
    grains = [np.loadtxt(tmp_path / f"{n}.dump", skiprows=9) for n in ("full", "cont")]
    fields = [lb.last_pvti(tmp_path / "post", n) for n in ("full", "cont")]
    return grains, fields


@pytest.mark.parametrize("implicit,first,ranks", [("no", 3000, 1), ("yes", 3000, 1), ("no", 3005, 2),
                                                  ("yes", 3005, 2)])
def test_restart_with_grains_continues_bitwise(tmp_path, implicit, first, ranks):
    # 3005: between two LB steps (every 10), where the held force carries the run
    (a, b), (fa, fb) = run_pair(tmp_path, implicit, first, ranks, ranks)
    # the lowest bead starts at z = 0.9 mm and has fallen ~0.5 mm (5 dx) by the end: nodes were
    # covered and uncovered after the restart
    assert a[:, 3].min() < 0.9e-3 - 3e-4, a[:, 3].min()
    assert np.array_equal(a, b), np.abs(a - b).max()
    for name in ("density", "velocity"):
        assert np.array_equal(fa[name], fb[name]), name


def test_restart_on_another_rank_count_agrees_to_round_off(tmp_path):
    """Written on 2 ranks, continued on 1: the fields and grains within round-off (the sums of
    a grain's link forces over the ranks' parts are added in another order)."""
    (a, b), (fa, fb) = run_pair(tmp_path, "no", 3000, 2, 1)
    scale = np.abs(a[:, 1:]).max(axis=0)
    # measured 1.8e-15 absolute (positions ~1e-3 m): 1e-10 of each column's scale
    assert (np.abs(a[:, 1:] - b[:, 1:]) <= 1e-10 * scale).all(), np.abs(a - b).max(axis=0)
    for name in ("density", "velocity"):
        assert np.abs(fa[name] - fb[name]).max() <= 1e-10 * np.abs(fa[name]).max(), name
