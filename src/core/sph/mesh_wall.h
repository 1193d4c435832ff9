/* Boundary particles behind a triangle mesh (fix sphdem/wall): the nodes of the liquid's
   particle lattice that lie on the mesh's solid side within a given depth, the layers of
   fixed particles the kernel needs next to a wall. Host-free: the adapter hands in a
   triangle surface in grid coordinates, in which grid node (i, j, k) sits at the integer
   point (i, j, k) (the lattice `sc dx origin ox oy oz` of the liquid, x = (i + o) dx).

   "Behind" is the side opposite the triangles' normals, as for the lattice solids of
   src/core/lb/mesh_solid.h, and it is decided the same way: by the angle-weighted
   pseudo-normal of the feature (face, edge, vertex) nearest the node
   (lb::TriangleSurface::closest), exact for a closed, consistently oriented surface however
   sharp its edges (the corners of a box), and for an open one (a plane across the box) as
   long as the node's nearest point is not on its rim. A node is taken when it lies behind
   at a distance below `depth` (grid spacings) from the surface: only nodes within the
   depth of some triangle can be, so each triangle visits the nodes of its bounding box
   grown by the depth, and no flood fill is needed. Nodes exactly on the surface are in front
   (the liquid's). */
#ifndef FLUIDS_CORE_SPH_MESH_WALL_H
#define FLUIDS_CORE_SPH_MESH_WALL_H

#include <array>
#include <vector>

#include "core/lb/mesh_solid.h"

namespace fluids::sph {

struct WallNodes {
  std::vector<std::array<long, 3>> nodes;  // grid nodes behind, sorted (z, y, x)
};

// The grid nodes n with lo[d] <= n[d] <= hi[d] behind `surf` at a distance in (0, depth).
WallNodes wall_nodes(const lb::TriangleSurface &surf, double depth, const long lo[3], const long hi[3]);

}  // namespace fluids::sph

#endif
