/* fix sphdem/inlet: feeds SPH fluid particles into the domain through a circular orifice
   at a volumetric rate (m3/s or ml/min) with a uniform velocity, as a lattice of the
   particle spacing that never overlaps itself (src/core/sph/inlet.h).
   New particles stay in a buffer at the inflow speed for a few spacings past the
   orifice plane (they fill the kernel of the fluid beyond like a moving wall), then are
   free fluid. Each rank feeds the columns whose points lie in its subdomain. */
#ifdef FIX_CLASS

FixStyle(sphdem/inlet,FixSphdemInlet)

#else

#ifndef LMP_FIX_SPHDEM_INLET_H
#define LMP_FIX_SPHDEM_INLET_H

#include "fix.h"
#include "core/sph/inlet.h"

namespace LAMMPS_NS {

class FixSphdemFluid;

class FixSphdemInlet : public Fix {
 public:
  FixSphdemInlet(class LAMMPS *, int, char **);
  ~FixSphdemInlet();
  int setmask();
  void init();
  void setup(int);
  void pre_exchange();
  void post_force(int);
  void end_of_step();
  double compute_vector(int);
  double compute_scalar();
  void write_restart(FILE *);
  void restart(char *);

 private:
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;
  void hold_buffer();

  char *fluid_id_ = nullptr;
  FixSphdemFluid *fluid_ = nullptr;
  fluids::sph::InletColumns columns_;
  double center_[3] = {0, 0, 0}, axis_[3] = {0, 0, 0};
  double radius_ = 0.0, rate_ = 0.0, dx_ = 0.0, buffer_ = 0.0;
  int type_ = 0;
  int buffer_group_ = -1, buffer_bit_ = 0;
  double fed_ = 0.0;         // particles fed so far (all ranks)
  double fed_volume_ = 0.0;  // their volume at the reference density, m3
  bool due_ = false;
  double eps_in_ = 1.0;      // porosity at the orifice (the buffer's mean)
  bool sweep_ = true;        // liquid back in the buffer's cylinder joins the buffer
  // the inflow speed over the sound speed above which init() warns (once per fix)
  static constexpr double kInflowMachWarn = 0.2;
  bool warned_mach_ = false;
};

}  // namespace LAMMPS_NS

#include "style_args.h"
template <class... A> void LAMMPS_NS::FixSphdemInlet::fail(const char *fmt, A... a) const {
  FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)).fail(fmt, a...);
}

#endif
#endif
