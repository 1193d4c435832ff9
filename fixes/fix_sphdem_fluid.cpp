/* fix sphdem/fluid: see fix_sphdem_fluid.h and docs/styles/fix_sphdem_fluid.md. */

#include "fix_sphdem_fluid.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <algorithm>
#include <vector>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "error_shims.h"
#include "style_args.h"
#include "fix_sphdem_couple.h"
#include "force.h"
#include "group.h"
#include "mesh_fixes.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "pair.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
// rho, p, h, eps, omega, the kernel's fill, the unfilled share, the SPH sums' force (3)
constexpr int kOutputCols = 10;
}

FixSphdemFluid::FixSphdemFluid(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), array_peratom(nullptr) {
  if (!atom->rmass_flag || !atom->radius_flag)
    fail("needs per-atom mass and radius: use atom_style granular for the fluid atoms");
  parse(narg, arg);

  vector_flag = 1;
  size_vector = 4;
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = kOutputCols;
  peratom_freq = 1;
  restart_peratom = 1;
  restart_global = 1;  // the last fluid step, for substeps
  comm_forward = 5;
  nevery = 1;

  grow_arrays(atom->nmax);
  atom->add_callback(0);
  atom->add_callback(1);
  // not create_attribute: LIGGGHTS would then call set_arrays() on every atom at the first
  // setup, after the hydrostatic start (fix sphdem/inlet calls it for the atoms it makes)

  // Fresh atoms start at the reference density; `init hydrostatic` or a restart
  // replaces it.
  const int nlocal = atom->nlocal;
  fluids::sph::SphFields &F = model_.fields();
  for (int i = 0; i < nlocal; i++) {
    F.rho[i] = model_.eos().rho0;
    F.drho[i] = 0.0;
    F.eps[i] = 1.0;
  }
}

FixSphdemFluid::~FixSphdemFluid() {
  atom->delete_callback(id, 0);
  atom->delete_callback(id, 1);
  memory->destroy(array_peratom);
}


// fix ID group sphdem/fluid rho0 R mu MU (soundspeed C | umax U) [gamma G] [hfactor F]
//     [hmax H] [init hydrostatic ZSURF G] [suspended yes|no] [boundary GROUP] [guard N]
//     [continuity liquid|mixture] [lost warn|error] [unfilled yes|no|kernel] [shifting no|DISTANCE]
//     [retention no|SIGMA ANGLE DIAMETER]
void FixSphdemFluid::parse(int narg, char **arg) {
  const FluidsBundle::StyleArgs args(lmp, FluidsBundle::fix_prefix(style, id), narg, arg);
  auto number = [&](int iarg, const char *key) { return args.number(iarg, key); };
  auto positive = [&](int iarg, const char *key) { return args.positive(iarg, key); };
  // the model's options: the EOS, viscosity, h and tension (pair sphdem adds its sums' forms)
  fluids::sph::SphOptions o;
  double mu = -1.0;
  bool have_rho0 = false;
  for (int iarg = 3; iarg < narg;) {
    const char *key = arg[iarg];
    if (!strcmp(key, "rho0")) { o.eos.rho0 = positive(iarg + 1, key); have_rho0 = true; iarg += 2; }
    else if (!strcmp(key, "mu")) {
      mu = number(iarg + 1, key);
      if (mu < 0.0) fail("keyword 'mu' must be >= 0 (got %s)", arg[iarg + 1]);
      iarg += 2;
    }
    else if (!strcmp(key, "soundspeed")) { c0_ = positive(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "umax")) { umax_ = positive(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "gamma")) {
      o.eos.gamma = number(iarg + 1, key);
      if (o.eos.gamma < 1.0) fail("keyword 'gamma' must be >= 1 (got %s)", arg[iarg + 1]);
      iarg += 2;
    }
    else if (!strcmp(key, "hfactor")) { o.hfactor = positive(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "hmax")) { hmax_ = positive(iarg + 1, key); hmax_user_ = true; iarg += 2; }
    else if (!strcmp(key, "init")) {
      if (iarg + 1 < narg && !strcmp(arg[iarg + 1], "uniform")) {
        // at rest at the reference density: the hydrostatic start without gravity
        hydro_zsurf_ = 0.0;
        hydro_g_ = 0.0;
        hydro_pending_ = true;
        iarg += 2;
        continue;
      }
      if (iarg + 1 >= narg || strcmp(arg[iarg + 1], "hydrostatic"))
        fail("keyword 'init' takes 'hydrostatic ZSURFACE GRAVITY' or 'uniform' (got '%s')",
             iarg + 1 < narg ? arg[iarg + 1] : "");
      hydro_zsurf_ = number(iarg + 2, "init hydrostatic");
      hydro_g_ = positive(iarg + 3, "init hydrostatic");
      hydro_pending_ = true;
      iarg += 4;
    }
    else if (!strcmp(key, "suspended")) {
      if (iarg + 1 >= narg || (strcmp(arg[iarg + 1], "yes") && strcmp(arg[iarg + 1], "no")))
        fail("keyword 'suspended' takes yes or no (got '%s')", iarg + 1 < narg ? arg[iarg + 1] : "");
      hydro_suspended_ = !strcmp(arg[iarg + 1], "yes");
      iarg += 2;
    }
    else if (!strcmp(key, "boundary")) {
      if (iarg + 1 >= narg) fail("keyword 'boundary' needs a group ID");
      boundary_group_ = group->find(arg[iarg + 1]);
      if (boundary_group_ < 0) fail("keyword 'boundary': group '%s' does not exist", arg[iarg + 1]);
      boundary_groupbit_ = group->bitmask[boundary_group_];
      iarg += 2;
    }
    else if (!strcmp(key, "guard")) { guard_every_ = args.whole(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "progress")) {
      // wall seconds between progress lines, or no
      if (iarg + 1 < narg && !strcmp(arg[iarg + 1], "no")) progress_.set_interval(0.0);
      else progress_.set_interval(args.positive(iarg + 1, key));
      iarg += 2;
    }
    else if (!strcmp(key, "substeps")) { clock().substeps = args.whole(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "adapt")) {
      adapt_ = positive(iarg + 1, key);
      if (adapt_ > 1.0) fail("keyword 'adapt' takes the share of the stable step to use, in (0, 1] (got %s)",
                             arg[iarg + 1]);
      iarg += 2;
    }
    else if (!strcmp(key, "tension")) {
      if (iarg + 1 >= narg || (strcmp(arg[iarg + 1], "yes") && strcmp(arg[iarg + 1], "no")))
        fail("keyword 'tension' takes yes or no (got '%s')", iarg + 1 < narg ? arg[iarg + 1] : "");
      o.tension = !strcmp(arg[iarg + 1], "yes");
      iarg += 2;
    }
    else if (!strcmp(key, "continuity")) {
      if (iarg + 1 >= narg || (strcmp(arg[iarg + 1], "liquid") && strcmp(arg[iarg + 1], "mixture")))
        fail("keyword 'continuity' takes liquid or mixture (got '%s')", iarg + 1 < narg ? arg[iarg + 1] : "");
      o.mixture_continuity = !strcmp(arg[iarg + 1], "mixture");
      iarg += 2;
    }
    else if (!strcmp(key, "lost")) {
      // LIGGGHTS's `thermo_modify lost error` only compares the atom count with the last
      // thermo output's: an inlet feeding more than is lost hides the loss, and an outlet
      // removing more than is fed reads as one. The fix's own count knows both.
      if (iarg + 1 >= narg || (strcmp(arg[iarg + 1], "warn") && strcmp(arg[iarg + 1], "error")))
        fail("keyword 'lost' takes warn or error (got '%s')", iarg + 1 < narg ? arg[iarg + 1] : "");
      lost_is_error_ = !strcmp(arg[iarg + 1], "error");
      iarg += 2;
    }
    else if (!strcmp(key, "unfilled")) {
      if (iarg + 1 >= narg || (strcmp(arg[iarg + 1], "yes") && strcmp(arg[iarg + 1], "no") &&
                               strcmp(arg[iarg + 1], "kernel")))
        fail("keyword 'unfilled' takes yes, no or kernel (got '%s')", iarg + 1 < narg ? arg[iarg + 1] : "");
      o.unfilled = strcmp(arg[iarg + 1], "no") != 0;
      // kernel: the share bounded by the kernel's empty share (core/sph/model.cpp)
      o.unfilled_kernel = !strcmp(arg[iarg + 1], "kernel");
      iarg += 2;
    }
    else if (!strcmp(key, "shifting")) {
      // pairs of liquid atoms closer than DISTANCE x their spacing are moved apart
      // (core/sph/shifting.h); no: off
      if (iarg + 1 < narg && !strcmp(arg[iarg + 1], "no")) shift_.distance = 0.0;
      else {
        shift_.distance = positive(iarg + 1, key);
        if (shift_.distance > 1.0)
          fail("keyword 'shifting' takes no or the parting distance in units of the atoms' spacing, in (0, 1] "
               "(got %s)", arg[iarg + 1]);
      }
      iarg += 2;
    }
    else if (!strcmp(key, "retention")) {
      // the pores' capillary retention under tension no (core/sph/model.cpp, retention_floor):
      // the liquid's surface tension, its contact angle on the grains (degrees) and their
      // diameter; no: off
      if (iarg + 1 < narg && !strcmp(arg[iarg + 1], "no")) {
        o.retention_sigma_cos = o.retention_diameter = 0.0;
        iarg += 2;
      } else {
        if (iarg + 3 >= narg)
          fail("keyword 'retention' takes no or SIGMA ANGLE DIAMETER (got %d values)", narg - iarg - 1);
        const double sigma = positive(iarg + 1, key), angle = number(iarg + 2, key);
        if (!(angle >= 0.0 && angle < 90.0))
          fail("keyword 'retention' takes a wetting contact angle in [0, 90) degrees (got %s): a non-wetting "
               "bed has no suction to retain liquid", arg[iarg + 2]);
        o.retention_sigma_cos = sigma * std::cos(angle * fluids::sph::kPi / 180.0);
        o.retention_diameter = positive(iarg + 3, key);
        iarg += 4;
      }
    }
    else fail("unknown keyword '%s'", key);
  }
  if (!have_rho0) fail("keyword 'rho0' is required");
  // the retention lowers the floor of tension no; with tension the liquid has no floor
  if (o.retention_diameter > 0.0 && o.tension) fail("keyword 'retention' needs 'tension no' (got tension yes)");
  // the unfilled share is what the floor of tension no takes; with tension the density
  // itself goes below eps rho0
  if (o.unfilled && o.tension)
    fail("keyword 'unfilled %s' needs 'tension no' (got tension yes)", o.unfilled_kernel ? "kernel" : "yes");
  if (hydro_suspended_ && !(hydro_pending_ && hydro_g_ > 0.0))
    fail("keyword 'suspended yes' adds the grains' weight to the hydrostatic start: it needs 'init hydrostatic ZSURF G'");
  if (mu < 0.0) fail("keyword 'mu' is required (dynamic viscosity)");
  if (c0_ > 0.0 && umax_ > 0.0) fail("give either 'soundspeed' or 'umax', not both");
  if (c0_ < 0.0 && umax_ < 0.0) fail("keyword 'soundspeed' or 'umax' is required (sets B of the equation of state)");
  o.eos.B = c0_ > 0.0 ? fluids::sph::TaitEos::B_from_sound_speed(o.eos.rho0, c0_, o.eos.gamma)
                     : fluids::sph::TaitEos::B_from_max_velocity(o.eos.rho0, umax_, o.eos.gamma);
  o.mu = mu;
  model_.configure(o);
}

