/* fix sphdem/couple: see fix_sphdem_couple.h and docs/styles/fix_sphdem_couple.md. */

#include "fix_sphdem_couple.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "style_args.h"
#include "fix_insert_pack.h"
#include "fix_sphdem_fluid.h"
#include "partner_fix.h"
#include "group.h"
#include "memory.h"
#include "force.h"
#include "modify.h"
#include "neighbor.h"
#include "region.h"
#include "update.h"
#include "core/sph/kernels.h"
#include "core/sph/timestep.h"

using namespace LAMMPS_NS;
using namespace FixConst;
using fluids::sph::WendlandC2;

namespace {
constexpr int kGrainCols = 10;
// Per grain, for the reaction on the liquid in its kernel: f_j / S_j (3), the drag
// coefficient chi beta / S_j, and the kernel-mean liquid velocity u_j (3).
constexpr int kReactionCols = 7;
// Wetted fraction of a grain's coupling kernel: the fluid's share S of the room that is not
// wall, 1 - S_wall (boundary particles fill the wall side of the kernel). A grain in the
// liquid next to a wall is fully wetted; one at a free surface or beside a thin jet in a
// dry bed is wetted by S alone. With f_j = chi F_j and the reaction F_j chi/S W_aj V_a, the
// liquid feels the full local drag density of the grains wherever it is.
inline double immersion(double S, double S_wall) {
  const double room = 1.0 - S_wall;
  if (room <= 1e-12) return S > 0.0 ? 1.0 : 0.0;
  const double chi = S / room;
  return chi > 1.0 ? 1.0 : chi;
}
}  // namespace

