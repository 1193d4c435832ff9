/* The fused pull stream-collide step and the bounce-back fill that precedes it.

   Populations in Lattice::f are post-collision values. One step:
   1. bounce_back(): for every link from a fluid node x into a solid node s = x + c_i,
      write into s's slot for the opposite direction the value x will pull back:
      f_ibar(s) = f_i(x) - 6 w_i rho(x) (c_i . u_wall)   (halfway bounce-back, Ladd 1994);
   2. stream_collide(): every owned node pulls f_q(x - c_q), collides, writes f_next
      (lattice.h: in place, into the slots it read; or the other buffer); solid nodes write
      zeros (their slots are refilled by step 1 before being read);
   3. the caller swaps; the next step exchanges the halo before step 1. */
#ifndef FLUIDS_CORE_LB_STREAM_COLLIDE_H
#define FLUIDS_CORE_LB_STREAM_COLLIDE_H

#include <cstddef>
#include <vector>

#include "core/lb/collision.h"
#include "core/lb/forcing.h"
#include "core/lb/lattice.h"

namespace fluids::lb {

struct BoundaryLink {
  std::size_t src;   // fluid node x (storage index)
  std::size_t dst;   // solid node x + c_i
  int q;             // direction i, pointing into the solid
  double uw_dot_c;   // c_i . u_wall (0 for a resting wall)
};

// All fluid-to-solid links of the owned nodes, from the solid flags (halo included).
std::vector<BoundaryLink> find_boundary_links(const Lattice &lat,
                                              const std::vector<double> *wall_velocity = nullptr);

void bounce_back(Lattice &lat, const std::vector<BoundaryLink> &links);

// One fused pull stream-collide step of component 0 (a single-fluid lattice), with the
// forcing sub-model Force: NoForce or ConstantForce (forcing.h).
template <class Op, class Force> void stream_collide(Lattice &lat, const CollisionParams &p);

// Moments of one owned node from the current populations (physical velocity, half-force
// corrected): rho, u[3].
void node_moments(const Lattice &lat, std::size_t idx, const CollisionParams &p, double &rho, double *u);

}  // namespace fluids::lb

#endif
