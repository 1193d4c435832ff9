/* A uniform cell list over a set of points, for short-range pair searches that
   LIGGGHTS's own neighbour lists do not cover (grain-fluid pairs at the coupling
   width h_c, which differs from every pair style's cutoff). Host-free: it takes raw
   coordinates and returns indices. Rebuilt each use; no allocation once sized. */
#ifndef FLUIDS_CORE_SPH_CELL_LIST_H
#define FLUIDS_CORE_SPH_CELL_LIST_H

#include <cmath>
#include <vector>

namespace fluids::sph {

class CellList {
 public:
  // Bin points x[i][0..2], i in [0, n), with cubic cells no smaller than `cutoff`.
  void build(const double *const *x, int n, double cutoff);

  // Call f(j) for every binned point j in the 27 cells around position p
  // (candidates: the caller checks the distance).
  template <class F> void for_candidates(const double *p, F &&f) const {
    if (count_ == 0) return;
    int c[3];
    for (int d = 0; d < 3; d++) {
      c[d] = static_cast<int>((p[d] - lo_[d]) * inv_[d]);
      if (c[d] < -1 || c[d] > dims_[d]) return;  // farther than one cell away: none
    }
    for (int k = c[2] - 1; k <= c[2] + 1; k++) {
      if (k < 0 || k >= dims_[2]) continue;
      for (int j = c[1] - 1; j <= c[1] + 1; j++) {
        if (j < 0 || j >= dims_[1]) continue;
        for (int i = c[0] - 1; i <= c[0] + 1; i++) {
          if (i < 0 || i >= dims_[0]) continue;
          const int cell = (k * dims_[1] + j) * dims_[0] + i;
          for (int s = start_[cell]; s < start_[cell + 1]; s++) f(index_[s]);
        }
      }
    }
  }

  // Call f(s0, s1) for ranges of slots, positions in order(), that hold every point within
  // radius r of p (and others nearby): one range per row of cells along x that the sphere
  // touches. Any cell size works; cells a fraction of r keep the surplus small. A caller
  // that keeps per-point data in slot order reads each range from contiguous memory.
  template <class F> void for_runs(const double *p, double r, F &&f) const {
    if (count_ == 0) return;
    const double size = 1.0 / inv_[0];  // cubic cells
    int lo[3], hi[3];
    for (int d = 0; d < 3; d++) {
      lo[d] = static_cast<int>(std::floor((p[d] - r - lo_[d]) * inv_[d]));
      hi[d] = static_cast<int>(std::floor((p[d] + r - lo_[d]) * inv_[d]));
      if (hi[d] < 0 || lo[d] >= dims_[d]) return;
      lo[d] = lo[d] < 0 ? 0 : lo[d];
      hi[d] = hi[d] >= dims_[d] ? dims_[d] - 1 : hi[d];
    }
    // distance from p to the slab [lo + c size, lo + (c + 1) size) along d
    auto gap = [&](int d, int c) {
      const double below = lo_[d] + c * size - p[d], above = p[d] - (lo_[d] + (c + 1) * size);
      return below > 0.0 ? below : (above > 0.0 ? above : 0.0);
    };
    for (int k = lo[2]; k <= hi[2]; k++) {
      const double gz = gap(2, k);
      for (int j = lo[1]; j <= hi[1]; j++) {
        const double gy = gap(1, j), rest = r * r - gz * gz - gy * gy;
        if (rest < 0.0) continue;
        const double half = std::sqrt(rest);
        int i0 = static_cast<int>(std::floor((p[0] - half - lo_[0]) * inv_[0]));
        int i1 = static_cast<int>(std::floor((p[0] + half - lo_[0]) * inv_[0]));
        i0 = i0 < 0 ? 0 : i0;
        i1 = i1 >= dims_[0] ? dims_[0] - 1 : i1;
        if (i0 > i1) continue;
        const int row = (k * dims_[1] + j) * dims_[0];
        if (start_[row + i1 + 1] > start_[row + i0]) f(start_[row + i0], start_[row + i1 + 1]);
      }
    }
  }

  int size() const { return count_; }
  const std::vector<int> &order() const { return index_; }  // the points, cell by cell

 private:
  double lo_[3] = {0, 0, 0}, inv_[3] = {1, 1, 1};
  int dims_[3] = {1, 1, 1};
  int count_ = 0;
  std::vector<int> start_, index_, cell_of_;
};

}  // namespace fluids::sph

#endif
