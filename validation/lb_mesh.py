"""Lattice solids from LIGGGHTS meshes (fix lbm/fluid keyword `mesh`), lattice units.

lb-mesh-pipe    Poiseuille flow through an STL pipe (an open tube, inward normals, periodic
                along its axis), driven by a body force g. The nodes inside the tube are the
                fluid; the lattice wall is their staircase, whose cross-section has the area
                A of those nodes (one node, one unit square; the halfway bounce-back walls
                are the squares' faces). The flow rate is compared with the exact Poiseuille
                flow of a circular pipe of that area, Q = pi g R_s^4/(8 nu), R_s = sqrt(A/pi).
                Then a sphere given as an STL mesh and as a region sphere, where both put the
                same nodes inside, must give the same flow, bit for bit.
lb-mesh-couette a rotating STL cylinder (fix move/mesh rotate) inside a fixed one: the torque
                on the inner one against the exact Couette torque (below).
"""
import math
import re
import sys
from pathlib import Path

import numpy as np

from common import SCRIPTS, run_liggghts
import lb

sys.path.insert(0, str(SCRIPTS / "lb_mesh"))
import make_stl  # noqa: E402

THERMO = re.compile(r"^\s*(\d+)((?:\s+[-+0-9.eE]+){3,})\s*$")


def thermo(stdout):
    return [[float(v) for v in m.group(2).split()] for line in stdout.splitlines() if (m := THERMO.match(line))]


# The staircase of a circle is rougher than the circle of its area: Poiseuille flow in it
# carries less, as a circle of a radius smaller by delta would, Q ~ R^4 giving
# dQ/Q = -4 delta/R (and by Saint-Venant's inequality a circle carries the most of all
# sections of one area, so the sign is fixed). TRT with Lambda = 3/16 puts each straight
# piece of the staircase exactly halfway between nodes, so delta is the staircase's alone,
# and it depends on how the circle sits on the lattice (radius, centre on a node or between
# nodes: W even or odd). Measured (TRT, tau 0.8, 128 segments):
#   R      8.3    10     10.5   12     12.3   14     14.5   16     16.3   16.5   20     20.5   24
#   dQ/Q% -2.37  -2.70  -1.57  -1.90  -2.23  -1.39  -1.55  -1.27  -1.79  -1.43  -1.33  -1.03  -0.99
#   delta  0.049  0.068  0.041  0.057  0.069  0.049  0.056  0.051  0.073  0.059  0.067  0.053  0.059
# so delta <= 0.075 dx, and the tolerance is 4 * 0.075 / R: 1.9% at R = 16 (measured 1.27%),
# 1.5% at R = 20 (1.33%); within the 2% from R = 15 on.
PIPE_DELTA = 0.075
PIPE_CASES_QUICK = (16, 20)
PIPE_CASES_FULL = (8.3, 10, 10.5, 12, 12.3, 14, 14.5, 16, 16.3, 16.5, 20, 20.5, 24)


def pipe_run(R, ranks=1, L=4, tau=0.8, segments=128, workdir=None):
    W = int(math.ceil(2 * R + 4))
    import tempfile
    wd = Path(workdir or tempfile.mkdtemp(prefix="fluids_mesh_"))
    wd.mkdir(parents=True, exist_ok=True)
    make_stl.write(wd / "pipe.stl", make_stl.tube(R, 0.001, L - 0.001, "x", (W / 2, W / 2), segments, inward=True))
    _, proc, wall = run_liggghts(SCRIPTS / "lb_mesh/in.pipe", {"R": R, "L": L, "W": W, "tau": tau}, ranks=ranks,
                                 workdir=wd)
    mass, px = thermo(proc.stdout)[-1][:2]
    field = lb.last_pvti(wd, "pipe")
    fluid = field["solid"] == 0
    A = fluid.sum() / L
    Q = field["velocity"][..., 0][fluid].sum() / L
    nu = (tau - 0.5) / 3
    g = 4 * nu * 0.01 / R ** 2
    Rs = math.sqrt(A / math.pi)
    exact = math.pi * g * Rs ** 4 / (8 * nu)
    return {"R": R, "A": float(A), "R_s": Rs, "Q": float(Q), "Q_exact": exact, "error": float(Q / exact - 1),
            "tolerance": 4 * PIPE_DELTA / R, "momentum": px, "wall_s": wall, "field": field}


