// Unit tests of the host-free LB core: velocity set, operators, the fused row kernels,
// bounce-back and a periodic halo on one rank.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <random>

#include "core/lb/collision.h"
#include "core/lb/halo.h"
#include "core/lb/ladd.h"
#include "core/lb/lubrication.h"
#include "core/lb/lattice.h"
#include "core/lb/stream_collide.h"

using namespace fluids::lb;

TEST(D3Q19, WeightsAndIsotropy) {
  double sw = 0, sc[3] = {0, 0, 0}, scc[3][3] = {};
  for (int q = 0; q < Q; q++) {
    sw += kW[q];
    for (int a = 0; a < 3; a++) {
      sc[a] += kW[q] * kC[q][a];
      for (int b = 0; b < 3; b++) scc[a][b] += kW[q] * kC[q][a] * kC[q][b];
    }
    for (int a = 0; a < 3; a++) EXPECT_EQ(kC[kOpposite[q]][a], -kC[q][a]);
  }
  EXPECT_NEAR(sw, 1.0, 1e-15);
  for (int a = 0; a < 3; a++) {
    EXPECT_NEAR(sc[a], 0.0, 1e-15);
    for (int b = 0; b < 3; b++) EXPECT_NEAR(scc[a][b], a == b ? kCs2 : 0.0, 1e-15);
  }
}

// One node: mass is kept exactly (to round-off) and momentum gains exactly F.
template <class Op> void check_conservation() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-0.01, 0.01);
  CollisionParams p;
  p.omega = 1.0 / 0.7;
  p.omega_minus = 1.0 / (0.5 + (3.0 / 16) / 0.2);
  const double F[3] = {1e-4, -2e-4, 3e-5};
  double f[Q];
  for (int q = 0; q < Q; q++) f[q] = kW[q] * (1.0 + U(rng));
  double rho = 0, j[3] = {0, 0, 0};
  for (int q = 0; q < Q; q++) {
    rho += f[q];
    for (int d = 0; d < 3; d++) j[d] += kC[q][d] * f[q];
  }
  const double u[3] = {(j[0] + 0.5 * F[0]) / rho, (j[1] + 0.5 * F[1]) / rho, (j[2] + 0.5 * F[2]) / rho};
  Op::collide(f, rho, u, F, p);
  double rho2 = 0, j2[3] = {0, 0, 0};
  for (int q = 0; q < Q; q++) {
    rho2 += f[q];
    for (int d = 0; d < 3; d++) j2[d] += kC[q][d] * f[q];
  }
  EXPECT_NEAR(rho2, rho, 1e-15);
  for (int d = 0; d < 3; d++) EXPECT_NEAR(j2[d], j[d] + F[d], 1e-15);
}

TEST(Collision, ConservesMassAndAddsForce) {
  check_conservation<Bgk>();
  check_conservation<Trt>();
  check_conservation<Regularized>();
}

// The row kernels of stream_collide must equal the node-by-node operators.
template <class Op> void check_row_kernel_matches_node_operator() {
  Lattice lat(7, 3, 2);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-0.02, 0.02);
  for (int q = 0; q < Q; q++)
    for (std::size_t s = 0; s < lat.size(); s++) lat.f(q)[s] = kW[q] * (1.0 + U(rng));
  CollisionParams p;
  p.omega = 1.0 / 0.9;
  p.omega_minus = 1.0 / (0.5 + (3.0 / 16) / 0.4);
  p.accel[0] = 1e-5;
  p.accel[2] = -3e-6;
  Lattice ref = lat;
  stream_collide<Op, ConstantForce>(lat, p);
  for (int k = 0; k < 2; k++)
    for (int j = 0; j < 3; j++)
      for (int i = 0; i < 7; i++) {
        const std::size_t x = ref.index(i, j, k);
        double f[Q], rho = 0, jm[3] = {0, 0, 0};
        for (int q = 0; q < Q; q++) {
          f[q] = ref.f(q)[x - ref.offset(q)];
          rho += f[q];
          for (int d = 0; d < 3; d++) jm[d] += kC[q][d] * f[q];
        }
        const double F[3] = {rho * p.accel[0], rho * p.accel[1], rho * p.accel[2]};
        const double u[3] = {(jm[0] + 0.5 * F[0]) / rho, (jm[1] + 0.5 * F[1]) / rho, (jm[2] + 0.5 * F[2]) / rho};
        Op::collide(f, rho, u, F, p);
        for (int q = 0; q < Q; q++) EXPECT_NEAR(lat.f_next(q)[x], f[q], 1e-15) << Op::name << " q=" << q;
      }
}

