"""Shan-Chen components on the lattice (fix lbm/fluid component ... shanchen ...), in
lattice units (dx = dt = rho = 1).

sc-flat     a flat layer of A in B: the coexisting bulk densities and the surface tension
            from the pressure tensor across the interfaces (mechanical definition).
sc-laplace  static droplets of several radii for several G: the pressure jump against 1/R
            (Laplace, dp = 2 sigma / R), a linear fit and its residual, sigma(G) next to the
            flat interface's, and the largest spurious velocity around the droplets.
sc-mass     each component's mass over 10^4 steps with walls, a moving wall, an obstacle
            and a body force, and again with two driven grains (one wetted, crossing the
            droplet's interface): lattice mass less the coupling's bookkeeping conserved to
            round-off.
sc-contact-angle  a grain at a flat interface for several wetting shifts: the contact
            angle from its rest height, cos theta_A = -h / R (h above the interface, A below);
            90 degrees at zero shift, and the map shift -> theta.
sc-adsorption  a neutrally wetting grain released above the interface is captured and
            stays; its trapping energy pi R^2 sigma (1 - |cos theta|)^2 against the work a
            shear at Ca = 0.1 on a droplet of R_d = 20 does on it over one radius.

Pressure of the two-component fluid (docs/theory.md): p = c_s^2 (rho_A + rho_B) +
c_s^2 G psi_A psi_B, psi = 1 - exp(-rho). The flat interface's tension, from the lattice
pressure tensor of the w_i-weighted force (derived in docs/theory.md):
sigma = -(G/9) sum_z (psi_A(z+1) - psi_A(z)) (psi_B(z+1) - psi_B(z)) per interface.
"""
import math
import re
import time

import numpy as np

from common import SCRIPTS, run_liggghts
from lb import last_pvti

CS2 = 1.0 / 3.0


def psi(rho, kind="exponential"):
    """fix lbm/fluid's psi: 1 - exp(-rho) (psi exponential) or rho (psi density)."""
    return 1.0 - np.exp(-rho) if kind == "exponential" else rho


def pressure(fields, G, kind="exponential"):
    """Bulk pressure of the two-component fluid at every node (lattice units)."""
    a, b = fields["density_A"], fields["density_B"]
    return CS2 * (a + b) + CS2 * G * psi(a, kind) * psi(b, kind)


def flat(G=5.0, n=64, nsteps=6000, ranks=1, **extra):
    """Bulk densities of both phases and sigma from the pressure tensor (one interface)."""
    wd, proc, wall = run_liggghts(SCRIPTS / "lb_shanchen/in.flat", dict({"G": G, "n": n, "nsteps": nsteps}, **extra),
                                  ranks=ranks)
    f = last_pvti(wd, "flat")
    a, b = f["density_A"][:, 0, 0], f["density_B"][:, 0, 0]
    kind = extra.get("psi", "exponential")
    pa, pb = psi(a, kind), psi(b, kind)
    # two interfaces in the period: the sum over it is twice one interface's tension
    sigma = -(G / 9.0) * float(np.sum((np.roll(pa, -1) - pa) * (np.roll(pb, -1) - pb))) / 2.0
    centre, edge = n // 2, 0
    return {"G": G, "rho_A_major": float(a[centre]), "rho_B_minor": float(b[centre]),
            "rho_B_major": float(b[edge]), "rho_A_minor": float(a[edge]), "sigma": sigma,
            "symmetry": float(abs(a[centre] - b[edge]) + abs(b[centre] - a[edge])), "wall_s": wall,
            "profile_A": a, "profile_B": b}


