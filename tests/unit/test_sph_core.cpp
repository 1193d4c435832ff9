// Unit tests of the host-free SPH core: kernels, EOS, drag laws, cell list, pressure gradient.
#include <gtest/gtest.h>

#include <cmath>
#include <array>
#include <random>
#include <vector>

#include "core/sph/cell_list.h"
#include "core/sph/drag.h"
#include "core/sph/eos.h"
#include "core/sph/inlet.h"
#include "core/sph/kernels.h"
#include "core/sph/pressure_gradient.h"

using namespace fluids::sph;

// A kernel must integrate to one over its support; quadrature error of the 20000-point
// radial rule is below 1e-8.
template <class K> double kernel_integral(double h) {
  const int n = 20000;
  const double rmax = K::support * h, dr = rmax / n;
  double s = 0.0;
  for (int i = 0; i < n; i++) {
    const double r = (i + 0.5) * dr;
    s += K::w(r, 1.0 / h) * 4.0 * kPi * r * r * dr;
  }
  return s;
}

TEST(Kernels, NormalisedToOne) {
  EXPECT_NEAR(kernel_integral<WendlandC2>(0.7), 1.0, 1e-7);
  EXPECT_NEAR(kernel_integral<CubicSpline>(1.3), 1.0, 1e-7);
}

// grad_factor * r must equal dW/dr (central difference, error O(dr^2) ~ 1e-9 relative).
template <class K> void check_derivatives() {
  const double h = 0.9;
  for (double r : {0.1, 0.5, 0.95, 1.2, 1.7}) {
    const double dr = 1e-5;
    const double hi = 1.0 / h;
    const double dwdr = (K::w(r + dr, hi) - K::w(r - dr, hi)) / (2 * dr);
    EXPECT_NEAR(K::grad_factor(r, hi) * r, dwdr, 1e-7 * std::fabs(dwdr) + 1e-12);
    const double dh = 1e-5;
    const double dwdh = (K::w(r, 1.0 / (h + dh)) - K::w(r, 1.0 / (h - dh))) / (2 * dh);
    EXPECT_NEAR(K::dw_dh(r, hi), dwdh, 1e-7 * std::fabs(dwdh) + 1e-12);
  }
  for (double r : {0.0, 0.3, 1.1, 1.9, 2.2}) {
    double g, d;
    K::grad_and_dh(r, 1.0 / h, g, d);
    EXPECT_DOUBLE_EQ(g, K::grad_factor(r, 1.0 / h));
    EXPECT_NEAR(d, K::dw_dh(r, 1.0 / h), 1e-14 * (std::fabs(d) + 1));
  }
  EXPECT_EQ(K::w(2.0 * h, 1.0 / h), 0.0);
  EXPECT_EQ(K::grad_factor(2.5 * h, 1.0 / h), 0.0);
  // the pair loops' split: per-atom factor times the function of q, the same values as
  // grad_factor and dw_dh to round-off (expanded polynomials: a few ulps of the terms), and
  // exact zeros at and beyond the support
  for (double r : {0.05, 0.3, 0.899, 0.9, 1.1, 1.5, 1.79, 1.8, 2.2}) {
    const double hi = 1.0 / h, q = r * hi;
    double g, d;
    K::grad_and_dh_shapes(q, 1.0 / q, g, d);
    const double grad = K::grad_scale(hi) * g, dh = K::dh_scale(hi) * d;
    const double scale_g = std::fabs(K::grad_factor(0.0, hi)), scale_d = std::fabs(K::dw_dh(0.0, hi));
    EXPECT_NEAR(grad, K::grad_factor(r, hi), 1e-14 * scale_g) << r;
    EXPECT_NEAR(K::grad_scale(hi) * K::grad_shape(q, 1.0 / q), grad, 1e-15 * scale_g) << r;
    EXPECT_NEAR(dh, K::dw_dh(r, hi), 1e-14 * scale_d) << r;
    if (q >= 2.0) {
      EXPECT_EQ(grad, 0.0);
      EXPECT_EQ(dh, 0.0);
    }
  }
}