TEST(StreamCollide, RowKernelsMatchNodeOperators) {
  check_row_kernel_matches_node_operator<Bgk>();
  check_row_kernel_matches_node_operator<Trt>();
  check_row_kernel_matches_node_operator<Regularized>();
}

// A resting wall reflects: what leaves the fluid towards the wall comes back reversed.
TEST(BounceBack, RestingAndMovingWall) {
  Lattice lat(1, 1, 3);
  for (int i = -1; i <= 1; i++)
    for (int j = -1; j <= 1; j++) lat.solid[lat.index(i, j, 3)] = 1;  // z halo above: wall
  for (int q = 0; q < Q; q++) lat.f(q)[lat.index(0, 0, 2)] = 0.01 * (q + 1);
  std::vector<double> uw(3 * lat.size(), 0.0);
  const std::size_t wall = lat.index(0, 0, 3);
  for (int i = -1; i <= 1; i++)
    for (int j = -1; j <= 1; j++) uw[3 * lat.index(i, j, 3)] = 0.05;  // the whole wall moves in x
  auto links = find_boundary_links(lat, &uw);
  bounce_back(lat, links);
  const int up = 5;  // (0,0,1)
  EXPECT_DOUBLE_EQ(lat.f(kOpposite[up])[wall], lat.f(up)[lat.index(0, 0, 2)]);  // c.u_w = 0 for this link
  const int upx = 11;  // (1,0,1)
  double rho = 0;
  for (int q = 0; q < Q; q++) rho += lat.f(q)[lat.index(0, 0, 2)];
  const std::size_t s = lat.index(0, 0, 2) + lat.offset(upx);
  EXPECT_NEAR(lat.f(kOpposite[upx])[s], lat.f(upx)[lat.index(0, 0, 2)] - 6.0 * kW[upx] * rho * 0.05, 1e-16);
}

TEST(Halo, PeriodicSingleRankCopiesCrossingPopulations) {
  Lattice lat(4, 3, 2);
  for (int q = 0; q < Q; q++)
    for (int k = 0; k < 2; k++)
      for (int j = 0; j < 3; j++)
        for (int i = 0; i < 4; i++) lat.f(q)[lat.index(i, j, k)] = 1000 * q + 100 * k + 10 * j + i;
  ProcessGrid g;
  g.comm = MPI_COMM_SELF;
  HaloExchange h;
  h.exchange(lat, false, g);
  // the left halo in x holds, for populations moving +x, the right-most column
  for (int q = 0; q < Q; q++) {
    if (kC[q][0] != 1) continue;
    EXPECT_EQ(lat.f(q)[lat.index(-1, 1, 0)], lat.f(q)[lat.index(3, 1, 0)]);
  }
  // an edge halo node (-1, -1) for a population moving +x+y comes from (3, 2)
  EXPECT_EQ(lat.f(7)[lat.index(-1, -1, 1)], lat.f(7)[lat.index(3, 2, 1)]);
}

TEST(Halo, FieldExchangeFillsEveryHaloNodeWithItsPeriodicImage) {
  Lattice lat(4, 3, 5);
  std::vector<double> field(lat.size(), -7.0);
  for (int k = 0; k < 5; k++)
    for (int j = 0; j < 3; j++)
      for (int i = 0; i < 4; i++) field[lat.index(i, j, k)] = 100 * k + 10 * j + i;
  ProcessGrid g;
  g.comm = MPI_COMM_SELF;
  HaloExchange h;
  h.exchange_field(lat, field, g);
  auto wrap = [](int a, int n) { return (a + n) % n; };
  for (int k = -1; k <= 5; k++)
    for (int j = -1; j <= 3; j++)
      for (int i = -1; i <= 4; i++)
        EXPECT_EQ(field[lat.index(i, j, k)], 100 * wrap(k, 5) + 10 * wrap(j, 3) + wrap(i, 4)) << i << " " << j << " " << k;
  // a wall face keeps its halo
  std::vector<double> walled(lat.size(), -7.0);
  for (int k = 0; k < 5; k++)
    for (int j = 0; j < 3; j++)
      for (int i = 0; i < 4; i++) walled[lat.index(i, j, k)] = 1.0;
  g.has_left[2] = g.has_right[2] = false;
  h.exchange_field(lat, walled, g);
  EXPECT_EQ(walled[lat.index(1, 1, -1)], -7.0);
  EXPECT_EQ(walled[lat.index(-1, 1, 2)], 1.0);
}

