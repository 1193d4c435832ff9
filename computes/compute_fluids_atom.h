/* compute fluids/atom: a fix's per-atom output as a compute, so that atom-style variables can
   read its columns. In a LIGGGHTS formula f_ID[i] is the fix's global vector element i whenever
   the fix has a global vector (fix sphdem/fluid, sphdem/couple, lbm/couple/ladd all do), so
   `variable p atom f_fl[2]` cannot reach the per-atom pressure; c_ID[i] of this compute can. */
#ifdef COMPUTE_CLASS

ComputeStyle(fluids/atom,ComputeFluidsAtom)

#else

#ifndef LMP_COMPUTE_FLUIDS_ATOM_H
#define LMP_COMPUTE_FLUIDS_ATOM_H

#include "compute.h"

namespace LAMMPS_NS {

class ComputeFluidsAtom : public Compute {
 public:
  ComputeFluidsAtom(class LAMMPS *, int &iarg, int, char **);
  ~ComputeFluidsAtom();
  void init();
  void compute_peratom();
  double memory_usage();

 private:
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;
  class Fix *source() const;  // the fix named at creation, or an error if it is gone

  char *fix_id_ = nullptr;
  int ncols_ = 0;  // 0: the fix has a per-atom vector; N: N columns
  int nmax_ = 0;
  double *vec_ = nullptr;
  double **arr_ = nullptr;
};

}  // namespace LAMMPS_NS

#include "style_args.h"
template <class... A> void LAMMPS_NS::ComputeFluidsAtom::fail(const char *fmt, A... a) const {
  FluidsBundle::StyleArgs(lmp, std::string("Compute ") + style + " (id " + id + ")").fail(fmt, a...);
}

#endif
#endif
