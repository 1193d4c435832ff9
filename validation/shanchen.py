"""Shan-Chen components on the lattice (fix lbm/fluid component ... shanchen ...), in
lattice units (dx = dt = rho = 1).

sc-flat     a flat layer of A in B: the coexisting bulk densities and the surface tension
            from the pressure tensor across the interfaces (mechanical definition).
sc-laplace  static droplets of several radii for several G: the pressure jump against 1/R
            (Laplace, dp = 2 sigma / R), a linear fit and its residual, sigma(G) next to the
            flat interface's, and the largest spurious velocity around the droplets.
sc-mass     each component's mass over 10^4 steps with walls, a moving wall, an obstacle
            and a body force: conserved to round-off.

Pressure of the two-component fluid (docs/theory.md): p = c_s^2 (rho_A + rho_B) +
c_s^2 G psi_A psi_B, psi = 1 - exp(-rho). The flat interface's tension, from the lattice
pressure tensor of the w_i-weighted force (derived in docs/theory.md):
sigma = -(G/9) sum_z (psi_A(z+1) - psi_A(z)) (psi_B(z+1) - psi_B(z)) per interface.
"""
import math
import re

import numpy as np

from common import SCRIPTS, run_liggghts
from lb import last_pvti

CS2 = 1.0 / 3.0


def psi(rho):
    return 1.0 - np.exp(-rho)


def pressure(fields, G):
    """Bulk pressure of the two-component fluid at every node (lattice units)."""
    a, b = fields["density_A"], fields["density_B"]
    return CS2 * (a + b) + CS2 * G * psi(a) * psi(b)


def flat(G=5.0, n=64, nsteps=6000, ranks=1, **extra):
    """Bulk densities of both phases and sigma from the pressure tensor (one interface)."""
    wd, proc, wall = run_liggghts(SCRIPTS / "lb_shanchen/in.flat", dict({"G": G, "n": n, "nsteps": nsteps}, **extra),
                                  ranks=ranks)
    f = last_pvti(wd, "flat")
    a, b = f["density_A"][:, 0, 0], f["density_B"][:, 0, 0]
    pa, pb = psi(a), psi(b)
    # two interfaces in the period: the sum over it is twice one interface's tension
    sigma = -(G / 9.0) * float(np.sum((np.roll(pa, -1) - pa) * (np.roll(pb, -1) - pb))) / 2.0
    centre, edge = n // 2, 0
    return {"G": G, "rho_A_major": float(a[centre]), "rho_B_minor": float(b[centre]),
            "rho_B_major": float(b[edge]), "rho_A_minor": float(a[edge]), "sigma": sigma,
            "symmetry": float(abs(a[centre] - b[edge]) + abs(b[centre] - a[edge])), "wall_s": wall,
            "profile_A": a, "profile_B": b}


def droplet(G=5.0, R=10, n=None, nsteps=3000, ranks=1, **extra):
    """Pressure jump of a droplet of A in B and its equimolar radius."""
    n = n or int(2 * R + 14)
    wd, proc, wall = run_liggghts(SCRIPTS / "lb_shanchen/in.droplet",
                                  dict({"G": G, "R": R, "n": n, "nsteps": nsteps}, **extra), ranks=ranks)
    f = last_pvti(wd, "droplet")
    z, y, x = np.meshgrid(*(np.arange(n) + 0.5,) * 3, indexing="ij")
    r = np.sqrt((x - n / 2) ** 2 + (y - n / 2) ** 2 + (z - n / 2) ** 2)
    p = pressure(f, G)
    inside, outside = r < 0.5 * R, r > R + 6
    a = f["density_A"]
    a_in, a_out = float(a[inside].mean()), float(a[outside].mean())
    volume = float(np.sum((a - a_out) / (a_in - a_out)))
    radius = (3 * volume / (4 * math.pi)) ** (1 / 3)
    speed = np.linalg.norm(f["velocity"], axis=-1)
    return {"G": G, "R0": R, "n": n, "R": radius, "dp": float(p[inside].mean() - p[outside].mean()),
            "u_max": float(speed.max()), "rho_A_in": a_in, "rho_A_out": a_out, "wall_s": wall,
            "nsteps": nsteps}


