"""Sub-resolution grains at a liquid's free surface (fix sphdem/couple `capillary SIGMA
peratomtype` with `interface yes`), SI units.

sph-grain-wetting  in.grain_wetting: a resting slab of water-like liquid (rho 1000, mu 0.01,
                   sigma 0.072 N/m; dx 0.5 mm), no gravity on the liquid, five grains d = 0.5
                   mm with h_c = 2 d, each in its own column (docs/validation.md):
  - rest: neutrally buoyant grains at 60, 90, 120 degrees released 0.3 mm above the surface
    come to rest where phi = (1 + cos theta)/2, phi the liquid's share of the grain's coupling
    kernel (the fix's output 17). Reported: the angle acos(2 phi - 1) this implies, within
    ANGLE_TOL of theta; the model's own offset is that of the wetting energy's 1/eps over the
    grain's own smear, 2 phi* - 1 = cos(theta) (1 + delta), delta = 0.0785 (d/h_c)^3 = 0.0098
    (0.35 degrees at 60 and 120, 0 at 90; predicted below from the lattice's own sums).
  - detachment: fix move pulls each at 10 mm/s towards its nearer end of the interface (60
    and 90 into the liquid, 120 into the gas); the work against the fluid's force less its
    drag, -integral (F_z - F_drag,z) dz from the rest to phi = 1 (or 0), against the sharp
    interface's sigma pi R^2 (1 - |cos theta|)^2 within ENERGY_TOL; the model's own value is
    sigma pi R^2 (1 - |cos theta| (1 + delta))^2 (2% below at 60 and 120).
  - hold: two 120 degree grains with their weight m g (g = 9.81) ramped in over 0.12 s, of
    densities HOLD_FRACTIONS x rho*, rho* = F_max/(V g) with F_max the largest upward
    force of the model's interface below the rest (from the lattice's sums): the lighter one
    stays in the interface (phi < 1, at rest), the heavier sinks (phi reaches 1).
sph-grain-wetting --free  the same with the liquid free under gravity and its own surface
                   tension (pair sphdem surface_tension at the same sigma, the CSF), one grain per
                   periodic box (case_free): the rest against the model's with the grain's weight
                   less buoyancy, the work over the whole pull (a quasi-static pull from the rest
                   to an end does the held surface's work: docs/theory.md; detachment(bulk=True)), the hold as above,
                   with the model's rest in the free surface (free_surface_hold) reported beside it.
"""
import math
import time
from pathlib import Path

import numpy as np

from common import SCRIPTS, run_liggghts

SCRIPT = SCRIPTS / "grain_wetting" / "in.grain_wetting"
DX = 0.5e-3
D = 0.5e-3
HC = 2 * D
RHO = 1000.0
SIGMA = 0.072
NLAYERS = 12
ZS = NLAYERS * DX               # the slab's upper free surface (top layer + dx/2)
COL = 9 * DX                    # each grain's column
NCOL = 5
ZREL = 0.3e-3
VPULL = 0.01
TREST, TPULL = 0.08, 0.2
# the free liquid: 3 mm of pull, so that the 60 and 90 degree grains' kernels reach the bulk
# (2 h_c + dx below the surface) from their rest
TPULL_FREE = 0.3
ANGLES = {2: 60.0, 3: 90.0, 4: 120.0}     # types of the neutral grains
HEAVY_ANGLE = 120.0
HOLD_FRACTIONS = {5: 0.8, 6: 1.2}         # weight over the model's largest hold
G = 9.81
# The implied angle: the model's offset (0.35 degrees at 60 and 120, from delta) plus the
# liquid's disturbance about the grain and its last motion; 1 degree is three times the offset.
ANGLE_TOL = 1.0
# The detachment energy: the model's offset from the sharp interface is 2% at 60 and 120
# (delta); beyond it, an error of 1% in phi along the path (the liquid's density follows the
# porosity the moving grain makes, V_b = m_b/rho_b) changes the energy by 4 |cos| / (1 - |cos|)^2
# = 8% of it at 60 and 120 (0 at 90): 10%.
ENERGY_TOL = 0.10


def wendland(r, h):
    q = r / h
    t = np.clip(2.0 - q, 0.0, None)
    return 21.0 / (256.0 * math.pi * h ** 3) * t ** 4 * (1.0 + 2.0 * q)