def droplet(G=5.0, R=10, n=None, nsteps=3000, ranks=1, **extra):
    """Pressure jump of a droplet of A in B and its equimolar radius."""
    n = n or int(2 * R + 14)
    wd, proc, wall = run_liggghts(SCRIPTS / "lb_shanchen/in.droplet",
                                  dict({"G": G, "R": R, "n": n, "nsteps": nsteps}, **extra), ranks=ranks)
    f = last_pvti(wd, "droplet")
    z, y, x = np.meshgrid(*(np.arange(n) + 0.5,) * 3, indexing="ij")
    r = np.sqrt((x - n / 2) ** 2 + (y - n / 2) ** 2 + (z - n / 2) ** 2)
    p = pressure(f, G, extra.get("psi", "exponential"))
    inside, outside = r < 0.5 * R, r > R + 6
    a = f["density_A"]
    a_in, a_out = float(a[inside].mean()), float(a[outside].mean())
    volume = float(np.sum((a - a_out) / (a_in - a_out)))
    radius = (3 * volume / (4 * math.pi)) ** (1 / 3)
    speed = np.linalg.norm(f["velocity"], axis=-1)
    c = n // 2  # the node nearest the centre, and the corner: the lbmpy peer's definition
    return {"G": G, "R0": R, "n": n, "R": radius, "dp": float(p[inside].mean() - p[outside].mean()),
            "dp_centre_corner": float(p[c, c, c] - p[0, 0, 0]),
            "u_max": float(speed.max()), "rho_A_in": a_in, "rho_A_out": a_out, "wall_s": wall,
            "nsteps": nsteps}


# G values: below about 5 the minority phase holds so much of the other component that
# droplets of R = 8 dissolve (G = 5: the R = 8 droplet is gone after 3000 steps); above
# about 7.5 the minority density is driven below zero (the guard stops G = 8 at step 100).
# The quick set (make test) runs the four radii at G = 6 and the flat interfaces of all
# three; the full set (make validate) every radius at every G.
# At G = 5.5 (minority 6.7%) an R = 8 droplet keeps dissolving into the other phase
# (measured: R 8 -> 6.6 after 6000 steps and still shrinking), so droplets are run at 6 and 6.5.
QUICK = {"G": (5.5, 6.0, 6.5), "laplace_G": (6.0,), "R": (8, 10, 12, 14), "nsteps": 3000}
FULL = {"G": (5.5, 6.0, 6.5), "laplace_G": (6.0, 6.5), "R": (8, 12, 16, 24), "nsteps": 6000}
RESIDUAL_TOLERANCE = 0.02   # relative RMS of the linear fit dp = 2 sigma / R + c (the bound)
# Laplace's sigma against the flat interface's pressure-tensor sigma: two independent
# measurements of one number; they differ by the droplets' curvature corrections (a Tolman
# length over R) and their finite relaxation. Over R = 8 to 14 (quick) the linear fit with an
# intercept is compared: measured -1.4% at G = 6 (its residual 0.33%). Over R = 8 to 24
# (full) the fit dp = 2 sigma / R + b / R^2 that carries the curvature correction: measured
# +0.01% at G = 6 and -1.7% at 6.5 (the linear fit's slope there, +2.3%, takes up part of
# the 1/R^2 term).
AGREEMENT_TOLERANCE = 0.02


def laplace(ranks=1, full=False):
    plan = FULL if full else QUICK
    rows, wall = {}, 0.0
    passed = True
    worst = 0.0
    for G in plan["G"]:
        fl = flat(G, ranks=ranks)
        wall += fl["wall_s"]
        rows[str(G)] = {"sigma_flat": fl["sigma"], "rho_major": fl["rho_A_major"], "rho_minor": fl["rho_B_minor"]}
        if G not in plan["laplace_G"]:
            continue
        drops = [droplet(G, R, nsteps=plan["nsteps"], ranks=ranks) for R in plan["R"]]
        inv = np.array([1 / d["R"] for d in drops])
        dp = np.array([d["dp"] for d in drops])
        slope, intercept = np.polyfit(inv, dp, 1)
        residual = float(np.sqrt(np.mean((dp - (slope * inv + intercept)) ** 2)) / np.mean(np.abs(dp)))
        sigma = slope / 2
        curved = np.linalg.lstsq(np.vstack([inv, inv * inv]).T, dp, rcond=None)[0]
        sigma_curved = float(curved[0] / 2)
        agreement = float((sigma_curved if full else sigma) / fl["sigma"] - 1)
        rows[str(G)].update({"sigma_laplace": float(sigma), "intercept": float(intercept), "residual": residual,
                             "sigma_laplace_curved": sigma_curved,
                             "sigma_laplace_over_flat_minus_1": agreement,
                             "u_spurious_max": max(d["u_max"] for d in drops),
                             "radii": [round(d["R"], 3) for d in drops], "dp": [float(v) for v in dp],
                             "wall_s": [round(d["wall_s"], 2) for d in drops]})
        wall += sum(d["wall_s"] for d in drops)
        worst = max(worst, residual)
        passed = passed and residual < RESIDUAL_TOLERANCE and abs(agreement) < AGREEMENT_TOLERANCE
    return {"case": "sc-laplace", "passed": bool(passed), "error": worst, "tolerance": RESIDUAL_TOLERANCE,
            "wall_s": round(wall, 2), "ranks": ranks, "resolution": list(plan["R"]), "by_G": rows}