# G values: below about 5 the minority phase holds so much of the other component that
# droplets of R = 8 dissolve (G = 5: the R = 8 droplet is gone after 3000 steps); above
# about 7.5 the minority density is driven below zero (the guard stops G = 8 at step 100).
# The quick set (make test) runs the four radii at G = 6 and the flat interfaces of all
# three; the full set (make validate) every radius at every G.
QUICK = {"G": (5.5, 6.0, 6.5), "laplace_G": (6.0,), "R": (8, 10, 12, 14), "nsteps": 3000}
FULL = {"G": (5.5, 6.0, 6.5), "laplace_G": (5.5, 6.0, 6.5), "R": (8, 12, 16, 20, 24), "nsteps": 6000}
RESIDUAL_TOLERANCE = 0.02   # relative RMS of the linear fit dp = 2 sigma / R + c (the bound)
# Laplace's sigma against the flat interface's pressure-tensor sigma: two independent
# measurements of one number; they differ by the droplets' curvature corrections (Tolman
# length over R) and their finite relaxation. Measured at G = 6: -1.4% (R 8 to 14, fit with
# an intercept; the fit residual 0.33%).
AGREEMENT_TOLERANCE = 0.02


def laplace(ranks=1, full=False):
    plan = FULL if full else QUICK
    rows, wall = {}, 0.0
    passed = True
    worst = 0.0
    for G in plan["G"]:
        fl = flat(G, ranks=ranks)
        wall += fl["wall_s"]
        rows[str(G)] = {"sigma_flat": fl["sigma"], "rho_major": fl["rho_A_major"], "rho_minor": fl["rho_B_minor"]}
        if G not in plan["laplace_G"]:
            continue
        drops = [droplet(G, R, nsteps=plan["nsteps"], ranks=ranks) for R in plan["R"]]
        inv = np.array([1 / d["R"] for d in drops])
        dp = np.array([d["dp"] for d in drops])
        slope, intercept = np.polyfit(inv, dp, 1)
        residual = float(np.sqrt(np.mean((dp - (slope * inv + intercept)) ** 2)) / np.mean(np.abs(dp)))
        sigma = slope / 2
        agreement = float(sigma / fl["sigma"] - 1)
        rows[str(G)].update({"sigma_laplace": float(sigma), "intercept": float(intercept), "residual": residual,
                             "sigma_laplace_over_flat_minus_1": agreement,
                             "u_spurious_max": max(d["u_max"] for d in drops),
                             "radii": [round(d["R"], 3) for d in drops], "dp": [float(v) for v in dp],
                             "wall_s": [round(d["wall_s"], 2) for d in drops]})
        wall += sum(d["wall_s"] for d in drops)
        worst = max(worst, residual)
        passed = passed and residual < RESIDUAL_TOLERANCE and abs(agreement) < AGREEMENT_TOLERANCE
    return {"case": "sc-laplace", "passed": bool(passed), "error": worst, "tolerance": RESIDUAL_TOLERANCE,
            "wall_s": round(wall, 2), "ranks": ranks, "resolution": list(plan["R"]), "by_G": rows}


THERMO = re.compile(r"^\s*(\d+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s*$")
MASS_TOLERANCE = 1e-12  # relative: round-off of the mass sums over 10^4 steps (lb-mass's bound)


def mass(ranks=1):
    wd, proc, wall = run_liggghts(SCRIPTS / "lb_shanchen/in.mass", ranks=ranks)
    rows = [[float(v) for v in m.groups()] for line in proc.stdout.splitlines() if (m := THERMO.match(line))]
    a = [r[3] for r in rows]
    b = [r[4] for r in rows]
    drift = max(max(abs(v / a[0] - 1) for v in a), max(abs(v / b[0] - 1) for v in b))
    return {"case": "sc-mass", "passed": bool(drift < MASS_TOLERANCE), "error": drift, "tolerance": MASS_TOLERANCE,
            "wall_s": round(wall, 2), "ranks": ranks, "resolution": [16, 12, 20], "steps": int(rows[-1][0]),
            "samples": len(rows)}


CASES = {"sc-laplace": laplace, "sc-mass": mass}
