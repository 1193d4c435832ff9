/* Resolved particles on the lattice: Ladd's moving bounce-back with momentum exchange
   (Ladd 1994; Nguyen & Ladd 2002), and the covering / uncovering of nodes as particles
   move (Aidun, Lu & Ding 1998). Host-free: particles are given in lattice coordinates
   of this block (owned node (i,j,k) has its centre at (i,j,k)), in lattice units.

   A step, for the particles of this block (local and ghost copies alike):
   1. map(): mark the nodes (owned and halo) whose centres lie inside a particle; an owned
      node that becomes solid hands its momentum to the particle, one that becomes fluid
      is refilled with f_eq(rho_bar, u_b) and the particle gives that momentum;
   2. (the caller exchanges the halo, then applies the static walls)
   3. bounce(): for every link from an owned fluid node x into a particle node,
      f_ibar(x) <- f_i(x) - 6 w_i rho0 (c_i . u_b), u_b = U + Omega x (x_b - X),
      x_b = x + c_i/2, rho0 = 1, and the particle receives [2 (f_i(x) - w_i) - 6 w_i (c_i . u_b)] c_i
      (the reference pressure taken out: the w_i terms cancel on closed surfaces and keep
      the background pressure off incompletely wetted grains) and the torque (x_b - X) x dF.

   With several components each reflects on the same links with its own populations: the
   moving-surface term takes the component's local density rho_c(x) instead of rho0 = 1,
   and the reference pressure taken out is that of its reference density rho_ref,c
   (set_components). Covering hands over every component's momentum; uncovering refills
   each from the mean of its own density at the fluid neighbours (ParticleExchange keeps
   each component's mass change). For the Shan-Chen interaction the owned covered nodes
   next to fluid hold a virtual fluid (Jansen & Harting 2011): per component the mean
   density of the fluid neighbours plus a wetting shift per grain type (virtual_fluid);
   the interaction force on those nodes is the fluid's reaction on the grain
   (interaction_force), added to its force and torque.

   The exchange is linear in the grain's velocity Y = (U, Omega): G = G0 - Z Y, with
   G0 = sum (2 f_i - 2 w_i) g_i, Z = sum 6 w_i g_i g_i^T, g_i = (c_i, (x_b - X) x c_i).
   link_sums() returns G0 and Z before bounce(), for the implicit velocity update of
   light grains (Nguyen & Ladd 2002): implicit_velocity() solves for the velocity that
   bounce() should then impose. */
#ifndef FLUIDS_CORE_LB_LADD_H
#define FLUIDS_CORE_LB_LADD_H

#include <cstdint>
#include <vector>

#include "core/lb/lattice.h"
#include "core/lb/shan_chen.h"

namespace fluids::lb {

struct LbParticle {
  double x[3];      // centre, lattice coordinates of this block
  double v[3];      // velocity, lattice units
  double omega[3];  // angular velocity, lattice units
  double r;         // radius, lattice units
  long id;          // identity across steps (the atom tag): periodic images share it
  int type = 0;     // wetting class (the atom type): row of LaddCoupling's wetting table
  // A body of any shape (a moving mesh, src/core/lb/mesh_solid.h) gives the nodes it
  // covers (storage indices, owned and halo) instead of a radius: x is then the point its
  // rigid motion (v, omega) and its torque refer to, and r is not used.
  const std::vector<std::size_t> *nodes = nullptr;
  // Such a body reaching a periodic face covers halo nodes at their images: its arms
  // (x_b - x) are taken to the nearest image, period[d] the lattice's length in d (0: not
  // periodic, or a grain, whose images are particles of their own).
  double period[3] = {0.0, 0.0, 0.0};
};

// Momentum and angular momentum given to each particle this step (lattice units).
struct ParticleExchange {
  std::vector<double> force;   // 3 per particle
  std::vector<double> torque;  // 3 per particle
  // fluid mass created (+) or removed (-) by (un)covering and by the moving surfaces' term
  // of bounce() (the fluid node gets back less than it sent: with one component that
  // cancels over a closed rigid surface and not where a grain touches a wall or another
  // grain; with several, the local densities make it differ anywhere)
  double mass_change = 0.0;
  std::vector<double> component_mass_change;  // the same per component (its sum is mass_change)
};

// Per particle, 6 + 21 numbers: G0 (force, torque) and the upper triangle of Z, row by row.
constexpr int kLinkSums = 27;

// Velocity (U, Omega) that a grain has at the middle of the coming interval theta*2 when its
// hydrodynamic force follows it implicitly: (M + theta Z) Y = M Y_now + theta (G_other + G0),
// M = diag(m, m, m, I, I, I) (lattice units throughout). M + theta Z is symmetric positive
// definite (Z is a sum of g g^T), so a Cholesky solve; sums points at kLinkSums numbers.
void implicit_velocity(const double *sums, double mass, double inertia, double theta, const double y_now[6],
                       const double g_other[6], double y[6]);

// Hydrodynamic radius of a mapped sphere, R_h = R + delta (lattice spacings), calibrated
// against Sangani & Acrivos's periodic-array drag (validation/ladd.py, docs/validation.md):
// TRT with Lambda = 3/16 puts the surface at a viscosity-independent place, delta = 0.0631;
// BGK's moves with tau (quadratic through the calibration points tau = 0.7 ... 2).
inline double hydrodynamic_radius_shift(bool trt, double tau) {
  if (trt) return 0.0631;
  return (-0.00754465 * tau - 0.4436851) * tau + 0.48581454;
}

class LaddCoupling {
 public:
  // Solid flag value of particle nodes in Lattice::solid (static solids are 1), and of the
  // nodes of moving meshes, which a second coupling of their own covers and uncovers.
  // Each coupling takes only nodes that are fluid or its own: static solids stay static,
  // and a node one coupling holds is solid (static) for the other until it lets it go.
  static constexpr std::uint8_t kParticle = 2;
  static constexpr std::uint8_t kMesh = 3;
  explicit LaddCoupling(std::uint8_t flag = kParticle) : flag_(flag) {}
  std::uint8_t flag() const { return flag_; }

