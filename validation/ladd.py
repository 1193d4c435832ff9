"""Resolved grains on the lattice (fix lbm/couple/ladd), lattice units.

ladd-drag-array  fixed sphere in a periodic box driven by a body force: the drag
                 coefficient K = F/((1 - c) 6 pi mu R_h U) (U the superficial velocity) against
                 Sangani & Acrivos (1982) for simple cubic arrays, which extends Hasimoto
                 (1959) and matches Zick & Homsy (1982) to 0.1% up to c = 0.2:
                 1/K = 1 - 1.7601 c^(1/3) + c - 1.5593 c^2 + 3.9799 c^(8/3) - 3.0734 c^(10/3),
                 c = 4/3 pi R_h^3 / L^3. R_h = R + delta(tau), calibrated once (calibrate()).
                 The factor 1/(1 - c): the body force acts on the fluid only, while the array
                 results are for a mean pressure gradient, whose linear part also pushes on
                 the sphere's own volume (G L^3 in total against our g rho V_fluid).
ladd-momentum    moving grains in a periodic box: fluid plus grain momentum conserved.
"""
import math
import re

import numpy as np

from common import SCRIPTS, run_liggghts

THERMO6 = re.compile(r"^\s*(\d+)((?:\s+[-+0-9.eE]+){5,})\s*$")


def k_sangani_acrivos(c):
    return 1.0 / (1 - 1.7601 * c ** (1 / 3) + c - 1.5593 * c ** 2 + 3.9799 * c ** (8 / 3) - 3.0734 * c ** (10 / 3))


def drag_run(L, R, tau, collision="trt", ranks=1, g=1e-6):
    """Steady drag on the sphere under the body force g (in.drag_array's default 1e-6):
    returns (F, U_superficial, fluid mass, wall seconds)."""
    nu = (tau - 0.5) / 3
    nsteps = int(round(1.5 * L * L / nu))  # slowest mode decays by exp(-1.5 (2 pi)^2) ~ 1e-26
    _, proc, wall = run_liggghts(SCRIPTS / "lb_ladd/in.drag_array",
                                 {"L": L, "R": R, "tau": tau, "collision": collision, "nsteps": nsteps, "g": g},
                                 ranks=ranks)
    rows = [m.group(2).split() for line in proc.stdout.splitlines() if (m := THERMO6.match(line))]
    mass, momentum, fx = (float(v) for v in rows[-1][:3])
    return fx, momentum / L ** 3, mass, wall


def drag_coefficient(L, F, U, tau, rh):
    """K from the measured force, with the pressure-gradient equivalence factor 1/(1 - c)."""
    mu = (tau - 0.5) / 3
    c = 4 / 3 * math.pi * rh ** 3 / L ** 3
    return F / ((1 - c) * 6 * math.pi * mu * rh * U)


def hydrodynamic_radius(L, F, U, tau):
    """R_h for which the measured drag equals Sangani & Acrivos (bisection)."""
    mu = (tau - 0.5) / 3
    f = lambda rh: drag_coefficient(L, F, U, tau, rh) - k_sangani_acrivos(4 / 3 * math.pi * rh ** 3 / L ** 3)
    lo, hi = 0.5 * L / 8, 0.45 * L
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if (f(lo) > 0) == (f(mid) > 0):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# Calibration (calibrate(), R = 4, L = 24, TRT, Lambda = 3/16): delta = R_h - R at tau.
CALIBRATION_TAU = (0.7, 1.0, 1.5, 2.0)


def calibrate(collision="trt"):
    rows = []
    for tau in CALIBRATION_TAU:
        F, U, _, _ = drag_run(24, 4, tau, collision)
        rows.append((tau, hydrodynamic_radius(24, F, U, tau) - 4.0))
    return rows


# TRT with Lambda = 3/16 places the bounce-back surface independently of the viscosity,
# so delta is a constant: calibrate() gives 0.0633, 0.0631, 0.0631, 0.0631 at tau = 0.7,
# 1.0, 1.5, 2.0. BGK's surface moves with tau (0.172, 0.033, -0.196, -0.432 at the same
# tau): its calibration is the quadratic through those points.
# (the same numbers are compiled in: src/core/lb/ladd.h, hydrodynamic_radius_shift)
DELTA_TRT = 0.0631
BGK_CALIBRATION = ((0.7, 0.1723), (1.0, 0.0330), (1.5, -0.1955), (2.0, -0.4321))


