"""SPH laminar viscosity (pair_style sphdem viscosity laminar, Morris, Fox & Zhu 1997) against
exact solutions, with no grains, no gravity normal to the flow and no free surface.

sph-shear-wave  a shear wave u_x = U sin(kz) in a fully periodic box (in.shear_wave): the layers
                slide past each other, no pressure acts, and the wave decays at nu k^2. The
                discrete decay rate on the simple cubic lattice is known in closed form (the
                Morris operator's Fourier symbol, `morris_symbol`): it differs from nu k^2 by
                the regularisation eta^2 = 0.01 h^2 (-0.94% at any resolution, h = 1.5 dx) and
                by the finite k h (second order); the explicit kick adds + nu k^2 dt/2.
sph-poiseuille  plane Poiseuille flow between two walls of fixed boundary particles (in.poiseuille),
                driven by a body force along x: the steady profile is a parabola of curvature
                -g/(2 nu), with its no-slip planes where the boundary particles put them. The
                fit gives the curvature (the viscosity) and the effective wall position.

Quick (make test): the shear wave at 24 and 32 particles per wavelength, Poiseuille at 10 and
20 layers across the channel. `--full`: 16 ... 64 per wavelength and 10, 20, 40 layers.
"""
import math
import re

import numpy as np

from common import SCRIPTS, run_liggghts

RHO0 = 1000.0
HFACTOR = 1.5        # h = 1.5 dx (fix sphdem/fluid's default)
ETA2 = 0.01          # Morris's regularisation, eta^2 = 0.01 h^2 (pair_sphdem.cpp)

# Shear wave (in.shear_wave defaults)
WAVE_L, WAVE_MU, WAVE_C = 2e-3, 0.01, 1.0
WAVE_QUICK, WAVE_FULL = (24, 32), (16, 24, 32, 48, 64)
# Measured (Wendland, 1 rank; fitted rate / nu k^2 - 1): nz 16: -3.00%, 24: -1.80%, 32: -1.39%,
# 48: -1.11%, 64: -1.02%; each within 0.01% of morris_symbol's prediction with the kick's
# + nu k^2 dt/2. The limit is -0.94% (eta). Tolerance 2.5% from 24 per wavelength on (k h <= 0.39):
# the coarsest quick run's 1.8% and margin; 16 per wavelength (k h = 0.59, 3.0%) is reported only.
WAVE_TOLERANCE = 0.025
WAVE_PREDICTION_TOLERANCE = 0.002  # measured against the lattice symbol: within 1e-4

# Poiseuille (in.poiseuille defaults)
POIS_W, POIS_MU, POIS_UC = 1e-3, 0.1, 1e-3
POIS_QUICK, POIS_FULL = (10, 20), (10, 20, 40)
# Measured (curvature / (-g/(2 nu)) - 1; no-slip plane beyond the nominal wall, in spacings;
# the profile's largest deviation from the exact parabola g (z - z0)(z1 - z)/(2 nu) between the
# fitted no-slip planes z0, z1, of its centreline velocity): 10 layers: +0.57%, 0.592 dx, 0.61%;
# 20: +0.85%, 0.584 dx, 0.86%; 40: +0.92%, 0.581 dx, 0.92%. The bulk's limit is 1/C_eta - 1 =
# +0.95% (eta, as above). Tolerances: curvature 1.5% and profile 2% (the limit and margin);
# wall offset 0.50-0.65 dx (measured 0.58-0.59 at every resolution).
POIS_CURVATURE_TOLERANCE = 0.015
POIS_PROFILE_TOLERANCE = 0.02
POIS_OFFSET_RANGE = (0.50, 0.65)


def wendland_grad_factor(r, h):
    """F = W'(r)/r of the Wendland C2 kernel (src/core/sph/kernels.h)."""
    norm = 21.0 / (256.0 * math.pi)
    t = np.clip(2.0 - r / h, 0.0, None)
    return -10.0 * norm / h ** 5 * t ** 3


