/* fix sphdem/couple: couples a group of DEM grains to the SPH fluid of a
   fix sphdem/fluid (Robinson, Ramaioli & Luding 2014, eqs. 6, 13, 14):
   the porosity field from grain volumes with its own kernel width h_c, the
   Shepard-interpolated fluid velocity, porosity and (-grad P + div tau) at each grain,
   a drag law (Stokes or Di Felice), and in two-way coupling the equal and opposite
   reaction spread onto the fluid with the 1/S_j correction. */
#ifdef FIX_CLASS

FixStyle(sphdem/couple,FixSphdemCouple)

#else

#ifndef LMP_FIX_SPHDEM_COUPLE_H
#define LMP_FIX_SPHDEM_COUPLE_H

#include <vector>

#include "fix.h"
#include "core/sph/grain_coupling.h"

namespace LAMMPS_NS {

class FixSphdemFluid;

class FixSphdemCouple : public Fix {
 public:
  FixSphdemCouple(class LAMMPS *, int, char **);
  ~FixSphdemCouple();
  int setmask();
  void init();
  void setup_pre_force(int);
  void setup(int);
  void pre_force(int);
  void post_force(int);
  void end_of_step();
  double compute_vector(int);
  double extend_cut_ghost();
  void grow_arrays(int);
  void copy_arrays(int, int, int);
  int pack_exchange(int, double *);
  int unpack_exchange(int, double *);
  int pack_restart(int, double *);
  void unpack_restart(int, int);
  void write_restart(FILE *);
  void restart(char *);
  int size_restart(int) { return 1 + kGrainState; }
  int maxsize_restart() { return 1 + kGrainState; }
  int pack_comm(int, int *, double *, int, int *);
  void unpack_comm(int, int, double *);
  int pack_reverse_comm(int, int, double *);
  void unpack_reverse_comm(int, int *, double *);
  double memory_usage();

  // For fix sphdem/fluid.
  void compute_porosity();
  bool two_way() const { return options_.two_way; }
  double drag_time_limit();
  // 1 / (largest coupled drag rate of the last step), infinite before the first
  double coupled_drag_limit() const { return drag_rate_max_ > 0.0 ? 1.0 / drag_rate_max_ : 1e300; }

 private:
  void couple(bool at_setup);  // the grains' fluid forces and, two-way, the reaction
  void reaction_forces();
  bool pairs_current() const;
  fluids::sph::AtomView atoms() const;  // the fluid fix's view of LIGGGHTS's atoms
  fluids::sph::GrainView grains() const;
  fluids::sph::GrainArrays arrays() const { return {porosity_, grain_out_, reaction_, grain_state_}; }
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;

  FixSphdemFluid *fluid_ = nullptr;
  char *fluid_id_ = nullptr;
  // the coupling's options, parsed here and resolved into core_ at init
  fluids::sph::CouplingOptions options_;
  bool hc_user_ = false;
  bool kernel_user_ = false;  // `kernel` given: else pair sphdem's
  bool resolution_check_ = true;
  bool angle_per_type_ = false;  // `capillary SIGMA peratomtype`: fix property/global contactAngle
  void read_type_angles();
  // The grain side of the method (host-free): the frame of the fluid atoms near grains, the
  // pairs of each step, the porosity, Shepard, drag and reaction passes.
  fluids::sph::GrainCoupling core_;

  // per-atom (LIGGGHTS's arrays, grown, migrated and restarted here; the core writes them):
  // porosity from grain volumes (fluid atoms), and grain outputs
  double *porosity_ = nullptr;
  // with the fluid's mixture continuity: the grains' volume flux at each fluid atom (3 per
  // atom, local + ghost)
  std::vector<double> solid_flux_;
  std::vector<double> surface_sums_;  // interface on the surface: per grain slot, GrainCoupling::kSurfaceSums
  double **grain_out_ = nullptr;   // fx fy fz (total), dfx dfy dfz (drag), eps, ux uy uz
  // per grain (local + ghost), for the reaction on the liquid in its kernel: f_j / S_j (3), the
  // drag coefficient chi beta / S_j, the kernel-mean liquid velocity u_j (3), the capillary
  // columns; with `reaction residual` the liquid's fitted gradient and centroid too
  // (GrainCoupling::reaction_cols)
  double **reaction_ = nullptr;
  int reaction_cols_ = fluids::sph::GrainCoupling::kReactionCols;
  // per grain: the slip of the last fluid step and that step's number; with substeps the
  // sum of the grain's velocities since then and their count
  // (migrates with the atom, and goes into the restart file); columns: GrainCoupling::kSlip...
  static constexpr int kGrainState = fluids::sph::GrainCoupling::kStateCols;
  double **grain_state_ = nullptr;
  int nmax_ = 0;
  enum { COMM_POROSITY, COMM_SOLID_FLUX, COMM_REACTION, COMM_WET_WALLS, COMM_SURFACE_SUMS } comm_mode_ = COMM_POROSITY;

  bigint pairs_step_ = -1;  // the step, and the atom count, of the core's pairs
  int pairs_nall_ = -1;
  void mark_wet_walls();
  std::vector<double> wet_wall_;  // per atom: 1 for a boundary particle next to mobile fluid
  bigint candidates_built_ = -1;  // neighbor->lastcall at the last build
  int candidates_nall_ = -1;
  void build_candidates();
  double total_force_[3] = {0, 0, 0};
  double max_fluid_speed_ = 0.0, min_eps_ = 1.0;
  double drag_rate_max_ = 0.0;  // largest beta (1/m_p + (1-eps)/(eps rho_f V_p)) of the last step
  bool warned_dilute_ = false;
  // the isolated grain's self-induced error above which two-way coupling warns (the SPS 1%)
  static constexpr double kSelfInducedLimit = 0.01;

  // Checks that follow the grains: the grains' size against hc (and that none is in the
  // fluid group), at init over the grains present and again during a run whenever the
  // grains' count changed (an insertion) and at the fluid's guard steps, so that a grain
  // inserted later is held to the same limits on the step it arrives.
  void check_clamp(double raw_min);  // grains past the porosity clamp with the published reaction
  void check_grains(bool at_init);
  bigint grains_checked_ = -1;  // the grains' count at the last check
  // LIGGGHTS insertion fixes (insert/pack, insert/rate/region, insert/stream) and the
  // count each had inserted at the last step: one that tries and inserts no grain while
  // the liquid fills its region is told why (LIGGGHTS counts fluid atoms as particles)
  void check_insertions();
  std::vector<Fix *> inserters_;
  std::vector<double> inserted_;
  std::vector<char> inserter_warned_;
};

}  // namespace LAMMPS_NS

#include "style_args.h"
template <class... A> void LAMMPS_NS::FixSphdemCouple::fail(const char *fmt, A... a) const {
  FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)).fail(fmt, a...);
}

#endif
#endif