int FixSphdemFluid::setmask() {
  // PRE_FORCE: for setup_pre_force only; PRE_FINAL_INTEGRATE: the liquid's impulses, with
  // substeps only (one fluid step per step leaves the forces as they are)
  return PRE_FORCE | INITIAL_INTEGRATE | END_OF_STEP | (clock().substeps > 1 ? POST_INTEGRATE | PRE_FINAL_INTEGRATE : 0);
}

// Fluid steps are the multiples of N, so that a restarted or continued run keeps them.
bool FixSphdemFluid::fluid_step() const { return clock().fluid_step(update->ntimestep, update->setupflag); }

int FixSphdemFluid::fluid_weight() const { return clock().fluid_weight(update->ntimestep); }

// Counted again whenever the number of atoms changed (a run gains or loses atoms only by
// insertion and deletion, which update natoms on every rank alike, so every rank counts
// together) and at each init (group commands between runs). While the group is empty no
// density rate holds, so the first atoms to arrive start from the density they were given.
bool FixSphdemFluid::has_fluid_atoms() {
  if (fluid_atoms_counted_at_ != atom->natoms) {
    bigint local[2] = {0, 0}, all[2];
    const int grainbit = coupling_ ? coupling_->groupbit : 0;
    for (int i = 0; i < atom->nlocal; i++) {
      if (atom->mask[i] & groupbit) local[0]++;
      if (atom->mask[i] & grainbit) local[1]++;
    }
    MPI_Allreduce(local, all, 2, MPI_LMP_BIGINT, MPI_SUM, world);
    fluid_atoms_ = all[0];
    coupled_grains_ = all[1];
    fluid_atoms_counted_at_ = atom->natoms;
  }
  if (fluid_atoms_ == 0) model_.clock().forget_rate();
  return fluid_atoms_ > 0;
}

// A run's setup between two fluid steps (the last run ended on a DEM-only step): the
// impulse of the last fluid step still covers the steps to the next one, and its density
// rate holds until then, so setup's evaluation gives neither.
bool FixSphdemFluid::setup_inside_interval() const {
  return clock().setup_inside_interval(update->ntimestep, update->setupflag);
}

// Substeps: every force on a liquid atom (the SPH sums, the grains' reaction and anything
// else, gravity too) is applied at the fluid steps only, as the impulse of the N steps to the
// next one, and the liquid drifts in between: the liquid then moves exactly as with the
// step N dt. Gravity applied every step instead would be a fast force against a slow
// pressure, and the liquid's velocity would carry a sawtooth of (N dt/2) g that continuity
// sees against walls (a column at rest was off by 2.4% in hydrostatic pressure at N = 3).
// Here, after every fix's post_force, so that the order of the fixes does not matter.
void FixSphdemFluid::pre_final_integrate() {
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  double **f = atom->f;
  const double w = fluid_step() ? fluid_weight() : 0.0;
  for (int i = 0; i < nlocal; i++)
    if (mobile_liquid(mask[i]))
      for (int c = 0; c < 3; c++) f[i][c] *= w;
}


