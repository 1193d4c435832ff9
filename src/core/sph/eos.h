/* Equation of state for weakly compressible SPH with porosity (Robinson et al. 2014,
   eq. 10): P = B ((rho / (eps rho0))^gamma - 1), rho the superficial density. */
#ifndef FLUIDS_CORE_SPH_EOS_H
#define FLUIDS_CORE_SPH_EOS_H

#include <cmath>

namespace fluids::sph {

struct TaitEos {
  double rho0 = 1000.0;  // reference (intrinsic) density
  double B = 0.0;        // pressure scale; B = rho0 c0^2 / gamma
  double gamma = 7.0;

  static double B_from_sound_speed(double rho0, double c0, double gamma) {
    return rho0 * c0 * c0 / gamma;
  }
  // The paper's choice: c0 = 10 u_max, i.e. B = 100 rho0 u_max^2 / gamma.
  static double B_from_max_velocity(double rho0, double umax, double gamma) {
    return 100.0 * rho0 * umax * umax / gamma;
  }
  double sound_speed_ref() const { return std::sqrt(B * gamma / rho0); }

  inline double pressure(double rho, double eps) const {
    return B * (std::pow(rho / (eps * rho0), gamma) - 1.0);
  }
  // c^2 = dP/drho at fixed eps.
  inline double sound_speed(double rho, double eps) const {
    const double ref = eps * rho0;
    return std::sqrt(B * gamma / ref * std::pow(rho / ref, gamma - 1.0));
  }
  // Both from one power (the state update's, per atom and step): c^2 = gamma B
  // (rho/ref)^gamma / rho, the same as sound_speed() up to round-off.
  inline void pressure_and_sound_speed(double rho, double eps, double &p, double &c) const {
    const double power = std::pow(rho / (eps * rho0), gamma);
    p = B * (power - 1.0);
    c = std::sqrt(gamma * B * power / rho);
  }
  // Superficial density at which the pressure equals p (inverse of pressure()).
  inline double density_at_pressure(double p, double eps) const {
    return eps * rho0 * std::pow(1.0 + p / B, 1.0 / gamma);
  }
  // The liquid's floor under `tension no` (superficial density): eps rho0, or with the pores'
  // capillary retention the density at which the liquid stands at -p_retain (the pores' entry
  // pressure, >= 0; capped at B/2, far above any pore's: the Tait form has no density at -B).
  inline double floor_density(double eps, double p_retain) const {
    if (!(p_retain > 0.0)) return eps * rho0;
    return density_at_pressure(-std::fmin(p_retain, 0.5 * B), eps);
  }
  // Hydrostatic equilibrium under gravity g at a depth below the free surface (P = 0):
  // dP/dz = -rho g with rho(P) from this EOS integrates in closed form to
  //   (rho/rho0)^(gamma-1) = 1 + (gamma-1) rho0 g depth / (gamma B)   (eps = 1),
  // and for gamma = 1 (P = B (rho/rho0 - 1), isothermal) to rho = rho0 exp(rho0 g depth / B),
  // its limit (the power form would give rho0 at every depth: pow(1, inf)).
  inline double hydrostatic_density(double g, double depth) const {
    if (gamma == 1.0) return rho0 * std::exp(rho0 * g * depth / B);
    const double base = 1.0 + (gamma - 1.0) * rho0 * g * depth / (gamma * B);
    return rho0 * std::pow(base, 1.0 / (gamma - 1.0));
  }
};

}  // namespace fluids::sph

#endif