FixSphdemCouple::FixSphdemCouple(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  if (narg < 4) fail("needs the ID of a fix sphdem/fluid: fix ID grains sphdem/couple FLUIDFIX ...");
  fluid_id_ = new char[strlen(arg[3]) + 1];
  strcpy(fluid_id_, arg[3]);
  const FluidsBundle::StyleArgs args(lmp, FluidsBundle::fix_prefix(style, id), narg, arg);
  auto number = [&](int iarg, const char *key) { return args.number(iarg, key); };
  for (int iarg = 4; iarg < narg;) {
    const char *key = arg[iarg];
    if (!strcmp(key, "coupling")) {
      if (iarg + 1 >= narg) fail("keyword 'coupling' needs one-way or two-way");
      if (!strcmp(arg[iarg + 1], "one-way")) two_way_ = false;
      else if (!strcmp(arg[iarg + 1], "two-way")) two_way_ = true;
      else fail("keyword 'coupling' must be one-way or two-way (got '%s')", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(key, "reaction")) {
      if (iarg + 1 >= narg) fail("keyword 'reaction' needs local or mean");
      if (!strcmp(arg[iarg + 1], "local")) local_reaction_ = true;
      else if (!strcmp(arg[iarg + 1], "mean")) local_reaction_ = false;
      else fail("keyword 'reaction' must be local or mean (got '%s')", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(key, "drag")) {
      if (iarg + 1 >= narg) fail("keyword 'drag' needs stokes or difelice");
      if (!strcmp(arg[iarg + 1], "stokes")) drag_ = fluids::sph::DragKind::Stokes;
      else if (!strcmp(arg[iarg + 1], "difelice")) drag_ = fluids::sph::DragKind::DiFelice;
      else fail("keyword 'drag' must be stokes or difelice (got '%s')", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(key, "hc")) {
      hc_ = number(iarg + 1, key);
      if (!(hc_ > 0.0)) fail("keyword 'hc' must be positive (got %s)", arg[iarg + 1]);
      hc_user_ = true;
      iarg += 2;
    } else if (!strcmp(key, "epsmin")) {
      epsmin_ = number(iarg + 1, key);
      if (!(epsmin_ > 0.0 && epsmin_ < 1.0)) fail("keyword 'epsmin' must lie in (0,1) (got %s)", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(key, "resolution_check")) {
      if (iarg + 1 >= narg || (strcmp(arg[iarg + 1], "yes") && strcmp(arg[iarg + 1], "no")))
        fail("keyword 'resolution_check' must be yes or no");
      resolution_check_ = !strcmp(arg[iarg + 1], "yes");
      iarg += 2;
    } else fail("unknown keyword '%s'", key);
  }
  if (!atom->radius_flag || !atom->rmass_flag) fail("needs atom_style granular (radius and mass)");

  vector_flag = 1;
  size_vector = 5;
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = kGrainCols;
  peratom_freq = 1;
  comm_forward = kReactionCols;
  comm_reverse = 1;  // the wet-wall flags
  restart_peratom = 1;  // the previous step's slip, so a restarted run continues exactly
  restart_global = 1;   // the coupling width
  grow_arrays(atom->nmax);
  atom->add_callback(0);
  atom->add_callback(1);
}

FixSphdemCouple::~FixSphdemCouple() {
  atom->delete_callback(id, 0);
  atom->delete_callback(id, 1);
  delete[] fluid_id_;
  memory->destroy(porosity_);
  memory->destroy(grain_out_);
  memory->destroy(reaction_);
  memory->destroy(grain_state_);
}

int FixSphdemCouple::setmask() { return PRE_FORCE | POST_FORCE | END_OF_STEP; }

void FixSphdemCouple::init() {
  fluid_ = static_cast<FixSphdemFluid *>(FluidsBundle::partner_fix(
      modify, FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)), fluid_id_, "sphdem/fluid", this,
      "the fluid fix sets up its state first"));
  fluid_->attach_coupling(this);
  candidates_built_ = -1;  // a new run's setup re-orders atoms, possibly at the same step

  // One coupling per fluid: the fluid fix holds one coupling (its porosity, its grains'
  // weight), and a second fix on the same grains would add every grain's drag twice.
  for (int i = 0; i < modify->nfix && modify->fix[i] != this; i++) {  // the later fix reports
    Fix *other = modify->fix[i];
    if (strcmp(other->style, style)) continue;
    if (!strcmp(static_cast<FixSphdemCouple *>(other)->fluid_id_, fluid_id_))
      fail("fix sphdem/couple %s (group '%s') couples fix sphdem/fluid %s already: one coupling fix per fluid "
           "(two would add the drag twice and overwrite each other's porosity); put all the grains in one group "
           "and unfix one of them",
           other->id, group->names[other->igroup], fluid_id_);
  }
  // The fluid on group 'all' holds every grain too, the inserted ones included (LIGGGHTS
  // puts every new atom in 'all'): they would get SPH state, a smoothing length from their
  // mass and the fluid's density, and the run would stop later on a misleading
  // "smoothing length exceeds hmax".
  if (fluid_->igroup == 0)
    fail("the fluid fix %s is on group 'all', which holds the grains of group '%s' too (and every grain "
         "inserted later): give fix sphdem/fluid a group of the fluid atoms only (e.g. 'group fluid type ...')",
         fluid_id_, group->names[igroup]);

  // Default coupling width: the fluid's largest initial smoothing length, found at the first
  // run with fluid and kept (a later run, or a restart, must not move the porosity field).
  if (!hc_user_ && !(hc_ > 0.0)) {
    double hloc = 0.0, hall = 0.0;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & fluid_->groupbit)
        hloc = std::fmax(hloc, fluid_->smoothing_length(atom->rmass[i], fluid_->model().fields().rho[i]));
    MPI_Allreduce(&hloc, &hall, 1, MPI_DOUBLE, MPI_MAX, world);
    hc_ = hall;
  }
  check_grains(true);

  inserters_.clear();
  inserted_.clear();
  inserter_warned_.clear();
  // the styles known to derive from LIGGGHTS's FixInsert (whose counters are read)
  auto inserter = [](const char *s) {
    return !strcmp(s, "insert/pack") || !strcmp(s, "insert/rate/region") || !strcmp(s, "insert/stream");
  };
  for (int i = 0; i < modify->nfix; i++)
    if (inserter(modify->fix[i]->style)) {
      inserters_.push_back(modify->fix[i]);
      inserted_.push_back(modify->fix[i]->compute_vector(0));
      inserter_warned_.push_back(0);
    }
}

// Over every grain present: the largest diameter against hc (the error and the once-only
// two-way warning) and no grain in the fluid group. At init (the grains of the script so
// far) and during a run when grains may have arrived: the error then names the step.
void FixSphdemCouple::check_grains(bool at_init) {
  grains_checked_ = fluid_->coupled_grains();
  double loc[2] = {0.0, 0.0}, all[2];  // largest grain diameter, grains in the fluid group
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) {
      loc[0] = std::fmax(loc[0], 2.0 * atom->radius[i]);
      if (atom->mask[i] & fluid_->groupbit) loc[1] = 1.0;
    }
  MPI_Allreduce(loc, all, 2, MPI_DOUBLE, MPI_MAX, world);
  const double dmax = all[0];
  char when[128] = "";
  if (!at_init)
    snprintf(when, sizeof(when), " at step " BIGINT_FORMAT " (grains that arrived during the run)",
             update->ntimestep);
  // A grain group that contains fluid atoms is a script error (it would drag itself).
  if (all[1] > 0.0)
    fail("group '%s' shares atoms with the fluid group '%s' of fix %s%s: grains and fluid must be distinct",
         group->names[igroup], group->names[fluid_->igroup], fluid_id_, when);
  if (resolution_check_ && dmax > 0.0 && hc_ < 2.0 * dmax * (1.0 - 1e-9))
    fail("coupling width hc = %g is below 2 d = %g (largest grain diameter, d = %g)%s: the porosity field is not "
         "smooth and the drag is wrong by ~(d/h)^3 (Robinson et al. 2014 need h >= 2d); raise hc or the fluid's h, "
         "or add 'resolution_check no' to accept the error",
         hc_, 2.0 * dmax, dmax, when);
  // Two-way: the reaction, spread over the coupling kernel, drags the fluid at the grain
  // along; measured ~3% (3 d/h_c)^3 of the slip for a settling grain (docs/validation.md).
  if (two_way_ && dmax > 0.0 && hc_ < 5.0 * dmax && !warned_dilute_) {
    warned_dilute_ = true;  // once per fix, not at every run nor at every insertion
    if (comm->me == 0) {
      char msg[640];
      snprintf(msg, sizeof(msg),
               "Fix sphdem/couple (id %s): two-way coupling with hc = %g < 5 d = %g (d = %g)%s: an isolated grain "
               "drags the fluid it feels along, slip low by about %.1f%%; use hc >= 5 d for dilute grains",
               id, hc_, 5.0 * dmax, dmax, when, 3.0 * std::pow(3.0 * dmax / hc_, 3));
      error->warning(FLERR, msg);
    }
  }
}

