// Unit tests of the SPH fluid model (core/sph/model.h) on synthetic particles: the sums
// over a half pair list the test builds itself (every pair within the support, once), as
// pair sphdem hands LIGGGHTS's list. All atoms are local: no ghosts, no walls.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core/sph/model.h"
#include "sph_test_cloud.h"

using namespace fluids::sph;

namespace {

using fluids::sph::test::Cloud;

constexpr double kRho0 = 1000.0, kDx = 1e-3;

// A simple cubic block of n^3 atoms of spacing dx, mass rho0 dx^3 (h = 1.5 dx at rho0).
Cloud lattice(int n, double jitter = 0.0, unsigned seed = 1) {
  Cloud c;
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  for (int k = 0; k < n; k++)
    for (int j = 0; j < n; j++)
      for (int i = 0; i < n; i++) c.add((i + u(gen)) * kDx, (j + u(gen)) * kDx, (k + u(gen)) * kDx, kRho0 * kDx * kDx * kDx);
  return c;
}

SphModel water(Viscosity viscosity = Viscosity::Laminar, PressureForm pressure = PressureForm::Sum,
               KernelKind kernel = KernelKind::Wendland) {
  SphOptions o;
  o.eos.rho0 = kRho0;
  o.eos.gamma = 7.0;
  o.eos.B = TaitEos::B_from_sound_speed(kRho0, 10.0, 7.0);
  o.mu = 1e-3;
  o.kernel = kernel;
  o.viscosity = viscosity;
  o.alpha = 0.1;
  o.pressure = pressure;
  SphModel m;
  m.configure(o);
  return m;
}

// The water of the floor tests: the EOS alone (no viscosity), `tension no` with the unfilled
// pores kept; each test adds its own keywords
SphOptions floor_water() {
  SphOptions o;
  o.eos.rho0 = kRho0;
  o.eos.gamma = 7.0;
  o.eos.B = TaitEos::B_from_sound_speed(kRho0, 10.0, 7.0);
  o.tension = false;
  o.unfilled = true;
  return o;
}

// One evaluation as pair sphdem runs it (no density step: the setup's evaluation).
void evaluate(SphModel &model, Cloud &c) {
  model.resize(c.size());
  c.finish(2.0 * 1.5 * kDx * 1.2);  // the support at the largest h of the tests, and room
  const AtomView atoms = c.atoms();
  const PairLists pairs = c.pairs();
  model.smoothing_lengths(atoms);
  model.density_rate(atoms, pairs);
  model.update_state(atoms, StepClock::Advance());
  model.forces(atoms, pairs);
}

int centre_atom(int n) { return (n / 2) * n * n + (n / 2) * n + n / 2; }

}  // namespace

// The fill sum of a bulk atom is sum_b V_b W_ab (without the atom's own share), over the room
// it leaves: the summation density over rho0. Against the same sum evaluated directly, to
// round-off (~150 terms of O(1e-2) each: 1e-13); and against 1, the kernel's integral, to
// the simple cubic lattice's quadrature error (Poisson summation: the kernel's Fourier
// transform at the reciprocal lattice vectors; measured 3.1e-3 at h = 1.5 dx, bounded by 1e-2).
TEST(SphModel, UniformLatticeHasTheReferenceDensity) {
  const int n = 9;
  Cloud c = lattice(n);
  SphModel model = water();
  evaluate(model, c);
  const int a = centre_atom(n);
  const double h = model.fields().h[a], V = kDx * kDx * kDx;
  double sum = 0.0;  // sum over b != a of V W_ab
  for (int b = 0; b < c.size(); b++) {
    if (b == a) continue;
    double r2 = 0.0;
    for (int d = 0; d < 3; d++) r2 += (c.x[a][d] - c.x[b][d]) * (c.x[a][d] - c.x[b][d]);
    sum += V * WendlandC2::w(std::sqrt(r2), 1.0 / h);
  }
  const double self = V * WendlandC2::w(0.0, 1.0 / h);
  std::printf("  fill - direct sum: %.2e; summation density / rho0 - 1: %.2e\n", model.fields().fill[a] - sum / (1.0 - self),
              sum + self - 1.0);
  EXPECT_NEAR(model.fields().fill[a], sum / (1.0 - self), 1e-13);
  EXPECT_NEAR(sum + self, 1.0, 1e-2);  // the summation density over rho0
  EXPECT_NEAR(h, 1.5 * kDx, 1e-15);
  // at rest the density does not change, and the bulk's pressure is zero
  EXPECT_EQ(model.fields().drho[a], 0.0);
  EXPECT_EQ(model.fields().press[a], 0.0);
}