def delta(tau, collision="trt"):
    if collision == "trt":
        return DELTA_TRT
    t, d = zip(*BGK_CALIBRATION)
    return float(np.polyval(np.polyfit(t, d, 2), tau))


def lambda_squeeze(h, a):
    """Exact Stokes resistance of two equal spheres approaching each other (gap h, radius
    a): F = 6 pi mu a V lambda on each, V each sphere's speed. By symmetry the mid-plane
    is a free-slip plane; lambda is Brenner's (1961) series for a sphere approaching a
    free surface at distance a + h/2 (-> a/(2h) + (9/40) ln(a/h) + ... as h -> 0)."""
    alpha = math.acosh(1 + h / (2 * a))
    s = 0.0
    for n in range(1, 4000):
        x = (2 * n + 1) * alpha
        if x > 600:
            break
        k = n * (n + 1) / ((2 * n - 1) * (2 * n + 3))
        num = 4 * math.cosh((n + 0.5) * alpha) ** 2 + (2 * n + 1) ** 2 * math.sinh(alpha) ** 2
        den = 2 * math.sinh(x) - (2 * n + 1) * math.sinh(2 * alpha)
        t = k * (num / den - 1)
        s += t
        if abs(t) < 1e-15 * abs(s):
            break
    return 4 / 3 * math.sinh(alpha) * s


# The lattice's resolved part of the squeeze force jumps as nodes in the gap are covered
# one by one while the gap shrinks by sub-lattice amounts; measured over gaps 2 dx to
# 0.4 dx: within 5.3% at R = 6, 9.9% at R = 8 (without the correction: 30-50% low).
LUBRICATION_TOLERANCE = 0.10


def lubrication(ranks=1, R=6, L=48, speed=2e-3, tau=1.0):
    """Two spheres approach at fixed speed (in.lubrication): the total force on each
    (lattice + lubrication) against lambda_squeeze over gaps 2 dx to 0.4 dx (0.07 R)."""
    wd, _, wall = run_liggghts(SCRIPTS / "lb_ladd/in.lubrication",
                               {"L": L, "R": R, "gap0": 8, "gapend": 0.3, "speed": speed, "tau": tau}, ranks=ranks)
    d = np.loadtxt(wd / "lubrication.dat", comments="#")
    gap, f1 = d[:, 0], d[:, 1]
    mu, ah = (tau - 0.5) / 3, R + delta(tau)
    rows = []
    for g in (2.0, 1.5, 1.2, 1.0, 0.8, 0.6, 0.5, 0.4):
        i = int(np.argmin(np.abs(gap - g)))
        h = gap[i] - 2 * (ah - R)
        exact = 6 * math.pi * mu * ah * speed * lambda_squeeze(h, ah)
        rows.append({"gap": float(gap[i]), "force": float(-f1[i]), "exact": exact, "error": float(-f1[i] / exact - 1)})
    err = max(abs(r["error"]) for r in rows)
    return {"case": "ladd-lubrication", "passed": bool(err <= LUBRICATION_TOLERANCE), "error": err,
            "tolerance": LUBRICATION_TOLERANCE, "wall_s": round(wall, 2), "ranks": ranks, "resolution": R,
            "gaps": rows}


# Per-case tolerances (here and for torque and settling below): the measured error (TRT,
# R_h = R + 0.0631; docs/validation.md, "Resolved grains") plus a margin of 0.25 percentage
# points, rounded up to 0.05. The errors are the lattice's, deterministic: a rerun repeats them
# to round-off, and the calibration's last digit (delta 0.0631 +- 0.0002) moves K by under
# 0.02%, so the margin is what a real change to the drag must exceed to be caught.
# (R, L, tau, tolerance): solid fractions 0.004 to 0.21, radius 4 to 8 (quick: the first three)
DRAG_CASES_QUICK = ((4, 16, 1.0, 0.003),    # measured +0.04%
                    (6, 18, 1.0, 0.0055),   # -0.26%
                    (8, 24, 1.5, 0.0205))   # +1.78%
