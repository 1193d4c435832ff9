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
  // cells on a grid anchored at the origin, in columns of 2 x 2 cells across y and z (also
  // anchored there) that run along x: the columns one after another (z, then y), each
  // column's cells by x, the four cells of one x by (z, y), host order within a cell. A chunk
  // of four slots is then a 2 x 2 square of neighbours where a row would be four in a line:
  // fewer chunks straddle a kernel's edge (on a lattice, 1.1x fewer within the support).
  // The order is the same whenever the frame is built, as long as no atom changed cell.
  std::vector<std::pair<long long, int>> &keyed = keyed_;
  keyed.resize(listed.size());
  auto floor_half = [](long long c) { return c >= 0 ? c / 2 : -((1 - c) / 2); };
  long long lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  const double inv = 1.0 / spacing;
  auto coords = [&](const double *x, long long c[3], int sub[2]) {
    for (int d = 0; d < 3; d++) c[d] = static_cast<long long>(std::floor(x[d] * inv));
    for (int d = 1; d < 3; d++) {
      const long long col = floor_half(c[d]);
      sub[d - 1] = static_cast<int>(c[d] - 2 * col);
      c[d] = col;
    }
  };
  for (size_t k = 0; k < listed.size(); k++) {
    long long c[3];
    int sub[2];
    coords(atoms.x[listed[k]], c, sub);
    for (int d = 0; d < 3; d++) {
      if (k == 0 || c[d] < lo[d]) lo[d] = c[d];
      if (k == 0 || c[d] > hi[d]) hi[d] = c[d];
    }
  }
  const long long nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1;
  for (size_t k = 0; k < listed.size(); k++) {
    long long c[3];
    int sub[2];
    coords(atoms.x[listed[k]], c, sub);
    const long long column = (c[2] - lo[2]) * ny + (c[1] - lo[1]);
    keyed[k] = {(column * nx + (c[0] - lo[0])) * 4 + 2 * sub[1] + sub[0], listed[k]};
  }
  std::sort(keyed.begin(), keyed.end());
  atom_.resize(listed.size());
  for (size_t s = 0; s < keyed.size(); s++) {
    atom_[s] = keyed[s].second;
    slot_of_[atom_[s]] = static_cast<int>(s);
  }
  // each pair once, by its owner, each owner's partners in ascending slot order: a counting
  // sort (the pairs bucketed by partner, then handed to their owners partner by partner),
  // where sorting each owner's partners took 60% of the build
  const int nslots = slots();
  count_.assign(nslots + 1, 0);
  std::vector<int> &by_partner_count = partner_count_;
  by_partner_count.assign(nslots + 1, 0);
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
  auto for_pairs = [&](auto &&f) {
    for (int ii = 0; ii < pairs.inum; ii++) {
      const int i = pairs.ilist[ii];
      const bool iwall = atoms.wall(i);
      const int *jlist = pairs.firstneigh[i];
      for (int jj = 0; jj < pairs.numneigh[i]; jj++) {
        const int j = jlist[jj] & mask;
        if (atoms.wall(j) != iwall) continue;
        int o, p;
        owner_partner(i, j, o, p);
        f(o, p);
      }
    }
  };
  for_pairs([&](int o, int p) {
    count_[o + 1]++;
    by_partner_count[p + 1]++;
  });
  for (int s = 0; s < nslots; s++) {
    count_[s + 1] += count_[s];
    by_partner_count[s + 1] += by_partner_count[s];
  }
  std::vector<int> &owners_by_partner = owners_by_partner_, &fill = fill_;
  owners_by_partner.resize(by_partner_count[nslots]);
  fill.assign(by_partner_count.begin(), by_partner_count.end() - 1);
  for_pairs([&](int o, int p) { owners_by_partner[fill[p]++] = o; });
  partners_.resize(count_[nslots]);
  fill.assign(count_.begin(), count_.end() - 1);
  for (int p = 0; p < nslots; p++)
    for (int k = by_partner_count[p]; k < by_partner_count[p + 1]; k++) partners_[fill[owners_by_partner[k]]++] = p;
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
  const size_t nbuilt = built_start_.size();
  owner_.resize(built_owner_.size());
  owner_chunks_.resize(built_owner_.size() + 1);
  chunk_start_.resize(nbuilt);
  chunk_mask_.resize(nbuilt);
  int owners = 0, chunks = 0;
  for (size_t k = 0; k < built_owner_.size(); k++) {
    const int s = built_owner_[k];
    const double xs = x[s], ys = y[s], zs = z[s];
    const int first = chunks;
    for (int c = built_owner_chunks_[k]; c < built_owner_chunks_[k + 1]; c++) {
      const int start = built_start_[c];
      const std::uint8_t bits = built_mask_[c];
      const double *lane = lanes(bits);
      // the chunk's listed lanes within the radius (unlisted ones count as far)
      double near = 0.0;
#pragma omp simd reduction(+ : near)
      for (int l = 0; l < width; l++) {
        const double dx = x[start + l] - xs, dy = y[start + l] - ys, dz = z[start + l] - zs;
        near += dx * dx + dy * dy + dz * dz < r2 ? lane[l] : 0.0;
      }
      chunk_start_[chunks] = start;
      chunk_mask_[chunks] = bits;
      chunks += near > 0.0;
    }
    if (chunks == first) continue;
    owner_[owners] = s;
    owner_chunks_[owners] = first;
    owners++;
  }
  owner_chunks_[owners] = chunks;
  owner_.resize(owners);
  owner_chunks_.resize(owners + 1);
  chunk_start_.resize(chunks);
  chunk_mask_.resize(chunks);
}

}  // namespace fluids::sph