// The covering kept by a restart (covering_id, restore_covering) makes the next map() the
// unbroken run's: nothing newly covered, the nodes the grain left refilled and paid for.
TEST(Ladd, RestoredCoveringContinuesAsTheUnbrokenRun) {
  Lattice base(16, 16, 16);
  for (int q = 0; q < Q; q++)
    for (std::size_t s = 0; s < base.size(); s++) base.f(q)[s] = kW[q];
  std::vector<LbParticle> before{LbParticle{{7.3, 7.6, 7.9}, {0.01, 0, 0}, {0, 0, 0}, 4.0, 5}};
  std::vector<LbParticle> after{LbParticle{{7.9, 7.6, 7.9}, {0.01, 0, 0}, {0, 0, 0}, 4.0, 5}};
  LaddCoupling unbroken;
  ParticleExchange ex;
  unbroken.map(base, before, ex);
  std::vector<double> ids(base.size());
  for (std::size_t s = 0; s < base.size(); s++) ids[s] = static_cast<double>(unbroken.covering_id(s));
  Lattice restarted = base;
  for (std::size_t s = 0; s < restarted.size(); s++)
    if (restarted.solid[s] == LaddCoupling::kParticle) restarted.solid[s] = 0;  // as build_geometry leaves it
  LaddCoupling fresh;
  fresh.restore_covering(restarted, ids);
  EXPECT_EQ(restarted.solid, base.solid);
  ParticleExchange e1, e2;
  unbroken.map(base, after, e1);
  fresh.map(restarted, after, e2);
  EXPECT_EQ(e1.force, e2.force);
  EXPECT_EQ(e1.torque, e2.torque);
  EXPECT_EQ(e1.mass_change, e2.mass_change);
  EXPECT_NE(e1.mass_change, 0.0);  // the move covered and uncovered nodes
  EXPECT_EQ(restarted.solid, base.solid);
  for (int q = 0; q < Q; q++)
    for (std::size_t s = 0; s < base.size(); s++) ASSERT_EQ(base.f(q)[s], restarted.f(q)[s]);
}

// A grain in fluid at rest (f = w): no force; moving, the link force opposes its velocity.
TEST(Ladd, RestingAndMovingGrainInFluidAtRest) {
  Lattice lat(16, 16, 16);
  for (int q = 0; q < Q; q++)
    for (std::size_t s = 0; s < lat.size(); s++) lat.f(q)[s] = kW[q];
  LaddCoupling ladd;
  LbParticle p{{7.3, 7.6, 7.9}, {0, 0, 0}, {0, 0, 0}, 4.0, 1};
  std::vector<LbParticle> parts{p};
  ParticleExchange ex;
  ladd.map(lat, parts, ex);
  int covered = 0;
  for (std::size_t s = 0; s < lat.size(); s++) covered += lat.solid[s] == LaddCoupling::kParticle;
  EXPECT_NEAR(covered, 4.0 / 3.0 * M_PI * 64.0, 0.05 * 4.0 / 3.0 * M_PI * 64.0);  // node count ~ volume
  // covering took the nodes' (zero) momentum and their mass
  EXPECT_NEAR(ex.mass_change, -covered, 1e-12);
  ladd.bounce(lat, parts, ex);
  for (int d = 0; d < 3; d++) {
    EXPECT_NEAR(ex.force[d], 0.0, 1e-13);
    EXPECT_NEAR(ex.torque[d], 0.0, 1e-13);
  }
  // moving along x, centred on a cell corner so that the discrete sphere is mirror
  // symmetric: the force opposes the motion and has no sideways part (to round-off)
  parts[0] = LbParticle{{7.5, 7.5, 7.5}, {0.01, 0, 0}, {0, 0, 0}, 4.0, 1};
  ParticleExchange ex2;
  ladd.map(lat, parts, ex2);
  for (int q = 0; q < Q; q++)
    for (std::size_t s = 0; s < lat.size(); s++)
      if (!lat.solid[s]) lat.f(q)[s] = kW[q];
  ladd.bounce(lat, parts, ex2);
  EXPECT_LT(ex2.force[0], 0.0);
  EXPECT_NEAR(ex2.force[1], 0.0, 1e-14);
  EXPECT_NEAR(ex2.force[2], 0.0, 1e-14);
}