// A linear pressure field P = G (z - z_a), zero at the bulk atom a, set through the density
// (rho from the EOS) with each atom's mass rho dx^3, so that its volume is the lattice's:
// the corrected difference form gives -m/rho grad P at a exactly for a linear field (the
// moment matrix inverts the pair sum), to round-off (bounded by 1e-9 relative: the pair terms
// carry P_b - P_a of ~100 Pa against B = 1.4e4 Pa in rho); the sum form to the lattice's
// moment error (the same quadrature error as the density, 3e-3; bounded by 1e-2) plus the
// variable-h terms (h follows rho, whose spread over the kernel is 1e-5 here).
TEST(SphModel, LinearPressureFieldGivesItsGradient) {
  const int n = 9;
  const double G = -1.0e4;  // Pa/m: about water's hydrostatic gradient
  for (PressureForm form : {PressureForm::Difference, PressureForm::Sum}) {
    Cloud c = lattice(n);
    SphModel model = water(Viscosity::Laminar, form);
    model.resize(c.size());
    const int a = centre_atom(n);
    const double za = c.xs[3 * a + 2];
    for (int i = 0; i < c.size(); i++) {
      model.fields().rho[i] = model.eos().density_at_pressure(G * (c.xs[3 * i + 2] - za), 1.0);
      c.mass[i] = model.fields().rho[i] * kDx * kDx * kDx;
    }
    evaluate(model, c);
    const double expected = -c.mass[a] / model.fields().rho[a] * G;
    const double *fa = &model.fields().fsph[3 * a];
    std::printf("  %s form: force / (-m grad P / rho) - 1 = %.2e, transverse %.2e\n",
                form == PressureForm::Difference ? "difference" : "sum", fa[2] / expected - 1.0,
                std::fmax(std::fabs(fa[0]), std::fabs(fa[1])) / std::fabs(expected));
    const double tolerance = form == PressureForm::Difference ? 1e-9 : 1e-2;
    EXPECT_NEAR(fa[2], expected, tolerance * std::fabs(expected));
    EXPECT_NEAR(fa[0], 0.0, 1e-9 * std::fabs(expected));  // the lattice's symmetry
    EXPECT_NEAR(fa[1], 0.0, 1e-9 * std::fabs(expected));
  }
}

// Pair forces are equal and opposite in the sum form, with every viscosity: the total force
// on a jittered, moving, compressed cloud vanishes to round-off (bounded by 1e-13 of the
// sum of |f|: ~10^4 pair terms added at 1e-16 each).
TEST(SphModel, SumFormConservesMomentum) {
  for (Viscosity visc : {Viscosity::Laminar, Viscosity::Stress, Viscosity::Artificial})
    for (KernelKind kernel : {KernelKind::Wendland, KernelKind::CubicSpline}) {
      Cloud c = lattice(7, 0.2, 3);
      std::mt19937 gen(7);
      std::uniform_real_distribution<double> u(-0.1, 0.1), r(0.99, 1.02);
      SphModel model = water(visc, PressureForm::Sum, kernel);
      model.resize(c.size());
      for (int i = 0; i < c.size(); i++) {
        for (int d = 0; d < 3; d++) c.vs[3 * i + d] = u(gen);
        model.fields().rho[i] = kRho0 * r(gen);
      }
      evaluate(model, c);
      double total[3] = {0, 0, 0}, size = 0.0;
      for (int i = 0; i < c.size(); i++)
        for (int d = 0; d < 3; d++) {
          total[d] += c.fs[3 * i + d];
          size += std::fabs(c.fs[3 * i + d]);
        }
      ASSERT_GT(size, 0.0);
      std::printf("  |sum f| / sum |f| = %.2e\n", std::fmax(std::fabs(total[0]), std::fmax(std::fabs(total[1]), std::fabs(total[2]))) / size);
      for (int d = 0; d < 3; d++) EXPECT_LT(std::fabs(total[d]), 1e-13 * size) << "component " << d;
    }
}

// Omega = 1 - (dh/drho) d rho_sum/dh (Springel & Hernquist 2002; Price 2012), with
// rho_sum(h) = sum_b m_b W(r_ab, h) and dh/drho = -h/(3 rho): against a central difference of
// rho_sum in h on a jittered cloud (where Omega differs from 1 by percent). The difference's
// error is (dh)^2/6 rho_sum''' ~ 1e-10 relative at dh = 1e-5 h; bounded by 1e-8.
TEST(SphModel, OmegaMatchesAFiniteDifferenceOfTheDensitySum) {
  for (KernelKind kernel : {KernelKind::Wendland, KernelKind::CubicSpline}) {
    Cloud c = lattice(9, 0.3, 11);
    SphModel model = water(Viscosity::Laminar, PressureForm::Sum, kernel);
    evaluate(model, c);
    const int a = centre_atom(9);
    const double h = model.fields().h[a], rho = model.fields().rho[a];
    auto rho_sum = [&](double hh) {
      double s = 0.0;
      for (int b = 0; b < c.size(); b++) {
        double r2 = 0.0;
        for (int d = 0; d < 3; d++) r2 += (c.x[a][d] - c.x[b][d]) * (c.x[a][d] - c.x[b][d]);
        const double r = std::sqrt(r2);
        s += c.mass[b] * (kernel == KernelKind::Wendland ? WendlandC2::w(r, 1.0 / hh) : CubicSpline::w(r, 1.0 / hh));
      }
      return s;
    };
    const double dh = 1e-5 * h;
    const double drho_dh = (rho_sum(h + dh) - rho_sum(h - dh)) / (2.0 * dh);
    const double omega_fd = 1.0 + h / (3.0 * rho) * drho_dh;
    std::printf("  Omega %.6f, minus its finite difference: %.2e\n", model.fields().omega[a], model.fields().omega[a] - omega_fd);
    EXPECT_NEAR(model.fields().omega[a], omega_fd, 1e-8);
    EXPECT_GT(std::fabs(omega_fd - 1.0), 1e-3);  // the cloud tests the correction
  }
}

