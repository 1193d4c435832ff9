/* fix sphdem/fluid: holds the fluid's model (core/sph/model.h: the per-atom SPH state,
   the Tait equation of state with porosity, the step clock, the sums) and maps LIGGGHTS
   onto it: the atoms, their ghost communication, exchange and restart, the hydrostatic
   start, the stable-time-step guard. pair_style sphdem runs the model's sums and
   fix sphdem/couple its grain coupling, both reaching the model through model(). */
#ifdef FIX_CLASS

FixStyle(sphdem/fluid,FixSphdemFluid)

#else

#ifndef LMP_FIX_SPHDEM_FLUID_H
#define LMP_FIX_SPHDEM_FLUID_H

#include <vector>

#include "fix.h"
#include "core/sph/cell_list.h"
#include "core/sph/model.h"
#include "core/sph/shifting.h"
#include "progress.h"

namespace LAMMPS_NS {

class FixSphdemCouple;

class FixSphdemFluid : public Fix {
 public:
  FixSphdemFluid(class LAMMPS *, int, char **);
  ~FixSphdemFluid();
  int setmask();
  void init();
  void setup(int);
  void setup_pre_force(int);
  void initial_integrate(int);
  void post_integrate();
  void pre_final_integrate();
  void end_of_step();
  void post_run();
  double compute_vector(int);
  double extend_cut_ghost();

  void grow_arrays(int);
  void copy_arrays(int, int, int);
  void set_arrays(int);
  int pack_exchange(int, double *);
  int unpack_exchange(int, double *);
  void write_restart(FILE *);
  void restart(char *);
  int pack_restart(int, double *);
  void unpack_restart(int, int);
  int size_restart(int);
  int maxsize_restart();
  int pack_comm(int, int *, double *, int, int *);
  void unpack_comm(int, int, double *);
  double memory_usage();

  // --- interface for pair_style sphdem and fix sphdem/couple -------------------
  // Ghost fields sent by forward communication, chosen by the caller.
  enum CommMode { COMM_DENSITY, COMM_STATE, COMM_FORCE, COMM_NORMALS };
  void communicate(CommMode mode);
  // Called by the pair style after the density-rate sums: advance the density if an
  // integration step is due (not during setup), then derive h, P, Omega, c locally;
  // errors for a density gone bad or an h beyond hmax.
  void update_state();
  // The fluid's model, and this rank's atoms as it sees them (rebuilt at each call: the
  // host's arrays move when they grow).
  fluids::sph::SphModel &model() { return model_; }
  const fluids::sph::SphModel &model() const { return model_; }
  fluids::sph::AtomView atoms() const;
  // LIGGGHTS's half list (the pair style's) as the core's view of it, without the wall pairs
  static fluids::sph::PairLists half_list(const class NeighList *list);
  // Fluid-boundary pairs, a list of the fluid's own (half-list semantics: the first atom is
  // local, the second is updated too when local). Boundary particles never move, so
  // LIGGGHTS's lists need not hold them at all (`neigh_modify include` a group without them):
  // a cell of 34,000 wall particles then costs LIGGGHTS nothing at each re-neighbouring, and
  // this list is found from the mobile fluid alone. Current for this step's neighbour lists
  // (pair sphdem's sums walk it; fix sphdem/couple reads it for the wetted walls).
  const std::vector<fluids::sph::AtomPair> &wall_pairs();
  double cutoff() const { return 2.0 * hmax_; }  // pair cutoff: kernel support at hmax
  double smoothing_length(double mass, double rho) const { return model_.smoothing_length(mass, rho); }
  void attach_coupling(FixSphdemCouple *c) {
    coupling_ = c;
    fluid_atoms_counted_at_ = -1;  // count its grains too
  }
  bool feels_porosity() const;  // two-way coupling: grains' volume enters the EOS
  int boundary_groupbit() const { return boundary_groupbit_; }
  // Groups of fluid atoms whose motion another fix prescribes (fix sphdem/inlet's buffer):
  // the grain coupling leaves them out (AtomView::held_bit).
  void add_held_groupbits(int bits) { held_groupbits_ |= bits; }
  // a liquid atom the integrators move (in the group, not a boundary particle)
  bool mobile_liquid(int mask) const { return (mask & groupbit) && !(mask & boundary_groupbit_); }
  bool holds_mobile_liquid() const;  // any rank has a mobile liquid atom (collective)
  // 'substeps N': the fluid's forces (SPH sums, grain coupling) are evaluated every N
  // steps and stand for all N (impulses); the DEM contacts and the grains' other forces
  // run every step. fluid_step(): this step evaluates them (always at setup).
  // fluid_weight(): the steps this evaluation stands for, up to the next fluid step.
  int substeps() const { return clock().substeps; }
  int guard_every() const { return guard_every_; }
  // Atoms added to (n > 0, fix sphdem/inlet) or removed from (n < 0, fix sphdem/outlet) the
  // group on purpose since the last guard step: the lost-atom check does not count them.
  void note_fluid_atoms(bigint n) { fluid_atoms_noted_ += n; }
  bool fluid_step() const;
  int fluid_weight() const;
  // A run's setup between two fluid steps (the last run ended on a DEM-only step): the last
  // fluid step's impulse still covers the steps to the next one.
  bool setup_inside_interval() const;
  // Whether the group holds atoms on any rank. A dry phase (grains settling before an inlet
  // opens) then costs no SPH sums and no coupling: a scene pays only for what it holds.
  bool has_fluid_atoms();
  // The attached coupling's grains, all ranks: counted in the same pass, when the atom count
  // changes (the checks that follow the grains run again when it changes).
  bigint coupled_grains() {
    has_fluid_atoms();
    return coupled_grains_;
  }

