#include "core/lb/lattice.h"

namespace fluids::lb {

void Lattice::resize(int nx, int ny, int nz, int components) {
  n_[0] = nx;
  n_[1] = ny;
  n_[2] = nz;
  sx_ = nx + 2;
  sy_ = ny + 2;
  total_ = static_cast<std::size_t>(sx_) * sy_ * (nz + 2);
  qstride_ = total_ + (9 - total_ % 8) % 8;  // = 1 (mod 8)
  components_.assign(components < 1 ? 1 : components, Populations());
  for (Populations &p : components_) p.resize(qstride_);
  solid.assign(total_, 0);
}

}  // namespace fluids::lb
