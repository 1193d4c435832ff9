// Unit tests of the continuum surface force (core/sph/csf.h, SphModel's normals and CSF
// loops) on synthetic particles: the kernel's colour profile, the tangential divergence of a
// linear normal field, the sum form's uniform-pressure identity that the force is built on,
// a flat surface's zero curvature, and a lattice droplet's curvature and net force.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/sph/model.h"
#include "sph_test_cloud.h"

using namespace fluids::sph;

namespace {

constexpr double kRho0 = 1000.0, kDx = 1e-4, kSigma = 0.072;

// fluid atoms (mask 1) of mass rho0 dx^3, all local, with a brute-force half list
struct Cloud : fluids::sph::test::Cloud {
  void add(double px, double py, double pz) { test::Cloud::add(px, py, pz, kRho0 * kDx * kDx * kDx); }
};

// water at c = 10 m/s with the CSF at sigma
SphOptions water_options(double sigma) {
  SphOptions o;
  o.eos.rho0 = kRho0;
  o.eos.gamma = 7.0;
  o.eos.B = TaitEos::B_from_sound_speed(kRho0, 10.0, 7.0);
  o.sigma = sigma;
  o.tension_model = TensionModel::Csf;
  return o;
}

SphModel water(double sigma) {
  SphModel m;
  m.configure(water_options(sigma));
  return m;
}

// one evaluation as pair sphdem runs it, every atom at density rho (P(rho) uniform)
void evaluate(SphModel &model, Cloud &c, double rho) {
  test::evaluate_sums(model, c, rho, 2.0 * 1.5 * kDx * 1.05, {}, true);
}

// a sphere of radius nr dx cut from the simple cubic lattice, centred between sites
Cloud lattice_drop(int nr) {
  Cloud c;
  for (int i = -nr - 1; i <= nr; i++)
    for (int j = -nr - 1; j <= nr; j++)
      for (int k = -nr - 1; k <= nr; k++) {
        const double x = (i + 0.5) * kDx, y = (j + 0.5) * kDx, z = (k + 0.5) * kDx;
        if (x * x + y * y + z * z < nr * nr * kDx * kDx) c.add(x, y, z);
      }
  return c;
}

}  // namespace

// c(delta) = 1/2 + int_0^delta W_1D: one half at the interface (a symmetric kernel), one at a
// support deep (its normalisation; Simpson's rule on 96 x 400 intervals: 1e-8), and depth()
// inverts it to the table's linear interpolation (c is smooth on 1/96 of the support: 1e-4 h).
TEST(CsfProfile, ColourRunsFromOneHalfToOneAcrossTheSupport) {
  CsfProfile p;
  p.build<WendlandC2>();
  EXPECT_DOUBLE_EQ(p.c[0], 0.5);
  EXPECT_NEAR(p.c[CsfProfile::n], 1.0, 1e-8);
  for (double d : {0.1, 0.5, 1.0, 1.7}) {
    const int k = static_cast<int>(d / p.support * CsfProfile::n);
    const double t = d / p.support * CsfProfile::n - k;
    EXPECT_NEAR(p.depth(p.c[k] + t * (p.c[k + 1] - p.c[k])), d, 1e-12) << d;
  }
  EXPECT_EQ(p.depth(0.3), 0.0);
  EXPECT_EQ(p.depth(1.5), p.support);
  CsfProfile cubic;
  cubic.build<CubicSpline>();
  EXPECT_NEAR(cubic.c[CsfProfile::n], 1.0, 1e-8);
}

