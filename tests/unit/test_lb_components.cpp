// Unit tests of the lattice with several components: storage, halo of every component,
// the wall layers of a field exchange, and the Shan-Chen step (forces, conservation, the
// staged row kernel against a node-by-node reference built from collision.h, the
// look-ahead of stage 1 against the step's own).
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <cstring>
#include <random>
#include <type_traits>

#include "core/lb/collision.h"
#include "core/lb/halo.h"
#include "core/lb/ladd.h"
#include "core/lb/lattice.h"
#include "core/lb/model.h"
#include "core/lb/shan_chen.h"

using namespace fluids::lb;

namespace {
ProcessGrid single_rank(bool periodic[3]) {
  ProcessGrid g;
  g.comm = MPI_COMM_SELF;
  for (int d = 0; d < 3; d++) g.has_left[d] = g.has_right[d] = periodic[d];
  return g;
}
ShanChen two_components(double G) {
  ShanChen sc;
  sc.components = 2;
  sc.G = {0.0, G, G, 0.0};
  return sc;
}
// Sum over the owned nodes of every component's Shan-Chen force, and the sum of the
// magnitudes (the scale round-off is judged against).
void total_force(const Lattice &lat, const ShanChen &sc, const ComponentFields &fields, double total[3],
                 double &scale) {
  total[0] = total[1] = total[2] = scale = 0.0;
  for (int c = 0; c < sc.components; c++)
    for (int k = 0; k < lat.nz(); k++)
      for (int j = 0; j < lat.ny(); j++)
        for (int i = 0; i < lat.nx(); i++) {
          double F[3];
          shan_chen_force(lat, lat.index(i, j, k), c, sc, fields, F);
          for (int d = 0; d < 3; d++) {
            total[d] += F[d];
            scale += std::fabs(F[d]);
          }
        }
}
}  // namespace

TEST(Components, EachOwnsItsPopulationsAndTheHaloCarriesAll) {
  Lattice lat(4, 3, 2, 3);
  ASSERT_EQ(lat.components(), 3);
  for (int c = 0; c < 3; c++)
    for (int q = 0; q < Q; q++)
      for (int k = 0; k < 2; k++)
        for (int j = 0; j < 3; j++)
          for (int i = 0; i < 4; i++) lat.f(q, c)[lat.index(i, j, k)] = 10000 * c + 100 * q + 10 * j + i;
  EXPECT_NE(lat.f(0, 0), lat.f(0, 1));
  bool periodic[3] = {true, true, true};
  HaloExchange halo;
  halo.exchange(lat, false, single_rank(periodic), true);
  for (int c = 0; c < 3; c++)
    for (int q = 0; q < Q; q++) EXPECT_EQ(lat.f(q, c)[lat.index(-1, 2, 0)], lat.f(q, c)[lat.index(3, 2, 0)]);
  // swap() swaps every component
  const double *before = lat.f(5, 2);
  lat.swap();
  EXPECT_NE(lat.f(5, 2), before);
  EXPECT_EQ(lat.f_next(5, 2), before);
}

// A value computed in a wall layer (the virtual density of a wall) reaches the corner of
// the halo that a D3Q19 edge link reads: here the local periodic copy along x carries the
// z-wall layer.
TEST(Components, FieldExchangeCarriesWallLayers) {
  Lattice lat(4, 3, 2);
  bool walls_in_z[3] = {true, true, false};
  const ProcessGrid grid = single_rank(walls_in_z);
  std::vector<double> field(lat.size(), -1.0);
  for (int j = 0; j < 3; j++)
    for (int i = 0; i < 4; i++) field[lat.index(i, j, -1)] = 10 * j + i;  // the zlo wall layer
  std::vector<double> plain = field;
  HaloExchange halo;
  halo.exchange_field(lat, plain, grid);
  EXPECT_EQ(plain[lat.index(-1, 1, -1)], -1.0);  // not carried without wall layers
  halo.exchange_field(lat, field, grid, true);
  EXPECT_EQ(field[lat.index(-1, 1, -1)], 10 * 1 + 3);  // periodic image of (3, 1, -1)
  EXPECT_EQ(field[lat.index(4, 2, -1)], 10 * 2 + 0);
  EXPECT_EQ(field[lat.index(-1, -1, -1)], 10 * 2 + 3);
}

