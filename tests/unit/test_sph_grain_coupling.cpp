// Unit tests of the grain side of the SPH-DEM coupling (core/sph/grain_coupling.h) on
// synthetic particles: the porosity of known grain arrangements, the Shepard interpolation at
// a grain, the drag on one grain against its law, and the momentum balance of the reaction.
// All atoms are local (no ghosts); a test's walls are all wet.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core/sph/grain_coupling.h"
#include "core/sph/model.h"

using namespace fluids::sph;

namespace {

constexpr int kFluidBit = 1, kGrainBit = 2, kWallBit = 4, kHeldBit = 8;
constexpr double kRho0 = 1000.0, kMu = 1e-3;

// Fluid atoms (mobile or wall) and grains, with the host arrays the coupling reads and writes.
struct Scene {
  std::vector<double> xs, vs, fs, mass, radius, wet;
  std::vector<int> mask;
  std::vector<double *> x, v, f;
  std::vector<double> porosity, out_s, reaction_s, state_s;
  std::vector<double *> out, reaction, state;
  SphModel model;
  int held_bit = 0;  // AtomView::held_bit: atoms whose motion the host prescribes

  int size() const { return static_cast<int>(mask.size()); }
  int add(const double p[3], int bits, double m, double r) {
    xs.insert(xs.end(), {p[0], p[1], p[2]});
    vs.insert(vs.end(), {0.0, 0.0, 0.0});
    fs.insert(fs.end(), {0.0, 0.0, 0.0});
    mass.push_back(m);
    radius.push_back(r);
    mask.push_back(bits);
    wet.push_back((bits & kWallBit) ? 1.0 : 0.0);
    return size() - 1;
  }
  int fluid(double px, double py, double pz, double volume, int extra = 0) {
    const double p[3] = {px, py, pz};
    return add(p, kFluidBit | extra, kRho0 * volume, 0.0);
  }
  int grain(double px, double py, double pz, double d) {
    const double p[3] = {px, py, pz};
    const double r = 0.5 * d;
    return add(p, kGrainBit, 2500.0 * (4.0 / 3.0) * kPi * r * r * r, r);
  }
  // pointers and fields once every atom is in: the fluid at the reference density
  void finish() {
    const int n = size();
    x.resize(n);
    v.resize(n);
    f.resize(n);
    out_s.assign(static_cast<size_t>(n) * GrainCoupling::kOutCols, 0.0);
    // room for every reaction's columns (the residual reaction's are the most)
    reaction_s.assign(static_cast<size_t>(n) * GrainCoupling::kResidualReactionCols, 0.0);
    state_s.assign(static_cast<size_t>(n) * GrainCoupling::kStateCols, 0.0);
    out.resize(n);
    reaction.resize(n);
    state.resize(n);
    porosity.assign(n, 1.0);
    for (int i = 0; i < n; i++) {
      x[i] = &xs[3 * i];
      v[i] = &vs[3 * i];
      f[i] = &fs[3 * i];
      out[i] = &out_s[static_cast<size_t>(i) * GrainCoupling::kOutCols];
      reaction[i] = &reaction_s[static_cast<size_t>(i) * GrainCoupling::kResidualReactionCols];
      state[i] = &state_s[static_cast<size_t>(i) * GrainCoupling::kStateCols];
      GrainCoupling::reset_grain(out[i], reaction[i], state[i], GrainCoupling::kResidualReactionCols);
    }
    SphOptions o;
    o.eos.rho0 = kRho0;
    o.eos.B = 1e5;
    o.mu = kMu;
    model.configure(o);
    model.resize(n);
    for (int i = 0; i < n; i++) model.reset_atom(i);
    for (int i = 0; i < n; i++) model.fields().rho[i] = kRho0;
  }
  AtomView atoms() {
    AtomView a;
    a.nlocal = a.nall = size();
    a.x = x.data();
    a.v = v.data();
    a.f = f.data();
    a.mass = mass.data();
    a.mask = mask.data();
    a.fluid_bit = kFluidBit;
    a.wall_bit = kWallBit;
    a.held_bit = held_bit;
    return a;
  }
  GrainView grains() const { return {kGrainBit, radius.data()}; }
  GrainArrays arrays() { return {porosity.data(), out.data(), reaction.data(), state.data()}; }
  // frame (skin 0) and porosity pass
  void porosity_pass(GrainCoupling &c) {
    c.build_frame(atoms(), grains(), wet.data(), 0.0);
    c.porosity(atoms(), grains(), porosity.data());
  }
  GrainFigures forces(GrainCoupling &c, long long step = 0, bool setup = false) {
    return c.grain_forces(atoms(), grains(), model, arrays(), GrainStep{step, 1, 1.0, 0.0, setup});
  }
};

GrainCoupling coupling(double hc, DragKind drag = DragKind::Stokes, ReactionKind reaction = ReactionKind::Local,
                       KernelKind kernel = KernelKind::Wendland) {
  CouplingOptions o;
  o.hc = hc;
  o.drag = drag;
  o.reaction = reaction;
  o.kernel = kernel;
  o.epsmin = 0.01;
  GrainCoupling c;
  c.configure(o);
  return c;
}

double kernel_w(KernelKind k, double r, double hinv) {
  return k == KernelKind::Wendland ? WendlandC2::w(r, hinv) : CubicSpline::w(r, hinv);
}

// A cubic lattice of fluid atoms of spacing dx filling [-L, L]^3 (n per side).
void fluid_lattice(Scene &s, int n, double dx, double shift = 0.0) {
  const double lo = -0.5 * (n - 1) * dx + shift;
  for (int k = 0; k < n; k++)
    for (int j = 0; j < n; j++)
      for (int i = 0; i < n; i++) s.fluid(lo + i * dx, lo + j * dx, lo + k * dx, dx * dx * dx);
}

// The scene's total force and torque about the origin over every atom and grain, and its
// largest force component (the scale the exchange's round-off is judged against).
struct Totals {
  double force[3] = {0, 0, 0}, torque[3] = {0, 0, 0}, scale = 0.0;
};
Totals totals_of(const Scene &s) {
  Totals t;
  for (int i = 0; i < s.size(); i++) {
    const double *x = &s.xs[3 * i], *f = &s.fs[3 * i];
    for (int d = 0; d < 3; d++) {
      t.force[d] += f[d];
      t.scale = std::fmax(t.scale, std::fabs(f[d]));
    }
    t.torque[0] += x[1] * f[2] - x[2] * f[1];
    t.torque[1] += x[2] * f[0] - x[0] * f[2];
    t.torque[2] += x[0] * f[1] - x[1] * f[0];
  }
  return t;
}

}  // namespace

// One grain: each fluid atom's porosity is 1 - V_p W(r, h_c), and 1 beyond the support.
TEST(GrainCoupling, PorosityOfOneGrain) {
  const double hc = 1.0, d = 0.5;
  Scene s;
  const int g = s.grain(0.1, -0.2, 0.05, d);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.6, 2.6);
  for (int k = 0; k < 2000; k++) s.fluid(u(rng), u(rng), u(rng), 1e-3);
  s.finish();
  GrainCoupling c = coupling(hc);
  s.porosity_pass(c);
  const double vp = kPi * d * d * d / 6.0;
  double worst = 0.0;
  int inside = 0;
  for (int a = 0; a < s.size(); a++) {
    if (a == g) continue;
    double r2 = 0.0;
    for (int dd = 0; dd < 3; dd++) r2 += (s.x[a][dd] - s.x[g][dd]) * (s.x[a][dd] - s.x[g][dd]);
    const double r = std::sqrt(r2);
    inside += r < 2.0 * hc;
    worst = std::fmax(worst, std::fabs(s.porosity[a] - (1.0 - vp * WendlandC2::w(r, 1.0 / hc))));
  }
  std::printf("one grain: %d of 2000 atoms in the support, max |eps - (1 - V_p W)| = %.3g\n", inside, worst);
  EXPECT_GT(inside, 100);
  EXPECT_LT(worst, 1e-15);
}

// The grains' volume flux q_a = sum_j W(r_aj, h_c) V_j v_j (mixture continuity) is the
// porosity's own kernel sum weighed by the grains' velocities: for grains that all move at
// one velocity v it is (1 - eps_a) v at every liquid atom, to round-off (measured 6e-17
// against |q| up to 0.025; 1e-14 allows ~100 terms), so that the counterflow u = -q/eps makes the mixture's
// flux eps u + q vanish exactly, whatever the grains' arrangement. Grains moving apart give
// each atom the sum of their own shares.
TEST(GrainCoupling, SolidFluxIsThePorositysSumWeighedByTheGrainVelocities) {
  const double hc = 1.0, d = 0.4;
  Scene s;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<int> grains;
  for (int k = 0; k < 12; k++) grains.push_back(s.grain(u(rng), u(rng), u(rng), d));
  for (int k = 0; k < 1500; k++) s.fluid(2 * u(rng), 2 * u(rng), 2 * u(rng), 1e-3);
  s.finish();
  const double v[3] = {0.3, -0.2, 1.1};
  for (int g : grains)
    for (int c = 0; c < 3; c++) s.v[g][c] = v[c];
  GrainCoupling c = coupling(hc);
  s.porosity_pass(c);
  std::vector<double> q(3 * static_cast<size_t>(s.size()), 0.0);
  c.solid_flux(s.atoms(), s.grains(), q.data());
  double worst = 0.0, largest = 0.0;
  for (int a = 0; a < s.size(); a++) {
    if (!(s.mask[a] & kFluidBit)) continue;
    for (int k = 0; k < 3; k++) {
      worst = std::fmax(worst, std::fabs(q[3 * a + k] - (1.0 - s.porosity[a]) * v[k]));
      largest = std::fmax(largest, std::fabs(q[3 * a + k]));
    }
  }
  std::printf("solid flux: largest %.3g, max |q - (1 - eps) v| = %.3g\n", largest, worst);
  EXPECT_GT(largest, 0.01);  // the grains fill some kernels (up to ~2%, times |v| = 1.1)
  EXPECT_LT(worst, 1e-14);
}