def morris_symbol(nz, L=WAVE_L, eta2=ETA2):
    """The Morris operator's decay rate of sin(kz) on the simple cubic lattice, over nu k^2:
    -2 sum_b V_b F_ab r^2/(r^2 + eta^2 h^2) (1 - cos(k z_ab)) / k^2. Its k -> 0 limit is
    C_eta = -sum_b V_b F_ab z_ab^2 r^2/(r^2 + eta^2 h^2) (1.0006 without eta, 0.9906 with it)."""
    dx = L / nz
    h, k = HFACTOR * dx, 2 * math.pi / L
    n = int(math.ceil(2 * h / dx)) + 1
    g = np.arange(-n, n + 1) * dx
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    r2 = X ** 2 + Y ** 2 + Z ** 2
    m = (r2 > 0) & (r2 < 4 * h * h)
    r2, Z = r2[m], Z[m]
    F = wendland_grad_factor(np.sqrt(r2), h) * r2 / (r2 + eta2 * h * h)
    return float(-2 * np.sum(dx ** 3 * F * (1 - np.cos(k * Z))) / k ** 2)


def shear_wave(nz, ranks=1, workdir=None, visc="laminar"):
    """One run of in.shear_wave: the fitted decay rate against nu k^2 and the lattice symbol."""
    wd, proc, wall = run_liggghts(SCRIPTS / "viscosity" / "in.shear_wave", {"nz": nz, "visc": visc},
                                  ranks=ranks, workdir=workdir)
    line = next(l for l in proc.stdout.splitlines() if l.startswith("SHEAR_WAVE:"))
    dt = float(re.search(r"dt = ([-+0-9.eE]+)", line).group(1))
    data = np.loadtxt(wd / "shear_wave.dat", comments="#")
    t, a = data[:, 0], data[:, 1]
    rate = -float(np.polyfit(t, np.log(a), 1)[0])
    k = 2 * math.pi / WAVE_L
    exact = WAVE_MU / RHO0 * k * k
    # the kick takes the half-step velocity: the step's factor is 1 - lambda dt
    predicted = -math.log(1 - morris_symbol(nz) * exact * dt) / dt
    return {"nz": nz, "kh": k * HFACTOR * WAVE_L / nz, "dt": dt, "decay_rate": rate, "exact": exact,
            "error": rate / exact - 1, "predicted": predicted, "error_vs_predicted": rate / predicted - 1,
            "wall_s": round(wall, 2)}


def shear_wave_case(ranks=1, full=False, visc="laminar"):
    runs = [shear_wave(nz, ranks, visc=visc) for nz in (WAVE_FULL if full else WAVE_QUICK)]
    checked = [r for r in runs if r["nz"] >= 24]
    err = max(abs(r["error"]) for r in checked)
    pred = max(abs(r["error_vs_predicted"]) for r in runs)
    passed = err <= WAVE_TOLERANCE and (visc != "laminar" or pred <= WAVE_PREDICTION_TOLERANCE)
    return {"case": "sph-shear-wave", "passed": bool(passed), "error": err, "tolerance": WAVE_TOLERANCE,
            "resolution": runs[-1]["nz"], "resolutions": [r["nz"] for r in runs],
            "resolution_meaning": "particles per wavelength (the finest run)",
            "ranks": ranks, "wall_s": round(sum(r["wall_s"] for r in runs), 2), "viscosity": visc,
            "signed_errors": {r["nz"]: round(r["error"], 5) for r in runs},
            "error_vs_lattice_symbol": pred, "limit_eta": morris_symbol(10 ** 4) - 1, "runs": runs}


def poiseuille(nz, ranks=1, workdir=None, visc="laminar", ntau=10):
    """One run of in.poiseuille: the final layer velocities fitted with a parabola."""
    wd, proc, wall = run_liggghts(SCRIPTS / "viscosity" / "in.poiseuille",
                                  {"nz": nz, "visc": visc, "ntau": ntau}, ranks=ranks, workdir=workdir)
    line = next(l for l in proc.stdout.splitlines() if l.startswith("POISEUILLE:"))
    g = float(re.search(r"g = ([-+0-9.eE]+)", line).group(1))
    nu = POIS_MU / RHO0
    dx = POIS_W / nz
    d = np.loadtxt(wd / "profile.dump", skiprows=9)
    layer = np.round(d[:, 1] / dx - 0.5).astype(int)
    z = (np.arange(nz) + 0.5) * dx
    u = np.array([d[layer == i, 2].mean() for i in range(nz)])
    spread = max(float(np.ptp(d[layer == i, 2])) for i in range(nz))
    c = np.polyfit(z, u, 2)
    z0, z1 = sorted(np.roots(c).real)
    curvature = c[0] / (-g / (2 * nu)) - 1
    exact_eff = g * (z - z0) * (z1 - z) / (2 * nu)       # g/(2 nu) exact, no-slip at the fitted planes
    uc_eff = g * (z1 - z0) ** 2 / (8 * nu)
    uc_nominal = g * POIS_W ** 2 / (8 * nu)
    return {"nz": nz, "g": g, "curvature_error": float(curvature),
            "wall_offset_dx": float((-z0 + (z1 - POIS_W)) / 2 / dx),
            "profile_error": float(np.abs(u - exact_eff).max() / uc_eff),
            "centre_error_nominal": float(u.max() / uc_nominal - 1),
            "centre_error_effective": float(u.max() / uc_eff - 1),
            "layer_spread": spread, "wall_s": round(wall, 2)}