// Uniform mixtures feel no interaction; around a perturbation the force is the discrete
// gradient form, and over a periodic box the forces sum to zero (Newton's third law of
// the pair sum), so the total momentum is conserved.
TEST(ShanChen, ForceVanishesInUniformFieldsAndSumsToZero) {
  Lattice lat(6, 5, 4, 2);
  const ShanChen sc = two_components(3.6);
  ComponentFields fields;
  fields.resize(2, lat.size());
  for (std::size_t s = 0; s < lat.size(); s++) {
    fields.psi[0][s] = sc.psi(0.7);
    fields.psi[1][s] = sc.psi(0.1);
  }
  double F[3];
  shan_chen_force(lat, lat.index(2, 2, 2), 0, sc, fields, F);
  for (int d = 0; d < 3; d++) EXPECT_NEAR(F[d], 0.0, 1e-16);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0.05, 1.0);
  for (int c = 0; c < 2; c++)
    for (int k = 0; k < 4; k++)
      for (int j = 0; j < 5; j++)
        for (int i = 0; i < 6; i++) fields.psi[c][lat.index(i, j, k)] = sc.psi(U(rng));
  bool periodic[3] = {true, true, true};
  HaloExchange halo;
  for (auto &p : fields.psi) halo.exchange_field(lat, p, single_rank(periodic));
  double total[3], scale;
  total_force(lat, sc, fields, total, scale);
  ASSERT_GT(scale, 1.0);
  for (int d = 0; d < 3; d++) EXPECT_LT(std::fabs(total[d]), 1e-14 * scale);  // round-off of the sum
}

// The staged multi-component kernel equals, node by node, the operators of collision.h
// applied with the common velocity sum_c w_c (j_c + F_c/2) / sum_c w_c rho_c and the
// force F_c = shan_chen_force + rho_c a; w_c is the operator's momentum rate.
template <class Op> double momentum_weight(const CollisionParams &p) {
  if (std::is_same<Op, Trt>::value) return p.omega_minus;
  if (std::is_same<Op, Regularized>::value) return 1.0;
  return p.omega;
}
template <class Op> void check_components_kernel(const std::vector<double> &taus, const ShanChen &sc) {
  const int nc = static_cast<int>(taus.size());
  Lattice lat(7, 4, 3, nc);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> U(-0.1, 0.1);
  for (int c = 0; c < nc; c++)
    for (int q = 0; q < Q; q++)
      for (std::size_t s = 0; s < lat.size(); s++) lat.f(q, c)[s] = kW[q] * (c == 0 ? 0.8 : 0.15 * c) * (1.0 + U(rng));
  std::vector<CollisionParams> p(nc);
  for (int c = 0; c < nc; c++) {
    p[c].omega = 1.0 / taus[c];
    p[c].omega_minus = 1.0 / (0.5 + (3.0 / 16) / (taus[c] - 0.5));
    p[c].accel[0] = 2e-5;
    p[c].accel[2] = -1e-5;
  }
  bool periodic[3] = {true, true, true};
  const ProcessGrid grid = single_rank(periodic);
  HaloExchange halo;
  halo.exchange(lat, false, grid, true);
  ComponentFields fields;
  fields.resize(nc, lat.size());
  pulled_densities(lat, sc, fields);
  for (auto &v : fields.psi) halo.exchange_field(lat, v, grid, true);
  Lattice ref = lat;
  stream_collide_components<Op>(lat, p, sc, fields);
  std::vector<std::vector<double>> f(nc, std::vector<double>(Q)), jm(nc, std::vector<double>(3)),
      F(nc, std::vector<double>(3));
  std::vector<double> rho(nc);
  for (int k = 0; k < 3; k++)
    for (int j = 0; j < 4; j++)
      for (int i = 0; i < 7; i++) {
        const std::size_t x = ref.index(i, j, k);
        double wu[3] = {0, 0, 0}, wr = 0.0;
        for (int c = 0; c < nc; c++) {
          rho[c] = 0.0;
          for (int d = 0; d < 3; d++) jm[c][d] = 0.0;
          for (int q = 0; q < Q; q++) {
            f[c][q] = ref.f(q, c)[x - ref.offset(q)];
            rho[c] += f[c][q];
            for (int d = 0; d < 3; d++) jm[c][d] += kC[q][d] * f[c][q];
          }
          EXPECT_NEAR(fields.rho[c][x], rho[c], 1e-15);
          shan_chen_force(ref, x, c, sc, fields, F[c].data());
          for (int d = 0; d < 3; d++) {
            F[c][d] += rho[c] * p[c].accel[d];
            wu[d] += momentum_weight<Op>(p[c]) * (jm[c][d] + 0.5 * F[c][d]);
          }
          wr += momentum_weight<Op>(p[c]) * rho[c];
        }
        const double u[3] = {wu[0] / wr, wu[1] / wr, wu[2] / wr};
        double momentum_gain[3] = {0, 0, 0};
        for (int c = 0; c < nc; c++) {
          Op::collide(f[c].data(), rho[c], u, F[c].data(), p[c]);
          double mass = 0.0;
          for (int q = 0; q < Q; q++) {
            EXPECT_NEAR(lat.f_next(q, c)[x], f[c][q], 1e-15) << Op::name << " c=" << c << " q=" << q;
            mass += lat.f_next(q, c)[x];
            for (int d = 0; d < 3; d++) momentum_gain[d] += kC[q][d] * lat.f_next(q, c)[x];
          }
          for (int d = 0; d < 3; d++) momentum_gain[d] -= jm[c][d] + F[c][d];
          // each component's mass, per node: the round-off of a 19-term sum of O(1) values
          EXPECT_NEAR(mass, rho[c], 1e-15) << Op::name << " c=" << c;
        }
        // the collision adds exactly the forces to the total momentum, whatever the taus
        for (int d = 0; d < 3; d++) EXPECT_NEAR(momentum_gain[d], 0.0, 2e-16 * nc) << Op::name << " d=" << d;
      }
}