// A uniform expansion u = s x: continuity gives d rho/dt = -rho div u = -3 s rho. The SPH
// rate (1/Omega) sum_b m_b u_ab . grad W_ab at a bulk atom of the lattice is that times the
// lattice's moment (the same quadrature error as the density: bounded by 1e-2).
TEST(SphModel, DensityRateOfAUniformExpansion) {
  const int n = 9;
  const double s = 10.0;  // 1/s
  Cloud c = lattice(n);
  for (int i = 0; i < c.size(); i++)
    for (int d = 0; d < 3; d++) c.vs[3 * i + d] = s * c.xs[3 * i + d];
  SphModel model = water();
  evaluate(model, c);
  const int a = centre_atom(n);
  std::printf("  d rho/dt / (-3 s rho0) - 1 = %.2e\n", model.fields().drho[a] / (-3.0 * s * kRho0) - 1.0);
  EXPECT_NEAR(model.fields().drho[a] / (-3.0 * s * kRho0), 1.0, 1e-2);
}

// The step clock with substeps 3: fluid steps at the multiples of 3, each standing for the
// steps to the next; the density advances by the time since the last density step.
TEST(SphModel, StepClockAdvancesOverTheFluidStep) {
  StepClock clock;
  clock.substeps = 3;
  EXPECT_TRUE(clock.fluid_step(7, true));  // setup evaluates always
  EXPECT_FALSE(clock.fluid_step(7, false));
  EXPECT_TRUE(clock.fluid_step(9, false));
  EXPECT_EQ(clock.fluid_weight(9), 3);
  EXPECT_EQ(clock.fluid_weight(7), 2);
  StepClock::Advance a = clock.density_evaluation(0, true, 0.1);  // setup: no rate yet
  EXPECT_FALSE(a.due);
  for (int step = 1; step <= 3; step++) clock.begin_step(0.1);
  a = clock.density_evaluation(3, false, 0.1);
  EXPECT_TRUE(a.due);
  EXPECT_NEAR(a.dt, 0.3, 1e-15);
  EXPECT_EQ(clock.density_step, 3);
  EXPECT_EQ(clock.since_density_step, 0.0);
}

namespace {
// The difference form with pressure diffusion delta (core/sph/pressure_diffusion.cpp), atoms at
// rest with the pressure p(x) set through their densities (mass rho dx^3: the lattice's volume
// each); two evaluations, so that the second's density rate reads the first's gradient. At rest
// continuity gives nothing: the density rate is the diffusion's alone.
template <class Pressure>
SphModel diffused(Cloud &c, double delta, Pressure p) {
  SphOptions o = water(Viscosity::Laminar, PressureForm::Difference).options();
  o.diffusion = delta;
  SphModel model;
  model.configure(o);
  model.resize(c.size());
  for (int i = 0; i < c.size(); i++) {
    model.fields().rho[i] = model.eos().density_at_pressure(p(&c.xs[3 * i]), 1.0);
    c.mass[i] = model.fields().rho[i] * kDx * kDx * kDx;
  }
  evaluate(model, c);
  evaluate(model, c);
  return model;
}
}  // namespace

