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


def exact_velocity(t, drag, rho_f=RHO_F, mu=MU, mass=None, buoyancy_density=None):
    """The grain's fall from rest, m dv/dt = (rho_p - rho_b) V g - f_d(v), rho_b = rho_f; in
    the periodic column (in.sps zperiodic yes) v is the slip against the fluid's mean, the
    inertia the reduced mass m m_f/(m + m_f) and rho_b the mean density rho_m (`mass`,
    `buoyancy_density`: periodic_reference)."""
    t = np.asarray(t, dtype=float)
    vol = math.pi * D ** 3 / 6
    m = RHO_P * vol if mass is None else mass
    weight = (RHO_P - (rho_f if buoyancy_density is None else buoyancy_density)) * vol * G
    if drag == "stokes":
        return weight / (3 * math.pi * mu * D) * (1 - np.exp(-t * 3 * math.pi * mu * D / m))
    # Di Felice: RK4 on a fine grid, then interpolate.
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


def periodic_reference(stdout, rho_f):
    """The periodic column's exact solution (in.sps zperiodic yes): total momentum stays zero,
    so the slip s = v - U_fluid obeys m_red ds/dt = (rho_p - rho_m) V g - f_d(s) with the
    reduced mass m_red = m M_f/(m + M_f) and rho_m the script's mean density. Returns
    (m_red, rho_m) from the fluid mass the script prints."""
    line = next(l for l in stdout.splitlines() if l.startswith("SPS periodic: fluid mass"))
    m_f = float(line.split()[4])
    m = RHO_P * math.pi * D ** 3 / 6
    vol = math.pi * D ** 3 / 6
    return m * m_f / (m + m_f), (m + m_f) / (vol + m_f / rho_f)


def run(coupling="two-way", drag="stokes", hd=2.0, ranks=1, workdir=None, tsettle=None, csound=None, hcfactor=1.0,
        substeps=1, rhof=RHO_F, mu=MU, nrelax=10, zperiodic=False, **extra_vars):
    """in.sps in the liquid (rhof, mu): the grain's velocity against the exact solution over
    [t_d, nrelax t_d]; zperiodic: the column periodic in z too (the slip against the
    fluid's mean, with the reduced mass; no hydrostatic pressure to check)."""
    variables = {"hd": hd, "coupling": coupling, "drag": drag, "hcfactor": hcfactor, "substeps": substeps,
                 "rhof": rhof, "mu": mu, **extra_vars}
    if nrelax != 10:
        variables["nrelax"] = nrelax
    if zperiodic:
        variables["zperiodic"] = "yes"
    t_d = relaxation_time(mu)
    if tsettle is not None:
        variables["tsettle"] = tsettle
    if csound is not None:
        variables["csound"] = csound
    if hd < 2.0:
        variables["rcheck"] = "no"  # below the paper's h >= 2d on purpose (resolution sweep)
    wd, proc, wall = run_liggghts(SCRIPTS / "sedimentation" / "in.sps", variables, ranks=ranks, workdir=workdir)
    data = np.loadtxt(wd / "sps_velocity.dat", comments="#")
    t, vz, uf = data[:, 0], -data[:, 1], data[:, 2]
    # one-way: the fluid gets no reaction, carries its own weight only and stays at rest
    inertia = periodic_reference(proc.stdout, rhof) if zperiodic and coupling == "two-way" else (None, None)
    exact = exact_velocity(t, drag, rhof, mu, *inertia)
    window = (t >= t_d * (1 - 1e-9)) & (t <= nrelax * t_d * (1 + 1e-9))
    rel = np.abs(vz[window] - exact[window]) / exact[window]
    error = float(rel.max())
    u_ref = float(exact_velocity([10 * t_d], drag, rhof, mu, *inertia)[0])
    residual = float(uf[0]) / u_ref  # fluid speed at the grain at release, over u_t
    hydro = None if zperiodic else hydrostatic_error(wd / "sps_hydrostatic.dump", hd, rhof)
    passed = error <= TOLERANCE and (zperiodic or hydro <= HYDRO_TOLERANCE)
    return {
        "case": "sps", "passed": bool(passed), "error": error, "tolerance": TOLERANCE,
        "wall_s": round(wall, 2), "ranks": ranks, "resolution": hd,
        "coupling": coupling, "drag": drag, "resolution_meaning": "h/d", "hc_over_h": hcfactor, "substeps": substeps,
        "rhof": rhof, "mu": mu, "t_d": t_d, "zperiodic": bool(zperiodic), "t_end_over_td": nrelax,
        "reduced_mass_over_grain": None if inertia[0] is None else inertia[0] / (RHO_P * math.pi * D ** 3 / 6),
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
