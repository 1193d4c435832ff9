// Unit tests of the SPH surface tension (core/sph/surface_tension.h, SphModel's cohesion
// loop) on synthetic particles: the profile's moments and the sigma relation, the pair force
// the model applies, momentum conservation with walls, and the cubic lattice's planar sums.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <array>
#include <random>
#include <vector>

#include "core/sph/model.h"
#include "sph_test_cloud.h"

using namespace fluids::sph;

namespace {

constexpr double kRho0 = 1000.0, kDx = 1e-4, kSigma = 0.072;

// fluid atoms (mask 1) and boundary particles (mask 3), all local, with a brute-force half
// list of the mobile-mobile and wall-wall pairs and the mobile-wall pairs apart
struct Particles : test::Cloud {
  void add(double px, double py, double pz, bool wall = false) {
    Cloud::add(px, py, pz, kRho0 * kDx * kDx * kDx, wall ? 3 : 1);
  }
  void finish(double reach) {
    test::ListLayout layout;
    layout.split_walls = true;
    Cloud::finish(reach, layout);
  }
};

SphModel water(double sigma, double theta = 90.0) {
  SphOptions o;
  o.eos.rho0 = kRho0;
  o.eos.gamma = 7.0;
  o.eos.B = TaitEos::B_from_sound_speed(kRho0, 10.0, 7.0);
  o.mu = 1e-3;
  o.sigma = sigma;
  o.contact_angle = theta;
  o.tension_model = TensionModel::Cohesion;
  SphModel m;
  m.configure(o);
  return m;
}

// the cohesion forces alone (the other sums are tested in test_sph_model.cpp)
void cohesion(SphModel &model, Particles &p) {
  p.finish(3.3 * kDx);
  for (double &v : p.fs) v = 0.0;
  model.cohesion_forces(p.atoms(), p.pairs());
}

// int_0^1 q^k f(q) dq by Simpson's rule
double moment(int k) {
  const int n = 20000;
  double s = 0.0;
  for (int i = 0; i <= n; i++) {
    const double q = double(i) / n;
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    s += w * std::pow(q, k) * CohesionProfile::f(q);
  }
  return s / (3.0 * n);
}

}  // namespace

// The profile's third moment vanishes (no bulk pressure from the cohesion in a uniform
// liquid) and its fourth is -1/1960, which sets sigma: quadrature to 1e-12.
TEST(SurfaceTension, ProfileMoments) {
  EXPECT_NEAR(moment(3), 0.0, 1e-12);
  EXPECT_NEAR(moment(4), CohesionProfile::moment4, 1e-12);
  EXPECT_NEAR(CohesionProfile::f(CohesionProfile::zero), 0.0, 1e-15);
  EXPECT_EQ(CohesionProfile::f(1.0), 0.0);
  EXPECT_NEAR(CohesionProfile::f(1.0 - 1e-6), 0.0, 1e-11);  // f and f' vanish at r_c
}

// The model's resolved pair force, put into the mean-field (Kirkwood-Buff) relation
// sigma = -(pi/8) n^2 int r^4 F(r) dr with n = rho0/m, gives back the sigma asked for.
TEST(SurfaceTension, MeanFieldSigmaOfTheResolvedForce) {
  for (double dx : {1e-4, 1e-3}) {
    SphModel model = water(kSigma);
    const SurfaceTension &st = model.surface_tension();
    EXPECT_DOUBLE_EQ(st.kappa, 3.0);  // Wendland support 2 x hfactor 1.5
    const double rc = st.kappa * dx, n = 1.0 / (dx * dx * dx);
    const int steps = 20000;
    double s = 0.0;
    for (int i = 0; i <= steps; i++) {
      const double r = rc * i / steps;
      const double w = (i == 0 || i == steps) ? 1 : (i % 2 ? 4 : 2);
      s += w * std::pow(r, 4) * st.force(r, dx);
    }
    s *= rc / (3.0 * steps);
    EXPECT_NEAR(-M_PI / 8.0 * n * n * s / kSigma, 1.0, 1e-10) << "dx " << dx;
  }
}

