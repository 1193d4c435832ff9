// The SPH sums' cost per listed pair on a synthetic periodic lattice (the bench box's
// spacing, h and skin: input_scripts/bench/in.box_sphdem), outside any host: the density-rate
// and force passes of SphModel timed alone (the minimum over repeated evaluations), the
// frame's build, and its chunks' lanes. Not a test: a tool for docs/validation.md's figures.
//   build/bin/sph_sums_bench [n (14)] [repeats (200)] [kernel: wendland|cubicspline] [noprune]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "core/sph/model.h"
#include "sph_test_cloud.h"

using namespace fluids::sph;

namespace {

constexpr double kRho0 = 1000.0, kDx = 1e-3, kH = 1.5 * kDx;
// the pair cutoff 2 hmax (hmax 1.01 h) plus LIGGGHTS's skin 0.2 h, as the bench box
constexpr double kReach = 2.0 * 1.01 * kH + 0.2 * kH;

// n^3 local atoms (jittered lattice, the bench's velocity field), their periodic images
// within the reach as ghosts, and LAMMPS's half list without newton: each local pair once,
// every local-ghost pair from the local side
struct Box : test::Cloud {
  int nall = 0;
  long long listed = 0;
  std::vector<int> image;  // a ghost's local atom (-1: local)

  explicit Box(int n) {
    std::mt19937 gen(7);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    const double L = n * kDx, m = kRho0 * kDx * kDx * kDx;
    for (int k = 0; k < n; k++)
      for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
          const double p[3] = {(i + 0.5 + u(gen)) * kDx, (j + 0.5 + u(gen)) * kDx, (k + 0.5 + u(gen)) * kDx};
          add(p[0], p[1], p[2], m);
          vs.end()[-3] = 0.01 * std::sin(2 * M_PI * p[1] / L);
          vs.end()[-2] = 0.01 * std::sin(2 * M_PI * p[2] / L);
          image.push_back(-1);
        }
    nlocal = size();
    for (int a = 0; a < nlocal; a++)
      for (int sx = -1; sx <= 1; sx++)
        for (int sy = -1; sy <= 1; sy++)
          for (int sz = -1; sz <= 1; sz++) {
            if (!sx && !sy && !sz) continue;
            const double p[3] = {xs[3 * a] + sx * L, xs[3 * a + 1] + sy * L, xs[3 * a + 2] + sz * L};
            bool near = true;
            for (int d = 0; d < 3; d++) near = near && p[d] > -kReach && p[d] < L + kReach;
            if (!near) continue;
            add(p[0], p[1], p[2], m);
            for (int d = 0; d < 3; d++) vs.end()[d - 3] = vs[3 * a + d];
            image.push_back(a);
          }
    nall = size();
    finish(kReach);
    listed = Cloud::listed();
  }
  PairLists pairs(long long build) const {
    PairLists p = Cloud::pairs();
    p.build = build;
    return p;
  }
  // the host's forward communication: each ghost takes its image's fields
  void communicate(SphModel &m) const {
    SphFields &fl = m.fields();
    for (int g = nlocal; g < nall; g++) {
      const int a = image[g];
      for (std::vector<double> *field : {&fl.rho, &fl.h, &fl.hinv, &fl.pterm, &fl.omega, &fl.eps, &fl.csound, &fl.press})
        (*field)[g] = (*field)[a];
    }
  }
};