// A linear pressure field (about water's hydrostatic gradient) on a jittered lattice: the
// diffusion's bracket (P_b - P_a) + grad P_a . x_ab vanishes pair by pair where grad P_a is
// the corrected gradient, so a resting column is left at rest. Bounded by 1e-9 of the rate
// that the same amplitude (G dx) gets as an odd-even mode (round-off of ~100 Pa differences
// through the EOS: measured ~1e-12).
TEST(SphModel, PressureDiffusionLeavesALinearFieldAlone) {
  const int n = 9;
  const double G = -1.0e4, delta = 0.1;
  Cloud lin = lattice(n, 0.2, 5);
  const int a = centre_atom(n);
  const double za = lin.xs[3 * a + 2];
  SphModel model = diffused(lin, delta, [&](const double *x) { return G * (x[2] - za); });
  Cloud alt = lattice(n);
  SphModel mode = diffused(alt, delta, [&](const double *x) {
    return G * kDx * (static_cast<int>(std::lround(x[2] / kDx)) % 2 ? 1.0 : -1.0);
  });
  ASSERT_GT(model.fields().diff_share[a], 0.0);  // the jittered bulk atom's kernel is full
  const double scale = std::fabs(mode.fields().drho[a]);
  double worst = 0.0;
  for (int i = 0; i < lin.size(); i++)
    if (model.fields().diff_share[i] > 0.0) worst = std::fmax(worst, std::fabs(model.fields().drho[i]));
  std::printf("  linear field: largest |d rho/dt| / odd-even rate = %.2e\n", worst / scale);
  EXPECT_LT(worst, 1e-9 * scale);
}

// The odd-even mode P = P0 (-1)^k on a regular lattice, a null mode of the difference form's
// gradient (the corrected gradient there is zero, measured below): the diffusion is the SPH
// Laplacian, d P_a/dt = delta c0 sum_b hbar V_b (-2 F_ab)(P_b - P_a), pulling P_a toward
// its neighbours. Against that sum evaluated here, to round-off (1e-9); its damping rate is
// (Nyquist wavenumber h)^2 = (1.5 pi)^2 = 22 times delta c0/h for the continuum Laplacian, and
// the kernel's Laplacian sees a third of it at that scale: measured 6.46 delta c0/h, within
// 6-7 (the figure docs/theory.md quotes).
TEST(SphModel, PressureDiffusionDampsTheOddEvenMode) {
  const int n = 9;
  const double P0 = 1.0, delta = 0.01;
  Cloud c = lattice(n);
  auto sign = [](const double *x) { return static_cast<int>(std::lround(x[2] / kDx)) % 2 ? 1.0 : -1.0; };
  SphModel model = diffused(c, delta, [&](const double *x) { return P0 * sign(x); });
  const int a = centre_atom(n);
  const SphFields &f = model.fields();
  EXPECT_NEAR(f.grad_p[3 * a + 2], 0.0, 1e-9 * P0 / kDx);  // invisible to the gradient
  const double c0 = model.eos().sound_speed_ref();
  double expected = 0.0;  // d P_a / dt
  for (int b = 0; b < c.size(); b++) {
    if (b == a) continue;
    double r2 = 0.0;
    for (int d = 0; d < 3; d++) r2 += (c.x[a][d] - c.x[b][d]) * (c.x[a][d] - c.x[b][d]);
    const double r = std::sqrt(r2);
    if (r >= 2.0 * std::fmax(f.h[a], f.h[b])) continue;
    const double F = 0.5 * (WendlandC2::grad_factor(r, f.hinv[a]) + WendlandC2::grad_factor(r, f.hinv[b]));
    expected += delta * c0 * 0.5 * (f.h[a] + f.h[b]) * c.mass[b] / f.rho[b] * -2.0 * F *
                (model.eos().pressure(f.rho[b], 1.0) - model.eos().pressure(f.rho[a], 1.0));
  }
  const double cs = model.eos().sound_speed(f.rho[a], 1.0);
  const double measured = f.drho[a] * cs * cs;
  const double pa = model.eos().pressure(f.rho[a], 1.0);
  const double factor = -measured / pa / (delta * c0 / f.h[a]);
  std::printf("  odd-even mode: dP/dt / expected - 1 = %.2e, damping rate = %.2f delta c0/h\n",
              measured / expected - 1.0, factor);
  EXPECT_NEAR(measured, expected, 1e-9 * std::fabs(expected));
  EXPECT_GT(factor, 6.0);
  EXPECT_LT(factor, 7.0);
}

