/* One rank's block of a D3Q19 lattice: owned nodes plus a halo of one node on each
   side, populations stored as structure of arrays (f[q][node]), two copies for the
   fused pull stream-collide, and a solid flag per node.

   Node (i, j, k) in local owned coordinates 0..n-1 maps to storage index
   ((k+1) sy + (j+1)) sx + (i+1) with sx = nx+2, sy = ny+2: the halo is at -1 and n. */
#ifndef FLUIDS_CORE_LB_LATTICE_H
#define FLUIDS_CORE_LB_LATTICE_H

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/lb/d3q19.h"

namespace fluids::lb {

class Lattice {
 public:
  Lattice() = default;
  Lattice(int nx, int ny, int nz) { resize(nx, ny, nz); }
  // deep copies: the population pointers are rebound to the copy's own storage
  Lattice(const Lattice &o) { *this = o; }
  Lattice &operator=(const Lattice &o);
  void resize(int nx, int ny, int nz);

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

  // populations: current (post-collision) and next; direction q's array starts q * qstride_
  // after direction 0's
  double *f(int q) { return cur_ + q * qstride_; }
  const double *f(int q) const { return cur_ + q * qstride_; }
  double *f_next(int q) { return next_ + q * qstride_; }
  void swap() { std::swap(cur_, next_); }

  std::vector<std::uint8_t> solid;  // 1 = solid (wall or obstacle), per storage node

  std::size_t bytes() const { return storage_.size() * sizeof(double) + solid.size(); }

 private:
  int n_[3] = {0, 0, 0};
  int sx_ = 2, sy_ = 2;
  std::size_t total_ = 0;
  // Distance between two directions' arrays, in doubles: the node count padded to one past a
  // multiple of 8 (a cache line). With a stride of whole lines (any even n gives one) the
  // kernel's 38 row streams sit at the same place in their lines and the fused step ran
  // 1.7x slower out of cache (1.72x at 128^3; docs/validation.md).
  std::size_t qstride_ = 0;
  std::vector<double> storage_;
  double *cur_ = nullptr, *next_ = nullptr;
};

}  // namespace fluids::lb

#endif
