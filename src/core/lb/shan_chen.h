/* Several fluid components on one lattice, coupled by the Shan-Chen interaction
   (Shan & Chen 1993; Shan & Doolen 1995), in its multicomponent form:

     F_c(x) = -psi_c(x) sum_c' G_cc' sum_i w_i psi_c'(x + c_i) c_i  (+ rho_c a, a body force),

   psi = rho0 (1 - exp(-rho/rho0)) with rho0 = 1 lattice unit, or psi = rho.
   The force is applied with Guo's source term per component around one common velocity,
     u = sum_c w_c (j_c + F_c / 2) / sum_c w_c rho_c,   j_c = sum_i f_c,i c_i,
   each component relaxing towards f_eq(rho_c, u) at its own rate. w_c is the rate at which
   the operator relaxes component c's momentum (BGK: 1/tau_c; TRT: its odd rate;
   regularized: 1), which makes the collision conserve the total momentum exactly (it
   gains sum_c F_c) for any set of relaxation times; with equal times u is the barycentric
   velocity. The fluid's
   velocity is u_phys = sum_c (j_c + F_c / 2) / sum_c rho_c. docs/theory.md says why this
   and not Shan and Chen's shifted equilibrium velocity.

   The step is staged, since a node's force needs its neighbours' potentials of this step:
   1. pulled_densities(): rho_c and psi_c of the populations each owned node will collide
      (pulled across the links, after the walls' bounce-back filled the solid slots);
   2. the caller exchanges the rho_c halos; virtual_densities() gives the solid nodes next to
      fluid (walls, obstacles) the mean density of their fluid neighbours, per component
      (a neutral wall: contact angle 90 degrees), and their psi; the caller exchanges the
      psi_c halos, wall layers included (HaloExchange::exchange_field);
   3. stream_collide_components(): per x-row, the moments of every component, the
      forces, the common velocity, then every component's collision, written to f_next
      (in place: into the slots the node read, lattice.h).
   A single-component lattice never enters here (stream_collide.h keeps its fused step).

   Stage 1 looked ahead: the densities a node pulls in step n+1 are sums of what the
   collision of step n has just written, and between the two nothing changes the
   populations of owned fluid nodes except where grains cover and uncover nodes (the halo
   exchange and bounce-back write halo and solid slots only). So stage 3 also sums the next step's densities of every node whose 18 pull sources are owned fluid
   nodes, into a second ComponentFields, while the rows it reads are in L1: a node's
   populations come from three planes (c_z = +1, 0, -1), and as soon as three consecutive
   rows of a plane are written, the middle row of the planes above, here and below gets
   that plane's share; the plane below's row is then complete and gets its psi. The next
   step takes those fields over and pulls only the nodes of find_pull_mask() itself: the
   solid ones, those next to a solid node and those next to the halo; with grains, those
   next to a solid node before or after the grains' covering moved (a node they covered or
   uncovered, and every node that pulls from one, is next to a grain in one of the two). Every stage 1 sums
   a node's 19 values in that one order (plane by plane), so a node's density has the same
   bits whether it was looked ahead or pulled, on any decomposition. Across x with one rank
   along a periodic x the halo is a copy of the other end of the row, which stage 3 makes
   itself as it goes, so that there the row ends are looked ahead too (the exchange then
   copies the same values). This takes stage 1 off the populations' memory traffic: the
   step reads each population once and writes it once. */
#ifndef FLUIDS_CORE_LB_SHAN_CHEN_H
#define FLUIDS_CORE_LB_SHAN_CHEN_H

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/lb/collision.h"
#include "core/lb/lattice.h"

