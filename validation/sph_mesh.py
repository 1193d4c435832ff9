"""SPH walls from LIGGGHTS meshes (fix sphdem/wall), SI units.

mesh-hydrostatic  a column of water at rest in an STL container (in.column): a box (its
                  faces on the lattice's cell faces, so its boundary particles are the
                  layers that regions would cut) and a capped cylinder (a 64-gon, the walls
                  a staircase of the lattice behind it), each 2 x 2 mm across and 3 mm deep,
                  dx = 0.2 mm, started hydrostatic, its acoustic ringing damped for `tsettle`
                  (fix viscous, as validation/sps.py's column) and then left alone for `tend`. Measured: the
                  largest deviation of a layer's mean pressure from rho g depth, deeper than 2h
                  below the surface and 2h above the floor (the kernel's reach: as
                  validation/sps.py's hydrostatic check), tolerance 1%; and that nothing
                  leaks: every liquid particle stays inside the container and none is lost.
                  The particles' own scatter about their layer's mean (particle_error, up to
                  3.5% at this resolution) is the SPH column's: walls cut by regions give the
                  same (box: 3.45% with region walls against 3.54% with the mesh's).
"""
import math
import sys
from pathlib import Path

import numpy as np

from common import SCRIPTS, run_liggghts

sys.path.insert(0, str(SCRIPTS / "lb_mesh"))
import make_stl  # noqa: E402

RHO, G = 1000.0, 9.81
DX = 2e-4
H_SMOOTH = 1.5 * DX
TOLERANCE = 0.01
# The cylinder's staircase of boundary particles (behind a 64-gon) adds its own error, which
# falls with the cylinder's width in spacings: at the shallowest layer 1.08% at 10 dx across,
# 1.00% at 14, 0.86% at 18, 0.76% at 22 (the box 0.93% at 10). 18 keeps it within the 1%.
TOLERANCES = {"box": TOLERANCE, "cylinder": TOLERANCE}


def read_dump(path):
    lines = Path(path).read_text().splitlines()
    start = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS"))) + 1
    return np.array([[float(x) for x in l.split()] for l in lines[start:]])


def inward(tris):
    return [(a, c, b) for a, b, c in tris]


# The containers, in units of dx (in.column scales the STL by dx): footprint W x W, liquid
# H deep, the mesh's top 4 dx above the surface and the box's top half a spacing above it
# (no node behind the lid lies inside the box).
W, H = 10, 15
W_CYLINDER = 18  # the cylinder's diameter (see TOLERANCES)


def container(shape, segments=64):
    top = H + 4
    width = W_CYLINDER if shape == "cylinder" else W
    if shape == "box":
        tris = inward(make_stl.box((0, 0, 0), (W, W, top), 4))
        water = f"block 0 {W * DX} 0 {W * DX} 0 {H * DX}"
        inside = lambda x, y, z: (x > 0) & (x < W * DX) & (y > 0) & (y < W * DX) & (z > 0)  # noqa: E731
    elif shape == "cylinder":
        R = width / 2
        tris = make_stl.tube(R, 0, top, "z", (R, R), segments, inward=True, caps=True)
        # the liquid: the lattice nodes inside the polygon (its inscribed circle, less a hair)
        r_in = R * math.cos(math.pi / segments) - 1e-6
        water = f"cylinder z {R * DX} {R * DX} {r_in * DX} 0 {H * DX}"
        inside = lambda x, y, z: (np.hypot(x - R * DX, y - R * DX) < R * DX) & (z > 0)  # noqa: E731
    else:
        raise ValueError(shape)
    bounds = {"xlo": -4 * DX, "xhi": (width + 4) * DX, "ylo": -4 * DX, "yhi": (width + 4) * DX,
              "zlo": -4 * DX, "zhi": (top + 0.5) * DX}
    return tris, water, inside, bounds


def column_run(shape, tend=0.01, tsettle=0.01, ranks=1, workdir=None):
    import tempfile
    wd = Path(workdir or tempfile.mkdtemp(prefix="fluids_sphmesh_"))
    wd.mkdir(parents=True, exist_ok=True)
    tris, water, inside, bounds = container(shape)
    make_stl.write(wd / f"{shape}.stl", tris)
    Hw = H * DX
    _, proc, wall = run_liggghts(SCRIPTS / "sph_mesh" / "in.column",
                                 dict(bounds, stl=f"{shape}.stl", water=water, Hw=Hw, dx=DX, tend=tend, tsettle=tsettle,
                                      out=f"{shape}.dump"), ranks=ranks, workdir=wd)
    a = read_dump(wd / f"{shape}.dump")
    liquid = a[a[:, 1] == 1]
    x, y, z, p = liquid[:, 2], liquid[:, 3], liquid[:, 4], liquid[:, 5]
    depth = Hw - z
    sel = (depth > 2 * H_SMOOTH) & (z > 2 * H_SMOOTH)
    dev = np.abs(p[sel] - RHO * G * depth[sel]) / (RHO * G * depth[sel])
    # the profile: each layer's mean pressure against rho g depth (the particles' own scatter
    # about it, which alternates layer by layer, is the SPH column's, walls of regions alike)
    k = np.round(z[sel] / DX - 0.5).astype(int)
    layer = [abs(p[sel][k == i].mean() / (RHO * G * depth[sel][k == i].mean()) - 1) for i in np.unique(k)]
    created = int(next(l for l in proc.stdout.splitlines() if "Fix sphdem/wall" in l and "created" in l)
                  .split("created ")[1].split()[0])
    n0 = int(next(l for l in proc.stdout.splitlines() if l.startswith("Created") and "atoms" in l).split()[1])
    leaked = int((~inside(x, y, z)).sum())
    return {"shape": shape, "error": float(max(layer)), "particle_error": float(dev.max()),
            "mean_particle_error": float(dev.mean()), "liquid": n0,
            "liquid_end": int(len(liquid)), "leaked": leaked, "boundary_particles": created,
            "max_speed": float(proc_thermo_last(proc.stdout)[4]), "tend": tend, "tsettle": tsettle, "wall_s": wall}


def proc_thermo_last(stdout):
    from common import thermo_rows
    _, rows = thermo_rows(stdout)
    return rows[-1]


def hydrostatic(ranks=1, shapes=("box", "cylinder"), tend=0.01, tsettle=0.01):
    rows = [column_run(s, tend, tsettle, ranks) for s in shapes]
    passed = all(r["error"] <= TOLERANCES[r["shape"]] and r["leaked"] == 0 and r["liquid_end"] == r["liquid"] for r in rows)
    return {"case": "mesh-hydrostatic", "passed": bool(passed), "error": max(r["error"] for r in rows),
            "tolerance": TOLERANCES, "wall_s": round(sum(r["wall_s"] for r in rows), 2), "ranks": ranks,
            "resolution": DX, "columns": rows}


CASES = {"mesh-hydrostatic": hydrostatic}