// A simple cubic lattice of grains (spacing a, diameter 0.8 a): inside the lattice the
// porosity is 1 - V_p sum_j W(x - x_j), and sum_j a^3 W(x - x_j) is the lattice quadrature
// of the kernel's unit integral, so eps -> 1 - phi, phi = V_p / a^3 = 0.268, within phi times
// that quadrature's error q(h_c/a). Measured here (max over 24 probes): Wendland C2
// q(2) = 5.5e-4, q(3) = 5.2e-5; cubic spline q(2) = 8.5e-5, q(3) = 2.5e-5 (see the output).
// Bounds: 1e-3 at h_c = 2 a, 1e-4 at h_c = 3 a; and the direct sum to round-off.
TEST(GrainCoupling, PorosityOfASimpleCubicLatticeOfGrains) {
  for (KernelKind kernel : {KernelKind::Wendland, KernelKind::CubicSpline})
    for (double ratio : {2.0, 3.0}) {
      const double a = 1.0, hc = ratio * a, d = 0.8 * a;
      Scene s;
      // grains per side: every probe (within 1.5 a of the centre) sees the full support
      const int half = static_cast<int>(std::ceil(2.0 * ratio + 1.5)), n = 2 * half + 1;
      for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
          for (int i = 0; i < n; i++) s.grain((i - half) * a, (j - half) * a, (k - half) * a, d);
      // probes: at a grain, at a cell centre, at a face and an edge centre, and scattered
      std::vector<int> probes = {s.fluid(0, 0, 0, 1e-3), s.fluid(0.5, 0.5, 0.5, 1e-3),
                                 s.fluid(0.5, 0.0, 0.0, 1e-3), s.fluid(0.5, 0.5, 0.0, 1e-3)};
      std::mt19937 rng(3);
      std::uniform_real_distribution<double> u(-1.5, 1.5);
      for (int k = 0; k < 20; k++) probes.push_back(s.fluid(u(rng), u(rng), u(rng), 1e-3));
      s.finish();
      GrainCoupling c = coupling(hc, DragKind::Stokes, ReactionKind::Local, kernel);
      s.porosity_pass(c);
      const double vp = kPi * d * d * d / 6.0, phi = vp / (a * a * a);
      double worst_sum = 0.0, worst_phi = 0.0;
      for (int p : probes) {
        double sum = 0.0;  // the direct sum over every grain
        for (int g = 0; g < s.size(); g++) {
          if (!(s.mask[g] & kGrainBit)) continue;
          double r2 = 0.0;
          for (int dd = 0; dd < 3; dd++) r2 += (s.x[p][dd] - s.x[g][dd]) * (s.x[p][dd] - s.x[g][dd]);
          sum += kernel_w(kernel, std::sqrt(r2), 1.0 / hc);
        }
        worst_sum = std::fmax(worst_sum, std::fabs(s.porosity[p] - (1.0 - vp * sum)));
        worst_phi = std::fmax(worst_phi, std::fabs((1.0 - s.porosity[p]) / phi - 1.0));
      }
      std::printf("%s lattice, h_c = %g a: phi %.4f, max |eps - direct sum| = %.3g, max |(1 - eps)/phi - 1| = %.3g\n",
                  kernel == KernelKind::Wendland ? "wendland" : "cubicspline", ratio, phi, worst_sum, worst_phi);
      EXPECT_LT(worst_sum, 1e-14);
      EXPECT_LT(worst_phi, ratio < 2.5 ? 1e-3 : 1e-4);
    }
}

// Shepard interpolation at a grain of linear fields (velocity, porosity and the SPH force
// per volume) is exact where the fluid's first moment about the grain vanishes: a grain at a
// point of symmetry of the fluid lattice (a node, a cell centre). A constant is exact anywhere.
TEST(GrainCoupling, ShepardInterpolationOfALinearFieldIsExact) {
  const double dx = 0.1, hc = 0.15;
  const double u0[3] = {0.3, -0.2, 0.1}, G[3][3] = {{1.0, 0.5, -0.3}, {0.2, -1.1, 0.4}, {-0.6, 0.3, 0.9}};
  const double e0 = 0.8, ge[3] = {0.2, -0.1, 0.3};
  const double f0[3] = {5.0, -3.0, 2.0}, gf[3] = {10.0, 4.0, -7.0};
  for (int where = 0; where < 3; where++) {
    Scene s;
    fluid_lattice(s, 15, dx);
    const double p[3][3] = {{0, 0, 0}, {0.05, 0.05, 0.05}, {0.0123, -0.0311, 0.027}};
    const int g = s.grain(p[where][0], p[where][1], p[where][2], 0.05);
    s.finish();
    const bool constant = where == 2;
    for (int b = 0; b < s.size(); b++) {
      if (b == g) continue;
      double r[3];
      for (int d = 0; d < 3; d++) r[d] = constant ? 0.0 : s.x[b][d] - p[where][d];
      for (int d = 0; d < 3; d++) s.v[b][d] = u0[d] + G[d][0] * r[0] + G[d][1] * r[1] + G[d][2] * r[2];
      const double vol = dx * dx * dx;
      for (int d = 0; d < 3; d++) s.model.fields().fsph[3 * b + d] = vol * (f0[d] + gf[d] * r[d]);
    }
    GrainCoupling c = coupling(hc);
    s.porosity_pass(c);
    for (int b = 0; b < s.size(); b++) {  // the porosity field replaced by a linear one
      if (b == g) continue;
      double r[3];
      for (int d = 0; d < 3; d++) r[d] = constant ? 0.0 : s.x[b][d] - p[where][d];
      s.porosity[b] = e0 + ge[0] * r[0] + ge[1] * r[1] + ge[2] * r[2];
    }
    s.forces(c);
    const double *out = s.out[g];
    double err_u = 0.0;
    for (int d = 0; d < 3; d++) err_u = std::fmax(err_u, std::fabs(out[7 + d] - u0[d]));
    const double err_e = std::fabs(out[6] - e0);
    // the pressure-viscous part of the force: chi V_p g (the grain is at rest: u is the slip)
    const double vp = kPi * 0.05 * 0.05 * 0.05 / 6.0, S = c.sums(g)[0];
    const double chi = S < 1.0 ? S : 1.0;
    double err_g = 0.0;
    for (int d = 0; d < 3; d++)
      err_g = std::fmax(err_g, std::fabs((out[d] - out[3 + d]) / (chi * vp) - f0[d]) / std::fabs(f0[d]));
    std::printf("Shepard at %s: S %.6f, |u - u0| %.3g, |eps - e0| %.3g, |g - g0|/|g0| %.3g\n",
                where == 0 ? "a node" : where == 1 ? "a cell centre" : "a random point (constant fields)", S, err_u,
                err_e, err_g);
    EXPECT_LT(err_u, 1e-14);
    EXPECT_LT(err_e, 1e-14);
    EXPECT_LT(err_g, 1e-12);
  }
}

// One grain at rest in a uniform stream, its first step (no slip history): the drag is
// chi beta(eps, |u|, d, mu, rho_f) u with the interpolated eps and chi = min(S, 1); for
// Stokes beta = 3 pi mu d eps. With fsph = 0 the total force is the drag, added to f.
TEST(GrainCoupling, DragOnOneGrainFollowsTheDragLaw) {
  for (DragKind law : {DragKind::Stokes, DragKind::DiFelice}) {
    const double dx = 0.1, hc = 0.2, d = 0.1;
    const double u[3] = {0.02, -0.01, 0.005};
    Scene s;
    fluid_lattice(s, 13, dx, 0.013);
    const int g = s.grain(0.0, 0.0, 0.0, d);
    s.finish();
    for (int b = 0; b < s.size(); b++)
      if (b != g)
        for (int c = 0; c < 3; c++) s.v[b][c] = u[c];
    GrainCoupling c = coupling(hc, law);
    s.porosity_pass(c);
    s.forces(c, 10);
    const double *out = s.out[g];
    const double S = c.sums(g)[0], eps = out[6], chi = S < 1.0 ? S : 1.0;
    const double speed = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    const double beta = law == DragKind::Stokes ? StokesDrag::beta({eps, speed, d, kMu, kRho0})
                                                : DiFeliceDrag::beta({eps, speed, d, kMu, kRho0});
    if (law == DragKind::Stokes) EXPECT_NEAR(beta, 3.0 * kPi * kMu * d * eps, 1e-15 * beta);
    double err = 0.0, err_f = 0.0;
    for (int k = 0; k < 3; k++) {
      const double expect = chi * beta * u[k];
      err = std::fmax(err, std::fabs(out[3 + k] - expect) / std::fabs(expect));
      err_f = std::fmax(err_f, std::fabs(s.f[g][k] - expect) / std::fabs(expect));
      EXPECT_EQ(out[k], out[3 + k]);
    }
    std::printf("%s drag: S %.6f, eps %.6f, beta %.6g, max rel. error %.3g (f: %.3g)\n",
                law == DragKind::Stokes ? "Stokes" : "Di Felice", S, eps, beta, err, err_f);
    EXPECT_LT(err, 1e-14);
    EXPECT_LT(err_f, 1e-14);
    EXPECT_GT(eps, 0.9);  // the grain's own volume in its kernel
    EXPECT_LT(eps, 1.0);
  }
}

// The reaction on the liquid returns the fluid force of every grain: sum_a f_a = -sum_j f_j
// to round-off, with the local, the mean and the residual reaction, random liquid velocities and SPH
// forces, grains near a wet wall (chi < 1 there) and several grains sharing liquid.
// A run's setup (fix sphdem/couple runs the pass there too). A first run's, at step 0: a new
// grain has no slip history, so the drag is the law's on the slip itself (no extrapolation
// from a zero slip), as at any first step. A setup that continues a run (the state holds this
// step's slip: a second `run`, a restart) gives the force the step made, bit for bit, and
// leaves the state alone, so the next step is the one an unbroken run makes.
TEST(GrainCoupling, ASetupRepeatsTheStepsForceAndLeavesTheStateAlone) {
  const double dx = 0.1, hc = 0.2, d = 0.1;
  // steps 1, 2, 3 after a first run's setup at step 0, unbroken (pass 0) and with a second
  // run's setup at step 2 (pass 1); the liquid's velocity changes from step to step
  std::vector<double> unbroken, repeated;
  for (int pass = 0; pass < 2; pass++) {
    Scene s;
    fluid_lattice(s, 13, dx, 0.013);
    const int g = s.grain(0.01, -0.02, 0.0, d);
    s.finish();
    GrainCoupling c = coupling(hc);
    s.porosity_pass(c);
    for (long long step = 0; step <= 3; step++) {
      for (int b = 0; b < s.size(); b++)
        if (b != g)
          for (int k = 0; k < 3; k++) s.v[b][k] = (1.0 + 0.1 * step) * (0.02 - 0.01 * k) + 0.003 * s.x[b][k];
      s.forces(c, step, step == 0);
      if (step == 0) {  // the first run's setup: the law's drag on the slip itself
        const double *out = s.out[g];
        const double S = c.sums(g)[0], chi = S < 1.0 ? S : 1.0, eps = out[6];
        const double speed = std::sqrt(out[7] * out[7] + out[8] * out[8] + out[9] * out[9]);
        for (int k = 0; k < 3; k++)
          EXPECT_NEAR(out[3 + k], chi * StokesDrag::beta({eps, speed, d, kMu, kRho0}) * out[7 + k],
                      1e-14 * std::fabs(out[3 + k]))
              << "the setup of a first run extrapolated the slip";
      }
      if (pass == 1 && step == 2) {
        const std::vector<double> out_step(s.out[g], s.out[g] + GrainCoupling::kOutCols);
        const std::vector<double> state_step(s.state[g], s.state[g] + GrainCoupling::kStateCols);
        s.forces(c, step, true);
        for (int k = 0; k < GrainCoupling::kOutCols; k++) EXPECT_EQ(s.out[g][k], out_step[k]) << "column " << k;
        for (int k = 0; k < GrainCoupling::kStateCols; k++) EXPECT_EQ(s.state[g][k], state_step[k]) << "state " << k;
      }
      if (step > 0)
        for (int k = 0; k < 3; k++) (pass == 0 ? unbroken : repeated).push_back(s.out[g][k]);
    }
  }
  ASSERT_EQ(unbroken.size(), repeated.size());
  for (size_t k = 0; k < unbroken.size(); k++) EXPECT_EQ(unbroken[k], repeated[k]) << k;
}