// For a linear normal field n_b = n_a - G x_ab with G tangential to n_a, M = G L for any
// moment L, and the tangential trace of M L^-1 is trace G exactly (round-off 1e-12), even
// where L has no normal extent (a single shell of neighbours).
TEST(Csf, TangentialDivergenceOfALinearNormalFieldIsItsTrace) {
  const double n[3] = {0.0, 0.6, 0.8};
  const double t1[3] = {1.0, 0.0, 0.0}, t2[3] = {0.0, 0.8, -0.6};
  // G = a t1 t1 + b t2 t2 + c (t1 t2 + t2 t1): trace a + b
  const double a = 3.0, b = -1.25, cc = 0.4;
  double G[9];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      G[3 * i + j] = a * t1[i] * t1[j] + b * t2[i] * t2[j] + cc * (t1[i] * t2[j] + t2[i] * t1[j]);
  // L from neighbours in the tangent plane only (singular in 3D)
  double L[6] = {0, 0, 0, 0, 0, 0}, M[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  const double pts[4][2] = {{1.0, 0.2}, {-0.3, 1.1}, {0.7, -0.9}, {-1.2, -0.4}};
  for (const auto &p : pts) {
    double x[3];
    for (int i = 0; i < 3; i++) x[i] = p[0] * t1[i] + p[1] * t2[i];
    L[0] += x[0] * x[0], L[1] += x[1] * x[1], L[2] += x[2] * x[2];
    L[3] += x[0] * x[1], L[4] += x[0] * x[2], L[5] += x[1] * x[2];
    for (int i = 0; i < 3; i++) {
      double gx = 0.0;
      for (int j = 0; j < 3; j++) gx += G[3 * i + j] * x[j];
      for (int j = 0; j < 3; j++) M[3 * i + j] += gx * x[j];
    }
  }
  EXPECT_NEAR(Csf::tangential_divergence(n, M, L), a + b, 1e-12);
}

// What the force rests on: the sum form's pressure force of a uniform pressure P is exactly
// -2 P V_a g_a, with g_a the colour gradient of the normals pass; so 2 sigma kappa V_a g_a
// holds a drop at P = sigma kappa particle by particle. Lattice drop of R = 6 dx at a uniform
// density: to round-off (1e-12 of the largest force).
TEST(SphCsf, SumFormPressureOfAUniformPressureIsMinusTwoPVg) {
  SphModel model = water(kSigma);
  Cloud c = lattice_drop(6);
  const double rho = 1.001 * kRho0;
  evaluate(model, c, rho);
  const double P = model.eos().pressure(rho, 1.0);
  const SphFields &F = model.fields();
  double fmax = 0.0, dev = 0.0;
  for (int i = 0; i < c.size(); i++)
    for (int d = 0; d < 3; d++) {
      const double expect = -2.0 * P * c.mass[i] / rho * F.colour_grad[3 * i + d];
      fmax = std::fmax(fmax, std::fabs(expect));
      dev = std::fmax(dev, std::fabs(F.fsph[3 * i + d] - expect));
    }
  EXPECT_GT(fmax, 0.0);
  EXPECT_LT(dev, 1e-12 * fmax);
}

// A flat surface has no curvature: the top layer of a 15 x 15 x 6 lattice block, away from its
// edges (4 spacings, beyond the support of 3): kappa 0 and so no force, to round-off against
// the force sigma/dx would give (2 sigma V |g| / dx).
TEST(SphCsf, FlatSurfaceHasNoCurvature) {
  SphModel model = water(kSigma);
  Cloud c;
  for (int i = 0; i < 15; i++)
    for (int j = 0; j < 15; j++)
      for (int k = 0; k < 6; k++) c.add(i * kDx, j * kDx, k * kDx);
  evaluate(model, c, kRho0);
  const int top = (7 * 15 + 7) * 6 + 5;  // i = j = 7, k = 5
  EXPECT_NEAR(c.xs[3 * top + 2], 5 * kDx, 1e-15);
  EXPECT_LT(std::fabs(model.fields().curvature[top]) * kDx, 1e-9);
  const double *g = &model.fields().colour_grad[3 * top];
  const double scale = 2.0 * kSigma * kDx * kDx * std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  EXPECT_GT(scale, 0.0);
  for (int d = 0; d < 3; d++) EXPECT_LT(std::fabs(c.fs[3 * top + d]), 1e-9 * scale);
  // a normal there, pointing out of the liquid
  EXPECT_NEAR(model.fields().normal[3 * top + 2], 1.0, 1e-12);
}

// A lattice droplet of R = 8 dx (2,176 atoms, R_eff = 8.04 dx from its volume): the interface
// curvature, weighted by |g| as the force is, against 2/R_eff (measured +0.98%; 2% bounds
// the bias of the lattice's staircase normals), and the net force zero by the lattice's symmetry
// (round-off against the total |F|), pointing inwards (sum F.x < 0).
TEST(SphCsf, LatticeDropletCurvatureAndNetForce) {
  SphModel model = water(kSigma);
  Cloud c = lattice_drop(8);
  evaluate(model, c, kRho0);
  const SphFields &F = model.fields();
  const double reff = std::cbrt(3.0 * c.size() / (4.0 * M_PI)) * kDx;
  double wk = 0.0, w = 0.0, fsum[3] = {0, 0, 0}, fabs_sum = 0.0, virial = 0.0;
  for (int i = 0; i < c.size(); i++) {
    const double *g = &F.colour_grad[3 * i];
    const double gm = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    if (F.curvature[i] != 0.0) {
      wk += gm * F.curvature[i];
      w += gm;
    }
    for (int d = 0; d < 3; d++) {
      fsum[d] += c.fs[3 * i + d];
      fabs_sum += std::fabs(c.fs[3 * i + d]);
      virial += c.fs[3 * i + d] * c.xs[3 * i + d];
    }
  }
  const double kappa = wk / w;
  std::printf("lattice drop R = 8 dx: kappa R_eff/2 = %.4f\n", kappa * reff / 2);
  EXPECT_NEAR(kappa * reff / 2, 1.0, 0.02);
  for (double s : fsum) EXPECT_LT(std::fabs(s), 1e-12 * fabs_sum);
  EXPECT_LT(virial, 0.0);
}

// `surface_pressure laplace` (SphOptions::laplace_bound): a lattice drop of R = 6 dx in tension
// (every atom at 0.998 rho0, P = -199 Pa at c = 10 m/s; the drop's own Laplace pressure is
// +240 Pa) after one density step that expanded every atom: the atoms with a normal enter the
// momentum equation at their Laplace bound min(0, sigma kappa) where their pressure is below
// it (0 on most of the convex drop; the lattice's staircase corners have negative curvature,
// down to -490 Pa, and keep their pressure where it lies above) or at the step's start where
// that lies above the bound (to 1e-9 Pa), with the step's expansion taken back (their density
// the step's start to round-off, 1e-12); all others keep their tension and their step.
TEST(SphCsf, LaplaceBoundHoldsSurfaceAtomsAtTheirLaplacePressure) {
  SphOptions o = water_options(kSigma);
  o.laplace_bound = true;
  SphModel model;
  model.configure(o);
  ASSERT_TRUE(model.bounds_surface_pressure());
  Cloud c = lattice_drop(6);
  model.resize(c.size());
  c.finish(2.0 * 1.5 * kDx * 1.05);
  const double rho = 0.998 * kRho0, dt = 1e-6, rate = -0.001 * kRho0 / dt;  // a step of -0.1%
  SphFields &F = model.fields();
  for (int i = 0; i < c.size(); i++) F.rho[i] = rho;
  const AtomView atoms = c.atoms();
  const PairLists pairs = c.pairs();
  model.smoothing_lengths(atoms);
  model.density_rate(atoms, pairs);
  for (int i = 0; i < c.size(); i++) F.drho[i] = rate;
  StepClock::Advance advance;
  advance.due = true;
  advance.dt = dt;
  model.update_state(atoms, advance);
  model.surface_normals(atoms, pairs);
  model.bound_surface_pressure(atoms, pairs);
  int bounded = 0, bulk = 0;
  const double p_step = model.eos().pressure(rho + dt * rate, 1.0), p_start = model.eos().pressure(rho, 1.0);
  for (int i = 0; i < c.size(); i++) {
    const double *n = &F.normal[3 * i];
    const double p_force = F.pterm[i] * F.omega[i] * F.rho[i] * F.rho[i];
    const double laplace = std::fmin(0.0, kSigma * F.curvature[i]);
    if ((n[0] != 0.0 || n[1] != 0.0 || n[2] != 0.0) && p_step < laplace) {
      EXPECT_NEAR(p_force, std::fmax(p_start, laplace), 1e-9) << i;
      EXPECT_NEAR(F.rho[i], rho, 1e-12 * rho) << i;
      bounded++;
    } else {
      EXPECT_NEAR(F.rho[i], rho + dt * rate, 1e-12 * rho) << i;
      EXPECT_NEAR(p_force, p_step, 1e-9) << i;
      bulk++;
    }
  }
  std::printf("laplace bound: %d surface atoms bounded, %d bulk atoms in tension\n", bounded, bulk);
  EXPECT_GT(bounded, 0);
  EXPECT_GT(bulk, 0);
}