DRAG_CASES_FULL = DRAG_CASES_QUICK + ((4, 64, 1.0, 0.0045),   # +0.17% (at the body force below)
                                      (4, 40, 1.0, 0.003),    # +0.05%
                                      (6, 30, 0.8, 0.0055),   # -0.30%
                                      (8, 32, 1.0, 0.0135),   # +1.07%
                                      (8, 22, 1.0, 0.028),    # +2.51%
                                      # c = 0.19: a gap of 4.9 nodes between the sphere's images,
                                      # the densest array here and the largest error
                                      (6, 17, 1.0, 0.033))    # -3.03%
DRAG_TOLERANCE = max(t for *_, t in DRAG_CASES_FULL)  # the loosest row: the full set's bound
# Stokes flow: the body force 1e-6 drives U ~ g L^3/(6 pi mu R_h K), so the Reynolds number
# 2 R_h U/nu grows as L^3; it is 0.005 or less in the quick cases and 0.18 at L = 40, but 0.81
# at L = 64, where the measured K is +1.10% (inertia). L = 64 runs at g (40/64)^3, Re 0.18.
DRAG_BODY_FORCE = {(4, 64): 1e-6 * (40 / 64) ** 3}


def drag_array(ranks=1, full=False, collision="trt"):
    """K against Sangani & Acrivos, each case within its own tolerance (TRT; BGK's calibration
    is a fit, so BGK is held to the loosest row's)."""
    rows, wall = [], 0.0
    for R, L, tau, tol in (DRAG_CASES_FULL if full else DRAG_CASES_QUICK):
        F, U, _, w = drag_run(L, R, tau, collision, ranks, g=DRAG_BODY_FORCE.get((R, L), 1e-6))
        rh = R + delta(tau, collision)
        c = 4 / 3 * math.pi * rh ** 3 / L ** 3
        K, Ke = drag_coefficient(L, F, U, tau, rh), k_sangani_acrivos(c)
        tol = tol if collision == "trt" else DRAG_TOLERANCE
        rows.append({"R": R, "L": L, "tau": tau, "c": c, "K": K, "K_expected": Ke, "error": K / Ke - 1,
                     "tolerance": tol})
        wall += w
    err = max(abs(r["error"]) for r in rows)
    return {"case": "ladd-drag-array", "passed": all(abs(r["error"]) <= r["tolerance"] for r in rows), "error": err,
            "tolerance": max(r["tolerance"] for r in rows), "wall_s": round(wall, 2), "ranks": ranks,
            "resolution": sorted({r["R"] for r in rows}), "collision": collision, "delta": delta(1.0, collision),
            "cases": rows}


def momentum(ranks=1):
    """Fluid plus grain momentum over 2000 steps of four moving grains (in.momentum)."""
    _, proc, wall = run_liggghts(SCRIPTS / "lb_ladd/in.momentum", {}, ranks=ranks)
    rows = [m.group(2).split() for line in proc.stdout.splitlines() if (m := THERMO6.match(line))]
    p = np.array([[float(v) for v in r[1:4]] for r in rows])
    scale = np.abs(p[0]).max()
    drift = float(np.abs(p - p[0]).max() / scale)
    masses = [float(r[0]) for r in rows[1:]]
    return {"case": "ladd-momentum", "passed": bool(drift < 1e-12), "error": drift, "tolerance": 1e-12,
            "wall_s": round(wall, 2), "ranks": ranks, "resolution": 4,
            "fluid_mass_range_after_covering": [min(masses), max(masses)]}


CASES = {"ladd-drag-array": drag_array, "ladd-momentum": momentum, "ladd-lubrication": lubrication}


# (R, L, tolerance), tolerances as for the drag (measured + 0.25 points): quick, the
# calibration configuration (R = 4, L = 24); the full set adds R = 6 and 8
TORQUE_CASES_QUICK = ((4, 24, 0.004),)      # measured +0.13%
TORQUE_CASES_FULL = TORQUE_CASES_QUICK + ((6, 32, 0.0065),   # -0.38%
                                          (8, 32, 0.0175),   # +1.49%
                                          (8, 48, 0.0165))   # +1.40%
TORQUE_TOLERANCE = max(t for *_, t in TORQUE_CASES_FULL)