TEST(GrainCoupling, ReactionBalancesTheGrainForces) {
  for (ReactionKind kind : {ReactionKind::Local, ReactionKind::Mean, ReactionKind::Residual}) {
    const double dx = 0.1, hc = 0.2;
    Scene s;
    fluid_lattice(s, 13, dx);
    for (int j = 0; j < 13; j++)  // a wall plane below the liquid
      for (int i = 0; i < 13; i++) s.fluid(-0.6 + i * dx, -0.6 + j * dx, -0.7, dx * dx * dx, kWallBit);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-0.45, 0.45), w(-1.0, 1.0);
    std::vector<int> grains;
    for (int k = 0; k < 12; k++) grains.push_back(s.grain(u(rng), u(rng), k < 3 ? -0.55 : u(rng), 0.08));
    s.finish();
    for (int b = 0; b < s.size(); b++) {
      if (s.mask[b] & kGrainBit) {
        for (int c = 0; c < 3; c++) s.v[b][c] = 0.01 * w(rng);
        continue;
      }
      if (s.mask[b] & kWallBit) continue;
      for (int c = 0; c < 3; c++) {
        s.v[b][c] = 0.05 * w(rng);
        s.model.fields().fsph[3 * b + c] = 1e-3 * w(rng);
      }
    }
    GrainCoupling c = coupling(hc, DragKind::DiFelice, kind);
    s.porosity_pass(c);
    const GrainFigures fig = s.forces(c);
    std::vector<double> before(s.fs);
    c.reaction(s.atoms(), s.reaction.data());
    double on_fluid[3] = {0, 0, 0}, on_grains[3] = {0, 0, 0}, scale = 0.0, chimin = 1.0;
    for (int b = 0; b < s.size(); b++) {
      if (s.mask[b] & kGrainBit) continue;
      for (int k = 0; k < 3; k++) on_fluid[k] += s.fs[3 * b + k] - before[3 * b + k];
    }
    for (int j : grains) {
      const double *sums = c.sums(j);
      chimin = std::fmin(chimin, immersion(sums[0], sums[GrainCoupling::kSumWall]));
      for (int k = 0; k < 3; k++) {
        on_grains[k] += s.out[j][k];
        scale += std::fabs(s.out[j][k]);
      }
    }
    double err = 0.0;
    for (int k = 0; k < 3; k++) {
      err = std::fmax(err, std::fabs(on_fluid[k] + on_grains[k]) / scale);
      EXPECT_DOUBLE_EQ(fig.total[k], on_grains[k]);
    }
    std::printf("%s reaction: sum |f_j| %.4g, smallest chi %.3f, |sum f_a + sum f_j| / sum |f_j| = %.3g\n",
                kind == ReactionKind::Local ? "local" : kind == ReactionKind::Mean ? "mean" : "residual", scale, chimin,
                err);
    EXPECT_LT(chimin, 0.99);  // the wall's grains are partly wetted
    EXPECT_LT(err, 1e-13);
  }
}

namespace {

// A coupling with the capillary sub-model on; `interface` adds its bed-interface part
GrainCoupling capillary_coupling(double hc, double sigma, double angle, KernelKind kernel = KernelKind::Wendland,
                                 double epsmin = 0.01, bool interface = false) {
  CouplingOptions o;
  o.hc = hc;
  o.epsmin = epsmin;
  o.kernel = kernel;
  o.capillary.on = true;
  o.capillary.sigma = sigma;
  o.capillary.angle = angle;
  o.capillary.interface = interface;
  GrainCoupling c;
  c.configure(o, kRho0);
  return c;
}

// The wetting energy E = -sum_b v_b p_c(eps_b), p_c = sigma cos(theta) 6 (1 - eps)/(d eps),
// of the scene's liquid (v_b = m_b/rho0) with eps_b = 1 - sum_j V_j W_bj over its grains (one
// diameter d): capillary.h.
double wetting_energy(const Scene &s, double hc, double sigma_cos, KernelKind k, double d) {
  double E = 0.0;
  for (int b = 0; b < s.size(); b++) {
    if (!(s.mask[b] & kFluidBit)) continue;  // the liquid and the wet walls (all of a Scene's walls)
    double solid = 0.0;
    for (int j = 0; j < s.size(); j++) {
      if (!(s.mask[j] & kGrainBit)) continue;
      const double dx = s.xs[3 * b] - s.xs[3 * j], dy = s.xs[3 * b + 1] - s.xs[3 * j + 1],
                   dz = s.xs[3 * b + 2] - s.xs[3 * j + 2];
      solid += kPi / 6.0 * d * d * d * kernel_w(k, std::sqrt(dx * dx + dy * dy + dz * dz), 1.0 / hc);
    }
    const double eps = 1.0 - solid;
    E -= s.mass[b] / kRho0 * capillary_pressure(sigma_cos, eps, d);
  }
  return E;
}

// A liquid at rest (no slip, no SPH force) among random grains beside a wall: the only
// forces are the wetting forces.
struct WettingScene {
  static constexpr double kD = 0.06;
  Scene s;
  std::vector<int> grains, liquid;
  explicit WettingScene(bool wall = true) {
    const double dx = 0.1;
    fluid_lattice(s, 9, dx);
    for (int b = 0; b < s.size(); b++) liquid.push_back(b);
    for (int j = 0; wall && j < 9; j++)  // a wall plane below the liquid
      for (int i = 0; i < 9; i++) s.fluid(-0.4 + i * dx, -0.4 + j * dx, -0.5, dx * dx * dx, kWallBit);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    for (int k = 0; k < 10; k++) grains.push_back(s.grain(u(rng), u(rng), k < 3 ? -0.42 : u(rng), kD));
    s.finish();
  }
};

}  // namespace

// The wetting force on each liquid atom and on each grain is minus the gradient of the
// wetting energy, for both kernels and a non-wetting angle too (the wet walls count as the
// liquid they continue, and are held): checked
// against central differences of E (step 1e-6 h_c: truncation ~1e-12 of the force, round-off
// of E's sum over the step ~1e-8 of it; measured 1.8e-8, tolerance 1e-6 of the largest force).
TEST(Capillary, WettingForcesAreTheGradientOfTheWettingEnergy) {
  for (KernelKind k : {KernelKind::Wendland, KernelKind::CubicSpline})
    for (double angle : {30.0, 120.0}) {
      const double hc = 0.2, sigma = 0.07;
      WettingScene w;
      Scene &s = w.s;
      GrainCoupling c = capillary_coupling(hc, sigma, angle, k);
      s.porosity_pass(c);
      s.forces(c);
      c.reaction(s.atoms(), s.reaction.data());
      const double sigma_cos = sigma * std::cos(angle * kPi / 180.0);
      double fmax = 0.0, err = 0.0;
      for (int i = 0; i < s.size(); i++)
        for (int d = 0; d < 3; d++) fmax = std::fmax(fmax, std::fabs(s.fs[3 * i + d]));
      std::vector<int> probe(w.grains);
      for (int b = 0; b < static_cast<int>(w.liquid.size()); b += 37) probe.push_back(w.liquid[b]);
      const double step = 1e-6 * hc;
      for (int i : probe)
        for (int d = 0; d < 3; d++) {
          const double x0 = s.xs[3 * i + d];
          s.xs[3 * i + d] = x0 + step;
          const double ep = wetting_energy(s, hc, sigma_cos, k, WettingScene::kD);
          s.xs[3 * i + d] = x0 - step;
          const double em = wetting_energy(s, hc, sigma_cos, k, WettingScene::kD);
          s.xs[3 * i + d] = x0;
          err = std::fmax(err, std::fabs(s.fs[3 * i + d] + (ep - em) / (2.0 * step)));
        }
      std::printf("kernel %d, angle %.0f: largest wetting force %.4g, |f + dE/dx| / max %.3g\n", static_cast<int>(k),
                  angle, fmax, err / fmax);
      EXPECT_GT(fmax, 0.0);
      EXPECT_LT(err / fmax, 1e-6);
    }
}

// Pairwise and central: the wetting forces on the liquid and on the grains sum to zero (to
// round-off: measured ~1e-16 of the largest force, tolerance 1e-13), and so do their torques
// about the origin; the grains' totals are their capillary outputs. Without the wall: the wet
// walls' share of a grain's wetting force is held by the walls, which take no reaction.
TEST(Capillary, WettingForcesExchangeMomentumExactly) {
  WettingScene w(false);
  Scene &s = w.s;
  GrainCoupling c = capillary_coupling(0.2, 0.07, 0.0);
  s.porosity_pass(c);
  const GrainFigures fig = s.forces(c);
  c.reaction(s.atoms(), s.reaction.data());
  const Totals t = totals_of(s);
  double on_grains[3] = {0, 0, 0};
  for (int j : w.grains)
    for (int d = 0; d < 3; d++) {
      EXPECT_DOUBLE_EQ(s.out[j][d], s.out[j][GrainCoupling::kOutCapillary + d]);  // no drag, no SPH force
      EXPECT_DOUBLE_EQ(s.out[j][d], s.fs[3 * j + d]);
      on_grains[d] += s.out[j][d];
    }
  for (int d = 0; d < 3; d++) {
    EXPECT_LT(std::fabs(t.force[d]) / t.scale, 1e-13);
    EXPECT_LT(std::fabs(t.torque[d]) / t.scale, 1e-13);
    EXPECT_NEAR(fig.total[d], on_grains[d], 1e-14 * t.scale);
  }
}

