#include "core/lb/halo.h"

#include <cstring>

namespace fluids::lb {

namespace {
// Range of the other two dimensions of a plane normal to d: owned nodes for dimensions
// exchanged later, halo included for those exchanged earlier. With `walls`, the halo
// layers of later dimensions that lie at a wall face are included too (a field that the
// rank computes there itself, such as the virtual density of wall nodes): neighbours along
// d share those faces, since the process grid is Cartesian.
void plane_ranges(const Lattice &lat, int d, int lo[3], int hi[3], const ProcessGrid *walls = nullptr) {
  for (int e = 0; e < 3; e++) {
    lo[e] = e < d ? -1 : 0;
    hi[e] = e < d ? lat.n(e) + 1 : lat.n(e);
    if (walls && e > d) {
      if (!walls->has_left[e]) lo[e] = -1;
      if (!walls->has_right[e]) hi[e] = lat.n(e) + 1;
    }
  }
}
}  // namespace

// One plane of populations to (pack) or from (unpack) a contiguous buffer, in the same
// order on both sides.
template <bool Pack>
static void transfer_plane(Lattice &lat, bool next, int d, int layer, int sign, double *buf) {
  int lo[3], hi[3];
  plane_ranges(lat, d, lo, hi);
  lo[d] = layer;
  hi[d] = layer + 1;
  std::size_t m = 0;
  for (int c = 0; c < lat.components(); c++)
  for (int q = 0; q < Q; q++) {
    if (sign != 0 && kC[q][d] != sign) continue;
    double *f = next ? lat.f_next(q, c) : lat.f(q, c);
    for (int k = lo[2]; k < hi[2]; k++)
      for (int j = lo[1]; j < hi[1]; j++)
        for (int i = lo[0]; i < hi[0]; i++, m++) {
          double &v = f[lat.index(i, j, k)];
          if (Pack) buf[m] = v;
          else v = buf[m];
        }
  }
}

void HaloExchange::pack(const Lattice &lat, bool next, int d, int layer, int sign, double *buf) const {
  transfer_plane<true>(const_cast<Lattice &>(lat), next, d, layer, sign, buf);
}

void HaloExchange::unpack(Lattice &lat, bool next, int d, int layer, int sign, const double *buf) const {
  transfer_plane<false>(lat, next, d, layer, sign, const_cast<double *>(buf));
}

void HaloExchange::copy_local(Lattice &lat, bool next, int d, int from_layer, int to_layer, int sign) const {
  int lo[3], hi[3];
  plane_ranges(lat, d, lo, hi);
  const std::ptrdiff_t shift = static_cast<std::ptrdiff_t>(to_layer - from_layer) * lat.stride(d);
  lo[d] = from_layer;
  hi[d] = from_layer + 1;
  for (int c = 0; c < lat.components(); c++)
  for (int q = 0; q < Q; q++) {
    if (sign != 0 && kC[q][d] != sign) continue;
    double *f = next ? lat.f_next(q, c) : lat.f(q, c);
    for (int k = lo[2]; k < hi[2]; k++)
      for (int j = lo[1]; j < hi[1]; j++) {
        const std::size_t row = lat.index(lo[0], j, k);
        for (int i = 0; i < hi[0] - lo[0]; i++) f[row + i + shift] = f[row + i];
      }
  }
}

// The two passes of dimension d: to the right (fill my left halo, pulled by c_d = +1
// populations), then to the left (fill my right halo, c_d = -1). For each, `local` copies
// within this rank (one rank along a periodic d) and `remote` packs, sends, receives and
// unpacks, with count values per plane.
template <class Local, class Pack, class Unpack>
static void exchange_dimension(const Lattice &lat, const ProcessGrid &grid, int d, std::size_t count,
                               std::vector<double> &send, std::vector<double> &recv, Local local, Pack pack,
                               Unpack unpack) {
  if (send.size() < count) {
    send.resize(count);
    recv.resize(count);
  }
  const int n = lat.n(d);
  for (int pass = 0; pass < 2; pass++) {
    const bool send_ok = pass == 0 ? grid.has_right[d] : grid.has_left[d];
    const bool recv_ok = pass == 0 ? grid.has_left[d] : grid.has_right[d];
    const int to = pass == 0 ? grid.right[d] : grid.left[d];
    const int from = pass == 0 ? grid.left[d] : grid.right[d];
    const int send_layer = pass == 0 ? n - 1 : 0;
    const int recv_layer = pass == 0 ? -1 : n;
    if (!send_ok && !recv_ok) continue;
    if (to == grid.me && from == grid.me) {
      if (send_ok && recv_ok) local(pass, send_layer, recv_layer);
      continue;
    }
    if (send_ok) pack(pass, send_layer, send.data());
    MPI_Sendrecv(send.data(), send_ok ? static_cast<int>(count) : 0, MPI_DOUBLE, send_ok ? to : MPI_PROC_NULL,
                 100 + 2 * d + pass, recv.data(), recv_ok ? static_cast<int>(count) : 0, MPI_DOUBLE,
                 recv_ok ? from : MPI_PROC_NULL, 100 + 2 * d + pass, grid.comm, MPI_STATUS_IGNORE);
    if (recv_ok) unpack(pass, recv_layer, recv.data());
  }
}

// values per plane normal to d: the owned (or, for dimensions done, halo-wide) cross-section
static std::size_t plane_size(const Lattice &lat, int d, const ProcessGrid *walls = nullptr) {
  int lo[3], hi[3];
  plane_ranges(lat, d, lo, hi, walls);
  std::size_t size = 1;
  for (int e = 0; e < 3; e++)
    if (e != d) size *= static_cast<std::size_t>(hi[e] - lo[e]);
  return size;
}

void HaloExchange::exchange(Lattice &lat, bool next, const ProcessGrid &grid, bool all_populations) {
  for (int d = 0; d < 3; d++) {
    // populations with c_d = +1 (or -1), or all, of every component
    const std::size_t plane = lat.components() * (all_populations ? Q : 5) * plane_size(lat, d);
    auto sign = [&](int pass) { return all_populations ? 0 : (pass == 0 ? 1 : -1); };
    exchange_dimension(
        lat, grid, d, plane, send_, recv_,
        [&](int pass, int from, int to) { copy_local(lat, next, d, from, to, sign(pass)); },
        [&](int pass, int layer, double *buf) { pack(lat, next, d, layer, sign(pass), buf); },
        [&](int pass, int layer, const double *buf) { unpack(lat, next, d, layer, sign(pass), buf); });
  }
}

void HaloExchange::exchange_field(const Lattice &lat, std::vector<double> &field, const ProcessGrid &grid,
                                  bool wall_layers) {
  const ProcessGrid *walls = wall_layers ? &grid : nullptr;
  // one plane of the field, in the ranges of transfer_plane
  auto plane = [&](int d, int layer, double *buf, bool pack) {
    int lo[3], hi[3];
    plane_ranges(lat, d, lo, hi, walls);
    lo[d] = layer;
    hi[d] = layer + 1;
    std::size_t m = 0;
    for (int k = lo[2]; k < hi[2]; k++)
      for (int j = lo[1]; j < hi[1]; j++)
        for (int i = lo[0]; i < hi[0]; i++, m++) {
          double &v = field[lat.index(i, j, k)];
          if (pack) buf[m] = v;
          else v = buf[m];
        }
  };
  for (int d = 0; d < 3; d++)
    exchange_dimension(
        lat, grid, d, plane_size(lat, d, walls), send_, recv_,
        [&](int, int from, int to) {
          plane(d, from, send_.data(), true);
          plane(d, to, send_.data(), false);
        },
        [&](int, int layer, double *buf) { plane(d, layer, buf, true); },
        [&](int, int layer, const double *buf) { plane(d, layer, const_cast<double *>(buf), false); });
}

}  // namespace fluids::lb
