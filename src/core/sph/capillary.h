/* Sub-grid capillarity of a bed whose pores are finer than the liquid's SPH spacing: the
   wetting energy of the liquid in the pores, a sub-model of the grain coupling
   (docs/theory.md, "Capillary suction of the pores").

   Young's law gives a wetted surface the energy gamma_SL - gamma_SV = -sigma cos(theta) per
   area. Liquid filling the pores at saturation s wets the share s of the grains' surface
   (the closure of the volume average), so a liquid volume v at porosity eps wets v S_v/eps,
   S_v = 6 (1 - eps)/d the grains' surface per volume, and
       E = -sum_b v_b p_c(eps_b),   p_c(eps) = sigma cos(theta) S_v(eps) / eps,
   over the liquid atoms b (v_b = m_b/rho0), with eps_b = 1 - sum_j V_j W_bj(h_c) the
   coupling's porosity. The force -dE/dx_b = sum_j c_j (v_b/eps_b^2) grad_b W_bj,
   c_j = sigma cos(theta) A_j (A_j = pi d_j^2), is pairwise between each liquid atom and each
   grain (grain j feels the opposite): momentum is exchanged exactly. Per volume of liquid it
   is grad p_c: the liquid's pressure in a bed of porosity eps stands p_c above that of clear
   liquid in contact with it, which is what the menisci of a saturation front take from the
   liquid, in SPH's free-surface gauge (P = 0 at the liquid's boundary). For grains of one
   size this E is exact; with mixed sizes each grain acts with its own surface.

   The grains' free-surface interface (`interface yes`, docs/theory.md "A grain at the liquid's
   free surface"): a grain of diameter d at a sharp liquid-gas interface, immersed to the share
   phi of its height, wets the cap 4 pi R^2 phi and takes the disc pi R^2 4 phi (1 - phi) out of
   the liquid-gas interface, so its energy is
       E(phi) = -sigma cos(theta) A phi - sigma A phi (1 - phi),   A = pi d^2,
   least at phi* = (1 + cos(theta))/2. The wetting part is the one above (for an isolated grain
   E = -sigma cos(theta) A sum_b v_b W_bj/eps_b); the interface part is interface_energy below,
   with phi the liquid's share of the grain's coupling kernel. */
#ifndef FLUIDS_CORE_SPH_CAPILLARY_H
#define FLUIDS_CORE_SPH_CAPILLARY_H

#include <cmath>
#include <vector>

#include "core/sph/kernels.h"

namespace fluids::sph {

struct CapillaryOptions {
  bool on = false;
  double sigma = 0.0;        // surface tension of the liquid against the (unmodelled) gas, N/m
  double angle = 0.0;        // contact angle on the grains, degrees (0: fully wetting)
  // per atom type (index 1..ntypes), degrees: the grains' angles by their type, in place of
  // `angle` where not empty (LIGGGHTS's fix property/global contactAngle peratomtype)
  std::vector<double> type_angle;
  // the grains' liquid-gas interface energy at the liquid's free surface (off by default)
  bool interface = false;
  double cos_angle() const { return std::cos(angle * kPi / 180.0); }
  double cos_angle(int type) const {
    return type_angle.empty() ? cos_angle() : std::cos(type_angle[type] * kPi / 180.0);
  }
};

// The interface part of a grain's energy at the liquid's free surface, -sigma A phi (1 - phi)
// (A = pi d^2, the liquid-gas area pi R^2 4 phi (1 - phi) that the grain removes), and its
// derivative in phi.
inline double interface_energy(double sigma, double area, double phi) { return -sigma * area * phi * (1.0 - phi); }
inline double interface_slope(double sigma, double area, double phi) { return -sigma * area * (1.0 - 2.0 * phi); }

// Weight of the interface part for a grain with the porosity eps_others that the other grains
// make in its kernel (its own volume left out): 1 for a grain alone at a free surface, falling
// linearly to 0 at the porosity floor epsmin (a packed bed). In a bed the liquid's resolved
// edge is a saturation front whose menisci span the pores; their energy is the pores'
// capillary pressure already (the wetting energy above, with the menisci's area unchanged as
// the front moves), and a per-grain interface term there would count them twice.
inline double interface_weight(double eps_others, double epsmin) {
  const double w = (eps_others - epsmin) / (1.0 - epsmin);
  return w < 0.0 ? 0.0 : (w > 1.0 ? 1.0 : w);
}

// The grains' surface per volume of a bed of equal spheres of diameter d at porosity eps.
inline double specific_surface(double eps, double d) { return 6.0 * (1.0 - eps) / d; }

// The capillary pressure of the bed, sigma cos(theta) S_v / eps: the wetted surface per
// pore volume times sigma cos(theta) (2 sigma cos(theta) / R in a tube of radius R).
inline double capillary_pressure(double sigma_cos, double eps, double d) {
  return sigma_cos * specific_surface(eps, d) / eps;
}

}  // namespace fluids::sph

#endif