// A wetting grain in the liquid next to a wall keeps its whole surface wetted: the wall's
// slots count as the liquid they continue, so the grain feels no push off the wall. Before,
// the walls held no liquid in the wetting sum and a kernel entering a wall lost wetted area:
// a grain resting on a floor under the liquid was pushed up with 0.66 sigma cos pi d^2 / h_c
// (11 times its weight in a script). Here the lattice's own quadrature is left: tolerance
// 0.02 of that scale, measured below.
TEST(Capillary, AGrainInTheLiquidBesideAWallIsNotPushedOffIt) {
  const double dx = 0.1, hc = 0.2, d = 0.06;
  Scene s;
  fluid_lattice(s, 9, dx);  // [-0.4, 0.4]^3
  for (int l = 1; l <= 4; l++)  // the lattice continued below as four layers of wall
    for (int j = 0; j < 9; j++)
      for (int i = 0; i < 9; i++) s.fluid(-0.4 + i * dx, -0.4 + j * dx, -0.4 - l * dx, dx * dx * dx, kWallBit);
  const int g = s.grain(0.013, -0.021, -0.4 + 0.6 * d, d);  // resting on the wall's face, -0.45
  s.finish();
  const double sigma = 0.07, angle = 60.0;
  GrainCoupling c = capillary_coupling(hc, sigma, angle);
  s.porosity_pass(c);
  s.forces(c);
  const double scale = sigma * std::cos(angle * kPi / 180.0) * kPi * d * d / hc;
  const double *f = &s.out[g][GrainCoupling::kOutCapillary];
  const double mag = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  std::printf("wetting force on a grain at a wall: %.3g of sigma cos pi d^2 / h_c (z %.3g)\n", mag / scale, f[2] / scale);
  EXPECT_LT(mag, 0.02 * scale);
}

// Capillarity off (the default) leaves the coupling as it was: no wetting coefficient, no
// capillary output, the liquid at rest without force.
TEST(Capillary, OffByDefault) {
  WettingScene w;
  Scene &s = w.s;
  GrainCoupling c = coupling(0.2);
  s.porosity_pass(c);
  s.forces(c);
  c.reaction(s.atoms(), s.reaction.data());
  for (int i = 0; i < s.size(); i++)
    for (int d = 0; d < 3; d++) EXPECT_EQ(s.fs[3 * i + d], 0.0);
  for (int j : w.grains) {
    EXPECT_EQ(s.reaction[j][GrainCoupling::kReactionWetting], 0.0);
    for (int d = 0; d < 3; d++) EXPECT_EQ(s.out[j][GrainCoupling::kOutCapillary + d], 0.0);
  }
}

// The continuum limit: liquid filling a box whose upper part is a bed (grains on a simple
// cubic lattice of spacing a, reaching past the liquid's top, so that the bed's only edge in
// the liquid is its lower face). The wetting force per liquid volume is grad p_c(eps), so
// along a column of the liquid away from the bed's sides sum_b f_b,z dz / v_b is the rise of
// p_c from the clear liquid (0) to the bed's, sigma cos(theta) 6 (1 - eps)/(d eps): the
// pressure that the liquid in the bed stands above the clear liquid, whatever the kernel's
// smoothing of the edge. The sum is a midpoint rule for that integral: measured 5.2e-5 at
// h_c = 3 dx, tolerance 2e-4; and nothing sideways (the lattice is symmetric
// about the column).
TEST(Capillary, PressureRiseAcrossTheEdgeOfABedIsTheCapillaryPressure) {
  const double dx = 0.05, a = 0.05, hc = 0.15, d = 0.04, sigma = 0.072, angle = 40.0;
  Scene s;
  const int n = 25;  // liquid in [-0.6, 0.6]^3
  fluid_lattice(s, n, dx);
  const int nliquid = s.size();
  for (int k = 0; k < 24; k++)  // the bed from z = 0.025 up to 1.175, across the box
    for (int j = 0; j < n; j++)
      for (int i = 0; i < n; i++) s.grain(-0.6 + i * a, -0.6 + j * a, 0.025 + k * a, d);
  s.finish();
  GrainCoupling c = capillary_coupling(hc, sigma, angle);
  s.porosity_pass(c);
  s.forces(c);
  c.reaction(s.atoms(), s.reaction.data());
  double rise = 0.0, sideways = 0.0, eps_bed = 0.0;
  int columns = 0;
  for (int b = 0; b < nliquid; b++) {
    const double x = s.xs[3 * b], y = s.xs[3 * b + 1];
    if (std::fabs(x) > 0.15 + 1e-9 || std::fabs(y) > 0.15 + 1e-9) continue;  // 0.45 from the sides, past the support 0.3
    const double v = s.mass[b] / kRho0;
    rise += s.fs[3 * b + 2] * dx / v;
    sideways += s.fs[3 * b] * dx / v;
    if (b < n * n) columns++;  // the bottom layer counts the columns
    if (b >= (n - 1) * n * n) eps_bed += s.porosity[b];  // the top layer lies deep in the bed
  }
  eps_bed /= columns;
  const double expect = capillary_pressure(sigma * std::cos(angle * kPi / 180.0), eps_bed, d);
  std::printf("pressure rise %.6g, p_c(eps %.5f) %.6g, relative error %.3g, sideways %.3g\n", rise / columns,
              eps_bed, expect, rise / columns / expect - 1.0, sideways / columns / expect);
  EXPECT_NEAR(rise / columns / expect, 1.0, 2e-4);
  EXPECT_LT(std::fabs(sideways / columns / expect), 1e-12);
}

// --- the drag's relative permeability at partial saturation (relative_drag) ---

namespace {

GrainCoupling relperm_coupling(double hc, bool on) {
  CouplingOptions o;
  o.hc = hc;
  o.drag = DragKind::DiFelice;
  o.epsmin = 0.01;
  o.relative_permeability = on;
  GrainCoupling c;
  c.configure(o);
  return c;
}

// A liquid block with grains inside it (wetted fully) and at its top face (partly wetted),
// the liquid moving past them.
struct SaturationScene {
  Scene s;
  std::vector<int> grains;
  SaturationScene() {
    fluid_lattice(s, 13, 0.1, 0.013);
    for (double z : {0.0, 0.3, 0.55, 0.7})  // chi: 1, 1, 0.87, 0.36
      grains.push_back(s.grain(0.05, -0.02, z, 0.1));
    s.finish();
    for (int b = 0; b < s.size(); b++)
      if (!(s.mask[b] & kGrainBit)) {
        s.v[b][0] = 0.02;
        s.v[b][2] = -0.01;
      }
  }
};

}  // namespace

// Irmay's k_r = s^3: the grain's drag coefficient is chi beta/s^2 where it was chi beta, s
// the saturation of the pores next to the grain (a kernel of width min(d, h_c)), so a grain
// at the liquid's edge drags 1/s^2 as hard and one in the bulk exactly as before (to the
// bit: s = 1 there); off by default. s itself against a direct sum over the scene.
TEST(RelativePermeability, GrainsAtTheLiquidsEdgeDragOneOverSSquaredAsHard) {
  EXPECT_FALSE(CouplingOptions{}.relative_permeability);
  SaturationScene a, b;
  GrainCoupling off = relperm_coupling(0.2, false), on = relperm_coupling(0.2, true);
  a.s.porosity_pass(off);
  b.s.porosity_pass(on);
  a.s.forces(off, 10);
  b.s.forces(on, 10);  // dt 0: no bound on the rate
  double smin = 1.0;
  for (int j : b.grains) {
    const double sat = on.saturation(j);
    double direct = 0.0;  // no walls here: s = min(1, sum_b V_b W(r, d))
    for (int k = 0; k < b.s.size(); k++)
      if (b.s.mask[k] & kFluidBit) {
        const double r = std::sqrt(std::pow(b.s.x[k][0] - b.s.x[j][0], 2) + std::pow(b.s.x[k][1] - b.s.x[j][1], 2) +
                                   std::pow(b.s.x[k][2] - b.s.x[j][2], 2));
        direct += b.s.mass[k] / kRho0 * WendlandC2::w(r, 1.0 / (2.0 * b.s.radius[j]));
      }
    EXPECT_NEAR(sat, std::fmin(direct, 1.0), 1e-14);
    smin = std::fmin(smin, sat);
    for (int k = 0; k < 3; k++) {
      const double drag_off = a.s.out[j][3 + k], drag_on = b.s.out[j][3 + k];
      if (sat >= 1.0) EXPECT_EQ(drag_on, drag_off);
      else EXPECT_NEAR(drag_on, drag_off / (sat * sat), 1e-13 * std::fabs(drag_off / (sat * sat)));
    }
    const double *sums = off.sums(j);
    std::printf("grain at chi %.4f, s %.4f: drag x %.4f\n", immersion(sums[0], sums[GrainCoupling::kSumWall]), sat,
                b.s.out[j][3] / a.s.out[j][3]);
  }
  EXPECT_LT(smin, 0.5);  // the scene has a grain mostly out of the liquid
}

// A saturated bulb smaller than the coupling's kernel: its grains' kernels are partly wetted
// (chi < 1) but the pores next to the grain in its middle are full (s = 1 to the lattice's
// quadrature of the kernel, h_s = 4 dx: 1e-3), and that grain drags as without the
// sub-model (within the same 1e-3, twice: 1/s^2).
TEST(RelativePermeability, ASaturatedBulbSmallerThanTheKernelIsSaturated) {
  const double dx = 0.025, d = 0.1, hc = 0.4;  // bulb radius 0.25, the pores' kernel reaches 0.2
  Scene s;
  for (int k = -10; k <= 10; k++)
    for (int j = -10; j <= 10; j++)
      for (int i = -10; i <= 10; i++)
        if (i * i + j * j + k * k <= 100) s.fluid(i * dx + 0.003, j * dx - 0.002, k * dx + 0.001, dx * dx * dx);
  const int g = s.grain(0.0, 0.0, 0.0, d);
  s.finish();
  for (int b = 0; b < s.size(); b++)
    if (b != g) s.v[b][0] = 0.01;
  GrainCoupling off = relperm_coupling(hc, false), on = relperm_coupling(hc, true);
  Scene t = s;
  t.finish();
  for (int b = 0; b < t.size(); b++)
    if (b != g) t.v[b][0] = 0.01;
  s.porosity_pass(off);
  t.porosity_pass(on);
  s.forces(off, 10);
  t.forces(on, 10);
  const double chi = immersion(off.sums(g)[0], off.sums(g)[GrainCoupling::kSumWall]);
  std::printf("bulb of radius 0.25 in a kernel of support 0.8: chi %.4f, s %.6f, drag x %.6f\n", chi,
              on.saturation(g), t.out[g][3] / s.out[g][3]);
  EXPECT_LT(chi, 0.9);
  EXPECT_GT(on.saturation(g), 0.999);
  EXPECT_LT(std::fabs(t.out[g][3] / s.out[g][3] - 1.0), 2e-3);
}

