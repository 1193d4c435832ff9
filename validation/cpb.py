"""Constant-porosity block (Robinson, Ramaioli & Luding, IJMF 59 (2014) 121, section 3.3;
parameters and the terminal-velocity table in docs/theory.md, "Reference cases").

cpb       grains on a simple cubic lattice fill a periodic cube of water and move rigidly
          (every grain gets the block-averaged force), in.cpb. The container's mean pressure
          gradient is applied as the force it exerts (in.cpb, header). The block's weight
          less the mixture's buoyancy, eps (rho_p - rho_f) V g per grain, is carried by the
          Di Felice drag 1/2 rho_f (pi d^2/4) C_d(Re) u_s^2 eps^(-chi(Re)) at the superficial
          slip u_s = eps (u_f - u_p), which in a closed container is the block's velocity:
              C_d(Re) Re^2 = (4/3) Ar eps^(1 + chi(Re)),  Ar = d^3 (rho_p/rho_f - 1) g / nu^2,
              u_s = Re nu / d.
          eps = 1 is the single grain (validation/sps.py with Di Felice drag).
cpb-slab  the paper's geometry, a slab of grains in a closed column (in.cpb_slab): its faces
          see the smoothed porosity of half-empty kernels, and the block average carries them.
cpb-pack-wave
          a shear wave u_x = U sin(kz) of water through a held pack (in.pack_wave), Stokes
          drag: it decays at lambda + nu k^2, lambda = 18 mu (1 - eps)/(rho_f d^2), with the
          reaction on each liquid atom's own slip (`reaction local`); the published mean-slip
          reaction brakes it at lambda W(k h_c)^2 only (W the kernel's Fourier transform).
"""
import math
import re

import numpy as np

import sps
import wendland
from common import SCRIPTS, fit_growth, run_liggghts

D, RHO_P, RHO_F, MU, G = sps.D, sps.RHO_P, sps.RHO_F, sps.MU, sps.G
NU = MU / RHO_F
T_D = sps.T_D
# Tolerances, from the measurements (docs/validation.md, "Constant-porosity block"):
# - the homogeneous periodic block (eps < 1): the coupling meets its own drag law, so what is
#   left is the discrete porosity's departure from the lattice's (~1e-7) and the approach to
#   terminal velocity within the averaging window. Measured over 5-15 t_d (nrun 15):
#   +2e-7 (eps 0.62, 0.68), +3e-4 (0.78), +3e-5 (0.89), +2e-4 (0.95), +5e-9 (h/d 6); over
#   5-7 t_d (nrun 7, the quick test at eps 0.62): +3.2e-4. 1e-3 holds them with a margin of 3
#   and fails a 0.1% error of the drag, the porosity or the mixture's pressure gradient.
# - the single grain (eps = 1, h_c = 5 d): its reaction drags the liquid it feels, making it
#   fast by ~3% (3 d/h_c)^3 = 0.65% (docs/validation.md, "Single-particle sedimentation"); measured +0.60%. 1%.
# - the slab in a closed column (cpb-slab): the paper's 5% (its faces are biased, +9.7% at
#   eps 0.68, +2.8% at 0.89: reported, not tested).
BLOCK_TOLERANCE = 1e-3
SINGLE_GRAIN_TOLERANCE = 0.01
SLAB_TOLERANCE = 0.05  # cpb-slab: the paper's accuracy at h/d = 2
EPS_SET = (0.6, 0.7, 0.8, 0.9, 0.95, 1.0)


def chi(re):
    return 3.7 - 0.65 * math.exp(-(1.5 - math.log10(re)) ** 2 / 2)


def drag_coefficient(re):
    return (0.63 + 4.8 / math.sqrt(re)) ** 2


def terminal_velocity(eps, rho_f=RHO_F, mu=MU):
    """Di Felice terminal velocity of a block of porosity eps in the fluid (rho_f, mu)
    (bisection in log Re)."""
    nu = mu / rho_f
    ar = D ** 3 * (RHO_P / rho_f - 1) * G / nu ** 2
    lo, hi = 1e-8, 1e4
    for _ in range(200):
        re = math.sqrt(lo * hi)
        if drag_coefficient(re) * re * re > 4 / 3 * ar * eps ** (1 + chi(re)):
            hi = re
        else:
            lo = re
    return math.sqrt(lo * hi) * nu / D