// tension no with `unfilled`: a lone atom (eps 1, floor rho0) that continuity expands by 30%
// stays at the floor (P = 0) and keeps 0.3 rho0 unfilled; liquid coming back first fills
// that share (0.2 rho0: still at the floor, P = 0, 0.1 unfilled) and only then raises the
// density and the pressure (another 0.2 rho0: rho = 1.1 rho0). Without it the floor forgets
// the expansion and the same return gives 1.2 rho0 at once.
TEST(SphModel, UnfilledPoresFillBeforeThePressureRises) {
  for (bool keep : {true, false}) {
    Cloud c;
    c.add(0.0, 0.0, 0.0, kRho0 * kDx * kDx * kDx);
    SphOptions o = floor_water();
    o.unfilled = keep;
    SphModel m;
    m.configure(o);
    m.resize(c.size());
    c.finish(3.0 * kDx);
    const AtomView atoms = c.atoms();
    m.smoothing_lengths(atoms);
    m.update_state(atoms, StepClock::Advance());
    SphFields &f = m.fields();
    const double dt = 1e-4;
    const StepClock::Advance step{true, dt};
    const double rates[3] = {-0.3, 0.2, 0.2};
    const double rho_keep[3] = {1.0, 1.0, 1.1}, unfilled_keep[3] = {0.3, 0.1, 0.0};
    const double rho_forget[3] = {1.0, 1.2, 1.4};
    for (int k = 0; k < 3; k++) {
      f.drho[0] = rates[k] * kRho0 / dt;
      m.update_state(atoms, step);
      EXPECT_NEAR(f.rho[0], (keep ? rho_keep[k] : rho_forget[k]) * kRho0, 1e-9 * kRho0) << keep << " " << k;
      EXPECT_NEAR(f.unfilled[0], keep ? unfilled_keep[k] * kRho0 : 0.0, 1e-9 * kRho0) << keep << " " << k;
      if (f.rho[0] <= kRho0) EXPECT_EQ(f.press[0], 0.0);
      else EXPECT_GT(f.press[0], 0.0);
    }
  }
}

// `unfilled kernel`: the unfilled share bounded by the kernel's empty share. A lone atom (eps 1)
// whose kernel is 80% full of liquid (fill 0.8) and that continuity expands by 30% keeps only
// 0.2 rho0 unfilled (yes: 0.3); liquid coming back 0.2 rho0 fills it (at the floor, P = 0),
// and the next 0.2 raises the density to 1.2 rho0 (yes: 1.1). With an empty kernel (fill 0)
// the bound is the whole floor and nothing changes against `unfilled yes`.
TEST(SphModel, UnfilledKernelBoundsTheShareByTheKernelsEmptyShare) {
  for (double fill : {0.8, 0.0}) {
    Cloud c;
    c.add(0.0, 0.0, 0.0, kRho0 * kDx * kDx * kDx);
    SphOptions o = floor_water();
    o.unfilled_kernel = true;
    SphModel m;
    m.configure(o);
    m.resize(c.size());
    c.finish(3.0 * kDx);
    const AtomView atoms = c.atoms();
    m.smoothing_lengths(atoms);
    m.update_state(atoms, StepClock::Advance());
    SphFields &f = m.fields();
    const double dt = 1e-4;
    const StepClock::Advance step{true, dt};
    const double rates[3] = {-0.3, 0.2, 0.2};
    const double rho_bounded[3] = {1.0, 1.0, 1.2}, unfilled_bounded[3] = {0.2, 0.0, 0.0};
    const double rho_free[3] = {1.0, 1.0, 1.1}, unfilled_free[3] = {0.3, 0.1, 0.0};
    for (int k = 0; k < 3; k++) {
      f.fill[0] = fill;  // the density-rate pass's, which this test does not run
      f.drho[0] = rates[k] * kRho0 / dt;
      m.update_state(atoms, step);
      const bool bound = fill > 0.0;
      EXPECT_NEAR(f.rho[0], (bound ? rho_bounded[k] : rho_free[k]) * kRho0, 1e-9 * kRho0) << fill << " " << k;
      EXPECT_NEAR(f.unfilled[0], (bound ? unfilled_bounded[k] : unfilled_free[k]) * kRho0, 1e-9 * kRho0)
          << fill << " " << k;
    }
  }
}

