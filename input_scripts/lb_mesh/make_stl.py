#!/usr/bin/env python3
"""ASCII STL files for the lattice-mesh scenes (fix lbm/fluid keyword `mesh`).

    make_stl.py tube OUT R X0 X1 [--axis x|y|z] [--centre A B] [--segments N] [--inward] [--caps]
    make_stl.py sphere OUT R CX CY CZ [--segments N]
    make_stl.py box OUT X0 X1 Y0 Y1 Z0 Z1 [--cells N]

tube: a cylinder of radius R along the axis from X0 to X1 (centre A B in the other two
coordinates, in order), N segments around; open unless --caps. Normals point outward (the
STL convention: a capped tube's inside is behind it), inward with --inward (an open pipe
whose outside is behind it: the fluid flows inside).
sphere: a UV sphere of N segments from pole to pole (2N around), outward normals.
box: a closed cuboid (a paddle, a blade with a thickness), each face in N x N cells of two
triangles, outward normals.
Vertices are written with 17 significant digits, so copies of a vertex are the same number.
"""
import argparse
import math


def write(path, tris):
    with open(path, "w") as f:
        f.write("solid mesh\n")
        for a, b, c in tris:
            u = [b[i] - a[i] for i in range(3)]
            v = [c[i] - a[i] for i in range(3)]
            n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
            ln = math.sqrt(sum(x * x for x in n)) or 1.0
            f.write(" facet normal %.9g %.9g %.9g\n  outer loop\n" % tuple(x / ln for x in n))
            for p in (a, b, c):
                f.write("   vertex %.17g %.17g %.17g\n" % tuple(p))
            f.write("  endloop\n endfacet\n")
        f.write("endsolid mesh\n")


def tube(R, x0, x1, axis="z", centre=(0.0, 0.0), segments=64, inward=False, caps=False):
    ax = "xyz".index(axis)
    others = [d for d in range(3) if d != ax]
    ring = [(centre[0] + R * math.cos(2 * math.pi * i / segments), centre[1] + R * math.sin(2 * math.pi * i / segments))
            for i in range(segments)]

    def P(a, b, t):
        p = [0.0, 0.0, 0.0]
        p[ax], p[others[0]], p[others[1]] = t, a, b
        return tuple(p)

    tris = []
    for i in range(segments):
        (a0, b0), (a1, b1) = ring[i], ring[(i + 1) % segments]
        p00, p10, p01, p11 = P(a0, b0, x0), P(a1, b1, x0), P(a0, b0, x1), P(a1, b1, x1)
        # outward for a right-handed (others[0], others[1], axis) frame
        tris += [(p00, p10, p11), (p00, p11, p01)]
    if caps:
        # each cap in rings about a unit apart (LIGGGHTS bins a mesh's elements by their size:
        # a fan of long triangles in a short mesh overflows its bins), coarser inside
        rings = max(1, int(math.ceil(R)))
        for k in range(1, rings + 1):
            n_out = max(8, int(round(segments * k / rings)))
            n_in = max(8, int(round(segments * (k - 1) / rings))) if k > 1 else 1
            out = [(centre[0] + R * k / rings * math.cos(2 * math.pi * i / n_out),
                    centre[1] + R * k / rings * math.sin(2 * math.pi * i / n_out)) for i in range(n_out)]
            if k == rings:
                out = ring if n_out == segments else out
            inn = [tuple(centre)] if k == 1 else [
                (centre[0] + R * (k - 1) / rings * math.cos(2 * math.pi * i / n_in),
                 centre[1] + R * (k - 1) / rings * math.sin(2 * math.pi * i / n_in)) for i in range(n_in)]
            if k == rings and n_out != segments:
                raise ValueError("caps: segments must be a multiple of the ring count's resolution")
            # the band between two rings, triangulated by walking both by angle
            i = j = 0
            if k == 1:
                i = n_in  # the centre: a fan
            while i < n_in or j < n_out:
                ai = (i + 0.5) / n_in if n_in > 1 else 2.0
                aj = (j + 0.5) / n_out
                if j < n_out and (i >= n_in or aj <= ai):
                    a, b, c = inn[i % n_in] if k > 1 else inn[0], out[(j + 1) % n_out], out[j]
                    j += 1
                else:
                    a, b, c = inn[i % n_in], inn[(i + 1) % n_in], out[j % n_out]
                    i += 1
                for t, flip in ((x0, False), (x1, True)):
                    tri = (P(*a, t), P(*b, t), P(*c, t))
                    tris.append((tri[0], tri[2], tri[1]) if flip else tri)
    if (ax == 1) != inward:  # (z, x, y) is right-handed for y: flip to keep the normals outward
        tris = [(a, c, b) for a, b, c in tris]
    return tris


