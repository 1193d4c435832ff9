"""Surface tension of the SPH liquid (pair_style sphdem surface_tension) on free droplets, no
gravity. The default model is the continuum surface force (tension_model csf: core/sph/csf.h,
docs/theory.md "Surface tension"); the pairwise cohesion (tension_model cohesion:
core/sph/surface_tension.h) keeps its flat-layer and virial checks here.

sph-laplace              resting droplets of three radii (in.droplet, vamp 0, strong viscosity):
                         the core's pressure (the mean EOS pressure of r < R - 3.5 dx over the
                         last 40% of the run) against 2 sigma/R (R from the droplet's volume,
                         N dx^3 = 4/3 pi R^3). With the CSF the force is a body force at the
                         surface, so the core's EOS pressure is its mechanical pressure.
sph-droplet-oscillation  a droplet seeded with the l = 2 mode's potential flow (in.droplet,
                         vamp > 0, weak viscosity): the deformation <z^2> - (<x^2> + <y^2>)/2
                         against Rayleigh's omega^2 = 8 sigma/(rho R^3) and Lamb's decay 5 nu/R^2.

Each prints passed false where the measured error exceeds its tolerance (docs/validation.md,
"Surface tension", holds the measurements and what limits them).
"""
import math

import numpy as np

from common import SCRIPTS, run_liggghts
import virial

RHO0, SIGMA, DX = 1000.0, 0.072, 1e-4
LATTICE_BULK = 0.5615      # -(n/6) sum_r r F(r) on the simple cubic lattice, in sigma/dx (r_c = 3 dx)
# Flat layer's core pressure against LATTICE_BULK sigma/dx (mean over the last 40%): measured
# The layer does not keep the ideal lattice's virial: its pressure rings (674 Pa peak to peak in the
# first 10 ms, 22 Pa by 40-50 ms) and settles near 320 Pa, 0.79 of the lattice's 404.3 Pa, as the
# arrangement relaxes (measured 2026-12-21: means 397 / 322 / 323 / 319 Pa over 10-20 / 20-30 /
# 30-40 / 40-50 ms); a 20 ms window's mean (+0.27% once, -4.0% after the vectorised sums changed
# the arithmetic at round-off) only sampled the transient. So the settled core pressure over
# 30-50 ms is held between the relaxed drops' cores' (-304 Pa virial: 0.75 of the lattice's) and
# the ideal lattice's: FLAT_SETTLED_RANGE, a fraction of LATTICE_BULK sigma/dx.
FLAT_TEND = 0.05
FLAT_SETTLED_RANGE = (0.72, 1.0)
LAPLACE_RADII, LAPLACE_RADII_FULL = (8, 10, 12), (8, 12, 16)  # in dx
LAPLACE_TOLERANCE = 0.05   # the issue's: 2 sigma/R within 5%
LAPLACE_TEND = 0.02        # s: the start's ringing damped (mu 0.05: l = 2 decays at 5 nu/R^2 >= 170 /s)
OSC_R, OSC_TOLERANCE = 10, 0.05
# the lattice sphere's facets and breathing damped at 2000/s for 4 ms (e^-8) before the seed:
# from the bare lattice start the R = 10 dx droplet's l = 2 amplitude grew instead of decaying
OSC_TRELAX, OSC_PERIODS = 0.004, 4


def _record(path, cols):
    d = np.loadtxt(path, comments="#")
    return [d[:, c] for c in cols]


def _late_mean(t, y, frac=0.4):
    m = t >= t[-1] * (1 - frac)
    return float(np.mean(y[m])), float(np.ptp(y[m]))


NDUMP = 30                 # snapshots over the last 40% for the virial pressure (the ringing's phases)


def _snapshots(wd):
    return [virial.read_dump(f) for f in sorted(wd.glob("*.dump"), key=lambda f: int(f.name.split(".")[-2]))]