def sphere_run(how, ranks=1, workdir=None, R=4.9, c=(8.1, 7.9, 8.3), nsteps=2000):
    import tempfile
    wd = Path(workdir or tempfile.mkdtemp(prefix="fluids_mesh_"))
    wd.mkdir(parents=True, exist_ok=True)
    make_stl.write(wd / "ball.stl", make_stl.sphere(R, c, 64))
    _, proc, wall = run_liggghts(SCRIPTS / "lb_mesh/in.sphere",
                                 {"how": f"{how} ball", "R": R, "CX": c[0], "CY": c[1], "CZ": c[2], "nsteps": nsteps},
                                 ranks=ranks, workdir=wd)
    return lb.last_pvti(wd, "sphere"), thermo(proc.stdout)[-1], wall


def sphere_margin(N=16, R=4.9, c=(8.1, 7.9, 8.3), segments=64):
    """How far the nearest node centre is from the sphere, against how far the faceted STL
    sphere departs from it (R (1 - cos(pi/segments)) at most): where the margin is larger,
    the mesh and the region must put the same nodes inside."""
    g = np.arange(N)
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    r = np.sqrt((X - c[0] + 0.5) ** 2 + (Y - c[1] + 0.5) ** 2 + (Z - c[2] + 0.5) ** 2)
    return float(np.abs(r - R).min()), R * (1 - math.cos(math.pi / segments))


def pipe(ranks=1, full=False):
    rows, wall = [], 0.0
    for R in (PIPE_CASES_FULL if full else PIPE_CASES_QUICK):
        r = pipe_run(R, ranks)
        r.pop("field")
        rows.append(r)
        wall += r["wall_s"]
    mesh, tm, w1 = sphere_run("mesh", ranks)
    region, tr, w2 = sphere_run("solid", ranks)
    margin, facets = sphere_margin()
    same_nodes = bool(np.array_equal(mesh["solid"], region["solid"]))
    same_flow = bool(np.array_equal(mesh["velocity"], region["velocity"]) and tm == tr)
    err = max(abs(r["error"]) for r in rows)
    # one-sided: the staircase carries less than the circle of its area (Saint-Venant)
    passed = all(-r["tolerance"] <= r["error"] <= 0.0 for r in rows) and same_nodes and same_flow and margin > facets
    return {"case": "lb-mesh-pipe", "passed": bool(passed), "error": err,
            "tolerance": max(r["tolerance"] for r in rows), "wall_s": round(wall + w1 + w2, 2), "ranks": ranks,
            "resolution": [r["R"] for r in rows], "pipes": rows,
            "sphere": {"same_nodes": same_nodes, "same_flow": same_flow, "node_margin": margin,
                       "facet_depth": facets, "flux_mesh": tm[1], "flux_region": tr[1]}}


CASES = {"lb-mesh-pipe": pipe}


def couette_exact(R1, R2, nu, omega, H):
    """Torque of the fluid on the inner cylinder (about its axis, sign of omega's opposite)."""
    return -4 * math.pi * nu * omega * R1 ** 2 * R2 ** 2 / (R2 ** 2 - R1 ** 2) * H


def staircase_radius(R, W):
    """Radius of the circle with the area of the nodes whose centres lie within R of the
    cross-section's centre (W/2, W/2): the area the halfway bounce-back walls enclose."""
    g = np.arange(W) + 0.5
    X, Y = np.meshgrid(g, g, indexing="ij")
    return math.sqrt(float((np.hypot(X - W / 2, Y - W / 2) < R).sum()) / math.pi)


# The walls of either cylinder are staircases whose halfway bounce-back faces enclose the
# area of their nodes: the radii are those areas' (staircase_radius). As in the pipe
# (PIPE_DELTA), a staircase wall acts as one displaced into the fluid by delta, 0 <= delta <=
# 0.075 dx: the inner cylinder as R1 + delta, the outer as R2 - delta, which can only raise
# the torque. The tolerance is the torque's rise at delta = 0.075 (one-sided: 2.85% at R1, R2
# = 8, 16; measured +1.12%, i.e. delta = 0.03). A rotating 128-gon moves its nodes only
# where they lie between its facets and its corners (within R (1 - cos(pi/128)) = 0.0024 R of
# the circle): the scene's nodes lie farther, so the covering stays and the torque is
# steady (its last quarter varies by < 1e-9).
COUETTE_CASES_QUICK = ((8, 16),)
COUETTE_CASES_FULL = ((8, 16), (8, 12), (12, 24))


