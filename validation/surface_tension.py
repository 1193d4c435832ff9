"""Surface tension of the SPH liquid (pair_style sphdem surface_tension, pairwise cohesion:
core/sph/surface_tension.h, docs/theory.md "Surface tension") on free droplets, no gravity.

sph-laplace              resting droplets of three radii (in.droplet, vamp 0, strong viscosity)
                         and a flat periodic layer (in.slab) at the same spacing: the jump of the
                         core pressure across a curved surface, p_drop - p_flat, against
                         2 sigma/R (R from the droplet's volume, N dx^3 = 4/3 pi R^3). The flat
                         layer's core pressure is what the cohesion leaves in the bulk on the
                         particles' arrangement; on the simple cubic lattice it is
                         -(n/6) sum_r r F(r) = LATTICE_BULK sigma/dx (0 in the continuum).
sph-droplet-oscillation  a droplet seeded with the l = 2 mode's potential flow (in.droplet,
                         vamp > 0, weak viscosity): the deformation <z^2> - (<x^2> + <y^2>)/2
                         against Rayleigh's omega^2 = 8 sigma/(rho R^3) and Lamb's decay 5 nu/R^2.

Each prints passed false where the measured error exceeds its tolerance (docs/validation.md,
"Surface tension", holds the measurements and what limits them).
"""
import math

import numpy as np

from common import SCRIPTS, run_liggghts

RHO0, SIGMA, DX = 1000.0, 0.072, 1e-4
LATTICE_BULK = 0.5615      # -(n/6) sum_r r F(r) on the simple cubic lattice, in sigma/dx (r_c = 3 dx)
# Flat layer's core pressure against LATTICE_BULK sigma/dx (mean over the last 40%): measured
# +0.07% (15 ms) and +0.27% (20 ms) while it rings by +-155 Pa; 1% bounds the phase of that ringing.
FLAT_TOLERANCE = 0.01
LAPLACE_RADII, LAPLACE_RADII_FULL = (8, 10, 12), (8, 12, 16)  # in dx
LAPLACE_TOLERANCE = 0.05   # the issue's: 2 sigma/R within 5%
LAPLACE_TEND = 0.02        # s: the start's ringing damped (mu 0.05: l = 2 decays at 5 nu/R^2 >= 170 /s)
OSC_R, OSC_TOLERANCE = 10, 0.05


def _record(path, cols):
    d = np.loadtxt(path, comments="#")
    return [d[:, c] for c in cols]


def _late_mean(t, y, frac=0.4):
    m = t >= t[-1] * (1 - frac)
    return float(np.mean(y[m])), float(np.ptp(y[m]))


def flat_layer(ranks=1, tend=LAPLACE_TEND):
    wd, proc, wall = run_liggghts(SCRIPTS / "surface_tension" / "in.slab", {"tend": tend, "dx": DX, "sigma": SIGMA},
                                  ranks=ranks)
    t, p = _record(wd / "slab.dat", (0, 1))
    mean, spread = _late_mean(t, p)
    return {"p_core": mean, "p_spread": spread, "lattice_prediction": LATTICE_BULK * SIGMA / DX, "wall_s": round(wall, 2)}


def droplet(nr, ranks=1, tend=LAPLACE_TEND, vamp=0.0, mu=0.05, visc="laminar"):
    wd, proc, wall = run_liggghts(SCRIPTS / "surface_tension" / "in.droplet",
                                  {"R": nr * DX, "dx": DX, "sigma": SIGMA, "tend": tend, "vamp": vamp, "mu": mu,
                                   "visc": visc}, ranks=ranks)
    t, p, x2, y2, z2, n = _record(wd / "droplet.dat", (0, 1, 3, 4, 5, 7))
    radius = (3 * n[-1] * DX ** 3 / (4 * math.pi)) ** (1 / 3)
    return {"t": t, "p": p, "x2": x2, "y2": y2, "z2": z2, "radius": radius, "atoms": int(n[-1]), "wall_s": round(wall, 2)}


def laplace_case(ranks=1, full=False):
    flat = flat_layer(ranks)
    runs = []
    for nr in (LAPLACE_RADII_FULL if full else LAPLACE_RADII):
        d = droplet(nr, ranks)
        p, spread = _late_mean(d["t"], d["p"])
        exact = 2 * SIGMA / d["radius"]
        aniso = float(max(d["x2"][-1], d["y2"][-1], d["z2"][-1]) / min(d["x2"][-1], d["y2"][-1], d["z2"][-1]) - 1)
        runs.append({"R_dx": nr, "radius": d["radius"], "atoms": d["atoms"], "p_core": p, "p_spread": spread,
                     "jump": p - flat["p_core"], "exact": exact, "error": (p - flat["p_core"]) / exact - 1,
                     "error_raw": p / exact - 1, "shape_anisotropy": aniso, "wall_s": d["wall_s"]})
    err = max(abs(r["error"]) for r in runs)
    return {"case": "sph-laplace", "passed": bool(err <= LAPLACE_TOLERANCE), "error": err,
            "tolerance": LAPLACE_TOLERANCE, "ranks": ranks, "resolution": runs[-1]["R_dx"],
            "resolution_meaning": "droplet radius in spacings (the largest)",
            "wall_s": round(flat["wall_s"] + sum(r["wall_s"] for r in runs), 2), "flat_layer": flat, "runs": runs}


def oscillation_case(ranks=1, full=False):
    R = OSC_R * DX
    omega0 = math.sqrt(8 * SIGMA / (RHO0 * R ** 3))
    mu = 0.005
    decay_exact = 5 * mu / RHO0 / R ** 2
    vamp = 0.05 * omega0 * R  # pole speed: a 2.5% deformation
    tend = 5 * 2 * math.pi / omega0
    d = droplet(OSC_R, ranks, tend=tend, vamp=vamp, mu=mu, visc="stress")
    t, D = d["t"], d["z2"] - 0.5 * (d["x2"] + d["y2"])
    y = D - np.mean(D[len(D) // 2:])
    cross = [t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i]) for i in range(len(y) - 1) if y[i] * y[i + 1] < 0]
    if len(cross) >= 3:
        period = 2 * float(np.mean(np.diff(cross)))
        omega = 2 * math.pi / period
        err = abs(omega / omega0 - 1)
    else:
        period, omega, err = None, None, float("inf")
    # decay: the envelope of |y| between crossings
    peaks = []
    for a, b in zip(cross[:-1], cross[1:]):
        m = (t >= a) & (t <= b)
        if m.any():
            k = np.argmax(np.abs(y[m]))
            peaks.append((t[m][k], abs(y[m][k])))
    decay = -float(np.polyfit([p[0] for p in peaks], np.log([p[1] for p in peaks]), 1)[0]) if len(peaks) >= 3 else None
    return {"case": "sph-droplet-oscillation", "passed": bool(err <= OSC_TOLERANCE), "error": err,
            "tolerance": OSC_TOLERANCE, "ranks": ranks, "resolution": OSC_R,
            "resolution_meaning": "droplet radius in spacings", "wall_s": d["wall_s"], "omega": omega,
            "omega_rayleigh": omega0, "crossings": len(cross), "decay_rate": decay, "decay_lamb": decay_exact,
            "deformation_start": float(D[0]), "deformation_mean_late": float(np.mean(D[len(D) // 2:])),
            "deformation_amplitude_late": float(np.ptp(D[len(D) // 2:]))}


CASES = {"sph-laplace": laplace_case, "sph-droplet-oscillation": oscillation_case}