// Grains arrive by insertion (fix insert/*) between two checks: check them on that step.
// Their count comes with the fluid fix's count of its atoms, made only when atom->natoms
// changed (an inlet's feed costs no check of the grains); the guard steps check too, each a
// single pass over the local atoms.
void FixSphdemCouple::end_of_step() {
  if (fluid_->coupled_grains() != grains_checked_ || update->ntimestep % fluid_->guard_every() == 0)
    check_grains(false);
  if (!inserters_.empty()) check_insertions();
}

namespace {
// fix insert/pack's (and insert/rate/region's) insertion region is protected; a derived
// class may name it, and the pointer-to-member it names reads it on any FixInsertPack.
struct InsertPackRegion : FixInsertPack {
  static Region *of(FixInsertPack *f) { return f->*(&InsertPackRegion::ins_region); }
};
}  // namespace

// An insertion fix that tried at this step and inserted nothing: LIGGGHTS counts every
// atom in the insertion volume, fluid atoms too, against its target (volumefraction_region,
// particles_in_region) and in its overlap check, so a region filled with liquid takes no
// grain and LIGGGHTS says nothing. Warn once per fix and run, with the fluid atoms found
// in the region (insert/pack, insert/rate/region) or in the box (insert/stream).
void FixSphdemCouple::check_insertions() {
  for (size_t k = 0; k < inserters_.size(); k++) {
    auto *ins = static_cast<FixInsert *>(inserters_[k]);
    if (!ins->has_inserted()) continue;
    const double now = ins->compute_vector(0), before = inserted_[k];
    inserted_[k] = now;
    if (now > before || inserter_warned_[k]) continue;
    Region *region = nullptr;
    if (!strcmp(ins->style, "insert/pack") || !strcmp(ins->style, "insert/rate/region"))
      region = InsertPackRegion::of(static_cast<FixInsertPack *>(ins));
    bigint loc = 0, in_region = 0;
    for (int i = 0; i < atom->nlocal; i++)
      if ((atom->mask[i] & fluid_->groupbit) && (!region || region->match(atom->x[i][0], atom->x[i][1], atom->x[i][2])))
        loc++;
    MPI_Allreduce(&loc, &in_region, 1, MPI_LMP_BIGINT, MPI_SUM, world);
    if (in_region == 0) continue;
    inserter_warned_[k] = 1;
    if (comm->me != 0) continue;
    char msg[900];
    snprintf(msg, sizeof(msg),
             "Fix sphdem/couple (id %s): fix %s %s inserted no grain at step " BIGINT_FORMAT " while %s holds "
             BIGINT_FORMAT " fluid atoms of fix %s: LIGGGHTS counts fluid atoms as particles in its insertion target "
             "and its overlap check, so a region full of liquid takes no grain; insert into a region free of fluid "
             "(above the liquid), or insert the grains before the fluid is created",
             id, ins->id, ins->style, update->ntimestep, region ? "its region" : "the box", in_region, fluid_id_);
    error->warning(FLERR, msg);
  }
}

double FixSphdemCouple::extend_cut_ghost() {
  // As in fix sphdem/fluid: LIGGGHTS builds granular ghost slabs of half the cutoff.
  // The candidate list reaches the support plus the neighbour skin (atoms move up to skin/2
  // between re-neighbourings), so the ghost shell must too.
  return hc_ > 0.0 ? 2.0 * reach() : 0.0;
}

void FixSphdemCouple::setup_pre_force(int) { compute_porosity(); }
void FixSphdemCouple::pre_force(int) {
  if (!fluid_->fluid_step()) return;  // substeps: the coupling is a fluid force
  const double t0 = MPI_Wtime();
  compute_porosity();
  if (fluid_->has_fluid_atoms()) fluid_->add_coupling_seconds(MPI_Wtime() - t0);
}

// Atoms i in [from, to) that `keep` accepts into a part of the frame, binned in cells a
// third of the candidates' reach: the runs then hold 1.9x the points in reach (measured in
// the 4 g cell: 8.8 million slots for 4.6 million), where the 27 cells of a reach-sized
// list would hold ~6x; a quarter or a fifth ran no faster (more, shorter runs).
template <class Keep> void FixSphdemCouple::collect(int from, int to, Keep keep, FramePart part) {
  std::vector<int> &index = part_atoms_[part];
  std::vector<const double *> &pos = part_x_[part];
  index.clear();
  pos.clear();
  for (int i = from; i < to; i++)
    if (keep(i)) {
      index.push_back(i);
      pos.push_back(atom->x[i]);
    }
  part_cells_[part].build(pos.data(), static_cast<int>(pos.size()), reach() / 3.0);
}