TEST(ShanChen, StagedKernelMatchesNodeOperators) {
  const ShanChen two = two_components(3.0);
  check_components_kernel<Bgk>({1.0, 1.0}, two);
  check_components_kernel<Bgk>({0.8, 1.3}, two);
  check_components_kernel<Trt>({0.7, 1.1}, two);
  check_components_kernel<Regularized>({0.9, 0.9}, two);
  check_components_kernel<Regularized>({0.7, 1.4}, two);
  // three components, every pair interacting and A with itself (a symmetric G with a
  // diagonal entry)
  ShanChen three;
  three.components = 3;
  three.G = {-0.5, 2.0, 3.0, 2.0, 0.0, 1.5, 3.0, 1.5, 0.0};
  check_components_kernel<Bgk>({0.9, 1.0, 1.2}, three);
  check_components_kernel<Trt>({0.7, 0.9, 1.3}, three);
}

// With three components and a self-interaction the force at a node is the formula's, and
// the forces over a periodic box still sum to zero.
TEST(ShanChen, ThreeComponentsWithSelfInteraction) {
  Lattice lat(5, 4, 6, 3);
  ShanChen sc;
  sc.components = 3;
  sc.G = {-0.5, 2.0, 3.0, 2.0, 0.0, 1.5, 3.0, 1.5, 0.0};
  ComponentFields fields;
  fields.resize(3, lat.size());
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(0.05, 1.0);
  for (int c = 0; c < 3; c++)
    for (int k = 0; k < 6; k++)
      for (int j = 0; j < 4; j++)
        for (int i = 0; i < 5; i++) fields.psi[c][lat.index(i, j, k)] = sc.psi(U(rng));
  bool periodic[3] = {true, true, true};
  HaloExchange halo;
  for (auto &p : fields.psi) halo.exchange_field(lat, p, single_rank(periodic));
  const std::size_t x = lat.index(2, 1, 3);
  for (int c = 0; c < 3; c++) {
    double F[3], expect[3] = {0, 0, 0};
    shan_chen_force(lat, x, c, sc, fields, F);
    for (int b = 0; b < 3; b++)
      for (int q = 1; q < Q; q++)
        for (int d = 0; d < 3; d++)
          expect[d] -= fields.psi[c][x] * sc.g(c, b) * kW[q] * fields.psi[b][x + lat.offset(q)] * kC[q][d];
    for (int d = 0; d < 3; d++) EXPECT_NEAR(F[d], expect[d], 1e-15) << "c=" << c << " d=" << d;
  }
  double total[3], scale;
  total_force(lat, sc, fields, total, scale);
  ASSERT_GT(scale, 1.0);
  for (int d = 0; d < 3; d++) EXPECT_LT(std::fabs(total[d]), 1e-14 * scale);
}