// The exchange is linear in the grain's velocity: bounce() with any (U, Omega) gives
// G0 - Z Y from link_sums() to round-off, so the implicit velocity that solves
// (M + theta Z) Y = M Y_now + theta (G_other + G0) makes the grain's update and the
// fluid's momentum loss one and the same force.
TEST(Ladd, LinkSumsGiveTheExchangeAndTheImplicitVelocity) {
  Lattice lat(16, 16, 16);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-0.002, 0.002);
  LaddCoupling ladd;
  std::vector<LbParticle> parts{LbParticle{{7.3, 7.6, 7.9}, {0, 0, 0}, {0, 0, 0}, 4.0, 1}};
  ParticleExchange ex;
  ladd.map(lat, parts, ex);  // covers nodes of an empty lattice: no momentum exchanged yet
  for (int q = 0; q < Q; q++)
    for (std::size_t s = 0; s < lat.size(); s++) lat.f(q)[s] = lat.solid[s] ? 0.0 : kW[q] + noise(rng) * kW[q];
  std::vector<double> sums;
  ladd.link_sums(lat, parts, sums);
  const double y[6] = {0.01, -0.004, 0.002, 0.001, 0.0005, -0.002};
  for (int d = 0; d < 3; d++) {
    parts[0].v[d] = y[d];
    parts[0].omega[d] = y[3 + d];
  }
  Lattice copy = lat;  // bounce() writes populations; the check below reads none
  ladd.bounce(copy, parts, ex);
  // Z Y from the upper triangle
  double zy[6] = {0, 0, 0, 0, 0, 0};
  const double *z = &sums[6];
  for (int d = 0; d < 6; d++)
    for (int e = d; e < 6; e++, z++) {
      zy[d] += *z * y[e];
      if (e != d) zy[e] += *z * y[d];
    }
  for (int d = 0; d < 3; d++) {
    EXPECT_NEAR(ex.force[d], sums[d] - zy[d], 1e-13);
    EXPECT_NEAR(ex.torque[d], sums[3 + d] - zy[3 + d], 1e-12);
  }
  // the solve: residual of (M + theta Z) Y = M Y_now + theta (G_other + G0)
  const double m = 30.0, inertia = 0.4 * m * 16.0, theta = 0.5;
  const double now[6] = {0.003, 0, -0.001, 0, 0.0002, 0}, other[6] = {0.01, 0.02, -0.03, 0.1, 0, -0.05};
  double yi[6];
  implicit_velocity(sums.data(), m, inertia, theta, now, other, yi);
  double zyi[6] = {0, 0, 0, 0, 0, 0};
  z = &sums[6];
  for (int d = 0; d < 6; d++)
    for (int e = d; e < 6; e++, z++) {
      zyi[d] += *z * yi[e];
      if (e != d) zyi[e] += *z * yi[d];
    }
  for (int d = 0; d < 6; d++) {
    const double mm = d < 3 ? m : inertia;
    EXPECT_NEAR(mm * yi[d] + theta * zyi[d], mm * now[d] + theta * (other[d] + sums[d]), 1e-12);
  }
}

// Lubrication: the squeeze term is the leading 6 pi mu beta^2 U/h minus its value at the
// cutoff, zero beyond it, constant below hmin; the wall is the a2 -> infinity limit.
TEST(Lubrication, SqueezeShearWallAndCutoffs) {
  LubricationParams p;
  p.mu = 0.1;
  p.hc_normal = 2.0 / 3.0;
  p.hc_tangential = 0.5;
  p.hmin = 0.01;
  const double n[3] = {1, 0, 0}, u[3] = {0.01, 0, 0};
  const double a = 5.0, h = 0.2;
  auto f = lubrication(n, h, u, a, a, p);
  const double beta = a / 2;
  EXPECT_NEAR(f.f1[0], -6 * M_PI * p.mu * beta * beta * (1 / h - 1 / p.hc_normal) * 0.01, 1e-15);
  EXPECT_EQ(lubrication(n, 0.7, u, a, a, p).f1[0], 0.0);                      // beyond both cutoffs
  EXPECT_NEAR(lubrication(n, p.hc_normal * (1 - 1e-9), u, a, a, p).f1[0], 0.0, 1e-9);  // continuous at h_c
  EXPECT_EQ(lubrication(n, 1e-4, u, a, a, p).f1[0], lubrication(n, -0.3, u, a, a, p).f1[0]);  // floor, contact
  // a very large second sphere tends to the wall
  const auto wall = lubrication(n, h, u, a, 0.0, p), big = lubrication(n, h, u, a, 1e9, p);
  EXPECT_NEAR(big.f1[0] / wall.f1[0], 1.0, 1e-6);
  // shear: tangential force opposes the tangential slip, torque = a n x f_t
  const double ut[3] = {0, 0.02, 0};
  const auto s = lubrication(n, h, ut, a, a, p);
  EXPECT_LT(s.f1[1], 0.0);
  EXPECT_NEAR(s.f1[0], 0.0, 1e-18);
  EXPECT_NEAR(s.t1[2], a * s.f1[1], 1e-15);
  const auto sw = lubrication(n, h, ut, a, 0.0, p), sb = lubrication(n, h, ut, a, 1e9, p);
  EXPECT_NEAR(sb.f1[1] / sw.f1[1], 1.0, 1e-6);
}

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  const int rc = RUN_ALL_TESTS();
  MPI_Finalize();
  return rc;
}