double FixSphdemCouple::reach() const { return WendlandC2::support * hc_ + neighbor->skin; }

bool FixSphdemCouple::pairs_current() const {
  return pairs_step_ == update->ntimestep && pairs_nall_ == atom->nlocal + atom->nghost;
}

// Boundary particles that mobile fluid can reach before the next re-neighbouring: those
// in the fluid fix's fluid-boundary list (its cutoff holds the skin).
// Only they enter SPH sums, so only they need a porosity; and only they count in a
// grain's S_wall, which matters where the grain is (partly) wetted: for an immersed grain
// every wall particle in its kernel is near the liquid around it. A cell's walls are mostly
// dry (34,000 boundary particles beside a 4 g bed, each with ~250 grains in reach), so
// this keeps the walls' share of the coupling where the liquid is.
void FixSphdemCouple::mark_wet_walls() {
  const int nall = atom->nlocal + atom->nghost;
  wet_wall_.assign(nall, 0.0);
  if (!fluid_->boundary_groupbit()) return;
  const int wallbit = fluid_->boundary_groupbit();
  for (const fluids::sph::AtomPair &p : fluid_->wall_pairs())
    wet_wall_[(atom->mask[p.i] & wallbit) ? p.i : p.j] = 1.0;
  // a ghost wall next to local fluid is wet on its owner too, and the owner's flag is the one
  // every rank must use (S_wall of a grain next to a ghost wall)
  comm_mode_ = COMM_WET_WALLS;
  comm->reverse_comm_fix(this);
  comm->forward_comm_fix(this);
}

// Candidate runs within the support plus LIGGGHTS's neighbour skin, per grain (local and
// ghost): local fluid atoms for every grain, ghost fluid for local grains; mobile liquid and
// the wet walls (their porosity, and the walls' share of a grain's kernel).
void FixSphdemCouple::build_candidates() {
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  mark_wet_walls();
  const int *mask = atom->mask;
  const int wallbit = fluid_->boundary_groupbit(), fluidbit = fluid_->groupbit;
  auto liquid = [&](int i) { return (mask[i] & fluidbit) && !(mask[i] & wallbit); };
  auto wet_wall = [&](int i) { return (mask[i] & fluidbit) && (mask[i] & wallbit) && wet_wall_[i] > 0.0; };
  collect(0, nlocal, liquid, kLocalLiquid);
  collect(nlocal, nall, liquid, kGhostLiquid);
  collect(0, nlocal, wet_wall, kLocalWall);
  collect(nlocal, nall, wet_wall, kGhostWall);
  frame_.clear();
  for (int part = 0; part < kParts; part++) {
    part_begin_[part] = static_cast<int>(frame_.size());
    for (const int k : part_cells_[part].order()) frame_.push_back(part_atoms_[part][k]);
  }
  part_begin_[kParts] = static_cast<int>(frame_.size());
  segments_.clear();
  runs_.clear();
  double **x = atom->x;
  const double r = reach();
  for (int j = 0; j < nall; j++) {
    if (!(mask[j] & groupbit)) continue;
    GrainSegment seg{j, static_cast<int>(runs_.size()), 0, 0, 0};
    auto take = [&](FramePart part) {
      const int offset = part_begin_[part];
      part_cells_[part].for_runs(x[j], r, [&](int s0, int s1) { runs_.push_back({offset + s0, offset + s1}); });
    };
    take(kLocalLiquid);
    seg.ghost = static_cast<int>(runs_.size());
    if (j < nlocal) take(kGhostLiquid);
    seg.walls = static_cast<int>(runs_.size());
    take(kLocalWall);
    if (j < nlocal) take(kGhostWall);
    seg.end = static_cast<int>(runs_.size());
    if (seg.end > seg.begin) segments_.push_back(seg);
  }
  candidates_built_ = neighbor->lastcall;
  candidates_nall_ = nall;
}