def poiseuille_case(ranks=1, full=False, visc="laminar"):
    runs = [poiseuille(nz, ranks, visc=visc) for nz in (POIS_FULL if full else POIS_QUICK)]
    lo, hi = POIS_OFFSET_RANGE
    passed = all(abs(r["curvature_error"]) <= POIS_CURVATURE_TOLERANCE and r["profile_error"] <= POIS_PROFILE_TOLERANCE
                 and lo <= r["wall_offset_dx"] <= hi for r in runs)
    return {"case": "sph-poiseuille", "passed": bool(passed), "error": max(r["profile_error"] for r in runs),
            "tolerance": POIS_PROFILE_TOLERANCE, "resolution": runs[-1]["nz"],
            "resolutions": [r["nz"] for r in runs], "resolution_meaning": "fluid layers across the channel (the finest run)", "ranks": ranks, "viscosity": visc,
            "wall_s": round(sum(r["wall_s"] for r in runs), 2),
            "curvature_errors": {r["nz"]: round(r["curvature_error"], 5) for r in runs},
            "wall_offsets_dx": {r["nz"]: round(r["wall_offset_dx"], 4) for r in runs},
            "centre_errors_nominal": {r["nz"]: round(r["centre_error_nominal"], 4) for r in runs},
            "runs": runs}


CASES = {"sph-shear-wave": shear_wave_case, "sph-poiseuille": poiseuille_case}


def lamb_deep_water_root(nu, k, g=9.81):
    """The exact linear free-surface wave of a viscous liquid in deep water (Lamb 1932, sec. 349):
    n = -gamma + i omega, the root of (n + 2 nu k^2)^2 + g k = 4 nu^2 k^3 m, m = sqrt(k^2 + n/nu),
    near the inviscid i sqrt(g k). To leading order gamma = 2 nu k^2 (the amplitude's rate); the
    next term, -sqrt(2) nu^(3/2) k^3 / sqrt(omega), is the surface's vorticity layer. Returns
    (gamma, omega)."""
    n = complex(-2 * nu * k * k, math.sqrt(g * k))
    f = lambda n: (n + 2 * nu * k * k) ** 2 + g * k - 4 * nu * nu * k ** 3 * np.sqrt(k * k + n / nu)
    for _ in range(50):  # secant-free Newton with a numerical derivative
        d = 1e-7 * abs(n)
        n = n - f(n) * d / (f(n + d) - f(n))
    return -n.real, n.imag


def fit_damped_cosine(t, w):
    """Least-squares fit of w = exp(-gamma t) (a cos(omega t) + b sin(omega t)): (gamma, omega).
    Linear in a, b; gamma and omega by a grid about the zero crossings' omega, then halving."""
    t, w = np.asarray(t), np.asarray(w)
    cross = [t[i] - w[i] * (t[i + 1] - t[i]) / (w[i + 1] - w[i]) for i in range(len(w) - 1) if w[i] * w[i + 1] < 0]
    om0 = math.pi / np.diff(cross).mean() if len(cross) > 1 else 2 * math.pi / (t[-1] - t[0])

    def resid(g, om):
        a = np.stack([np.exp(-g * t) * np.cos(om * t), np.exp(-g * t) * np.sin(om * t)], 1)
        c = np.linalg.lstsq(a, w, rcond=None)[0]
        return float(np.sum((a @ c - w) ** 2))

    best = min((resid(g, om), g, om) for g in np.linspace(-5, 20, 101) for om in np.linspace(0.9 * om0, 1.1 * om0, 41))
    _, g, om = best
    dg, dom = 0.25, 0.005 * om0
    for _ in range(80):
        cand = min((resid(g + a * dg, om + b * dom), g + a * dg, om + b * dom) for a in (-1, 0, 1) for b in (-1, 0, 1))
        if (cand[1], cand[2]) == (g, om):
            dg, dom = dg / 2, dom / 2
        g, om = cand[1], cand[2]
    return g, om
