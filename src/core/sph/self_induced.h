/* The self-induced slip of an isolated grain under two-way coupling (docs/theory.md,
   "The grain's own reaction"). The reaction F, spread over the coupling kernel W(h_c), drives
   the fluid that the grain then reads back through the same kernel: the slip it feels is low
   by the fluid's response to its own force. Two regimes, set by the kernel's viscous time
   h_c^2/nu against the time t the force has acted:
   - t << h_c^2/nu (inertial): u_self = (2/3) F t integral(W^2)/rho_f, which over a grain's
     relaxation t ~ t_d = rho_p d^2/(18 mu) is, relative to the Stokes slip F/(3 pi mu d),
     of order (rho_p/rho_f)(d/h_c)^3: small in water (rho_p/rho_f = 2.5);
   - t >> h_c^2/nu (viscous): the steady regularised Stokeslet, u_self = F <1/r>_WW/(6 pi mu),
     <1/r>_WW = 1.075/h_c for the Wendland kernel (less the periodic images' share,
     Hasimoto's 2.84/L): relative error ~0.5 d/h_c (unbounded) whatever the fluid. A gas
     (rho_p/rho_f ~ 2000) is there for any h_c one can afford: nu t_d/h_c^2 =
     (rho_p/rho_f)(d/h_c)^2/18.
   One curve through both, fitted to the measured isolated-grain errors at 10 t_d (water:
   h_c = 2, 3, 5, 6 d; air: 6 d; Stokes drag, 4 mm periodic column):
     e(t) = 0.23 (d/h_c) (1 - exp(-nu t/(0.39 h_c^2))).
   With Di Felice drag the terminal velocity is lower and the same u_self a larger share.
   The rule reads the fluid where the reaction acted. A grain crossing its kernel faster than
   viscosity spreads the reaction (u_t h_c/nu >> 1, a gas) reads back less: in air at
   h_c = 6 d, 2.7% measured in a 6 mm periodic column, 0.75% derived unbounded in z
   (validation/self_induced.py, docs/theory.md "The grain moves on"); so the warning built
   on this rule errs on the safe side there. */
#ifndef FLUIDS_CORE_SPH_SELF_INDUCED_H
#define FLUIDS_CORE_SPH_SELF_INDUCED_H

#include <cmath>

namespace fluids::sph {

// Relative velocity error of an isolated grain of diameter d after its drag acted for t, in
// a fluid of kinematic viscosity nu, coupled two-way over the width hc.
inline double self_induced_error(double d, double hc, double nu, double t) {
  return 0.23 * d / hc * (1.0 - std::exp(-nu * t / (0.39 * hc * hc)));
}

// The coupling width at which that error falls to `target` (the error falls with hc:
// bisection in log hc between hc_from and 1e4 d; hc_from when it already meets it).
inline double coupling_width_for(double d, double hc_from, double nu, double t, double target) {
  if (self_induced_error(d, hc_from, nu, t) <= target) return hc_from;
  double lo = hc_from, hi = 1e4 * d;
  for (int k = 0; k < 100; k++) {
    const double mid = std::sqrt(lo * hi);
    if (self_induced_error(d, mid, nu, t) > target) lo = mid;
    else hi = mid;
  }
  return hi;
}

}  // namespace fluids::sph

#endif