TEST(Kernels, DerivativesMatchFiniteDifferences) {
  check_derivatives<WendlandC2>();
  check_derivatives<CubicSpline>();
}

TEST(Eos, PressureInvertsAndHydrostaticIntegrates) {
  TaitEos eos;
  eos.rho0 = 1000;
  eos.gamma = 7;
  eos.B = TaitEos::B_from_sound_speed(1000, 5.0, 7);
  EXPECT_DOUBLE_EQ(eos.pressure(1000, 1.0), 0.0);
  EXPECT_NEAR(eos.density_at_pressure(eos.pressure(1003.0, 0.9), 0.9), 1003.0, 1e-9);
  EXPECT_NEAR(eos.sound_speed(1000, 1.0), 5.0, 1e-12);
  // the state update's one-power form: the same pressure and sound speed to a few ulps
  for (const double rho : {700.0, 998.0, 1003.0, 1100.0})
    for (const double eps : {1.0, 0.6}) {
      double p, c;
      eos.pressure_and_sound_speed(rho, eps, p, c);
      EXPECT_DOUBLE_EQ(p, eos.pressure(rho, eps)) << rho << " " << eps;
      EXPECT_DOUBLE_EQ(c, eos.sound_speed(rho, eps)) << rho << " " << eps;
    }
  // dP/dz = -rho g: integrate numerically through 6 mm and compare to the closed form.
  const double g = 9.81, H = 0.006;
  double depth = 0, p = 0;
  const int n = 100000;
  for (int i = 0; i < n; i++) {
    const double dz = H / n;
    const double rmid = eos.density_at_pressure(p + 0.5 * dz * g * eos.density_at_pressure(p, 1.0), 1.0);
    p += rmid * g * dz;
    depth += dz;
  }
  EXPECT_NEAR(eos.pressure(eos.hydrostatic_density(g, H), 1.0), p, 1e-9 * p);
}

TEST(Drag, StokesAndDiFeliceLimits) {
  const double mu = 8.9e-4, d = 1e-4, rho = 1000;
  EXPECT_NEAR(StokesDrag::beta({1.0, 0.01, d, mu, rho}), 3 * kPi * mu * d, 1e-18);
  // Di Felice at eps = 1 is the Dallavalle drag (0.63 + 4.8/sqrt(Re))^2; check one value.
  const double u = 0.01, re = rho * d * u / mu;
  const double cd = std::pow(0.63 + 4.8 / std::sqrt(re), 2);
  const double f = 0.5 * rho * kPi * d * d / 4 * cd * u * u;
  EXPECT_NEAR(DiFeliceDrag::beta({1.0, u, d, mu, rho}) * u, f, 1e-12 * f);
  // continuity of the Re -> 0 branch
  EXPECT_NEAR(DiFeliceDrag::beta({0.8, 1e-14, d, mu, rho}) / DiFeliceDrag::beta({0.8, 1e-9, d, mu, rho}), 1.0, 2e-3);
  // eps^(-chi) with chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2/2)
  EXPECT_NEAR(DiFeliceDrag::chi(std::pow(10.0, 1.5)), 3.05, 1e-12);
}

TEST(CellList, FindsEveryPairWithinCutoff) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 2.0);
  std::vector<std::array<double, 3>> pts(500);
  std::vector<const double *> ptr;
  for (auto &p : pts) {
    p = {U(rng), U(rng), U(rng)};
    ptr.push_back(p.data());
  }
  CellList cl;
  const double cut = 0.31;
  cl.build(ptr.data(), static_cast<int>(ptr.size()), cut);
  for (int t = 0; t < 50; t++) {
    const double q[3] = {U(rng), U(rng), U(rng)};
    int brute = 0, found = 0;
    for (auto &p : pts)
      if (std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) < cut) brute++;
    cl.for_candidates(q, [&](int j) {
      if (std::hypot(pts[j][0] - q[0], pts[j][1] - q[1], pts[j][2] - q[2]) < cut) found++;
    });
    EXPECT_EQ(found, brute);
  }
}

