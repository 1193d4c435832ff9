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
   size this E is exact; with mixed sizes each grain acts with its own surface. */
#ifndef FLUIDS_CORE_SPH_CAPILLARY_H
#define FLUIDS_CORE_SPH_CAPILLARY_H

#include <cmath>

#include "core/sph/kernels.h"

namespace fluids::sph {

struct CapillaryOptions {
  bool on = false;
  double sigma = 0.0;        // surface tension of the liquid against the (unmodelled) gas, N/m
  double angle = 0.0;        // contact angle on the grains, degrees (0: fully wetting)
  double cos_angle() const { return std::cos(angle * kPi / 180.0); }
};

// The grains' surface per volume of a bed of equal spheres of diameter d at porosity eps.
inline double specific_surface(double eps, double d) { return 6.0 * (1.0 - eps) / d; }

// The capillary pressure of the bed, sigma cos(theta) S_v / eps: the wetted surface per
// pore volume times sigma cos(theta) (2 sigma cos(theta) / R in a tube of radius R).
inline double capillary_pressure(double sigma_cos, double eps, double d) {
  return sigma_cos * specific_surface(eps, d) / eps;
}

}  // namespace fluids::sph

#endif
