"""The stirred vessel of input_scripts/mixer (in.mixer): an STL vessel and an STL impeller
turned by fix move/mesh, resolved grains, a lattice fluid. Reads a run's thermo, the lattice's
last VTK and the grains' last state, and checks the balances the scene must keep:

- mass: the fluid's mass equals its start plus what the grains' covering created (f_cpl[7])
  plus what the impeller's covering created (f_lb[19]), to round-off;
- momentum: the fluid's momentum plus the impulse it gave the vessel, the impeller and the
  grains (each LB step's force times dt_LB) is constant, to round-off;
- nothing leaks: every grain inside the vessel, none lost; every node outside it solid.

    python3 validation/mixer.py [--ranks N] [--tend T]      (one JSON line)
"""
import argparse
import json
import math
import re
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

from common import SCRIPTS, run_liggghts
import lb

SCENE = SCRIPTS / "mixer"
VESSEL_R, VESSEL_Z = 0.020, (0.001, 0.031)  # make_mixer_stl.py, metres
DT_LB = 1e-3                                # in.mixer: dt 5e-5 x every 20
COLUMNS = ("step time atoms mass px py pz Fvx Fvy Fvz Fix Fiy Fiz Tiz Fgx Fgy Fgz mgrains mmesh umax").split()


def thermo(stdout):
    rows = []
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) == len(COLUMNS) and parts[0].isdigit():
            rows.append([float(v) for v in parts])
    return np.array(rows)


def run(ranks=2, tend=0.15, workdir=None, variables=None):
    """Run in.mixer for tend seconds (thermo at every LB step, VTK at the end only) and check
    its balances; `variables` adds -var settings (save, resume: a restart in workdir)."""
    wd = Path(workdir or tempfile.mkdtemp(prefix="fluids_mixer_"))
    wd.mkdir(parents=True, exist_ok=True)
    for stl in ("vessel.stl", "impeller.stl"):
        shutil.copy(SCENE / stl, wd / stl)
    nsteps = round(tend / 5e-5)
    _, proc, wall = run_liggghts(SCENE / "in.mixer", {"tend": tend, "nthermo": 20, "nvtk": nsteps, **(variables or {})},
                                 ranks=ranks, workdir=wd)
    return dict(balances(proc.stdout, wd), ranks=ranks, tend=tend, wall_s=wall)


def balances(stdout, wd):
    """The balances of one run from its thermo (one row per LB step) and its last VTK and
    grains' state in wd; 'rows' holds the thermo rows."""
    a = thermo(stdout)
    c = {name: a[:, k] for k, name in enumerate(COLUMNS)}
    last = int(a[-1, 0])
    after = a[:, 0] > a[0, 0]  # the first row is before the first LB step (and the grains' insertion)
    created = c["mgrains"] + c["mmesh"]
    created = created - created[0]  # a continued run starts from the restart's record
    mass_drift = float(np.abs((c["mass"] - created) - c["mass"][0]).max() / c["mass"][0])
    p = a[:, 4:7]
    force = a[:, 7:10] + a[:, 10:13] + a[:, 14:17]  # on vessel, impeller, grains: taken from the fluid
    total = p + np.cumsum(force * DT_LB, axis=0)
    momentum_drift = float(np.abs(total[after] - total[after][0]).max() / np.abs(p).max())
    grains = np.loadtxt(wd / f"grains_{last}.txt", skiprows=9, ndmin=2)
    x, y, z, rad = grains[:, 1], grains[:, 2], grains[:, 3], grains[:, 4]
    # a grain may press into the wall by its contact overlap (Hertz, E 5e6: ~1e-5 m here)
    overlap = 5e-5
    inside = bool(np.all(np.hypot(x, y) + rad < VESSEL_R + overlap) and np.all(z - rad > VESSEL_Z[0] - overlap)
                  and np.all(z + rad < VESSEL_Z[1] + overlap))
    field = lb.last_pvti(wd, "mixer")
    nz, ny, nx = field["solid"].shape[:3]
    dx = 1e-3
    X, Y = np.meshgrid(-0.022 + (np.arange(nx) + 0.5) * dx, -0.022 + (np.arange(ny) + 0.5) * dx)
    outside_xy = np.hypot(X, Y) > VESSEL_R + dx  # a spacing beyond the vessel wall
    outside_fluid = int(sum(np.count_nonzero((field["solid"][k] == 0) & outside_xy) for k in range(nz)))
    half = a[:, 0] > (a[0, 0] + a[-1, 0]) / 2
    return {
        "case": "mixer", "grains": int(c["atoms"][-1]),
        "grains_inserted": len(grains), "mass_drift": mass_drift, "momentum_drift": momentum_drift,
        "grains_inside": inside, "fluid_nodes_outside": outside_fluid,
        "impeller_torque_mean": float(np.mean(c["Tiz"][half])), "max_speed": float(c["umax"].max()),
        "rows": a,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--tend", type=float, default=0.15)
    args = ap.parse_args()
    r = run(args.ranks, args.tend)
    r.pop("rows")
    print(json.dumps(r))


if __name__ == "__main__":
    sys.exit(main())