// Runs: every point within r of a query lies in exactly one run, for cells larger and
// smaller than r, for queries inside and outside the points' box; the runs hold no point
// twice, and (cells a third of r) not much more than the sphere's share (<= 3x here).
TEST(CellList, RunsHoldEveryPointWithinRadiusOnce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 2.0), Q(-1.5, 2.5);
  std::vector<std::array<double, 3>> pts(2000);
  std::vector<const double *> ptr;
  for (auto &p : pts) {
    p = {U(rng), U(rng), U(rng)};
    ptr.push_back(p.data());
  }
  const double r = 0.45;
  for (double cell : {r / 3.0, r, 1.7 * r}) {
    CellList cl;
    cl.build(ptr.data(), static_cast<int>(ptr.size()), cell);
    for (int t = 0; t < 50; t++) {
      const double q[3] = {Q(rng), Q(rng), Q(rng)};
      std::vector<int> seen(pts.size(), 0);
      long in_runs = 0;
      cl.for_runs(q, r, [&](int s0, int s1) {
        ASSERT_LT(s0, s1);
        for (int s = s0; s < s1; s++) seen[cl.order()[s]]++;
        in_runs += s1 - s0;
      });
      int inside = 0;
      for (size_t i = 0; i < pts.size(); i++) {
        EXPECT_LE(seen[i], 1);
        if (std::hypot(pts[i][0] - q[0], pts[i][1] - q[1], pts[i][2] - q[2]) < r) {
          inside++;
          EXPECT_EQ(seen[i], 1) << "point " << i << " within r missing, cell " << cell;
        }
      }
      if (cell < r && inside > 50) EXPECT_LE(in_runs, 3 * inside);
    }
  }
}

// kernel_values (the coupling's vectorised pass) is W of the distances, 0 beyond the support.
TEST(Kernels, KernelValuesMatchTheKernel) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  const int n = 37;
  std::vector<double> x(n), y(n), z(n), w(n);
  for (int k = 0; k < n; k++) x[k] = U(rng), y[k] = U(rng), z[k] = U(rng);
  const double p[3] = {0.2, -0.1, 0.3}, hinv = 1.0 / 1.3;
  kernel_values<WendlandC2>(n, x.data(), y.data(), z.data(), p, hinv, w.data());
  for (int k = 0; k < n; k++) {
    const double r = std::hypot(x[k] - p[0], y[k] - p[1], z[k] - p[2]);
    EXPECT_NEAR(w[k], WendlandC2::w(r, hinv), 1e-15);
    if (r * hinv >= 2.0) EXPECT_EQ(w[k], 0.0);
  }
}

