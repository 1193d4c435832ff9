#!/usr/bin/env python3
"""The mixer's two STL files, in millimetres (in.mixer reads them with `scale 0.001`):

    vessel.stl    a closed cylinder, radius 20, from z = 1 to 31, about the z axis, its
                  normals pointing inward: the liquid fills its inside (the lattice takes the
                  outside of an inward-facing closed mesh for solid)
    impeller.stl  a flat two-bladed paddle, 28 x 3 x 6 (z 5 to 11), a closed cuboid with
                  outward normals: its inside is solid

    python3 make_mixer_stl.py [OUTDIR]

Triangles are about 1-2 mm across (LIGGGHTS bins a mesh's elements by their size).
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "lb_mesh"))
import make_stl  # noqa: E402

VESSEL_R, VESSEL_Z = 20.0, (1.0, 31.0)
IMPELLER_LO, IMPELLER_HI = (-14.0, -1.5, 5.0), (14.0, 1.5, 11.0)


def main():
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent
    make_stl.write(out / "vessel.stl", make_stl.tube(VESSEL_R, *VESSEL_Z, axis="z", centre=(0.0, 0.0), segments=48,
                                                      inward=True, caps=True))
    make_stl.write(out / "impeller.stl", make_stl.box(IMPELLER_LO, IMPELLER_HI, size=2.0))


if __name__ == "__main__":
    main()
