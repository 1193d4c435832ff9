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
#include <cmath>
#include <vector>

#include "core/lb/mesh_solid.h"

namespace fluids::sph {

struct WallNodes {
  std::vector<std::array<long, 3>> nodes;  // grid nodes behind, sorted (z, y, x)
};

// The grid nodes n with lo[d] <= n[d] <= hi[d] behind `surf` at a distance in (0, depth).
WallNodes wall_nodes(const lb::TriangleSurface &surf, double depth, const long lo[3], const long hi[3]);

// A rigid motion x -> R x + t: how a moving mesh (fix move/mesh) carries its boundary
// particles from one step to the next. The particles follow the mesh's own motion instead
// of being made again behind its new position: a mesh moving by a fraction of the spacing
// costs one small fit per step and one update per particle, and the particles keep their
// density and their neighbours.
struct RigidMotion {
  double R[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double t[3] = {0, 0, 0};
  void apply(const double x[3], double out[3]) const {
    for (int a = 0; a < 3; a++) out[a] = R[a][0] * x[0] + R[a][1] * x[1] + R[a][2] * x[2] + t[a];
  }
  // the rotation's angle, radians
  double angle() const;
  // the largest displacement of a point within `reach` of a vertex set whose own largest
  // displacement is `vertex_moved`: a point at distance r from a vertex moves by at most the
  // vertex's displacement plus 2 sin(angle/2) r (the displacement R x + t - x is affine in x)
  double bound(double vertex_moved, double reach) const { return vertex_moved + 2.0 * std::sin(0.5 * angle()) * reach; }
};

// The rigid motion that carries the vertices of `from` onto those of `to` (the same
// triangles in the same order), by least squares: the rotation is the orthogonal polar
// factor of the cross-covariance of the centred vertices (Kabsch), each triangle's unit
// normal adding a point above its centroid so that a flat mesh fixes the rotation too.
// `residual`: the largest distance between a carried vertex and its target (round-off for a
// rigid mesh, the deformation otherwise); `moved`: the vertices' largest displacement.
// A mesh whose triangles are all degenerate or collinear gives residual infinity.
RigidMotion fit_rigid_motion(const std::vector<lb::Triangle> &from, const std::vector<lb::Triangle> &to,
                             double &residual, double &moved);

}  // namespace fluids::sph

#endif
