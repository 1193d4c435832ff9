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
      forces, the common velocity, then every component's collision, written to f_next.
   A single-component lattice never enters here (stream_collide.h keeps its fused step). */
#ifndef FLUIDS_CORE_LB_SHAN_CHEN_H
#define FLUIDS_CORE_LB_SHAN_CHEN_H

#include <cmath>
#include <cstddef>
#include <vector>

#include "core/lb/collision.h"
#include "core/lb/lattice.h"

namespace fluids::lb {

enum class PsiKind { Exponential, Density };

struct ShanChen {
  int components = 0;
  std::vector<double> G;  // components x components, symmetric, row-major (lattice units)
  PsiKind psi_kind = PsiKind::Exponential;
  double g(int a, int b) const { return G[static_cast<std::size_t>(a) * components + b]; }
  double psi(double rho) const { return psi_kind == PsiKind::Exponential ? 1.0 - std::exp(-rho) : rho; }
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
// Stage 2: after the rho_c halo exchange.
void virtual_densities(const SurfaceNodes &surface, const ShanChen &sc, ComponentFields &fields);
// Stage 3: after the psi_c halo exchange. params[c]: component c's rates and the body
// acceleration (the same for every component). Op: Bgk, Trt or Regularized.
template <class Op>
void stream_collide_components(Lattice &lat, const std::vector<CollisionParams> &params, const ShanChen &sc,
                               const ComponentFields &fields);

// Physical moments of owned fluid node s: each component's density and the common velocity
// (half of every component's force taken out: the mean of before and after the collision).
// The force is the one of the step that produced the populations: from fields as stage 2
// left them (so call it after a step's psi exchange, or with fields of the current state).
void component_moments(const Lattice &lat, std::size_t s, const std::vector<CollisionParams> &params,
                       const ShanChen &sc, const ComponentFields &fields, double *rho, double *u);

// The Shan-Chen force density on component c at storage node s, from the psi fields.
void shan_chen_force(const Lattice &lat, std::size_t s, int c, const ShanChen &sc, const ComponentFields &fields,
                     double *F);

}  // namespace fluids::lb

#endif
