/* The fluid's pairs in cell-ordered chunks: see pair_frame.h. */
#include "core/sph/pair_frame.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/sph/model.h"

namespace fluids::sph {

void PairFrame::build(const AtomView &atoms, const PairLists &pairs, double spacing) {
  const int nall = atoms.nall, nlocal = atoms.nlocal;
  const int mask = pairs.index_mask;
  // the list's atoms, cell by cell
  slot_of_.assign(nall, -1);
  std::vector<int> &listed = partners_;  // scratch here
  listed.clear();
  auto take = [&](int i) {
    if (slot_of_[i] < 0) {
      slot_of_[i] = 0;
      listed.push_back(i);
    }
  };
  for (int ii = 0; ii < pairs.inum; ii++) {
    const int i = pairs.ilist[ii];
    take(i);
    for (int jj = 0; jj < pairs.numneigh[i]; jj++) take(pairs.firstneigh[i][jj] & mask);
  }
  // cells on a grid anchored at the origin, ordered z, y, x, host order within a cell: the
  // order is the same whenever the frame is built, as long as no atom changed cell
  std::vector<std::pair<long long, int>> &keyed = keyed_;
  keyed.resize(listed.size());
  long long lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  const double inv = 1.0 / spacing;
  for (size_t k = 0; k < listed.size(); k++)
    for (int d = 0; d < 3; d++) {
      const long long c = static_cast<long long>(std::floor(atoms.x[listed[k]][d] * inv));
      if (k == 0 || c < lo[d]) lo[d] = c;
      if (k == 0 || c > hi[d]) hi[d] = c;
    }
  const long long nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1;
  for (size_t k = 0; k < listed.size(); k++) {
    const double *x = atoms.x[listed[k]];
    long long c[3];
    for (int d = 0; d < 3; d++) c[d] = static_cast<long long>(std::floor(x[d] * inv)) - lo[d];
    keyed[k] = {(c[2] * ny + c[1]) * nx + c[0], listed[k]};
  }
  std::sort(keyed.begin(), keyed.end());
  atom_.resize(listed.size());
  for (size_t s = 0; s < keyed.size(); s++) {
    atom_[s] = keyed[s].second;
    slot_of_[atom_[s]] = static_cast<int>(s);
  }
  // each pair once, by its owner: count, then fill partners per owner slot
  const int nslots = slots();
  count_.assign(nslots + 1, 0);
  auto owner_partner = [&](int i, int j, int &o, int &p) {
    const int si = slot_of_[i], sj = slot_of_[j];
    if (j < nlocal && sj < si) {
      o = sj;
      p = si;
    } else {
      o = si;
      p = sj;
    }
  };
  npairs_ = 0;
  for (int pass = 0; pass < 2; pass++) {
    if (pass == 1) {
      for (int s = 0; s < nslots; s++) count_[s + 1] += count_[s];
      partners_.resize(count_[nslots]);
    }
    std::vector<int> fill;
    if (pass == 1) fill.assign(count_.begin(), count_.end() - 1);
    for (int ii = 0; ii < pairs.inum; ii++) {
      const int i = pairs.ilist[ii];
      const bool iwall = atoms.wall(i);
      const int *jlist = pairs.firstneigh[i];
      for (int jj = 0; jj < pairs.numneigh[i]; jj++) {
        const int j = jlist[jj] & mask;
        if (atoms.wall(j) != iwall) continue;
        int o, p;
        owner_partner(i, j, o, p);
        if (pass == 0) count_[o + 1]++;
        else partners_[fill[o]++] = p;
      }
    }
  }
  npairs_ = count_[nslots];
  // chunks of `width` consecutive slots aligned to multiples of width, from each owner's
  // partners in slot order: a partner's lane is its slot modulo width, whichever other
  // pairs the list holds (a pair in the list's skin, beyond both supports, adds exact
  // zeros), so the sums' order does not depend on when the list was built
  owner_.clear();
  owner_chunks_.clear();
  chunk_start_.clear();
  chunk_mask_.clear();
  for (int s = 0; s < nslots; s++) {
    int *p = partners_.data() + count_[s], *end = partners_.data() + count_[s + 1];
    if (p == end) continue;
    std::sort(p, end);
    owner_.push_back(s);
    owner_chunks_.push_back(static_cast<int>(chunk_start_.size()));
    while (p != end) {
      const int start = *p - *p % width;
      std::uint8_t bits = 0;
      for (; p != end && *p < start + width; ++p) bits |= static_cast<std::uint8_t>(1u << (*p - start));
      chunk_start_.push_back(start);
      chunk_mask_.push_back(bits);
    }
  }
  owner_chunks_.push_back(static_cast<int>(chunk_start_.size()));
  built_owner_ = owner_;
  built_owner_chunks_ = owner_chunks_;
  built_start_ = chunk_start_;
  built_mask_ = chunk_mask_;
}

void PairFrame::prune(const double *x, const double *y, const double *z, double radius) {
  const double r2 = radius * radius;
  owner_.clear();
  owner_chunks_.clear();
  chunk_start_.clear();
  chunk_mask_.clear();
  for (size_t k = 0; k < built_owner_.size(); k++) {
    const int s = built_owner_[k];
    const double xs = x[s], ys = y[s], zs = z[s];
    const int first = static_cast<int>(chunk_start_.size());
    for (int c = built_owner_chunks_[k]; c < built_owner_chunks_[k + 1]; c++) {
      const int start = built_start_[c];
      const std::uint8_t bits = built_mask_[c];
      unsigned near = 0;
      for (int l = 0; l < width; l++) {
        const double dx = x[start + l] - xs, dy = y[start + l] - ys, dz = z[start + l] - zs;
        near |= static_cast<unsigned>(dx * dx + dy * dy + dz * dz < r2) << l;
      }
      if (!(near & bits)) continue;
      chunk_start_.push_back(start);
      chunk_mask_.push_back(bits);
    }
    if (static_cast<int>(chunk_start_.size()) == first) continue;
    owner_.push_back(s);
    owner_chunks_.push_back(first);
  }
  owner_chunks_.push_back(static_cast<int>(chunk_start_.size()));
}

}  // namespace fluids::sph
