#!/usr/bin/env python3
"""The poppy-seed cell's inner surface as an ASCII STL, in mm (in.cell reads it with
`scale 0.001` when run with -var cellmesh 1): the side, a cylinder of radius R from the
floor to the top (open there), the floor at z = 0 with the orifice cut out, and the orifice's
channel of radius r down to z = -depth (open there). Normals point into the cell (a container):
fix sphdem/wall puts the boundary particles behind, outside the liquid. One manifold surface:
the floor's rings share the side's and the channel's vertices. Triangles stay about a
millimetre across (LIGGGHTS bins a mesh's elements by their size).

    make_cell_stl.py OUT [--radius 11.5] [--height 30] [--orifice 0.5] [--depth 1.5] [--segments 128]
"""
import argparse
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "lb_mesh"))
import make_stl  # noqa: E402


def ring(r, n, z):
    return [(r * math.cos(2 * math.pi * i / n), r * math.sin(2 * math.pi * i / n), z) for i in range(n)]


def band(inner, outer):
    """Triangles between two rings (walked by angle), counter-clockwise seen from +z."""
    tris, i, j, ni, no = [], 0, 0, len(inner), len(outer)
    while i < ni or j < no:
        ai, aj = (i + 0.5) / ni, (j + 0.5) / no
        if j < no and (i >= ni or aj <= ai):
            tris.append((inner[i % ni], outer[j % no], outer[(j + 1) % no]))
            j += 1
        else:
            tris.append((inner[i % ni], outer[j % no], inner[(i + 1) % ni]))
            i += 1
    return tris


def tube_inward(r, n, z0, z1, step=1.0):
    """The side of a cylinder from z0 to z1 in bands about `step` high, normals to the axis."""
    k = max(1, int(math.ceil((z1 - z0) / step)))
    tris = []
    for b in range(k):
        lo, hi = ring(r, n, z0 + (z1 - z0) * b / k), ring(r, n, z0 + (z1 - z0) * (b + 1) / k)
        for i in range(n):
            p00, p10, p01, p11 = lo[i], lo[(i + 1) % n], hi[i], hi[(i + 1) % n]
            tris += [(p00, p11, p10), (p00, p01, p11)]  # inward
    return tris


def cell(R=11.5, H=30.0, r=0.5, depth=1.5, segments=128, hole_segments=16):
    tris = tube_inward(R, segments, 0.0, H) + tube_inward(r, hole_segments, -depth, 0.0, step=0.5)
    # the floor: rings about 1 mm apart from the orifice to the side, normals up (+z)
    nrings = max(1, int(round(R - r)))
    radii = [r + (R - r) * k / nrings for k in range(nrings + 1)]
    counts = [hole_segments] + [max(hole_segments, int(round(segments * rk / R))) for rk in radii[1:-1]] + [segments]
    rings = [ring(rk, nk, 0.0) for rk, nk in zip(radii, counts)]
    for a, b in zip(rings[:-1], rings[1:]):
        tris += band(a, b)
    return tris


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--radius", type=float, default=11.5)
    ap.add_argument("--height", type=float, default=30.0)
    ap.add_argument("--orifice", type=float, default=0.5)
    ap.add_argument("--depth", type=float, default=1.5)
    ap.add_argument("--segments", type=int, default=128)
    a = ap.parse_args()
    make_stl.write(a.out, cell(a.radius, a.height, a.orifice, a.depth, a.segments))


if __name__ == "__main__":
    main()
