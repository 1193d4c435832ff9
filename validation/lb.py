"""Lattice Boltzmann validation cases (issue: fix lbm/fluid), all in lattice units.

lb-poiseuille  force-driven channel: BGK converges at second order; TRT with the magic
               parameter 3/16 is exact for the parabola at any resolution.
lb-couette     moving-wall channel: the linear profile is exact.
lb-taylor-green decay rate of the 2D Taylor-Green vortex gives back the viscosity.
lb-mass        10^4 steps with walls, a moving wall, a body force and an obstacle.
"""
import glob
import re

import numpy as np

from common import SCRIPTS, run_liggghts


def read_vti(path):
    """Cell fields of one ASCII .vti piece as arrays indexed [z, y, x(, component)]."""
    text = open(path).read()
    ext = [int(v) for v in re.search(r'WholeExtent="([^"]+)"', text).group(1).split()]
    n = [ext[1] - ext[0], ext[3] - ext[2], ext[5] - ext[4]]
    fields = {}
    for m in re.finditer(r'<DataArray[^>]*Name="(\w+)" NumberOfComponents="(\d)"[^>]*>(.*?)</DataArray>', text, re.S):
        a = np.array(m.group(3).split(), dtype=float)
        c = int(m.group(2))
        fields[m.group(1)] = a.reshape(n[2], n[1], n[0], c) if c > 1 else a.reshape(n[2], n[1], n[0])
    return ext, fields


def read_pvti(path):
    """Assemble the pieces of a .pvti into whole fields."""
    text = open(path).read()
    whole = [int(v) for v in re.search(r'WholeExtent="([^"]+)"', text).group(1).split()]
    n = [whole[1] - whole[0], whole[3] - whole[2], whole[5] - whole[4]]
    out = {}
    folder = path.rsplit("/", 1)[0] if "/" in path else "."
    for src in re.findall(r'Source="([^"]+)"', text):
        ext, fields = read_vti(f"{folder}/{src}")
        for name, arr in fields.items():
            if name not in out:
                out[name] = np.zeros((n[2], n[1], n[0]) + arr.shape[3:])
            out[name][ext[4]:ext[5], ext[2]:ext[3], ext[0]:ext[1]] = arr
    return out


def last_pvti(workdir, prefix):
    files = sorted(glob.glob(str(workdir / f"{prefix}_*.pvti")), key=lambda p: int(re.findall(r"_(\d+)\.pvti", p)[0]))
    return read_pvti(files[-1])


def channel_error(kind, nz, tau, collision, ranks=1):
    script = SCRIPTS / ("lb_channel/in.channel" if kind == "poiseuille" else "lb_couette/in.couette")
    wd, _, wall = run_liggghts(script, {"nz": nz, "tau": tau, "collision": collision}, ranks=ranks)
    u = last_pvti(wd, "channel" if kind == "poiseuille" else "couette")["velocity"][:, 0, 0, 0]
    z = np.arange(nz) + 0.5
    if kind == "poiseuille":
        nu = (tau - 0.5) / 3
        g = 8 * nu * 0.01 / nz ** 2
        exact = g / (2 * nu) * z * (nz - z)
    else:
        exact = 0.01 * z / nz
    return float(np.sqrt(np.sum((u - exact) ** 2) / np.sum(exact ** 2))), wall


# TRT with Lambda = 3/16 puts the halfway bounce-back wall exactly where the parabola needs it
# (docs/theory.md: the wall error O((tau - 1/2)^2) of BGK vanishes), so Poiseuille flow is exact
# but for round-off and what is left of the start-up transient: measured L2 errors 1.2e-13,
# 1.1e-13, 3.9e-14 at (nz, tau) = (8, 0.6), (16, 0.8), (32, 1.7). 1e-12 (a margin of 8).
POISEUILLE_TRT_TOLERANCE = 1e-12
# Couette (a linear profile) is exact for all three operators: measured 2.3e-15 (BGK, nz 8),
# 5.5e-13 (TRT, 16), 2.0e-13 (regularized, 32). 5e-12 (a margin of 9).
COUETTE_TOLERANCE = 5e-12


