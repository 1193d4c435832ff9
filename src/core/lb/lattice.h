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

// How a component's populations are stored.
// - TwoBuffers: the current (post-collision) values and the next step's, swapped after each
//   step (the reference the in-place step is tested against).
// - InPlace (the default): one array, streamed in place by the AA pattern (Bailey et al.
//   2009), half the memory and a third less traffic (no write-allocate of a second buffer).
//   A step reads and writes the same slots of each node, alternating between two
//   arrangements of the same post-collision values f*_q(x):
//     own slots (parity 0):  f*_q(x) sits in array opp(q) at node x (direction reversed),
//     streamed  (parity 1):  f*_q(x) sits in array q at node x + c_q (where it is pulled).
//   A step from parity 1 reads node x's own slots (array q at x: f*_q(x - c_q), what x pulls)
//   and writes them back reversed; a step from parity 0 reads array opp(q) at x - c_q and
//   writes array q at x + c_q, the same 18 slots. Either way the slots a node reads are the
//   ones it writes and no other node touches them, so that the update is in place in any
//   order.
// Both layouts show everything outside the kernels one canonical view: f(q)[s] is f*_q at
// storage node s (halo included), as with two buffers, so that the halo exchange,
// bounce-back, grains, meshes, moments, output and restart read and write them without
// knowing the layout or the parity. In the streamed arrangement that view is array q shifted
// by the offset of c_q, so each array carries a margin of one offset's reach on either side
// (the halo nodes' outward slots land there). f_next(q) is the view of the arrangement the
// next step writes: with InPlace it is the same memory, meaningful only as the kernel's
// destination and, after it wrote a node, as that node's new values.
enum class PopulationLayout { TwoBuffers, InPlace };

class Populations {
 public:
  // qstride: distance between two directions' arrays; margin: doubles before each array's
  // node 0 (InPlace: at least the largest |offset|); offset[q]: the storage offset of c_q
  void resize(PopulationLayout layout, std::size_t qstride, std::size_t margin, const std::ptrdiff_t *offset) {
    layout_ = layout;
    parity_ = 0;
    const bool two = layout == PopulationLayout::TwoBuffers;
    storage_.assign((two ? 2 : 1) * Q * qstride, 0.0);
    for (int q = 0; q < Q; q++) {
      const std::ptrdiff_t array = static_cast<std::ptrdiff_t>(q * qstride + margin);
      if (two) {
        view_[0][q] = array;
        view_[1][q] = array + static_cast<std::ptrdiff_t>(Q * qstride);
      } else {
        view_[0][q] = static_cast<std::ptrdiff_t>(kOpposite[q] * qstride + margin);
        view_[1][q] = array + offset[q];
      }
    }
  }
  // direction q's values at the storage nodes (the canonical view, either layout)
  double *f(int q) { return storage_.data() + view_[parity_][q]; }
  const double *f(int q) const { return storage_.data() + view_[parity_][q]; }
  double *f_next(int q) { return storage_.data() + view_[parity_ ^ 1][q]; }
  void swap() { parity_ ^= 1; }
  PopulationLayout layout() const { return layout_; }
  // InPlace: 0 (own slots) or 1 (streamed); TwoBuffers: which buffer is current
  int parity() const { return parity_; }
  std::size_t bytes() const { return storage_.size() * sizeof(double); }

 private:
  PopulationLayout layout_ = PopulationLayout::TwoBuffers;
  int parity_ = 0;
  // where direction q's view starts, per parity, from the storage's start (copies keep it)
  std::ptrdiff_t view_[2][Q] = {};
  std::vector<double, HugePageAllocator<double>> storage_;  // on huge pages
};

class Lattice {
 public:
  Lattice() = default;
  // layout: InPlace unless told (TwoBuffers: the reference that the in-place step is
  // tested against)
  Lattice(int nx, int ny, int nz, int components = 1) { resize(nx, ny, nz, components); }
  void resize(int nx, int ny, int nz, int components = 1);
  void resize(int nx, int ny, int nz, int components, PopulationLayout layout);
  PopulationLayout layout() const { return components_.front().layout(); }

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
  // Component c's density at storage node s: its 19 values summed in the order q = 0..18.
  // Written out rather than as a loop: through the in-place view (an offset per direction)
  // the compiler made the loop a gather, which ran the grains' bounce-back 2.3x slower here.
  double density(std::size_t s, int c = 0) const {
    return density_of(components_[c], s, std::make_integer_sequence<int, Q>{});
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
  // multiple of 8 (a cache line), after InPlace's margins. With a stride of whole lines (any even n gives one) the
  // kernel's 38 row streams sit at the same place in their lines and the fused step ran
  // 1.7x slower out of cache (1.72x at 128^3; docs/validation.md).
  std::size_t qstride_ = 0;
  std::vector<Populations> components_;
  template <int... Qs>
  static double density_of(const Populations &p, std::size_t s, std::integer_sequence<int, Qs...>) {
    return (0.0 + ... + p.f(Qs)[s]);
  }
};

}  // namespace fluids::lb

#endif
