// Unit tests of the mesh solids (src/core/lb/mesh_solid.h): the side of a node behind a
// closed or open triangle surface, the flood fill against exact queries, the open rim, and
// the moving surface's incremental update against a fresh classification.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/lb/mesh_solid.h"

using namespace fluids::lb;

namespace {
// A UV sphere of n x 2n quads (two triangles each; pole rows are fans), outward normals.
std::vector<Triangle> sphere(const double c[3], double r, int n) {
  std::vector<Triangle> out;
  auto P = [&](int i, int j, double *p) {
    const double th = M_PI * i / n, ph = M_PI * j / n;
    p[0] = c[0] + r * std::sin(th) * std::cos(ph);
    p[1] = c[1] + r * std::sin(th) * std::sin(ph);
    p[2] = c[2] + r * std::cos(th);
    if (i == 0 || i == n) p[0] = c[0], p[1] = c[1];  // one pole vertex (welded)
  };
  for (int i = 0; i < n; i++)
    for (int j = 0; j < 2 * n; j++) {
      Triangle a, b;
      P(i, j, a.v[0]);
      P(i + 1, j, a.v[1]);
      P(i + 1, (j + 1) % (2 * n), a.v[2]);
      P(i, j, b.v[0]);
      P(i + 1, (j + 1) % (2 * n), b.v[1]);
      P(i, (j + 1) % (2 * n), b.v[2]);
      if (i != n - 1) out.push_back(a);
      if (i != 0) out.push_back(b);
    }
  return out;
}
std::vector<Triangle> flipped(std::vector<Triangle> t) {
  for (Triangle &x : t)
    for (int d = 0; d < 3; d++) std::swap(x.v[1][d], x.v[2][d]);
  return t;
}
BlockNodes block(int nx, int ny, int nz, bool periodic) {
  BlockNodes b;
  b.n[0] = b.N[0] = nx;
  b.n[1] = b.N[1] = ny;
  b.n[2] = b.N[2] = nz;
  for (int d = 0; d < 3; d++) b.periodic[d] = periodic;
  return b;
}
}  // namespace

TEST(MeshSolid, ClosedSphereInsideIsBehindAndFlippedGivesTheOutside) {
  const double c[3] = {7.3, 6.8, 7.1};
  TriangleSurface s;
  s.set(sphere(c, 4.2, 12));
  EXPECT_TRUE(s.closed()) << s.open_edges() << " open, " << s.nonmanifold_edges() << " non-manifold";
  EXPECT_EQ(s.flipped_edges(), 0u);
  EXPECT_GT(s.signed_volume(), 0.0);
  const BlockNodes b = block(15, 14, 16, true);
  MeshSolid m(b);
  std::vector<std::uint8_t> behind;
  int where[3];
  EXPECT_EQ(m.classify(s, behind, where), 0);
  long inside = 0;
  for (int k = -1; k <= b.n[2]; k++)
    for (int j = -1; j <= b.n[1]; j++)
      for (int i = -1; i <= b.n[0]; i++) {
        const double p[3] = {double(b.global(0, i)), double(b.global(1, j)), double(b.global(2, k))};
        const bool exact = s.signed_distance(p) < 0.0;
        ASSERT_EQ(bool(behind[b.index(i, j, k)]), exact) << i << " " << j << " " << k;
        inside += exact && i >= 0 && j >= 0 && k >= 0 && i < b.n[0] && j < b.n[1] && k < b.n[2];
      }
  // the faceted sphere's volume, in nodes, to a few percent
  EXPECT_NEAR(inside / s.signed_volume(), 1.0, 0.05);
  TriangleSurface f;
  f.set(flipped(sphere(c, 4.2, 12)));
  std::vector<std::uint8_t> outside;
  EXPECT_EQ(m.classify(f, outside, where), 0);
  for (int k = 0; k < b.n[2]; k++)
    for (int j = 0; j < b.n[1]; j++)
      for (int i = 0; i < b.n[0]; i++) ASSERT_NE(behind[b.index(i, j, k)], outside[b.index(i, j, k)]);
}

TEST(MeshSolid, OpenPlaneDividesTheBoxAndAnOpenDiskDoesNot) {
  // a plane z = 3.3 across the whole box (normal +z): behind is below it
  std::vector<Triangle> plane(2);
  const double z = 3.3, lo = -0.5, hi = 9.5;
  plane[0] = Triangle{{{lo, lo, z}, {hi, lo, z}, {hi, hi, z}}};
  plane[1] = Triangle{{{lo, lo, z}, {hi, hi, z}, {lo, hi, z}}};
  TriangleSurface s;
  s.set(plane);
  EXPECT_FALSE(s.closed());
  EXPECT_EQ(s.open_edges(), 4u);
  const BlockNodes b = block(10, 10, 10, false);
  MeshSolid m(b);
  std::vector<std::uint8_t> behind;
  int where[3];
  EXPECT_EQ(m.classify(s, behind, where), 0);
  for (int k = 0; k < 10; k++) EXPECT_EQ(behind[b.index(4, 5, k)], k < z ? 1 : 0);
  // a small square in the middle: the region around it is both above and below
  std::vector<Triangle> disk(2);
  disk[0] = Triangle{{{3.2, 3.2, z}, {6.1, 3.2, z}, {6.1, 6.1, z}}};
  disk[1] = Triangle{{{3.2, 3.2, z}, {6.1, 6.1, z}, {3.2, 6.1, z}}};
  s.set(disk);
  EXPECT_GT(m.classify(s, behind, where), 0);
}

TEST(MeshSolid, MovingSurfaceUpdatesOnlyAShellAndMatchesAFreshClassification) {
  const BlockNodes b = block(18, 16, 16, true);
  MeshSolid m(b), fresh(b);
  double c[3] = {8.1, 7.7, 7.9};
  TriangleSurface s;
  s.set(sphere(c, 4.5, 10));
  std::vector<std::uint8_t> behind, ref;
  int where[3];
  m.classify(s, behind, where);
  std::vector<std::size_t> changed;
  std::size_t evaluated = 0, steps = 0, total_changed = 0;
  for (; steps < 40; steps++) {
    // translate by 0.07 and turn about z by 0.02 rad: every vertex moves by at most D
    std::vector<Triangle> t = sphere(c, 4.5, 10);
    const double shift = 0.07 * (steps + 1), a = 0.02 * (steps + 1);
    double D = 0.0;
    std::vector<Triangle> before = steps ? std::vector<Triangle>() : t;
    for (Triangle &x : t)
      for (int v = 0; v < 3; v++) {
        const double rx = x.v[v][0] - c[0], ry = x.v[v][1] - c[1];
        x.v[v][0] = c[0] + shift + std::cos(a) * rx - std::sin(a) * ry;
        x.v[v][1] = c[1] + std::sin(a) * rx + std::cos(a) * ry;
      }
    D = 0.07 + 0.02 * 4.5;  // translation plus the largest arc, a bound on each vertex's move
    s.move(t);
    evaluated += m.update(s, D, behind, changed);
    total_changed += changed.size();
    fresh.classify(s, ref, where);
    ASSERT_EQ(behind, ref) << "step " << steps;
  }
  EXPECT_GT(total_changed, 0u);
  // a shell around the surface, not the block
  EXPECT_LT(double(evaluated) / steps, 0.25 * b.size());
}