// Wall nodes next to fluid get the mean density of their fluid neighbours (a neutral wall),
// counted in storage; deep solid nodes keep zero.
TEST(ShanChen, VirtualDensityOfWallsIsTheMeanOfFluidNeighbours) {
  Lattice lat(4, 4, 4, 2);
  for (int k = -1; k <= 4; k++)
    for (int j = -1; j <= 4; j++)
      for (int i = -1; i <= 4; i++)
        if (k < 0 || k >= 4) lat.solid[lat.index(i, j, k)] = 1;  // walls in z (halo layers)
  const bool left[3] = {false, false, true}, right[3] = {false, false, true};
  const SurfaceNodes surface = find_surface_nodes(lat, left, right);
  // both wall layers, owned columns: the halo columns come from the neighbour (or the
  // periodic image) through the field exchange with wall layers
  EXPECT_EQ(surface.node.size(), 2u * 4 * 4);
  const ShanChen sc = two_components(3.6);
  ComponentFields fields;
  fields.resize(2, lat.size());
  for (int k = 0; k < 4; k++)
    for (int j = -1; j <= 4; j++)
      for (int i = -1; i <= 4; i++) fields.rho[0][lat.index(i, j, k)] = 0.1 * (i + 2) + 0.01 * (j + 2);
  virtual_densities(surface, sc, fields);
  // (1, 2, -1) sees (1,2,0), (0,2,0), (2,2,0), (1,1,0), (1,3,0): five fluid neighbours
  const double expect = (0.34 + 0.24 + 0.44 + 0.33 + 0.35) / 5.0;
  EXPECT_NEAR(fields.rho[0][lat.index(1, 2, -1)], expect, 1e-15);
  EXPECT_NEAR(fields.psi[0][lat.index(1, 2, -1)], 1.0 - std::exp(-expect), 1e-15);
}

// A two-component model (TRT or another operator, G = 4) sized n on one rank.
LbModel two_component_model(CollisionKind kind, const ProcessGrid &grid, const int n[3], double accel_x) {
  LbConfig config;
  config.collision = kind;
  config.components = {{"A", 0.1, 0.0}, {"B", 0.15, 0.0}};
  config.accel[0] = accel_x;
  config.interaction = two_components(4.0);
  LbModel model;
  model.configure(config);
  model.resize(n[0], n[1], n[2], grid);
  return model;
}
// Owned nodes where two models' populations, fields (or solid flags) differ in any bit.
std::size_t differing_bits(const LbModel &x, const LbModel &y, const int n[3]) {
  const Lattice &a = x.lattice(), &b = y.lattice();
  std::size_t differ = 0;
  for (int k = 0; k < n[2]; k++)
    for (int j = 0; j < n[1]; j++)
      for (int i = 0; i < n[0]; i++) {
        const std::size_t s = a.index(i, j, k);
        differ += a.solid[s] != b.solid[s];
        for (int c = 0; c < a.components(); c++) {
          for (int q = 0; q < Q; q++) differ += std::memcmp(&a.f(q, c)[s], &b.f(q, c)[s], sizeof(double)) != 0;
          if (a.components() == 1) continue;  // no fields
          differ += std::memcmp(&x.fields().rho[c][s], &y.fields().rho[c][s], sizeof(double)) != 0;
          differ += std::memcmp(&x.fields().psi[c][s], &y.fields().psi[c][s], sizeof(double)) != 0;
        }
      }
  return differ;
}

// Walls below and above (the top one moving at 0.02 along x), walls across x unless
// periodic_x, and a small solid obstacle (r^2 < 2.5) at (cx, cy, cz).
void set_walled_geometry(LbModel &model, const int n[3], bool periodic_x, double cx, double cy, double cz) {
  Lattice &lat = model.lattice();
  std::vector<double> wall_velocity(3 * lat.size(), 0.0);
  for (int k = -1; k <= n[2]; k++)
    for (int j = -1; j <= n[1]; j++)
      for (int i = -1; i <= n[0]; i++) {
        const std::size_t s = lat.index(i, j, k);
        const bool wall = k < 0 || k >= n[2] || (!periodic_x && (i < 0 || i >= n[0]));
        const double r2 = (i - cx) * (i - cx) + (j - cy) * (j - cy) + (k - cz) * (k - cz);
        lat.solid[s] = wall || r2 < 2.5 ? 1 : 0;
        if (k >= n[2]) wall_velocity[3 * s] = 0.02;
      }
  model.set_geometry(&wall_velocity);
}