namespace fluids::lb {

enum class PsiKind { Exponential, Density };

// exp(-x) for x >= 0 (larger x than 708 give exp(-708), 3e-308), within 1 ulp of std::exp:
// written out (range reduction by ln 2, a degree-13 Taylor polynomial on |r| <= ln2/2, whose
// truncation is 4e-18, and the power of two built in the exponent bits) so that a loop over
// a row of nodes vectorises, where std::exp is a scalar library call (it was 6% of a
// two-component step). Every psi of a run comes from here, vector body or scalar tail alike,
// so results do not depend on where a row starts or ends (the decomposition).
inline double exp_negative(double x) {
  const double y = x < 708.0 ? -x : -708.0;
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  constexpr double kInvLn2 = 1.4426950408889634, kLn2Hi = 0.6931471803691238, kLn2Lo = 1.9082149292705877e-10;
  const double t = y * kInvLn2 + kShift;
  const double n = t - kShift;
  const double r = (y - n * kLn2Hi) - n * kLn2Lo;
  double p = 1.0 / 6227020800.0;  // 1/13!
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  // t's low mantissa bits hold n; 2^n is n + 1023 in the exponent field
  std::int64_t bits;
  __builtin_memcpy(&bits, &t, sizeof bits);
  const std::int64_t scale_bits = (bits - 0x4338000000000000LL + 1023) << 52;
  double scale;
  __builtin_memcpy(&scale, &scale_bits, sizeof scale);
  return p * scale;
}

struct ShanChen {
  int components = 0;
  std::vector<double> G;  // components x components, symmetric, row-major (lattice units)
  PsiKind psi_kind = PsiKind::Exponential;
  double g(int a, int b) const { return G[static_cast<std::size_t>(a) * components + b]; }
  double psi(double rho) const { return psi_kind == PsiKind::Exponential ? 1.0 - exp_negative(rho) : rho; }
  // psi of n densities (rho and out may be the same row), vectorised
  void psi_row(const double *rho, int n, double *out) const;
};

// Per-node fields of the staged step, one vector per component over the storage nodes
// (halo included): the pulled density and the Shan-Chen potential.
struct ComponentFields {
  std::vector<std::vector<double>> rho, psi;
  void resize(int components, std::size_t nodes) {
    rho.assign(components, std::vector<double>(nodes, 0.0));
    psi.assign(components, std::vector<double>(nodes, 0.0));
  }
};

// Solid nodes whose virtual density the step fills: every solid node next to a fluid node,
// owned or in the halo layer of a wall face (a box face that is not periodic: no other rank
// holds it), each with its fluid neighbours (storage indices, within this block's storage).
struct SurfaceNodes {
  std::vector<std::size_t> node;
  std::vector<std::size_t> first;      // neighbours of node[m]: nb[first[m] .. first[m+1])
  std::vector<std::size_t> neighbour;
};
// has_wall_left/right[d]: the block's low/high side along d is a wall face
SurfaceNodes find_surface_nodes(const Lattice &lat, const bool has_wall_left[3], const bool has_wall_right[3]);

// Stage 1 (owned nodes; solid ones get 0).
void pulled_densities(const Lattice &lat, const ShanChen &sc, ComponentFields &fields);
// Nodes begin .. end-1 of the row at storage index base (the index of its node 0).
struct PullSpan {
  std::size_t base;
  int begin, end;
};
// The owned nodes whose stage 1 the look-ahead leaves to the step itself, from the solid
// flags, as a flag per storage node (1: pulled by the step). wrap_x: one rank along a
// periodic x, whose halo exchange copies each end of a row to the other's halo. Then the
// spans of the nodes flagged in mask or in also (grains: the nodes next to their surface
// before and after they moved).
void find_pull_mask(const Lattice &lat, bool wrap_x, std::vector<std::uint8_t> &mask);
std::vector<PullSpan> pull_spans(const Lattice &lat, const std::vector<std::uint8_t> &mask,
                                 const std::vector<std::uint8_t> *also);
// Stage 1 of those nodes only: the look-ahead fields hold the others.
void pulled_densities(const Lattice &lat, const ShanChen &sc, ComponentFields &fields,
                      const std::vector<PullSpan> &spans);
// Stage 2: after the rho_c halo exchange.
void virtual_densities(const SurfaceNodes &surface, const ShanChen &sc, ComponentFields &fields);
// Stage 3: after the psi_c halo exchange. params[c]: component c's rates and the body
// acceleration (the same for every component). Op: Bgk, Trt or Regularized. With ahead,
// also the next step's stage 1 of the nodes that find_pull_mask(lat, wrap_x) leaves out,
// into ahead (sized as fields; its other nodes' values are meaningless).
template <class Op>
void stream_collide_components(Lattice &lat, const std::vector<CollisionParams> &params, const ShanChen &sc,
                               const ComponentFields &fields, ComponentFields *ahead = nullptr,
                               bool wrap_x = false);

// Physical moments of owned fluid node s: each component's density and the common velocity
// (half of every component's force taken out: the mean of before and after the collision).
// The force is the one of the step that produced the populations: from fields as stage 2
// left them (so call it after a step's psi exchange, or with fields of the current state).
void component_moments(const Lattice &lat, std::size_t s, const std::vector<CollisionParams> &params,
                       const ShanChen &sc, const ComponentFields &fields, double *rho, double *u);

// Each component's density near point p, in this block's node coordinates (node (i,j,k) at
// p = (i,j,k)), as stages 1-2 of the last step left it: the mean over those of the eight
// storage nodes around p (clamped into the storage, halo included) that hold fluid, a total
// density above zero: fluid nodes, and the solid ones the virtual fluid fills next to fluid.
// False where none does (inside a solid). For properties of the fluid in a gap narrower
// than a node, such as its viscosity for the lubrication correction.
bool local_composition(const Lattice &lat, const ComponentFields &fields, const double p[3], double *rho);

// The Shan-Chen force density on component c at storage node s, from the psi fields.
void shan_chen_force(const Lattice &lat, std::size_t s, int c, const ShanChen &sc, const ComponentFields &fields,
                     double *F);

}  // namespace fluids::lb

#endif
