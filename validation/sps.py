"""Single-particle sedimentation (Robinson, Ramaioli & Luding, IJMF 59 (2014) 121, section 3.2;
parameters and reference values in docs/theory.md, "Reference cases").

The exact solution for Stokes drag (buoyancy in, added mass out) is
    v(t) = u_t (1 - exp(-t/t_d)),  u_t = (rho_p - rho_f) g d^2/(18 mu),  t_d = rho_p d^2/(18 mu).
With Di Felice drag the same ODE, m dv/dt = (rho_p - rho_f) V g - f_d(v), is integrated.
"""
import math

import numpy as np

from common import SCRIPTS, run_liggghts

D, RHO_P, RHO_F, MU, G = 1.0e-4, 2500.0, 1000.0, 8.9e-4, 9.81
H_WATER = 0.006
T_D = RHO_P * D * D / (18 * MU)
U_T = (RHO_P - RHO_F) * G * D * D / (18 * MU)
TOLERANCE = 0.01  # the paper's 0.3-1% after the onset, for h/d >= 2 (issue 2)
HYDRO_TOLERANCE = 0.01  # pressure within 1% of rho g depth


def relaxation_time(mu=MU):
    """t_d = rho_p d^2/(18 mu): the grain's Stokes relaxation time (added mass out)."""
    return RHO_P * D * D / (18 * mu)


def stokes_terminal_velocity(rho_f=RHO_F, mu=MU):
    return (RHO_P - rho_f) * G * D * D / (18 * mu)


def difelice_force(v, rho_f=RHO_F, mu=MU):
    """Di Felice drag on an isolated grain (eps = 1) falling at speed v >= 0."""
    if v <= 0:
        return 0.0
    re = rho_f * D * v / mu
    cd = (0.63 + 4.8 / math.sqrt(re)) ** 2
    return 0.5 * rho_f * math.pi * D * D / 4 * cd * v * v


def exact_velocity(t, drag, rho_f=RHO_F, mu=MU):
    t = np.asarray(t, dtype=float)
    if drag == "stokes":
        return stokes_terminal_velocity(rho_f, mu) * (1 - np.exp(-t / relaxation_time(mu)))
    # Di Felice: RK4 on a fine grid, then interpolate.
    vol = math.pi * D ** 3 / 6
    m = RHO_P * vol
    weight = (RHO_P - rho_f) * vol * G
    tmax = float(np.max(t)) if t.size else 0.0
    n = 20000
    dt = tmax / n if tmax > 0 else 1.0
    ts, vs, v = [0.0], [0.0], 0.0
    rhs = lambda u: (weight - difelice_force(u, rho_f, mu)) / m
    for k in range(n):
        k1 = rhs(v); k2 = rhs(v + 0.5 * dt * k1); k3 = rhs(v + 0.5 * dt * k2); k4 = rhs(v + dt * k3)
        v += dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6
        ts.append((k + 1) * dt); vs.append(v)
    return np.interp(t, ts, vs)


def run(coupling="two-way", drag="stokes", hd=2.0, ranks=1, workdir=None, tsettle=None, csound=None, hcfactor=1.0,
        substeps=1, rhof=RHO_F, mu=MU, **extra_vars):
    """in.sps in the liquid (rhof, mu): the grain's velocity against the exact solution."""
    variables = {"hd": hd, "coupling": coupling, "drag": drag, "hcfactor": hcfactor, "substeps": substeps,
                 "rhof": rhof, "mu": mu, **extra_vars}
    t_d = relaxation_time(mu)
    if tsettle is not None:
        variables["tsettle"] = tsettle
    if csound is not None:
        variables["csound"] = csound
    if hd < 2.0:
        variables["rcheck"] = "no"  # below the paper's h >= 2d on purpose (resolution sweep)
    wd, _, wall = run_liggghts(SCRIPTS / "sedimentation" / "in.sps", variables, ranks=ranks, workdir=workdir)
    data = np.loadtxt(wd / "sps_velocity.dat", comments="#")
    t, vz, uf = data[:, 0], -data[:, 1], data[:, 2]
    exact = exact_velocity(t, drag, rhof, mu)
    window = (t >= t_d * (1 - 1e-9)) & (t <= 10 * t_d * (1 + 1e-9))
    rel = np.abs(vz[window] - exact[window]) / exact[window]
    error = float(rel.max())
    u_ref = float(exact_velocity([10 * t_d], drag, rhof, mu)[0])
    residual = float(uf[0]) / u_ref  # fluid speed at the grain at release, over u_t
    hydro = hydrostatic_error(wd / "sps_hydrostatic.dump", hd, rhof)
    passed = error <= TOLERANCE and hydro <= HYDRO_TOLERANCE
    return {
        "case": "sps", "passed": bool(passed), "error": error, "tolerance": TOLERANCE,
        "wall_s": round(wall, 2), "ranks": ranks, "resolution": hd,
        "coupling": coupling, "drag": drag, "resolution_meaning": "h/d", "hc_over_h": hcfactor, "substeps": substeps,
        "rhof": rhof, "mu": mu, "t_d": t_d,
        "residual_fluid_speed_over_ut": residual, "hydrostatic_error": hydro,
        "v_end": float(vz[window][-1]), "v_exact_end": float(exact[window][-1]),
        "workdir": str(wd),
        "_series": (t, vz, exact),
    }


def hydrostatic_error(dump_path, hd, rho_f=RHO_F):
    """Largest relative deviation of P from rho_f g depth, deeper than 2h below the surface
    and 2h above the floor (kernel support); the settled fluid at release."""
    lines = open(dump_path).read().splitlines()
    start = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS"))) + 1
    arr = np.array([[float(x) for x in l.split()] for l in lines[start:]])
    z, p = arr[:, 1], arr[:, 2]
    h = hd * D
    depth = H_WATER - z
    sel = (depth > 2 * h) & (z > 2 * h)
    return float(np.max(np.abs(p[sel] - rho_f * G * depth[sel]) / (rho_f * G * depth[sel])))
