// Synthetic SPH atoms for the unit tests: a cloud of local fluid atoms, the views the model
// reads (AtomView) and a brute-force half list of the pairs within a reach (PairLists).
#ifndef FLUIDS_TESTS_SPH_TEST_CLOUD_H
#define FLUIDS_TESTS_SPH_TEST_CLOUD_H

#include <vector>

#include "core/sph/model.h"

namespace fluids::sph::test {

// A cloud of fluid atoms and the views the model reads.
struct Cloud {
  std::vector<double> xs, vs, fs, mass;
  std::vector<double *> x, v, f;
  std::vector<int> mask;
  // half list: for each atom, its neighbours of higher index within `reach`
  std::vector<int> ilist, numneigh, flat;
  std::vector<int *> firstneigh;

  int size() const { return static_cast<int>(mass.size()); }
  void add(double px, double py, double pz, double m) {
    xs.insert(xs.end(), {px, py, pz});
    vs.insert(vs.end(), {0.0, 0.0, 0.0});
    fs.insert(fs.end(), {0.0, 0.0, 0.0});
    mass.push_back(m);
    mask.push_back(1);
  }
  void finish(double reach) {
    const int n = size();
    x.resize(n);
    v.resize(n);
    f.resize(n);
    for (int i = 0; i < n; i++) {
      x[i] = &xs[3 * i];
      v[i] = &vs[3 * i];
      f[i] = &fs[3 * i];
    }
    std::vector<std::vector<int>> near(n);
    for (int i = 0; i < n; i++)
      for (int j = i + 1; j < n; j++) {
        double r2 = 0.0;
        for (int d = 0; d < 3; d++) r2 += (x[i][d] - x[j][d]) * (x[i][d] - x[j][d]);
        if (r2 < reach * reach) near[i].push_back(j);
      }
    ilist.resize(n);
    numneigh.resize(n);
    flat.clear();
    for (int i = 0; i < n; i++) {
      ilist[i] = i;
      numneigh[i] = static_cast<int>(near[i].size());
      flat.insert(flat.end(), near[i].begin(), near[i].end());
    }
    firstneigh.resize(n);
    int offset = 0;
    for (int i = 0; i < n; i++) {
      firstneigh[i] = flat.data() + offset;
      offset += numneigh[i];
    }
  }
  AtomView atoms() const {
    AtomView a;
    a.nlocal = a.nall = size();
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
    p.inum = size();
    p.ilist = ilist.data();
    p.numneigh = numneigh.data();
    p.firstneigh = firstneigh.data();
    return p;
  }
};

}  // namespace fluids::sph::test

#endif