// With the step's bound: no grain's relaxation rate passes kHeldRate/dt (the largest sits on
// it), the grains below the bound drag as without it, and the reaction still returns the
// grains' forces to the liquid exactly.
TEST(RelativePermeability, HeldRateBoundsTheStiffnessAndKeepsMomentum) {
  SaturationScene free_, held;
  GrainCoupling c0 = relperm_coupling(0.2, true), c1 = relperm_coupling(0.2, true);
  free_.s.porosity_pass(c0);
  held.s.porosity_pass(c1);
  const GrainFigures f0 = free_.s.forces(c0, 10);
  // a step at which the fastest grain's rate would be 4x the bound
  const double dt = 4.0 * kHeldRate / f0.rate;
  const GrainFigures f1 = c1.grain_forces(held.s.atoms(), held.s.grains(), held.s.model, held.s.arrays(),
                                          GrainStep{10, 1, 1.0, dt});
  EXPECT_NEAR(f1.rate, kHeldRate / dt, 1e-12 * f1.rate);
  int bounded = 0;
  for (int j : held.grains) {
    const double *o = held.s.out[j], *o0 = free_.s.out[j];
    const double ratio = o[3] / o0[3];
    EXPECT_LE(ratio, 1.0 + 1e-14);
    if (ratio < 1.0 - 1e-12) bounded++;
  }
  EXPECT_GE(bounded, 1);
  std::vector<double> before(held.s.fs);
  c1.reaction(held.s.atoms(), held.s.reaction.data());
  double on_fluid[3] = {0, 0, 0}, on_grains[3] = {0, 0, 0}, scale = 0.0;
  for (int b = 0; b < held.s.size(); b++)
    if (!(held.s.mask[b] & kGrainBit))
      for (int k = 0; k < 3; k++) on_fluid[k] += held.s.fs[3 * b + k] - before[3 * b + k];
  for (int j : held.grains)
    for (int k = 0; k < 3; k++) {
      on_grains[k] += held.s.out[j][k];
      scale += std::fabs(held.s.out[j][k]);
    }
  for (int k = 0; k < 3; k++) EXPECT_LT(std::fabs(on_fluid[k] + on_grains[k]), 1e-13 * scale);
}

// relative_drag itself: chi beta/s^2 below the bound; on it, the rate is kHeldRate/dt and
// the coefficient stays finite as s -> 0 (dry pores next to the grain: the held rate).
TEST(RelativePermeability, RelativeDragFormula) {
  const double beta = 4e-5, chi = 0.5, eps = 0.4, rho_f = 1000.0, V = 7e-10, m = 8e-7;
  double rate = 0.0;
  const double g = relative_drag(chi * beta, 0.5, chi, eps, rho_f, V, m, 0.0, rate);
  EXPECT_DOUBLE_EQ(g, chi * beta / 0.25);
  EXPECT_DOUBLE_EQ(rate, g * (1.0 / m + (1.0 - eps) / (chi * eps * rho_f * V)));
  for (double s : {1e-2, 1e-4, 0.0}) {
    const double gh = relative_drag(chi * beta, s, chi, eps, rho_f, V, m, 1e-5, rate);
    EXPECT_DOUBLE_EQ(rate, kHeldRate / 1e-5);
    EXPECT_TRUE(std::isfinite(gh) && gh > 0.0);
  }
}

// --- the grains' liquid-gas interface at the liquid's free surface (capillary interface) ---

namespace {

GrainCoupling interface_coupling(double hc, double sigma, double angle, KernelKind kernel = KernelKind::Wendland,
                                 bool on = true) {
  return capillary_coupling(hc, sigma, angle, kernel, 0.37, on);
}

// The interface energy sum_j -sigma A_j chi_j (1 - chi_j) of the scene's grains (each alone in
// its kernel: weight 1), chi_j = min(1, S_j/(1 - S_wall,j)) with V_b = m_b/rho0 (the scene's
// density).
double interface_energy_of(const Scene &s, double hc, double sigma, KernelKind k) {
  double E = 0.0;
  for (int j = 0; j < s.size(); j++) {
    if (!(s.mask[j] & kGrainBit)) continue;
    double S = 0.0, Sw = 0.0;
    for (int b = 0; b < s.size(); b++) {
      if (!(s.mask[b] & kFluidBit)) continue;
      const double dx = s.xs[3 * b] - s.xs[3 * j], dy = s.xs[3 * b + 1] - s.xs[3 * j + 1],
                   dz = s.xs[3 * b + 2] - s.xs[3 * j + 2];
      const double vw = s.mass[b] / kRho0 * kernel_w(k, std::sqrt(dx * dx + dy * dy + dz * dz), 1.0 / hc);
      if (s.mask[b] & kWallBit) Sw += vw;
      else S += vw;
    }
    const double chi = std::fmin(1.0, S / (1.0 - Sw));
    const double d = 2.0 * s.radius[j];
    E += interface_energy(sigma, kPi * d * d, chi);
  }
  return E;
}

// A liquid block (lattice, top face a free surface at z = 0.375) over a wall plane, with
// grains each alone in its kernel: three at the free surface, one below the block beside the
// wall and partly in the liquid (its S_wall in play).
struct InterfaceScene {
  static constexpr double kD = 0.05, kHc = 0.1;
  Scene s;
  std::vector<int> grains, liquid;
  InterfaceScene() {
    const double dx = 0.05;
    fluid_lattice(s, 15, dx);  // [-0.35, 0.35]^3
    for (int b = 0; b < s.size(); b++) liquid.push_back(b);
    for (int j = 0; j < 15; j++)
      for (int i = 0; i < 15; i++) s.fluid(-0.35 + i * dx, -0.35 + j * dx, -0.4, dx * dx * dx, kWallBit);
    // 0.42 apart: no two kernels (support 0.2) share an atom
    grains.push_back(s.grain(-0.21, -0.2, 0.39, kD));
    grains.push_back(s.grain(0.21, -0.21, 0.36, kD));
    grains.push_back(s.grain(-0.2, 0.21, 0.44, kD));
    grains.push_back(s.grain(0.21, 0.21, -0.38, kD));  // below the last layer, above the wall
    s.finish();
  }
};

}  // namespace

// The wetting and interface forces on every grain and liquid atom are minus the gradient of the
// grains' energy E = -sum_b v_b p_c(eps_b) + sum_j -sigma A_j chi_j (1 - chi_j) (capillary.h),
// for both kernels and a wetting and non-wetting angle, the walls held: central differences of
// E (step 1e-6 h_c, as the wetting test: measured ~1e-8 of the largest force, tolerance 1e-6).
TEST(GrainInterface, ForcesAreTheGradientOfTheGrainsEnergy) {
  for (KernelKind k : {KernelKind::Wendland, KernelKind::CubicSpline})
    for (double angle : {60.0, 120.0}) {
      const double hc = InterfaceScene::kHc, sigma = 0.07;
      InterfaceScene w;
      Scene &s = w.s;
      GrainCoupling c = interface_coupling(hc, sigma, angle, k);
      s.porosity_pass(c);
      s.forces(c);
      c.reaction(s.atoms(), s.reaction.data());
      const double sigma_cos = sigma * std::cos(angle * kPi / 180.0);
      auto energy = [&] {
        return wetting_energy(s, hc, sigma_cos, k, InterfaceScene::kD) + interface_energy_of(s, hc, sigma, k);
      };
      double fmax = 0.0, err = 0.0, finterface = 0.0;
      for (int i = 0; i < s.size(); i++)
        for (int d = 0; d < 3; d++) fmax = std::fmax(fmax, std::fabs(s.fs[3 * i + d]));
      std::vector<int> probe(w.grains);
      for (int j : w.grains) {
        finterface = std::fmax(finterface, std::fabs(s.out[j][GrainCoupling::kOutInterface + 2]));
        // the liquid atoms nearest each grain
        for (int b : w.liquid) {
          const double dx = s.xs[3 * b] - s.xs[3 * j], dy = s.xs[3 * b + 1] - s.xs[3 * j + 1],
                       dz = s.xs[3 * b + 2] - s.xs[3 * j + 2];
          if (dx * dx + dy * dy + dz * dz < 0.06 * 0.06) probe.push_back(b);
        }
      }
      const double step = 1e-6 * hc;
      for (int i : probe)
        for (int d = 0; d < 3; d++) {
          const double x0 = s.xs[3 * i + d];
          s.xs[3 * i + d] = x0 + step;
          const double ep = energy();
          s.xs[3 * i + d] = x0 - step;
          const double em = energy();
          s.xs[3 * i + d] = x0;
          err = std::fmax(err, std::fabs(s.fs[3 * i + d] + (ep - em) / (2.0 * step)));
        }
      std::printf("kernel %d, angle %.0f: %zu probes, largest force %.4g (interface %.4g), |f + dE/dx| / max %.3g\n",
                  static_cast<int>(k), angle, probe.size(), fmax, finterface, err / fmax);
      EXPECT_GT(finterface, 0.1 * fmax);  // the interface part is in play
      EXPECT_LT(err / fmax, 1e-6);
    }
}

