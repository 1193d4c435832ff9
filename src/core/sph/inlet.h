/* Particle inflow through a circular orifice, host-free: the orifice disc is tiled by
   columns on a square lattice of the particle spacing dx; each column feeds particles of
   volume dx^3 along the axis, one each time the last one it fed has moved the feed pitch a
   away from the orifice plane. The columns move at the orifice's own speed Q/(pi R^2), so
   that a jet keeps its momentum flux rho Q^2/(pi R^2) at any resolution: the lattice area
   N dx^2 is a staircase of pi R^2 (2.5 times it for a 1 mm orifice at dx 0.7 mm), and the
   pitch a = N dx^3/(pi R^2) makes up the difference; the innermost 4 lattice points need
   R > dx/sqrt(2), so a stays below 2.55 dx, inside the default buffer of 3 dx. Where the
   lattice area is the smaller, the pitch would fall below dx and the stream overlap itself;
   the pitch is then dx and the speed Q/(N dx^2), faster than the orifice's (1.2x for a
   1 mm orifice at dx 0.2 mm). The rate is exact either way. The
   velocity is uniform across the orifice (the paper's inlet): with a sheared profile the fed
   particles, held in a buffer at their column's speed, ran into released ones that the
   shear had slowed. */
#ifndef FLUIDS_CORE_SPH_INLET_H
#define FLUIDS_CORE_SPH_INLET_H

#include <algorithm>
#include <cmath>
#include <vector>

namespace fluids::sph {

class InletColumns {
 public:
  struct Column {
    double offset[3];  // lattice point of the column on the disc, relative to its centre
    double travel;     // distance the column's last particle has moved from the plane
    double volume;     // liquid carried since the column last fed: the next particle's
    bool due;          // a particle is to be fed at the next insertion
  };

  // axis need not be normalised; returns false when no column fits inside the radius
  bool build(const double axis[3], double radius, double dx, double rate) {
    const double len = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    for (int d = 0; d < 3; d++) n_[d] = axis[d] / len;
    // e1, e2: an orthonormal pair across the axis
    const double pick[3] = {std::fabs(n_[0]) < 0.9 ? 1.0 : 0.0, std::fabs(n_[0]) < 0.9 ? 0.0 : 1.0, 0.0};
    double e1[3] = {pick[1] * n_[2] - pick[2] * n_[1], pick[2] * n_[0] - pick[0] * n_[2],
                    pick[0] * n_[1] - pick[1] * n_[0]};
    const double l1 = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    for (double &e : e1) e /= l1;
    const double e2[3] = {n_[1] * e1[2] - n_[2] * e1[1], n_[2] * e1[0] - n_[0] * e1[2],
                          n_[0] * e1[1] - n_[1] * e1[0]};
    columns_.clear();
    dx_ = dx;
    pitch_ = dx;
    const int m = static_cast<int>(std::ceil(radius / dx)) + 1;
    for (int a = -m; a < m; a++)
      for (int b = -m; b < m; b++) {
        const double u = (a + 0.5) * dx, v = (b + 0.5) * dx;
        const double r2 = u * u + v * v;
        if (r2 >= radius * radius) continue;
        Column c;
        for (int d = 0; d < 3; d++) c.offset[d] = u * e1[d] + v * e2[d];
        c.due = false;
        columns_.push_back(c);
      }
    if (columns_.empty()) return false;
    const double pi = 3.14159265358979323846;
    pitch_ = std::max(dx, columns_.size() * dx * dx * dx / (pi * radius * radius));
    for (Column &c : columns_) {
      // half a pitch of head start: the fed volume is then Q t rounded to whole layers
      // (within half a layer), not Q t plus up to one
      c.travel = 0.5 * pitch_;
      c.volume = 0.5 * dx * dx * dx;  // the head start's liquid
    }
    speed_ = speed_for(rate);
    return true;
  }

  // Advance every column by one time step, each carrying its share of `rate`; returns
  // whether any particle is due. The liquid a particle carries is what its column carried
  // while the particle before it moved a pitch: the fed volume is then Q t to within
  // one partial layer whatever the speed did meanwhile (porosity at the orifice changes).
  bool advance(double dt, double rate) {
    bool any = false;
    const double share = rate / columns_.size();
    for (Column &c : columns_) {
      c.travel += speed_ * dt;
      c.volume += share * dt;
      if (c.travel >= pitch_) c.due = true;
      any = any || c.due;
    }
    return any;
  }

  // For each due column: the distance of the particle to feed from the plane (the excess
  // travel, plus `ahead`: the time step the other particles have already moved since the
  // last advance()), then the column is reset. f(column, distance).
  template <class F> int feed(double ahead_dt, F &&f) {
    int fed = 0;
    for (Column &c : columns_) {
      if (!c.due) continue;
      c.travel -= pitch_;
      c.due = false;
      f(c, c.travel + speed_ * ahead_dt);
      c.volume = 0.0;
      fed++;
    }
    return fed;
  }

  // The speed of every column (along the axis); the volumetric rate is then N dx^3 u / a.
  void set_speed(double u) { speed_ = u; }
  double speed() const { return speed_; }
  // the speed that carries `rate` of particle volume (N dx^3 u / a = rate): Q/(pi R^2)
  // unless the pitch is held at dx
  double speed_for(double rate) const { return rate * pitch_ / (columns_.size() * dx_ * dx_ * dx_); }
  // the distance a column moves between two particles it feeds (at least dx)
  double pitch() const { return pitch_; }

  const std::vector<Column> &columns() const { return columns_; }
  std::vector<Column> &columns() { return columns_; }
  const double *axis() const { return n_; }

 private:
  std::vector<Column> columns_;
  double n_[3] = {0, 0, 1};
  double dx_ = 0.0;
  double pitch_ = 0.0;
  double speed_ = 0.0;
};

}  // namespace fluids::sph

#endif
