/* pair_style lbm/lubricate: the lubrication correction between resolved grains (and
   between grains and the lattice walls) below the lattice resolution, as a sub-style of
   pair_style hybrid/overlay beside gran. The force law is src/core/lb/lubrication.h; the
   viscosity and the lattice spacing come from the fix lbm/fluid named in the style; with
   several fluid components, the viscosity of the mixture found where the gap is. */
#ifdef PAIR_CLASS

PairStyle(lbm/lubricate,PairLbmLubricate)

#else

#ifndef LMP_PAIR_LBM_LUBRICATE_H
#define LMP_PAIR_LBM_LUBRICATE_H

#include <string>
#include <vector>

#include "pair.h"
#include "core/lb/lubrication.h"

namespace LAMMPS_NS {

class FixLbmFluid;

class PairLbmLubricate : public Pair {
 public:
  PairLbmLubricate(class LAMMPS *);
  ~PairLbmLubricate();
  void compute(int, int);
  void settings(int, char **);
  void coeff(int, char **);
  void init_style();
  double init_one(int, int);

 private:
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;
  void allocate();
  void wall_forces();
  // the dynamic viscosity in the gap of width h in front of sphere 1 (centre x1, radius a1)
  // along n: params_.mu with one component; with several, their mixture where the gap is
  double gap_viscosity(const double x1[3], const double n[3], double a1, double h);

  std::string fluid_id_;
  FixLbmFluid *fluid_ = nullptr;
  double hn_ = 1.2, ht_ = 0.5, hmin_ = 0.01;  // in lattice spacings
  double delta_ = 0.0;  // hydrodynamic radius minus input radius, lattice spacings
  bool delta_user_ = false;
  fluids::lb::LubricationParams params_;
  // with several components: rho_ref nu_c per unit lattice density of component c, so that
  // a node's dynamic viscosity is sum_c rho_c mu_unit_c; and a row for its densities
  std::vector<double> mu_unit_, rho_c_;
  double maxrad_ = 0.0;
  double shift_ = 0.0;  // delta in script units
};

}  // namespace LAMMPS_NS

#include "style_args.h"
template <class... A> void LAMMPS_NS::PairLbmLubricate::fail(const char *fmt, A... a) const {
  FluidsBundle::StyleArgs(lmp, "Pair lbm/lubricate").fail(fmt, a...);
}

#endif
#endif