// The look-ahead of stage 1 (shan_chen.h) changes no bit: a model that sums the next step's
// densities during the collision and one that pulls every node in the step itself (the
// look-ahead discarded before each step) step to the same populations and fields, with
// walls (one of them moving), an obstacle, and x periodic on this rank (the look-ahead pulls
// across x) or walled (the row ends are left to the step).
void check_look_ahead(CollisionKind kind, bool periodic_x) {
  bool periodic[3] = {periodic_x, true, false};
  const ProcessGrid grid = single_rank(periodic);
  const int n[3] = {9, 7, 8};
  LbModel model = two_component_model(kind, grid, n, 1e-5);
  Lattice &lat = model.lattice();
  set_walled_geometry(model, n, periodic_x, 4.0, 3.0, 3.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-0.1, 0.1);
  for (int k = 0; k < n[2]; k++)
    for (int j = 0; j < n[1]; j++)
      for (int i = 0; i < n[0]; i++) {
        const std::size_t s = lat.index(i, j, k);
        const bool drop = (i - 2) * (i - 2) + (j - 3) * (j - 3) + (k - 5) * (k - 5) < 5;
        for (int c = 0; c < 2; c++)
          for (int q = 0; q < Q; q++)
            lat.f(q, c)[s] = lat.solid[s] ? 0.0 : kW[q] * ((c == 0) == drop ? 1.0 : 0.05) * (1.0 + U(rng));
      }
  model.halo().exchange(lat, false, grid);
  model.prepare_fields();
  model.add_half_interaction_force();
  LbModel unfused = model;
  for (int step = 0; step < 12; step++) {
    model.step(nullptr);
    unfused.discard_look_ahead();
    unfused.step(nullptr);
    ASSERT_EQ(differing_bits(model, unfused, n), 0u) << "step " << step << (periodic_x ? ", periodic x" : ", walls in x");
  }
}

TEST(ShanChen, LookAheadIsBitwiseTheStepsOwnStageOne) {
  for (bool periodic_x : {true, false}) {
    check_look_ahead(CollisionKind::Bgk, periodic_x);
    check_look_ahead(CollisionKind::Trt, periodic_x);
    check_look_ahead(CollisionKind::Regularized, periodic_x);
  }
}

// The vectorisable exp of psi against the library's: within 1 ulp (the polynomial's
// truncation is 4e-18, the range reduction exact to ~1e-19: what is left is the rounding of
// Horner's steps), across the densities a lattice sees and far beyond; the row form (vector
// body and scalar tail) gives the same bits as the node form.
TEST(ShanChenPsi, ExpWithinOneUlpOfTheLibrary) {
  double worst = 0.0;
  for (int n = 0; n <= 200000; n++) {
    const double x = 708.0 * n / 200000.0 + 1e-3 * std::sin(n);  // not on a grid of ln 2
    const double x_pos = std::fabs(x);
    const double ref = std::exp(-x_pos), got = exp_negative(x_pos);
    const double ulp = std::nextafter(ref, 1.0) - ref;
    worst = std::max(worst, std::fabs(got - ref) / ulp);
  }
  EXPECT_LE(worst, 1.0);
  EXPECT_EQ(exp_negative(0.0), 1.0);
  EXPECT_EQ(exp_negative(800.0), exp_negative(708.0));
  EXPECT_GT(exp_negative(708.0), 0.0);
  ShanChen sc = two_components(6.0);
  std::vector<double> rho(37), psi(37);
  for (int i = 0; i < 37; i++) rho[i] = 0.05 + 0.07 * i;
  sc.psi_row(rho.data(), 37, psi.data());
  for (int i = 0; i < 37; i++) EXPECT_EQ(psi[i], sc.psi(rho[i])) << i;
}

