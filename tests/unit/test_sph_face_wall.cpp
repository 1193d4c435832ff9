// Unit tests of the face walls (SphOptions::wall_force = WallForce::Face, pair sphdem
// `wall_force face`; docs/theory.md, "Face walls"): a liquid atom's distance to the wall's
// face from the boundary particles' Shepard share, the face's pressure force and
// compression against the particles' sum form they replace, and the property the face is
// for: an atom in tension is pulled towards the face by its own pressure only, with a
// bounded force normal to the face, not into the gaps of the particles' lattice.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/sph/model.h"
#include "sph_test_cloud.h"

using namespace fluids::sph;

namespace {

constexpr double kRho0 = 1000.0, kDx = 1e-4;

SphModel water(WallForce force) {
  SphOptions o;
  o.eos.rho0 = kRho0;
  o.eos.gamma = 7.0;
  o.eos.B = TaitEos::B_from_sound_speed(kRho0, 10.0, 7.0);
  o.wall_density = WallDensity::Liquid;
  o.wall_force = force;
  SphModel m;
  m.configure(o);
  return m;
}

// A floor of three layers of boundary particles (faces at z = 0) under a liquid block of
// `layers` layers on the simple cubic lattice, n x n wide; the liquid's first layer at
// z = dx/2 (+ lift). Returns the index of the first-layer atom at the middle.
struct Scene {
  test::Cloud c;
  int middle = -1;
  int nwall = 0;
};
Scene floor_scene(int n, int layers, double lift = 0.0, double shift = 0.0) {
  Scene s;
  const double m = kRho0 * kDx * kDx * kDx;
  for (int k = 0; k < 3; k++)
    for (int j = 0; j < n; j++)
      for (int i = 0; i < n; i++) s.c.add(i * kDx, j * kDx, -(k + 0.5) * kDx, m, 3);
  s.nwall = s.c.size();
  for (int k = 0; k < layers; k++)
    for (int j = 0; j < n; j++)
      for (int i = 0; i < n; i++) {
        const bool mid = i == n / 2 && j == n / 2 && k == 0;
        if (mid) s.middle = s.c.size();
        s.c.add(i * kDx + (mid ? shift : 0.0), j * kDx, (k + 0.5) * kDx + (mid ? lift : 0.0), m);
      }
  return s;
}

// one evaluation as pair sphdem runs it, every atom at density rho (P(rho) uniform), the
// walls at the liquid's Shepard density
void evaluate(SphModel &model, test::Cloud &c, double rho) {
  test::ListLayout layout;
  layout.split_walls = true;
  test::evaluate_sums(model, c, rho, 2.0 * 1.5 * kDx * 1.05, layout, false);
}

}  // namespace

// The face of a flat floor: the first-layer atom in the middle of a symmetric scene has the
// normal +z to round-off, and |g_w| h = 0.645 (the particles' share of its colour gradient, the
// half space's W_1D(dx/2) h = 0.62 in the continuum), 0.106 one layer up; the walls at rest:
// their mean velocity zero.
TEST(FaceWall, NormalAndFillOfAFlatFloor) {
  SphModel model = water(WallForce::Face);
  Scene s = floor_scene(11, 4);
  evaluate(model, s.c, kRho0);
  const double h = model.fields().h[s.middle];
  const WallFace &fc = model.wall_faces()[s.middle];
  std::printf("first layer: |g_w| h %.4f, normal %.3g %.3g %.3g\n", fc.gradient * h, fc.n[0], fc.n[1], fc.n[2]);
  EXPECT_NEAR(fc.gradient * h, 0.645, 0.005);
  EXPECT_NEAR(fc.n[2], 1.0, 1e-12);
  EXPECT_NEAR(fc.n[0], 0.0, 1e-12);
  EXPECT_NEAR(fc.n[1], 0.0, 1e-12);
  for (double u : fc.u) EXPECT_EQ(u, 0.0);
  const WallFace &up = model.wall_faces()[s.middle + 11 * 11];  // the second layer's middle
  std::printf("second layer: |g_w| h %.4f\n", up.gradient * h);
  EXPECT_NEAR(up.gradient * h, 0.106, 0.005);
  EXPECT_NEAR(up.n[2], 1.0, 1e-12);
}

// The face's pressure force is the particles' sum form with P_w = P_a projected onto the
// face's normal: at a uniform pressure of either sign the first layer of a flat floor is at
// rest, its lateral force zero to round-off (1e-12 of the push 2 P V |g_w|) and its normal
// force within 0.5% of the push (measured 0.36%: the mirror takes the atom's own Omega and h
// for its images, the liquid above has its own).
TEST(FaceWall, UniformPressureLeavesTheFirstLayerAtRest) {
  for (double rho : {1.002 * kRho0, 0.998 * kRho0}) {
    SphModel model = water(WallForce::Face);
    Scene s = floor_scene(11, 4);
    evaluate(model, s.c, rho);
    const double P = model.eos().pressure(rho, 1.0);
    const double push = 2.0 * std::fabs(P) * s.c.mass[s.middle] / rho * model.wall_faces()[s.middle].gradient;
    std::printf("rho %.4g: P %.4g, push %.4g, f %.4g %.4g %.4g\n", rho, P, push, s.c.fs[3 * s.middle],
                s.c.fs[3 * s.middle + 1], s.c.fs[3 * s.middle + 2]);
    EXPECT_GT(push, 0.0);
    for (int d = 0; d < 2; d++) EXPECT_LT(std::fabs(s.c.fs[3 * s.middle + d]), 1e-12 * push) << rho << " " << d;
    EXPECT_LT(std::fabs(s.c.fs[3 * s.middle + 2]), 0.005 * push) << rho;
  }
}

