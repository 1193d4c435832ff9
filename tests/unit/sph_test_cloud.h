// Synthetic SPH atoms for the unit tests and the sums' bench: a cloud of fluid (and boundary)
// atoms, local and ghost, the views the model reads (AtomView) and a brute-force half list
// of the pairs within a reach (PairLists), built in LAMMPS's layout.
#ifndef FLUIDS_TESTS_SPH_TEST_CLOUD_H
#define FLUIDS_TESTS_SPH_TEST_CLOUD_H

#include <algorithm>
#include <random>
#include <vector>

#include "core/sph/model.h"

namespace fluids::sph::test {

// How finish() lays out the half list.
struct ListLayout {
  bool reversed = false;     // the atoms in ilist from the last to the first
  unsigned shuffle = 0;      // each atom's neighbours shuffled with this seed (0: ascending)
  bool split_walls = false;  // fluid-boundary pairs (mask bit 2 on one side) in wall_pairs,
                             // as the host hands them, not in the half list
};

// A cloud of atoms and the views the model reads. Atoms [0, nlocal) are local, the rest
// ghosts (nlocal < 0: all local); the half list has each pair once, from its local atom of
// lower index.
struct Cloud {
  std::vector<double> xs, vs, fs, mass;
  std::vector<double *> x, v, f;
  std::vector<int> mask;
  int nlocal = -1;
  std::vector<int> ilist, numneigh, flat;
  std::vector<int *> firstneigh;
  std::vector<AtomPair> wall_pairs;  // with ListLayout::split_walls: {fluid, boundary}

  int size() const { return static_cast<int>(mass.size()); }
  int locals() const { return nlocal < 0 ? size() : nlocal; }
  long long listed() const { return static_cast<long long>(flat.size()); }
  void add(double px, double py, double pz, double m, int atom_mask = 1) {
    xs.insert(xs.end(), {px, py, pz});
    vs.insert(vs.end(), {0.0, 0.0, 0.0});
    fs.insert(fs.end(), {0.0, 0.0, 0.0});
    mass.push_back(m);
    mask.push_back(atom_mask);
  }
  void finish(double reach, ListLayout layout = ListLayout()) {
    const int n = size(), nl = locals();
    x.resize(n);
    v.resize(n);
    f.resize(n);
    for (int i = 0; i < n; i++) {
      x[i] = &xs[3 * i];
      v[i] = &vs[3 * i];
      f[i] = &fs[3 * i];
    }
    std::vector<std::vector<int>> near(nl);
    wall_pairs.clear();
    for (int i = 0; i < nl; i++)
      for (int j = i + 1; j < n; j++) {
        double r2 = 0.0;
        for (int d = 0; d < 3; d++) r2 += (x[i][d] - x[j][d]) * (x[i][d] - x[j][d]);
        if (r2 >= reach * reach) continue;
        const bool wi = mask[i] & 2, wj = mask[j] & 2;
        if (!layout.split_walls || wi == wj) near[i].push_back(j);
        else wall_pairs.push_back(wi ? AtomPair{j, i} : AtomPair{i, j});
      }
    if (layout.shuffle) {
      std::mt19937 gen(layout.shuffle);
      for (auto &l : near) std::shuffle(l.begin(), l.end(), gen);
    }
    ilist.resize(nl);
    numneigh.resize(nl);
    flat.clear();
    for (int i = 0; i < nl; i++) {
      ilist[i] = layout.reversed ? nl - 1 - i : i;
      numneigh[i] = static_cast<int>(near[i].size());
      flat.insert(flat.end(), near[i].begin(), near[i].end());
    }
    firstneigh.resize(nl);
    for (int i = 0, offset = 0; i < nl; offset += numneigh[i], i++) firstneigh[i] = flat.data() + offset;
  }
  AtomView atoms() const {
    AtomView a;
    a.nlocal = locals();
    a.nall = size();
    a.x = x.data();
    a.v = v.data();
    a.f = f.data();
    a.mass = mass.data();
    a.mask = mask.data();
    a.fluid_bit = 1;
    a.wall_bit = 2;
    return a;
  }
  PairLists pairs() const {
    PairLists p;
    p.inum = locals();
    p.ilist = ilist.data();
    p.numneigh = numneigh.data();
    p.firstneigh = firstneigh.data();
    p.wall_pairs = wall_pairs.data();
    p.nwall_pairs = static_cast<int>(wall_pairs.size());
    return p;
  }
};

// One evaluation of the model's sums as pair sphdem runs them, every atom at density rho:
// the lists found within `reach` in `layout`, the smoothing lengths, the density rate, the
// state update, the surface normals if asked (the CSF's colour gradient), then the forces
// into c.fs (cleared first).
inline void evaluate_sums(SphModel &model, Cloud &c, double rho, double reach, const ListLayout &layout,
                          bool normals) {
  model.resize(c.size());
  c.finish(reach, layout);
  for (int i = 0; i < c.size(); i++) model.fields().rho[i] = rho;
  const AtomView atoms = c.atoms();
  const PairLists pairs = c.pairs();
  model.smoothing_lengths(atoms);
  model.density_rate(atoms, pairs);
  model.update_state(atoms, StepClock::Advance());
  for (double &v : c.fs) v = 0.0;
  if (normals) model.surface_normals(atoms, pairs);
  model.forces(atoms, pairs);
}

}  // namespace fluids::sph::test

#endif