def plot_laplace(res, path):
    """dp against 1/R per G (points), the fitted lines, and 2 sigma_flat / R (dashed)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for G, row in res["by_G"].items():
        if "radii" not in row:
            continue
        inv = 1 / np.array(row["radii"])
        line = ax.plot(inv, row["dp"], "o", label=f"G = {G}: sigma = {row['sigma_laplace']:.4f}")[0]
        x = np.linspace(0, inv.max() * 1.05, 50)
        ax.plot(x, 2 * row["sigma_laplace"] * x + row["intercept"], "-", color=line.get_color())
        ax.plot(x, 2 * row["sigma_flat"] * x, "--", color=line.get_color(), lw=0.8)
    ax.set_xlabel("1 / R (equimolar radius, lattice units)")
    ax.set_ylabel("pressure jump dp (lattice units)")
    ax.set_title("Laplace's law (dashed: 2 sigma / R, sigma of the flat interface)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


THERMO = re.compile(r"^\s*(\d+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s*$")
MASS_TOLERANCE = 1e-12  # relative: round-off of the mass sums over 10^4 steps (lb-mass's bound)


def mass_drift(script, ranks=1):
    """Largest relative change of the two columns after step and the next two (each
    component's mass, or that less the coupling's bookkeeping) over the run."""
    wd, proc, wall = run_liggghts(SCRIPTS / script, ranks=ranks)
    rows = [[float(v) for v in m.groups()] for line in proc.stdout.splitlines() if (m := THERMO.match(line))]
    a = [r[3] for r in rows]
    b = [r[4] for r in rows]
    drift = max(max(abs(v / a[0] - 1) for v in a), max(abs(v / b[0] - 1) for v in b))
    return drift, wall, int(rows[-1][0]), len(rows)


def mass(ranks=1):
    lattice, w1, steps, n = mass_drift("lb_shanchen/in.mass", ranks)
    grains, w2, _, _ = mass_drift("lb_shanchen/in.mass_grains", ranks)
    worst = max(lattice, grains)
    return {"case": "sc-mass", "passed": bool(worst < MASS_TOLERANCE), "error": worst, "tolerance": MASS_TOLERANCE,
            "wall_s": round(w1 + w2, 2), "ranks": ranks, "resolution": [16, 12, 20], "steps": steps,
            "samples": n, "drift_lattice": lattice, "drift_with_grains": grains}


GRAIN = re.compile(r"^\s*(\d+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+")


def interface_height(f, near):
    """Height where the order parameter crosses zero on the column farthest from the grain
    (x = y = 0), the crossing nearest to `near`."""
    order = f["order"][:, 0, 0]
    z = np.arange(order.size) + 0.5
    best = None
    for k in range(order.size - 1):
        if order[k] * order[k + 1] < 0:
            zc = z[k] + order[k] / (order[k] - order[k + 1])
            if best is None or abs(zc - near) < abs(best - near):
                best = zc
    return best


def grain_at_interface(shift=0.0, comp="A", R=6, H=48, nsteps=6000, ranks=1, **extra):
    """Rest height of the grain against the interface; theta_A from cos theta_A = -h / R."""
    variables = dict({"shift": shift, "comp": comp, "R": R, "H": H, "nsteps": nsteps}, **extra)
    variables.setdefault("z0", 0.5 * H)
    wd, proc, wall = run_liggghts(SCRIPTS / "lb_shanchen/in.contact_angle", variables, ranks=ranks)
    rows = [(int(m.group(1)), float(m.group(2)), float(m.group(3)))
            for line in proc.stdout.splitlines() if (m := GRAIN.match(line))]
    f = last_pvti(wd, "angle")
    zi = interface_height(f, 0.5 * H)
    zg, vz = rows[-1][1], rows[-1][2]
    h = zg - zi
    return {"shift": shift, "component": comp, "z_grain": zg, "z_interface": zi, "h": h,
            "theta_A": math.degrees(math.acos(max(-1.0, min(1.0, -h / R)))), "v_final": vz,
            "z_history": [(s, z) for s, z, _ in rows], "wall_s": wall}


ANGLE_QUICK = (("A", 0.0), ("A", 0.2), ("B", 0.2))
ANGLE_FULL = (("A", 0.0), ("A", 0.05), ("A", 0.1), ("A", 0.2), ("A", 0.3), ("B", 0.1), ("B", 0.2), ("B", 0.3))
# the quick set (make test) in a smaller box and fewer steps; the full one (make validate)
# in the scene's own 32 x 32 x 48
ANGLE_BOX_QUICK = {"L": 24, "H": 40, "nsteps": 4000}
ANGLE_BOX_FULL = {"L": 32, "H": 48, "nsteps": 8000}
NEUTRAL_TOLERANCE = 3.0   # degrees: 90 at zero shift (the bound)
MIRROR_TOLERANCE = 3.0    # degrees: shifting B by s mirrors shifting A by s (theta -> 180 - theta)


def contact_angle(ranks=1, full=False):
    # each grain starts 1.5 spacings above the interface, so that even the neutral one has
    # to find its height (started at the interface it would stay there by symmetry)
    box = ANGLE_BOX_FULL if full else ANGLE_BOX_QUICK
    runs = [grain_at_interface(s, c, ranks=ranks, z0=0.5 * box["H"] + 1.5, **box)
            for c, s in (ANGLE_FULL if full else ANGLE_QUICK)]
    by = {(r["component"], r["shift"]): r for r in runs}
    neutral = abs(by[("A", 0.0)]["theta_A"] - 90.0)
    mirror = max(abs(by[("A", s)]["theta_A"] + by[("B", s)]["theta_A"] - 180.0)
                 for c, s in by if c == "B" and ("A", s) in by)
    a_shifts = sorted(s for c, s in by if c == "A")
    monotone = all(by[("A", a)]["theta_A"] > by[("A", b)]["theta_A"] for a, b in zip(a_shifts, a_shifts[1:]))
    passed = neutral < NEUTRAL_TOLERANCE and mirror < MIRROR_TOLERANCE and monotone
    return {"case": "sc-contact-angle", "passed": bool(passed), "error": neutral, "tolerance": NEUTRAL_TOLERANCE,
            "wall_s": round(sum(r["wall_s"] for r in runs), 2), "ranks": ranks, "resolution": 6, "box": box,
            "mirror_error": mirror, "monotone": monotone,
            "map": [{"component": r["component"], "shift": r["shift"], "theta_A": round(r["theta_A"], 2),
                     "h": round(r["h"], 3), "v_final": r["v_final"]} for r in runs]}


# Trapping against shear: E = pi R^2 sigma (1 - |cos theta|)^2 (the energy to pull a grain
# out of a flat interface; Pieranski 1980); the work of the shear on it over one radius,
# W ~ 6 pi mu (gdot R) R, with gdot from Ca = mu gdot R_d / sigma = 0.1 and R_d = 20.
CAPTURE_TOLERANCE = 0.25  # of R: the captured grain rests this close to its neutral height


def adsorption(ranks=1, G=6.0, R=6, nsteps=6000, L=24, H=40):
    start = 0.5 * H + R + 2  # a gap of 2 spacings above the interface
    r = grain_at_interface(0.0, "A", R=R, H=H, L=L, nsteps=nsteps, ranks=ranks, z0=start, G=G)
    sigma = flat(G, ranks=ranks)["sigma"]
    mu = 1.0 / 6.0  # rho nu, lattice units (in.contact_angle: nu = 1/6, rho ~ 1)
    Ca, Rd = 0.1, 20.0
    gdot = Ca * sigma / (mu * Rd)
    trap = math.pi * R * R * sigma * (1 - abs(math.cos(math.radians(r["theta_A"])))) ** 2
    work = 6 * math.pi * mu * gdot * R * R
    captured = abs(r["h"]) < CAPTURE_TOLERANCE * R
    stays = abs(r["v_final"]) < 1e-3
    return {"case": "sc-adsorption", "passed": bool(captured and stays), "error": abs(r["h"]) / R,
            "tolerance": CAPTURE_TOLERANCE, "wall_s": round(r["wall_s"], 2), "ranks": ranks, "resolution": R,
            "start_gap": 2.0, "h_final": r["h"], "theta_A": r["theta_A"], "sigma": sigma,
            "trap_energy": trap, "shear_work": work, "trap_over_shear": trap / work,
            "z_history": r["z_history"][::2]}


# The same runs with lbmpy (validation/lbmpy_shanchen.py: the model of docs/theory.md built
# from lbmpy's generated kernels): the converged bulk densities, the flat interface's tension
# and a droplet's pressure jump must agree within 1%.
CROSSCHECK_TOLERANCE = 0.01
CROSSCHECK_FLAT = (("exponential", 6.0, 6000), ("exponential", 4.5, 60000), ("density", 3.6, 12000))
CROSSCHECK_DROPLET = (6.0, 10, 3000)


def crosscheck(ranks=1):
    import lbmpy_shanchen
    rows, worst, wall = [], 0.0, 0.0
    for psi_kind, G, steps in CROSSCHECK_FLAT:
        ours = flat(G, nsteps=steps, ranks=ranks, psi=psi_kind)
        t0 = time.perf_counter()
        peer = lbmpy_shanchen.flat_interface(G, psi="exp" if psi_kind == "exponential" else "linear", n=64,
                                             steps=steps, tol=0.0)
        wall += ours["wall_s"] + time.perf_counter() - t0
        diffs = {"rho_major": ours["rho_A_major"] / peer["rho_A_in_A_rich"] - 1,
                 "rho_minor": ours["rho_B_minor"] / peer["rho_B_in_A_rich"] - 1,
                 "sigma": ours["sigma"] / peer["sigma_mech"] - 1}
        worst = max(worst, max(abs(v) for v in diffs.values()))
        rows.append({"psi": psi_kind, "G": G, "steps": steps, "ours": [ours["rho_A_major"], ours["rho_B_minor"],
                     ours["sigma"]], "lbmpy": [float(peer["rho_A_in_A_rich"]), float(peer["rho_B_in_A_rich"]),
                     float(peer["sigma_mech"])], "relative": diffs})
    G, R, steps = CROSSCHECK_DROPLET
    ours = droplet(G, R, nsteps=steps, ranks=ranks)
    t0 = time.perf_counter()
    peer = lbmpy_shanchen.droplet(G, R, n=ours["n"], steps=steps, tol=0.0)
    wall += ours["wall_s"] + time.perf_counter() - t0
    d = {"dp": ours["dp_centre_corner"] / float(peer["delta_p"]) - 1, "R": ours["R"] / float(peer["R_equimolar"]) - 1}
    worst = max(worst, max(abs(v) for v in d.values()))
    rows.append({"droplet": {"G": G, "R0": R, "n": ours["n"], "steps": steps,
                             "ours": [ours["dp_centre_corner"], ours["R"]],
                             "lbmpy": [float(peer["delta_p"]), float(peer["R_equimolar"])], "relative": d}})
    return {"case": "sc-crosscheck", "passed": bool(worst < CROSSCHECK_TOLERANCE), "error": worst,
            "tolerance": CROSSCHECK_TOLERANCE, "wall_s": round(wall, 2), "ranks": ranks, "resolution": 64,
            "runs": rows}


CASES = {"sc-crosscheck": crosscheck, "sc-laplace": laplace, "sc-mass": mass, "sc-contact-angle": contact_angle, "sc-adsorption": adsorption}
