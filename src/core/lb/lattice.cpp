#include "core/lb/lattice.h"

namespace fluids::lb {

void Lattice::resize(int nx, int ny, int nz, int components) {
  resize(nx, ny, nz, components, PopulationLayout::InPlace);
}

void Lattice::resize(int nx, int ny, int nz, int components, PopulationLayout layout) {
  n_[0] = nx;
  n_[1] = ny;
  n_[2] = nz;
  sx_ = nx + 2;
  sy_ = ny + 2;
  total_ = static_cast<std::size_t>(sx_) * sy_ * (nz + 2);
  std::ptrdiff_t off[Q];
  for (int q = 0; q < Q; q++) off[q] = offset(q);
  // InPlace's streamed view of direction q is its array shifted by offset(q): a margin of the
  // largest |offset| (an edge direction across y and z) on both sides of the nodes
  const std::size_t margin =
      layout == PopulationLayout::InPlace ? static_cast<std::size_t>(sx_) * sy_ + sx_ + 1 : 0;
  const std::size_t span = total_ + 2 * margin;
  qstride_ = span + (9 - span % 8) % 8;  // = 1 (mod 8)
  components_.assign(components < 1 ? 1 : components, Populations());
  for (Populations &p : components_) p.resize(layout, qstride_, margin, off);
  solid.assign(total_, 0);
}

}  // namespace fluids::lb
