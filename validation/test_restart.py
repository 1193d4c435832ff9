"""write_restart stores the SPH density; reading it back and re-declaring the fixes
continues the run: N + restart + N steps match 2N steps (with substeps too)."""
import re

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


# substeps 3: the restart at step 20 falls between two fluid steps (18 and 21), whose impulse
# and density rate must carry over, neither repeated nor lost
@pytest.mark.parametrize("substeps", [1, 3])
def test_restart_continues_run(tmp_path, substeps):
    head, tail = split_template()
    v = dict(DEFAULTS, steps="20", fluid=DEFAULTS["fluid"] + f" substeps {substeps}")
    full = head.format(**v) + tail.format(**v) + "write_restart state.restart\nrun 20\n" + dump_cmd("full.dump")
    (tmp_path / "in.full").write_text(full)
    run_liggghts(tmp_path / "in.full", workdir=tmp_path)

    # continue from the restart: the same styles and fixes (with the same IDs), no init
    v2 = dict(v, fluid=v["fluid"].replace(" init hydrostatic 0.002 9.81", ""))
    body = tail.format(**v2).replace("run          20", "run          20")
    cont = ("atom_style granular\natom_modify map array\ncommunicate single vel yes\nnewton off\n"
            "read_restart state.restart\n" + "group        grain type 1\ngroup        fluid type 2\n"
            "group        floor type 3\ngroup        sph type 2 3\n" + body + dump_cmd("cont.dump"))
    (tmp_path / "in.cont").write_text(cont)
    run_liggghts(tmp_path / "in.cont", workdir=tmp_path)

    def read(name):
        lines = (tmp_path / name).read_text().splitlines()
        i = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS"))) + 1
        return np.array([[float(x) for x in l.split()] for l in lines[i:]])

    a, b = read("full.dump"), read("cont.dump")
    assert a.shape == b.shape
    # positions, velocities and density agree to round-off: after the restart LIGGGHTS
    # rebuilds neighbour lists in another order, so sums differ in the last bits
    scale = np.abs(a[:, 1:]).max(axis=0) + 1e-300
    rel = np.abs(a[:, 1:] - b[:, 1:]).max(axis=0) / scale
    assert rel.max() < 1e-10, rel