// tension no with the pores' retention (`retention SIGMA ANGLE DIAMETER`): a lone atom in a
// bed of porosity 0.44 (water 0.072 N/m at 45 degrees, seeds of 1.1 mm) that continuity
// expands by 30% stands at the pores' entry pressure, P = -sigma cos(theta) 6 (1 - eps)/(d eps)
// = -353.4 Pa (to 1e-9 of it: the Tait form inverted), not at 0; its unfilled share is what
// continuity took below that floor, and liquid coming back fills it first (P stays -p_c),
// then raises the pressure above 0. In clear liquid (eps = 1) there are no pores to retain:
// the floor is rho0 and P = 0 as without the keyword.
TEST(SphModel, RetentionHoldsBedLiquidAtThePoresEntryPressure) {
  const double sigma = 0.072, angle = 45.0, d = 1.1e-3;
  const double sigma_cos = sigma * std::cos(angle * kPi / 180.0);
  for (double eps : {0.44, 1.0}) {
    Cloud c;
    c.add(0.0, 0.0, 0.0, kRho0 * kDx * kDx * kDx);
    SphOptions o = floor_water();
    o.retention_sigma_cos = sigma_cos;
    o.retention_diameter = d;
    SphModel m;
    m.configure(o);
    m.resize(c.size());
    c.finish(3.0 * kDx);
    const AtomView atoms = c.atoms();
    m.smoothing_lengths(atoms);
    m.update_state(atoms, StepClock::Advance());
    SphFields &f = m.fields();
    f.eps[0] = f.eps_prev[0] = eps;
    f.rho[0] = eps * kRho0;
    const double pc = eps < 1.0 ? sigma_cos * 6.0 * (1.0 - eps) / (d * eps) : 0.0;
    if (eps < 1.0) EXPECT_NEAR(pc, 353.4, 0.1);
    const double floor = o.eos.density_at_pressure(-pc, eps);
    const double dt = 1e-4;
    const StepClock::Advance step{true, dt};
    // expand by 30% of eps rho0, fill back 20%, then another 20%
    const double rates[3] = {-0.3, 0.2, 0.2};
    for (int k = 0; k < 3; k++) {
      const double virtual_before = f.rho[0] - f.unfilled[0];
      f.drho[0] = rates[k] * eps * kRho0 / dt;
      m.update_state(atoms, step);
      const double virtual_rho = virtual_before + rates[k] * eps * kRho0;
      EXPECT_NEAR(f.rho[0], std::fmax(virtual_rho, floor), 1e-9 * kRho0) << eps << " " << k;
      EXPECT_NEAR(f.unfilled[0], std::fmax(0.0, floor - virtual_rho), 1e-9 * kRho0) << eps << " " << k;
      if (k < 2) EXPECT_NEAR(f.press[0], -pc, 1e-9 * o.eos.B) << eps << " " << k;  // at the floor
      else EXPECT_GT(f.press[0], 0.0) << eps;  // filled, then compressed by 0.1 eps rho0
    }
    if (eps == 1.0) EXPECT_EQ(floor, kRho0);
  }
}

// With the retention two liquid atoms in a bed, spread beyond their spacing at the floor, pull
// each other together (the pores' suction acts as the liquid's tension); at the plain floor
// (P = 0) nothing acts between them. The pair force is antisymmetric (momentum exact).
TEST(SphModel, RetentionPullsSpreadBedLiquidTogether) {
  for (bool retain : {false, true}) {
    Cloud c;
    const double m0 = 0.44 * kRho0 * kDx * kDx * kDx;
    c.add(0.0, 0.0, 0.0, m0);
    c.add(1.6 * kDx, 0.0, 0.0, m0);
    SphOptions o = floor_water();
    if (retain) {
      o.retention_sigma_cos = 0.072 * std::cos(45.0 * kPi / 180.0);
      o.retention_diameter = 1.1e-3;
    }
    SphModel m;
    m.configure(o);
    m.resize(c.size());
    c.finish(2.0 * 1.5 * kDx * 1.2 * 2.0);
    const AtomView atoms = c.atoms();
    SphFields &f = m.fields();
    for (int i = 0; i < 2; i++) {
      f.eps[i] = f.eps_prev[i] = 0.44;
      f.rho[i] = 0.44 * kRho0;
    }
    const PairLists pairs = c.pairs();
    m.smoothing_lengths(atoms);
    const StepClock::Advance step{true, 1e-4};
    for (int i = 0; i < 2; i++) f.drho[i] = -0.1 * 0.44 * kRho0 / step.dt;  // spreading: below the floor
    m.update_state(atoms, step);
    m.density_rate(atoms, pairs);
    m.forces(atoms, pairs);
    const double fx0 = c.fs[0], fx1 = c.fs[3];
    if (retain) {
      EXPECT_GT(fx0, 0.0);  // atom 0 pulled toward atom 1 (+x)
      EXPECT_LT(fx1, 0.0);
      EXPECT_NEAR(fx0 + fx1, 0.0, 1e-12 * std::fabs(fx0));
    } else {
      EXPECT_EQ(fx0, 0.0);
      EXPECT_EQ(fx1, 0.0);
    }
  }
}

// A held atom (an inlet's buffer, AtomView::held_bit) stands at the reference density eps rho0
// through the state update, whatever continuity's rate: P = 0 in the forces, nothing
// unfilled; a free atom beside it with the same rate is compressed (+0.1 rho0, P > 0). Before,
// the held atom entered the forces with that step of compression, 7 B dt div u.
TEST(SphModel, HeldAtomsStandAtTheReferenceDensity) {
  for (bool tension : {true, false}) {
    Cloud c;
    c.add(0.0, 0.0, 0.0, kRho0 * kDx * kDx * kDx, 1 | 4);  // held
    c.add(10.0 * kDx, 0.0, 0.0, kRho0 * kDx * kDx * kDx);  // free, out of its reach
    SphOptions o = floor_water();
    o.tension = tension;
    o.unfilled = !tension;
    SphModel m;
    m.configure(o);
    m.resize(c.size());
    c.finish(3.0 * kDx);
    AtomView atoms = c.atoms();
    atoms.held_bit = 4;
    m.smoothing_lengths(atoms);
    m.update_state(atoms, StepClock::Advance());
    SphFields &f = m.fields();
    for (int i = 0; i < 2; i++) {  // in a bed
      f.eps[i] = f.eps_prev[i] = 0.6;
      f.rho[i] = 0.6 * kRho0;
    }
    const double dt = 1e-4;
    const StepClock::Advance step{true, dt};
    for (double rate : {0.1, -0.3}) {
      f.drho[0] = f.drho[1] = rate * kRho0 / dt;
      const double free_before = f.rho[1];
      m.update_state(atoms, step);
      EXPECT_EQ(f.rho[0], 0.6 * kRho0) << tension << " " << rate;
      EXPECT_EQ(f.press[0], 0.0);
      EXPECT_EQ(f.unfilled[0], 0.0);
      if (rate > 0.0) {
        EXPECT_NEAR(f.rho[1], free_before + rate * kRho0, 1e-9 * kRho0);
        EXPECT_GT(f.press[1], 0.0);
      }
    }
  }
}