def sphere(R, c, segments=32):
    n = segments

    def P(i, j):
        if i == 0:
            return (c[0], c[1], c[2] + R)
        if i == n:
            return (c[0], c[1], c[2] - R)
        th, ph = math.pi * i / n, math.pi * (j % (2 * n)) / n
        return (c[0] + R * math.sin(th) * math.cos(ph), c[1] + R * math.sin(th) * math.sin(ph), c[2] + R * math.cos(th))

    tris = []
    for i in range(n):
        for j in range(2 * n):
            if i != n - 1:
                tris.append((P(i, j), P(i + 1, j), P(i + 1, j + 1)))
            if i != 0:
                tris.append((P(i, j), P(i + 1, j + 1), P(i, j + 1)))
    return tris


def box(lo, hi, cells=4, size=None):
    """A closed cuboid from lo to hi, each face cells x cells rectangles of two triangles
    (with size: ceil(extent/size) along each edge instead), outward normals."""
    n = [cells] * 3 if size is None else [max(1, math.ceil((hi[d] - lo[d]) / size - 1e-9)) for d in range(3)]
    tris = []
    for d in range(3):
        a, b = (d + 1) % 3, (d + 2) % 3  # (a, b, d) right-handed
        for side, sign in ((lo[d], -1), (hi[d], 1)):
            for i in range(n[a]):
                for j in range(n[b]):
                    def P(u, v):
                        p = [0.0, 0.0, 0.0]
                        p[d] = side
                        p[a] = lo[a] + (hi[a] - lo[a]) * u / n[a]
                        p[b] = lo[b] + (hi[b] - lo[b]) * v / n[b]
                        return tuple(p)
                    q = (P(i, j), P(i + 1, j), P(i + 1, j + 1), P(i, j + 1))  # counter-clockwise about +d
                    t1, t2 = (q[0], q[1], q[2]), (q[0], q[2], q[3])
                    if sign < 0:
                        t1, t2 = (q[0], q[2], q[1]), (q[0], q[3], q[2])
                    tris += [t1, t2]
    return tris


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="shape", required=True)
    t = sub.add_parser("tube")
    t.add_argument("out")
    t.add_argument("R", type=float)
    t.add_argument("x0", type=float)
    t.add_argument("x1", type=float)
    t.add_argument("--axis", default="z", choices=["x", "y", "z"])
    t.add_argument("--centre", type=float, nargs=2, default=[0.0, 0.0])
    t.add_argument("--segments", type=int, default=64)
    t.add_argument("--inward", action="store_true")
    t.add_argument("--caps", action="store_true")
    s = sub.add_parser("sphere")
    s.add_argument("out")
    s.add_argument("R", type=float)
    s.add_argument("c", type=float, nargs=3)
    s.add_argument("--segments", type=int, default=32)
    b = sub.add_parser("box")
    b.add_argument("out")
    b.add_argument("bounds", type=float, nargs=6)
    b.add_argument("--cells", type=int, default=4)
    a = ap.parse_args()
    if a.shape == "tube":
        write(a.out, tube(a.R, a.x0, a.x1, a.axis, a.centre, a.segments, a.inward, a.caps))
    elif a.shape == "sphere":
        write(a.out, sphere(a.R, a.c, a.segments))
    else:
        x0, x1, y0, y1, z0, z1 = a.bounds
        write(a.out, box((x0, y0, z0), (x1, y1, z1), a.cells))


if __name__ == "__main__":
    main()
