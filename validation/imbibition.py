"""Spontaneous imbibition of a held dry bed (fix sphdem/couple `capillary`), SI units.

sph-imbibition  in.imbibition: a bed of grains d = 1 mm on a touching simple cubic lattice
                (porosity eps = 1 - pi/6 = 0.476, pore throats 0.41 mm, finer than the
                liquid's spacing of 0.5 mm), 6 x 6 x 17 grains, held above a reservoir, no
                gravity, a water-glycerol-like liquid (rho 1220, mu 0.03, sigma 0.065 N/m,
                theta 0). The reservoir is a floating slab drawn up into the bed as a whole,
                so the liquid volume that has entered the bed is A times the rise of the
                slab's free lower face z_low: the penetration is h = (z_low - z_low(0))/eps
                (the liquid volume above the bed's edge, counted directly, moves in lattice
                layers of dx/eps = 1.05 mm: reported, not fitted). Against Washburn,
                h^2 = K t with K = 2 k p_c / (mu eps), p_c = sigma cos(theta) S_v / eps the
                bed's capillary pressure (S_v = 6 (1 - eps)/d) and k the bed's permeability
                under the drag law the coupling uses (Di Felice; docs/theory.md); K measured
                from the front's speed (imbibition() says how), within 20% (the issue's
                tolerance). Also reported: K with Kozeny-Carman's k, and the saturation
                behind the front (liquid over pore volume in layers of the bed, at the end).
"""
import math

import numpy as np

from common import SCRIPTS, run_liggghts

D = 1.0e-3                  # grain diameter (lattice spacing: touching)
EPS = 1.0 - math.pi / 6.0   # the touching simple cubic lattice
DX = 5.0e-4                 # liquid spacing
RHO = 1220.0
SIGMA = 0.065
NRES = 24                   # reservoir depth in liquid spacings: the bed's lower edge zb
ZB = NRES * DX
TOLERANCE = 0.20            # the issue's


def specific_surface(eps=EPS, d=D):
    return 6.0 * (1.0 - eps) / d


def capillary_pressure(sigma=SIGMA, angle=0.0, eps=EPS, d=D):
    return sigma * math.cos(math.radians(angle)) * specific_surface(eps, d) / eps


def difelice_force(us, mu, eps=EPS, d=D, rho=RHO):
    """Di Felice drag on one grain at the superficial slip us (src/core/sph/drag.h)."""
    re = rho * d * us / mu
    chi = 3.7 - 0.65 * math.exp(-0.5 * (1.5 - math.log10(re)) ** 2)
    cd = (0.63 + 4.8 / math.sqrt(re)) ** 2
    return 0.5 * rho * math.pi * d * d / 4.0 * cd * us * us * eps ** (-chi)


def permeability(q, mu, eps=EPS, d=D):
    """The bed's Darcy permeability under Di Felice drag at the superficial speed q.

    Per volume of bed the grains' drag n f(q), n = (1 - eps)/V_p, balances the liquid's
    share of the pressure gradient, eps |grad p| = n f(q) (the grains take the rest, their
    buoyancy), and Darcy's q = k |grad p| / mu gives k = eps mu q / (n f(q)). As Re -> 0 it
    tends to eps^3.7 / 0.96 times Stokes drag's eps d^2 / (18 (1 - eps)): 3.34e-9 m^2 here,
    1.5x Kozeny-Carman's."""
    n = (1.0 - eps) / (math.pi * d ** 3 / 6.0)
    return eps * mu * q / (n * difelice_force(q, mu, eps, d))


def kozeny_carman(eps=EPS, d=D):
    return eps ** 3 * d * d / (180.0 * (1.0 - eps) ** 2)


def washburn_k(k, mu, sigma=SIGMA, angle=0.0, eps=EPS):
    return 2.0 * k * capillary_pressure(sigma, angle, eps) / (mu * eps)


def read_record(path):
    """t, the liquid mass above the bed's edge, the slab's lowest liquid z."""
    a = np.loadtxt(path, comments="#", ndmin=2)
    return a[:, 0], a[:, 1], a[:, 3]


