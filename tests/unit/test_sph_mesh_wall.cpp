// The rigid motion that carries fix sphdem/wall's boundary particles with a moving mesh
// (src/core/sph/mesh_wall.h): recovered from the mesh's vertices before and after a step,
// exactly (to round-off) for a rigid mesh, flat ones included; a deforming mesh shows as a
// residual.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/sph/mesh_wall.h"

namespace {
using fluids::lb::Triangle;
using fluids::sph::RigidMotion;

// the rotation by `angle` about unit axis n (Rodrigues), then a translation t
RigidMotion motion(const double n[3], double angle, const double t[3]) {
  RigidMotion m;
  const double c = std::cos(angle), s = std::sin(angle);
  const double K[3][3] = {{0, -n[2], n[1]}, {n[2], 0, -n[0]}, {-n[1], n[0], 0}};
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      double K2 = 0.0;
      for (int k = 0; k < 3; k++) K2 += K[a][k] * K[k][b];
      m.R[a][b] = (a == b ? 1.0 : 0.0) + s * K[a][b] + (1 - c) * K2;
    }
  for (int a = 0; a < 3; a++) m.t[a] = t[a];
  return m;
}

std::vector<Triangle> carried(const std::vector<Triangle> &tris, const RigidMotion &m) {
  std::vector<Triangle> out = tris;
  for (std::size_t t = 0; t < tris.size(); t++)
    for (int j = 0; j < 3; j++) m.apply(tris[t].v[j], out[t].v[j]);
  return out;
}

// a cylinder's side, 32 segments, radius 6 about the z axis through (10, 10), 4 high
std::vector<Triangle> cylinder() {
  std::vector<Triangle> tris;
  const int n = 32;
  for (int k = 0; k < n; k++) {
    const double a0 = 2 * M_PI * k / n, a1 = 2 * M_PI * (k + 1) / n;
    const double p0[2] = {10 + 6 * std::cos(a0), 10 + 6 * std::sin(a0)}, p1[2] = {10 + 6 * std::cos(a1), 10 + 6 * std::sin(a1)};
    tris.push_back(Triangle{{{p0[0], p0[1], 0}, {p1[0], p1[1], 0}, {p1[0], p1[1], 4}}});
    tris.push_back(Triangle{{{p0[0], p0[1], 0}, {p1[0], p1[1], 4}, {p0[0], p0[1], 4}}});
  }
  return tris;
}

TEST(SphMeshWall, RigidMotionOfATurningCylinderIsRecovered) {
  const std::vector<Triangle> from = cylinder();
  const double axis[3] = {0.0, 0.6, 0.8}, t[3] = {0.3, -0.2, 0.05};
  for (double angle : {1e-4, 0.01, 0.5, 2.0}) {
    const RigidMotion m = motion(axis, angle, t);
    double residual, moved;
    const RigidMotion fit = fluids::sph::fit_rigid_motion(from, carried(from, m), residual, moved);
    EXPECT_LT(residual, 1e-12) << angle;  // round-off of coordinates ~10
    EXPECT_GT(moved, 0.0);
    for (int a = 0; a < 3; a++) {
      for (int b = 0; b < 3; b++) EXPECT_NEAR(fit.R[a][b], m.R[a][b], 1e-13) << angle;
      EXPECT_NEAR(fit.t[a], m.t[a], 1e-12) << angle;
    }
    EXPECT_NEAR(fit.angle(), angle, 1e-7) << angle;  // acos near 1 loses half the digits
    // a point 3 away from the mesh moves no further than the bound says
    const double x[3] = {10 + 3, 10, 2};
    double y[3];
    fit.apply(x, y);
    const double d = std::sqrt((y[0] - x[0]) * (y[0] - x[0]) + (y[1] - x[1]) * (y[1] - x[1]) + (y[2] - x[2]) * (y[2] - x[2]));
    EXPECT_LE(d, fit.bound(moved, 3.0) + 1e-12) << angle;
  }
}