bool FixSphdemFluid::feels_porosity() const { return coupling_ && coupling_->two_way(); }

void FixSphdemFluid::init() {
  fluids::sph::SphFields &F = model_.fields();
  // a fix sphdem/couple (re-)attaches in its init(), which comes later; one that was
  // unfixed must not be called
  coupling_ = nullptr;
  fluid_atoms_counted_at_ = -1;
  wall_pairs_built_ = -1;  // a new run's setup re-orders atoms, possibly at the same step
  if (!force->pair || !force->pair_match("sphdem", 0))
    fail("needs pair_style sphdem (alone or as a sub-style of pair_style hybrid)");
  if (!comm->ghost_velocity)
    fail("needs ghost velocities: add 'communicate single vel yes' (or comm_modify vel yes)");
  if (force->newton_pair) {
    // Allowed: the pair style handles both settings; gran itself demands newton off.
  }
  // Fixed boundary particles must not be moved by any integrator.
  if (boundary_groupbit_) {
    for (int i = 0; i < modify->nfix; i++) {
      Fix *f = modify->fix[i];
      if (!f->time_integrate) continue;
      int *mask = atom->mask;
      int overlap = 0;
      for (int k = 0; k < atom->nlocal; k++)
        if ((mask[k] & boundary_groupbit_) && (mask[k] & f->groupbit)) overlap = 1;
      int any = 0;
      MPI_Allreduce(&overlap, &any, 1, MPI_INT, MPI_MAX, world);
      if (any) fail("boundary group '%s' overlaps the group of integrator fix %s (%s): boundary particles must stay fixed",
                    group->names[boundary_group_], f->id, f->style);
    }
  }
  check_granular_mesh_walls();
  // Largest smoothing length the pair cutoff must cover.
  if (!hmax_user_) {
    double hloc = 0.0;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & groupbit) hloc = std::fmax(hloc, smoothing_length(atom->rmass[i], F.rho[i]));
    double hall = 0.0;
    MPI_Allreduce(&hloc, &hall, 1, MPI_DOUBLE, MPI_MAX, world);
    if (hall <= 0.0)
      fail("group '%s' holds no atoms, so the largest smoothing length is not known: give 'hmax' (for a "
           "fluid that fix sphdem/inlet fills, about 1.2 x 1.5 x its spacing)", group->names[igroup]);
    if (hmax_ < 0.0 || hmax_margin_ * hall > hmax_) hmax_ = hmax_margin_ * hall;
  }
}

// A mesh's fix wall/gran acting on the liquid pushes SPH particles as if they were grains:
// the script runs and the pressure comes out wrong (16-20% above hydrostatic in a user's
// box). The fluid's walls are fix sphdem/wall's boundary particles; the wall/gran belongs to
// the grains. An error where the wall's group holds liquid atoms, or is this fix's group or
// `all` (the liquid may arrive later, through fix sphdem/inlet).
void FixSphdemFluid::check_granular_mesh_walls() {
  for (int k = 0; k < modify->nfix; k++) {
    Fix *m = modify->fix[k];
    if (std::strncmp(m->style, "mesh/surface", 12)) continue;
    const Fix *wall = FluidsBundle::granular_wall_of(lmp, m);
    if (!wall) continue;
    int mine = 0, any = 0;
    for (int i = 0; i < atom->nlocal; i++)
      if ((atom->mask[i] & wall->groupbit) && mobile_liquid(atom->mask[i])) mine = 1;
    MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, world);
    if (any || wall->igroup == 0 || wall->igroup == igroup)
      fail("fix %s (%s) on mesh %s acts on the liquid's atoms (its group '%s'): a granular wall pushes SPH "
           "particles like grains and the pressure comes out wrong; make the mesh the liquid's wall with fix "
           "sphdem/wall mesh %s type T (its boundary particles in this fix's 'boundary' group), and give the "
           "wall/gran the grains' group only", wall->id, wall->style, m->id, group->names[wall->igroup], m->id);
  }
}

double FixSphdemFluid::extend_cut_ghost() {
  // LIGGGHTS builds ghost slabs of only half the ghost cutoff (plus skin and radius)
  // for granular atoms (Comm::use_gran_opt), since gran pairs need radius sums. SPH
  // pairs reach the full kernel support, so ask for twice that.
  return hmax_ > 0.0 ? 2.0 * cutoff() : 0.0;
}

void FixSphdemFluid::setup(int) {
  refresh_output(atom->nlocal);
  check_time_step(true);
  report_derived();
  progress_.start(lmp);
  // the setup's forces stand for the steps up to the first fluid step; fixes set up after
  // this one still add theirs (gravity), so the weight is applied in post_integrate
  if (clock().substeps > 1) setup_weight_ = setup_inside_interval() ? 0 : fluid_weight();
  // the run's timers start here (setup's own force evaluation excluded)
  sph_seconds_ = coupling_seconds_ = wall_seconds_ = 0.0;
  run_start_step_ = update->ntimestep;
  guard_count_ = count_group();
  fluid_atoms_noted_ = 0;
  lost_in_run_ = first_lost_ = 0;
  first_lost_step_ = -1;
}

bigint FixSphdemFluid::count_group() {
  bigint local = 0, all = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) local++;
  MPI_Allreduce(&local, &all, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  return all;
}

// At each guard step: atoms of the group that are gone without an outlet's word were lost
// (LIGGGHTS deletes atoms that leave through a fixed boundary). Warned once per run, at
// the first loss; the run's total is printed at its end.
void FixSphdemFluid::check_lost_atoms() {
  const bigint now = count_group(), expected = guard_count_ + fluid_atoms_noted_;
  guard_count_ = now;
  fluid_atoms_noted_ = 0;
  if (now >= expected) return;  // (more: atoms added by other fixes)
  const bigint lost = expected - now;
  lost_in_run_ += lost;
  if (lost_is_error_)  // every rank holds the same counts: all stop together
    fail("lost " BIGINT_FORMAT " fluid atoms of group '%s' by step " BIGINT_FORMAT
         " (they left the box through a fixed boundary; keyword 'lost error'): close the box, use periodic "
         "sides, or remove the liquid with fix sphdem/outlet",
         lost, group->names[igroup], update->ntimestep);
  if (first_lost_step_ >= 0) return;
  first_lost_step_ = update->ntimestep;
  first_lost_ = lost;
  if (comm->me != 0) return;
  char msg[512];
  snprintf(msg, sizeof(msg),
           "Fix sphdem/fluid (id %s): lost " BIGINT_FORMAT " fluid atoms of group '%s' by step " BIGINT_FORMAT
           " (they left the box through a fixed boundary; 'thermo_modify lost ignore' hides it from LIGGGHTS): "
           "close the box, use periodic sides, or remove the liquid with fix sphdem/outlet",
           id, lost, group->names[igroup], update->ntimestep);
  error->warning(FLERR, msg);
}

