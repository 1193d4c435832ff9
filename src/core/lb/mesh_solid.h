/* Lattice solids from triangle meshes (the host's STL walls, mixers, vessels): which nodes lie
   behind a surface. Host-free: the adapter hands in a plain triangle list in lattice
   coordinates of the global lattice (node g at g, so a box of N nodes spans -1/2 .. N - 1/2).

   "Behind" is the side opposite the triangles' normals (vertex order a, b, c: normal
   (b - a) x (c - a)). A closed mesh with outward normals (the STL convention) makes its
   inside solid; one with inward normals (a vessel given by its inner surface) its outside.
   An open mesh is solid behind it where it divides the lattice (a plane across the box, a
   tube open at periodic faces); where it does not (one can walk around its rim), nodes are
   both in front and behind, and classify() reports them.

   A node's side is that of the nearest point of the surface, through the angle-weighted
   pseudo-normal of the feature (face, edge or vertex) holding it (Baerentzen & Aanaes,
   IEEE TVCG 11 (2005) 243): exact for any node of a closed, consistently oriented surface
   however sharp its edges. classify() computes it only in a band of one node around the
   surface (each triangle visits the nodes of its bounding box) and fills the rest of the
   block by a flood fill from the band (a node farther than one spacing from the surface has
   its six neighbours on its side), seeding a region the band does not reach (a block deep
   inside a vessel wall) with one exact query over all triangles.

   A moving surface: update() re-evaluates only the nodes within the largest vertex
   displacement D since the last classification of the surface's new position: a node can
   change side only if the surface passed through it, and every point the (vertex-wise
   linearly moving) surface swept lies within D of its new position. With D a fraction of a
   spacing that is a thin shell of nodes, not the block. */
#ifndef FLUIDS_CORE_LB_MESH_SOLID_H
#define FLUIDS_CORE_LB_MESH_SOLID_H

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fluids::lb {

struct Triangle {
  double v[3][3];  // vertices a, b, c (lattice coordinates)
};

// A triangle surface with welded vertices (equal coordinates are one vertex), its edges and
// the pseudo-normals of faces, edges and vertices.
class TriangleSurface {
 public:
  // rebuild connectivity and normals
  void set(const std::vector<Triangle> &tris);
  // the same triangles (same order, same connectivity) at new positions
  void move(const std::vector<Triangle> &tris);
  std::size_t size() const { return tris_.size(); }
  const Triangle &triangle(std::size_t t) const { return tris_[t]; }
  // edges used by one triangle (an open rim) and by more than two (not a manifold)
  std::size_t open_edges() const { return open_edges_; }
  std::size_t nonmanifold_edges() const { return nonmanifold_edges_; }
  // edges whose two triangles run through them in the same direction (normals that flip)
  std::size_t flipped_edges() const { return flipped_edges_; }
  bool closed() const { return !tris_.empty() && open_edges_ == 0 && nonmanifold_edges_ == 0; }
  // enclosed volume, positive for outward normals (closed surfaces)
  double signed_volume() const;
  // squared distance from p to triangle t; side: +1 in front of (or on) the surface, -1 behind
  double closest(std::size_t t, const double p[3], int &side) const;
  // signed distance to the whole surface, over all triangles (for seeds and tests)
  double signed_distance(const double p[3]) const;
  // bounding box of triangle t
  void bounds(std::size_t t, double lo[3], double hi[3]) const;
  // the integer nodes [a, b] per axis within `band` of triangle t's bounding box, clipped to
  // [lo, hi]; false if none (the nodes a triangle can be within `band` of)
  bool band_nodes(std::size_t t, double band, const long lo[3], const long hi[3], long a[3], long b[3]) const;

 private:
  void normals();
  std::vector<Triangle> tris_;
  std::vector<std::array<int, 3>> vid_;   // vertex ids of each triangle
  std::vector<std::array<int, 3>> eid_;   // edge ids: edge k joins vertex k and k+1
  std::vector<std::array<double, 3>> fn_, en_, vn_;  // face, edge, vertex pseudo-normals
  std::size_t nvert_ = 0, nedge_ = 0, open_edges_ = 0, nonmanifold_edges_ = 0, flipped_edges_ = 0;
};

// The nodes of one rank's block (owned nodes 0..n-1 and a halo of one, storage as
// Lattice::index) in global lattice coordinates: block index i of dimension d is global
// node lo + i, wrapped across a periodic face; across a non-periodic face it is no node.
struct BlockNodes {
  int n[3] = {0, 0, 0}, lo[3] = {0, 0, 0}, N[3] = {0, 0, 0};
  bool periodic[3] = {false, false, false};
  // global index of block index i (-1 .. n) in dimension d, or -1
  int global(int d, int i) const {
    int g = lo[d] + i;
    if (g < 0 || g >= N[d]) {
      if (!periodic[d]) return -1;
      g = (g + N[d]) % N[d];
    }
    return g;
  }
  std::size_t size() const { return static_cast<std::size_t>(n[0] + 2) * (n[1] + 2) * (n[2] + 2); }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k + 1) * (n[1] + 2) + (j + 1)) * (n[0] + 2) + (i + 1);
  }
};

class MeshSolid {
 public:
  explicit MeshSolid(const BlockNodes &nodes);
  // Every node of the block: behind[s] = 1 where the node lies behind the surface (0 in
  // front, and at the halo across non-periodic faces). Returns the number of nodes found
  // both in front and behind (an open surface that does not divide the block; 0 otherwise),
  // and one of them in `conflict` (global node).
  long classify(const TriangleSurface &surf, std::vector<std::uint8_t> &behind, int conflict[3]);
  // After the surface moved by at most `moved` (lattice units) from where behind[] was
  // computed: re-evaluate the nodes within that distance of its new position, listing the
  // storage nodes whose side changed (behind[] updated). Returns the nodes evaluated.
  std::size_t update(const TriangleSurface &surf, double moved, std::vector<std::uint8_t> &behind,
                     std::vector<std::size_t> &changed);

 private:
  // visit every block node within `band` of each triangle's bounding box, keeping the
  // nearest triangle's squared distance and side; the nodes reached go to touched_
  void rasterise(const TriangleSurface &surf, double band);
  BlockNodes nodes_;
  std::vector<std::vector<int>> inverse_[3];  // per dimension: global index -> block indices
  std::vector<double> best_;                  // per storage node: squared distance (scratch)
  std::vector<std::int8_t> side_;
  std::vector<std::size_t> touched_;
};

}  // namespace fluids::lb

#endif