  // Several components: each one's reference density (lattice units) and the wetting
  // shifts, wetting[type][c] added to component c's virtual density on grains of that type
  // (types beyond the table: no shift). One component needs neither (rho_ref = 1).
  void set_components(const std::vector<double> &rho_ref, const std::vector<std::vector<double>> &wetting) {
    rho_ref_ = rho_ref;
    wetting_ = wetting;
  }
  // Virtual fluid on this block's owned covered nodes next to fluid, into fields (after the
  // rho_c halo exchange, before the psi_c one): the mean density of each component at the
  // node's fluid neighbours, plus the grain's wetting shift.
  void virtual_fluid(const Lattice &lat, const std::vector<LbParticle> &particles, const ShanChen &sc,
                     ComponentFields &fields) const;
  // The Shan-Chen force on those nodes (after the psi_c exchange): each particle's share of
  // the interaction, into ex.force and ex.torque (added).
  void interaction_force(const Lattice &lat, const std::vector<LbParticle> &particles, const ShanChen &sc,
                         const ComponentFields &fields, ParticleExchange &ex) const;
  // The same force on this step's covered nodes next to fluid, from the fields as the last
  // step left them: what the implicit velocity update counts among the grains' other forces
  // before this step's fields exist (into ex.force and ex.torque, added).
  void interaction_force_estimate(const Lattice &lat, const std::vector<LbParticle> &particles, const ShanChen &sc,
                                  const ComponentFields &fields, ParticleExchange &ex) const;

  // map() = mark() + exchange(): mark() flags the covered nodes (owned and halo) and says
  // whether an uncovered owned node has a halo neighbour, whose density the refill in
  // exchange() then needs (the caller exchanges the halo in between in that case).
  bool mark(Lattice &lat, const std::vector<LbParticle> &particles);
  void exchange(Lattice &lat, const std::vector<LbParticle> &particles, ParticleExchange &ex);
  void map(Lattice &lat, const std::vector<LbParticle> &particles, ParticleExchange &ex) {
    mark(lat, particles);
    exchange(lat, particles, ex);
  }
  void bounce(Lattice &lat, const std::vector<LbParticle> &particles, ParticleExchange &ex) const;
  // G0 and Z of every particle's links in this block (before bounce(), which the
  // velocities they give then go to): kLinkSums numbers per particle, into sums
  void link_sums(const Lattice &lat, const std::vector<LbParticle> &particles, std::vector<double> &sums) const;

  // Index of the particle covering storage node s, or -1.
  int owner(std::size_t s) const { return s < owner_.size() ? owner_[s] : -1; }
  // Identity (LbParticle::id) of the particle covering storage node s after the last
  // exchange(), or -1: what a restart must keep so that the next step's covering and
  // uncovering are those of the unbroken run.
  long covering_id(std::size_t s) const { return s < prev_id_.size() ? prev_id_[s] : -1; }
  // The state of the last exchange() back from covering_id() of every storage node (owned
  // and halo, -1 where none): the nodes are flagged flag() until the next mark().
  void restore_covering(Lattice &lat, const std::vector<double> &ids);

 private:
  // this step's covering particle (index into the particle list) and the previous
  // step's covering particle by id: lists are rebuilt, and reordered, every step
  std::uint8_t flag_;
  std::vector<int> owner_;
  std::vector<long> prev_id_;
  // covered nodes (storage index) of this and the previous step: all per-step work is on
  // these lists, never a pass over the whole lattice
  std::vector<std::size_t> covered_, covered_prev_;
  std::vector<std::vector<std::size_t>> nodes_of_;  // per particle, its covered nodes

  // a link from fluid node x (storage index) into covered node s along direction q, and
  // x_b - X, its midpoint relative to the particle's centre
  struct Link {
    std::size_t x, s;
    int q;
    double r[3];
  };
  void collect_links(const Lattice &lat, const LbParticle &P, std::size_t p, std::vector<Link> &links) const;
  void bounce_components(Lattice &lat, const std::vector<LbParticle> &particles, ParticleExchange &ex) const;
  // owned covered nodes with at least one fluid neighbour, with their particle
  void wetted_nodes(const Lattice &lat, std::size_t particles, std::vector<std::pair<std::size_t, int>> &out) const;
  void add_interaction(const Lattice &lat, const std::vector<LbParticle> &particles, const ShanChen &sc,
                       const ComponentFields &fields, const std::vector<std::pair<std::size_t, int>> &nodes,
                       ParticleExchange &ex) const;
  struct SurfaceNode {
    std::size_t s;
    int i, j, k;
    bool interior;  // all neighbours owned
  };
  mutable std::vector<Link> links_;  // scratch: one particle's links at a time
  mutable std::vector<SurfaceNode> surface_;
  std::vector<double> rho_ref_{1.0};
  std::vector<std::vector<double>> wetting_;
  // owned covered nodes holding a virtual fluid this step, with their particle
  mutable std::vector<std::pair<std::size_t, int>> wetted_;
};

}  // namespace fluids::lb

#endif