def couette_run(R1, R2, ranks=1, tau=0.8, H=2, uwall=0.01, workdir=None, segments=128):
    import tempfile
    W = int(2 * R2 + 4)
    wd = Path(workdir or tempfile.mkdtemp(prefix="fluids_mesh_"))
    wd.mkdir(parents=True, exist_ok=True)
    make_stl.write(wd / "inner.stl", make_stl.tube(R1, 0.001, H - 0.001, "z", (W / 2, W / 2), segments, caps=True))
    make_stl.write(wd / "outer.stl", make_stl.tube(R2, 0.001, H - 0.001, "z", (W / 2, W / 2), segments, inward=True))
    nu = (tau - 0.5) / 3
    # the torque settles over the viscous time of the gap or of the inner radius, whichever
    # is longer (R1, R2 = 8, 12: still 4e-4 off at 6 gap times, 1e-10 at 4000 steps)
    nsteps = int(round(6 * max(R2 - R1, R1) ** 2 / nu))
    _, proc, wall = run_liggghts(SCRIPTS / "lb_mesh/in.couette",
                                 {"R1": R1, "R2": R2, "H": H, "W": W, "tau": tau, "uwall": uwall, "nsteps": nsteps,
                                  "nthermo": nsteps // 8}, ranks=ranks, workdir=wd)
    rows = thermo(proc.stdout)
    torque = rows[-1][4]
    steady = abs(rows[-1][4] - rows[-3][4]) / abs(torque)
    R1s, R2s = staircase_radius(R1, W), staircase_radius(R2, W)
    omega = uwall / R1
    exact = couette_exact(R1s, R2s, nu, omega, H)
    bound = couette_exact(R1s + PIPE_DELTA, R2s - PIPE_DELTA, nu, omega, H) / exact - 1
    return {"R1": R1, "R2": R2, "R1_s": R1s, "R2_s": R2s, "torque": torque, "exact": exact,
            "exact_nominal": couette_exact(R1, R2, nu, omega, H), "error": torque / exact - 1, "tolerance": bound,
            "unsteadiness": steady, "force": rows[-1][2:4], "wall_s": wall}


def couette(ranks=1, full=False):
    rows = [couette_run(R1, R2, ranks) for R1, R2 in (COUETTE_CASES_FULL if full else COUETTE_CASES_QUICK)]
    passed = all(0.0 <= r["error"] <= r["tolerance"] and r["unsteadiness"] < 1e-6 for r in rows)
    return {"case": "lb-mesh-couette", "passed": bool(passed), "error": max(abs(r["error"]) for r in rows),
            "tolerance": max(r["tolerance"] for r in rows), "wall_s": round(sum(r["wall_s"] for r in rows), 2),
            "ranks": ranks, "resolution": [[r["R1"], r["R2"]] for r in rows], "cylinders": rows}


CASES["lb-mesh-couette"] = couette


def momentum_run(scene, stl, tris, variables, ranks=1, workdir=None):
    """A moving mesh in fluid at rest, periodic box (in.moving_sphere, in.paddle): fluid
    momentum p(n) after n steps plus the impulse the fluid gave the mesh, the sum of its
    force over those steps; returns the drift of that sum relative to the largest momentum,
    the thermo rows (mass, momentum, force, ...), the wall time and (nodes the incremental
    update re-evaluated per LB step, nodes of the lattice)."""
    import tempfile
    wd = Path(workdir or tempfile.mkdtemp(prefix="fluids_mesh_"))
    wd.mkdir(parents=True, exist_ok=True)
    make_stl.write(wd / stl, tris)
    _, proc, wall = run_liggghts(SCRIPTS / "lb_mesh" / scene, variables, ranks=ranks, workdir=wd)
    a = np.array(thermo(proc.stdout))
    m = re.search(r"re-evaluated ([0-9.]+) nodes per LB step \(the lattice has ([0-9]+)\)", proc.stdout)
    updated = (float(m.group(1)), float(m.group(2))) if m else None
    p, F = a[:, 1:4], a[:, 4:7]
    total = p + np.concatenate([np.zeros((1, 3)), np.cumsum(F[1:], axis=0)])
    drift = float(np.abs(total - total[0]).max() / np.abs(p).max())
    return drift, a, wall, updated


def moving_sphere_run(ranks=1, U=0.02, nsteps=400, workdir=None):
    """A sphere pushed through the fluid (fix move/mesh linear)."""
    return momentum_run("in.moving_sphere", "ball.stl", make_stl.sphere(4.3, (8.2, 7.9, 8.1), 24),
                        {"U": U, "nsteps": nsteps}, ranks, workdir)


def paddle_run(ranks=1, nsteps=600, workdir=None):
    """A one-armed paddle turned about the box's axis (fix move/mesh rotate)."""
    return momentum_run("in.paddle", "paddle.stl", make_stl.box((12.6, 10.6, 1.2), (19.4, 13.4, 10.8), 4),
                        {"nsteps": nsteps}, ranks, workdir)