// A minimal host for resolved grains: LaddCoupling behind the model's hooks, for grains
// moving by a fixed displacement each step (what fix lbm/couple/ladd does with atoms).
class MovingGrains : public GrainHooks {
 public:
  std::vector<LbParticle> parts;
  double shift[3] = {0, 0, 0};
  LaddCoupling ladd;
  ParticleExchange ex;
  bool map_grains(Lattice &lat) override {
    for (LbParticle &p : parts)
      for (int d = 0; d < 3; d++) p.x[d] += shift[d];
    ex = ParticleExchange();
    return ladd.mark(lat, parts);
  }
  void refill_grains(Lattice &lat) override { ladd.exchange(lat, parts, ex); }
  void bounce_grains(Lattice &lat) override { ladd.bounce(lat, parts, ex); }
  void grain_virtual_fluid(const Lattice &lat, const ShanChen &sc, ComponentFields &fields) override {
    ladd.virtual_fluid(lat, parts, sc, fields);
  }
  void grain_interaction(const Lattice &lat, const ShanChen &sc, const ComponentFields &fields) override {
    ladd.interaction_force(lat, parts, sc, fields, ex);
  }
};

// With grains the look-ahead is kept too: the step pulls the nodes next to a grain before
// and after it moved. Two grains moving 0.37 and 0.29 nodes per step, so that covering and
// uncovering happen nearly every step, one wetted by A, over a droplet: populations, fields
// and the grains' exchange are bitwise those of a model that pulls every node each step.
TEST(ShanChen, LookAheadWithMovingGrainsIsBitwiseTheStepsOwnStageOne) {
  for (bool periodic_x : {true, false}) {
    bool periodic[3] = {periodic_x, true, true};
    const ProcessGrid grid = single_rank(periodic);
    const int n[3] = {20, 16, 18};
    LbModel model = two_component_model(CollisionKind::Trt, grid, n, 0.0);
    Lattice &lat = model.lattice();
    for (int k = -1; k <= n[2]; k++)
      for (int j = -1; j <= n[1]; j++)
        for (int i = -1; i <= n[0]; i++)
          lat.solid[lat.index(i, j, k)] = !periodic_x && (i < 0 || i >= n[0]) ? 1 : 0;
    model.set_geometry(nullptr);
    for (int k = 0; k < n[2]; k++)
      for (int j = 0; j < n[1]; j++)
        for (int i = 0; i < n[0]; i++) {
          const std::size_t s = lat.index(i, j, k);
          const bool drop = (i - 10) * (i - 10) + (j - 8) * (j - 8) + (k - 9) * (k - 9) < 25;
          for (int c = 0; c < 2; c++)
            for (int q = 0; q < Q; q++) lat.f(q, c)[s] = lat.solid[s] ? 0.0 : kW[q] * ((c == 0) == drop ? 1.0 : 0.05);
        }
    model.halo().exchange(lat, false, grid);
    model.prepare_fields();
    model.add_half_interaction_force();
    MovingGrains a, b;
    for (MovingGrains *g : {&a, &b}) {
      g->parts = {LbParticle{{5.2, 8.1, 9.3}, {0.02, 0, 0}, {0, 0, 0}, 2.6, 1, 1},
                  LbParticle{{14.6, 7.4, 6.2}, {0, 0.01, -0.01}, {0, 0, 0}, 2.2, 2, 0}};
      g->shift[0] = 0.37;
      g->shift[1] = 0.29;
      g->ladd.set_components({0.05, 1.0}, {{0.0, 0.0}, {0.1, -0.1}});
    }
    LbModel unfused = model;
    for (int step = 0; step < 12; step++) {
      model.step(&a);
      unfused.discard_look_ahead();
      unfused.step(&b);
      ASSERT_EQ(differing_bits(model, unfused, n), 0u) << "step " << step << (periodic_x ? ", periodic x" : ", walls in x");
      ASSERT_EQ(a.ex.force, b.ex.force) << "step " << step;
      ASSERT_EQ(a.ex.component_mass_change, b.ex.component_mass_change) << "step " << step;
    }
  }
}

