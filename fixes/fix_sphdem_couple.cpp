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
#include "core/sph/self_induced.h"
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

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
constexpr int kGrainCols = fluids::sph::GrainCoupling::kOutCols;
constexpr int kSurfaceSums = fluids::sph::GrainCoupling::kSurfaceSums;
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
      if (!strcmp(arg[iarg + 1], "one-way")) options_.two_way = false;
      else if (!strcmp(arg[iarg + 1], "two-way")) options_.two_way = true;
      else fail("keyword 'coupling' must be one-way or two-way (got '%s')", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(key, "reaction")) {
      if (iarg + 1 >= narg) fail("keyword 'reaction' needs local, mean or residual");
      if (!strcmp(arg[iarg + 1], "local")) options_.reaction = fluids::sph::ReactionKind::Local;
      else if (!strcmp(arg[iarg + 1], "mean")) options_.reaction = fluids::sph::ReactionKind::Mean;
      else if (!strcmp(arg[iarg + 1], "residual")) options_.reaction = fluids::sph::ReactionKind::Residual;
      else fail("keyword 'reaction' must be local, mean or residual (got '%s')", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(key, "drag")) {
      if (iarg + 1 >= narg) fail("keyword 'drag' needs stokes or difelice");
      if (!strcmp(arg[iarg + 1], "stokes")) options_.drag = fluids::sph::DragKind::Stokes;
      else if (!strcmp(arg[iarg + 1], "difelice")) options_.drag = fluids::sph::DragKind::DiFelice;
      else fail("keyword 'drag' must be stokes or difelice (got '%s')", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(key, "kernel")) {
      // the coupling's own kernel (porosity, interpolation at grains, the reaction's spread),
      // independent of pair sphdem's: the published model smooths with one kernel for both
      if (iarg + 1 >= narg) fail("keyword 'kernel' needs wendland or cubicspline");
      if (!strcmp(arg[iarg + 1], "wendland")) options_.kernel = fluids::sph::KernelKind::Wendland;
      else if (!strcmp(arg[iarg + 1], "cubicspline")) options_.kernel = fluids::sph::KernelKind::CubicSpline;
      else fail("keyword 'kernel' must be wendland or cubicspline (got '%s')", arg[iarg + 1]);
      kernel_user_ = true;
      iarg += 2;
    } else if (!strcmp(key, "hc")) {
      options_.hc = number(iarg + 1, key);
      if (!(options_.hc > 0.0)) fail("keyword 'hc' must be positive (got %s)", arg[iarg + 1]);
      hc_user_ = true;
      iarg += 2;
    } else if (!strcmp(key, "epsmin")) {
      options_.epsmin = number(iarg + 1, key);
      if (!(options_.epsmin > 0.0 && options_.epsmin < 1.0)) fail("keyword 'epsmin' must lie in (0,1) (got %s)", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(key, "resolution_check")) {
      if (iarg + 1 >= narg || (strcmp(arg[iarg + 1], "yes") && strcmp(arg[iarg + 1], "no")))
        fail("keyword 'resolution_check' must be yes or no");
      resolution_check_ = !strcmp(arg[iarg + 1], "yes");
      iarg += 2;
    } else if (!strcmp(key, "capillary")) {
      // capillary no | capillary SIGMA ANGLE | capillary SIGMA peratomtype: the pores' wetting
      // energy (docs/theory.md); peratomtype takes each grain's angle from its type, in
      // LIGGGHTS's own fix property/global contactAngle peratomtype (degrees)
      if (iarg + 1 < narg && !strcmp(arg[iarg + 1], "no")) {
        options_.capillary.on = false;
        iarg += 2;
        continue;
      }
      if (iarg + 2 >= narg) fail("keyword 'capillary' needs no, or the surface tension SIGMA (N/m) and the contact angle (degrees)");
      options_.capillary.sigma = number(iarg + 1, key);
      if (!(options_.capillary.sigma > 0.0)) fail("keyword 'capillary': the surface tension must be positive (got %s)", arg[iarg + 1]);
      angle_per_type_ = !strcmp(arg[iarg + 2], "peratomtype");
      if (!angle_per_type_) {
        options_.capillary.angle = number(iarg + 2, key);
        if (!(options_.capillary.angle >= 0.0 && options_.capillary.angle <= 180.0))
          fail("keyword 'capillary': the contact angle must lie in [0,180] degrees (got %s)", arg[iarg + 2]);
      }
      options_.capillary.on = true;
      iarg += 3;
    } else if (!strcmp(key, "relative_permeability")) {
      // relative_permeability no | irmay: the drag of partly wetted grains (docs/theory.md)
      if (iarg + 1 >= narg) fail("keyword 'relative_permeability' needs no or irmay");
      if (!strcmp(arg[iarg + 1], "irmay")) options_.relative_permeability = true;
      else if (!strcmp(arg[iarg + 1], "no")) options_.relative_permeability = false;
      else fail("keyword 'relative_permeability' must be no or irmay (got '%s')", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(key, "interface")) {
      // interface no | yes: the grains' liquid-gas interface energy at the liquid's free surface
      if (iarg + 1 >= narg) fail("keyword 'interface' needs yes or no");
      if (!strcmp(arg[iarg + 1], "yes")) options_.capillary.interface = true;
      else if (!strcmp(arg[iarg + 1], "no")) options_.capillary.interface = false;
      else fail("keyword 'interface' must be yes or no (got '%s')", arg[iarg + 1]);
      iarg += 2;
    } else fail("unknown keyword '%s'", key);
  }
  // The residual reaction's fit costs a pass and 12 columns per grain for the liquid's side
  // alone: one-way, the liquid feels no reaction and it would change nothing.
  if (options_.reaction == fluids::sph::ReactionKind::Residual && !options_.two_way)
    fail("keyword 'reaction residual' needs 'coupling two-way' (got one-way): it is the form of the grains' "
         "reaction on the liquid, which one-way coupling does not apply");
  // The interface energy is sigma times the liquid-gas area a grain removes, and its minimum
  // is set by the wetting energy of the grain's cap, which is capillary's: it needs both.
  if (options_.capillary.interface && !options_.capillary.on)
    fail("keyword 'interface yes' needs 'capillary SIGMA ANGLE' (the surface tension and the grains' contact "
         "angle, whose wetting energy sets where a grain sits in the interface)");
  if (options_.capillary.interface && !options_.two_way)
    fail("keyword 'interface yes' needs 'coupling two-way' (got one-way): the interface holds a grain by pulling "
         "on the liquid, which feels the opposite through the reaction");
  // The wetting forces act on the liquid through the reaction: without it the liquid would
  // feel no suction and the grains alone would be pulled.
  if (options_.capillary.on && !options_.two_way)
    fail("keyword 'capillary' needs 'coupling two-way' (got one-way): the pores' suction acts on the liquid "
         "through the reaction");
  if (!atom->radius_flag || !atom->rmass_flag) fail("needs atom_style granular (radius and mass)");
  core_.configure(options_);

  vector_flag = 1;
  size_vector = 5;
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = kGrainCols;
  peratom_freq = 1;
  reaction_cols_ = fluids::sph::GrainCoupling::reaction_cols(options_);
  comm_forward = reaction_cols_;
  comm_reverse = kSurfaceSums;  // the wet-wall flags; the interface's surface sums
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

  // Default kernel: pair sphdem's (its init_style ran before this init), so that a script
  // that picks one kernel gets it for the fluid and the coupling alike.
  if (!kernel_user_) options_.kernel = fluid_->model().options().kernel;

  // Default coupling width: the fluid's largest initial smoothing length, found at the first
  // run with fluid and kept (a later run, or a restart, must not move the porosity field).
  if (!hc_user_ && !(options_.hc > 0.0)) {
    double hloc = 0.0, hall = 0.0;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & fluid_->groupbit)
        hloc = std::fmax(hloc, fluid_->smoothing_length(atom->rmass[i], fluid_->model().fields().rho[i]));
    MPI_Allreduce(&hloc, &hall, 1, MPI_DOUBLE, MPI_MAX, world);
    options_.hc = hall;
  }
  if (angle_per_type_) read_type_angles();
  core_.configure(options_, fluid_->model().rho0());  // the drag law, reaction and kernel resolved for this run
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

// `capillary SIGMA peratomtype`: the grains' contact angles by atom type from LIGGGHTS's
// fix property/global contactAngle peratomtype (degrees, the property its liquid-bridge
// cohesion models read), found at each init so that the script may define it after this fix.
void FixSphdemCouple::read_type_angles() {
  const int ntypes = atom->ntypes;
  Fix *property = modify->find_fix_property("contactAngle", "property/global", "peratomtype", 0, 0, style, false);
  if (!property)
    fail("keyword 'capillary %g peratomtype' needs the grains' angles by type: fix ID all property/global "
         "contactAngle peratomtype A1 ... A%d (degrees, one per atom type)",
         options_.capillary.sigma, ntypes);
  if (property->size_vector < ntypes)
    fail("keyword 'capillary %g peratomtype': fix property/global contactAngle holds %d value(s), the box has %d "
         "atom types: atom type %d has no contact angle",
         options_.capillary.sigma, property->size_vector, ntypes, property->size_vector + 1);
  options_.capillary.type_angle.assign(ntypes + 1, 0.0);
  for (int t = 1; t <= ntypes; t++) {
    const double angle = property->compute_vector(t - 1);
    if (!(angle >= 0.0 && angle <= 180.0))
      fail("keyword 'capillary %g peratomtype': fix property/global contactAngle gives atom type %d the angle %g: "
           "it must lie in [0,180] degrees",
           options_.capillary.sigma, t, angle);
    options_.capillary.type_angle[t] = angle;
  }
}

// Over every grain present: the largest diameter against hc (the error and the once-only
// two-way warning) and no grain in the fluid group. At init (the grains of the script so
// far) and during a run when grains may have arrived: the error then names the step.
void FixSphdemCouple::check_grains(bool at_init) {
  grains_checked_ = fluid_->coupled_grains();
  // largest grain diameter, grains in the fluid group, largest relaxation time rho_p d^2 (/18 mu)
  double loc[3] = {0.0, 0.0, 0.0}, all[3];
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) {
      const double d = 2.0 * atom->radius[i];
      loc[0] = std::fmax(loc[0], d);
      if (atom->mask[i] & fluid_->groupbit) loc[1] = 1.0;
      if (d > 0.0) loc[2] = std::fmax(loc[2], atom->rmass[i] / (M_PI / 6.0 * d * d * d) * d * d);
    }
  MPI_Allreduce(loc, all, 3, MPI_DOUBLE, MPI_MAX, world);
  const double dmax = all[0];
  char when[128] = "";
  if (!at_init)
    snprintf(when, sizeof(when), " at step " BIGINT_FORMAT " (grains that arrived during the run)",
             update->ntimestep);
  // A grain group that contains fluid atoms is a script error (it would drag itself).
  if (all[1] > 0.0)
    fail("group '%s' shares atoms with the fluid group '%s' of fix %s%s: grains and fluid must be distinct",
         group->names[igroup], group->names[fluid_->igroup], fluid_id_, when);
  const double hc = options_.hc;
  if (resolution_check_ && dmax > 0.0 && hc < 2.0 * dmax * (1.0 - 1e-9))
    fail("coupling width hc = %g is below 2 d = %g (largest grain diameter, d = %g)%s: the porosity field is not "
         "smooth and the drag is wrong by ~(d/h)^3 (Robinson et al. 2014 need h >= 2d); raise hc or the fluid's h, "
         "or add 'resolution_check no' to accept the error",
         hc, 2.0 * dmax, dmax, when);
  // Two-way: the reaction, spread over the coupling kernel, drags the fluid at the grain
  // along. An isolated grain's error after 10 relaxation times, from the kernel's viscous
  // time against that span (core/sph/self_induced.h, docs/theory.md): ~3% (3 d/h_c)^3 in
  // water, ~0.23 d/h_c in a gas, where h_c would have to be ~23 d for 1%.
  const double mu = fluid_->model().mu(), nu = mu / fluid_->model().rho0();
  const double t_relax = mu > 0.0 ? all[2] / (18.0 * mu) : 0.0;
  const double t_window = 10.0 * t_relax;
  const double self_error = dmax > 0.0 && mu > 0.0 ? fluids::sph::self_induced_error(dmax, hc, nu, t_window) : 0.0;
  if (options_.two_way && self_error > kSelfInducedLimit && !warned_dilute_) {
    warned_dilute_ = true;  // once per fix, not at every run nor at every insertion
    if (comm->me == 0) {
      const double hc_needed = fluids::sph::coupling_width_for(dmax, hc, nu, t_window, kSelfInducedLimit);
      char msg[900];
      snprintf(msg, sizeof(msg),
               "Fix sphdem/couple (id %s): two-way coupling with hc = %g (d = %g)%s: an isolated grain drags the "
               "fluid it feels along and settles about %.1f%% fast by 10 t_d (t_d = %g s; the kernel's viscous time "
               "hc^2/nu = %g s): use hc >= %g = %.1f d for %.0f%%, or 'coupling one-way' for dilute grains",
               id, hc, dmax, when, 100.0 * self_error, t_relax, hc * hc / nu, hc_needed, hc_needed / dmax,
               100.0 * kSelfInducedLimit);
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
  return options_.hc > 0.0 ? 2.0 * core_.reach(neighbor->skin) : 0.0;
}

void FixSphdemCouple::setup_pre_force(int) { compute_porosity(); }
void FixSphdemCouple::pre_force(int) {
  if (!fluid_->fluid_step()) return;  // substeps: the coupling is a fluid force
  const double t0 = MPI_Wtime();
  compute_porosity();
  if (fluid_->has_fluid_atoms()) fluid_->add_coupling_seconds(MPI_Wtime() - t0);
}

fluids::sph::AtomView FixSphdemCouple::atoms() const { return fluid_->atoms(); }
fluids::sph::GrainView FixSphdemCouple::grains() const { return {groupbit, atom->radius, atom->type}; }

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

// The core's frame and candidate runs (support + LIGGGHTS's neighbour skin), found again at
// each re-neighbouring: mobile liquid and the wet walls.
void FixSphdemCouple::build_candidates() {
  mark_wet_walls();
  core_.build_frame(atoms(), grains(), wet_wall_.data(), neighbor->skin);
  candidates_built_ = neighbor->lastcall;
  candidates_nall_ = atom->nlocal + atom->nghost;
}

// The porosity of the fluid atoms from the grains (the core's pass, which also lists this
// step's pairs for the grain-force and reaction passes), then to the ghosts and, two-way,
// into the fluid's EOS.
void FixSphdemCouple::compute_porosity() {
  if (atom->nmax > nmax_) grow_arrays(atom->nmax);
  const int nall = atom->nlocal + atom->nghost;
  pairs_step_ = update->ntimestep;
  pairs_nall_ = nall;
  if (!fluid_->has_fluid_atoms()) {  // dry: no fluid to hold a porosity, no coupling pairs
    core_.clear();
    candidates_built_ = -1;  // found again once there is fluid
    return;
  }
  if (candidates_built_ != neighbor->lastcall || candidates_nall_ != nall) build_candidates();
  core_.porosity(atoms(), grains(), porosity_);
  comm_mode_ = COMM_POROSITY;
  comm->forward_comm_fix(this);
  if (options_.two_way) fluid_->model().set_porosity(fluid_->atoms(), porosity_);
  if (options_.two_way && fluid_->model().options().mixture_continuity) {
    solid_flux_.resize(3 * static_cast<size_t>(atom->nmax));
    core_.solid_flux(atoms(), grains(), solid_flux_.data());
    comm_mode_ = COMM_SOLID_FLUX;
    comm->forward_comm_fix(this);
    fluid_->model().set_solid_flux(fluid_->atoms(), solid_flux_.data());
  }
}

// A run's first half-kick takes setup's forces, so setup gives the grains (and, two-way, the
// liquid) the coupling's forces too; without them every `run` command and every restart cost
// the grains half a step of buoyancy and drag (a settling grain's velocity was 1.9e-5 m/s off
// after a second `run` in a 20-step box). Where the run continues another (a second `run`, a
// restart) the grains' state holds this step's slip, and the force is the one the last step
// made; a setup between two fluid steps (substeps) adds nothing, as the last fluid step's
// impulse still covers it. No grain velocity is summed here: the step's was.
void FixSphdemCouple::setup(int) {
  if (fluid_->setup_inside_interval()) return;
  couple(true);
}

void FixSphdemCouple::post_force(int) {
  if (fluid_->substeps() > 1) core_.add_grain_velocities(atoms(), grains(), grain_state_);
  if (!fluid_->fluid_step()) return;
  couple(false);
}

void FixSphdemCouple::couple(bool at_setup) {
  const double t0 = MPI_Wtime();
  const bool wet = fluid_->has_fluid_atoms();
  if (wet) fluid_->communicate(FixSphdemFluid::COMM_FORCE);
  // positions are those of pre_force; a list from another step (a fix that moved or
  // inserted atoms in between) is found again
  if (!pairs_current()) compute_porosity();
  // dry, this only clears the grains' fluid forces and the outputs (no pairs)
  const fluids::sph::GrainStep step{update->ntimestep, fluid_->substeps(),
                                    static_cast<double>(fluid_->fluid_weight()), update->dt, at_setup};
  const fluids::sph::GrainFigures local = core_.grain_forces(atoms(), grains(), fluid_->model(), arrays(), step);
  MPI_Allreduce(local.total, total_force_, 3, MPI_DOUBLE, MPI_SUM, world);
  // one reduction for the three extremes (the smallest porosity as the largest -eps)
  // and the liquid's smallest raw porosity, before the epsmin floor
  double loc_max[4] = {local.umax, local.rate, -local.emin, -core_.min_raw_porosity()}, glob_max[4];
  MPI_Allreduce(loc_max, glob_max, 4, MPI_DOUBLE, MPI_MAX, world);
  max_fluid_speed_ = glob_max[0];
  drag_rate_max_ = glob_max[1];
  min_eps_ = -glob_max[2];
  check_clamp(-glob_max[3]);
  if (options_.two_way && wet) reaction_forces();
  // the run's cost split leaves setup's evaluation out (fix sphdem/fluid starts its timers there)
  if (wet && !at_setup) fluid_->add_coupling_seconds(MPI_Wtime() - t0);
}

// Grains at the porosity clamp with the published reaction: where the grains fill more than
// 1 - epsmin of the liquid's kernel, the liquid sees epsmin (its mass and EOS) while the
// grains' pressure force and its reaction take their own volume fraction, 1 - raw porosity.
// With `reaction mean` the liquid's motion within a coupling kernel is free of drag there, and
// a held pack at the clamp is unstable: in.cpb_slab at raw porosity 0.30 grows from 3e-5 to
// 1.6e-2 m/s in 9 ms, and on without bound (docs/validation.md). The local reaction brakes
// that motion and the same pack comes to rest, and so does the residual one (its friction on
// the motion about the liquid's linear fit: 3.1e-5 m/s at 440 steps, as the local form); so
// the published form stops here, naming what to change, rather than blowing up silently.
void FixSphdemCouple::check_clamp(double raw_min) {
  if (!options_.two_way || options_.reaction != fluids::sph::ReactionKind::Mean || !(raw_min < options_.epsmin)) return;
  fail("the grains fill %.3g of the liquid's coupling kernel at step " BIGINT_FORMAT ", past the porosity clamp "
       "(raw porosity %.3g < epsmin %g), with 'reaction mean': the liquid sees epsmin while the grains' pressure "
       "force takes their own volume, and with the published reaction the liquid's motion within a kernel is free "
       "of drag there, so a pack at the clamp is unstable (a held slab at raw porosity 0.30 grows without bound, "
       "docs/validation.md); use 'reaction local' (the default), or a looser pack",
       1.0 - raw_min, update->ntimestep, raw_min, options_.epsmin);
}

// The equal and opposite reaction on the liquid (the core's pass), once the ghost grains
// have their coefficients.
void FixSphdemCouple::reaction_forces() {
  comm_mode_ = COMM_REACTION;
  comm->forward_comm_fix(this);
  const fluids::sph::SphFields &fl = fluid_->model().fields();
  const bool surface = options_.capillary.on && options_.capillary.interface && fluid_->model().needs_surface_normals();
  if (!surface) {
    core_.reaction(atoms(), reaction_);
    return;
  }
  // the interface's reaction on the liquid's surface (the CSF's colour gradient), and its
  // residual from every rank's sums of each grain (GrainCoupling::reaction)
  surface_sums_.resize(kSurfaceSums * static_cast<size_t>(atom->nmax));
  const fluids::sph::LiquidSurface liquid{fl.colour_grad.data(), fl.normal.data(), fl.colour.data(), fl.h.data(),
                                          &fluid_->model().csf().profile};
  core_.reaction(atoms(), reaction_, &liquid, surface_sums_.data());
  comm_mode_ = COMM_SURFACE_SUMS;
  comm->reverse_comm_fix(this);
  comm->forward_comm_fix(this);
  core_.surface_residual(atoms(), surface_sums_.data());
}

// Smallest drag relaxation limit t_d/5 over the grains, t_d = rho_p d^2/(18 mu).
double FixSphdemCouple::drag_time_limit() {
  double loc = 1e300, glob = 1e300;
  const double mu = fluid_ ? fluid_->mu() : 0.0;
  if (mu <= 0.0) return 1e300;
  loc = core_.drag_time_limit(atoms(), grains(), mu);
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
  if (comm_mode_ == COMM_SOLID_FLUX) {
    for (int k = 0; k < n; k++)
      for (int c = 0; c < 3; c++) buf[m++] = solid_flux_[3 * static_cast<size_t>(list[k]) + c];
    return 3;
  }
  if (comm_mode_ == COMM_SURFACE_SUMS) {
    for (int k = 0; k < n; k++)
      for (int c = 0; c < kSurfaceSums; c++) buf[m++] = surface_sums_[kSurfaceSums * static_cast<size_t>(list[k]) + c];
    return kSurfaceSums;
  }
  for (int k = 0; k < n; k++)
    for (int c = 0; c < reaction_cols_; c++) buf[m++] = reaction_[list[k]][c];
  return reaction_cols_;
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
  if (comm_mode_ == COMM_SOLID_FLUX) {
    for (int i = first; i < last; i++)
      for (int c = 0; c < 3; c++) solid_flux_[3 * static_cast<size_t>(i) + c] = buf[m++];
    return;
  }
  if (comm_mode_ == COMM_SURFACE_SUMS) {
    for (int i = first; i < last; i++)
      for (int c = 0; c < kSurfaceSums; c++) surface_sums_[kSurfaceSums * static_cast<size_t>(i) + c] = buf[m++];
    return;
  }
  for (int i = first; i < last; i++)
    for (int c = 0; c < reaction_cols_; c++) reaction_[i][c] = buf[m++];
}

// Reverse communication: the wet-wall flags (a ghost wall flagged here is flagged on its
// owner), and the interface's surface sums of the ghost grains (added into their owners').
int FixSphdemCouple::pack_reverse_comm(int n, int first, double *buf) {
  if (comm_mode_ == COMM_SURFACE_SUMS) {
    int m = 0;
    for (int k = 0; k < n; k++)
      for (int c = 0; c < kSurfaceSums; c++) buf[m++] = surface_sums_[kSurfaceSums * static_cast<size_t>(first + k) + c];
    return kSurfaceSums;
  }
  for (int k = 0; k < n; k++) buf[k] = wet_wall_[first + k];
  return 1;
}

void FixSphdemCouple::unpack_reverse_comm(int n, int *list, double *buf) {
  if (comm_mode_ == COMM_SURFACE_SUMS) {
    int m = 0;
    for (int k = 0; k < n; k++)
      for (int c = 0; c < kSurfaceSums; c++) surface_sums_[kSurfaceSums * static_cast<size_t>(list[k]) + c] += buf[m++];
    return;
  }
  for (int k = 0; k < n; k++)
    if (buf[k] > 0.0) wet_wall_[list[k]] = 1.0;
}

void FixSphdemCouple::grow_arrays(int nmax) {
  memory->grow(porosity_, nmax, "sphdem/couple:porosity");
  memory->grow(grain_out_, nmax, kGrainCols, "sphdem/couple:grain_out");
  memory->grow(reaction_, nmax, reaction_cols_, "sphdem/couple:reaction");
  memory->grow(grain_state_, nmax, kGrainState, "sphdem/couple:grain_state");
  for (int i = nmax_; i < nmax; i++) {
    porosity_[i] = 1.0;
    fluids::sph::GrainCoupling::reset_grain(grain_out_[i], reaction_[i], grain_state_[i], reaction_cols_);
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
  const double list[1] = {options_.hc};
  const int size = sizeof(list);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 1, fp);
}

void FixSphdemCouple::restart(char *buf) {
  const double stored = reinterpret_cast<double *>(buf)[0];
  if (!hc_user_) options_.hc = stored;
  core_.set_width(options_.hc);
}

void FixSphdemCouple::unpack_restart(int nlocal, int nth) {
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  // files written before the velocity sums hold the slip alone, those before the earlier
  // slip no earlier slip (its step then matches none)
  const int stored = static_cast<int>(extra[nlocal][m]) - 1;
  for (int c = 0; c < kGrainState; c++) grain_state_[nlocal][c] = c < stored ? extra[nlocal][m + 1 + c] : 0.0;
  if (stored <= fluids::sph::GrainCoupling::kSlipBeforeStep)
    grain_state_[nlocal][fluids::sph::GrainCoupling::kSlipBeforeStep] = fluids::sph::GrainCoupling::kNoStep;
}

int FixSphdemCouple::unpack_exchange(int nlocal, double *buf) {
  for (int c = 0; c < kGrainState; c++) grain_state_[nlocal][c] = buf[c];
  return kGrainState;
}

double FixSphdemCouple::memory_usage() {
  return static_cast<double>(nmax_) * (1 + kGrainCols + reaction_cols_ + kGrainState) * sizeof(double) +
         core_.memory_usage();
}