// Two particles: the force is central, of the profile's magnitude, opposite on the two; a
// boundary particle pulls at (1 + cos theta)/2 of it; no surface tension, no loop.
TEST(SurfaceTension, PairForceAndWallFactor) {
  for (double theta : {0.0, 60.0, 90.0, 120.0, 180.0}) {
    SphModel model = water(kSigma, theta);
    model.resize(4);
    Particles p;
    const double r = 2.2 * kDx;
    p.add(0.0, 0.0, 0.0);
    p.add(r * 0.6, r * 0.8, 0.0);                   // fluid-fluid, attractive (q = 0.73)
    p.add(-1.2 * kDx, 0.0, 0.0, true);              // fluid-wall, repulsive (q = 0.4)
    p.add(20 * kDx, 0.0, 0.0);                      // out of reach
    cohesion(model, p);
    const SurfaceTension &st = model.surface_tension();
    const double fff = st.force(r, kDx), ffw = st.wall_factor * st.force(1.2 * kDx, kDx);
    EXPECT_LT(fff, 0.0);
    EXPECT_NEAR(st.wall_factor, 0.5 * (1 + std::cos(theta * M_PI / 180)), 1e-15);
    EXPECT_NEAR(p.fs[3], fff * 0.6, 1e-12 * std::fabs(fff));
    EXPECT_NEAR(p.fs[4], fff * 0.8, 1e-12 * std::fabs(fff));
    EXPECT_NEAR(p.fs[0], fff * -0.6 + ffw, 1e-12 * std::fabs(fff));
    EXPECT_NEAR(p.fs[1], fff * -0.8, 1e-12 * std::fabs(fff));
    EXPECT_EQ(p.fs[9], 0.0);
  }
  SphModel none = water(0.0);
  EXPECT_EQ(none.surface_tension().sigma, 0.0);
}

// The adhesion in the mean-field limit: a liquid half-space of number density n_f against a
// wall half-space of n_w, each pair exchanging F_fw, has the work of adhesion (the energy per
// area to part them, with F = -dU/dr and int r^3 U dr = (1/4) int r^4 F dr by parts)
//     W = -pi n_f n_w int r^3 U_fw dr = -(pi/4) n_f n_w int r^4 F_fw dr,
// and Young-Dupre asks W = sigma (1 + cos theta). The model's resolved adhesion gives it to
// quadrature error (1e-10) for walls of the liquid's spacing and of a coarser and a finer one
// (the density ratio n_f/n_w in the strength), and W = 0 at 180 degrees.
TEST(SurfaceTension, AdhesionGivesYoungDupre) {
  for (double theta : {0.0, 60.0, 90.0, 120.0, 180.0})
    for (double wall_spacing : {1.0, 1.25, 0.8}) {
      SphModel model = water(kSigma, theta);
      const SurfaceTension &st = model.surface_tension();
      const double dxw = wall_spacing * kDx, rc = st.kappa * kDx;
      const double nf = 1.0 / (kDx * kDx * kDx), nw = 1.0 / (dxw * dxw * dxw);
      const int steps = 20000;
      double s = 0.0;
      for (int i = 0; i <= steps; i++) {
        const double r = rc * i / steps;
        const double w = (i == 0 || i == steps) ? 1 : (i % 2 ? 4 : 2);
        s += w * std::pow(r, 4) * st.adhesion(r, kDx, dxw);
      }
      s *= rc / (3.0 * steps);
      const double work = -M_PI / 4.0 * nf * nw * s;
      EXPECT_NEAR(work / kSigma, 1.0 + std::cos(theta * M_PI / 180.0), 1e-10)
          << "theta " << theta << ", wall spacing " << wall_spacing << " dx";
    }
}

// The adhesion as the model applies it, one liquid atom and one boundary particle in the
// attractive range (q = 0.8): the force on the liquid points at the wall particle (central),
// is (1 + cos theta)/2 n_f/n_w of the liquid pair's at that distance, the wall particle takes
// the opposite (momentum), and it vanishes at 180 degrees (no adhesion).
TEST(SurfaceTension, AdhesionPairForce) {
  for (double theta : {0.0, 60.0, 90.0, 120.0, 180.0})
    for (double wall_spacing : {1.0, 1.25}) {
      SphModel model = water(kSigma, theta);
      model.resize(2);
      Particles p;
      const double r = 2.4 * kDx, dxw = wall_spacing * kDx;
      p.add(0.0, 0.0, 0.0);
      p.Cloud::add(0.0, r * 0.6, -r * 0.8, kRho0 * dxw * dxw * dxw, 3);  // below and aside
      cohesion(model, p);
      const SurfaceTension &st = model.surface_tension();
      const double liquid = st.force(r, kDx);  // attractive: negative along x_ab/r
      ASSERT_LT(liquid, 0.0);
      const double expect = 0.5 * (1.0 + std::cos(theta * M_PI / 180.0)) * std::pow(wall_spacing, 3) * liquid;
      // the force on the liquid atom along x_fw/r = (0, -0.6, 0.8): towards the wall when negative
      EXPECT_NEAR(p.fs[1], -0.6 * expect, 1e-12 * std::fabs(liquid)) << "theta " << theta;
      EXPECT_NEAR(p.fs[2], 0.8 * expect, 1e-12 * std::fabs(liquid)) << "theta " << theta;
      EXPECT_EQ(p.fs[0], 0.0);
      if (theta < 180.0) EXPECT_LT(p.fs[2], 0.0) << "pulled down, at the wall";
      else EXPECT_EQ(p.fs[2], 0.0);
      for (int d = 0; d < 3; d++) EXPECT_NEAR(p.fs[3 + d], -p.fs[d], 1e-15 * std::fabs(liquid));
    }
}

