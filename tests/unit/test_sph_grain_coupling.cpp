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

constexpr int kFluidBit = 1, kGrainBit = 2, kWallBit = 4;
constexpr double kRho0 = 1000.0, kMu = 1e-3;

// Fluid atoms (mobile or wall) and grains, with the host arrays the coupling reads and writes.
struct Scene {
  std::vector<double> xs, vs, fs, mass, radius, wet;
  std::vector<int> mask;
  std::vector<double *> x, v, f;
  std::vector<double> porosity, out_s, reaction_s, state_s;
  std::vector<double *> out, reaction, state;
  SphModel model;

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
    reaction_s.assign(static_cast<size_t>(n) * GrainCoupling::kReactionCols, 0.0);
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
      reaction[i] = &reaction_s[static_cast<size_t>(i) * GrainCoupling::kReactionCols];
      state[i] = &state_s[static_cast<size_t>(i) * GrainCoupling::kStateCols];
      GrainCoupling::reset_grain(out[i], reaction[i], state[i]);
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
    return a;
  }
  GrainView grains() const { return {kGrainBit, radius.data()}; }
  GrainArrays arrays() { return {porosity.data(), out.data(), reaction.data(), state.data()}; }
  // frame (skin 0) and porosity pass
  void porosity_pass(GrainCoupling &c) {
    c.build_frame(atoms(), grains(), wet.data(), 0.0);
    c.porosity(atoms(), grains(), porosity.data());
  }
  GrainFigures forces(GrainCoupling &c, long long step = 0) {
    return c.grain_forces(atoms(), grains(), model, arrays(), GrainStep{step, 1, 1.0});
  }
};

GrainCoupling coupling(double hc, DragKind drag = DragKind::Stokes, bool local = true,
                       KernelKind kernel = KernelKind::Wendland) {
  CouplingOptions o;
  o.hc = hc;
  o.drag = drag;
  o.local_reaction = local;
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
      GrainCoupling c = coupling(hc, DragKind::Stokes, true, kernel);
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

// One grain at rest in a uniform stream, its first step (no slip history; a step other than
// 0, where a new grain's slip step -1 would read as the previous one's, see
// docs/architecture.md): the drag is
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
// to round-off, with the local and the mean reaction, random liquid velocities and SPH
// forces, grains near a wet wall (chi < 1 there) and several grains sharing liquid.
TEST(GrainCoupling, ReactionBalancesTheGrainForces) {
  for (bool local : {true, false}) {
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
    GrainCoupling c = coupling(hc, DragKind::DiFelice, local);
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
                local ? "local" : "mean", scale, chimin, err);
    EXPECT_LT(chimin, 0.99);  // the wall's grains are partly wetted
    EXPECT_LT(err, 1e-13);
  }
}
