/* fix lbm/couple/ladd: resolved coupling of a group of spherical grains to the lattice
   of a fix lbm/fluid: each LB step the grains are mapped onto the lattice, links into
   them bounce back with the local surface velocity (Ladd), and the momentum exchanged
   gives every grain its hydrodynamic force and torque, held between LB steps when the
   lattice is sub-cycled. The numerics are src/core/lb/ladd.h; this adapter maps atoms
   (local and ghost) to lattice particles, converts units and returns ghost forces to
   their owners by reverse communication. */
#ifdef FIX_CLASS

FixStyle(lbm/couple/ladd,FixLbmCoupleLadd)

#else

#ifndef LMP_FIX_LBM_COUPLE_LADD_H
#define LMP_FIX_LBM_COUPLE_LADD_H

#include <vector>

#include "fix.h"
#include "core/lb/ladd.h"
#include "core/lb/model.h"

namespace LAMMPS_NS {

class FixLbmFluid;

class FixLbmCoupleLadd : public Fix, public fluids::lb::GrainHooks {
 public:
  FixLbmCoupleLadd(class LAMMPS *, int, char **);
  ~FixLbmCoupleLadd();
  int setmask();
  void init();
  void setup(int);
  void post_force(int);
  double compute_vector(int);
  double extend_cut_ghost();
  void grow_arrays(int);
  void copy_arrays(int, int, int);
  int pack_exchange(int, double *);
  int unpack_exchange(int, double *);
  int pack_reverse_comm(int, int, double *);
  void unpack_reverse_comm(int, int *, double *);
  int pack_comm(int, int *, double *, int, int *);
  void unpack_comm(int, int, double *);
  double memory_usage();

  // Called by the lattice's model inside each LB step (src/core/lb/model.h, GrainHooks;
  // src/core/lb/ladd.h, steps 1 and 3), and by fix lbm/fluid once after the LB steps of a
  // DEM step. map_grains() returns whether any rank needs a full halo exchange before
  // refill_grains().
  bool map_grains(fluids::lb::Lattice &lat) override;
  void refill_grains(fluids::lb::Lattice &lat) override;
  void bounce_grains(fluids::lb::Lattice &lat) override;
  void grain_virtual_fluid(const fluids::lb::Lattice &lat, const fluids::lb::ShanChen &sc,
                           fluids::lb::ComponentFields &fields) override;
  void grain_interaction(const fluids::lb::Lattice &lat, const fluids::lb::ShanChen &sc,
                         const fluids::lb::ComponentFields &fields) override;
  void finish_lb_steps(int nsub);
  // lattice velocity of the grain covering storage node s (local node i, j, k) in the last
  // mapping, for output; zero if none
  void node_velocity(std::size_t s, int i, int j, int k, double u[3]) const;
  bool is_implicit() const { return implicit_; }
  // the covering the lattice's restart keeps (src/core/lb/ladd.h)
  long covering_id(std::size_t s) const { return ladd_.covering_id(s); }
  void restore_covering(fluids::lb::Lattice &lat, const std::vector<double> &ids) { ladd_.restore_covering(lat, ids); }

  // restart: the held force per grain, and the fluid mass created by (un)covering
  int pack_restart(int, double *);
  void unpack_restart(int, int);
  int size_restart(int);
  int maxsize_restart();
  void write_restart(FILE *);
  void restart(char *);

 private:
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;
  void add_forces();
  void implicit_velocities(const fluids::lb::Lattice &lat);
  void check_implicit_order();
  void check_grains();
  void warn_explicit_at_wall(int i);
  [[noreturn]] void grain_mach_error(double speed, int fastest);
  double largest_radius();

  char *fluid_id_ = nullptr;
  FixLbmFluid *fluid_ = nullptr;
  fluids::lb::LaddCoupling ladd_;
  fluids::lb::ParticleExchange ex_;
  std::vector<fluids::lb::LbParticle> parts_;
  std::vector<int> part_atom_;  // atom index (local or ghost) of each lattice particle
  double **hforce_ = nullptr;    // hydrodynamic force and torque per atom: fx fy fz tx ty tz
  int nmax_ = 0;
  double total_[6] = {0, 0, 0, 0, 0, 0};
  double mass_change_ = 0.0;     // fluid mass created by (un)covering, accumulated (script units)
  std::vector<double> component_mass_change_;  // the same per component, with several
  // keyword wetting NAME DRHO [type T]: the shift of component NAME's virtual density on the
  // grains (of type T, or all types; lattice units), resolved at init into the table
  struct Wetting { std::string component; double shift; int type; };
  std::vector<Wetting> wetting_;
  fluids::lb::ParticleExchange interaction_;
  bool have_forces_ = false;
  bigint checked_natoms_ = -1;     // atom count at the last check_grains()
  bool warned_wall_ = false;       // the explicit-coupling warning at a wall, once
  double warned_radius_ = 1e300;   // smallest radius warned about (below 4 dx), once each
  double ghost_radius_ = 0.0;      // largest grain radius the ghost cutoff was sized for

  // implicit velocity update (keyword implicit): per atom, the summed link sums G0, Z
  // (fluids::lb::kLinkSums) and the velocity (U, Omega, lattice units) imposed on its links
  bool implicit_ = false;
  int implicit_bits_ = 0;        // groups integrated by fix nve/sphere: the grains it applies to
  std::vector<double> sums_;
  double **link_ = nullptr;
  double **yb_ = nullptr;
  enum class CommMode { kForce, kLinkSums } comm_mode_ = CommMode::kForce;
};

}  // namespace LAMMPS_NS

#include "style_args.h"
template <class... A> void LAMMPS_NS::FixLbmCoupleLadd::fail(const char *fmt, A... a) const {
  FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)).fail(fmt, a...);
}

#endif
#endif