// The corrected difference form of pressure_gradient.h on a jittered simple cubic lattice
// (h = 1.5 dx, Wendland): for a linear pressure field it returns the gradient to round-off
// (the correction is exact for linear fields on any arrangement), also for a kernel cut in
// half by a free surface; the moment matrix of a full kernel on the regular lattice is the
// identity to the lattice's quadrature error (fill 1.004: a few 1e-3).
TEST(PressureGradient, CorrectedDifferenceIsExactForLinearFields) {
  const double dx = 1.0, h = 1.5 * dx, hinv = 1.0 / h;
  const double grad[3] = {0.3, -1.1, 2.5}, p0 = 7.0;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> J(-0.15, 0.15);
  for (double jitter : {0.0, 1.0})
    for (bool halved : {false, true}) {
      Moment m;
      double g[3] = {0.0, 0.0, 0.0};
      const double pa = p0;  // atom a at the origin
      for (int i = -3; i <= 3; i++)
        for (int j = -3; j <= 3; j++)
          for (int k = -3; k <= 3; k++) {
            if (!i && !j && !k) continue;
            if (halved && k > 0) continue;  // nothing above a's layer
            const double xb[3] = {i * dx + jitter * J(rng), j * dx + jitter * J(rng), k * dx + jitter * J(rng)};
            const double r = std::sqrt(xb[0] * xb[0] + xb[1] * xb[1] + xb[2] * xb[2]);
            const double w = -dx * dx * dx * WendlandC2::grad_factor(r, hinv);  // -V_b F
            const double pb = p0 + grad[0] * xb[0] + grad[1] * xb[1] + grad[2] * xb[2];
            m.add(w, -xb[0], -xb[1], -xb[2]);  // x_a - x_b
            for (int c = 0; c < 3; c++) g[c] -= w * (pb - pa) * -xb[c];
          }
      if (!halved && jitter == 0.0) {
        EXPECT_NEAR(m.xx, 1.0, 1e-2);
        EXPECT_NEAR(m.zz, 1.0, 1e-2);
        EXPECT_NEAR(m.xy, 0.0, 1e-12);
      }
      ASSERT_TRUE(m.solve(g));
      for (int c = 0; c < 3; c++) EXPECT_NEAR(g[c], grad[c], 1e-12) << "jitter " << jitter << " halved " << halved;
    }
  Moment singular;  // a lone pair: M has rank one
  singular.add(1.0, 1.0, 0.0, 0.0);
  double g[3] = {1.0, 2.0, 3.0};
  EXPECT_FALSE(singular.solve(g));
  EXPECT_EQ(g[1], 2.0);
}

TEST(PressureGradient, DifferenceShareRampsOverTheFreeSurfaceLayers) {
  EXPECT_EQ(difference_share(0.72), 0.0);   // the surface layer
  EXPECT_EQ(difference_share(0.97), 0.0);
  EXPECT_NEAR(difference_share(0.985), 0.5, 1e-12);  // the layer beneath
  EXPECT_EQ(difference_share(1.004), 1.0);  // bulk
}

// The inlet's columns move at the orifice's speed Q/(pi R^2) whatever the lattice: a 1 mm
// orifice at dx 0.7 mm holds 4 columns (1.96 mm^2 against 0.785), fed at a pitch of 2.5 dx;
// at dx 0.2 mm its 16 columns (0.64 mm^2) are the smaller area, so the pitch stays dx (no
// overlap) and the speed is Q/(16 dx^2). Either way the fed volume is Q t within half a
// layer of particles (N dx^3 / 2).
TEST(Inlet, OrificeSpeedAndPitchCarryTheRate) {
  using fluids::sph::InletColumns;
  const double pi = 3.14159265358979323846, R = 0.5e-3, Q = 100e-6 / 60, axis[3] = {0, 0, 1};
  struct Case { double dx; std::size_t n; double speed, pitch; };
  const Case cases[] = {{7e-4, 4, Q / (pi * R * R), 4 * 7e-4 * 7e-4 * 7e-4 / (pi * R * R)},
                        {2e-4, 16, Q / (16 * 2e-4 * 2e-4), 2e-4}};
  for (const Case &k : cases) {
    InletColumns in;
    ASSERT_TRUE(in.build(axis, R, k.dx, Q));
    ASSERT_EQ(in.columns().size(), k.n);
    EXPECT_NEAR(in.speed() / k.speed, 1.0, 1e-12) << "dx " << k.dx;
    EXPECT_NEAR(in.pitch() / k.pitch, 1.0, 1e-12) << "dx " << k.dx;
    EXPECT_GE(in.pitch(), k.dx);
    const double dt = 0.05 * in.pitch() / in.speed();
    double fed = 0.0, t = 0.0;
    for (int step = 0; step < 20000; step++) {
      t += dt;
      if (in.advance(dt, Q)) in.feed(0.0, [&](const InletColumns::Column &c, double) { fed += c.volume; });
    }
    EXPECT_NEAR(fed, Q * t, 0.5 * k.n * k.dx * k.dx * k.dx) << "dx " << k.dx;
  }
}
