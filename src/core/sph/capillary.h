/* Sub-grid capillarity of a bed whose pores are finer than the liquid's SPH spacing: the
   grains' wetting energy as a sub-model of the grain coupling (docs/theory.md, "Capillary
   suction of the pores").

   Each grain j wets the share s_j of its surface A_j = pi d_j^2 that the liquid fills of the
   pore room in its coupling kernel, s_j = S_j / (1 - S_wall,j) with the Shepard sum
   S_j = sum_b V_b W_jb(h_c) of the liquid and S_wall,j that of the walls (the saturation: the
   liquid's volume over the pore volume near the grain). Young's law gives the energy of a
   wetted surface as gamma_SL - gamma_SV = -sigma cos(theta) per area, so
       E = -sigma cos(theta) sum_j A_j s_j,
   and the liquid atom b feels -dE/dx_b = c_j V_b grad_b W_jb from each grain j, with
   c_j = sigma cos(theta) A_j / (1 - S_wall,j); grain j feels the opposite. Pairwise and
   central: momentum and angular momentum are exchanged exactly. In the continuum it is
   sigma cos(theta) grad S_v per volume of liquid region (S_v the grains' surface per volume),
   which across the edge of a bed of porosity eps adds the capillary pressure
   p_c = sigma cos(theta) S_v / eps to the liquid's pressure inside: the pressure the menisci
   of a saturation front take from the liquid, carried in SPH's free-surface gauge. */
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

// c_j of grain j (radius r): sigma cos(theta) A_j per unit of the grain's saturation,
// A_j = 4 pi r^2, over the pore room of its kernel 1 - S_wall (boundary particles fill the
// rest); 0 for a kernel that is all wall.
inline double wetting_coefficient(double sigma_cos, double radius, double S_wall) {
  const double room = 1.0 - S_wall;
  if (room <= 1e-12) return 0.0;
  return sigma_cos * 4.0 * kPi * radius * radius / room;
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
