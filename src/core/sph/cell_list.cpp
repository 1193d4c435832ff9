#include "core/sph/cell_list.h"

#include <algorithm>
#include <cmath>

namespace fluids::sph {

void CellList::build(const double *const *x, int n, double cutoff) {
  count_ = n;
  if (n == 0) {
    index_.clear();
    return;
  }
  double lo[3], hi[3];
  for (int d = 0; d < 3; d++) lo[d] = hi[d] = x[0][d];
  for (int i = 1; i < n; i++)
    for (int d = 0; d < 3; d++) {
      lo[d] = std::min(lo[d], x[i][d]);
      hi[d] = std::max(hi[d], x[i][d]);
    }
  // Cells of at least `cutoff`; capped so that a sparse, wide set does not allocate a
  // huge grid (the search stays correct, just with more candidates per cell).
  const long max_cells = 4L * n + 64;
  double size = cutoff;
  for (;;) {
    long total = 1;
    for (int d = 0; d < 3; d++) {
      dims_[d] = std::max(1, static_cast<int>(std::floor((hi[d] - lo[d]) / size)) + 1);
      total *= dims_[d];
    }
    if (total <= max_cells) break;
    size *= 1.5;
  }
  for (int d = 0; d < 3; d++) {
    lo_[d] = lo[d];
    inv_[d] = 1.0 / size;
  }
  const int ncell = dims_[0] * dims_[1] * dims_[2];
  start_.assign(ncell + 1, 0);
  cell_of_.resize(n);
  for (int i = 0; i < n; i++) {
    int c[3];
    for (int d = 0; d < 3; d++)
      c[d] = std::min(dims_[d] - 1, static_cast<int>((x[i][d] - lo_[d]) * inv_[d]));
    cell_of_[i] = (c[2] * dims_[1] + c[1]) * dims_[0] + c[0];
    start_[cell_of_[i] + 1]++;
  }
  for (int c = 0; c < ncell; c++) start_[c + 1] += start_[c];
  index_.resize(n);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (int i = 0; i < n; i++) index_[fill[cell_of_[i]]++] = i;  // stable: ascending i per cell
}

}  // namespace fluids::sph