def flat_layer(ranks=1, tend=LAPLACE_TEND, ndump=0, L=1e-3, model="cohesion"):
    wd, proc, wall = run_liggghts(SCRIPTS / "surface_tension" / "in.slab", {"tend": tend, "dx": DX, "sigma": SIGMA,
                                                                           "ndump": ndump, "L": L, "model": model},
                                  ranks=ranks)
    t, p = _record(wd / "slab.dat", (0, 1))
    mean, spread = _late_mean(t, p)
    res = {"p_core": mean, "p_spread": spread, "lattice_prediction": LATTICE_BULK * SIGMA / DX, "wall_s": round(wall, 2)}
    settled = t >= 0.03
    if settled.any():
        res["p_settled"] = float(np.mean(p[settled]))  # 30 ms to the end (FLAT_TEND: 50 ms)
    if ndump:
        # the whole layer's virial: sigma = (1/2) int (P_N - P_T) dz = V (P_zz - P_T)/(2 A) over all atoms
        # (its core contributes too where the periodic box holds its lateral spacing); and the core's tensor
        Lp = round(L / DX) * DX
        whole, core = [], []
        for snap in _snapshots(wd):
            z = snap[:, 3]
            half = (z.max() - z.min()) / 2
            tw = virial.pressure_tensor(snap, lambda x: np.ones(len(x), bool), SIGMA, periodic=(Lp, Lp, None))
            vol = float(np.sum(snap[:, 7] / snap[:, 8]))
            whole.append(vol * (tw["total"][2, 2] - 0.5 * (tw["total"][0, 0] + tw["total"][1, 1])) / (2 * Lp * Lp))
            tc = virial.pressure_tensor(snap, lambda x: np.abs(x[:, 2] - z.mean()) < half - 3.5 * DX, SIGMA,
                                        periodic=(Lp, Lp, None))
            core.append(np.diag(tc["total"]))
        res.update({"sigma_virial": float(np.mean(whole)), "core_pressure_tensor_diag": np.mean(core, axis=0).tolist()})
    return res


def droplet(nr, ranks=1, tend=LAPLACE_TEND, vamp=0.0, mu=0.05, visc="laminar", ndump=0, skin=3.5, keep_snapshots=False,
            model="csf", trelax=0.0):
    wd, proc, wall = run_liggghts(SCRIPTS / "surface_tension" / "in.droplet",
                                  {"R": nr * DX, "dx": DX, "sigma": SIGMA, "tend": tend, "vamp": vamp, "mu": mu,
                                   "visc": visc, "ndump": ndump, "skin": skin, "model": model, "trelax": trelax},
                                  ranks=ranks)
    t, p, x2, y2, z2, n = _record(wd / "droplet.dat", (0, 1, 3, 4, 5, 7))
    radius = (3 * n[-1] * DX ** 3 / (4 * math.pi)) ** (1 / 3)
    res = {"t": t, "p": p, "x2": x2, "y2": y2, "z2": z2, "radius": radius, "atoms": int(n[-1]), "wall_s": round(wall, 2)}
    if ndump:
        # the core's virial pressure (EOS through the SPH pair forces, plus the cohesion): the
        # mechanical pressure that 2 sigma/R is about, whatever the cohesion's bulk virial is
        parts = {"total": [], "sph": [], "cohesion": [], "eos_mean": []}
        rc = radius - skin * DX
        snaps = _snapshots(wd)
        if keep_snapshots:
            res["snapshots"] = snaps
        for snap in snaps:
            c = np.sum(snap[:, 1:4] * snap[:, 7:8], axis=0) / np.sum(snap[:, 7])
            tens = virial.pressure_tensor(snap, lambda x: np.sum((x - c) ** 2, axis=1) < rc * rc, SIGMA)
            for k in parts:
                parts[k].append(tens[k] if k == "eos_mean" else np.trace(tens[k]) / 3)
        res["virial"] = {k: float(np.mean(v)) for k, v in parts.items()}
        res["virial_spread"] = float(np.ptp(parts["total"]))
    return res