// local_composition: the mean over the fluid corners of the cell around the point (the solid
// corners, total density 0, left out), clamped into the storage, false inside a solid.
TEST(ShanChen, LocalCompositionIsTheMeanOfTheFluidCorners) {
  Lattice lat(4, 4, 4, 2);
  ComponentFields fields;
  fields.resize(2, lat.size());
  for (int k = -1; k <= 4; k++)
    for (int j = -1; j <= 4; j++)
      for (int i = -1; i <= 4; i++) {
        const std::size_t s = lat.index(i, j, k);
        fields.rho[0][s] = 1.0 + i + 10.0 * j + 100.0 * k;  // distinct per node
        fields.rho[1][s] = 0.05 * (i + 2);
      }
  double rho[2];
  // cell (1..2, 1..2, 1..2): the mean of its eight corners, 1 + 1.5 + 15 + 150
  const double p[3] = {1.3, 1.7, 1.1};
  ASSERT_TRUE(local_composition(lat, fields, p, rho));
  EXPECT_DOUBLE_EQ(rho[0], 167.5);
  EXPECT_DOUBLE_EQ(rho[1], 0.05 * 3.5);
  // two corners solid (zero density): the mean of the other six
  for (int c = 0; c < 2; c++) fields.rho[c][lat.index(1, 1, 1)] = fields.rho[c][lat.index(2, 1, 1)] = 0.0;
  ASSERT_TRUE(local_composition(lat, fields, p, rho));
  const double six = (167.5 * 8 - (1 + 1 + 10 + 100) - (1 + 2 + 10 + 100)) / 6.0;
  EXPECT_DOUBLE_EQ(rho[0], six);
  // beyond the storage (halo at -1 and 4): clamped to the outermost cell
  const double far[3] = {-7.0, 9.5, 2.0};
  ASSERT_TRUE(local_composition(lat, fields, far, rho));
  EXPECT_DOUBLE_EQ(rho[0], 1.0 - 0.5 + 10.0 * 3.5 + 100.0 * 2.5);
  // every corner solid: no fluid there
  for (int corner = 0; corner < 8; corner++)
    for (int c = 0; c < 2; c++) fields.rho[c][lat.index(1 + (corner & 1), 1 + ((corner >> 1) & 1), 1 + (corner >> 2))] = 0.0;
  EXPECT_FALSE(local_composition(lat, fields, p, rho));
}

// In-place (AA) streaming stores the same numbers as two buffers in half the memory: a
// model of each layout, stepped together over odd and even step counts (the two
// arrangements of the in-place array) with a moving wall, an obstacle, two moving grains
// (wetting ones with two components) that cover and uncover nodes, and periodic halos on
// this rank, has bitwise the same populations (through the canonical view), fields and grain
// exchange after every step; one component (the fused kernel) and two (the staged step).
void check_in_place(CollisionKind kind, bool periodic_x, bool with_grains, int components = 2) {
  bool periodic[3] = {periodic_x, true, false};
  const ProcessGrid grid = single_rank(periodic);
  const int n[3] = {16, 11, 12};
  LbModel in_place = two_component_model(kind, grid, n, 1e-5);
  if (components == 1) {
    LbConfig one = in_place.config();
    one.components.resize(1);
    in_place.configure(one);
    in_place.resize(n[0], n[1], n[2], grid);
  }
  ASSERT_EQ(in_place.components(), components);
  ASSERT_EQ(in_place.lattice().layout(), PopulationLayout::InPlace);
  LbConfig config = in_place.config();
  config.layout = PopulationLayout::TwoBuffers;
  LbModel two;
  two.configure(config);
  two.resize(n[0], n[1], n[2], grid);
  ASSERT_EQ(two.lattice().layout(), PopulationLayout::TwoBuffers);
  // the populations' memory halves, less the in-place margins (a plane and a row on either
  // side of each direction's array) and the padding of each array to 1 (mod 8) doubles
  const double ratio = static_cast<double>(in_place.lattice().component(0).bytes()) /
                       static_cast<double>(two.lattice().component(0).bytes());
  const double total = (n[0] + 2.0) * (n[1] + 2.0) * (n[2] + 2.0), margin = (n[0] + 2.0) * (n[1] + 3.0) + 1.0;
  EXPECT_NEAR(ratio, 0.5 * (total + 2.0 * margin) / total, 8.0 / total);
  for (LbModel *m : {&in_place, &two}) {
    Lattice &lat = m->lattice();
    set_walled_geometry(*m, n, periodic_x, 12.0, 5.0, 8.0);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> U(-0.1, 0.1);
    for (int k = 0; k < n[2]; k++)
      for (int j = 0; j < n[1]; j++)
        for (int i = 0; i < n[0]; i++) {
          const std::size_t s = lat.index(i, j, k);
          const bool drop = (i - 6) * (i - 6) + (j - 5) * (j - 5) + (k - 6) * (k - 6) < 12;
          for (int c = 0; c < components; c++)
            for (int q = 0; q < Q; q++)
              lat.f(q, c)[s] = lat.solid[s] ? 0.0 : kW[q] * ((c == 0) == drop ? 1.0 : 0.05) * (1.0 + U(rng));
        }
    m->halo().exchange(lat, false, grid);
    m->prepare_fields();
    m->add_half_interaction_force();
  }
  MovingGrains a, b;
  for (MovingGrains *g : {&a, &b}) {
    g->parts = {LbParticle{{4.2, 5.1, 5.3}, {0.02, 0, 0}, {0, 0, 0}, 2.3, 1, 1},
                LbParticle{{9.6, 4.4, 4.2}, {0, 0.01, -0.01}, {0, 0, 0}, 2.0, 2, 0}};
    g->shift[0] = 0.37;
    g->shift[1] = 0.29;
    if (components > 1) g->ladd.set_components({0.05, 1.0}, {{0.0, 0.0}, {0.1, -0.1}});
  }
  const char *where = periodic_x ? ", periodic x" : ", walls in x";
  for (int step = 0; step < 9; step++) {
    in_place.step(with_grains ? &a : nullptr);
    two.step(with_grains ? &b : nullptr);
    ASSERT_EQ(in_place.lattice().component(0).parity(), (step + 1) % 2);
    ASSERT_EQ(differing_bits(in_place, two, n), 0u) << "step " << step << where;
    if (with_grains) {
      ASSERT_EQ(a.ex.force, b.ex.force) << "step " << step << where;
      ASSERT_EQ(a.ex.component_mass_change, b.ex.component_mass_change) << "step " << step << where;
      ASSERT_EQ(a.ex.mass_change, b.ex.mass_change) << "step " << step << where;
    }
    // moments (the output's) read through the view
    const std::size_t s = in_place.lattice().index(3, 4, 5);
    double ra[2], rb[2], rho_a, rho_b, ua[3], ub[3];
    in_place.moments(s, ra, rho_a, ua);
    two.moments(s, rb, rho_b, ub);
    ASSERT_EQ(std::memcmp(ra, rb, components * sizeof(double)), 0) << "step " << step;
    ASSERT_EQ(std::memcmp(ua, ub, sizeof ua), 0) << "step " << step;
  }
}