// The run's cost split: the SPH sums and the grain coupling, on the slowest rank; the
// rest of LIGGGHTS's loop time is DEM contact, neighbour lists, communication and the
// other fixes (docs/styles/fix_sphdem_fluid.md).
void FixSphdemFluid::post_run() {
  const bigint steps = update->ntimestep - run_start_step_;
  double local[2] = {sph_seconds_, coupling_seconds_}, slowest[2] = {0.0, 0.0};
  MPI_Allreduce(local, slowest, 2, MPI_DOUBLE, MPI_MAX, world);
  if (comm->me == 0 && steps > 0) {
    char msg[320], walls[64] = "";
    if (wall_seconds_ > 0.0) snprintf(walls, sizeof(walls), ", moving walls %.3f s", wall_seconds_);
    snprintf(msg, sizeof(msg), "Fix sphdem/fluid (id %s): %lld steps, SPH sums %.3f s, grain coupling %.3f s%s (slowest rank)\n",
             id, static_cast<long long>(steps), slowest[0], slowest[1], walls);
    if (screen) fputs(msg, screen);
    if (logfile) fputs(msg, logfile);
    if (adapt_ > 0.0) {
      snprintf(msg, sizeof(msg), "Fix sphdem/fluid (id %s): timestep adapted between %g and %g (now %g)\n", id,
               dt_smallest_, dt_ceiling_, update->dt);
      if (screen) fputs(msg, screen);
      if (logfile) fputs(msg, logfile);
    }
  }
  if (shift_.on()) {
    // how much parting the run needed: close pairs seen (each cross-rank pair twice), moves,
    // capped moves, the largest move in units of the spacing
    long long local_counts[3] = {shift_pairs_, shift_moved_, shift_capped_}, counts[3];
    double largest = 0.0;
    MPI_Allreduce(local_counts, counts, 3, MPI_LONG_LONG, MPI_SUM, world);
    MPI_Allreduce(&shift_largest_, &largest, 1, MPI_DOUBLE, MPI_MAX, world);
    if (comm->me == 0 && steps > 0) {
      char msg[320];
      snprintf(msg, sizeof(msg),
               "Fix sphdem/fluid (id %s): shifting parted %lld close pairs in %lld moves (%lld capped), the largest "
               "move %.3g spacings\n",
               id, counts[0], counts[1], counts[2], largest);
      if (screen) fputs(msg, screen);
      if (logfile) fputs(msg, logfile);
    }
    shift_pairs_ = shift_moved_ = shift_capped_ = 0;
    shift_largest_ = 0.0;
  }
  if (guard_count_ >= 0) check_lost_atoms();  // losses since the last guard step
  if (lost_in_run_ > first_lost_ && comm->me == 0) {  // more than the warning said
    char msg[320];
    snprintf(msg, sizeof(msg), "Fix sphdem/fluid (id %s): lost " BIGINT_FORMAT " fluid atoms in this run (the first by step "
             BIGINT_FORMAT ")", id, lost_in_run_, first_lost_step_);
    error->warning(FLERR, msg);
  }
  guard_count_ = -1;
  sph_seconds_ = coupling_seconds_ = wall_seconds_ = 0.0;
  dt_smallest_ = 1e300;
}

void FixSphdemFluid::initial_integrate(int) {
  model_.clock().begin_step(update->dt);  // this step's dt: a timestep command may come between
}

// The first step after a setup with substeps: the integrators have kicked the liquid by
// dt/2 f/m with setup's unweighted force f (there is no hook after every fix's setup);
// give it the rest of its weight w, and the drift that kick would have made, as if f had
// been w f: the same state as a fluid step's impulse.
void FixSphdemFluid::post_integrate() {
  if (setup_weight_ == 1) return;
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const double dt = update->dt, kick = 0.5 * dt * (setup_weight_ - 1);
  for (int i = 0; i < nlocal; i++)
    if (mobile_liquid(mask[i]))
      for (int c = 0; c < 3; c++) {
        const double dv = kick * f[i][c] / atom->rmass[i];
        v[i][c] += dv;
        x[i][c] += dt * dv;
      }
  setup_weight_ = 1;
}

// Before the first force evaluation: porosity, then the hydrostatic state if asked.
void FixSphdemFluid::setup_pre_force(int) {
  fluids::sph::SphFields &F = model_.fields();
  const int nlocal = atom->nlocal;
  if (coupling_) coupling_->compute_porosity();
  if (!feels_porosity())
    for (int i = 0; i < nlocal; i++) F.eps[i] = 1.0;
  for (int i = 0; i < nlocal; i++)
    if (F.eps_prev[i] == 0.0) F.eps_prev[i] = F.eps[i];  // read from a restart: rho already holds eps
  // `init` sets up the liquid the fix holds: a run whose group has none yet (grains settled
  // dry before the liquid is created) leaves it for the first run that has some
  if (hydro_pending_ && holds_mobile_liquid()) {
    apply_hydrostatic();
    hydro_pending_ = false;
  }
  model_.clock().density_step_due = false;
}

bool FixSphdemFluid::holds_mobile_liquid() const {
  int here = 0, anywhere = 0;
  for (int i = 0; i < atom->nlocal && !here; i++)
    if (mobile_liquid(atom->mask[i])) here = 1;
  MPI_Allreduce(&here, &anywhere, 1, MPI_INT, MPI_MAX, world);
  return anywhere != 0;
}

// The free surface above each place, for a liquid of any shape: the box's cross-section in
// columns of the liquid's spacing, each with the top of its liquid (the highest liquid atom
// plus half a spacing), capped at ZSURF. A liquid atom's surface is its own column's; a
// boundary particle's is the highest within the kernel's reach around its column (so the
// wall beside or under the liquid is pressed as the liquid next to it), and it is dry (zero
// depth) with no liquid in reach: the floor beside a dam-break column, the walls above a pool.
// A layer spanning the box gets ZSURF everywhere, as before.
FixSphdemFluid::LiquidColumns FixSphdemFluid::liquid_columns() const {
  const fluids::sph::SphFields &F = model_.fields();
  LiquidColumns c;
  c.zsurf = hydro_zsurf_;
  double spacing = 0.0, hbig = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    if (mobile_liquid(atom->mask[i])) {
      spacing = std::fmax(spacing, std::cbrt(atom->rmass[i] / model_.eos().rho0));
      hbig = std::fmax(hbig, smoothing_length(atom->rmass[i], F.eps[i] * model_.eos().rho0));
    }
  double g[2] = {spacing, hbig}, all[2];
  MPI_Allreduce(g, all, 2, MPI_DOUBLE, MPI_MAX, world);
  if (!(all[0] > 0.0)) return c;  // no liquid: every depth is ZSURF's
  c.cell = all[0];
  c.half = 0.5 * all[0];
  c.reach = static_cast<int>(std::ceil(2.0 * all[1] / c.cell));
  for (int d = 0; d < 2; d++) {
    c.lo[d] = domain->boxlo[d];
    c.n[d] = std::max(1, static_cast<int>(std::ceil(domain->prd[d] / c.cell)));
    c.periodic[d] = domain->periodicity[d] != 0;
  }
  std::vector<double> top(static_cast<std::size_t>(c.n[0]) * c.n[1], -1e300);
  for (int i = 0; i < atom->nlocal; i++)
    if (mobile_liquid(atom->mask[i])) {
      double &t = top[c.bin(atom->x[i])];
      t = std::fmax(t, atom->x[i][2]);
    }
  c.top.resize(top.size());
  MPI_Allreduce(top.data(), c.top.data(), static_cast<int>(top.size()), MPI_DOUBLE, MPI_MAX, world);
  return c;
}