  const fluids::sph::TaitEos &eos() const { return model_.eos(); }
  double mu() const { return model_.mu(); }
  double rho0() const { return model_.rho0(); }
  // Wall time of the SPH sums (pair sphdem) and of the grain coupling, summed over a run
  // and reported at its end, so that a scene's cost splits in the same run.
  void add_sph_seconds(double s) { sph_seconds_ += s; }
  void add_coupling_seconds(double s) { coupling_seconds_ += s; }
  // fix sphdem/wall's moving meshes, reported by it at the run's end (slowest rank) before
  // this fix's own line
  void add_wall_seconds(double s) { wall_seconds_ += s; }
  // the smallest smoothing length at the last guard step (setup's at least), 0 before it
  double last_hmin() const { return last_hmin_; }

  // Per-atom output (local): see docs/styles/fix_sphdem_fluid.md.
  double **array_peratom;  // output view for dump: rho, p, h, eps, omega

 private:
  void parse(int narg, char **arg);
  void apply_hydrostatic();
  std::vector<double> suspended_overburden(double zlo, double bin);
  void check_time_step(bool at_setup);
  // the free surface above each place for init hydrostatic (see liquid_columns())
  struct LiquidColumns {
    double zsurf = 0.0, cell = 0.0, half = 0.0, lo[2] = {0, 0};
    int n[2] = {0, 0}, reach = 0;
    bool periodic[2] = {false, false};
    std::vector<double> top;  // per column, the highest liquid atom (-1e300: none)
    void cell_of(const double *x, int b[2]) const;
    std::size_t bin(const double *x) const;
    double surface(const double *x, bool boundary) const;
  };
  LiquidColumns liquid_columns() const;
  void report_derived() const;
  fluids::sph::StepLimits step_limits(double &hmin, double &vsig, double &amax);
  void refresh_output(int n);
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;

  fluids::sph::SphModel model_;
  void build_wall_pairs();
  void check_granular_mesh_walls();
  std::vector<fluids::sph::AtomPair> wall_pairs_;
  std::vector<int> walls_, ghost_mobile_;
  std::vector<const double *> walls_x_, ghost_mobile_x_;
  fluids::sph::CellList wall_cells_, ghost_mobile_cells_;
  bigint wall_pairs_built_ = -1;  // neighbor->lastcall at the last build
  int wall_pairs_nall_ = -1;
  fluids::sph::StepClock &clock() { return model_.clock(); }
  const fluids::sph::StepClock &clock() const { return model_.clock(); }
  double hmax_ = -1.0;       // largest h the pair cutoff covers
  double hmax_margin_ = 1.1; // hmax = margin * initial largest h, unless set
  bool hmax_user_ = false;
  double c0_ = -1.0, umax_ = -1.0;
  // hydrostatic initialisation
  bool hydro_pending_ = false;
  double hydro_zsurf_ = 0.0, hydro_g_ = 0.0;
  bool hydro_suspended_ = false;  // 'suspended yes': the grains' buoyant weight in the hydrostatic start
  // boundary (fixed, dynamic boundary particles)
  int boundary_group_ = -1, boundary_groupbit_ = 0;
  int held_groupbits_ = 0;
  // guard
  int guard_every_ = 100;
  double adapt_ = 0.0;        // 'adapt F': dt = min(script's dt, F x stable step) at each guard
  double dt_ceiling_ = 0.0, dt_adapted_ = -1.0, dt_smallest_ = 1e300;
  void set_timestep(double dt);
  int setup_weight_ = 1;      // the weight of setup's liquid forces, given in post_integrate
  CommMode comm_mode_ = COMM_STATE;
  int nmax_ = 0;
  double last_stable_dt_ = 0.0;
  fluids::sph::StepLimits last_limits_;  // of the last check_time_step(), for report_derived()
  double last_hmin_ = 0.0;
  FluidsBundle::ProgressLine progress_;  // `progress S`: a line every S wall seconds
  FixSphdemCouple *coupling_ = nullptr;
  double sph_seconds_ = 0.0, coupling_seconds_ = 0.0, wall_seconds_ = 0.0;
  bigint run_start_step_ = 0;
  bigint fluid_atoms_ = 0;            // atoms in the group, all ranks
  bigint fluid_atoms_counted_at_ = -1;  // atom->natoms when they were counted (-1: count again)
  // Lost fluid atoms (left a fixed boundary; 'thermo_modify lost ignore' silences LIGGGHTS
  // and leaves atom->natoms as it was): the group's count at each guard step against the
  // last one plus what the inlets and outlets noted.
  bigint count_group();
  void check_lost_atoms();
  bigint guard_count_ = -1, fluid_atoms_noted_ = 0;
  bigint lost_in_run_ = 0, first_lost_step_ = -1, first_lost_ = 0;
  bool lost_is_error_ = false;
  // 'shifting DISTANCE': close pairs of liquid atoms parted after each fluid step
  fluids::sph::CloseShift shift_;
  std::vector<double> shift_scratch_;
  void shift_close_pairs();
  long long shift_pairs_ = 0, shift_moved_ = 0, shift_capped_ = 0;
  double shift_largest_ = 0.0;  // 'lost error': a lost fluid atom stops the run (default: a warning)
  bigint coupled_grains_ = 0;
  bigint guard_grains_ = -1;  // coupled_grains() at the last time-step check (arrivals check again)
};

}  // namespace LAMMPS_NS

#include "style_args.h"
template <class... A> void LAMMPS_NS::FixSphdemFluid::fail(const char *fmt, A... a) const {
  FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)).fail(fmt, a...);
}

#endif
#endif
