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
  bool two_way() const { return two_way_; }
  double drag_time_limit();
  // 1 / (largest coupled drag rate of the last step), infinite before the first
  double coupled_drag_limit() const { return drag_rate_max_ > 0.0 ? 1.0 / drag_rate_max_ : 1e300; }

 private:
  // the parts of the frame (see frame_ below)
  enum FramePart { kLocalLiquid, kGhostLiquid, kLocalWall, kGhostWall, kParts };
  template <class Drag> void grain_forces();
  void reaction_forces();
  void add_grain_velocities();
  template <class Keep> void collect(int from, int to, Keep keep, FramePart part);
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

  // The frame: the fluid atoms that can meet a grain, in four parts (local liquid, ghost
  // liquid, local wet walls, ghost wet walls), each binned in a cell list and kept in its
  // cell order. A grain's candidates are then runs of consecutive slots (a row of cells
  // each), and each pass first packs what it reads of the atoms into slot order: one gather
  // per atom instead of one per pair, and unit-stride loops over the pairs.
  std::vector<int> part_atoms_[kParts];
  std::vector<const double *> part_x_[kParts];
  fluids::sph::CellList part_cells_[kParts];
  int part_begin_[kParts + 1] = {0, 0, 0, 0, 0};  // the parts' first slots
  std::vector<int> frame_;         // the atom of each slot
  std::vector<double> frame_x_;    // positions: all x, then all y, then all z
  std::vector<double> frame_q_;    // for the grain sums, kFrameQ per slot: V, V eps, V v (3), fsph (3)
  std::vector<double> frame_sum_;  // per slot: the solid volume of the porosity pass, the reaction's force (3)
  static constexpr int kFrameQ = 8;
  // Candidates of each grain within h_c support + neighbour skin, found when LIGGGHTS
  // re-neighbours (atom indices change only then, and no atom moves more than skin/2 in
  // between): the per-step passes evaluate the kernel on these runs only, like a Verlet
  // list. Grain-major, so that a pass keeps one grain's position and sums in registers.
  // A segment's runs runs_[begin, end) come in three groups: local liquid [begin, ghost),
  // ghost liquid [ghost, walls) (a local grain's only: ghost-ghost pairs touch nothing
  // local) and wet boundary particles [walls, end).
  struct Run {
    int begin, end;  // slots
  };
  struct GrainSegment {
    int grain, begin, ghost, walls, end;
  };
  std::vector<Run> runs_;
  std::vector<GrainSegment> segments_;
  // W(r, h_c) over one run at this step's positions (0 beyond the support)
  const double *run_weights(const Run &run, const double *grain_x);
  std::vector<double> run_w_;
  // The pairs within the support at this step, found by the porosity pass and walked by the
  // grain-force and reaction passes (which see the same positions): slot and kernel value,
  // per segment in the same three groups as its runs, pairs_[segment] their bounds.
  std::vector<int> pair_slot_;
  std::vector<double> pair_w_;
  struct PairRange {
    int begin, ghost, walls, end;
  };
  std::vector<PairRange> pairs_;
  bigint pairs_step_ = -1;  // the step, and the atom count, of the pairs
  int pairs_nall_ = -1;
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

  // Checks that follow the grains: the grains' size against hc (and that none is in the
  // fluid group), at init over the grains present and again during a run whenever the
  // grains' count changed (an insertion) and at the fluid's guard steps, so that a grain
  // inserted later is held to the same limits on the step it arrives.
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