void FixSphdemFluid::LiquidColumns::cell_of(const double *x, int b[2]) const {
  for (int d = 0; d < 2; d++) b[d] = std::min(n[d] - 1, std::max(0, static_cast<int>((x[d] - lo[d]) / cell)));
}

std::size_t FixSphdemFluid::LiquidColumns::bin(const double *x) const {
  int b[2];
  cell_of(x, b);
  return static_cast<std::size_t>(b[1]) * n[0] + b[0];
}

double FixSphdemFluid::LiquidColumns::surface(const double *x, bool boundary) const {
  if (top.empty()) return zsurf;
  // a column whose liquid reaches ZSURF to within half a spacing is ZSURF's (a layer keeps
  // its given surface exactly); a lower one ends at its own top
  auto column = [&](std::size_t b) {
    const double t = top[b];
    if (t < -1e299) return -1e300;
    return t + half >= zsurf - half ? zsurf : t + half;
  };
  if (!boundary) return column(bin(x));
  int b[2];
  cell_of(x, b);
  double best = -1e300;
  for (int dj = -reach; dj <= reach; dj++)
    for (int di = -reach; di <= reach; di++) {
      int k[2] = {b[0] + di, b[1] + dj};
      bool inside = true;
      for (int d = 0; d < 2; d++) {
        if (k[d] >= 0 && k[d] < n[d]) continue;
        if (periodic[d]) k[d] = (k[d] % n[d] + n[d]) % n[d];
        else inside = false;
      }
      if (inside) best = std::fmax(best, column(static_cast<std::size_t>(k[1]) * n[0] + k[0]));
    }
  return best > -1e299 ? best : x[2];  // dry: no liquid within reach, zero depth
}


// Hydrostatic equilibrium for the EOS: each atom keeps its volume V = m/rho0 (the
// lattice it was created on), gets the superficial density eps rho_h(depth) and the
// mass eps rho_h V, so that the discrete density gradient of the lattice matches the
// EOS (docs/theory.md, "Hydrostatic start").
// With `suspended yes` the liquid also carries the buoyant weight of the coupled grains above
// it (a suspension, whose grains the liquid holds up by drag; a bed resting on the floor
// is carried by its contacts instead): that weight, binned in z and spread over the box's
// cross-section, adds to the pressure, so the column starts in equilibrium. Without it the
// grains load the liquid within their relaxation time (~1.6 ms for 100 um sand in water)
// and the column rings acoustically at about the load's pressure over rho c.
void FixSphdemFluid::apply_hydrostatic() {
  fluids::sph::SphFields &F = model_.fields();
  const int nlocal = atom->nlocal;
  double **x = atom->x;
  // suspended: the grains' buoyant weight per area above each bin's bottom
  const double zlo = domain->boxlo[2], bin = 0.1 * cutoff();
  const std::vector<double> overburden = hydro_suspended_ ? suspended_overburden(zlo, bin) : std::vector<double>();
  // a free surface below every liquid atom leaves the whole column at zero depth: no
  // pressure holds it up, and it falls onto the floor (a sign or unit slip in ZSURF)
  if (hydro_g_ > 0.0) {
    double zloc = 1e300, zmin = 1e300;
    for (int i = 0; i < nlocal; i++)
      if (mobile_liquid(atom->mask[i])) zloc = std::fmin(zloc, x[i][2]);
    MPI_Allreduce(&zloc, &zmin, 1, MPI_DOUBLE, MPI_MIN, world);
    if (zmin < 1e300 && hydro_zsurf_ < zmin)
      fail("keyword 'init hydrostatic': the free surface z = %g lies below all the liquid (the lowest liquid "
           "atom is at z = %g), so the column would start without pressure: give the height of the liquid's "
           "top (in box units)", hydro_zsurf_, zmin);
  }
  const LiquidColumns columns = liquid_columns();
  for (int i = 0; i < nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double depth = columns.surface(x[i], !mobile_liquid(atom->mask[i])) - x[i][2];
    const double rh = model_.eos().hydrostatic_density(hydro_g_, depth > 0.0 ? depth : 0.0);
    const double volume = atom->rmass[i] / model_.eos().rho0;
    if (!hydro_suspended_) F.rho[i] = F.eps[i] * rh;
    else {
      // the weight of the grains above z: the bins above, and the bin's share above z
      const double u = (x[i][2] - zlo) / bin;
      const int k = std::max(0, std::min(static_cast<int>(overburden.size()) - 2, static_cast<int>(u)));
      const double f = std::min(1.0, std::max(0.0, u - k));
      const double extra = overburden[k] + f * (overburden[k + 1] - overburden[k]);
      F.rho[i] = model_.eos().density_at_pressure(model_.eos().pressure(rh, 1.0) + extra, F.eps[i]);
    }
    F.eps_prev[i] = F.eps[i];
    atom->rmass[i] = F.rho[i] * volume;
  }
}

// overburden[k]: g/A times the buoyant mass (m - rho0 V) of the coupled grains above
// zlo + k bin, linear within each bin (grains by their centres; apply_hydrostatic takes bins
// of a tenth of the pair cutoff, finer than the coupling's smoothing).
std::vector<double> FixSphdemFluid::suspended_overburden(double zlo, double bin) {
  if (!coupling_) fail("'suspended yes' needs a fix sphdem/couple on the grains");
  if (!domain->xperiodic || !domain->yperiodic)
    fail("'suspended yes' spreads the grains' weight over the box's cross-section, so it "
         "needs a box periodic in x and y (a laterally uniform suspension)");
  const int nbin = static_cast<int>(std::ceil((domain->boxhi[2] - zlo) / bin)) + 1;
  std::vector<double> local(nbin, 0.0);
  const int cbit = coupling_->groupbit;
  for (int j = 0; j < atom->nlocal; j++)
    if (atom->mask[j] & cbit) {
      const double r = atom->radius[j];
      const double buoyant = atom->rmass[j] - model_.eos().rho0 * (4.0 / 3.0) * fluids::sph::kPi * r * r * r;
      const int k = std::max(0, std::min(nbin - 1, static_cast<int>((atom->x[j][2] - zlo) / bin)));
      local[k] += buoyant;
    }
  std::vector<double> mass(nbin, 0.0);
  MPI_Allreduce(local.data(), mass.data(), nbin, MPI_DOUBLE, MPI_SUM, world);
  const double per_area = hydro_g_ / (domain->xprd * domain->yprd);
  // overburden at the bottom of bin k: everything in bin k and above
  std::vector<double> overburden(nbin + 1, 0.0);
  for (int k = nbin - 1; k >= 0; k--) overburden[k] = overburden[k + 1] + mass[k] * per_area;
  return overburden;
}