// Pairwise with the liquid: without walls the interface and wetting forces on the liquid and
// the grains sum to zero, and so do their torques (central pairs), to round-off (measured
// ~1e-16 of the largest force, tolerance 1e-13); the grains' totals are their outputs.
TEST(GrainInterface, ForcesExchangeMomentumExactly) {
  Scene s;
  fluid_lattice(s, 13, 0.05);  // [-0.3, 0.3]^3
  std::vector<int> grains;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.25, 0.25), top(0.27, 0.36);
  for (int k = 0; k < 6; k++) grains.push_back(s.grain(u(rng), u(rng), top(rng), 0.04));  // kernels overlap: w < 1
  s.finish();
  GrainCoupling c = interface_coupling(0.1, 0.07, 120.0);
  s.porosity_pass(c);
  const GrainFigures fig = s.forces(c);
  c.reaction(s.atoms(), s.reaction.data());
  const Totals t = totals_of(s);
  double on_grains[3] = {0, 0, 0};
  double interface = 0.0;
  for (int j : grains)
    for (int d = 0; d < 3; d++) {
      EXPECT_DOUBLE_EQ(s.out[j][d], s.fs[3 * j + d]);
      on_grains[d] += s.out[j][d];
      interface = std::fmax(interface, std::fabs(s.out[j][GrainCoupling::kOutInterface + d]));
    }
  EXPECT_GT(interface, 0.0);
  for (int d = 0; d < 3; d++) {
    EXPECT_LT(std::fabs(t.force[d]) / t.scale, 1e-13);
    EXPECT_LT(std::fabs(t.torque[d]) / t.scale, 1e-13);
    EXPECT_NEAR(fig.total[d], on_grains[d], 1e-14 * t.scale);
  }
}

// A grain alone at the flat free surface of a liquid block rests where its wetting and
// interface forces cancel: there 2 chi - 1 = cos(theta) (the sharp interface's phi* =
// (1 + cos theta)/2), up to the wetting energy's 1/eps_b over the grain's own smear: its
// sum_b v_b W_bj/eps_b is chi (1 + delta), delta ~ V_j integral W^2 = 0.150 V_j/h_c^3 =
// 0.0785 (d/h_c)^3 (Wendland), 0.0098 here at h_c = 2 d, so 2 chi - 1 = cos (1 + delta)
// (measured within 5.7e-4 of it, tolerance 1e-3; against cos alone the offset is 5.4e-3, 0.35
// degrees of the implied angle at 60 and 120). The root is found by bisection of the grain's
// vertical force along z.
TEST(GrainInterface, AGrainAloneRestsWherePhiIsOnePlusCosOverTwo) {
  for (double angle : {60.0, 90.0, 120.0}) {
    const double hc = 0.1, d = 0.05;
    auto force_at = [&](double z, double *chi) {
      Scene s;
      fluid_lattice(s, 17, 0.05);  // top layer at z = 0.4, free surface at 0.425
      const int j = s.grain(0.0125, 0.0, z, d);
      s.finish();
      GrainCoupling c = interface_coupling(hc, 0.07, angle);
      s.porosity_pass(c);
      s.forces(c);
      *chi = s.out[j][GrainCoupling::kOutPhi];
      return s.out[j][2];
    };
    double lo = 0.3, hi = 0.55, chi = 0.0;  // the force points up below the rest, down above
    ASSERT_GT(force_at(lo, &chi), 0.0);
    ASSERT_LT(force_at(hi, &chi), 0.0);
    for (int it = 0; it < 40; it++) {
      const double mid = 0.5 * (lo + hi);
      (force_at(mid, &chi) > 0.0 ? lo : hi) = mid;
    }
    force_at(0.5 * (lo + hi), &chi);
    const double c = std::cos(angle * kPi / 180.0);
    std::printf("angle %.0f: rest at z %.5f, chi %.5f, 2 chi - 1 - cos %.2e, implied angle %.3f\n", angle,
                0.5 * (lo + hi), chi, 2.0 * chi - 1.0 - c, std::acos(2.0 * chi - 1.0) * 180.0 / kPi);
    const double delta = 0.150 * kPi / 6.0 * d * d * d / (hc * hc * hc);
    EXPECT_NEAR(2.0 * chi - 1.0, c * (1.0 + delta), 1e-3);
    // deep in the liquid the grain's kernel is full: phi = 1, no interface force
    force_at(0.0, &chi);
    EXPECT_EQ(chi, 1.0);
  }
}

// Off unless asked (`interface no`, the default): capillary alone gives the grains no
// interface force, and each grain's kernel share phi is reported either way.
TEST(GrainInterface, OffByDefault) {
  EXPECT_FALSE(CapillaryOptions{}.interface);
  InterfaceScene w;
  Scene &s = w.s;
  GrainCoupling c = interface_coupling(InterfaceScene::kHc, 0.07, 120.0, KernelKind::Wendland, false);
  s.porosity_pass(c);
  s.forces(c);
  c.reaction(s.atoms(), s.reaction.data());
  for (int j : w.grains) {
    EXPECT_EQ(s.reaction[j][GrainCoupling::kReactionInterface], 0.0);
    for (int d = 0; d < 3; d++) EXPECT_EQ(s.out[j][GrainCoupling::kOutInterface + d], 0.0);
    EXPECT_GT(s.out[j][GrainCoupling::kOutPhi], 0.0);
  }
}

// In a bed the interface part fades with the porosity the other grains make (interface_weight:
// 1 alone, 0 at epsmin): a grain at the free surface inside a lattice bed at porosity ~0.48
// feels w = (eps - epsmin)/(1 - epsmin) of the interface force it would feel alone at the
// same place (the weight from the pass's own sums: within 1e-12 of the formula with the
// Shepard porosity less the grain's own share).
TEST(GrainInterface, FadesInABed) {
  EXPECT_EQ(interface_weight(1.0, 0.37), 1.0);
  EXPECT_EQ(interface_weight(0.3, 0.37), 0.0);
  EXPECT_NEAR(interface_weight(0.685, 0.37), 0.5, 1e-15);
  const double hc = 0.1, d = 0.05, a = 0.05;
  auto interface_force = [&](bool bed, double *eps_others) {
    Scene s;
    fluid_lattice(s, 17, 0.05);
    const int j = s.grain(0.0125, 0.0125, 0.43, d);
    if (bed)
      for (int k = 0; k < 5; k++)
        for (int jj = 0; jj < 9; jj++)
          for (int i = 0; i < 9; i++) {
            const double p[3] = {0.0125 + (i - 4) * a, 0.0125 + (jj - 4) * a, 0.43 - (k - 2) * a};
            if (i == 4 && jj == 4 && k == 2) continue;  // the probe grain's own place
            s.grain(p[0], p[1], p[2], d);
          }
    s.finish();
    GrainCoupling c = interface_coupling(hc, 0.07, 120.0);
    s.porosity_pass(c);
    s.forces(c);
    // the porosity the others make at j: the Shepard mean of eps_b less j's own V_j W_bj
    double S = 0.0, se = 0.0;
    const double volume = kPi / 6.0 * d * d * d;
    for (int b = 0; b < s.size(); b++) {
      if (!(s.mask[b] & kFluidBit)) continue;
      const double dx = s.xs[3 * b] - s.xs[3 * j], dy = s.xs[3 * b + 1] - s.xs[3 * j + 1],
                   dz = s.xs[3 * b + 2] - s.xs[3 * j + 2];
      const double wjb = WendlandC2::w(std::sqrt(dx * dx + dy * dy + dz * dz), 1.0 / hc);
      const double vb = s.mass[b] / kRho0;
      S += vb * wjb;
      se += vb * wjb * (s.porosity[b] + volume * wjb);
    }
    *eps_others = se / S;
    return s.out[j][GrainCoupling::kOutInterface + 2];
  };
  double eps_alone = 0.0, eps_bed = 0.0;
  const double alone = interface_force(false, &eps_alone), in_bed = interface_force(true, &eps_bed);
  const double expect = interface_weight(eps_bed, 0.37);
  std::printf("alone: eps_others %.15f, interface force %.5g; in the bed: eps_others %.4f, w %.4f, force ratio %.6f\n",
              eps_alone, alone, eps_bed, expect, in_bed / alone);
  EXPECT_NEAR(eps_alone, 1.0, 1e-12);
  EXPECT_LT(eps_bed, 0.6);
  EXPECT_GT(std::fabs(alone), 0.0);
  EXPECT_NEAR(in_bed / alone, expect, 1e-12);
}

// Held atoms (an inlet's buffer: their velocity prescribed, their forces discarded) take no
// part in the coupling: a grain among them gets the force it gets without them (drag, SPH
// force, saturation), to round-off, however fast they move; they get no reaction; their
// porosity is still computed (the inlet feeds with it). Without that exclusion the buffer
// drags the grains over an orifice without losing momentum itself.
TEST(GrainCoupling, HeldAtomsTakeNoPartInTheCoupling) {
  const double dx = 0.1, hc = 0.2, d = 0.1;
  auto build = [&](Scene &s, bool with_held) {
    const double lo = -0.6 + 0.013;
    for (int k = 0; k < 13; k++)
      for (int j = 0; j < 13; j++)
        for (int i = 0; i < 13; i++) {
          const bool upper = k >= 7;  // z > 0.05: the held half
          if (upper && !with_held) continue;
          s.fluid(lo + i * dx, lo + j * dx, lo + k * dx, dx * dx * dx, upper ? kHeldBit : 0);
        }
  };
  Scene a, b;
  build(a, true);
  build(b, false);
  const int ga = a.grain(0.01, -0.02, 0.03, d), gb = b.grain(0.01, -0.02, 0.03, d);
  a.finish();
  b.finish();
  a.held_bit = kHeldBit;
  for (Scene *s : {&a, &b})
    for (int k = 0; k < s->size(); k++) {
      if (s->mask[k] & kGrainBit) continue;
      const bool held = s->mask[k] & kHeldBit;
      s->v[k][0] = held ? 3.0 : 0.02;  // the held half streams through at 150x the liquid's speed
      s->v[k][2] = held ? 3.0 : -0.01;
      s->model.fields().fsph[3 * k + 2] = held ? 1.0 : 1e-3;
    }
  CouplingOptions o;
  o.hc = hc;
  o.drag = DragKind::DiFelice;
  o.epsmin = 0.01;
  o.relative_permeability = true;
  GrainCoupling ca, cb;
  ca.configure(o);
  cb.configure(o);
  a.porosity_pass(ca);
  b.porosity_pass(cb);
  a.forces(ca, 10);
  b.forces(cb, 10);
  EXPECT_NEAR(ca.saturation(ga), cb.saturation(gb), 1e-14);
  EXPECT_LT(cb.saturation(gb), 1.0);  // the grain sits at the liquid's edge
  double err = 0.0, scale = 0.0;
  for (int k = 0; k < GrainCoupling::kOutCols; k++) {
    err = std::fmax(err, std::fabs(a.out[ga][k] - b.out[gb][k]));
    scale = std::fmax(scale, std::fabs(b.out[gb][k]));
  }
  EXPECT_GT(scale, 0.0);
  EXPECT_LT(err, 1e-13 * scale);
  ca.reaction(a.atoms(), a.reaction.data());
  int held = 0;
  double held_porosity_min = 1.0;
  for (int k = 0; k < a.size(); k++)
    if (a.mask[k] & kHeldBit) {
      held++;
      for (int c = 0; c < 3; c++) EXPECT_EQ(a.f[k][c], 0.0);
      held_porosity_min = std::fmin(held_porosity_min, a.porosity[k]);
    }
  std::printf("%d held atoms: grain force %.4g, largest difference %.3g; held atoms' smallest porosity %.4f\n", held,
              scale, err, held_porosity_min);
  EXPECT_LT(held_porosity_min, 1.0);
}