def lattice_sums(zs, xg=0.5 * COL, yg=0.5 * COL):
    """phi(z) = sum_b V_b W(|x_g - x_b|, h_c) and the wetting sum sum_b v_b W/eps_b with
    eps_b = 1 - V_g W (the grain alone), over the slab's initial lattice with its periodic
    images, at the grain's column for heights zs."""
    n = int(round(COL * NCOL / DX))
    ny = int(round(COL / DX))
    reach = 2 * HC
    xs = (np.arange(n) + 0.5) * DX
    ys = (np.arange(ny) + 0.5) * DX
    zl = (np.arange(NLAYERS) + 0.5) * DX
    dxs = xs - xg
    dxs = np.concatenate([dxs - COL * NCOL, dxs, dxs + COL * NCOL])
    dys = ys - yg
    dys = np.concatenate([dys - COL, dys, dys + COL])
    dxs, dys = dxs[np.abs(dxs) < reach], dys[np.abs(dys) < reach]
    X, Y, Z = np.meshgrid(dxs, dys, zl, indexing="ij")
    vol = DX ** 3
    vg = math.pi / 6.0 * D ** 3
    phi, wet = [], []
    for z in zs:
        w = wendland(np.sqrt(X ** 2 + Y ** 2 + (Z - z) ** 2), HC)
        phi.append(vol * w.sum())
        wet.append((vol * w / (1.0 - vg * w)).sum())
    return np.array(phi), np.array(wet)


def model_profile(angle, zs):
    """The isolated grain's model energy E(z) = -sigma cos A wet(z) - sigma A phi (1 - phi)
    (phi clamped at 1) and its force -dE/dz on the lattice, A = pi d^2."""
    phi, wet = lattice_sums(zs)
    phi = np.minimum(phi, 1.0)
    area = math.pi * D * D
    E = -SIGMA * math.cos(math.radians(angle)) * area * wet - SIGMA * area * phi * (1.0 - phi)
    F = -np.gradient(E, zs)
    return phi, E, F


def predictions(g=0.0):
    """Per angle: the model's rest height and phi, its detachment energy, and the 120 degree
    grain's largest hold F_max (the largest upward force below the rest). With gravity g the
    neutrally buoyant grain's weight less its buoyancy in the model, (1 - phi) rho V g (the
    coupling's buoyancy is the wetted fraction chi = phi of rho V g), is part of the rest."""
    zs = np.linspace(ZS - 2 * HC, ZS + 2 * HC, 4001)
    out = {}
    for angle in set(ANGLES.values()) | {HEAVY_ANGLE}:
        phi, E, F = model_profile(angle, zs)
        F = F - (1.0 - phi) * RHO * math.pi / 6.0 * D ** 3 * g
        inside = (phi > 1e-9) & (phi < 1.0 - 1e-9)  # the interface, where the force is
        k = np.where((F[:-1] > 0) & (F[1:] <= 0) & inside[:-1] & inside[1:])[0][0]  # up below the rest, down above
        zr = zs[k] - F[k] * (zs[k + 1] - zs[k]) / (F[k + 1] - F[k])
        Er = np.interp(zr, zs, E)
        c = math.cos(math.radians(angle))
        nearer = E[0] if c >= 0 else E[-1]  # 60, 90: into the liquid (phi = 1); 120: into the gas
        out[angle] = {"z_rest": zr, "phi_rest": float(np.interp(zr, zs, phi)), "energy": nearer - Er,
                      "hold": float(F[zs < zr].max())}
    return out


