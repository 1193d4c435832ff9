"""Poppy-seed dispersion cell (PHYSICS.md section 7; input_scripts/poppy_seed/in.cell).

poppy-seed-quick  a short span for CI: 0.5 g of seeds settled dry, then 20 ms of injection
                  at 100 ml/min. The injected liquid (in the cell plus what left through the
                  top) must be Q t within 1%, no seed may leave the cell, nothing may be NaN.
"""
import numpy as np

from common import SCRIPTS, run_liggghts

R_CELL, H_CELL = 11.5e-3, 30.0e-3
TOLERANCE = 0.01  # issue: injected volume within 1% of Q t


def quick(ranks=1, workdir=None, Q=100.0):
    wd, proc, wall = run_liggghts(SCRIPTS / "poppy_seed" / "in.cell",
                                  {"Q": Q, "mgrain": 0.5, "tsettle": 0.1, "tinject": 0.02},
                                  ranks=ranks, workdir=workdir, timeout=1800)
    data = np.loadtxt(wd / "cell.dat", comments="#")
    t, inside, fed, removed, seeds, zmax, rmax = data[-1]
    qt = Q * 1e-6 / 60 * t
    err = (inside + removed) / qt - 1
    finite = bool(np.all(np.isfinite(data)))
    kept = bool(np.all(data[:, 4] == data[0, 4]) and data[:, 5].max() < H_CELL and data[:, 6].max() < R_CELL)
    passed = abs(err) <= TOLERANCE and finite and kept
    return {"case": "poppy-seed-quick", "passed": bool(passed), "error": abs(err), "tolerance": TOLERANCE,
            "wall_s": round(wall, 2), "ranks": ranks, "resolution": 5e-4, "resolution_meaning": "dx (m)",
            "flow_rate_ml_min": Q, "t": t, "injected_volume": inside + removed, "fed_volume": fed, "q_t": qt,
            "signed_error": err, "seeds": int(seeds), "seeds_kept": kept, "finite": finite}


CASES = {"poppy-seed-quick": quick}
