/* pair_style sphdem: see pair_sphdem.h and docs/styles/pair_sphdem.md. */

#include "pair_sphdem.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "style_args.h"
#include "fix_sphdem_fluid.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "pair_hybrid.h"
#include "pair_type_tables.h"
#include "update.h"

using namespace LAMMPS_NS;
using fluids::sph::PressureForm;
using fluids::sph::Viscosity;

PairSphdem::PairSphdem(LAMMPS *lmp) : Pair(lmp) {
  no_virial_fdotr_compute = 1;
  single_enable = 0;
  restartinfo = 0;
}

PairSphdem::~PairSphdem() {
  if (allocated) FluidsBundle::free_type_tables(this, memory);
}

void PairSphdem::allocate() {
  allocated = 1;
  FluidsBundle::allocate_type_tables(this, atom, memory);
}

// pair_style sphdem [kernel wendland|cubicspline] [viscosity laminar | stress | artificial ALPHA]
//                   [pressure sum|difference] [diffusion DELTA] [surface_tension SIGMA]
//                   [tension_model csf|cohesion] [contact_angle THETA]
//                   [wall_density liquid|continuity] [wall_force particles|face]
//                   [surface_pressure continuity|laplace]
void PairSphdem::settings(int narg, char **arg) {
  // a repeated pair_style sphdem starts again from no surface tension and no diffusion
  sigma_ = 0.0;
  diffusion_ = 0.0;
  contact_angle_ = 90.0;
  contact_angle_given_ = false;
  wall_density_given_ = false;
  wall_force_ = fluids::sph::WallForce::Particles;
  laplace_bound_ = false;
  tension_model_ = fluids::sph::TensionModel::Csf;
  bool model_given = false;
  const FluidsBundle::StyleArgs args(lmp, "Pair sphdem", narg, arg);
  for (int iarg = 0; iarg < narg;) {
    if (!strcmp(arg[iarg], "kernel")) {
      if (iarg + 1 >= narg) fail("keyword 'kernel' needs wendland or cubicspline");
      if (!strcmp(arg[iarg + 1], "wendland")) kernel_ = fluids::sph::KernelKind::Wendland;
      else if (!strcmp(arg[iarg + 1], "cubicspline")) kernel_ = fluids::sph::KernelKind::CubicSpline;
      else fail("unknown kernel '%s' (use wendland or cubicspline)", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(arg[iarg], "viscosity")) {
      if (iarg + 1 >= narg) fail("keyword 'viscosity' needs laminar, stress or artificial ALPHA");
      if (!strcmp(arg[iarg + 1], "laminar")) {
        viscosity_ = Viscosity::Laminar;
        iarg += 2;
      } else if (!strcmp(arg[iarg + 1], "stress")) {
        viscosity_ = Viscosity::Stress;
        iarg += 2;
      } else if (!strcmp(arg[iarg + 1], "artificial")) {
        if (iarg + 2 >= narg) fail("'viscosity artificial' needs the coefficient ALPHA");
        alpha_ = args.positive(iarg + 2, "viscosity artificial");
        viscosity_ = Viscosity::Artificial;
        iarg += 3;
      } else fail("unknown viscosity '%s' (use laminar, stress or artificial ALPHA)", arg[iarg + 1]);
    } else if (!strcmp(arg[iarg], "pressure")) {
      if (iarg + 1 >= narg) fail("keyword 'pressure' needs sum or difference");
      if (!strcmp(arg[iarg + 1], "sum")) pressure_ = PressureForm::Sum;
      else if (!strcmp(arg[iarg + 1], "difference")) pressure_ = PressureForm::Difference;
      else fail("unknown pressure form '%s' (use sum or difference)", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(arg[iarg], "surface_tension")) {
      // N/m: the CSF's coefficient itself (core/sph/csf.h), or the cohesion's pair strength
      // follows from it (core/sph/surface_tension.h)
      sigma_ = args.positive(iarg + 1, "surface_tension");
      iarg += 2;
    } else if (!strcmp(arg[iarg], "tension_model")) {
      if (iarg + 1 >= narg) fail("keyword 'tension_model' needs csf or cohesion");
      if (!strcmp(arg[iarg + 1], "csf")) tension_model_ = fluids::sph::TensionModel::Csf;
      else if (!strcmp(arg[iarg + 1], "cohesion")) tension_model_ = fluids::sph::TensionModel::Cohesion;
      else fail("unknown tension_model '%s' (use csf or cohesion)", arg[iarg + 1]);
      model_given = true;
      iarg += 2;
    } else if (!strcmp(arg[iarg], "contact_angle")) {
      contact_angle_ = args.number(iarg + 1, "contact_angle");
      if (contact_angle_ < 0.0 || contact_angle_ > 180.0)
        fail("keyword 'contact_angle' must lie within 0 and 180 degrees (got %s)", arg[iarg + 1]);
      contact_angle_given_ = true;
      iarg += 2;
    } else if (!strcmp(arg[iarg], "wall_density")) {
      if (iarg + 1 >= narg) fail("keyword 'wall_density' needs liquid or continuity");
      if (!strcmp(arg[iarg + 1], "liquid")) wall_density_ = fluids::sph::WallDensity::Liquid;
      else if (!strcmp(arg[iarg + 1], "continuity")) wall_density_ = fluids::sph::WallDensity::Continuity;
      else fail("keyword 'wall_density': unknown value '%s' (use liquid or continuity)", arg[iarg + 1]);
      wall_density_given_ = true;
      iarg += 2;
    } else if (!strcmp(arg[iarg], "wall_force")) {
      if (iarg + 1 >= narg) fail("keyword 'wall_force' needs particles or face");
      if (!strcmp(arg[iarg + 1], "particles")) wall_force_ = fluids::sph::WallForce::Particles;
      else if (!strcmp(arg[iarg + 1], "face")) wall_force_ = fluids::sph::WallForce::Face;
      else fail("keyword 'wall_force': unknown value '%s' (use particles or face)", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(arg[iarg], "surface_pressure")) {
      if (iarg + 1 >= narg) fail("keyword 'surface_pressure' needs continuity or laplace");
      if (!strcmp(arg[iarg + 1], "laplace")) laplace_bound_ = true;
      else if (!strcmp(arg[iarg + 1], "continuity")) laplace_bound_ = false;
      else fail("keyword 'surface_pressure': unknown value '%s' (use continuity or laplace)", arg[iarg + 1]);
      iarg += 2;
    } else if (!strcmp(arg[iarg], "diffusion")) {
      if (iarg + 1 >= narg) fail("keyword 'diffusion' needs the coefficient DELTA");
      diffusion_ = args.number(iarg + 1, "diffusion");
      // past ~1 the explicit diffusion outruns the acoustic step (its rate ~10 delta c0/h)
      if (diffusion_ < 0.0 || diffusion_ > 1.0) fail("keyword 'diffusion' must be in [0, 1] (got %s)", arg[iarg + 1]);
      iarg += 2;
    } else fail("unknown keyword '%s'", arg[iarg]);
  }
  // a contact line moves over the walls only if their density follows the liquid (pair_sphdem's
  // doc page): the default with a contact angle
  if (!wall_density_given_)
    wall_density_ = contact_angle_given_ ? fluids::sph::WallDensity::Liquid : fluids::sph::WallDensity::Continuity;
  if (contact_angle_given_ && sigma_ == 0.0)
    fail("keyword 'contact_angle %g' needs 'surface_tension SIGMA' (the liquid's tension, N/m)", contact_angle_);
  // face walls: the wetting scenes' walls (at the liquid's density, which their Shepard
  // share reads), in the sum form whose pairs the face replaces
  if (wall_force_ == fluids::sph::WallForce::Face) {
    if (!contact_angle_given_) fail("keyword 'wall_force face' needs 'contact_angle THETA' (the walls it acts on are wetted)");
    if (wall_density_ != fluids::sph::WallDensity::Liquid)
      fail("keyword 'wall_force face' needs 'wall_density liquid' (got continuity)");
    if (pressure_ != PressureForm::Sum) fail("keyword 'wall_force face' needs 'pressure sum' (got difference)");
  }
  // the bound is the CSF's curvature's Laplace pressure
  if (laplace_bound_ && (sigma_ == 0.0 || tension_model_ != fluids::sph::TensionModel::Csf))
    fail("keyword 'surface_pressure laplace' needs 'surface_tension SIGMA' with 'tension_model csf' (got %s)",
         sigma_ == 0.0 ? "no surface tension" : "cohesion");
  if (model_given && sigma_ == 0.0)
    fail("keyword 'tension_model %s' needs 'surface_tension SIGMA' (the liquid's tension, N/m)",
         tension_model_ == fluids::sph::TensionModel::Csf ? "csf" : "cohesion");
  // the diffusion reads the difference form's corrected gradient; the sum form has none
  if (diffusion_ > 0.0 && pressure_ != PressureForm::Difference)
    fail("keyword 'diffusion' %g needs 'pressure difference' (it corrects that form's odd-even mode)", diffusion_);
}

// pair_coeff I J: no per-type values; the fluid's properties belong to fix sphdem/fluid.
void PairSphdem::coeff(int narg, char **arg) {
  if (narg != 2) fail("pair_coeff takes only the two type ranges (got %d arguments); "
                      "fluid properties are keywords of fix sphdem/fluid", narg);
  if (!allocated) allocate();
  const int count = FluidsBundle::mark_type_pairs(this, force, atom, arg[0], arg[1]);
  if (count == 0) fail("pair_coeff %s %s matches no type pair", arg[0], arg[1]);
}

void PairSphdem::init_style() {
  if (force->newton_pair) fail("requires 'newton off' (as pair gran does)");
  if (!atom->rmass_flag) fail("requires per-atom masses (atom_style granular)");
  fluid_ = nullptr;
  for (int i = 0; i < modify->nfix; i++)
    if (!strcmp(modify->fix[i]->style, "sphdem/fluid")) {
      if (fluid_) fail("found more than one fix sphdem/fluid; one fix holds the whole fluid");
      fluid_ = static_cast<FixSphdemFluid *>(modify->fix[i]);
    }
  if (!fluid_)
    fail("requires fix sphdem/fluid on the fluid atoms, defined before the first run: to insert "
         "or settle grains before the liquid exists, define it on the liquid's (still empty) group "
         "with its 'hmax' and re-issue the group after creating the liquid");
  check_hybrid_coeffs();
  // The fluid fix decides hmax (and with it the cutoff) in its init(); make sure it
  // has done so before init_one() reads it.
  fluid_->init();

  // the sums' forms join the fluid's options; the model resolves its loops once, here
  fluids::sph::SphOptions options = fluid_->model().options();
  options.kernel = kernel_;
  options.viscosity = viscosity_;
  options.alpha = alpha_;
  options.pressure = pressure_;
  options.sigma = sigma_;
  options.contact_angle = contact_angle_;
  options.tension_model = tension_model_;
  options.wetting = contact_angle_given_;
  options.wall_density = wall_density_;
  options.wall_force = wall_force_;
  options.laplace_bound = laplace_bound_;
  options.diffusion = diffusion_;
  fluid_->model().configure(options);
  if (sigma_ > 0.0) check_surface_tension();
  neighbor->request(this);  // half list, newton off
  membership_checked_ = false;
}

// As a sub-style of pair_style hybrid: a type pair with no pair_coeff is mixed only when
// both types belong to the same single sub-style; a grain type (gran) against a fluid type
// (sphdem) is not, and PairHybrid::init_one() then stops with Error::one("All pair coeffs
// are not set"), whose MPI_Abort comes before the unflushed message reaches screen or
// log. Run before it (a sub-style's init_style() comes first) and say what is missing.
void PairSphdem::check_hybrid_coeffs() {
  auto *hybrid = dynamic_cast<PairHybrid *>(force->pair);
  if (!hybrid || !hybrid->setflag) return;
  const int n = atom->ntypes;
  // for each type: whether this style acts on its like pair, and how many sub-styles do
  auto ours = [&](int i) { return allocated && setflag[i][i]; };
  auto styles_of = [&](int i) {
    int count = 0;
    for (int m = 0; m < hybrid->nstyles; m++)
      if (hybrid->styles[m]->allocated && hybrid->styles[m]->setflag && hybrid->styles[m]->setflag[i][i]) count++;
    return count;
  };
  std::string fluid_types, grain_types;
  for (int i = 1; i <= n; i++) {
    if (ours(i)) fluid_types += (fluid_types.empty() ? "" : " ") + std::to_string(i);
    else if (styles_of(i) > 0) grain_types += (grain_types.empty() ? "" : " ") + std::to_string(i);
  }
  for (int i = 1; i <= n; i++)
    for (int j = i + 1; j <= n; j++) {
      if (hybrid->setflag[i][j] || ours(i) == ours(j) || styles_of(i) == 0 || styles_of(j) == 0) continue;
      const int fluid = ours(i) ? i : j, grain = ours(i) ? j : i;
      fail("pair_coeff %d %d is not set: pair_style hybrid cannot mix sphdem's fluid type %d with type %d of "
           "another sub-style (a grain type); add 'pair_coeff <grain types> <fluid types> none' (grain types %s, "
           "fluid types %s), so that gran stays off grain-fluid pairs (fix sphdem/couple couples them)",
           i, j, fluid, grain, grain_types.c_str(), fluid_types.c_str());
    }
}

// The atoms this pair style handles (its neighbour list) and the fluid fix's group
// must be the same set: a sphdem atom outside the group has no SPH state, and a
// group atom of another type (a grain) would be given SPH state it never uses.
// Boundary particles may be left out of LIGGGHTS's list (their pairs are our own).
void PairSphdem::check_membership() {
  const int nlocal = atom->nlocal;
  const int wallbit = fluid_->boundary_groupbit();
  std::vector<char> listed(nlocal, 0);
  for (int ii = 0; ii < list->inum; ii++) listed[list->ilist[ii]] = 1;
  int bad[2] = {0, 0}, type_of[2] = {0, 0};
  for (int i = 0; i < nlocal; i++) {
    const bool in_group = atom->mask[i] & fluid_->groupbit;
    if (listed[i] && !in_group) { bad[0]++; type_of[0] = atom->type[i]; }
    if (!listed[i] && in_group && !(atom->mask[i] & wallbit)) { bad[1]++; type_of[1] = atom->type[i]; }
  }
  int all[2];
  MPI_Allreduce(bad, all, 2, MPI_INT, MPI_SUM, world);
  char when[96] = "";
  if (!update->setupflag) snprintf(when, sizeof(when), " at step " BIGINT_FORMAT, update->ntimestep);
  if (all[0]) fail("%d atoms of sphdem types (e.g. type %d) are not in the group of fix sphdem/fluid %s%s",
                   all[0], type_of[0], fluid_->id, when);
  if (all[1]) fail("%d mobile atoms (e.g. type %d) of the group of fix sphdem/fluid %s are in no neighbour list "
                   "of this pair style%s: either they are not sphdem types in pair_coeff (the fluid fix must hold "
                   "only fluid atoms, not grains, nor grains inserted later), or 'neigh_modify include' leaves "
                   "them out",
                   all[1], type_of[1], fluid_->id, when);
  membership_checked_ = true;
  membership_natoms_ = atom->natoms;
}

// Surface tension: a contact angle needs boundary particles to act on, and the cohesion's
// range r_c = kappa dx (dx = cbrt(m/rho0) of the heaviest fluid atom) must lie within the
// pair cutoff 2 hmax. Reports the resolved pair strength once.
void PairSphdem::check_surface_tension() {
  if (contact_angle_given_ && fluid_->boundary_groupbit() == 0)
    fail("keyword 'contact_angle %g' acts on boundary particles, and fix sphdem/fluid %s has none "
         "(its keyword 'boundary GROUP')", contact_angle_, fluid_->id);
  if (wall_density_given_ && wall_density_ == fluids::sph::WallDensity::Liquid && fluid_->boundary_groupbit() == 0)
    fail("keyword 'wall_density liquid' sets the density of boundary particles, and fix sphdem/fluid %s has none "
         "(its keyword 'boundary GROUP')", fluid_->id);
  if (tension_model_ == fluids::sph::TensionModel::Csf) {
    // the force acts at a free surface only: a liquid filling a periodic box has none, and
    // would pay for the normals pass for nothing
    if (domain->xperiodic && domain->yperiodic && domain->zperiodic) {
      double vol = 0.0, all = 0.0;
      for (int i = 0; i < atom->nlocal; i++)
        if ((atom->mask[i] & fluid_->groupbit) && !(atom->mask[i] & fluid_->boundary_groupbit()))
          vol += atom->rmass[i] / fluid_->model().rho0();
      MPI_Allreduce(&vol, &all, 1, MPI_DOUBLE, MPI_SUM, world);
      const double box = domain->xprd * domain->yprd * domain->zprd;
      if (all >= 0.99 * box)
        fail("keyword 'surface_tension %g': the liquid fills the periodic box (%.3g of its volume) and has no "
             "free surface for the continuum surface force to act on; leave surface_tension out or give the "
             "liquid a surface (a non-periodic direction or room in the box)",
             sigma_, all / box);
    }
    if (comm->me == 0) {
      char line[240], angle[96] = "";
      if (contact_angle_given_)
        snprintf(angle, sizeof(angle), ", contact angle %g degrees on boundary particles (%s)", contact_angle_,
                 wall_density_ == fluids::sph::WallDensity::Liquid ? "at the liquid's density" : "density by continuity");
      snprintf(line, sizeof(line), "Pair sphdem: surface tension %g N/m, continuum surface force at the free surface%s\n",
               sigma_, angle);
      if (screen) fputs(line, screen);
      if (logfile) fputs(line, logfile);
    }
    return;
  }
  double mmax = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & fluid_->groupbit) mmax = std::fmax(mmax, atom->rmass[i]);
  double all = 0.0;
  MPI_Allreduce(&mmax, &all, 1, MPI_DOUBLE, MPI_MAX, world);
  const fluids::sph::SurfaceTension &st = fluid_->model().surface_tension();
  if (all <= 0.0) return;  // no fluid atoms yet (an inlet brings them): the range is checked by hmax
  const double dx = std::cbrt(all / fluid_->model().rho0());
  const double rc = st.kappa * dx;
  if (rc > fluid_->cutoff() * (1.0 + 1e-12))
    fail("keyword 'surface_tension %g': the cohesion reaches r_c = %g (%g x the spacing %g), beyond the pair "
         "cutoff 2 hmax = %g; raise hmax of fix sphdem/fluid %s to at least %g",
         sigma_, rc, st.kappa, dx, fluid_->cutoff(), fluid_->id, 0.5 * rc);
  if (comm->me == 0) {
    char line[400];
    snprintf(line, sizeof(line),
             "Pair sphdem: surface tension %g N/m, contact angle %g degrees on boundary particles: cohesion "
             "range %g (%g x spacing %g), pair strength %g N (wall pairs x %g, times n_f/n_w of the wall)\n",
             sigma_, contact_angle_, rc, st.kappa, dx, st.strength_per_dx * dx, st.wall_factor);
    if (screen) fputs(line, screen);
    if (logfile) fputs(line, logfile);
  }
}

double PairSphdem::init_one(int i, int j) {
  if (setflag[i][j] == 0 && setflag[j][i] == 0) fail("pair_coeff %d %d is not set", i, j);
  return fluid_ ? fluid_->cutoff() : 0.0;
}

/* One step of the fluid, as called by Verlet:
   1. ghosts get density, porosity and mass (h follows);
   2. density-rate sums: d rho/dt, the Omega and fill sums;
   3. the fluid fix advances rho (if a step is due) and derives h, P, Omega, c;
   4. ghosts get the new state; 5. force sums: pressure and viscosity. */
void PairSphdem::compute(int eflag, int vflag) {
  const double t0 = MPI_Wtime();
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = 0;
  // with fix sphdem/fluid's substeps the sums run at the fluid steps only; the fluid fix
  // applies their forces as impulses and advances the density over the whole interval
  if (!fluid_->fluid_step() || !fluid_->has_fluid_atoms()) return;

  // again when atoms arrived (an insertion fix's grains join group 'all', maybe the fluid's)
  if (!membership_checked_ || membership_natoms_ != atom->natoms) check_membership();
  // LIGGGHTS's half list holds the mobile-mobile (and wall-wall) pairs, the fluid fix's
  // list the mobile-boundary ones
  const std::vector<fluids::sph::AtomPair> &walls = fluid_->wall_pairs();
  fluids::sph::PairLists pairs = FixSphdemFluid::half_list(list);
  pairs.wall_pairs = walls.data();
  pairs.nwall_pairs = static_cast<int>(walls.size());
  // the model re-sorts its frame of the pairs when this changes: a count of the builds,
  // one more at a step LIGGGHTS built its list (ago 0: two builds at one step, a run's end
  // and the next run's setup, are two) or when its last build is one not seen yet (fluid
  // substeps skip steps). Not neighbor->ncalls: a run's setup build is not counted there.
  // (The step's two sums share one frame; the next step reuses it.)
  if (neighbor->ago == 0 || neighbor->lastcall != seen_lastcall_) {
    list_builds_++;
    seen_lastcall_ = neighbor->lastcall;
  }
  pairs.build = list_builds_;
  fluids::sph::SphModel &model = fluid_->model();
  const fluids::sph::AtomView atoms = fluid_->atoms();
  model.smoothing_lengths(atoms);
  fluid_->communicate(FixSphdemFluid::COMM_DENSITY);
  model.density_rate(atoms, pairs);
  fluid_->update_state();
  fluid_->communicate(FixSphdemFluid::COMM_STATE);
  if (model.needs_surface_normals()) {  // CSF: the normals, then the ghosts' normals
    model.surface_normals(atoms, pairs);
    fluid_->communicate(FixSphdemFluid::COMM_NORMALS);
    if (model.bounds_surface_pressure()) {  // surface_pressure laplace: then the ghosts' bounded state
      model.bound_surface_pressure(atoms, pairs);
      fluid_->communicate(FixSphdemFluid::COMM_STATE);
    }
  }
  model.forces(atoms, pairs);
  fluid_->add_sph_seconds(MPI_Wtime() - t0);
}
