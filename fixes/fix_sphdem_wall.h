/* fix sphdem/wall: LIGGGHTS meshes (fix mesh/surface, STL) as walls of the SPH liquid. When
   defined it creates the fixed boundary particles behind each mesh, on the liquid's particle
   lattice, as many layers deep as the kernel reaches (src/core/sph/mesh_wall.h decides which
   nodes, with the pseudo-normal side test of the lattice solids); they are ordinary atoms of
   the type given, like create_atoms's, for fix sphdem/fluid's `boundary` group. At every
   init it checks that the meshes still stand still: moving meshes are not supported yet.
   docs/styles/fix_sphdem_wall.md. */
#ifdef FIX_CLASS

FixStyle(sphdem/wall,FixSphdemWall)

#else

#ifndef LMP_FIX_SPHDEM_WALL_H
#define LMP_FIX_SPHDEM_WALL_H

#include <string>
#include <vector>

#include "fix.h"

namespace LAMMPS_NS {

class FixSphdemWall : public Fix {
 public:
  FixSphdemWall(class LAMMPS *, int, char **);
  int setmask() { return 0; }
  void post_create();
  void init();
  double compute_scalar();
  void write_restart(FILE *);
  void restart(char *);

 private:
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;
  void check_static(const char *when);

  std::vector<std::string> meshes_;
  int type_ = 0;
  double dx_ = 0.0, origin_[3] = {0.5, 0.5, 0.5};
  int layers_ = 3;
  double created_ = -1.0;  // boundary particles created (-1: not yet; restored from a restart)
};

}  // namespace LAMMPS_NS

#include "style_args.h"
template <class... A> void LAMMPS_NS::FixSphdemWall::fail(const char *fmt, A... a) const {
  FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)).fail(fmt, a...);
}

#endif
#endif
