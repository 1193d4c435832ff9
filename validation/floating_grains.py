"""Grains poured onto a pool (input_scripts/grain_wetting/in.floating), SI units.

sph-floating-grains  the stock packing tutorial's insertion (12 grains, d = 0.5 mm, 2500 kg/m3)
                     over an SPH pool with surface tension (sigma 0.072 N/m), six grains at 60
                     and six at 120 degrees (fix sphdem/couple `capillary ... peratomtype
                     interface yes`), inserted 1 ms into the run (docs/validation.md, "Grains
                     poured onto a pool").

The physics: a grain at the surface has the energy sigma pi d^2 [phi^2 - phi (1 + cos theta)]
(phi the liquid's share of its kernel; docs/theory.md, "A grain at the liquid's free surface").
A 120-degree grain (rest at phi = 0.25) meets a barrier of 0.5625 sigma pi d^2 = 3.2e-8 J before
the bulk, about three times what it brings: it turns back, no deeper than the phi at which the
interface has taken its whole budget (kinetic at first contact plus its weight's work). A
60-degree grain's barrier, 0.0625 sigma pi d^2 = 3.5e-9 J, is a third of what it brings: it goes
under.

The reported error is the median 120-degree grain's deepest phi less that energy bound; drag
and buoyancy take ~0.03 and ~0.01 off it (Stokes drag 3 pi mu d v on half the grain over the
~2 mm of the path, 1.6e-9 J; the displaced liquid's weight, 5e-10 J; over dE/dphi ~ 0.95 sigma
pi d^2), so it lies in [-0.08, +0.02] (+0.02: the dump's sampling). A barrier half or twice as
high would put it 0.1-0.2 outside. The median, because a grain pushed by a neighbour's wake
goes deeper than its own budget takes it (one of six in this pour).
"""
import math
import time

import numpy as np

from common import SCRIPTS, run_liggghts

SCRIPT = SCRIPTS / "grain_wetting" / "in.floating"
SIGMA, D, RHOP, G = 0.072, 0.5e-3, 2500.0, 9.81
ZS, HC = 4e-3, 1e-3                 # the pool's surface and the coupling width
MASS = RHOP * math.pi / 6 * D ** 3
AREA = SIGMA * math.pi * D ** 2      # sigma pi d^2, the unit of the interface energy
NATOMS = 1596                        # liquid atoms, walls and the 12 grains once inserted
ANGLE_BY_TYPE = {3: 60.0, 4: 120.0}
TEND, NDUMP = 0.012, 20
GAP_TOL = (-0.08, 0.02)             # the median deepest phi less its bound (module docstring)


def energy(phi, angle):
    """The interface energy of a grain whose kernel holds the share phi of liquid."""
    return AREA * (phi ** 2 - phi * (1 + math.cos(math.radians(angle))))


def thermo(stdout):
    """The thermo rows after the insertion (the run with its 12 grains), by step."""
    rows = {}
    for line in stdout.splitlines():
        w = line.split()
        if len(w) == 12 and w[0].isdigit() and w[2] == str(NATOMS):
            rows[int(w[0])] = np.array([float(x) for x in w])
    return rows


def grains(path):
    """{id: (type, rows of step, z, vz, phi)} from in.floating's grains.dump."""
    lines, out, i = path.read_text().splitlines(), {}, 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            n = int(lines[i + 3])
            for line in lines[i + 9:i + 9 + n]:
                v = line.split()
                out.setdefault(int(v[0]), (int(v[1]), []))[1].append([int(lines[i + 1])] + [float(x) for x in v[2:]])
            i += 9 + n
        else:
            i += 1
    return {k: (t, np.array(r)) for k, (t, r) in out.items()}


def grain_paths(dump):
    """Each grain's path through the surface, from the dump: for a 120-degree grain its deepest
    phi, the energy bound on it, the speed it turns back at and the barrier it met; for a
    60-degree grain its largest phi and lowest height."""
    out = []
    for gid, (gtype, r) in sorted(grains(dump).items()):
        _, z, vz, phi = r.T
        angle = ANGLE_BY_TYPE[gtype]
        wet = np.nonzero(phi > 0)[0]
        rec = {"id": gid, "angle": angle, "wetted": bool(len(wet))}
        if not len(wet):
            out.append(rec)
            continue
        k0 = wet[0]                       # the first dump line with the kernel in the liquid
        rec["v_contact"] = float(vz[k0])
        if angle == 120.0:
            kmax = int(np.argmax(phi))
            budget = 0.5 * MASS * vz[k0] ** 2 + MASS * G * (z[k0] - z[kmax])
            # the deepest phi if the whole budget went into the interface, E(phi) - E(0) = budget
            roots = np.roots([AREA, -AREA * (1 + math.cos(math.radians(angle))), -budget])
            rec.update(phi_deepest=float(phi[kmax]), bound=float(max(roots.real)),
                       v_up=float(vz[kmax:].max()), budget=float(budget),
                       barrier=float(energy(1.0, angle) - energy(0.25, angle)))
        else:
            rec.update(phi_max=float(phi.max()), z_min=float(z.min()))
        out.append(rec)
    return out


def verdict(paths):
    """The checks on the grains' paths: every grain wetted, each 120-degree one turned back
    short of the bulk with less budget than the barrier, each 60-degree one under by h_c, and
    the median 120-degree gap to its energy bound within GAP_TOL."""
    up = [p for p in paths if p["angle"] == 120.0 and p["wetted"]]
    down = [p for p in paths if p["angle"] == 60.0 and p["wetted"]]
    bounced = all(p["phi_deepest"] < 0.99 and p["v_up"] > 0 and p["budget"] < p["barrier"] for p in up)
    under = all(p["phi_max"] > 0.99 and p["z_min"] < ZS - HC for p in down)
    gap = float(np.median([p["phi_deepest"] - p["bound"] for p in up])) if up else float("nan")
    ok = (len(up) + len(down) == len(paths) == 12 and bounced and under
          and GAP_TOL[0] <= gap <= GAP_TOL[1])
    return {"bounced_120": bounced, "under_60": under, "gap": gap, "passed": bool(ok)}


def case(ranks=1):
    """The pour to TEND on `ranks` ranks: the JSON line's numbers."""
    t0 = time.perf_counter()
    workdir, proc, _ = run_liggghts(SCRIPT, {"tend": TEND, "ndump": NDUMP, "nthermo": 100}, ranks=ranks)
    paths = grain_paths(workdir / "grains.dump")
    v = verdict(paths)
    up = [p for p in paths if p["angle"] == 120.0 and p.get("wetted")]
    down = [p for p in paths if p["angle"] == 60.0 and p.get("wetted")]
    return {"case": "sph-floating-grains", "passed": v["passed"], "error": v["gap"],
            "tolerance": list(GAP_TOL), "error_is": "median deepest phi of the 120-degree grains less its energy bound",
            "bounced_120": v["bounced_120"], "under_60": v["under_60"],
            "phi_deepest_120": [round(p["phi_deepest"], 4) for p in up],
            "v_up_120": [round(p["v_up"], 4) for p in up],
            "v_down_60": [round(p["v_contact"], 4) for p in down],
            "inserted": "inserted 12 particle templates" in proc.stdout,
            "wall_s": round(time.perf_counter() - t0, 1), "ranks": ranks, "resolution": "dx 0.5 mm, d 0.5 mm, h_c 1 mm"}


CASES = {"sph-floating-grains": case}