// The state step of an evaluation, between the pair style's two loops: the density advances
// by the time its last rate has held (one step, or with substeps the time since the last
// fluid step; not at setup), and every state the pair loops need is derived from it.
void FixSphdemFluid::update_state() {
  const fluids::sph::StepClock::Advance advance =
      model_.clock().density_evaluation(update->ntimestep, update->setupflag, update->dt);
  const fluids::sph::StateCheck check = model_.update_state(atoms(), advance);
  const fluids::sph::SphFields &F = model_.fields();
  const int bad = check.bad, iworst = check.widest;
  const double hworst = check.hwidest;
  if (bad >= 0) {
    char msg[512];
    snprintf(msg, sizeof(msg),
             "Fix sphdem/fluid (id %s): density of atom %d became %g at step " BIGINT_FORMAT
             " (x = %g %g %g): the run is unstable; reduce the timestep or raise the sound speed",
             id, atom->tag[bad], F.rho[bad], update->ntimestep, atom->x[bad][0], atom->x[bad][1], atom->x[bad][2]);
    FluidsBundle::error_one(lmp, FLERR, msg);
  }
  if (hworst > hmax_ * (1.0 + 1e-12)) {
    char msg[512];
    snprintf(msg, sizeof(msg),
             "Fix sphdem/fluid (id %s): smoothing length %g of atom %d at step " BIGINT_FORMAT
             " (x = %g %g %g, porosity %g, density %g) exceeds hmax %g that the pair cutoff covers: h = hfactor (m/rho)^(1/3) grows "
             "where the fluid expands or grains lower the porosity (rho ~ eps rho0); set 'hmax' to at least %g "
             "(1.1 x this h; liquid entering a bed of porosity eps needs ~1.1 h0 eps^(-1/3))",
             id, hworst, atom->tag[iworst], update->ntimestep, atom->x[iworst][0], atom->x[iworst][1],
             atom->x[iworst][2], F.eps[iworst], F.rho[iworst], hmax_, 1.1 * hworst);
    FluidsBundle::error_one(lmp, FLERR, msg);
  }
}

fluids::sph::AtomView FixSphdemFluid::atoms() const {
  fluids::sph::AtomView a;
  a.nlocal = atom->nlocal;
  a.nall = atom->nlocal + atom->nghost;
  a.x = atom->x;
  a.v = atom->v;
  a.f = atom->f;
  a.mass = atom->rmass;
  a.mask = atom->mask;
  a.fluid_bit = groupbit;
  a.wall_bit = boundary_groupbit_;
  a.held_bit = held_groupbits_;
  return a;
}

const std::vector<fluids::sph::AtomPair> &FixSphdemFluid::wall_pairs() {
  if (wall_pairs_built_ != neighbor->lastcall || wall_pairs_nall_ != atom->nlocal + atom->nghost)
    build_wall_pairs();
  return wall_pairs_;
}

// Fluid-boundary pairs within the cutoff plus the skin, rebuilt at each re-neighbouring:
// local mobile fluid with every boundary particle, then local boundary particles with
// ghost mobile fluid (a ghost-ghost pair touches nothing local).
void FixSphdemFluid::build_wall_pairs() {
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  const int *mask = atom->mask;
  double **x = atom->x;
  const int wallbit = boundary_groupbit_, fluidbit = groupbit;
  const double reach = cutoff() + neighbor->skin, reach2 = reach * reach;
  walls_.clear();
  walls_x_.clear();
  ghost_mobile_.clear();
  ghost_mobile_x_.clear();
  for (int i = 0; i < nall; i++) {
    if (!(mask[i] & fluidbit)) continue;
    if (mask[i] & wallbit) {
      walls_.push_back(i);
      walls_x_.push_back(x[i]);
    } else if (i >= nlocal) {
      ghost_mobile_.push_back(i);
      ghost_mobile_x_.push_back(x[i]);
    }
  }
  wall_cells_.build(walls_x_.data(), static_cast<int>(walls_.size()), reach);
  ghost_mobile_cells_.build(ghost_mobile_x_.data(), static_cast<int>(ghost_mobile_.size()), reach);
  wall_pairs_.clear();
  auto near = [&](int a, int b) {
    const double dx = x[a][0] - x[b][0], dy = x[a][1] - x[b][1], dz = x[a][2] - x[b][2];
    return dx * dx + dy * dy + dz * dz < reach2;
  };
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & fluidbit)) continue;
    if (mask[i] & wallbit) {
      ghost_mobile_cells_.for_candidates(x[i], [&](int k) {
        if (near(i, ghost_mobile_[k])) wall_pairs_.push_back({i, ghost_mobile_[k]});
      });
    } else {
      wall_cells_.for_candidates(x[i], [&](int k) {
        if (near(i, walls_[k])) wall_pairs_.push_back({i, walls_[k]});
      });
    }
  }
  wall_pairs_built_ = neighbor->lastcall;
  wall_pairs_nall_ = nall;
}

void FixSphdemFluid::communicate(CommMode mode) {
  comm_mode_ = mode;
  comm->forward_comm_fix(this);
}

// A per-atom 3-vector in the forward communication's buffer, and back.
static int pack_vec3(const std::vector<double> &v, int n, const int *list, double *buf) {
  int m = 0;
  for (int k = 0; k < n; k++) {
    const double *p = &v[3 * list[k]];
    buf[m++] = p[0];
    buf[m++] = p[1];
    buf[m++] = p[2];
  }
  return 3;
}

static void unpack_vec3(std::vector<double> &v, int n, int first, const double *buf) {
  for (int i = first, m = 0; i < first + n; i++, m += 3) {
    v[3 * i + 0] = buf[m + 0];
    v[3 * i + 1] = buf[m + 1];
    v[3 * i + 2] = buf[m + 2];
  }
}

int FixSphdemFluid::pack_comm(int n, int *list, double *buf, int, int *) {
  fluids::sph::SphFields &F = model_.fields();
  int m = 0;
  switch (comm_mode_) {
    case COMM_DENSITY:
      for (int k = 0; k < n; k++) {
        const int j = list[k];
        buf[m++] = F.rho[j];
        buf[m++] = F.eps[j];
        buf[m++] = atom->rmass[j];
        // h = hfactor (m/rho)^(1/3) as the owner just took it: a double sent is cheaper
        // than the cube root taken again at each ghost
        buf[m++] = F.h[j];
      }
      return 4;
    case COMM_STATE: {
      const bool omega = model_.needs_surface_normals();  // the colour gradient weighs by 1/Omega
      for (int k = 0; k < n; k++) {
        const int j = list[k];
        buf[m++] = F.rho[j];
        buf[m++] = F.pterm[j];
        buf[m++] = F.h[j];
        buf[m++] = F.csound[j];
        if (omega) buf[m++] = F.omega[j];
      }
      return omega ? 5 : 4;
    }
    case COMM_FORCE:
      return pack_vec3(F.fsph, n, list, buf);
    case COMM_NORMALS:
      return pack_vec3(F.normal, n, list, buf);
  }
  return 0;
}