def torque(ranks=1, full=False, tau=1.0, omega=1e-3):
    """Rotating sphere held at the centre of a periodic box (in.torque): torque against
    8 pi mu R_h^3 Omega / (1 - c). The factor 1/(1 - c): the velocity is periodic, so the
    mean vorticity over the box is zero and the fluid counter-rotates by 2 Omega c/(1 - c)
    on average; the sphere turns at Omega/(1 - c) relative to it (leading order in c)."""
    rows, wall = [], 0.0
    for R, L, tol in (TORQUE_CASES_FULL if full else TORQUE_CASES_QUICK):
        _, proc, w = run_liggghts(SCRIPTS / "lb_ladd/in.torque", {"L": L, "R": R, "tau": tau, "omega": omega},
                                  ranks=ranks)
        last = [l.split() for l in proc.stdout.splitlines() if re.match(r"^\s*\d+\s+[-+0-9.eE]+\s", l)][-1]
        tz = float(last[3])
        rh = R + delta(tau)
        c = 4 / 3 * math.pi * rh ** 3 / L ** 3
        mu = (tau - 0.5) / 3
        exact = -8 * math.pi * mu * rh ** 3 * omega / (1 - c)
        rows.append({"R": R, "L": L, "c": c, "torque": tz, "exact": exact, "error": tz / exact - 1,
                     "tolerance": tol})
        wall += w
    err = max(abs(r["error"]) for r in rows)
    return {"case": "ladd-torque", "passed": all(abs(r["error"]) <= r["tolerance"] for r in rows), "error": err,
            "tolerance": max(r["tolerance"] for r in rows), "wall_s": round(wall, 2), "ranks": ranks,
            "resolution": sorted({r["R"] for r in rows}), "cases": rows}


CASES["ladd-torque"] = torque


# Terminal slip in the periodic box (measured + 0.25 points, rounded up to 0.05): +0.21% at
# R = 5, L = 32 (rho_p/rho_f 2, explicit); at R = 4, L = 24 with `implicit yes` +0.21% (0.5)
# and -0.73% (0.1). The default is the heavy grain's; the light ones pass their own.
SETTLING_TOLERANCE = 0.005


def settling(ranks=1, R=5, L=32, F0=0.02, rhop=2.0, tau=1.0, implicit=False, tolerance=SETTLING_TOLERANCE):
    """A sphere settling through a periodic box under a constant force, the fluid carrying
    the opposite force (in.settling). In the sphere's frame this is the fixed periodic
    array: F0 = (1 - c) 6 pi mu R_h K(c) U_s with U_s = M_f (u_f - U_p)/L^3, the
    superficial slip. Predicts the slip, hence the terminal velocity, from Sangani &
    Acrivos; the moving grain covers and uncovers nodes all along."""
    _, proc, wall = run_liggghts(SCRIPTS / "lb_ladd/in.settling",
                                 {"L": L, "R": R, "F0": F0, "rhop": rhop, "tau": tau,
                                  "implicit": "yes" if implicit else "no"}, ranks=ranks)
    rows = [l.split() for l in proc.stdout.splitlines() if re.match(r"^\s*\d+\s+[-+0-9.eE]+\s+[-+0-9.eE]+\s", l)]
    last = np.array([[float(v) for v in r[1:5]] for r in rows[-4:]])  # vz, fluid pz, F_hz, fluid mass
    up = last[:, 0].mean()
    uf = (last[:, 1] / last[:, 3]).mean()
    mf = last[:, 3].mean()
    rh = R + delta(tau)
    c = 4 / 3 * math.pi * rh ** 3 / L ** 3
    mu = (tau - 0.5) / 3
    slip_exact = F0 * L ** 3 / (mf * (1 - c) * 6 * math.pi * mu * rh * k_sangani_acrivos(c))
    slip = uf - up
    err = slip / slip_exact - 1
    return {"case": "ladd-settling", "passed": bool(abs(err) <= tolerance), "error": abs(err),
            "tolerance": tolerance, "wall_s": round(wall, 2), "ranks": ranks, "resolution": R,
            "c": c, "terminal_velocity": up, "slip": slip, "slip_expected": slip_exact, "signed_error": err,
            "rho_ratio": rhop, "implicit": implicit}


CASES["ladd-settling-periodic"] = settling


def k_tube_axis(lam):
    """Wall correction of a sphere moving along the axis of a long tube with the fluid at rest
    far away (Bohlin 1960; Happel & Brenner eq. 7-4.28), good to lam ~ 0.6."""
    return 1.0 / (1 - 2.10444 * lam + 2.08877 * lam ** 3 - 0.94813 * lam ** 5 - 1.372 * lam ** 6
                  + 3.87 * lam ** 8 - 4.19 * lam ** 10)