// eps_a = 1 - sum_j W(r_aj, h_c) V_j, floored at epsmin (eq. 6 of the paper). The same
// pass lists this step's pairs within the support (a third of the runs' slots in the 4 g
// cell) for the grain-force and reaction passes.
void FixSphdemCouple::compute_porosity() {
  if (atom->nmax > nmax_) grow_arrays(atom->nmax);
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  pairs_step_ = update->ntimestep;
  pairs_nall_ = nall;
  if (!fluid_->has_fluid_atoms()) {  // dry: no fluid to hold a porosity, no coupling pairs
    segments_.clear();
    frame_.clear();
    for (int &begin : part_begin_) begin = 0;
    candidates_built_ = -1;  // found again once there is fluid
    return;
  }
  if (candidates_built_ != neighbor->lastcall || candidates_nall_ != nall) build_candidates();
  double **x = atom->x;
  const int *mask = atom->mask;
  const double *radius = atom->radius;
  const int nslots = static_cast<int>(frame_.size());
  frame_x_.resize(3 * static_cast<size_t>(nslots));
  for (int s = 0; s < nslots; s++)
    for (int d = 0; d < 3; d++) frame_x_[static_cast<size_t>(d) * nslots + s] = x[frame_[s]][d];
  frame_sum_.assign(nslots, 0.0);
  double *solid = frame_sum_.data();
  // room for every candidate: the pairs are stored without a branch, each write kept only
  // when the pair is within the support
  size_t slots_in_runs = 0;
  for (const Run &run : runs_) slots_in_runs += run.end - run.begin;
  pair_slot_.resize(slots_in_runs);
  pair_w_.resize(slots_in_runs);
  pairs_.resize(segments_.size());
  int *pslot = pair_slot_.data();
  double *pw = pair_w_.data();
  int npairs = 0;
  for (size_t g = 0; g < segments_.size(); g++) {
    const GrainSegment &seg = segments_[g];
    const int j = seg.grain;
    const double volume = (4.0 / 3.0) * fluids::sph::kPi * radius[j] * radius[j] * radius[j];
    PairRange &range = pairs_[g];
    range.begin = npairs;
    for (int q = seg.begin; q < seg.end; q++) {
      if (q == seg.ghost) range.ghost = npairs;
      if (q == seg.walls) range.walls = npairs;
      const Run &run = runs_[q];
      const double *w = run_weights(run, x[j]);  // w[s - run.begin] for slot s
      for (int s = run.begin; s < run.end; s++) solid[s] += w[s - run.begin] * volume;  // vectorised
      for (int s = run.begin; s < run.end; s++) {
        pslot[npairs] = s;
        pw[npairs] = w[s - run.begin];
        npairs += w[s - run.begin] > 0.0;
      }
    }
    if (seg.ghost == seg.end) range.ghost = npairs;
    if (seg.walls == seg.end) range.walls = npairs;
    range.end = npairs;
  }
  const int fluidbit = fluid_->groupbit;
  for (int a = 0; a < nlocal; a++)
    if (mask[a] & fluidbit) porosity_[a] = 1.0;  // no grain near
  auto set_porosity = [&](FramePart part) {
    for (int s = part_begin_[part]; s < part_begin_[part + 1]; s++)
      porosity_[frame_[s]] = std::fmax(1.0 - solid[s], epsmin_);
  };
  set_porosity(kLocalLiquid);
  set_porosity(kLocalWall);

  comm_mode_ = COMM_POROSITY;
  comm->forward_comm_fix(this);
  if (two_way_) fluid_->model().set_porosity(fluid_->atoms(), porosity_);
}

// W(r, h_c) from the grain at grain_x over a run's slots, into a scratch buffer.
const double *FixSphdemCouple::run_weights(const Run &run, const double *grain_x) {
  const int n = run.end - run.begin, nslots = static_cast<int>(frame_.size());
  if (static_cast<int>(run_w_.size()) < n) run_w_.resize(n);
  const double *px = frame_x_.data() + run.begin;
  fluids::sph::kernel_values<WendlandC2>(n, px, px + nslots, px + 2 * static_cast<size_t>(nslots), grain_x,
                                         1.0 / hc_, run_w_.data());
  return run_w_.data();
}

void FixSphdemCouple::post_force(int) {
  if (fluid_->substeps() > 1) add_grain_velocities();
  if (!fluid_->fluid_step()) return;
  const double t0 = MPI_Wtime();
  const bool wet = fluid_->has_fluid_atoms();
  if (wet) fluid_->communicate(FixSphdemFluid::COMM_FORCE);
  // positions are those of pre_force; a list from another step (a fix that moved or
  // inserted atoms in between) is found again
  if (!pairs_current()) compute_porosity();
  // dry, this only clears the grains' fluid forces and the outputs (no pairs)
  if (drag_ == fluids::sph::DragKind::Stokes) grain_forces<fluids::sph::StokesDrag>();
  else grain_forces<fluids::sph::DiFeliceDrag>();
  if (two_way_ && wet) reaction_forces();
  if (wet) fluid_->add_coupling_seconds(MPI_Wtime() - t0);
}

// Substeps: each grain's velocity summed over the steps since the last fluid step. These
// are the half-step velocities, so their mean is the grain's displacement over the interval
// by its time: the grain's motion over the fluid step, as the liquid's drift velocity is.
// The velocity at the fluid step itself would carry the sawtooth of the fast forces (gravity
// for N - 1 steps, then the drag's impulse): a settling grain's drag would see its speed
// (N - 1) dt g / 2 above its mean, and it would settle that much slower.
void FixSphdemCouple::add_grain_velocities() {
  const int nlocal = atom->nlocal;
  double **v = atom->v;
  for (int j = 0; j < nlocal; j++)
    if (atom->mask[j] & groupbit) {
      double *acc = grain_state_[j] + kVelocitySum;
      for (int c = 0; c < 3; c++) acc[c] += v[j][c];
      grain_state_[j][kVelocityCount] += 1.0;
    }
}

