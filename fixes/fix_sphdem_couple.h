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
#include "core/sph/cell_list.h"
#include "core/sph/drag.h"

namespace LAMMPS_NS {

class FixSphdemFluid;

class FixSphdemCouple : public Fix {
 public:
  FixSphdemCouple(class LAMMPS *, int, char **);
  ~FixSphdemCouple();
  int setmask();
  void init();
  void setup_pre_force(int);
  void pre_force(int);
  void post_force(int);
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
  bool two_way() const { return two_way_; }
  double drag_time_limit();
  // 1 / (largest coupled drag rate of the last step), infinite before the first
  double coupled_drag_limit() const { return drag_rate_max_ > 0.0 ? 1.0 / drag_rate_max_ : 1e300; }

 private:
  template <class Drag> void grain_forces();
  void reaction_forces();
  void add_grain_velocities();
  void collect(int from, int to, int bits, std::vector<int> &index, std::vector<const double *> &pos,
               fluids::sph::CellList &cells) const;
  double reach() const;  // candidate search radius: coupling support + neighbour skin
  bool pairs_current() const;
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;

  FixSphdemFluid *fluid_ = nullptr;
  char *fluid_id_ = nullptr;
  bool two_way_ = true;
  bool local_reaction_ = true;  // the reaction brakes each liquid atom by its own slip
  fluids::sph::DragKind drag_ = fluids::sph::DragKind::Stokes;
  double hc_ = -1.0;          // coupling kernel smoothing length
  bool hc_user_ = false;
  double epsmin_ = 0.37;      // porosity floor (the authors' clamp)
  bool resolution_check_ = true;

  // per-atom: porosity from grain volumes (fluid atoms), and grain outputs
  double *porosity_ = nullptr;
  double **grain_out_ = nullptr;   // fx fy fz (total), dfx dfy dfz (drag), eps, ux uy uz
  double **reaction_ = nullptr;    // f_j / S_j, chi beta / S_j, u_j on grains (local + ghost)
  // per grain: the slip of the last fluid step and that step's number; with substeps the
  // sum of the grain's velocities since then and their count
  // (migrates with the atom, and goes into the restart file); its columns:
  static constexpr int kSlip = 0, kSlipStep = 3, kVelocitySum = 4, kVelocityCount = 7, kGrainState = 8;
  double **grain_state_ = nullptr;
  int nmax_ = 0;
  enum { COMM_POROSITY, COMM_REACTION, COMM_WET_WALLS } comm_mode_ = COMM_POROSITY;

  std::vector<int> grains_;            // local + ghost grain indices
  std::vector<const double *> grain_x_;
  std::vector<int> ghost_fluid_;              // ghost atoms of the fluid group (walls too)
  std::vector<const double *> ghost_fluid_x_;
  fluids::sph::CellList grain_cells_, ghost_fluid_cells_;
  // Every fluid-grain pair within the coupling support that has a local member and a
  // non-boundary fluid atom, with its kernel value: found once per step (pre_force) and
  // walked by the porosity, grain-force and reaction passes, which see the same positions.
  struct Pair {
    int fluid, grain;
    double w;
  };
  std::vector<Pair> pairs_;
  std::vector<Pair> wall_pairs_;  // boundary particle - local grain: the walls' share S_wall
  bigint pairs_step_ = -1;
  int pairs_nall_ = -1;
  // Candidate pairs within h_c support + neighbour skin, found when LIGGGHTS re-neighbours
  // (atom indices change only then, and no atom moves more than skin/2 in between): the
  // per-step pass checks distances on this list only, like a Verlet list.
  struct Candidate {
    int fluid, grain;
  };
  std::vector<Candidate> candidates_;
  void mark_wet_walls();
  std::vector<double> wet_wall_;  // per atom: 1 for a boundary particle next to mobile fluid
  bigint candidates_built_ = -1;  // neighbor->lastcall at the last build
  int candidates_nall_ = -1;
  void build_candidates();
  std::vector<double> grain_sums_;           // per local grain: S, eps S, u S, g S
  double total_force_[3] = {0, 0, 0};
  double max_fluid_speed_ = 0.0, min_eps_ = 1.0;
  double drag_rate_max_ = 0.0;  // largest beta (1/m_p + (1-eps)/(eps rho_f V_p)) of the last step
  bool warned_dilute_ = false;
};

}  // namespace LAMMPS_NS

#include "style_args.h"
template <class... A> void LAMMPS_NS::FixSphdemCouple::fail(const char *fmt, A... a) const {
  FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)).fail(fmt, a...);
}

#endif
#endif