// With the liquid's colour gradient g_a (the CSF's, pair sphdem surface_tension) the grain's
// wetting and interface energy acts on the liquid as the pressure Phi = E' W_aj on its free
// surface, 2 Phi_a V_a g_a (the sum form's uniform-pressure identity), instead of the kernel
// form -E' V_a grad_a W_aj that an incompressible liquid takes up as the suction P = -Phi
// (docs/theory.md, "A grain at the liquid's free surface"). On a liquid block with a flat free
// surface (g from the sum form at h = 1.5 dx, Omega = 1) and one grain alone at a 120 degree
// angle, at heights from phi = 0.07 to 0.93: the grain's force is the energy's gradient as
// before (bitwise), the liquid's total is minus the grain's to round-off (the surface sum's
// difference from it, D_j, goes back through V_a W_aj/Q_j: measured 3e-13 of the grain's
// force, tolerance 1e-12), and an atom below the surface layer (g = 0 there by the lattice's
// symmetry) feels only that share of D_j. With Phi taken at the interface above each surface
// atom (the CSF's colour profile) D_j is 4-5% of the grain's force at phi 0.5-0.93 and 12% at
// phi 0.07 (at the atoms themselves: 21% and 91%); tolerance 8% at phi 0.5-0.93, where the
// grains of the validation hold and are pushed in.
TEST(GrainInterface, WithTheColourGradientTheReactionIsAPressureOnTheFreeSurface) {
  const double dx = 0.05, h = 1.5 * dx, hc = 0.1;
  for (double z : {0.30, 0.34, 0.375, 0.41, 0.45}) {
    Scene s;
    fluid_lattice(s, 15, dx);  // [-0.35, 0.35]^3, free surface at z = 0.375
    const int nliquid = s.size();
    const int j = s.grain(0.0125, 0.0, z, 0.05);
    s.finish();
    std::vector<double> g(3 * static_cast<size_t>(s.size()), 0.0);
    for (int a = 0; a < nliquid; a++)
      for (int b = 0; b < nliquid; b++) {
        if (a == b) continue;
        double r[3], rr = 0.0;
        for (int d = 0; d < 3; d++) {
          r[d] = s.xs[3 * a + d] - s.xs[3 * b + d];
          rr += r[d] * r[d];
        }
        const double F = WendlandC2::grad_factor(std::sqrt(rr), 1.0 / h);
        for (int d = 0; d < 3; d++) g[3 * a + d] += s.mass[b] / kRho0 * F * r[d];
      }
    // the CSF's view of the surface: colour (self included), outward normal where |g| h > 0.01
    std::vector<double> colour(s.size(), 0.0), normal(3 * static_cast<size_t>(s.size()), 0.0), hs(s.size(), h);
    for (int a = 0; a < nliquid; a++) {
      for (int b = 0; b < nliquid; b++) {
        double rr = 0.0;
        for (int d = 0; d < 3; d++) rr += (s.xs[3 * a + d] - s.xs[3 * b + d]) * (s.xs[3 * a + d] - s.xs[3 * b + d]);
        colour[a] += s.mass[b] / kRho0 * WendlandC2::w(std::sqrt(rr), 1.0 / h);
      }
      const double gm = std::sqrt(g[3 * a] * g[3 * a] + g[3 * a + 1] * g[3 * a + 1] + g[3 * a + 2] * g[3 * a + 2]);
      if (gm * h > Csf::normal_threshold)
        for (int d = 0; d < 3; d++) normal[3 * a + d] = -g[3 * a + d] / gm;
    }
    CsfProfile profile;
    profile.build<WendlandC2>();
    const LiquidSurface surface{g.data(), normal.data(), colour.data(), hs.data(), &profile};
    GrainCoupling kernel_form = interface_coupling(hc, 0.07, 120.0);
    Scene reference = s;
    reference.finish();
    reference.porosity_pass(kernel_form);
    reference.forces(kernel_form);
    GrainCoupling c = interface_coupling(hc, 0.07, 120.0);
    s.porosity_pass(c);
    s.forces(c);
    for (int d = 0; d < 3; d++) EXPECT_EQ(s.fs[3 * j + d], reference.fs[3 * j + d]);
    std::vector<double> sums(GrainCoupling::kSurfaceSums * static_cast<size_t>(s.size()), 0.0);
    c.reaction(s.atoms(), s.reaction.data(), &surface, sums.data());
    std::vector<double> surface_only(s.fs);
    c.surface_residual(s.atoms(), sums.data());
    const double *D = &sums[GrainCoupling::kSurfaceSums * static_cast<size_t>(j)];
    double liquid[3] = {0, 0, 0}, interior = 0.0, share = 0.0;
    const double *grain = &s.fs[3 * j];
    for (int a = 0; a < nliquid; a++) {
      const double gm = std::sqrt(g[3 * a] * g[3 * a] + g[3 * a + 1] * g[3 * a + 1] + g[3 * a + 2] * g[3 * a + 2]);
      for (int d = 0; d < 3; d++) liquid[d] += s.fs[3 * a + d];
      if (gm * h < 1e-12)
        for (int d = 0; d < 3; d++) {
          interior = std::fmax(interior, std::fabs(surface_only[3 * a + d]));
          const double r[3] = {s.xs[3 * a] - s.xs[3 * j], s.xs[3 * a + 1] - s.xs[3 * j + 1], s.xs[3 * a + 2] - s.xs[3 * j + 2]};
          const double w = WendlandC2::w(std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]), 1.0 / hc);
          share = std::fmax(share, std::fabs(s.fs[3 * a + d] - s.mass[a] / kRho0 * w * D[d] / D[3]));
        }
    }
    const double gmag = std::sqrt(grain[0] * grain[0] + grain[1] * grain[1] + grain[2] * grain[2]);
    std::printf("z %.3f: phi %.4f, grain's force %.4g; the surface sum short of its opposite by %+.4f of it, liquid's total + grain's "
                "%.2g of it\n",
                z, s.out[j][GrainCoupling::kOutPhi], grain[2], -D[2] / grain[2],
                std::fabs(liquid[2] + grain[2]) / gmag);
    if (s.out[j][GrainCoupling::kOutPhi] > 0.45 && s.out[j][GrainCoupling::kOutPhi] < 0.95)
      EXPECT_LT(std::fabs(D[2]), 0.08 * gmag);
    EXPECT_LT(interior, 1e-12 * gmag);  // the surface form alone: nothing below the surface layer
    EXPECT_LT(share, 1e-12 * gmag);     // with the residual: its share of D_j alone
    for (int d = 0; d < 3; d++) EXPECT_LT(std::fabs(liquid[d] + grain[d]), 1e-12 * gmag);
  }
}

// --- `reaction residual`: the friction on the liquid's residual about its linear fit ----------

namespace {

// A jittered lattice of liquid (n per side, spacing dx, each atom moved by up to `jitter` dx)
// with grains in it, some near its edge (half kernels), each grain moving on its own.
struct ResidualScene {
  static constexpr double kDx = 0.1, kHc = 0.15, kD = 0.06;
  Scene s;
  std::vector<int> grains;
  explicit ResidualScene(unsigned seed, double jitter = 0.2, int n = 11) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double lo = -0.5 * (n - 1) * kDx;
    for (int k = 0; k < n; k++)
      for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
          s.fluid(lo + (i + jitter * u(rng)) * kDx, lo + (j + jitter * u(rng)) * kDx, lo + (k + jitter * u(rng)) * kDx,
                  kDx * kDx * kDx);
    for (int k = 0; k < 8; k++) grains.push_back(s.grain(0.3 * u(rng), 0.3 * u(rng), k < 2 ? -0.5 : 0.3 * u(rng), kD));
    s.finish();
    for (int j : grains)
      for (int c = 0; c < 3; c++) s.v[j][c] = 0.01 * u(rng);
  }
  // the liquid's velocity: u0 + A x (+ noise of that amplitude), and its SPH force
  void liquid_velocity(const double u0[3], const double A[3][3], double noise = 0.0, unsigned seed = 3) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int b = 0; b < s.size(); b++) {
      if (s.mask[b] & kGrainBit) continue;
      for (int c = 0; c < 3; c++) {
        s.v[b][c] = u0[c] + A[c][0] * s.x[b][0] + A[c][1] * s.x[b][1] + A[c][2] * s.x[b][2] + noise * u(rng);
        s.model.fields().fsph[3 * b + c] = 1e-4 * (c + 1);
      }
    }
  }
  // the reaction's force on each liquid atom (3 per atom, the grains' rows 0) and the grains'
  // outputs, for the reaction `kind`
  std::vector<double> reaction(ReactionKind kind, std::vector<double> *grain_out = nullptr, int *fallbacks = nullptr) {
    GrainCoupling c = coupling(kHc, DragKind::DiFelice, kind);
    for (int b = 0; b < s.size(); b++)
      for (int k = 0; k < 3; k++) s.f[b][k] = 0.0;
    s.porosity_pass(c);
    for (int j : grains)  // a fresh slip history: every kind sees the same first step
      GrainCoupling::reset_grain(s.out[j], s.reaction[j], s.state[j], GrainCoupling::kResidualReactionCols);
    s.forces(c);
    if (grain_out) grain_out->assign(s.out_s.begin(), s.out_s.end());
    if (fallbacks) *fallbacks = c.residual_fallbacks();
    for (int j : grains)
      for (int k = 0; k < 3; k++) s.f[j][k] = 0.0;
    c.reaction(s.atoms(), s.reaction.data());
    return s.fs;
  }
};

double largest(const std::vector<double> &v) {
  double m = 0.0;
  for (double x : v) m = std::fmax(m, std::fabs(x));
  return m;
}

double largest_difference(const std::vector<double> &a, const std::vector<double> &b) {
  double m = 0.0;
  for (size_t i = 0; i < a.size(); i++) m = std::fmax(m, std::fabs(a[i] - b[i]));
  return m;
}

}  // namespace