def slip_relaxation_time(eps, rho_f=RHO_F, mu=MU):
    """The time on which the periodic block's slip relaxes to terminal: the grain and the
    fluid of its cell (m_f = eps rho_f V_p/(1 - eps)) relax against each other, so with the
    reduced mass m_red = m_p m_f/(m_p + m_f) and the Di Felice drag's slope at terminal,
    tau = m_red/(eps df_d/du_s). In water 0.26 t_d at eps 0.78; in air, where the cell's
    gas weighs 1.7e-3 of the grain, 6.6e-4 t_d (49 us): the block reaches terminal in a
    fraction of a millisecond, and a run of 15 t_d (1.1 s, 10^5 steps) is not needed."""
    u = terminal_velocity(eps, rho_f, mu)

    def drag(us):
        re = rho_f * D * us / mu
        return 0.5 * rho_f * math.pi * D * D / 4 * drag_coefficient(re) * us * us * eps ** (-chi(re))
    slope = (drag(1.001 * u) - drag(0.999 * u)) / (0.002 * u)
    m_p = RHO_P * math.pi * D ** 3 / 6
    m_f = eps * rho_f * math.pi * D ** 3 / 6 / (1 - eps)
    return m_p * m_f / (m_p + m_f) / (eps * slope)


def run(eps, hd=2.0, ranks=1, workdir=None, nrun=15, substeps=1, rhof=RHO_F, mu=MU, window_from=5.0, **extra_vars):
    """One periodic block in the fluid (rhof, mu): the superficial slip averaged from
    window_from t_d on (default 5), against the Di Felice solution for the realised lattice
    porosity. `substeps`: fluid steps of that many DEM steps; extra_vars: more in.cpb
    variables (csound, every)."""
    if eps >= 1.0:
        return single_grain(hd, ranks, workdir, rhof, mu, **extra_vars)
    wd, proc, wall = run_liggghts(SCRIPTS / "cpb" / "in.cpb", {"eps": eps, "hd": hd, "nrun": nrun,
                                                              "substeps": substeps, "rhof": rhof, "mu": mu,
                                                              **extra_vars},
                                  ranks=ranks, workdir=workdir)
    eps_block = realised_porosity(proc.stdout)
    data = np.loadtxt(wd / "cpb_velocity.dat", comments="#")
    t, us = data[:, 0] / sps.relaxation_time(mu), data[:, 3]
    window = t >= window_from
    u = float(us[window].mean())
    return result("cpb", u, eps, eps_block, hd, ranks, wall, BLOCK_TOLERANCE, rhof, mu,
                  block_velocity=float(data[window, 1].mean()), fluid_velocity=float(data[window, 2].mean()),
                  slip_spread=float(us[window].std() / terminal_velocity(eps_block, rhof, mu)),
                  slip_relaxation_time=slip_relaxation_time(eps_block, rhof, mu), t_end=float(data[-1, 0]))


def result(case, u, eps_asked, eps, hd, ranks, wall, tolerance, rhof=RHO_F, mu=MU, **extra):
    """The JSON line of one block: its terminal velocity against the Di Felice solution."""
    exact = terminal_velocity(eps, rhof, mu)
    err = u / exact - 1
    return {"case": case, "passed": bool(abs(err) <= tolerance), "error": abs(err), "tolerance": tolerance,
            "wall_s": round(wall, 2), "ranks": ranks, "resolution": hd, "resolution_meaning": "h/d",
            "eps_asked": eps_asked, "eps": eps, "terminal_velocity": u, "terminal_velocity_expected": exact,
            "signed_error": err, "rhof": rhof, "mu": mu, **extra}


def realised_porosity(stdout):
    line = next(l for l in stdout.splitlines() if l.startswith("CPB: porosity"))
    return float(line.split()[2])


def slab(eps, hd=2.0, ranks=1, workdir=None, nramp=12, nmeasure=12):
    """cpb-slab: the block's velocity averaged after the release ramp (from 2 t_d after its
    end) against the same solution; the error is the faces' bias."""
    wd, proc, wall = run_liggghts(SCRIPTS / "cpb" / "in.cpb_slab",
                                  {"eps": eps, "hd": hd, "nramp": nramp, "nmeasure": nmeasure},
                                  ranks=ranks, workdir=workdir)
    eps_block = realised_porosity(proc.stdout)
    data = np.loadtxt(wd / "cpb_velocity.dat", comments="#")
    t, v = data[:, 0] / T_D, -data[:, 1]
    window = t >= nramp + 2
    return result("cpb-slab", float(v[window].mean()), eps, eps_block, hd, ranks, wall, SLAB_TOLERANCE)


def single_grain(hd, ranks, workdir, rhof=RHO_F, mu=MU, **extra_vars):
    """eps = 1: one grain, Di Felice drag, coupling width 5 d (docs/validation.md: an
    isolated grain needs it in two-way coupling); its velocity at 10 t_d is terminal."""
    res = sps.run("two-way", "difelice", hd, ranks, workdir=workdir, hcfactor=max(1.0, 5.0 / hd), rhof=rhof, mu=mu,
                  **extra_vars)
    return result("cpb", res["v_end"], 1.0, 1.0, hd, ranks, res["wall_s"], SINGLE_GRAIN_TOLERANCE, rhof, mu)