def laplace_case(ranks=1, full=False):
    runs = []
    for nr in (LAPLACE_RADII_FULL if full else LAPLACE_RADII):
        d = droplet(nr, ranks)
        p, spread = _late_mean(d["t"], d["p"])
        exact = 2 * SIGMA / d["radius"]
        aniso = float(max(d["x2"][-1], d["y2"][-1], d["z2"][-1]) / min(d["x2"][-1], d["y2"][-1], d["z2"][-1]) - 1)
        runs.append({"R_dx": nr, "radius": d["radius"], "atoms": d["atoms"], "p_core": p, "p_spread": spread,
                     "exact": exact, "error": p / exact - 1, "shape_anisotropy": aniso, "wall_s": d["wall_s"]})
    err = max(abs(r["error"]) for r in runs)
    return {"case": "sph-laplace", "passed": bool(err <= LAPLACE_TOLERANCE), "error": err,
            "tolerance": LAPLACE_TOLERANCE, "ranks": ranks, "resolution": runs[-1]["R_dx"],
            "resolution_meaning": "droplet radius in spacings (the largest)", "model": "csf",
            "wall_s": round(sum(r["wall_s"] for r in runs), 2), "runs": runs}


def oscillation_case(ranks=1, full=False):
    R = OSC_R * DX
    omega0 = math.sqrt(8 * SIGMA / (RHO0 * R ** 3))
    mu = 0.005
    decay_exact = 5 * mu / RHO0 / R ** 2
    vamp = 0.05 * omega0 * R  # pole speed: a 2.5% deformation
    tend = OSC_PERIODS * 2 * math.pi / omega0
    d = droplet(OSC_R, ranks, tend=tend, vamp=vamp, mu=mu, visc="stress", trelax=OSC_TRELAX)
    # Rayleigh's frequency for the droplet's own radius (its volume)
    omega0 = math.sqrt(8 * SIGMA / (RHO0 * d["radius"] ** 3))
    decay_exact = 5 * mu / RHO0 / d["radius"] ** 2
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




CONTACT_ANGLES, CONTACT_TOLERANCE = (60, 90, 120), 8.0  # degrees: the issue's
# the start's hemisphere in dx; s (the capillary time sqrt(rho R^3/sigma) is 2.7 ms at R = 8 dx). At
# R = 6 dx the 60 degree cap is 4.4 spacings high, within one and a half kernels, and its foot keeps
# creeping (52 degrees at 15 ms); at 8 dx it settles (docs/validation.md)
CONTACT_R, CONTACT_TEND = 8, 0.02


def cap_angle(height, atoms):
    """The contact angle of the spherical cap of this height and the atoms' volume N dx^3:
    V = pi H^2 (3 R_c - H)/3 gives the cap's radius, cos theta = 1 - H/R_c."""
    vol = atoms * DX ** 3
    rc = (3 * vol / (math.pi * height ** 2) + height) / 3
    return math.degrees(math.acos(max(-1.0, min(1.0, 1 - height / rc))))


def sessile(theta, ranks=1, nr=CONTACT_R, tend=CONTACT_TEND, model="csf", zc=0.0, **over):
    """A sessile drop (in.sessile) cut from a sphere of nr spacings whose centre lies zc spacings
    above the floor's surface (0: the hemisphere; the start's cap angle is acos(-zc/nr))."""
    wd, proc, wall = run_liggghts(SCRIPTS / "surface_tension" / "in.sessile",
                                  dict({"R": nr * DX, "zc": zc * DX, "dx": DX, "sigma": SIGMA, "theta": theta,
                                        "tend": tend, "model": model}, **over), ranks=ranks)
    t, H, n, a = _record(wd / "sessile.dat", (0, 1, 2, 4))
    angles = np.array([cap_angle(h, k) for h, k in zip(H, n)])
    mean, spread = _late_mean(t, angles)
    base, _ = _late_mean(t, a)
    return {"theta": theta, "measured": mean, "spread": spread, "error": mean - theta, "height": float(H[-1]),
            "base_radius": base, "base_radius_start": float(a[0]), "atoms": int(n[-1]), "wall_s": round(wall, 2),
            "t": t, "H": H, "n": n, "ke": _record(wd / "sessile.dat", (3,))[0]}