TEST(InPlace, StepIsBitwiseTheTwoBufferStep) {
  for (bool periodic_x : {true, false}) {
    check_in_place(CollisionKind::Bgk, periodic_x, false);
    check_in_place(CollisionKind::Trt, periodic_x, false);
    check_in_place(CollisionKind::Regularized, periodic_x, false);
  }
}

TEST(InPlace, StepWithMovingGrainsIsBitwiseTheTwoBufferStep) {
  for (bool periodic_x : {true, false}) {
    check_in_place(CollisionKind::Trt, periodic_x, true);
    check_in_place(CollisionKind::Bgk, periodic_x, true);
  }
}

TEST(InPlace, SingleComponentStepIsBitwiseTheTwoBufferStep) {
  for (bool periodic_x : {true, false}) {
    check_in_place(CollisionKind::Bgk, periodic_x, false, 1);
    check_in_place(CollisionKind::Trt, periodic_x, true, 1);
    check_in_place(CollisionKind::Regularized, periodic_x, true, 1);
  }
}

// The canonical view in both arrangements of the in-place array: every (q, node) slot of the
// storage, halo included, is its own memory (a value written to each is read back from each),
// and a step's swap changes only the arrangement.
TEST(InPlace, CanonicalViewIsOneSlotPerDirectionAndNode) {
  Lattice lat(5, 4, 3, 2);
  ASSERT_EQ(lat.layout(), PopulationLayout::InPlace);
  for (int parity = 0; parity < 2; parity++) {
    for (int c = 0; c < 2; c++)
      for (int q = 0; q < Q; q++)
        for (std::size_t s = 0; s < lat.size(); s++) lat.f(q, c)[s] = 1e6 * c + 1e4 * q + static_cast<double>(s);
    std::size_t wrong = 0;
    for (int c = 0; c < 2; c++)
      for (int q = 0; q < Q; q++)
        for (std::size_t s = 0; s < lat.size(); s++) wrong += lat.f(q, c)[s] != 1e6 * c + 1e4 * q + static_cast<double>(s);
    EXPECT_EQ(wrong, 0u) << "parity " << parity;
    EXPECT_EQ(lat.component(0).parity(), parity);
    lat.swap();
  }
}
