"""Rayleigh-Taylor instability of a particle-laden layer (PHYSICS.md section 6; Robinson,
Ramaioli & Luding 2014): growth rate of one wave on the interface between a suspension of
porosity eps above clear water, against Chandrasekhar's viscous two-layer dispersion
relation (Hydrodynamic and Hydromagnetic Stability, 1961, ch. X, sec. 94).

The suspension is a fluid of density rho_2 = eps rho_f + (1 - eps) rho_p and, in the
authors' comparison, a Krieger-type viscosity mu_2 = mu (1 - phi/0.63)^(-2.5 * 0.63),
phi = 1 - eps. For a wave exp(i k x + n t) between two semi-infinite fluids (1 below,
2 above), with alpha_j = rho_j/(rho_1 + rho_2), nu_j = mu_j/rho_j, q_j = sqrt(k^2 + n/nu_j),
the growth rate n > 0 is the root of

  -(g k (alpha_1 - alpha_2) + n^2)(alpha_1 q_2 + alpha_2 q_1 - k) - 4 k alpha_1 alpha_2 n^2
  + 4 k^2 n (alpha_1 nu_1 - alpha_2 nu_2)(alpha_2 q_1 - alpha_1 q_2 + k (alpha_1 - alpha_2))
  + 4 k^3 (alpha_1 nu_1 - alpha_2 nu_2)^2 (q_1 - k)(q_2 - k) = 0

(Chandrasekhar's relation multiplied by n^2; no surface tension). Its limits: n^2 = g k A
without viscosity (A the Atwood number), n = g (rho_2 - rho_1) / (2 k (mu_1 + mu_2)) when
viscosity dominates (validation/test_rti.py checks both).

rti   in.rti: the measured growth rate of the wave's velocity amplitude W(t) (a straight-line
      fit of ln|W| after the seed's transient) against the root for the Krieger viscosity.
"""
import math

import numpy as np

import sps
from common import SCRIPTS, run_liggghts

D, RHO_P, RHO_F, MU, G = sps.D, sps.RHO_P, sps.RHO_F, sps.MU, sps.G
# Target: the smoothed porosity spreads the interface over the coupling support 2 h_c; for
# a diffuse interface of that width n^2 falls by up to k h_c ~ 0.3 at the default
# resolution (Duff, Harlow & Hirt 1962), i.e. n by up to 15%.
TOLERANCE = 0.15
PHI_MAX = 0.63  # random close packing in the Krieger law


def krieger_viscosity(eps, mu=MU):
    """Effective viscosity of a suspension of solid fraction 1 - eps (Krieger-Dougherty)."""
    return mu * (1.0 - (1.0 - eps) / PHI_MAX) ** (-2.5 * PHI_MAX)


def mixture_density(eps, rho_f=RHO_F, rho_p=RHO_P):
    return eps * rho_f + (1.0 - eps) * rho_p


def _dispersion(n, k, g, rho1, rho2, nu1, nu2):
    a1, a2 = rho1 / (rho1 + rho2), rho2 / (rho1 + rho2)
    q1, q2 = math.sqrt(k * k + n / nu1), math.sqrt(k * k + n / nu2)
    dnu = a1 * nu1 - a2 * nu2
    return (-(g * k * (a1 - a2) + n * n) * (a1 * q2 + a2 * q1 - k) - 4 * k * a1 * a2 * n * n
            + 4 * k * k * n * dnu * (a2 * q1 - a1 * q2 + k * (a1 - a2))
            + 4 * k ** 3 * dnu * dnu * (q1 - k) * (q2 - k))


def growth_rate(k, rho1, rho2, mu1, mu2, g=G):
    """Growth rate n of the wave k, heavy fluid 2 above light fluid 1 (bisection in log n
    below the inviscid rate, which bounds it)."""
    if rho2 <= rho1:
        raise ValueError("stable: the upper fluid is not heavier")
    nu1, nu2 = mu1 / rho1, mu2 / rho2
    hi = math.sqrt(g * k * (rho2 - rho1) / (rho1 + rho2))
    lo = hi * 1e-12
    sign_lo = _dispersion(lo, k, g, rho1, rho2, nu1, nu2) > 0
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if (_dispersion(mid, k, g, rho1, rho2, nu1, nu2) > 0) == sign_lo:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


def layer_growth_rate(eps, k, krieger=True):
    """The suspension layer's growth rate: Krieger viscosity or the water's."""
    mu2 = krieger_viscosity(eps) if krieger else MU
    return growth_rate(k, RHO_F, mixture_density(eps), MU, mu2)


def parse_header(stdout):
    line = next(l for l in stdout.splitlines() if l.startswith("RTI: porosity"))
    words = line.replace(",", " ").split()
    return float(words[2]), float(words[words.index("k") + 2])


def fit_growth(t, w, t_from):
    """Slope of ln|W| from t_from on (least squares)."""
    m = (t >= t_from) & (np.abs(w) > 0)
    return float(np.polyfit(t[m], np.log(np.abs(w[m])), 1)[0])


def run(ranks=1, workdir=None, eps=0.8, hd=2.0, tend=0.06, **extra_vars):
    variables = {"eps": eps, "hd": hd, "tend": tend, **extra_vars}
    wd, proc, wall = run_liggghts(SCRIPTS / "rti" / "in.rti", variables, ranks=ranks, workdir=workdir)
    eps_layer, k = parse_header(proc.stdout)
    data = np.loadtxt(wd / "rti_amplitude.dat", comments="#")
    t, w = data[:, 0], data[:, 2]
    n_krieger = layer_growth_rate(eps_layer, k)
    n_water = layer_growth_rate(eps_layer, k, krieger=False)
    # the seed is the inviscid eigenmode: allow one inviscid e-folding time to settle
    n_inviscid = math.sqrt(G * k * (mixture_density(eps_layer) - RHO_F) / (mixture_density(eps_layer) + RHO_F))
    n = fit_growth(t, w, 1.0 / n_inviscid)
    err = n / n_krieger - 1
    return {"case": "rti", "passed": bool(abs(err) <= TOLERANCE), "error": abs(err), "tolerance": TOLERANCE,
            "wall_s": round(wall, 2), "ranks": ranks, "resolution": hd, "resolution_meaning": "h/d",
            "eps": eps_layer, "k": k, "growth_rate": n, "growth_rate_expected": n_krieger,
            "growth_rate_water_viscosity": n_water, "growth_rate_inviscid": n_inviscid, "signed_error": err}


CASES = {"rti": run}
