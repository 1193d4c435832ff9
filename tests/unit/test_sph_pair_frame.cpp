// Unit tests of the SPH sums' pair frame (core/sph/pair_frame.h): every pair of the host's
// half list kept exactly once, in aligned chunks; and the sums independent of the list's
// order and of the pairs in its skin (beyond both supports), bit for bit, which a restarted
// run needs to continue the run it was written from (LIGGGHTS rebuilds its list at the
// restart, from other positions and maybe another cutoff).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "core/sph/model.h"
#include "sph_test_cloud.h"

using namespace fluids::sph;

namespace {

constexpr double kRho0 = 1000.0, kDx = 1e-3;

// A jittered simple cubic block of local atoms, velocities jittered too; list() builds its
// half list in a given order.
struct Block : test::Cloud {
  explicit Block(int n, unsigned seed = 3) {
    std::mt19937 gen(seed);
    std::uniform_real_distribution<double> u(-0.2, 0.2);
    for (int k = 0; k < n; k++)
      for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
          add((i + u(gen)) * kDx, (j + u(gen)) * kDx, (k + u(gen)) * kDx, kRho0 * kDx * kDx * kDx);
          vs.end()[-3] = 1e-3 * u(gen);
          vs.end()[-2] = 1e-3 * u(gen);
          vs.end()[-1] = 1e-3 * u(gen);
        }
  }
  // the pairs within reach, each once (by the lower index), the atoms in ilist in
  // `reversed` order and each atom's neighbours shuffled by `seed` (0: ascending)
  void list(double reach, bool reversed, unsigned seed) {
    test::ListLayout layout;
    layout.reversed = reversed;
    layout.shuffle = seed;
    finish(reach, layout);
  }
};

SphModel fluid(Viscosity viscosity) {
  SphOptions o;
  o.eos.rho0 = kRho0;
  o.eos.B = TaitEos::B_from_sound_speed(kRho0, 10.0, 7.0);
  o.mu = 1e-3;
  o.viscosity = viscosity;
  o.alpha = 0.1;
  SphModel m;
  m.configure(o);
  return m;
}

}  // namespace

TEST(PairFrame, KeepsEveryPairOnceInAlignedChunks) {
  Block b(7);
  b.list(3.3 * kDx, true, 5);
  const AtomView atoms = b.atoms();
  const PairLists pairs = b.pairs();
  PairFrame frame;
  frame.build(atoms, pairs, kDx);
  std::set<std::pair<int, int>> listed, framed;
  for (int i = 0; i < b.size(); i++)
    for (int k = 0; k < b.numneigh[i]; k++) listed.insert({i, b.firstneigh[i][k]});
  for (int k = 0; k < frame.owners(); k++)
    for (int c = frame.chunk_begin(k); c < frame.chunk_begin(k + 1); c++) {
      EXPECT_EQ(frame.chunk_start(c) % PairFrame::width, 0);
      EXPECT_NE(frame.chunk_mask(c), 0);
      for (int l = 0; l < PairFrame::width; l++) {
        if (!(frame.chunk_mask(c) >> l & 1)) continue;
        const int i = frame.atom(frame.owner(k)), j = frame.atom(frame.chunk_start(c) + l);
        EXPECT_TRUE(framed.insert({std::min(i, j), std::max(i, j)}).second) << "pair " << i << " " << j << " twice";
      }
    }
  EXPECT_EQ(framed, listed);
  EXPECT_EQ(frame.pairs(), static_cast<long long>(listed.size()));
}