// Compression: an atom of the first layer moving towards the face at speed u gains density at
// rho |g_w| u from the face (a mirror's pairs), which the liquid above it takes back in a full
// kernel: d rho/dt zero to round-off with the face as with the particles; moving into the
// liquid alone (its liquid neighbours removed), rho |g_w| u exactly (1e-12); along the face,
// nothing from the face (the particles' pairs oscillate with the lattice there).
TEST(FaceWall, CompressionAgainstTheFaceIsTheParticlesNormalShare) {
  const double u = 0.01;  // m/s
  for (WallForce force : {WallForce::Particles, WallForce::Face}) {
    SphModel model = water(force);
    Scene s = floor_scene(11, 4);
    s.c.vs[3 * s.middle + 2] = -u;
    evaluate(model, s.c, kRho0);
    const double scale = kRho0 * u / kDx;
    EXPECT_LT(std::fabs(model.fields().drho[s.middle]), 1e-9 * scale);
  }
  // one atom over the floor, moving down and sideways
  SphModel model = water(WallForce::Face);
  Scene s = floor_scene(11, 0);
  s.c.add(5 * kDx + 0.2 * kDx, 5 * kDx, 0.5 * kDx, kRho0 * kDx * kDx * kDx);
  const int a = s.c.size() - 1;
  s.c.vs[3 * a] = u;
  s.c.vs[3 * a + 2] = -u;
  evaluate(model, s.c, kRho0);
  const WallFace &fc = model.wall_faces()[a];
  const double expect = kRho0 * fc.gradient * (u * fc.n[2] - u * fc.n[0]) / model.fields().omega[a];
  std::printf("lone atom: d rho/dt %.6g, rho |g_w| u_n/Omega %.6g, n = (%.3g, %.3g, %.3g)\n",
              model.fields().drho[a], expect, fc.n[0], fc.n[1], fc.n[2]);
  EXPECT_NEAR(model.fields().drho[a], expect, 1e-12 * std::fabs(expect));
  EXPECT_GT(model.fields().drho[a], 0.0);
}

// What the face is for: the wall holds an atom's tension as the liquid beside it would, and
// only along its normal. A lone atom in tension a quarter of a spacing into the first layer's
// place and a third of a spacing sideways, over a floor at the liquid's Shepard density: the
// face pulls it by 2 V P |g_w|/Omega along the face's normal exactly (1e-12; the lattice tilts
// that normal by 1e-3 here). Boundary particles are never in tension (floored at rho0), so
// their sum form carries only the atom's own half of that pull (measured 0.498 of it: their
// own h and Omega; 1%).
TEST(FaceWall, AnAtomInTensionIsHeldAtItsOwnPressureAlongTheNormal) {
  const double rho = 0.996 * kRho0;  // P = -395 Pa at c = 10 m/s
  double f[2][3], pull = 0.0;
  int k = 0;
  for (WallForce force : {WallForce::Particles, WallForce::Face}) {
    SphModel model = water(force);
    Scene s = floor_scene(11, 0);
    s.c.add(5.33 * kDx, 5 * kDx, 0.25 * kDx, kRho0 * kDx * kDx * kDx);
    const int a = s.c.size() - 1;
    evaluate(model, s.c, rho);
    for (int d = 0; d < 3; d++) f[k][d] = s.c.fs[3 * a + d];
    if (force == WallForce::Face) {
      const WallFace &fc = model.wall_faces()[a];
      const double P = model.eos().pressure(rho, 1.0);
      pull = 2.0 * P * s.c.mass[a] / rho * fc.gradient / model.fields().omega[a];
      std::printf("lone atom in tension: P %.4g Pa, normal (%.3g, %.3g, %.3g), pull %.4g\n", P, fc.n[0], fc.n[1],
                  fc.n[2], pull);
      EXPECT_LT(P, 0.0);
      for (int d = 0; d < 3; d++) EXPECT_NEAR(f[k][d], pull * fc.n[d], 1e-12 * std::fabs(pull));
    }
    k++;
  }
  std::printf("particles f = (%.4g, %.4g, %.4g), face f = (%.4g, %.4g, %.4g)\n", f[0][0], f[0][1], f[0][2], f[1][0],
              f[1][1], f[1][2]);
  EXPECT_NEAR(f[0][2] / pull, 0.5, 0.01);
}