def free_surface_hold(fraction, angle=HEAVY_ANGLE, box=COL, sigma=SIGMA, n=128):
    """The model's equilibrium of a grain under the weight `fraction` x the held surface's largest
    hold in a free liquid surface (docs/theory.md, "A grain at the liquid's free surface"): the
    energy minimised over the surface's height eta, linearised, rho g eta - sigma lap(eta) =
    -E'(phi) W(x, y, z_s) in the periodic box (mean height fixed: the liquid's volume), so that
    phi = phi_flat(z) - E'(phi) K(z), K = sum_k |W_k|^2/(rho g + sigma k^2)/box^2 (E' =
    sigma A (2 phi - 1 - cos theta), linear in phi), and the grain's force is
    -E'(phi) (phi_flat'(z) - E' K'(z)/2). Returns the largest hold (N) and, for the weight, the
    height z - zs (m) and phi of the equilibrium above it, and eta at the grain's axis (m)."""
    x = (np.arange(n) - n // 2) * (box / n)
    X, Y = np.meshgrid(x, x, indexing="ij")
    r2 = X ** 2 + Y ** 2
    k = 2 * np.pi * np.fft.fftfreq(n, d=box / n)
    k2 = k[:, None] ** 2 + k[None, :] ** 2
    green = np.where(k2 > 0, 1.0 / (RHO * G + sigma * k2 + 1e-300), 0.0)
    da = (box / n) ** 2

    def surface_kernel(z):
        return np.fft.fft2(np.fft.ifftshift(wendland(np.sqrt(r2 + (ZS - z) ** 2), HC))) * da

    zs = np.linspace(ZS - 2 * HC, ZS + 2 * HC, 1001)
    phi_flat, _ = lattice_sums(zs, xg=0.5 * box, yg=0.5 * box)
    K = np.array([float((np.abs(surface_kernel(z)) ** 2 * green).sum()) / box ** 2 for z in zs])
    a, c = sigma * math.pi * D * D, math.cos(math.radians(angle))
    phi = np.clip((phi_flat + a * (1 + c) * K) / (1 + 2 * a * K), 0.0, 1.0)
    slope = a * (2 * phi - 1 - c)
    force = -slope * (np.gradient(phi_flat, zs) - slope * np.gradient(K, zs) / 2)
    held = predictions()[angle]
    inside = (zs < held["z_rest"]) & (phi > 1e-3) & (phi < 0.999)
    top = int(np.argmax(np.where(inside, force, -1.0)))
    weight = fraction * held["hold"]
    above = np.where(inside & (force >= weight) & (np.arange(len(zs)) > top))[0]
    out = {"hold": float(force[top]), "held_hold": held["hold"]}
    if len(above):
        i = above[-1]
        eta = np.real(np.fft.ifft2(-slope[i] * surface_kernel(zs[i]) * green))[0, 0] / da
        out.update(z=float(zs[i] - ZS), phi=float(phi[i]), eta_axis=float(eta))
    return out


def sharp_energy(angle, d=D, sigma=SIGMA):
    c = abs(math.cos(math.radians(angle)))
    return sigma * math.pi * (d / 2) ** 2 * (1.0 - c) ** 2


def read_dump(path):
    """{type: array of rows (step, z, vz, fz, fdz, fcz, fiz, phi)} from the grain dump."""
    rows, step = {}, None
    with open(path) as fh:
        lines = fh.read().splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            i += 2
        elif lines[i].startswith("ITEM: NUMBER OF ATOMS"):
            n = int(lines[i + 1])
            i += 2
        elif lines[i].startswith("ITEM: ATOMS"):
            for line in lines[i + 1:i + 1 + n]:
                v = line.split()
                rows.setdefault(int(v[1]), []).append([step] + [float(x) for x in v[2:]])
            i += 1 + n
        else:
            i += 1
    return {t: np.array(r) for t, r in rows.items()}


def run(workdir=None, ranks=1, **var):
    """in.grain_wetting with these variables; returns the grain dump's rows by type."""
    wd, _, wall = run_liggghts(SCRIPT, var, ranks=ranks, workdir=workdir)
    return read_dump(wd / "grains.dump"), wall


def rest_angles(data, nrest):
    """Per neutral grain: phi over the last quarter of the rest phase and the angle it implies."""
    out = {}
    for t, angle in ANGLES.items():
        if t not in data:  # a run with one grain (`only`)
            continue
        r = data[t]
        late = (r[:, 0] > 0.75 * nrest) & (r[:, 0] <= nrest)
        phi = float(r[late, 7].mean())
        out[angle] = {"phi": phi, "implied_angle": math.degrees(math.acos(2 * phi - 1)),
                      "z_rest": float(r[late, 1].mean()), "speed": float(np.abs(r[late, 2]).max())}
    return out


def detachment(data, nrest, bulk=False):
    """Per neutral grain pulled from its rest to the nearer end of the interface (phi = 1 going
    down, 0 going up): the work against the wetting and interface forces,
    -integral (F_wetting + F_interface) dz, and that of the SPH force's share (the total less
    the drag, the wetting and the interface) and of the drag, reported apart. `bulk` (the free
    liquid under gravity): its hydrostatic compression leaves the Shepard sum in the bulk 0.2%
    below 1 at 2 mm depth, so phi does not reach its clamp at 1; a grain going down ends where
    its kernel first lies in the bulk, its centre 2 h_c + dx below the surface. (Deeper, the
    compression's gradient g/c^2 in the number of atoms the wetting energy counts, v_b =
    m_b/rho0, would go on pulling a wetting grain down: 3e-8 N at 60 degrees, c = 3 m/s.)"""
    out = {}
    for t, angle in ANGLES.items():
        if t not in data:
            continue
        r = data[t]
        p = r[r[:, 0] >= nrest]
        down = math.cos(math.radians(angle)) >= 0
        if bulk and down:  # to where the kernel first lies in the bulk
            reached = p[:, 1] < ZS - 2 * HC - DX
        else:
            reached = p[:, 7] >= 1.0 if down else p[:, 7] <= 0.0
        if not reached.any():
            out[angle] = {"reached_end": False, "phi_end": float(p[-1, 7])}
            continue
        p = p[:np.argmax(reached) + 1]
        z = p[:, 1]
        work = lambda f: float(-np.trapezoid(f, z))
        out[angle] = {"reached_end": True, "work": work(p[:, 5] + p[:, 6]),
                      "work_sph": work(p[:, 3] - p[:, 4] - p[:, 5] - p[:, 6]), "work_drag": work(p[:, 4])}
    return out


def case(ranks=1, trest=TREST, tpull=TPULL, workdir=None):
    """Run A: the liquid free, no gravity (the rest); run B: the liquid held in place, the heavy
    grains' weight under g (the detachment energy and the hold)."""
    t0 = time.perf_counter()
    pred = predictions()
    vg = math.pi / 6.0 * D ** 3
    rho_star = pred[HEAVY_ANGLE]["hold"] / (vg * G)
    dens = {t: f * rho_star for t, f in HOLD_FRACTIONS.items()}
    dt = 0.3 * 1.5 * DX / 3.0
    nrest = round(trest / dt)
    wa = wb = None
    if workdir:
        wa, wb = Path(workdir) / "free", Path(workdir) / "held"
    data_a, wall_a = run(wa, ranks, trest=trest, tpull=0)
    data_b, wall_b = run(wb, ranks, trest=trest, tpull=tpull, vpull=VPULL, held=1, g=G,
                         rho5=dens[5], rho6=dens[6])
    errors, passed = [], True
    rest = rest_angles(data_a, nrest)
    rest_held = rest_angles(data_b, nrest)
    for angle, r in rest.items():
        err = abs(r["implied_angle"] - angle)
        errors.append(err / ANGLE_TOL)
        passed &= err < ANGLE_TOL
        r["model_phi"] = pred[angle]["phi_rest"]
        r["model_z"] = pred[angle]["z_rest"]
        r["held_liquid_implied_angle"] = rest_held[angle]["implied_angle"]
    detach = detachment(data_b, nrest)
    for angle, r in detach.items():
        if not r["reached_end"]:
            passed = False
            continue
        r["sharp"] = sharp_energy(angle)
        r["model"] = pred[angle]["energy"]
        r["error"] = r["work"] / r["sharp"] - 1.0
        errors.append(abs(r["error"]) / ENERGY_TOL)
        passed &= abs(r["error"]) < ENERGY_TOL
    hold = {}
    zbulk = ZS - 2 * HC
    for t, frac in HOLD_FRACTIONS.items():
        r = data_b[t]
        held = bool(r[:, 7].max() < 1.0 and r[-1, 1] > zbulk)
        hold[frac] = {"density": dens[t], "held": held, "phi_max": float(r[:, 7].max()),
                      "phi_end": float(r[-1, 7]), "z_end": float(r[-1, 1]), "vz_end": float(r[-1, 2])}
        passed &= held == (frac < 1.0)
    return {"case": "sph-grain-wetting", "passed": bool(passed), "error": round(max(errors), 4), "tolerance": 1.0,
            "wall_s": round(time.perf_counter() - t0, 1), "ranks": ranks,
            "resolution": f"dx {DX}, d {D}, h_c {HC}", "angle_tolerance_deg": ANGLE_TOL,
            "energy_tolerance": ENERGY_TOL, "rest": rest, "detachment": detach, "hold": hold,
            "model_hold_N": pred[HEAVY_ANGLE]["hold"], "model_hold_density": rho_star,
            "sharp_hold_N": 2 * math.pi * D / 2 * SIGMA * (1.0 - math.cos(math.radians(HEAVY_ANGLE))),
            "liggghts_wall_s": [round(wall_a, 1), round(wall_b, 1)], "_free": data_a, "_held": data_b}


def run_free(workdir=None, ranks=1, only=4, **var):
    """in.grain_wetting with the liquid free under gravity and its own surface tension (the
    CSF at the same sigma), grain type `only` alone in a column (a periodic array 4.5 mm
    apart): the grains' disturbances of the surface travel as capillary waves, and in the
    five-column scene the sinking grain's reached the others."""
    return run(workdir, ranks, g=G, tension=SIGMA, only=only, **var)


def case_free(ranks=1, trest=TREST, tpull=TPULL_FREE, workdir=None):
    """The liquid free, with gravity and its own surface tension: one run per grain. The
    neutral grains (60, 90, 120) rest under their weight less buoyancy and are pulled to the
    interface's nearer end (detachment(bulk=True)); the heavy grains'
    hold as in the held case."""
    t0 = time.perf_counter()
    pred = predictions(G)
    vg = math.pi / 6.0 * D ** 3
    rho_star = predictions()[HEAVY_ANGLE]["hold"] / (vg * G)  # the held case's densities
    dens = {t: f * rho_star for t, f in HOLD_FRACTIONS.items()}
    nrest = round(trest / (0.3 * 1.5 * DX / 3.0))
    errors, passed, walls = [], True, []
    rest, detach, hold = {}, {}, {}
    for t, angle in ANGLES.items():
        wd = Path(workdir) / f"free{t}" if workdir else None
        data, wall = run_free(wd, ranks, only=t, trest=trest, tpull=tpull, vpull=VPULL)
        walls.append(round(wall, 1))
        r = rest_angles({t: data[t]}, nrest)[angle]
        err = abs(r["implied_angle"] - angle)
        errors.append(err / ANGLE_TOL)
        passed &= err < ANGLE_TOL
        r["model_phi"], r["model_z"] = pred[angle]["phi_rest"], pred[angle]["z_rest"]
        r["model_implied_angle"] = math.degrees(math.acos(2 * pred[angle]["phi_rest"] - 1))
        rest[angle] = r
        dr = detachment({t: data[t]}, nrest, bulk=True)[angle]
        if dr["reached_end"]:
            dr["sharp"], dr["model"] = sharp_energy(angle), pred[angle]["energy"]
            dr["error"] = dr["work"] / dr["sharp"] - 1.0
            dr["error_model"] = dr["work"] / dr["model"] - 1.0
            errors.append(abs(dr["error"]) / ENERGY_TOL)
            passed &= abs(dr["error"]) < ENERGY_TOL
        else:
            passed = False
        detach[angle] = dr
    zbulk = ZS - 2 * HC
    for t, frac in HOLD_FRACTIONS.items():
        wd = Path(workdir) / f"free{t}" if workdir else None
        data, wall = run_free(wd, ranks, only=t, trest=trest, tpull=tpull, **{f"rho{t}": dens[t]})
        walls.append(round(wall, 1))
        r = data[t]
        # held: in the interface to the end; sunk: in the bulk, phi ~0.99 (the free liquid's
        # hydrostatic compression keeps the bulk's Shepard sum below the clamp at 1)
        held = bool(r[:, 7].max() < 0.9 and r[-1, 1] > zbulk)
        hold[frac] = {"density": dens[t], "held": held, "phi_max": float(r[:, 7].max()),
                      "phi_end": float(r[-1, 7]), "z_end": float(r[-1, 1]), "vz_end": float(r[-1, 2])}
        model = free_surface_hold(frac)
        if "z" in model:
            hold[frac].update(model_z=model["z"] + ZS, model_phi=model["phi"])
        passed &= held == (frac < 1.0)
    return {"case": "sph-grain-wetting", "free": True, "passed": bool(passed), "error": round(max(errors), 4),
            "tolerance": 1.0, "wall_s": round(time.perf_counter() - t0, 1), "ranks": ranks,
            "resolution": f"dx {DX}, d {D}, h_c {HC}; the liquid free under g = {G} with surface_tension {SIGMA}",
            "angle_tolerance_deg": ANGLE_TOL, "energy_tolerance": ENERGY_TOL, "rest": rest, "detachment": detach,
            "hold": hold, "model_hold_density": rho_star,
            "liggghts_wall_s": walls}


CASES = {"sph-grain-wetting": lambda ranks=1, free=False: case_free(ranks) if free else case(ranks)}