def saturation_profile(dump, zb, ztop, width, eps=EPS, layer=2e-3):
    """Liquid volume (m / rho) over pore volume in layers of the bed, from a dump."""
    lines = open(dump).read().splitlines()
    starts = [i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS")]
    n = int(lines[starts[-1] - 5])
    rows = np.array([[float(v) for v in l.split()] for l in lines[starts[-1] + 1:starts[-1] + 1 + n]])
    z, m = rows[:, 3], rows[:, 4]
    edges = np.arange(zb, ztop + 1e-12, layer)
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        vol = m[(z >= lo) & (z < hi)].sum() / RHO
        out.append((0.5 * (lo + hi) - zb, vol / (eps * width * width * (hi - lo))))
    return out


def imbibition(ranks=1, tend=0.7, mu=0.03, width=6, nbed=17, window=(8e-3, 12e-3), workdir=None, ndump=0,
               extra=None):
    """One run: Washburn's K from the front's speed over a window of penetrations h.

    Washburn's law in its differential form, h dh/dt = K/2: the liquid entered is driven by
    p_c against the Darcy resistance of the wetted length. The kernel (support 2 h_c = 4 d)
    smooths the bed's edge, where the grains see a porosity above the bed's and drag less,
    so the wetted length acts as h - delta; 1/v = 2 (h - delta)/K is a line in h whose slope
    2/K is the resistance of the uniform bed the front is entering, and delta its edge's
    shortfall. K from that slope over the window (past two supports from the edge, so that
    the uniform bed lies between the edge's and the front's smoothing, and the front's
    smoothing a support short of the bed's top), within
    20% of 2 k p_c/(mu eps), k from the drag law at the window's mean grain Reynolds number.
    Also reported: the plain fit of h^2 against t (which carries the edge's delta), and K
    with Kozeny-Carman's k."""
    wd, proc, wall = run_liggghts(SCRIPTS / "imbibition" / "in.imbibition",
                                  dict(dict(tend=tend, mu=mu, width=width, nbed=nbed, ndump=ndump), **(extra or {})),
                                  ranks=ranks, workdir=workdir)
    return analyse(wd, wall, ranks, tend, mu, width, nbed, window, ndump)


def analyse(wd, wall, ranks, tend, mu, width, nbed, window, ndump):
    """The result of a finished in.imbibition run in folder wd (see imbibition())."""
    t, mass, zlow = read_record(wd / "imbibition.dat")
    area = (width * D) ** 2
    h_counted = mass / RHO / (EPS * area)
    h = (zlow - zlow[0]) / EPS
    # the front's speed over 3 records each side (6 ms): the slab's lowest atom moves with
    # the slab but wobbles about it by a fraction of a spacing
    w = 3
    v, hm = np.full_like(h, np.nan), np.full_like(h, np.nan)
    v[w:-w] = (h[2 * w:] - h[:-2 * w]) / (t[2 * w:] - t[:-2 * w])
    hm[w:-w] = 0.5 * (h[2 * w:] + h[:-2 * w])
    sel = np.isfinite(v) & (hm >= window[0]) & (hm <= window[1]) & (v > 0)
    if sel.sum() < 5:
        return {"case": "sph-imbibition", "passed": False, "error": None, "tolerance": TOLERANCE,
                "wall_s": round(wall, 2), "ranks": ranks, "resolution": DX, "h_end": float(h[-1]),
                "note": f"the front did not cross the window {window} m", "_series": (t, h), "_workdir": str(wd)}
    slope, offset = np.polyfit(hm[sel], 1.0 / v[sel], 1)
    K_meas = 2.0 / slope
    delta = -offset / slope
    fit_h2 = np.polyfit(t[sel], h[sel] ** 2, 1)[0]
    q_mean = EPS * float(np.mean(v[sel]))
    k_drag = permeability(q_mean, mu)
    K = washburn_k(k_drag, mu)
    err = K_meas / K - 1.0
    res = {"case": "sph-imbibition", "passed": bool(abs(err) <= TOLERANCE), "error": float(err),
           "tolerance": TOLERANCE, "wall_s": round(wall, 2), "ranks": ranks, "resolution": DX,
           "K_measured": float(K_meas), "K_washburn": float(K), "edge_delta": float(delta),
           "K_h2_fit": float(fit_h2), "K_kozeny_carman": float(washburn_k(kozeny_carman(), mu)),
           "p_c": capillary_pressure(), "permeability_drag_law": k_drag,
           "permeability_kozeny_carman": kozeny_carman(), "reynolds_mean": RHO * D * q_mean / mu, "mu": mu,
           "h_window": [float(hm[sel][0]), float(hm[sel][-1])], "t_window": [float(t[sel][0]), float(t[sel][-1])],
           "tend": tend, "h_end": float(h[-1]), "h_counted_end": float(h_counted[-1]),
           "_series": (t, h), "_workdir": str(wd)}
    if ndump:
        res["saturation_layers"] = [(round(z, 4), round(s, 3)) for z, s in
                                    saturation_profile(wd / "liquid.dump", ZB, ZB + nbed * D, width * D)]
    return res


def case(ranks=1):
    return imbibition(ranks, ndump=6000)


CASES = {"sph-imbibition": case}