// Fluid force on each local grain j (eq. 13):
//   f_j = chi(S_j) [ V_j <-grad P + div tau>_j + f_d(eps_j, u_f - u_j) ],
// with Shepard averages <q>_j = sum_b V_b q_b W_jb(h_c) / S_j, S_j = sum_b V_b W_jb(h_c),
// and (-grad P + div tau)_b = fsph_b / V_b from the SPH sums of pair sphdem.
template <class Drag> void FixSphdemCouple::grain_forces() {
  const int nlocal = atom->nlocal;
  double **v = atom->v, **f = atom->f;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const fluids::sph::SphFields &fluid = fluid_->model().fields();
  const double *rho = fluid.rho.data();
  const double *fsph = fluid.fsph.data();
  const double mu = fluid_->mu(), rho_f = fluid_->rho0();
  double total[3] = {0, 0, 0}, umax = 0.0, emin = 1.0, rate = 0.0;
  // substeps: the grain's fluid force is an impulse for the steps to the next fluid step,
  // beside its contacts and gravity at every step (the liquid's side is weighted by the
  // fluid fix, with all its forces)
  const double weight = fluid_->fluid_weight();

  // per local grain: S, eps S, (u S)[3], (g S)[3] with g the kernel sum of fsph, and
  // S_wall, the boundary particles' share of the kernel
  constexpr int kSums = 9, kWall = 8;
  grain_sums_.assign(static_cast<size_t>(kSums) * nlocal, 0.0);
  // the liquid's side packed in frame order (the reaction reuses V and V v)
  const int nslots = static_cast<int>(frame_.size());
  frame_q_.resize(static_cast<size_t>(kFrameQ) * nslots);
  for (int s = 0; s < nslots; s++) {
    const int b = frame_[s];
    double *q = &frame_q_[static_cast<size_t>(kFrameQ) * s];
    q[0] = rmass[b] / rho[b];
    q[1] = q[0] * porosity_[b];
    for (int d = 0; d < 3; d++) {
      q[2 + d] = q[0] * v[b][d];
      q[5 + d] = fsph[3 * static_cast<size_t>(b) + d];
    }
  }
  const double *q = frame_q_.data(), *w = pair_w_.data();
  const int *slot = pair_slot_.data();
  for (size_t g = 0; g < segments_.size(); g++) {
    const int j = segments_[g].grain;
    if (j >= nlocal) continue;
    const PairRange &range = pairs_[g];
    double acc[kSums] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    for (int k = range.begin; k < range.walls; k++) {
      const double *qb = q + static_cast<size_t>(kFrameQ) * slot[k];
      for (int c = 0; c < kFrameQ; c++) acc[c] += w[k] * qb[c];
    }
    for (int k = range.walls; k < range.end; k++) acc[kWall] += w[k] * q[static_cast<size_t>(kFrameQ) * slot[k]];
    for (int c = 0; c < kSums; c++) grain_sums_[static_cast<size_t>(kSums) * j + c] = acc[c];
  }

  for (int j = 0; j < nlocal; j++) {
    if (!(atom->mask[j] & groupbit)) continue;
    const double *acc = &grain_sums_[static_cast<size_t>(kSums) * j];
    const double S = acc[0];
    double *out = grain_out_[j];
    for (int c = 0; c < kReactionCols; c++) reaction_[j][c] = 0.0;
    for (int c = 0; c < kGrainCols; c++) out[c] = 0.0;
    // substeps: the grain's mean velocity over this interval (add_grain_velocities); taken
    // and cleared for a dry grain too, so that the first interval in which liquid reaches
    // it sees that interval's mean, not the mean since the run began
    double *prev = grain_state_[j];
    double vj[3] = {v[j][0], v[j][1], v[j][2]};
    if (prev[kVelocityCount] > 0.0) {
      for (int c = 0; c < 3; c++) {
        vj[c] = prev[kVelocitySum + c] / prev[kVelocityCount];
        prev[kVelocitySum + c] = 0.0;
      }
      prev[kVelocityCount] = 0.0;
    }
    if (S < 1e-12) continue;  // no fluid near this grain
    const double inv = 1.0 / S;
    const double eps = acc[1] * inv;
    double u[3], g[3];
    for (int d = 0; d < 3; d++) {
      u[d] = acc[2 + d] * inv;
      g[d] = acc[5 + d] * inv;
    }
    // Velocities here are half-step values (velocity Verlet); the drag belongs to the
    // end of the step. Extrapolate the slip by half a step from the previous step's
    // slip, which makes the drag second order in dt instead of lagging by dt/2. With
    // substeps both sides are means over the fluid step and the step is the fluid's.
    double slip[3] = {u[0] - vj[0], u[1] - vj[1], u[2] - vj[2]};
    const bool has_prev = prev[kSlipStep] == static_cast<double>(update->ntimestep - fluid_->substeps());
    for (int c = 0; c < 3; c++) {
      const double now = slip[c];
      if (has_prev) slip[c] = now + 0.5 * (now - prev[kSlip + c]);
      prev[kSlip + c] = now;
    }
    prev[kSlipStep] = static_cast<double>(update->ntimestep);
    const double slip_mag = std::sqrt(slip[0] * slip[0] + slip[1] * slip[1] + slip[2] * slip[2]);
    const double d = 2.0 * radius[j];
    const double beta = Drag::beta({eps, slip_mag, d, mu, rho_f});
    const double volume = (4.0 / 3.0) * fluids::sph::kPi * radius[j] * radius[j] * radius[j];
    const double chi = immersion(S, acc[kWall]);
    for (int c = 0; c < 3; c++) {
      const double drag = chi * beta * slip[c];
      const double fc = chi * volume * g[c] + drag;
      f[j][c] += weight * fc;
      out[c] = fc;
      out[3 + c] = drag;
      out[7 + c] = u[c];
      reaction_[j][c] = fc * inv;
      reaction_[j][4 + c] = u[c];
      total[c] += fc;
    }
    reaction_[j][3] = local_reaction_ ? chi * beta * inv : 0.0;
    out[6] = eps;
    // Relative velocity of the grain and the liquid in its pores relaxes at
    // beta (1/m_p + 1/m_f), m_f = eps rho_f V_p/(1 - eps) the liquid per grain in a uniform
    // pack (the reaction's row sum over the liquid: n beta / (eps rho_f), n = (1-eps)/V_p).
    // In a dense pack the liquid's side dominates: 5.8x the grain's at eps 0.3, rho_p 2500.
    rate = std::fmax(rate, chi * beta * (1.0 / rmass[j] + (1.0 - eps) / (eps * rho_f * volume)));
    umax = std::fmax(umax, std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
    emin = std::fmin(emin, eps);
  }
  MPI_Allreduce(total, total_force_, 3, MPI_DOUBLE, MPI_SUM, world);
  // one reduction for the three extremes (the smallest porosity as the largest -eps)
  double loc_max[3] = {umax, rate, -emin}, glob_max[3];
  MPI_Allreduce(loc_max, glob_max, 3, MPI_DOUBLE, MPI_MAX, world);
  max_fluid_speed_ = glob_max[0];
  drag_rate_max_ = glob_max[1];
  min_eps_ = -glob_max[2];
}

// Equal and opposite reaction (eq. 14), with the drag taken on each liquid atom's own slip:
//   f_a = -(m_a/rho_a) sum_j W_aj(h_c) [ f_j/S_j + (chi beta_j/S_j) (u_a - u_j) ],
// u_j the kernel mean of the liquid velocity at grain j. The added term sums to zero over
// the liquid of each kernel (u_j is that mean), so the total still returns exactly -f_j and
// the grain's force is the paper's; but the liquid's velocity fluctuations about the grains
// within a kernel are braked at the local drag rate too. With the mean slip alone (eq. 14 as
// published, `reaction mean`, where the coefficient is 0) they are free: liquid spreading
// into dry pores, where no pressure holds it together, keeps the jet's speed as a random
// motion of ~1 m/s and sprays through the bed instead of seeping (docs/theory.md).
void FixSphdemCouple::reaction_forces() {
  comm_mode_ = COMM_REACTION;
  comm->forward_comm_fix(this);
  // V_a and V_a u_a are frame_q_'s, packed by grain_forces at this step; local liquid is
  // the frame's first part
  const double *q = frame_q_.data();
  const int nliquid = part_begin_[kLocalLiquid + 1];
  frame_sum_.assign(3 * static_cast<size_t>(nliquid), 0.0);
  double *fs = frame_sum_.data();
  const double *w = pair_w_.data();
  const int *slot = pair_slot_.data();
  for (size_t g = 0; g < segments_.size(); g++) {
    const double *rj = reaction_[segments_[g].grain];
    for (int k = pairs_[g].begin; k < pairs_[g].ghost; k++) {  // local liquid only
      const int s = slot[k];
      const double *qa = q + static_cast<size_t>(kFrameQ) * s;
      for (int c = 0; c < 3; c++) fs[3 * s + c] += w[k] * (qa[0] * (rj[c] - rj[3] * rj[4 + c]) + rj[3] * qa[2 + c]);
    }
  }
  double **f = atom->f;
  for (int s = 0; s < nliquid; s++)
    for (int c = 0; c < 3; c++) f[frame_[s]][c] -= fs[3 * s + c];
}

// Smallest drag relaxation limit t_d/5 over the grains, t_d = rho_p d^2/(18 mu).
double FixSphdemCouple::drag_time_limit() {
  double loc = 1e300, glob = 1e300;
  const double mu = fluid_ ? fluid_->mu() : 0.0;
  if (mu <= 0.0) return 1e300;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double r = atom->radius[i];
    const double rho_p = atom->rmass[i] / ((4.0 / 3.0) * fluids::sph::kPi * r * r * r);
    loc = std::fmin(loc, 0.2 * fluids::sph::drag_relaxation_time(rho_p, 2.0 * r, mu));
  }
  MPI_Allreduce(&loc, &glob, 1, MPI_DOUBLE, MPI_MIN, world);
  return glob;
}