void FixSphdemFluid::unpack_comm(int n, int first, double *buf) {
  fluids::sph::SphFields &F = model_.fields();
  int m = 0;
  const int last = first + n;
  switch (comm_mode_) {
    case COMM_DENSITY:
      for (int i = first; i < last; i++) {
        F.rho[i] = buf[m++];
        F.eps[i] = buf[m++];
        atom->rmass[i] = buf[m++];
        F.h[i] = buf[m++];
        F.hinv[i] = 1.0 / F.h[i];
      }
      break;
    case COMM_STATE: {
      const bool omega = model_.needs_surface_normals();
      for (int i = first; i < last; i++) {
        F.rho[i] = buf[m++];
        F.pterm[i] = buf[m++];
        F.h[i] = buf[m++];
        F.hinv[i] = 1.0 / F.h[i];
        F.csound[i] = buf[m++];
        if (omega) F.omega[i] = buf[m++];
      }
      break;
    }
    case COMM_NORMALS:
      unpack_vec3(F.normal, n, first, buf);
      break;
    case COMM_FORCE:
      unpack_vec3(F.fsph, n, first, buf);
      break;
  }
}

// --- stable time step ------------------------------------------------------------
fluids::sph::StepLimits FixSphdemFluid::step_limits(double &hmin, double &vsig, double &amax) {
  // after a fluid step's pre_final_integrate the liquid's forces hold its impulse weight
  const double weight = (clock().substeps > 1 && !update->setupflag) ? fluid_weight() : 1.0;
  const fluids::sph::StepFigures local = model_.step_figures(atoms(), weight);
  double loc[3] = {local.hmin, local.vsig, local.amax};
  double glob[3];
  MPI_Allreduce(&loc[0], &glob[0], 1, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(&loc[1], &glob[1], 2, MPI_DOUBLE, MPI_MAX, world);
  hmin = glob[0];
  vsig = glob[1];
  amax = glob[2];
  fluids::sph::StepLimits lim = model_.step_limits({hmin, vsig, amax});
  if (coupling_) {
    lim.drag = coupling_->drag_time_limit();
    lim.coupled_drag = coupling_->coupled_drag_limit();
  }
  return lim;
}

void FixSphdemFluid::check_time_step(bool at_setup) {
  guard_grains_ = coupling_ ? coupled_grains() : 0;
  double hmin, vsig, amax;
  const auto lim = step_limits(hmin, vsig, amax);
  last_stable_dt_ = lim.min();
  last_limits_ = lim;
  last_hmin_ = hmin;
  // the fluid's step is N timesteps with substeps (its forces are N-step impulses)
  if (adapt_ > 0.0) {
    // the script's timestep is the ceiling (it holds the DEM contacts' limit); a timestep
    // command between runs sets a new one
    if (at_setup && update->dt != dt_adapted_) dt_ceiling_ = update->dt;
    const double dt = std::fmin(dt_ceiling_, adapt_ * last_stable_dt_ / clock().substeps);
    if (dt != update->dt) set_timestep(dt);
    dt_smallest_ = std::fmin(dt_smallest_, dt);
    return;
  }
  const double fluid_dt = clock().substeps * update->dt;
  if (fluid_dt > last_stable_dt_) {
    char step[96] = "";
    if (clock().substeps > 1)
      snprintf(step, sizeof(step), " x substeps %d = %g", clock().substeps, fluid_dt);
    fail("timestep %g%s exceeds the %s limit %g at step " BIGINT_FORMAT
         " (h_min = %g, v_sig = %g, |a|_max = %g): reduce the %s to at most %g%s",
         update->dt, step, lim.binding(), last_stable_dt_, update->ntimestep, hmin, vsig, amax,
         clock().substeps > 1 ? "fluid's step (timestep x substeps)" : "timestep", last_stable_dt_,
         last_stable_dt_ == lim.coupled_drag ? " (or raise fix sphdem/couple's 'epsmin': the drag of a dense pack)"
         : at_setup ? "" : " or find what accelerates the fluid");
  }
}

// As fix dt/reset does: bank the time so far, then tell the integrators and the pair style.
void FixSphdemFluid::set_timestep(double dt) {
  update->update_time();
  update->dt = dt;
  dt_adapted_ = dt;
  if (force->pair) force->pair->reset_dt();
  for (int i = 0; i < modify->nfix; i++) modify->fix[i]->reset_dt();
}

void FixSphdemFluid::end_of_step() {
  refresh_output(atom->nlocal);
  // also after a run's first step: the coupled drag limit is known once the grains' forces
  // have been computed, and a dense pack past it blows up within tens of steps
  // (with substeps: at the fluid steps, the first one in each guard period; the liquid's
  // forces are only known there)
  // and at the first fluid step after the coupled grains' count changed: grains inserted
  // during the run are held to the drag's limits from the step they arrive
  const bigint n = update->ntimestep;
  if (fluid_step() && (n % guard_every_ < clock().substeps || (n > update->beginstep && n <= update->beginstep + clock().substeps) ||
                       (coupling_ && coupled_grains() != guard_grains_)))
    check_time_step(false);
  if (n % guard_every_ == 0) check_lost_atoms();
  if (shift_.on() && fluid_step() && has_fluid_atoms()) shift_close_pairs();
  progress_.tick(lmp, FluidsBundle::fix_prefix(style, id));
}

fluids::sph::PairLists FixSphdemFluid::half_list(const NeighList *list) {
  fluids::sph::PairLists pairs;
  pairs.inum = list->inum;
  pairs.ilist = list->ilist;
  pairs.numneigh = list->numneigh;
  pairs.firstneigh = list->firstneigh;
  pairs.index_mask = NEIGHMASK;
  return pairs;
}

// `shifting`: after the step, when every atom's position and the ghosts' h are this step's
// (the pair sums ran at this fluid step), the close pairs of the pair style's half list are
// parted. Each rank moves its own atoms from the same positions (newton off: a pair across
// ranks is in both ranks' lists), so 1 and N ranks move alike; LIGGGHTS's re-neighbouring
// check sees the moves as any other displacement.
void FixSphdemFluid::shift_close_pairs() {
  Pair *pair = force->pair_match("sphdem", 0);
  if (!pair || !pair->list) return;
  const fluids::sph::PairLists pairs = half_list(pair->list);
  const fluids::sph::ShiftReport r =
      shift_.apply(atoms(), pairs, model_.fields().h.data(), model_.options().hfactor, shift_scratch_);
  shift_pairs_ += r.pairs;
  shift_moved_ += r.moved;
  shift_capped_ += r.capped;
  shift_largest_ = std::max(shift_largest_, r.largest);
}

// What the keywords became, once per run: h, the sound speed and B of the EOS, and the
// stable fluid step with every limit and the one that binds (docs/choosing_parameters.md).
void FixSphdemFluid::report_derived() const {
  if (comm->me != 0) return;
  const fluids::sph::StepLimits &l = last_limits_;
  const double fluid_dt = clock().substeps * update->dt;
  // a limit that does not apply (no grains, no viscosity) is infinite or the 1e300 of "none"
  char v[6][32];
  const double values[6] = {l.courant, l.viscous, l.accel, l.drag, l.coupled_drag, l.capillary};
  for (int k = 0; k < 6; k++) {
    if (std::isfinite(values[k]) && values[k] < 1e299) snprintf(v[k], sizeof(v[k]), "%g", values[k]);
    else snprintf(v[k], sizeof(v[k]), "none");
  }
  char msg[900];
  if (!(last_hmin_ < 1e299)) {
    // no liquid yet (grains inserted dry before it, a box an inlet fills): no h, no step limit
    snprintf(msg, sizeof(msg),
             "Fix sphdem/fluid (id %s): group '%s' holds no mobile liquid yet: sound speed c0 %g (B %g, gamma %g), "
             "hmax %g; the stable fluid step is checked%s at the first run that has liquid (LIGGGHTS's groups are "
             "static: re-issue the group after create_atoms)\n",
             id, group->names[igroup], model_.eos().sound_speed_ref(), model_.eos().B, model_.eos().gamma, hmax_,
             hydro_pending_ ? " and 'init' applied" : "");
    if (screen) fputs(msg, screen);
    if (logfile) fputs(msg, logfile);
    return;
  }
  snprintf(msg, sizeof(msg),
           "Fix sphdem/fluid (id %s): h_min %g, sound speed c0 %g (B %g, gamma %g), stable fluid step %g bound by "
           "%s; limits: Courant %s, viscous %s, acceleration %s, drag relaxation %s, coupled drag %s, capillary %s; "
           "the fluid step timestep x substeps = %g is %.0f%% of it\n",
           id, last_hmin_, model_.eos().sound_speed_ref(), model_.eos().B, model_.eos().gamma, last_stable_dt_, l.binding(), v[0], v[1], v[2],
           v[3], v[4], v[5], fluid_dt, 100.0 * fluid_dt / last_stable_dt_);
  if (screen) fputs(msg, screen);
  if (logfile) fputs(msg, logfile);
}

double FixSphdemFluid::compute_vector(int n) {
  fluids::sph::SphFields &F = model_.fields();
  const int nlocal = atom->nlocal;
  double **v = atom->v;
  if (n == 3) return last_stable_dt_;
  double loc = 0.0, glob = 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (!mobile_liquid(atom->mask[i])) continue;
    if (n == 0) loc += atom->rmass[i];
    else if (n == 1) loc = std::fmax(loc, std::sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]));
    else if (n == 2) loc = std::fmax(loc, std::fabs(F.rho[i] / (F.eps[i] * model_.eos().rho0) - 1.0));
  }
  MPI_Allreduce(&loc, &glob, 1, MPI_DOUBLE, n == 0 ? MPI_SUM : MPI_MAX, world);
  return glob;
}

