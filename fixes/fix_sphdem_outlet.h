/* fix sphdem/outlet: removes the SPH fluid particles of its group that cross a plane or
   leave a region (an outlet permeable to liquid; a LIGGGHTS wall holds the grains back),
   every N steps, and counts the liquid volume that left. */
#ifdef FIX_CLASS

FixStyle(sphdem/outlet,FixSphdemOutlet)

#else

#ifndef LMP_FIX_SPHDEM_OUTLET_H
#define LMP_FIX_SPHDEM_OUTLET_H

#include "fix.h"

namespace LAMMPS_NS {

class FixSphdemFluid;

class FixSphdemOutlet : public Fix {
 public:
  FixSphdemOutlet(class LAMMPS *, int, char **);
  ~FixSphdemOutlet();
  int setmask();
  void init();
  void setup(int);
  void pre_exchange();
  void end_of_step();
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);

 private:
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;
  bool outside(const double *x) const;
  bool removable(int i) const;  // in the group and not a boundary particle

  char *fluid_id_ = nullptr;
  char *region_id_ = nullptr;
  FixSphdemFluid *fluid_ = nullptr;
  class Region *region_ = nullptr;
  bool use_plane_ = false;
  double point_[3] = {0, 0, 0}, normal_[3] = {0, 0, 0};
  double removed_ = 0.0, removed_volume_ = 0.0;
};

}  // namespace LAMMPS_NS

#include "style_args.h"
template <class... A> void LAMMPS_NS::FixSphdemOutlet::fail(const char *fmt, A... a) const {
  FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)).fail(fmt, a...);
}

#endif
#endif