def tube_radius(Rc, tau, ranks=1):
    """Hydrodynamic radius of the staircased tube of in.settling_tube, from Poiseuille flow:
    Q = pi g Rc^4/(8 nu), Q = total momentum / length (lattice density 1)."""
    g, H = 1e-6, 4
    nu = (tau - 0.5) / 3
    _, proc, _ = run_liggghts(SCRIPTS / "lb_ladd/in.settling_tube",
                              {"poiseuille": 1, "Rc": Rc, "H": H, "tau": tau, "g": g,
                               "nsteps": round(4 * Rc * Rc / nu)}, ranks=ranks)
    rows = [l.split() for l in proc.stdout.splitlines() if re.match(r"^\s*\d+\s+[-+0-9.eE]+\s+[-+0-9.eE]+\s*$", l)]
    q = float(rows[-1][2]) / H
    return (8 * nu * q / (math.pi * g)) ** 0.25


# The tube of the validation run (full) and of the test suite (quick): the quick tube is the
# full one scaled by 2/3 around the same sphere (H/Rc = 4 still), so lambda rises from 0.17
# to 0.25, inside Bohlin's range (0.6), at a seventh of the cost; F0 doubles so that the
# sphere still travels over two spacings (Re 0.04, still Stokes flow).
# Tolerance: the measured error plus 0.25 points (as for the drag): +0.17% in the full tube
# and +0.23% in the quick one, the same for rho_p/rho_f = 2 (explicit) and 0.5 (implicit).
TUBE_FULL = {"Rc": 24, "H": 96, "F0": 0.04, "tolerance": 0.0045}
TUBE_QUICK = {"Rc": 16, "H": 64, "F0": 0.08, "tolerance": 0.005}


def settling_tube(ranks=2, R=4, rhop=2.0, tau=1.5, implicit=False, full=True):
    """ladd-settling: a sphere settling along the axis of a closed tube (in.settling_tube).
    Terminal velocity U = F0/(6 pi mu R_h K(lam)), lam = R_h/Rc_h, against the displacement
    rate over the last three quarters of the run (the velocity itself flickers by about 1%
    as nodes are covered and uncovered). Rc_h is the tube's own hydrodynamic radius.
    The tube (Rc, H) and the force F0: TUBE_FULL, or TUBE_QUICK with full=False."""
    tube = TUBE_FULL if full else TUBE_QUICK
    Rc, H, F0 = tube["Rc"], tube["H"], tube["F0"]
    rc = tube_radius(Rc, tau)
    _, proc, wall = run_liggghts(SCRIPTS / "lb_ladd/in.settling_tube",
                                 {"R": R, "Rc": Rc, "H": H, "F0": F0, "rhop": rhop, "tau": tau,
                                  "implicit": "yes" if implicit else "no"}, ranks=ranks)
    rows = np.array([[float(v) for v in l.split()[:5]] for l in proc.stdout.splitlines()
                     if re.match(r"^\s*\d+\s+[-+0-9.eE]+\s+[-+0-9.eE]+\s+[-+0-9.eE]+\s+[-+0-9.eE]+\s*$", l)])
    start = rows[np.searchsorted(rows[:, 0], rows[-1, 0] / 4)]
    u = -(rows[-1, 2] - start[2]) / (rows[-1, 0] - start[0])
    rh = R + delta(tau)
    lam = rh / rc
    mu = (tau - 0.5) / 3
    u_exact = F0 / (6 * math.pi * mu * rh * k_tube_axis(lam))
    err = u / u_exact - 1
    return {"case": "ladd-settling", "passed": bool(abs(err) <= tube["tolerance"]), "error": abs(err),
            "tolerance": tube["tolerance"], "wall_s": round(wall, 2), "ranks": ranks, "resolution": R,
            "tube_radius": rc, "lambda": lam, "wall_factor": k_tube_axis(lam), "terminal_velocity": u,
            "terminal_velocity_expected": u_exact, "signed_error": err,
            "reynolds": 2 * rh * u / mu, "travel": start[2] - rows[-1, 2], "rho_ratio": rhop, "implicit": implicit}


CASES["ladd-settling"] = settling_tube