double FixSphdemCouple::compute_vector(int n) {
  if (n < 3) return total_force_[n];
  if (n == 3) return max_fluid_speed_;
  return min_eps_;
}

int FixSphdemCouple::pack_comm(int n, int *list, double *buf, int, int *) {
  int m = 0;
  if (comm_mode_ == COMM_POROSITY) {
    for (int k = 0; k < n; k++) buf[m++] = porosity_[list[k]];
    return 1;
  }
  if (comm_mode_ == COMM_WET_WALLS) {
    for (int k = 0; k < n; k++) buf[m++] = wet_wall_[list[k]];
    return 1;
  }
  for (int k = 0; k < n; k++)
    for (int c = 0; c < kReactionCols; c++) buf[m++] = reaction_[list[k]][c];
  return kReactionCols;
}

void FixSphdemCouple::unpack_comm(int n, int first, double *buf) {
  int m = 0;
  const int last = first + n;
  if (comm_mode_ == COMM_POROSITY) {
    for (int i = first; i < last; i++) porosity_[i] = buf[m++];
    return;
  }
  if (comm_mode_ == COMM_WET_WALLS) {
    for (int i = first; i < last; i++) wet_wall_[i] = buf[m++];
    return;
  }
  for (int i = first; i < last; i++)
    for (int c = 0; c < kReactionCols; c++) reaction_[i][c] = buf[m++];
}