// The same atoms with the list cut at the support (3 dx at h = 1.5 dx) plus 0.15 dx, and at
// 5.1 dx,
// in reversed atom order with shuffled neighbours: the density rate, Omega and fill sums
// and the forces are the same doubles (the extra pairs add exact zeros in the lanes their
// slots give them).
TEST(PairFrame, SumsDoNotDependOnTheListsOrderOrSkin) {
  for (Viscosity visc : {Viscosity::Laminar, Viscosity::Artificial}) {
    std::vector<double> out[2];
    for (int variant = 0; variant < 2; variant++) {
      Block b(8);
      b.list((variant ? 5.1 : 3.15) * kDx, variant == 1, variant ? 11 : 0);
      SphModel m = fluid(visc);
      m.resize(b.size());
      const AtomView atoms = b.atoms();
      const PairLists pairs = b.pairs();
      m.smoothing_lengths(atoms);
      m.density_rate(atoms, pairs);
      m.update_state(atoms, StepClock::Advance());
      m.forces(atoms, pairs);
      const SphFields &fl = m.fields();
      for (int i = 0; i < b.size(); i++)
        out[variant].insert(out[variant].end(), {fl.drho[i], fl.omega_sum[i], fl.fill[i], fl.fsph[3 * i],
                                                 fl.fsph[3 * i + 1], fl.fsph[3 * i + 2]});
    }
    ASSERT_EQ(out[0].size(), out[1].size());
    int differ = 0;
    for (size_t k = 0; k < out[0].size(); k++) differ += out[0][k] != out[1][k];
    EXPECT_EQ(differ, 0) << "of " << out[0].size() << " sums";
  }
}

// Between builds the loops walk the pruned chunks (those with a lane within the kernels'
// reach plus the allowances for motion and growth): the same doubles as walking every built
// chunk, while the atoms move within the allowance (no new prune) and after they moved or
// their kernels widened beyond it (pruned again).
TEST(PairFrame, PrunedChunksGiveTheSameSums) {
  Block b(8);
  b.list(3.3 * kDx, false, 0);  // the support 3 dx (h = 1.5 dx) plus a skin of 0.3 dx
  const int n = b.size();
  SphModel pruned = fluid(Viscosity::Artificial), full = fluid(Viscosity::Artificial);
  full.set_frame_pruning(false);
  for (SphModel *m : {&pruned, &full}) m->resize(n);
  std::mt19937 gen(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // the moves: none, 0.005 dx per component (within the 0.02 dx allowance), 0.03 dx (beyond
  // it), then the density 3% lower (h 1% wider: 0.015 dx, beyond the growth allowance)
  const double moves[] = {0.0, 0.005, 0.03, 0.0};
  const long long prunes_after[] = {1, 1, 2, 3};
  for (int step = 0; step < 4; step++) {
    for (int i = 0; i < n; i++)
      for (int d = 0; d < 3; d++) b.x[i][d] += moves[step] * kDx * u(gen);
    std::vector<double> out[2];
    int k = 0;
    for (SphModel *m : {&pruned, &full}) {
      if (step == 3)
        for (int i = 0; i < n; i++) m->fields().rho[i] = 0.97 * kRho0;
      PairLists pairs = b.pairs();
      pairs.build = 0;  // the same list throughout
      const AtomView atoms = b.atoms();
      std::fill(b.fs.begin(), b.fs.end(), 0.0);
      m->smoothing_lengths(atoms);
      m->density_rate(atoms, pairs);
      m->update_state(atoms, StepClock::Advance());
      m->forces(atoms, pairs);
      const SphFields &fl = m->fields();
      for (int i = 0; i < n; i++)
        out[k].insert(out[k].end(), {fl.drho[i], fl.omega_sum[i], fl.fill[i], fl.fsph[3 * i], fl.fsph[3 * i + 1],
                                     fl.fsph[3 * i + 2]});
      k++;
    }
    int differ = 0;
    for (size_t q = 0; q < out[0].size(); q++) differ += out[0][q] != out[1][q];
    EXPECT_EQ(differ, 0) << "of " << out[0].size() << " sums at step " << step;
    EXPECT_EQ(pruned.prunes(), prunes_after[step]) << "step " << step;
    // the skin's chunks left out (this small jittered block keeps 84-86% of them, its edges
    // and the jitter filling chunks that the bench lattice leaves out)
    EXPECT_LT(pruned.frame().chunks(), 0.9 * pruned.frame().built_chunks()) << "step " << step;
    EXPECT_EQ(full.frame().chunks(), full.frame().built_chunks());
  }
}