def poiseuille(ranks=1):
    res = [channel_error("poiseuille", nz, 0.8, "bgk", ranks) for nz in (8, 16, 32)]
    errs = [e for e, _ in res]
    order = float(-np.polyfit(np.log([8, 16, 32]), np.log(errs), 1)[0])
    trt = [channel_error("poiseuille", nz, tau, "trt", ranks)[0] for nz, tau in ((8, 0.6), (16, 0.8), (32, 1.7))]
    passed = bool(1.8 <= order <= 2.2 and max(trt) < POISEUILLE_TRT_TOLERANCE)
    return {"case": "lb-poiseuille", "passed": passed, "error": max(trt), "tolerance": POISEUILLE_TRT_TOLERANCE,
            "wall_s": round(sum(w for _, w in res), 2), "ranks": ranks, "resolution": [8, 16, 32],
            "bgk_l2_errors": errs, "bgk_order": order, "bgk_order_band": [1.8, 2.2], "trt_errors": trt}


def couette(ranks=1):
    out = [channel_error("couette", nz, tau, c, ranks) for nz, tau, c in ((8, 0.8, "bgk"), (16, 0.6, "trt"), (32, 1.2, "regularized"))]
    err = max(e for e, _ in out)
    return {"case": "lb-couette", "passed": bool(err < COUETTE_TOLERANCE), "error": err, "tolerance": COUETTE_TOLERANCE,
            "wall_s": round(sum(w for _, w in out), 2), "ranks": ranks, "resolution": [8, 16, 32],
            "errors_bgk_trt_regularized": [e for e, _ in out]}


def taylor_green_viscosity(n, tau=0.8, collision="bgk", ranks=1, **extra):
    wd, _, wall = run_liggghts(SCRIPTS / "lb_taylor_green/in.taylor_green",
                               dict({"n": n, "tau": tau, "collision": collision}, **extra), ranks=ranks)
    d = np.loadtxt(wd / "tg_decay.dat", comments="#")
    k = 2 * np.pi / n
    rate = -np.polyfit(d[:, 0], np.log(d[:, 1]), 1)[0]  # amplitude decays as exp(-2 nu k^2 t)
    nu = (tau - 0.5) / 3
    return abs(rate / (2 * k * k) / nu - 1), wall


def taylor_green(ranks=1):
    out = {n: taylor_green_viscosity(n, ranks=ranks) for n in (16, 32, 64)}
    e32 = out[32][0]
    converges = bool(out[16][0] > out[32][0] > out[64][0])
    return {"case": "lb-taylor-green", "passed": bool(e32 < 0.01 and converges), "error": e32, "tolerance": 0.01,
            "wall_s": round(sum(w for _, w in out.values()), 2), "ranks": ranks, "resolution": 32,
            "viscosity_errors": {str(n): e for n, (e, _) in out.items()}, "converges": converges}


def stability(ranks=1):
    """Hard case: Taylor-Green at tau = 0.502 (nu = 6.7e-4, Re = U L/nu = 2400) and
    U = 0.1 (Mach 0.17) on 16^3 nodes. TRT goes unstable here (the guard must report it,
    test_lb.py); the regularized operator must stay stable and give the viscosity to within
    Ma^2 = 3 U^2 = 3%, the size of the second-order equilibrium's O(u^3) error in the momentum
    flux (measured: the error follows Ma^2 closely, 2.0% at U = 0.08, 4.2% at U = 0.12)."""
    u0 = 0.1
    tol = 3 * u0 * u0
    err, wall = taylor_green_viscosity(16, tau=0.502, collision="regularized", ranks=ranks, nzb=16, u0=u0, nsteps=3000)
    return {"case": "lb-stability", "passed": bool(err < tol), "error": float(err), "tolerance": tol,
            "wall_s": round(wall, 2), "ranks": ranks, "resolution": 16, "tau": 0.502, "mach": u0 / (1 / 3) ** 0.5,
            "collision": "regularized"}


THERMO = re.compile(r"^\s*(\d+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s*$")


def mass(ranks=1, collision="trt"):
    wd, proc, wall = run_liggghts(SCRIPTS / "lb_mass/in.mass", {"collision": collision}, ranks=ranks)
    masses = [float(m.group(2)) for line in proc.stdout.splitlines() if (m := THERMO.match(line))]
    drift = max(abs(m / masses[0] - 1) for m in masses)
    return {"case": "lb-mass", "passed": bool(drift < 1e-12), "error": drift, "tolerance": 1e-12, "wall_s": round(wall, 2),
            "ranks": ranks, "resolution": [12, 8, 16], "steps": 10000, "samples": len(masses)}


CASES = {"lb-poiseuille": poiseuille, "lb-couette": couette, "lb-taylor-green": taylor_green, "lb-mass": mass,
         "lb-stability": stability}