// A flow linear in space (a uniform stream, a shear, a rotation and a strain at once) has no
// residual about its fit in any kernel, so the residual reaction is the published one to
// round-off at every liquid atom, however the atoms are placed (a jittered lattice, kernels cut
// by the liquid's edge), while the local reaction's friction on u_a - u_j is not zero there:
// the coupling's viscosity that the residual form removes. Tolerance 1e-12 of the largest
// reaction force: the fit's round-off over sums of ~100 atoms (measured 6e-16); the local
// form differs by 15% of it.
TEST(ResidualReaction, LeavesALinearFlowAlone) {
  ResidualScene scene(17);
  const double u0[3] = {0.01, -0.02, 0.005};
  const double A[3][3] = {{0.1, 0.3, -0.2}, {-0.15, 0.05, 0.25}, {0.2, -0.1, -0.15}};
  scene.liquid_velocity(u0, A);
  int fallbacks = -1;
  const std::vector<double> mean = scene.reaction(ReactionKind::Mean);
  const std::vector<double> local = scene.reaction(ReactionKind::Local);
  const std::vector<double> residual = scene.reaction(ReactionKind::Residual, nullptr, &fallbacks);
  const double scale = largest(mean);
  const double off_residual = largest_difference(residual, mean) / scale,
               off_local = largest_difference(local, mean) / scale;
  std::printf("linear flow: |residual - mean| %.3g, |local - mean| %.3g of the largest reaction force\n", off_residual,
              off_local);
  EXPECT_EQ(fallbacks, 0);
  EXPECT_LT(off_residual, 1e-12);
  EXPECT_GT(off_local, 1e-2);  // the check can tell the residual from the local form
}

// On a flow with particle-scale motion (a linear flow plus random velocities), each liquid
// atom's force is -V_a sum_j W_aj [f_j/S_j + (chi beta_j/S_j)((u_a - u_j) - G_j (x_a - x-bar_j))]
// with G_j the weighted least-squares gradient: checked against a direct evaluation of that
// formula (the fit by the normal equations, solved here by Cramer's rule), to 1e-12 of the
// largest force (round-off of the two orders of summation; measured 7e-16). The grain's
// force is the local reaction's, bit for bit (its drag is on the Shepard mean either way).
TEST(ResidualReaction, IsTheFrictionOnTheResidualAboutTheFit) {
  ResidualScene scene(23);
  const double u0[3] = {0.0, 0.01, -0.01};
  const double A[3][3] = {{0.05, 0.2, 0.0}, {0.0, -0.1, 0.1}, {0.3, 0.0, 0.05}};
  scene.liquid_velocity(u0, A, 0.02);
  std::vector<double> out_local, out_residual;
  scene.reaction(ReactionKind::Local, &out_local);
  const std::vector<double> residual = scene.reaction(ReactionKind::Residual, &out_residual);
  for (size_t i = 0; i < out_local.size(); i++) EXPECT_EQ(out_local[i], out_residual[i]) << "grain output " << i;
  // the direct evaluation, over every atom and grain
  Scene &s = scene.s;
  const double hinv = 1.0 / ResidualScene::kHc;
  std::vector<double> expected(s.fs.size(), 0.0);
  for (int j : scene.grains) {
    const double *xj = s.x[j];
    auto weight = [&](int b) {
      const double r[3] = {s.x[b][0] - xj[0], s.x[b][1] - xj[1], s.x[b][2] - xj[2]};
      return s.mass[b] / kRho0 * WendlandC2::w(std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]), hinv);
    };
    double S = 0.0, xbar[3] = {0, 0, 0}, ubar[3] = {0, 0, 0};
    for (int b = 0; b < s.size(); b++) {
      if (s.mask[b] & kGrainBit) continue;
      const double vw = weight(b);
      S += vw;
      for (int c = 0; c < 3; c++) {
        xbar[c] += vw * s.x[b][c];
        ubar[c] += vw * s.v[b][c];
      }
    }
    ASSERT_GT(S, 0.1);
    for (int c = 0; c < 3; c++) {
      xbar[c] /= S;
      ubar[c] /= S;
    }
    double M[3][3] = {}, C[3][3] = {};
    for (int b = 0; b < s.size(); b++) {
      if (s.mask[b] & kGrainBit) continue;
      const double vw = weight(b);
      for (int p = 0; p < 3; p++)
        for (int q = 0; q < 3; q++) {
          M[p][q] += vw * (s.x[b][p] - xbar[p]) * (s.x[b][q] - xbar[q]);
          C[p][q] += vw * (s.v[b][p] - ubar[p]) * (s.x[b][q] - xbar[q]);
        }
    }
    auto det3 = [](const double m[3][3]) {
      return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
             m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    };
    double G[3][3];  // G M = C, row by row: M g_c = c_c (M symmetric), by Cramer's rule
    for (int c = 0; c < 3; c++)
      for (int e = 0; e < 3; e++) {
        double Me[3][3];
        for (int p = 0; p < 3; p++)
          for (int q = 0; q < 3; q++) Me[p][q] = q == e ? C[c][p] : M[p][q];
        G[c][e] = det3(Me) / det3(M);
      }
    const double *out = &out_local[static_cast<size_t>(j) * GrainCoupling::kOutCols];
    const double *sums_slip = s.reaction[j];  // chi beta/S_j, the grain's own coefficient
    const double coef = sums_slip[3];
    for (int b = 0; b < s.size(); b++) {
      if (s.mask[b] & kGrainBit) continue;
      const double vw = weight(b);
      if (vw == 0.0) continue;
      for (int c = 0; c < 3; c++) {
        double resid = s.v[b][c] - ubar[c];
        for (int e = 0; e < 3; e++) resid -= G[c][e] * (s.x[b][e] - xbar[e]);
        expected[3 * b + c] -= vw * (out[c] / S + coef * resid);
      }
    }
  }
  const double err = largest_difference(residual, expected) / largest(expected);
  std::printf("residual reaction against its formula: %.3g of the largest force\n", err);
  EXPECT_LT(err, 1e-12);
}

// A held bed in a liquid at rest: no slip anywhere, so every form of the reaction is the
// published one (the residual of a liquid at rest is zero in every kernel), the grains feel
// the same force, and the liquid the same reaction, to round-off: the equilibrium of the
// published form (pressure gradient, gravity and reaction cancelling at every liquid atom,
// docs/theory.md) is kept. The liquid's SPH force is a uniform pressure gradient (the
// hydrostatic column's), which the grains feel as buoyancy. Tolerance 1e-12 of the largest
// force (round-off; measured 0: the residual's terms vanish exactly).
TEST(ResidualReaction, KeepsAHeldBedInALiquidAtRestInEquilibrium) {
  ResidualScene scene(31);
  for (int j : scene.grains)
    for (int c = 0; c < 3; c++) scene.s.v[j][c] = 0.0;
  const double zero[3] = {0, 0, 0}, none[3][3] = {};
  scene.liquid_velocity(zero, none);
  for (int b = 0; b < scene.s.size(); b++)
    if (!(scene.s.mask[b] & kGrainBit))
      for (int c = 0; c < 3; c++) scene.s.model.fields().fsph[3 * b + c] = c == 2 ? 9.81 * scene.s.mass[b] : 0.0;
  std::vector<double> out_mean, out_residual;
  const std::vector<double> mean = scene.reaction(ReactionKind::Mean, &out_mean);
  const std::vector<double> residual = scene.reaction(ReactionKind::Residual, &out_residual);
  const double scale = largest(mean);
  ASSERT_GT(scale, 0.0);
  EXPECT_LT(largest_difference(residual, mean) / scale, 1e-12);
  EXPECT_LT(largest_difference(out_residual, out_mean) / largest(out_mean), 1e-12);
}

// The degenerate kernels fall back to the local reaction (G_j = 0): a grain whose kernel
// holds a few liquid atoms (five, n_eff below kResidualMinAtoms: a fit with four unknowns per
// component would take their motion as a gradient) and a grain in a flat sheet of liquid (one
// plane of atoms: its spread across the sheet is zero, the gradient across it undetermined).
// Each is then the local reaction exactly, and counted as a fallback; a grain in the bulk
// (n_eff 22 at h_c = 1.5 dx) is not, and differs from the local reaction.
TEST(ResidualReaction, DegenerateKernelsFallBackToTheLocalReaction) {
  for (int geometry = 0; geometry < 3; geometry++) {
    Scene s;
    const double dx = 0.1, hc = 0.15;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    if (geometry == 0) {  // five atoms near the grain
      for (int k = 0; k < 5; k++) s.fluid(0.08 * u(rng), 0.08 * u(rng), 0.08 * u(rng), dx * dx * dx);
    } else if (geometry == 1) {  // a sheet: one plane of atoms through the grain, n_eff 32 (not too few)
      for (int j = -8; j <= 8; j++)
        for (int i = -8; i <= 8; i++)
          s.fluid(0.5 * (i + 0.2 * u(rng)) * dx, 0.5 * (j + 0.2 * u(rng)) * dx, 0.01, dx * dx * dx);
    } else {  // the bulk: a full lattice
      fluid_lattice(s, 9, dx, 0.01);
    }
    const int g = s.grain(0.0, 0.0, 0.0, 0.06);
    s.finish();
    s.v[g][0] = 0.01;
    for (int b = 0; b < s.size(); b++)
      if (b != g)
        for (int c = 0; c < 3; c++) s.v[b][c] = 0.02 * u(rng) + 0.1 * s.x[b][(c + 1) % 3];
    std::vector<double> forces[2];
    int fallbacks = -1;
    for (ReactionKind kind : {ReactionKind::Local, ReactionKind::Residual}) {
      GrainCoupling c = coupling(hc, DragKind::Stokes, kind);
      for (double &f : s.fs) f = 0.0;
      GrainCoupling::reset_grain(s.out[g], s.reaction[g], s.state[g], GrainCoupling::kResidualReactionCols);
      s.porosity_pass(c);
      s.forces(c);
      s.f[g][0] = s.f[g][1] = s.f[g][2] = 0.0;
      c.reaction(s.atoms(), s.reaction.data());
      if (kind == ReactionKind::Residual) fallbacks = c.residual_fallbacks();
      forces[kind == ReactionKind::Residual] = s.fs;
    }
    const double diff = largest_difference(forces[0], forces[1]) / largest(forces[0]);
    std::printf("geometry %d: fallbacks %d, |residual - local| %.3g of the largest force\n", geometry, fallbacks, diff);
    if (geometry < 2) {
      EXPECT_EQ(fallbacks, 1) << "geometry " << geometry;
      EXPECT_LT(diff, 1e-12) << "geometry " << geometry;
    } else {
      EXPECT_EQ(fallbacks, 0);
      EXPECT_GT(diff, 1e-2);
    }
  }
}