TEST(SphMeshWall, FlatMeshFixesTheRotationToo) {
  // one square (two triangles) in the plane z = 1, turned about an axis in its plane: the
  // vertices alone leave the rotation about the plane's normal undetermined, the normals fix it
  const std::vector<Triangle> from = {Triangle{{{0, 0, 1}, {2, 0, 1}, {2, 2, 1}}}, Triangle{{{0, 0, 1}, {2, 2, 1}, {0, 2, 1}}}};
  const double axis[3] = {1.0, 0.0, 0.0}, t[3] = {0.0, 0.0, 0.0};
  const RigidMotion m = motion(axis, 0.3, t);
  double residual, moved;
  const RigidMotion fit = fluids::sph::fit_rigid_motion(from, carried(from, m), residual, moved);
  EXPECT_LT(residual, 1e-13);
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) EXPECT_NEAR(fit.R[a][b], m.R[a][b], 1e-13);
}

TEST(SphMeshWall, StandingStillIsTheIdentityAndDeformingShows) {
  const std::vector<Triangle> from = cylinder();
  double residual, moved;
  const RigidMotion still = fluids::sph::fit_rigid_motion(from, from, residual, moved);
  EXPECT_EQ(moved, 0.0);
  EXPECT_EQ(residual, 0.0);
  EXPECT_EQ(still.R[0][0], 1.0);
  EXPECT_EQ(still.t[2], 0.0);
  // stretch the cylinder by 1% in z: no rigid motion fits, the residual says by how much
  std::vector<Triangle> stretched = from;
  for (Triangle &T : stretched)
    for (int j = 0; j < 3; j++) T.v[j][2] *= 1.01;
  fluids::sph::fit_rigid_motion(from, stretched, residual, moved);
  EXPECT_GT(residual, 0.01);  // the tops move 0.04; the best rigid fit splits it
}

}  // namespace

namespace {
// a closed cube of 12 triangles, outward normals
std::vector<fluids::lb::Triangle> cube() {
  using fluids::lb::Triangle;
  const double P[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int F[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::vector<Triangle> out;
  for (const auto &f : F) {
    Triangle T;
    for (int j = 0; j < 3; j++)
      for (int d = 0; d < 3; d++) T.v[j][d] = P[f[j]][d];
    out.push_back(T);
  }
  return out;
}

void reverse(fluids::lb::Triangle &T) {
  for (int d = 0; d < 3; d++) std::swap(T.v[1][d], T.v[2][d]);
}
}  // namespace

TEST(MeshOrientation, ReversedTrianglesAreTurnedBackByTheMajority) {
  // 3 of a cube's 12 triangles reversed (as in an inconsistently exported STL): the walk
  // turns those 3 back, and the surface is the outward cube again
  std::vector<Triangle> tris = cube();
  reverse(tris[1]);
  reverse(tris[6]);
  reverse(tris[11]);
  fluids::lb::TriangleSurface before;
  before.set(tris);
  EXPECT_GT(before.flipped_edges(), 0u);
  EXPECT_EQ(fluids::lb::orient_consistently(tris), 3u);
  fluids::lb::TriangleSurface after;
  after.set(tris);
  EXPECT_EQ(after.flipped_edges(), 0u);
  EXPECT_NEAR(after.signed_volume(), 1.0, 1e-12);  // outward, as most triangles were
  // a consistent surface is left alone; an inward one stays inward
  EXPECT_EQ(fluids::lb::orient_consistently(tris), 0u);
  for (Triangle &T : tris) reverse(T);
  EXPECT_EQ(fluids::lb::orient_consistently(tris), 0u);
  after.set(tris);
  EXPECT_NEAR(after.signed_volume(), -1.0, 1e-12);
}

TEST(MeshOrientation, EachPieceOnItsOwn) {
  // two cubes apart, one with most of its triangles reversed: each keeps its own majority
  std::vector<Triangle> a = cube(), b = cube();
  for (Triangle &T : b)
    for (int j = 0; j < 3; j++) T.v[j][0] += 5.0;
  for (std::size_t t = 0; t < 8; t++) reverse(b[t]);  // 8 of 12: b is now mostly inward
  std::vector<Triangle> both = a;
  both.insert(both.end(), b.begin(), b.end());
  EXPECT_EQ(fluids::lb::orient_consistently(both), 4u);  // b's other 4 join its majority
  fluids::lb::TriangleSurface s;
  s.set(both);
  EXPECT_EQ(s.flipped_edges(), 0u);
  EXPECT_NEAR(s.signed_volume(), 0.0, 1e-12);  // +1 and -1
}