def summary(case, rows, hd, ranks):
    """One JSON line for several porosities: passes when every one is within the tolerance."""
    return {"case": case, "passed": all(r["passed"] for r in rows), "error": max(r["error"] for r in rows),
            "tolerance": max(r["tolerance"] for r in rows), "resolution": hd, "resolution_meaning": "h/d", "ranks": ranks,
            "wall_s": round(sum(r["wall_s"] for r in rows), 2),
            "rows": [{k: r[k] for k in ("eps", "terminal_velocity", "terminal_velocity_expected", "signed_error",
                                        "tolerance", "wall_s")} for r in rows]}


def sweep(hd=2.0, ranks=1, eps_set=EPS_SET, **fluid):
    """All porosities at one resolution; fluid: rhof, mu (and csound) for another fluid."""
    return summary("cpb", [run(e, hd, ranks, **fluid) for e in eps_set], hd, ranks)


def slab_sweep(hd=2.0, ranks=1, eps_set=(0.7, 0.9)):
    return summary("cpb-slab", [slab(e, hd, ranks) for e in eps_set], hd, ranks)


# Tolerance for cpb-pack-wave: the decay rate is exact for the continuum; the lattice sums of
# the kernel over the grains and the fluid (h_c = 3 lattice spacings) are exact to ~0.1%, and
# the viscous part nu k^2 is 2.4% of the rate, so even a 25% error of the SPH viscous operator
# at k h = 0.63 moves it by 0.6%. Measured +0.27% (local), +0.4% against lambda W^2 + nu k^2
# (mean). 2%.
PACK_WAVE_TOLERANCE = 0.02


def pack_wave(hd=2.0, ranks=1, workdir=None, reaction="local", hcfactor=2.0, ndecay=2):
    """Decay rate of the shear wave of in.pack_wave against lambda + nu k^2 (reaction local),
    lambda W(k h_c)^2 + nu k^2 (reaction mean) or lambda (1 - W'^2/sigma_c^2) + nu k^2
    (reaction residual)."""
    wd, proc, wall = run_liggghts(SCRIPTS / "cpb" / "in.pack_wave",
                                  {"hd": hd, "reaction": reaction, "hcfactor": hcfactor, "ndecay": ndecay},
                                  ranks=ranks, workdir=workdir)
    line = next(l for l in proc.stdout.splitlines() if l.startswith("PACK_WAVE:"))
    values = dict(re.findall(r"\b(porosity|h|k|lambda)(?: =)? ([-+0-9.eE]+)", line))
    lam, k, h, eps = (float(values[n]) for n in ("lambda", "k", "h", "porosity"))
    data = np.loadtxt(wd / "pack_wave.dat", comments="#")
    t, a = data[:, 0], data[:, 1]
    rate = -fit_growth(t, a, 0.2 / lam)  # past the first step's start-up
    viscous = NU * k * k
    # the liquid's own share of the friction: 1 (local), W^2 (mean), and for `reaction
    # residual` (the friction on the residual about the linear fit in each grain's kernel, the
    # mean slip spread back) 1 - W'^2/sigma_c^2, W' = dW/dk (docs/theory.md, "The residual
    # reaction"); the pack is held, so that share of lambda is the whole brake
    smoothing = wendland.liquid_friction_share(reaction, k * hcfactor * h)
    expected = lam * smoothing + viscous
    err = rate / expected - 1
    return {"case": "cpb-pack-wave", "passed": bool(abs(err) <= PACK_WAVE_TOLERANCE), "error": abs(err),
            "tolerance": PACK_WAVE_TOLERANCE, "resolution": hd, "resolution_meaning": "h/d", "ranks": ranks,
            "wall_s": round(wall, 2), "reaction": reaction, "eps": eps, "k": k, "decay_rate": rate,
            "decay_rate_expected": expected, "drag_rate": lam, "viscous_rate": viscous,
            "kernel_smoothing": smoothing, "signed_error": err}


def pack_wave_case(hd=2.0, ranks=1):
    """The local reaction (checked) and the published mean-slip one (reported)."""
    local = pack_wave(hd, ranks)
    mean = pack_wave(hd, ranks, reaction="mean")
    local["mean_reaction"] = {k: mean[k] for k in ("decay_rate", "decay_rate_expected", "signed_error")}
    local["wall_s"] = round(local["wall_s"] + mean["wall_s"], 2)
    return local


CASES = {"cpb": sweep, "cpb-slab": slab_sweep, "cpb-pack-wave": pack_wave_case}