def contact_angle_case(ranks=1, full=False, model="csf"):
    runs = [sessile(theta, ranks, model=model) for theta in CONTACT_ANGLES]
    for r in runs:
        for k in ("t", "H", "n", "ke"):
            r.pop(k)
    err = max(abs(r["error"]) for r in runs)
    return {"case": "sph-contact-angle", "passed": bool(err <= CONTACT_TOLERANCE), "error": err,
            "tolerance": CONTACT_TOLERANCE, "error_meaning": "degrees, the largest of the three", "ranks": ranks,
            "tension_model": model,
            "resolution": CONTACT_R, "resolution_meaning": "start hemisphere's radius in spacings",
            "wall_s": round(sum(r["wall_s"] for r in runs), 2), "runs": runs}


# Capillary rise between two plates (in.capillary_rise): gap w = 8 dx, theta 60, g chosen so that
# Jurin's height is 10 dx (g = 90 m/s^2; the capillary length sqrt(sigma/(rho g)) is 0.89 mm, so the
# reservoir reaches 3 mm beyond each plate: a narrower one sucks the liquid out of the gap, its own
# compartments being the narrower channels). mu 0.02: the column's viscous time 12 mu H/(rho g w^2)
# is 4 ms.
# the walls: face walls at each liquid atom's own pressure and the surface atoms bounded at their
# Laplace pressure (pair sphdem wall_force face surface_pressure laplace; docs/validation.md,
# capillary rise, fourth round); walls="particles", spress="continuity" is the earlier scene
RISE = {"w": 8e-4, "g": 90.0, "theta": 60.0, "xres": 3.7e-3, "zlevel": 8e-4, "zplate": 3e-4, "ztop": 2.8e-3,
        "mu": 0.02, "walls": "face", "spress": "laplace"}
RISE_TEND, RISE_TEND_FULL, RISE_TOLERANCE = 0.02, 0.04, 0.10  # s, s; the issue's 10%


def jurin_height(w, g, theta, sigma=SIGMA, rho=RHO0):
    """2 sigma cos(theta)/(rho g w): the mean height of the column between two plates above the
    level where the liquid's pressure is zero (the weight of the column carries the two lines'
    sigma cos theta)."""
    return 2 * sigma * math.cos(math.radians(theta)) / (rho * g * w)