// wall_density liquid: a boundary particle takes the Shepard average of the liquid's intrinsic
// density around it, sum_f V_f W rho_f/eps_f / sum_f V_f W, times its own porosity; one out of
// every liquid atom's reach takes eps rho0. A block of liquid at 1.01 rho0 over a floor of
// boundary particles (10 x 10 x 3 layers, the liquid 6 layers over its middle): the floor's
// middle takes 1.01 rho0 to round-off (1e-12), a corner of the bottom layer, dry, rho0 exactly;
// with continuity (the default) both keep the density they had (rho0: nothing moves).
TEST(SphModel, WallDensityLiquidIsTheLiquidsShepardAverage) {
  for (WallDensity mode : {WallDensity::Liquid, WallDensity::Continuity}) {
    Cloud c;
    const double m = kRho0 * kDx * kDx * kDx;
    int middle = -1, corner = -1;
    for (int k = 0; k < 3; k++)
      for (int j = 0; j < 10; j++)
        for (int i = 0; i < 10; i++) {
          if (k == 0 && i == 5 && j == 5) middle = c.size();
          if (k == 2 && i == 0 && j == 0) corner = c.size();
          c.add(i * kDx, j * kDx, -(k + 0.5) * kDx, m);
          c.mask.back() = 3;  // fluid and wall
        }
    const int nwall = c.size();
    for (int k = 0; k < 6; k++)
      for (int j = 3; j < 8; j++)
        for (int i = 3; i < 8; i++) c.add(i * kDx, j * kDx, (k + 0.5) * kDx, m);
    SphOptions o;
    o.eos.rho0 = kRho0;
    o.eos.gamma = 7.0;
    o.eos.B = TaitEos::B_from_sound_speed(kRho0, 10.0, 7.0);
    o.wall_density = mode;
    SphModel model;
    model.configure(o);
    model.resize(c.size());
    for (int i = nwall; i < c.size(); i++) model.fields().rho[i] = 1.01 * kRho0;
    c.finish(2.0 * 1.5 * kDx * 1.2);
    // the host's fluid-boundary pairs (its half list's mobile-boundary pairs are skipped)
    std::vector<AtomPair> wall_pairs;
    for (int w = 0; w < nwall; w++)
      for (int f = nwall; f < c.size(); f++) {
        double r2 = 0.0;
        for (int d = 0; d < 3; d++) r2 += (c.xs[3 * w + d] - c.xs[3 * f + d]) * (c.xs[3 * w + d] - c.xs[3 * f + d]);
        if (r2 < 3.6 * 3.6 * kDx * kDx) wall_pairs.push_back({f, w});
      }
    const AtomView atoms = c.atoms();
    PairLists pairs = c.pairs();
    pairs.wall_pairs = wall_pairs.data();
    pairs.nwall_pairs = static_cast<int>(wall_pairs.size());
    model.smoothing_lengths(atoms);
    model.density_rate(atoms, pairs);
    StepClock::Advance advance;
    advance.due = true;
    advance.dt = 1e-6;
    model.update_state(atoms, advance);
    const double expect_middle = mode == WallDensity::Liquid ? 1.01 * kRho0 : kRho0;
    EXPECT_NEAR(model.fields().rho[middle] / expect_middle, 1.0, 1e-12);
    EXPECT_EQ(model.fields().rho[corner], kRho0);
  }
}

// The difference-form water model sized for the cloud, with or without mixture continuity,
// and the cloud's pairs found within the kernel's reach (h = 1.5 dx, 20% skin).
static SphModel difference_model_on(Cloud &c, bool mixture) {
  SphModel model = water(Viscosity::Laminar, PressureForm::Difference);
  SphOptions o = model.options();
  o.mixture_continuity = mixture;
  model.configure(o);
  model.resize(c.size());
  c.finish(2.0 * 1.5 * kDx * 1.2);
  return model;
}

