/* Surface tension of the SPH liquid by pairwise cohesion forces (docs/theory.md, "Surface
   tension"): every pair of liquid particles within r_c = kappa dx exchanges the central force
       F_ab = s f(r/r_c) x_ab/r,     f(q) = (1 - q)^2 (4/7 - q),   kappa = support x hfactor,
   repulsive below q = 4/7, attractive above, zero with its first derivative at r_c. The
   profile's third moment vanishes (int_0^1 q^3 f dq = 0): in a uniform liquid the forces add
   no pressure, so the EOS pressure inside a drop is the capillary pressure itself. Its fourth
   moment gives the tension in the mean-field (Kirkwood-Buff) limit, uniform number density
   n = 1/dx^3 up to a sharp plane:
       sigma = -(pi/8) n^2 int_0^inf r^4 F(r) dr = s (pi/15680) r_c^5/dx^6,
   so s = sigma dx/(C kappa^5), C = pi/15680. Adhesion (docs/theory.md, "Contact angle of the
   cohesion"): a liquid atom and a boundary particle exchange the same profile, of the liquid
   atom's range and strength, times
       s_fw/s = (1 + cos theta)/2 x n_f/n_w,
   Young-Dupre's work of adhesion sigma (1 + cos theta) = -pi n_f n_w int r^3 U_fw dr in the same
   limit, n_f/n_w = (dx_w/dx_f)^3 the two number densities' ratio from the particles' masses
   (1 where the wall has the liquid's spacing). */
#ifndef FLUIDS_CORE_SPH_SURFACE_TENSION_H
#define FLUIDS_CORE_SPH_SURFACE_TENSION_H

#include <cmath>

namespace fluids::sph {

struct CohesionProfile {
  static constexpr double zero = 4.0 / 7.0;                // f(zero) = 0
  static constexpr double moment3 = 0.0;                   // int_0^1 q^3 f(q) dq
  static constexpr double moment4 = -1.0 / 1960.0;         // int_0^1 q^4 f(q) dq
  static constexpr double sigma_factor = -M_PI / 8.0 * moment4;  // C = pi/15680
  static double f(double q) {
    if (q >= 1.0) return 0.0;
    const double t = 1.0 - q;
    return t * t * (zero - q);
  }
};

// The resolved constants of one liquid: a pair at spacing dx (the mean of the two particles'
// cbrt(m/rho0)) has r_c = kappa dx and strength strength_per_dx x dx (x the wall factor
// against a boundary particle).
struct SurfaceTension {
  double sigma = 0.0;        // N/m; 0: none
  double cos_theta = 0.0;    // contact angle against boundary particles (90 degrees: 0)
  double kappa = 3.0;        // r_c / dx
  double strength_per_dx = 0.0;
  double wall_factor = 0.5;  // (1 + cos theta)/2, against a wall of the liquid's number density
  void resolve(double sigma_in, double cos_theta_in, double kappa_in) {
    sigma = sigma_in;
    cos_theta = cos_theta_in;
    kappa = kappa_in;
    strength_per_dx = sigma / (CohesionProfile::sigma_factor * std::pow(kappa, 5));
    wall_factor = 0.5 * (1.0 + cos_theta);
  }
  // the force on a along x_ab/r between two particles at spacing dx and distance r
  double force(double r, double dx) const { return strength_per_dx * dx * CohesionProfile::f(r / (kappa * dx)); }
  // the adhesion's force on a liquid atom of spacing dx_f from a boundary particle of spacing
  // dx_w at distance r (along x_fw/r): the liquid's own profile, scaled by the wall factor and
  // by n_f/n_w, so that the wall's work of adhesion is sigma (1 + cos theta) whatever its density
  double adhesion(double r, double dx_f, double dx_w) const {
    const double density_ratio = (dx_w * dx_w * dx_w) / (dx_f * dx_f * dx_f);
    return wall_factor * density_ratio * force(r, dx_f);
  }
};

}  // namespace fluids::sph

#endif