def capillary_rise(ranks=1, tend=RISE_TEND, ny=3, **over):
    par = dict(RISE, **over)
    wd, proc, wall = run_liggghts(SCRIPTS / "surface_tension" / "in.capillary_rise",
                                  dict(par, dx=DX, sigma=SIGMA, tend=tend, ny=ny), ranks=ranks)
    t, vgap, n, ke = _record(wd / "rise.dat", (0, 1, 2, 3))
    # the reservoir's level from each snapshot: the mean of z + p/(rho g) over the liquid in its
    # lower half, from a third of the way between a plate and the side wall to 3 dx off the wall
    pout = par["w"] / 2 + 3 * DX
    xdeep = pout + (par["xres"] - pout) / 3
    # the second measure, by volume: each outer compartment (between a plate's outer face and the
    # side wall, above the plates' lower end) holds its flat level's liquid plus the two walls'
    # menisci, each sigma cos(theta)/(rho g) per unit length at equilibrium (the vertical force
    # balance of the liquid lifted above the level); the column's height as before, from the gap's
    # area in the same snapshot. Blind to the liquid's pressure, so to its ringing and drift.
    meniscus = SIGMA * math.cos(math.radians(par["theta"])) / (RHO0 * par["g"])
    area = DX ** 3 / (ny * DX)
    # the column's vertical forces per unit depth, above a cut one kernel support (2 h = 3 dx)
    # over the plates' lower end, whose corners' faces it does not reach: the surface tension's
    # share (an atom's fz less the SPH sums' and gravity's), the weight, and the pressure at the
    # cut (the mean over |z - zcut| < dx away from the plates)
    zcut, m_atom = par["zplate"] + 3 * DX, RHO0 * DX ** 3
    ts, levels, heights_v, lifts, weights, base_p = [], [], [], [], [], []
    for f in sorted(wd.glob("rise.dat.*.dump"), key=lambda f: int(f.name.split(".")[-2])):
        step = int(f.name.split(".")[-2])
        d = np.loadtxt(f, skiprows=9, ndmin=2)
        x, z, p, fz, fz_sph = d[:, 1], d[:, 2], d[:, 3], d[:, 5], d[:, 6]
        column = (np.abs(x) < par["w"] / 2) & (z > zcut)
        lifts.append(float(np.sum(fz[column] - fz_sph[column] + m_atom * par["g"])) / (ny * DX))
        weights.append(np.count_nonzero(column) * m_atom * par["g"] / (ny * DX))
        cut = (np.abs(x) < par["w"] / 2 - DX) & (np.abs(z - zcut) < DX)
        base_p.append(float(np.mean(p[cut])) if cut.any() else float("nan"))
        deep = (np.abs(x) > xdeep) & (np.abs(x) < par["xres"] - 3 * DX) & (z < 0.5 * par["zlevel"])
        ts.append(step * 0.25 * 1.5 * DX / 5.0)
        levels.append(float(np.mean(z[deep] + p[deep] / (RHO0 * par["g"]))))
        above = z > par["zplate"]
        outer = 0.5 * np.count_nonzero(above & (np.abs(x) > pout) & (np.abs(x) < par["xres"])) * area
        gap = np.count_nonzero(above & (np.abs(x) < par["w"] / 2)) * area
        heights_v.append(gap / par["w"] - (outer - 2 * meniscus) / (par["xres"] - pout))
    level = np.interp(t, ts, levels)
    # the column's mean height above the reservoir's level (the plates' lower end to the level is full)
    height = vgap / par["w"] - (level - par["zplate"])
    return {"t": t, "height": height, "level": level, "ke": ke, "atoms": int(n[-1]), "atoms_start": int(n[0]),
            "wall_s": round(wall, 2),
            "jurin": jurin_height(par["w"], par["g"], par["theta"]), "t_snap": np.array(ts),
            "height_volume": np.array(heights_v), "lift": np.array(lifts), "weight": np.array(weights),
            "base_pressure": np.array(base_p), "jurin_lift": 2 * SIGMA * math.cos(math.radians(par["theta"]))}


def capillary_rise_case(ranks=1, full=False, model="csf"):
    # the face walls and the Laplace bound are the CSF's (the bound is its curvature's); the
    # cohesion meets the boundary particles' walls (docs/validation.md, fourth round (b))
    walls = RISE if model == "csf" else {"walls": "particles", "spress": "continuity"}
    r = capillary_rise(ranks, tend=RISE_TEND_FULL if full else RISE_TEND, model=model,
                       walls=walls["walls"], spress=walls["spress"])
    late = r["t"] >= r["t"][-1] * 0.7
    h = float(np.mean(r["height"][late]))
    err = h / r["jurin"] - 1
    late_v = r["t_snap"] >= r["t_snap"][-1] * 0.7
    h_v = float(np.mean(r["height_volume"][late_v]))
    # passed on the height by volume, with no atom lost: the level from the reservoir's pressure
    # drifts and rings at 60 degrees (docs/validation.md), so that height is reported only
    err_v = h_v / r["jurin"] - 1
    lost = r["atoms_start"] - r["atoms"]
    return {"case": "sph-capillary-rise", "passed": bool(abs(err_v) <= RISE_TOLERANCE and lost == 0), "error": err_v,
            "error_meaning": "height by volume against Jurin's", "height_by_volume": h_v, "error_by_pressure": err,
            "tolerance": RISE_TOLERANCE, "ranks": ranks, "tension_model": model, "resolution": round(RISE["w"] / DX),
            "resolution_meaning": "gap between the plates in spacings", "height": h, "jurin_height": r["jurin"],
            "height_spread_late": float(np.ptp(r["height"][late])), "reservoir_level": float(r["level"][-1]),
            "atoms": r["atoms"], "atoms_lost": lost, "walls": walls["walls"],
            "surface_pressure": walls["spress"], "wall_s": r["wall_s"]}


CASES = {"sph-laplace": laplace_case, "sph-droplet-oscillation": oscillation_case,
         "sph-contact-angle": contact_angle_case, "sph-capillary-rise": capillary_rise_case}