template <class F> double min_seconds(int repeats, F &&f) {
  double best = 1e300;
  for (int r = 0; r < repeats; r++) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace

int main(int argc, char **argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 14;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 200;
  const bool cubic = argc > 3 && !std::strcmp(argv[3], "cubicspline");
  const bool pruning = !(argc > 4 && !std::strcmp(argv[4], "noprune"));
  Box box(n);
  SphOptions o;
  o.eos.rho0 = kRho0;
  o.eos.B = TaitEos::B_from_sound_speed(kRho0, 1.0, 7.0);
  o.hfactor = kH / kDx;
  o.kernel = cubic ? KernelKind::CubicSpline : KernelKind::Wendland;
  o.viscosity = Viscosity::Artificial;
  o.alpha = 0.1;
  SphModel m;
  m.configure(o);
  m.resize(box.nall);
  m.set_frame_pruning(pruning);
  const AtomView atoms = box.atoms();
  m.smoothing_lengths(atoms);
  box.communicate(m);
  m.density_rate(atoms, box.pairs(-1));
  m.update_state(atoms, StepClock::Advance());
  box.communicate(m);
  const PairLists pairs = box.pairs(0);
  m.forces(atoms, pairs);
  const double t_density = min_seconds(repeats, [&] { m.density_rate(atoms, pairs); });
  const double t_forces = min_seconds(repeats, [&] { m.forces(atoms, pairs); });
  const double t_build = min_seconds(std::max(1, repeats / 20), [&] { m.density_rate(atoms, box.pairs(-1)); }) - t_density;
  const PairFrame &fr = m.frame();
  if (std::getenv("PRUNE_SWEEP")) {
    PairFrame c2 = fr;
    std::vector<double> sx(3 * (fr.slots() + PairFrame::width), 0.0);
    const size_t cp = fr.slots() + PairFrame::width;
    for (int s = 0; s < fr.slots(); s++)
      for (int d = 0; d < 3; d++) sx[d * cp + s] = box.x[fr.atom(s)][d];
    for (double extra : {0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.16, 0.2, 0.3}) {
      c2.prune(sx.data(), sx.data() + cp, sx.data() + 2 * cp, 2.0 * 1.5 * kDx + extra * kDx);
      std::printf("extra %.2f chunks %d\n", extra, c2.chunks());
    }
  }
  // a prune alone, on a copy of the frame, at the model's radius
  PairFrame copy = fr;
  std::vector<double> slot_x(3 * (fr.slots() + PairFrame::width), 0.0);
  const size_t cap = fr.slots() + PairFrame::width;
  for (int s = 0; s < fr.slots(); s++)
    for (int d = 0; d < 3; d++) slot_x[d * cap + s] = box.x[fr.atom(s)][d];
  const double t_prune = min_seconds(std::max(1, repeats / 10), [&] {
    copy.prune(slot_x.data(), slot_x.data() + cap, slot_x.data() + 2 * cap, 2.0 * 1.01 * kH + 0.06 * kDx);
  });
  long long lanes_used = 0, within = 0;
  for (int k = 0; k < fr.owners(); k++)
    for (int c = fr.chunk_begin(k); c < fr.chunk_begin(k + 1); c++) {
      lanes_used += __builtin_popcount(fr.chunk_mask(c));
      for (int l = 0; l < PairFrame::width; l++) {
        if (!(fr.chunk_mask(c) >> l & 1)) continue;
        const double *a = box.x[fr.atom(fr.owner(k))], *b = box.x[fr.atom(fr.chunk_start(c) + l)];
        const double r2 = (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]);
        const double hm = std::max(m.fields().h[fr.atom(fr.owner(k))], m.fields().h[fr.atom(fr.chunk_start(c) + l)]);
        within += r2 < 4.0 * hm * hm;
      }
    }
  const double lanes = static_cast<double>(fr.chunks()) * PairFrame::width;
  std::printf("{\"kernel\": \"%s\", \"pruning\": %d, \"local\": %d, \"ghosts\": %d, \"listed_pairs\": %lld, \"pairs_within_support\": %lld, "
              "\"built_chunks\": %d, \"walked_chunks\": %d, \"lanes_with_pair\": %.3f, \"lanes_within_support\": %.3f, "
              "\"density_ns_per_listed_pair\": %.2f, \"forces_ns_per_listed_pair\": %.2f, "
              "\"density_ns_per_chunk\": %.2f, \"forces_ns_per_chunk\": %.2f, \"build_ms\": %.2f, \"prune_ms\": %.2f, \"prunes\": %lld}\n",
              cubic ? "cubicspline" : "wendland", pruning, box.nlocal, box.nall - box.nlocal, box.listed, within, fr.built_chunks(),
              fr.chunks(), lanes_used / lanes, within / lanes, 1e9 * t_density / box.listed, 1e9 * t_forces / box.listed,
              1e9 * t_density / fr.chunks(), 1e9 * t_forces / fr.chunks(), 1e3 * t_build, 1e3 * t_prune, m.prunes());
  return 0;
}
