/* Stable time step of SPH-DEM (Robinson et al. 2014; Monaghan 1992; Morris 1997):
   the minimum of the Courant, viscous, body-acceleration and drag-relaxation limits.
   The DEM contact limit belongs to LIGGGHTS (its own Rayleigh/Hertz checks). */
#ifndef FLUIDS_CORE_SPH_TIMESTEP_H
#define FLUIDS_CORE_SPH_TIMESTEP_H

#include <algorithm>
#include <cmath>
#include <limits>

namespace fluids::sph {

struct StepLimits {
  double courant = std::numeric_limits<double>::infinity();   // 0.6 h / v_sig
  double viscous = std::numeric_limits<double>::infinity();   // 0.125 h^2 / nu
  double accel = std::numeric_limits<double>::infinity();     // 0.25 sqrt(h / |a|)
  double drag = std::numeric_limits<double>::infinity();      // t_d / 5
  // 1 / (beta (1/m_p + (1 - eps)/(eps rho_f V_p))): the explicit drag exchange between a
  // grain and the liquid around it (their relative velocity relaxes at that rate; the
  // half-step slip extrapolation is stable below 1 of it)
  double coupled_drag = std::numeric_limits<double>::infinity();
  // 0.25 sqrt(rho h^3/(2 pi sigma)): a capillary wave of the kernel's length crossed explicitly
  // (Brackbill et al. 1992; the 0.25 of Adami, Hu & Adams 2010); with surface tension only
  double capillary = std::numeric_limits<double>::infinity();

  double min() const { return std::min({courant, viscous, accel, drag, coupled_drag, capillary}); }
  // Name of the limit that binds.
  const char *binding() const {
    const double m = min();
    if (m == courant) return "Courant (0.6 h/v_sig)";
    if (m == viscous) return "viscous (0.125 h^2/nu)";
    if (m == accel) return "acceleration (0.25 sqrt(h/|a|))";
    if (m == drag) return "drag relaxation (t_d/5)";
    if (m == capillary) return "capillary (0.25 sqrt(rho h^3/(2 pi sigma)))";
    return "coupled drag (1/(beta (1/m_p + (1-eps)/(eps rho_f V_p))), the grains' drag at their porosity)";
  }
};

inline double courant_limit(double h, double vsig) { return 0.6 * h / vsig; }
inline double viscous_limit(double h, double nu) { return nu > 0 ? 0.125 * h * h / nu : std::numeric_limits<double>::infinity(); }
inline double accel_limit(double h, double a) { return a > 0 ? 0.25 * std::sqrt(h / a) : std::numeric_limits<double>::infinity(); }
inline double capillary_limit(double h, double rho, double sigma) {
  return sigma > 0 ? 0.25 * std::sqrt(rho * h * h * h / (2.0 * M_PI * sigma)) : std::numeric_limits<double>::infinity();
}
// Stokes relaxation time of a grain: t_d = rho_p d^2 / (18 mu).
inline double drag_relaxation_time(double rho_p, double d, double mu) { return rho_p * d * d / (18.0 * mu); }

}  // namespace fluids::sph

#endif