// --- per-atom storage --------------------------------------------------------------
void FixSphdemFluid::grow_arrays(int nmax) {
  model_.resize(nmax);  // new slots start as set_arrays() leaves them
  memory->grow(array_peratom, nmax, kOutputCols, "sphdem/fluid:output");
  nmax_ = nmax;
  array_atom = array_peratom;
}

// A new atom (fix sphdem/inlet) starts at rest at the reference density,
// whatever an atom that held its slot before left there.
void FixSphdemFluid::set_arrays(int i) { model_.reset_atom(i); }

void FixSphdemFluid::refresh_output(int n) {
  fluids::sph::SphFields &F = model_.fields();
  for (int i = 0; i < n; i++) {
    array_peratom[i][0] = F.rho[i];
    array_peratom[i][1] = F.press[i];
    array_peratom[i][2] = F.h[i];
    array_peratom[i][3] = F.eps[i];
    array_peratom[i][4] = F.omega[i];
    array_peratom[i][5] = F.fill[i];
    array_peratom[i][6] = F.unfilled[i];
    for (int d = 0; d < 3; d++) array_peratom[i][7 + d] = F.fsph[3 * static_cast<size_t>(i) + d];
  }
}

void FixSphdemFluid::copy_arrays(int i, int j, int) { model_.copy_atom(i, j); }

// The density is the evolved state; the porosity of the last density step goes with it
// (the next step's porosity following needs it), and so do the last force evaluation's
// pressure gradient and difference share (the pressure diffusion's next step reads them);
// everything else is derived each step.
int FixSphdemFluid::pack_exchange(int i, double *buf) {
  fluids::sph::SphFields &F = model_.fields();
  buf[0] = F.rho[i];
  buf[1] = F.eps_prev[i];
  buf[2] = F.diff_share[i];
  for (int c = 0; c < 3; c++) buf[3 + c] = F.grad_p[3 * static_cast<size_t>(i) + c];
  buf[6] = F.unfilled[i];
  return 7;
}
int FixSphdemFluid::unpack_exchange(int nlocal, double *buf) {
  fluids::sph::SphFields &F = model_.fields();
  F.rho[nlocal] = buf[0];
  F.eps_prev[nlocal] = buf[1];
  F.drho[nlocal] = 0.0;
  F.eps[nlocal] = 1.0;
  F.diff_share[nlocal] = buf[2];
  for (int c = 0; c < 3; c++) F.grad_p[3 * static_cast<size_t>(nlocal) + c] = buf[3 + c];
  F.unfilled[nlocal] = buf[6];
  return 7;
}

// Per atom: the density, the porosity at the last density step (with substeps that may
// be some steps back: the porosity following spans the whole fluid step) and the unfilled share.
int FixSphdemFluid::pack_restart(int i, double *buf) {
  fluids::sph::SphFields &F = model_.fields();
  buf[0] = 4;
  buf[1] = F.rho[i];
  buf[2] = F.eps_prev[i];
  buf[3] = F.unfilled[i];
  return 4;
}
void FixSphdemFluid::unpack_restart(int nlocal, int nth) {
  fluids::sph::SphFields &F = model_.fields();
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  F.rho[nlocal] = extra[nlocal][m + 1];
  // 0: not known (a file without it), setup takes the porosity of then
  F.eps_prev[nlocal] = extra[nlocal][m] >= 3 ? extra[nlocal][m + 2] : 0.0;
  F.unfilled[nlocal] = extra[nlocal][m] >= 4 ? extra[nlocal][m + 3] : 0.0;
  hydro_pending_ = false;  // the restart holds the state; do not re-initialise it
}
// Substeps: the last fluid step and its time, so that a run continued from a restart written
// between two fluid steps neither repeats nor loses the impulse and the density rate that
// cover the steps up to the next one (setup_inside_interval). Kept only for the same N.
void FixSphdemFluid::write_restart(FILE *fp) {
  if (comm->me != 0) return;
  const double list[3] = {static_cast<double>(clock().density_step), clock().since_density_step, static_cast<double>(clock().substeps)};
  const int size = sizeof(list);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 3, fp);
}

void FixSphdemFluid::restart(char *buf) {
  const double *list = reinterpret_cast<double *>(buf);
  if (static_cast<int>(list[2]) != clock().substeps) return;
  clock().density_step = static_cast<bigint>(list[0]);
  clock().since_density_step = list[1];
}

int FixSphdemFluid::size_restart(int) { return 4; }
int FixSphdemFluid::maxsize_restart() { return 4; }

// the model's 15 fields (10 per-atom values, fsph, the Omega and fill sums) and the output
double FixSphdemFluid::memory_usage() { return static_cast<double>(nmax_) * (15 + kOutputCols) * sizeof(double); }