// A jittered block of liquid on a wall of boundary particles: the pair forces are equal and
// opposite, so the forces on all atoms (the walls' included) sum to zero to round-off; the
// boundary-boundary pairs exchange none.
TEST(SurfaceTension, MomentumConservation) {
  SphModel model = water(kSigma, 60.0);
  Particles p;
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int k = -3; k < 7; k++)
    for (int j = 0; j < 8; j++)
      for (int i = 0; i < 8; i++)
        p.add((i + u(gen)) * kDx, (j + u(gen)) * kDx, (k + (k >= 0 ? u(gen) : 0.0)) * kDx, k < 0);
  model.resize(p.size());
  cohesion(model, p);
  double total[3] = {0, 0, 0}, size = 0.0, walls = 0.0;
  for (int i = 0; i < p.size(); i++)
    for (int d = 0; d < 3; d++) {
      total[d] += p.fs[3 * i + d];
      size += std::fabs(p.fs[3 * i + d]);
      if (p.mask[i] & 2) walls += std::fabs(p.fs[3 * i + d]);
    }
  ASSERT_GT(size, 0.0);
  ASSERT_GT(walls, 0.0);
  for (int d = 0; d < 3; d++) EXPECT_LT(std::fabs(total[d]), 1e-13 * size) << "component " << d;
  // a bulk fluid atom of the perfect lattice feels nothing (symmetry): a resting liquid stays
  Particles q;
  for (int k = 0; k < 9; k++)
    for (int j = 0; j < 9; j++)
      for (int i = 0; i < 9; i++) q.add(i * kDx, j * kDx, k * kDx);
  model.resize(q.size());
  cohesion(model, q);
  const int c = 4 * 81 + 4 * 9 + 4;
  for (int d = 0; d < 3; d++) EXPECT_NEAR(q.fs[3 * c + d], 0.0, 1e-12 * size / p.size());
}

// The planar tension of the simple cubic lattice, the mean-field relation's discrete
// counterpart: sigma(n) = -(1/4) n sum_r |r.n| (F/r) ((r.n)^2 - r_t^2/2) over the lattice
// vectors within r_c (each pair crossing a plane of normal n removed from the bulk's virial).
// The mean-field relation assumes a continuum (g(r) = 1); with r_c = 3 dx the lattice's (001)
// face holds 0.671 sigma, (110) 1.017, (111) 1.118, and the orientations' mean is 1.043 sigma,
// the value a droplet cut from the lattice averages over its surface. Reported, and bounded.
TEST(SurfaceTension, CubicLatticePlanarSums) {
  SphModel model = water(kSigma);
  const SurfaceTension &st = model.surface_tension();
  std::vector<std::array<double, 4>> vec;  // r (in dx) and F/r
  for (int i = -3; i <= 3; i++)
    for (int j = -3; j <= 3; j++)
      for (int k = -3; k <= 3; k++) {
        const double r = std::sqrt(double(i * i + j * j + k * k));
        if (r == 0.0 || r >= 3.0) continue;
        vec.push_back({double(i), double(j), double(k), st.force(r * kDx, kDx) / (r * kDx)});
      }
  const double n = 1.0 / (kDx * kDx * kDx);
  auto sigma = [&](double a, double b, double c) {
    const double l = std::sqrt(a * a + b * b + c * c);
    a /= l, b /= l, c /= l;
    double s = 0.0;
    for (const auto &v : vec) {
      const double rn = (v[0] * a + v[1] * b + v[2] * c) * kDx;
      const double r2 = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) * kDx * kDx;
      s += std::fabs(rn) * v[3] * (rn * rn - 0.5 * (r2 - rn * rn));
    }
    return -0.25 * n * s / kSigma;
  };
  const double s001 = sigma(0, 0, 1), s110 = sigma(1, 1, 0), s111 = sigma(1, 1, 1);
  std::mt19937 gen(1);
  std::normal_distribution<double> g;
  double mean = 0.0;
  const int N = 2000;
  for (int k = 0; k < N; k++) mean += sigma(g(gen), g(gen), g(gen)) / N;
  std::printf("  lattice sigma / sigma: (001) %.4f (110) %.4f (111) %.4f, mean over orientations %.4f\n", s001,
              s110, s111, mean);
  EXPECT_NEAR(s001, 0.671, 0.002);
  EXPECT_NEAR(s110, 1.017, 0.002);
  EXPECT_NEAR(s111, 1.118, 0.002);
  EXPECT_NEAR(mean, 1.043, 0.01);
}
