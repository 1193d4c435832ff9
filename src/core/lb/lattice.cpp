#include "core/lb/lattice.h"

namespace fluids::lb {

void Lattice::resize(int nx, int ny, int nz) {
  n_[0] = nx;
  n_[1] = ny;
  n_[2] = nz;
  sx_ = nx + 2;
  sy_ = ny + 2;
  total_ = static_cast<std::size_t>(sx_) * sy_ * (nz + 2);
  qstride_ = total_ + (9 - total_ % 8) % 8;  // = 1 (mod 8)
  storage_.assign(2 * Q * qstride_, 0.0);
  cur_ = storage_.data();
  next_ = cur_ + Q * qstride_;
  solid.assign(total_, 0);
}

Lattice &Lattice::operator=(const Lattice &o) {
  if (this == &o) return *this;
  for (int d = 0; d < 3; d++) n_[d] = o.n_[d];
  sx_ = o.sx_;
  sy_ = o.sy_;
  total_ = o.total_;
  qstride_ = o.qstride_;
  storage_ = o.storage_;
  solid = o.solid;
  cur_ = storage_.data() + (o.cur_ - o.storage_.data());
  next_ = storage_.data() + (o.next_ - o.storage_.data());
  return *this;
}

}  // namespace fluids::lb
