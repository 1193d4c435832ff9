/* One rank's block of a D3Q19 lattice: owned nodes plus a halo of one node on each side.
   What every fluid component shares lives here once: the layout and the geometry (a solid
   flag per node); each component owns its populations (Populations, below). A lattice
   with one component is the single-fluid case, and its component 0 is what the
   single-component kernels, the Ladd coupling and the restart read and write.

   Node (i, j, k) in local owned coordinates 0..n-1 maps to storage index
   ((k+1) sy + (j+1)) sx + (i+1) with sx = nx+2, sy = ny+2: the halo is at -1 and n. */
#ifndef FLUIDS_CORE_LB_LATTICE_H
#define FLUIDS_CORE_LB_LATTICE_H

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/lb/d3q19.h"
#include "core/lb/page_allocator.h"

namespace fluids::lb {

// One component's populations, structure of arrays (f[q][node]): the current
// (post-collision) values and the next step's, for the fused pull stream-collide.
// Everything reaches them through f(), f_next() and swap() only, so that an in-place
// streaming pattern (AA or esoteric twist: one array instead of two, what a 256 x 256 x 512
// two-component box needs to fit in memory) can replace the two buffers here without
// touching the kernels' physics.
class Populations {
 public:
  void resize(std::size_t qstride) {
    qstride_ = qstride;
    storage_.assign(2 * Q * qstride_, 0.0);
    cur_ = storage_.data();
    next_ = cur_ + Q * qstride_;
  }
  Populations() = default;
  // deep copies: the pointers are rebound to the copy's own storage
  Populations(const Populations &o) { *this = o; }
  Populations &operator=(const Populations &o) {
    if (this == &o) return *this;
    qstride_ = o.qstride_;
    storage_ = o.storage_;
    cur_ = storage_.data() + (o.cur_ - o.storage_.data());
    next_ = storage_.data() + (o.next_ - o.storage_.data());
    return *this;
  }
  // direction q's array starts q * qstride after direction 0's
  double *f(int q) { return cur_ + q * qstride_; }
  const double *f(int q) const { return cur_ + q * qstride_; }
  double *f_next(int q) { return next_ + q * qstride_; }
  void swap() { std::swap(cur_, next_); }
  std::size_t bytes() const { return storage_.size() * sizeof(double); }

 private:
  std::size_t qstride_ = 0;
  std::vector<double, HugePageAllocator<double>> storage_;  // both buffers, on huge pages
  double *cur_ = nullptr, *next_ = nullptr;
};

class Lattice {
 public:
  Lattice() = default;
  Lattice(int nx, int ny, int nz, int components = 1) { resize(nx, ny, nz, components); }
  void resize(int nx, int ny, int nz, int components = 1);

  int nx() const { return n_[0]; }
  int ny() const { return n_[1]; }
  int nz() const { return n_[2]; }
  int n(int d) const { return n_[d]; }
  int stride(int d) const { return d == 0 ? 1 : (d == 1 ? sx_ : sx_ * sy_); }
  std::size_t size() const { return total_; }  // nodes including the halo
  std::size_t owned() const { return static_cast<std::size_t>(n_[0]) * n_[1] * n_[2]; }

  // storage index of local node (i, j, k), halo included (-1 .. n)
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k + 1) * sy_ + (j + 1)) * sx_ + (i + 1);
  }
  // offset of the neighbour in direction q
  std::ptrdiff_t offset(int q) const { return kC[q][0] + static_cast<std::ptrdiff_t>(kC[q][1]) * sx_ +
                                              static_cast<std::ptrdiff_t>(kC[q][2]) * sx_ * sy_; }

  int components() const { return static_cast<int>(components_.size()); }
  Populations &component(int c) { return components_[c]; }
  const Populations &component(int c) const { return components_[c]; }
  // populations of component c (0: the only one of a single-fluid lattice)
  double *f(int q, int c = 0) { return components_[c].f(q); }
  const double *f(int q, int c = 0) const { return components_[c].f(q); }
  double *f_next(int q, int c = 0) { return components_[c].f_next(q); }
  void swap() {
    for (Populations &p : components_) p.swap();
  }

  std::vector<std::uint8_t> solid;  // shared geometry: 1 = wall or obstacle, per storage node

  std::size_t bytes() const {
    std::size_t b = solid.size();
    for (const Populations &p : components_) b += p.bytes();
    return b;
  }

 private:
  int n_[3] = {0, 0, 0};
  int sx_ = 2, sy_ = 2;
  std::size_t total_ = 0;
  // Distance between two directions' arrays, in doubles: the node count padded to one past a
  // multiple of 8 (a cache line). With a stride of whole lines (any even n gives one) the
  // kernel's 38 row streams sit at the same place in their lines and the fused step ran
  // 1.7x slower out of cache (1.72x at 128^3; docs/validation.md).
  std::size_t qstride_ = 0;
  std::vector<Populations> components_;
};

}  // namespace fluids::lb

#endif