// Reverse communication carries only the wet-wall flags: a ghost wall flagged here is
// flagged on its owner.
int FixSphdemCouple::pack_reverse_comm(int n, int first, double *buf) {
  for (int k = 0; k < n; k++) buf[k] = wet_wall_[first + k];
  return 1;
}

void FixSphdemCouple::unpack_reverse_comm(int n, int *list, double *buf) {
  for (int k = 0; k < n; k++)
    if (buf[k] > 0.0) wet_wall_[list[k]] = 1.0;
}

void FixSphdemCouple::grow_arrays(int nmax) {
  memory->grow(porosity_, nmax, "sphdem/couple:porosity");
  memory->grow(grain_out_, nmax, kGrainCols, "sphdem/couple:grain_out");
  memory->grow(reaction_, nmax, kReactionCols, "sphdem/couple:reaction");
  memory->grow(grain_state_, nmax, kGrainState, "sphdem/couple:grain_state");
  for (int i = nmax_; i < nmax; i++) {
    porosity_[i] = 1.0;
    for (int c = 0; c < kGrainCols; c++) grain_out_[i][c] = 0.0;
    for (int c = 0; c < kReactionCols; c++) reaction_[i][c] = 0.0;
    for (int c = 0; c < kGrainState; c++) grain_state_[i][c] = 0.0;
    grain_state_[i][kSlipStep] = -1.0;
  }
  nmax_ = nmax;
  array_atom = grain_out_;
}

void FixSphdemCouple::copy_arrays(int i, int j, int) {
  porosity_[j] = porosity_[i];
  for (int c = 0; c < kGrainCols; c++) grain_out_[j][c] = grain_out_[i][c];
  for (int c = 0; c < kGrainState; c++) grain_state_[j][c] = grain_state_[i][c];
}

int FixSphdemCouple::pack_exchange(int i, double *buf) {
  for (int c = 0; c < kGrainState; c++) buf[c] = grain_state_[i][c];
  return kGrainState;
}

// Per grain: the last fluid step's slip and, with substeps, the velocity sum since (a restart
// between two fluid steps continues the interval's mean).
int FixSphdemCouple::pack_restart(int i, double *buf) {
  buf[0] = 1 + kGrainState;
  for (int c = 0; c < kGrainState; c++) buf[1 + c] = grain_state_[i][c];
  return 1 + kGrainState;
}

// The coupling width goes into the restart file: the continued run keeps the same field.
void FixSphdemCouple::write_restart(FILE *fp) {
  if (comm->me != 0) return;
  const double list[1] = {hc_};
  const int size = sizeof(list);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 1, fp);
}

void FixSphdemCouple::restart(char *buf) {
  const double stored = reinterpret_cast<double *>(buf)[0];
  if (!hc_user_) hc_ = stored;
}

void FixSphdemCouple::unpack_restart(int nlocal, int nth) {
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  // files written before the velocity sums hold the slip alone
  const int stored = static_cast<int>(extra[nlocal][m]) - 1;
  for (int c = 0; c < kGrainState; c++) grain_state_[nlocal][c] = c < stored ? extra[nlocal][m + 1 + c] : 0.0;
}

int FixSphdemCouple::unpack_exchange(int nlocal, double *buf) {
  for (int c = 0; c < kGrainState; c++) grain_state_[nlocal][c] = buf[c];
  return kGrainState;
}

double FixSphdemCouple::memory_usage() {
  return static_cast<double>(nmax_) * (1 + kGrainCols + kReactionCols + kGrainState) * sizeof(double) +
         static_cast<double>(runs_.capacity()) * sizeof(Run) +
         static_cast<double>(pair_slot_.capacity()) * (sizeof(int) + sizeof(double)) +
         static_cast<double>(frame_.capacity()) * (sizeof(int) + (4 + kFrameQ) * sizeof(double)) +
         static_cast<double>(segments_.capacity()) * sizeof(GrainSegment) +
         static_cast<double>(grain_sums_.capacity()) * sizeof(double);
}