// Mixture continuity (SphOptions::mixture_continuity): the intrinsic density rho/eps changes
// by the divergence of the mixture's volume flux j = eps u + q alone. On a jittered block
// whose porosity and grain flux vary along z (eps 0.8-0.95, q_z up to 3 mm/s) and whose
// liquid carries the counterflow u = -q/eps, the mixture is at rest: the rate is zero to
// round-off (~1e-13 of rho0 per second against the liquid form's 0.1-5 rho0/s here), where
// the liquid form's rate, -rho div u, is what its porosity's change must cancel through a
// second quadrature (docs/theory.md, "Mixture continuity"). For a linear mixture flux
// j = s x the rate is -3 s rho/eps = -3 s rho0 to the lattice's quadrature error (measured
// 3e-3, bounded by 1e-2 as in DensityRateOfAUniformExpansion). One density step then lets the superficial density
// follow the porosity wholly: rho/eps and the pressure unchanged to round-off.
TEST(SphModel, MixtureContinuityLeavesAMixtureAtRestAlone) {
  const int n = 9;
  const double k = 2.0 * M_PI / (n * kDx);
  auto porosity = [k](double z) { return 0.875 + 0.075 * std::sin(k * z); };
  auto flux_z = [k, porosity](double z) { return 3e-3 * (1.0 - porosity(z)) * std::cos(2.0 * k * z); };
  for (bool mixture : {true, false}) {
    Cloud c = lattice(n, 0.1);
    SphModel model = difference_model_on(c, mixture);
    const AtomView atoms = c.atoms();
    std::vector<double> eps(c.size()), q(3 * c.size(), 0.0);
    for (int i = 0; i < c.size(); i++) {
      const double z = c.xs[3 * i + 2];
      eps[i] = porosity(z);
      q[3 * i + 2] = flux_z(z);
      c.vs[3 * i + 2] = -q[3 * i + 2] / eps[i];
      model.fields().rho[i] = eps[i] * kRho0;
    }
    model.set_porosity(atoms, eps.data());
    model.set_solid_flux(atoms, q.data());
    const PairLists pairs = c.pairs();
    model.smoothing_lengths(atoms);
    model.density_rate(atoms, pairs);
    const int a = centre_atom(n);
    double largest = 0.0;
    for (int i = 0; i < c.size(); i++) largest = std::fmax(largest, std::fabs(model.fields().drho[i]));
    std::printf("  %s continuity: largest |d rho/dt| %.2e rho0/s\n", mixture ? "mixture" : "liquid", largest / kRho0);
    if (mixture) EXPECT_LT(largest, 1e-9 * kRho0);
    else EXPECT_GT(std::fabs(model.fields().drho[a]), 0.05 * kRho0);
  }
  // a linear mixture flux j = s x over a uniform porosity and no grains moving, the lattice
  // at the superficial density e rho0
  const double s = 10.0, e = 0.8;
  Cloud c = lattice(n);
  for (double &m : c.mass) m *= e;
  SphModel model = difference_model_on(c, true);
  const AtomView atoms = c.atoms();
  std::vector<double> eps(c.size(), e), q(3 * c.size(), 0.0);
  for (int i = 0; i < c.size(); i++) {
    for (int d = 0; d < 3; d++) c.vs[3 * i + d] = s * c.xs[3 * i + d] / e;
    model.fields().rho[i] = e * kRho0;
  }
  model.set_porosity(atoms, eps.data());
  model.set_solid_flux(atoms, q.data());
  model.smoothing_lengths(atoms);
  model.density_rate(atoms, c.pairs());
  const int a = centre_atom(n);
  std::printf("  d rho/dt / (-3 s rho/eps) - 1 = %.2e\n", model.fields().drho[a] / (-3.0 * s * kRho0) - 1.0);
  EXPECT_NEAR(model.fields().drho[a] / (-3.0 * s * kRho0), 1.0, 1e-2);
  // the density step: no rate, the porosity 0.8 -> 0.9 at every atom (compressed by 1e-3)
  for (int i = 0; i < c.size(); i++) {
    model.fields().rho[i] = 1.001 * e * kRho0;
    model.fields().eps_prev[i] = e;
  }
  model.update_state(atoms, StepClock::Advance());
  const double p0 = model.fields().press[a];
  std::vector<double> eps2(c.size(), 0.9);
  model.set_porosity(atoms, eps2.data());
  for (int i = 0; i < c.size(); i++) model.fields().drho[i] = 0.0;
  const StepClock::Advance step{true, 1e-5};
  model.update_state(atoms, step);
  EXPECT_NEAR(model.fields().rho[a], 1.001 * 0.9 * kRho0, 1e-12 * kRho0);
  EXPECT_GT(p0, 0.0);
  EXPECT_NEAR(model.fields().press[a], p0, 1e-9 * TaitEos::B_from_sound_speed(kRho0, 10.0, 7.0));
}
