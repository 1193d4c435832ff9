"""Resolved grains settling into a bed in a closed box of lattice fluid
(input_scripts/lb_sedimentation/in.sedimentation; fix lbm/fluid + lbm/couple/ladd + gran).

lb-sedimentation  passes when: no grain is lost and every number stays finite; the fluid's
                  mass and the mass covering took out of it stay the box's (closed box:
                  within 0.5%, the moving bounce-back's mass source); the grains end
                  at rest in a bed on the floor: the lowest grain on it (centre within 10% of R
                  of z = R), the highest below the top of a bed of the grains' volume at a
                  packing fraction of 0.45 (looser than any random packing, 0.55-0.64: a bed,
                  not a suspension) plus R; the fastest grain below 5% of the Stokes speed
                  u_t = 2 (rho_p - 1) g R^2/(9 nu) they fell at.
Quick (make test): 12 grains (R = 4, 2 dx from the walls) in 28 x 28 x 80 nodes, g = 3e-3,
6000 steps.
Full (make validate): the script's defaults, 135 grains (R = 4) in 48 x 48 x 256 nodes,
g = 3e-4, 20000 steps.
"""
import math
import tempfile
from pathlib import Path

import numpy as np

from common import SCRIPTS, run_liggghts, thermo_rows

QUICK = {"nx": 28, "ny": 28, "nz": 80, "R": 4, "spacing": 12, "g": 3e-3, "nsteps": 6000}
FULL = {"nx": 48, "ny": 48, "nz": 256, "R": 4, "spacing": 10, "g": 3e-4, "nsteps": 20000}
PACKING_MIN = 0.45


def run(ranks=1, full=False, workdir=None):
    v = dict(FULL if full else QUICK)
    v.update({"rhop": 2.0, "tau": 0.8, "nvtk": v["nsteps"] + 1})
    script = (SCRIPTS / "lb_sedimentation" / "in.sedimentation").read_text()
    script += "\nwrite_dump all custom grains_final.dump id x y z vx vy vz modify sort id\n"
    wd = Path(workdir or tempfile.mkdtemp(prefix="fluids_lbsed_"))
    wd.mkdir(parents=True, exist_ok=True)
    (wd / "in.sedimentation").write_text(script)
    _, proc, wall = run_liggghts(wd / "in.sedimentation", v, ranks=ranks, workdir=wd)
    names, rows = thermo_rows(proc.stdout)
    rows = np.array(rows)
    col = lambda key: next(i for i, name in enumerate(names) if name.endswith(key))
    atoms, mass = rows[:, col("Atoms")], rows[:, col("lb[1]")]
    lines = (wd / "grains_final.dump").read_text().splitlines()
    n = int(lines[3])
    g = np.array([[float(x) for x in l.split()] for l in lines[9:9 + n]])
    z, speed = g[:, 3], np.linalg.norm(g[:, 4:7], axis=1)
    R, nu = v["R"], (v["tau"] - 0.5) / 3
    u_t = 2 * (v["rhop"] - 1) * v["g"] * R * R / (9 * nu)
    bed_top = n * 4 / 3 * math.pi * R ** 3 / (PACKING_MIN * v["nx"] * v["ny"])
    # the fluid's mass plus what covering took out of it (f_cpl[7] counts the mass that covering
    # removed and uncovering gave back) against the box's: the bookkeeping itself is exact,
    # the drift is the moving bounce-back's O(u) mass source at the grains' surfaces while
    # they fall and slide (measured 0.22% over the quick run's settling; 0.5% allowed)
    covered = rows[:, col("cpl[7]")]
    mass_drift = float(np.abs((mass[1:] - covered[1:]) / (v["nx"] * v["ny"] * v["nz"]) - 1).max())
    checks = {
        "finite": bool(np.all(np.isfinite(rows)) and np.all(np.isfinite(g))),
        "grains_kept": bool(np.all(atoms == atoms[0]) and n == atoms[0]),
        "mass_conserved": mass_drift < 5e-3,
        "on_the_floor": bool(abs(z.min() - R) < 0.1 * R),
        "in_a_bed": bool(z.max() < bed_top + R),
        "at_rest": bool(speed.max() < 0.05 * u_t),
    }
    return {"case": "lb-sedimentation", "passed": all(checks.values()), "error": float(speed.max() / u_t),
            "tolerance": 0.05, "wall_s": round(wall, 2), "ranks": ranks, "resolution": R, "full": full,
            "grains": n, "checks": checks, "mass_drift": mass_drift, "z_top": float(z.max()),
            "bed_top_plus_R": bed_top + R, "z_bottom": float(z.min()), "u_t": u_t}


CASES = {"lb-sedimentation": run}
