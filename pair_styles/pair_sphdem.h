/* pair_style sphdem: fluid-fluid SPH of the SPH-DEM method (Robinson, Ramaioli &
   Luding 2014): continuity equation and momentum equation with variable-h (Omega)
   terms, laminar (Morris 1997), stress (Monaghan & Gingold 1983) or artificial (Monaghan 1992) viscosity, and the pressure
   gradient in the symmetric sum form or the corrected difference form (full kernels; see
   core/sph/pressure_gradient.h), and optionally surface tension by pairwise cohesion with a
   contact angle against boundary particles (core/sph/surface_tension.h), or by a continuum surface force at the free surface (core/sph/csf.h). The sums are the fluid model's (core/sph/model.h), held by
   fix sphdem/fluid; this style chooses the kernel, viscosity and pressure forms by keyword
   (the model resolves them once, in init_style()), and hands the model LIGGGHTS's
   neighbour list and the fluid fix's fluid-boundary pairs. */
#ifdef PAIR_CLASS

PairStyle(sphdem,PairSphdem)

#else

#ifndef LMP_PAIR_SPHDEM_H
#define LMP_PAIR_SPHDEM_H

#include "pair.h"
#include "core/sph/model.h"

namespace LAMMPS_NS {

class FixSphdemFluid;

class PairSphdem : public Pair {
 public:
  PairSphdem(class LAMMPS *);
  ~PairSphdem();
  void compute(int, int);
  void settings(int, char **);
  void coeff(int, char **);
  void init_style();
  double init_one(int, int);

 private:
  void allocate();
  void check_membership();
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;
  void check_hybrid_coeffs();

  // the sums' forms, from the keywords; the model resolves them
  fluids::sph::KernelKind kernel_ = fluids::sph::KernelKind::Wendland;
  fluids::sph::Viscosity viscosity_ = fluids::sph::Viscosity::Laminar;
  double alpha_ = 0.0;  // artificial viscosity coefficient
  double diffusion_ = 0.0;  // pressure diffusion delta (difference form), 0: off
  fluids::sph::PressureForm pressure_ = fluids::sph::PressureForm::Sum;
  double sigma_ = 0.0;           // surface tension, N/m (0: none)
  double contact_angle_ = 90.0;  // degrees, against the boundary particles
  bool contact_angle_given_ = false;
  // the boundary particles' density: 'liquid' (default with a contact angle) or 'continuity'
  fluids::sph::WallDensity wall_density_ = fluids::sph::WallDensity::Continuity;
  bool wall_density_given_ = false;
  // how the boundary particles push the liquid: their pairs' pressure, or a face (wall_force face)
  fluids::sph::WallForce wall_force_ = fluids::sph::WallForce::Particles;
  bool laplace_bound_ = false;  // surface_pressure laplace
  fluids::sph::TensionModel tension_model_ = fluids::sph::TensionModel::Csf;
  void check_surface_tension();
  FixSphdemFluid *fluid_ = nullptr;
  bool membership_checked_ = false;
  bigint membership_natoms_ = -1;  // atom->natoms at the last check
  // LIGGGHTS's list builds as the model's frame sees them (PairLists::build): counted at
  // each evaluation that finds a build it has not seen (ago 0, or another lastcall)
  long long list_builds_ = 0;
  bigint seen_lastcall_ = -1;
};

}  // namespace LAMMPS_NS

#include "style_args.h"
template <class... A> void LAMMPS_NS::PairSphdem::fail(const char *fmt, A... a) const {
  FluidsBundle::StyleArgs(lmp, "Pair sphdem").fail(fmt, a...);
}

#endif
#endif
