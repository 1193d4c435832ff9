/* fix lbm/couple/ladd: see fix_lbm_couple_ladd.h and docs/styles/fix_lbm_couple_ladd.md. */

#include "fix_lbm_couple_ladd.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "fix_lbm_fluid.h"
#include "partner_fix.h"
#include "memory.h"
#include "modify.h"
#include "properties.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;
namespace lb = fluids::lb;

FixLbmCoupleLadd::FixLbmCoupleLadd(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  if (narg < 4) fail("needs the ID of a fix lbm/fluid: fix ID grains lbm/couple/ladd LBFIX");
  for (int a = 4; a < narg; a++) {
    if (!strcmp(arg[a], "implicit")) {
      if (a + 1 >= narg) fail("keyword implicit needs yes or no");
      if (!strcmp(arg[a + 1], "yes")) implicit_ = true;
      else if (!strcmp(arg[a + 1], "no")) implicit_ = false;
      else fail("keyword implicit: '%s' is not yes or no", arg[a + 1]);
      a++;
    } else if (!strcmp(arg[a], "wetting")) {
      // wetting NAME DRHO [type T]
      const FluidsBundle::StyleArgs args(lmp, FluidsBundle::fix_prefix(style, id), narg, arg);
      if (a + 2 >= narg) fail("keyword 'wetting' needs a component NAME and a shift DRHO");
      Wetting w{arg[a + 1], args.number(a + 2, "wetting"), -1};
      if (w.shift < 0.0)
        fail("keyword 'wetting %s %g': the shift is added to a component's virtual density and must not be "
             "negative; to wet the grains less by %s, shift another component by %g",
             arg[a + 1], w.shift, arg[a + 1], -w.shift);
      a += 2;
      if (a + 2 < narg && !strcmp(arg[a + 1], "type")) {
        w.type = args.whole(a + 2, "wetting type");
        if (w.type > atom->ntypes)
          fail("keyword 'wetting %s %g type %d': there are %d atom types", w.component.c_str(), w.shift, w.type,
               atom->ntypes);
        a += 2;
      }
      wetting_.push_back(w);
    } else {
      fail("unknown keyword '%s'", arg[a]);
    }
  }
  fluid_id_ = new char[strlen(arg[3]) + 1];
  strcpy(fluid_id_, arg[3]);
  if (!atom->radius_flag || !atom->omega_flag || !atom->torque_flag || !atom->rmass_flag)
    fail("needs spheres with angular velocity and torque: use atom_style granular (or sphere)");
  vector_flag = 1;
  // with several fluid components, one more entry each (thermo checks the size when the
  // script names it: the lattice fix, defined before this one, tells the count now)
  size_vector = 7;
  const int ifluid = modify->find_fix(arg[3]);
  if (ifluid >= 0 && !strcmp(modify->fix[ifluid]->style, "lbm/fluid")) {
    const int nc = static_cast<FixLbmFluid *>(modify->fix[ifluid])->components();
    if (nc > 1) size_vector += nc;
  }
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 6;
  peratom_freq = 1;
  comm_reverse = implicit_ ? fluids::lb::kLinkSums : 6;
  comm_forward = implicit_ ? 6 : 0;
  restart_peratom = 1;
  restart_global = 1;
  grow_arrays(atom->nmax);
  atom->add_callback(0);
  atom->add_callback(1);
}

FixLbmCoupleLadd::~FixLbmCoupleLadd() {
  atom->delete_callback(id, 0);
  atom->delete_callback(id, 1);
  delete[] fluid_id_;
  memory->destroy(hforce_);
  memory->destroy(link_);
  memory->destroy(yb_);
  // no call into fluid_: it may be destroyed first (clear deletes fixes in order); the
  // lattice fix forgets its coupling at every init() and this fix re-attaches in its own
}

int FixLbmCoupleLadd::setmask() { return POST_FORCE; }

void FixLbmCoupleLadd::init() {
  fluid_ = static_cast<FixLbmFluid *>(FluidsBundle::partner_fix(
      modify, FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)), fluid_id_, "lbm/fluid", this,
      "the lattice step computes the forces it applies"));
  // several components: each one's reference density, and the wetting table per atom type
  const int nc = fluid_->components();
  if (!wetting_.empty() && nc < 2)
    fail("keyword 'wetting' needs a fluid of several components (fix lbm/fluid %s has one)", fluid_id_);
  std::vector<double> rho_ref(nc, 1.0);
  if (nc > 1)
    for (int c = 0; c < nc; c++) rho_ref[c] = fluid_->component_density(c);
  std::vector<std::vector<double>> table(nc > 1 ? atom->ntypes + 1 : 0, std::vector<double>(nc, 0.0));
  for (const Wetting &w : wetting_) {
    const int c = fluid_->component_index(w.component.c_str());
    if (c < 0) fail("keyword 'wetting %s %g': fix lbm/fluid %s has no component '%s'", w.component.c_str(), w.shift,
                    fluid_id_, w.component.c_str());
    for (int t = 1; t <= atom->ntypes; t++)
      if (w.type < 0 || w.type == t) table[t][c] = w.shift;
  }
  ladd_.set_components(rho_ref, table);
  component_mass_change_.resize(nc > 1 ? nc : 0, 0.0);
  if (size_vector != 7 + (nc > 1 ? nc : 0))
    fail("fix lbm/fluid %s now has %d components, %d when this fix was defined: define it again", fluid_id_, nc,
         size_vector - 7);
  if (!fluid_->attach_particles(this))
    fail("fix lbm/fluid %s already has fix lbm/couple/ladd %s: couple every grain through one fix (its group "
         "may hold them all)", fluid_id_, fluid_->particles()->id);

  implicit_bits_ = 0;
  for (int i = 0; i < modify->nfix; i++)
    if (!strcmp(modify->fix[i]->style, "nve/sphere")) implicit_bits_ |= modify->fix[i]->groupbit;
  if (implicit_) check_implicit_order();

  ghost_radius_ = largest_radius();
  check_grains();
}

// Every check that depends on the grains, over every grain of the group this rank holds:
// at init and again whenever the atom count changes (grains inserted during the run meet
// the same checks as those present at setup; map_grains() watches atom->natoms).
void FixLbmCoupleLadd::check_grains() {
  checked_natoms_ = atom->natoms;
  const double dx = fluid_->dx();
  const bool later = update->setupflag == 0 && update->ntimestep > update->beginstep;
  char when[96] = "";
  if (later) snprintf(when, sizeof(when), " (grains that arrived by step " BIGINT_FORMAT ")", update->ntimestep);

  // Explicit coupling is unstable for grains much lighter than the fluid they displace:
  // the link force grows with the grain's own velocity faster than its inertia can follow.
  // Measured here (TRT, settling at R = 3, 4, 6 dx, docs/validation.md): explicit is stable
  // above rho_p/rho_f ~ 2.6 dx/R; the implicit update (Nguyen & Ladd 2002) above about
  // 0.2 dx/R (stable at 0.05 for R = 4 and 0.03 for R = 6, unstable at 0.03 for R = 4).
  // Only grains that something integrates can go unstable.
  const double limit = implicit_ ? 0.2 : 2.6;
  int moving_bits = 0;
  for (int i = 0; i < modify->nfix; i++)
    if (modify->fix[i]->time_integrate) moving_bits |= modify->fix[i]->groupbit;
  double worst = 1e300, worst_r = 0.0, rmin = 1e300, rmax = 0.0;
  // geometry: a sphere wider than a periodic box overlaps its own image; one reaching more
  // than a spacing through a lattice wall covers the wall's nodes
  int through_wall = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double r = atom->radius[i];
    rmin = std::fmin(rmin, r);
    rmax = std::fmax(rmax, r);
    for (int d = 0; d < 3; d++)
      if (!domain->periodicity[d] &&
          (atom->x[i][d] - r < domain->boxlo[d] - dx || atom->x[i][d] + r > domain->boxhi[d] + dx))
        through_wall = 1;
    if (!(atom->mask[i] & moving_bits)) continue;
    const double ratio = atom->rmass[i] / ((4.0 / 3.0) * M_PI * r * r * r) / fluid_->rho_ref();
    const double margin = ratio / (limit * dx / r);
    if (margin < worst) { worst = margin; worst_r = r; }
  }
  double out = 0.0;
  MPI_Allreduce(&worst, &out, 1, MPI_DOUBLE, MPI_MIN, world);
  if (out < 1.0) {
    double rr = worst == out ? worst_r : 0.0, rlight = 0.0;
    MPI_Allreduce(&rr, &rlight, 1, MPI_DOUBLE, MPI_MAX, world);
    if (implicit_)
      fail("a moving grain is too light even for the implicit update%s: rho_p/rho_f is %.3g of the stability "
           "limit 0.2 dx/R = %.3g (R = %g); use heavier grains or a finer lattice (larger R/dx)",
           when, out, 0.2 * dx / rlight, rlight);
    fail("a moving grain is too light for explicit coupling%s: rho_p/rho_f is %.3g of the stability limit "
         "2.6 dx/R = %.3g (R = %g); use implicit yes (stable down to 0.2 dx/R), heavier grains or a finer "
         "lattice (larger R/dx)", when, out, 2.6 * dx / rlight, rlight);
  }

  // radius in lattice spacings: below 2 the sphere is a handful of nodes
  double rall = 1e300, rbig = 0.0;
  MPI_Allreduce(&rmin, &rall, 1, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(&rmax, &rbig, 1, MPI_DOUBLE, MPI_MAX, world);
  for (int d = 0; d < 3; d++)
    if (domain->periodicity[d] && 2.0 * rbig >= domain->prd[d])
      fail("a grain of radius %g%s is as wide as the periodic box in %c (length %g): it would overlap its own "
           "image; use a longer box", rbig, when, "xyz"[d], domain->prd[d]);
  int through_any = 0;
  MPI_Allreduce(&through_wall, &through_any, 1, MPI_INT, MPI_MAX, world);
  if (through_any)
    fail("a grain%s reaches more than one lattice spacing (%g) through a wall of the box (a non-periodic face, "
         "where the lattice has its wall): keep grains inside, e.g. with fix wall/gran at the face", when, dx);
  if (rall < 1e300) {
    if (rall < 2.0 * dx)
      fail("grain radius %g is %.2f lattice spacings%s: below 2 dx a resolved sphere is not a sphere; "
           "use dx <= radius/4 (at least radius/2)", rall, rall / dx, when);
    if (rall < 4.0 * dx && rall < warned_radius_ && comm->me == 0) {
      char msg[500];
      snprintf(msg, sizeof(msg),
               "Fix lbm/couple/ladd (id %s): grain radius %g is %.2f lattice spacings%s; below 4 dx the Stokes "
               "drag of a bounce-back sphere is off by several percent even with the hydrodynamic radius "
               "(docs/validation.md)", id, rall, rall / dx, when);
      error->warning(FLERR, msg);
    }
    if (rall < 4.0 * dx) warned_radius_ = std::fmin(warned_radius_, rall);
  }
  // the ghost cutoff was sized at setup from the largest grain then (and the insertion
  // fixes' largest): a larger one would miss the lattice blocks of its neighbours
  if (rbig > ghost_radius_ * (1.0 + 1e-12))
    fail("a grain of radius %g%s is larger than the largest known at setup (%g), which sized the ghost "
         "cutoff; insert it with a fix insert/* (whose largest radius counts at setup) or run 0 after "
         "creating it", rbig, when, ghost_radius_);
}

// ghosts must cover radius + two lattice spacings (the mapped nodes and the links into
// them); LIGGGHTS builds granular ghost slabs of half the cutoff, hence the factor 2
double FixLbmCoupleLadd::extend_cut_ghost() {
  ghost_radius_ = std::fmax(ghost_radius_, largest_radius());
  const int ifix = modify->find_fix(fluid_id_);
  const double dx = ifix >= 0 && !strcmp(modify->fix[ifix]->style, "lbm/fluid")
                        ? static_cast<FixLbmFluid *>(modify->fix[ifix])->dx() : 0.0;
  return 2.0 * (ghost_radius_ + 2.0 * dx);
}

// The largest grain of the group, and of what insertion fixes will add later (LIGGGHTS's
// largest radius of atoms and particle templates); collective.
double FixLbmCoupleLadd::largest_radius() {
  double rmax = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) rmax = std::fmax(rmax, atom->radius[i]);
  double all = 0.0;
  MPI_Allreduce(&rmax, &all, 1, MPI_DOUBLE, MPI_MAX, world);
  return std::fmax(all, atom->get_properties()->max_radius());
}

// Lattice particles from the grains (local and ghost) whose spheres reach this block.
bool FixLbmCoupleLadd::map_grains(lb::Lattice &lat) {
  if (atom->natoms != checked_natoms_) check_grains();
  parts_.clear();
  part_atom_.clear();
  const int nall = atom->nlocal + atom->nghost;
  const double dx = fluid_->dx(), dt = fluid_->dt_lb();
  double **x = atom->x, **v = atom->v, **om = atom->omega;
  for (int i = 0; i < nall; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    lb::LbParticle p;
    bool reaches = true;
    p.r = atom->radius[i] / dx;
    p.id = atom->tag[i];
    p.type = atom->type[i];
    for (int d = 0; d < 3; d++) {
      p.x[d] = (x[i][d] - domain->boxlo[d]) / dx - 0.5 - fluid_->node_lo(d);
      p.v[d] = v[i][d] * dt / dx;
      p.omega[d] = om[i][d] * dt;
      if (p.x[d] + p.r < -1.0 || p.x[d] - p.r > lat.n(d)) reaches = false;
    }
    if (!reaches) continue;
    parts_.push_back(p);
    part_atom_.push_back(i);
  }
  const int near_halo = ladd_.mark(lat, parts_) ? 1 : 0;

  // the fluid at a grain's surface moves with it: a grain faster than the lattice's
  // Mach bound is stopped here, before the fluid around it degrades
  double umax = 0.0;
  int fastest = -1;
  for (std::size_t k = 0; k < parts_.size(); k++) {
    const lb::LbParticle &p = parts_[k];
    if (part_atom_[k] >= atom->nlocal) continue;  // its owner reports it
    if (!implicit_ && !warned_wall_) warn_explicit_at_wall(part_atom_[k]);
    const double v = std::sqrt(p.v[0] * p.v[0] + p.v[1] * p.v[1] + p.v[2] * p.v[2]);
    const double w = std::sqrt(p.omega[0] * p.omega[0] + p.omega[1] * p.omega[1] + p.omega[2] * p.omega[2]);
    if (v + w * p.r > umax) { umax = v + w * p.r; fastest = static_cast<int>(k); }
  }
  double uall = 0.0;
  MPI_Allreduce(&umax, &uall, 1, MPI_DOUBLE, MPI_MAX, world);
  if (uall * std::sqrt(3.0) > fluid_->mach_max()) grain_mach_error(uall, umax == uall ? fastest : -1);
  int any = 0;
  MPI_Allreduce(&near_halo, &any, 1, MPI_INT, MPI_MAX, world);
  return any != 0;
}

// Explicit coupling of a grain resting against a lattice wall grows unstable whatever its
// density (measured: R = 4 dx on the floor, rho_p/rho_f 2 to 16, TRT tau 0.8; the growth
// sits in the one-node film between grain and wall and needs the moving-boundary term;
// implicit yes is stable there): say so once, on the rank that sees it, when a local
// grain (checked in map_grains' pass over them) comes within a spacing of one.
void FixLbmCoupleLadd::warn_explicit_at_wall(int i) {
  const double dx = fluid_->dx();
  for (int d = 0; d < 3; d++) {
    if (domain->periodicity[d]) continue;
    const double gap = std::fmin(atom->x[i][d] - domain->boxlo[d], domain->boxhi[d] - atom->x[i][d]) - atom->radius[i];
    if (gap >= dx) continue;
    warned_wall_ = true;
    char msg[600];
    snprintf(msg, sizeof(msg),
             "Fix lbm/couple/ladd (id %s): grain %ld is within %.3g dx of the wall in %c at step " BIGINT_FORMAT
             ": grains resting against walls (or each other) grow unstable with explicit coupling (measured at density "
             "ratios 2 to 16); use implicit yes (fixes that add forces to the grains before fix lbm/fluid)",
             id, static_cast<long>(atom->tag[i]), gap / dx, "xyz"[d], update->ntimestep);
    error->warning(FLERR, msg);
    return;
  }
}

// The fastest grain, where it is and whether it touches or nearly touches another (the
// usual cause: a contact that the DEM step does not resolve, or an approach without the
// lubrication that the lattice cannot give below one spacing). Collective; `fastest` is
// the fastest local grain's index in parts_ on the rank(s) that hold it, -1 elsewhere.
void FixLbmCoupleLadd::grain_mach_error(double speed, int fastest) {
  struct { double tag, x[3], other, gap; } here = {-1.0, {0, 0, 0}, -1.0, 1e300};
  int holder = fastest >= 0 ? comm->me : comm->nprocs, first = 0;
  MPI_Allreduce(&holder, &first, 1, MPI_INT, MPI_MIN, world);
  if (comm->me == first) {
    const lb::LbParticle &p = parts_[fastest];
    const int i = part_atom_[fastest];
    here.tag = static_cast<double>(atom->tag[i]);
    for (int d = 0; d < 3; d++) here.x[d] = atom->x[i][d];
    for (std::size_t k = 0; k < parts_.size(); k++) {
      const lb::LbParticle &o = parts_[k];
      if (o.id == p.id) continue;
      const double r = std::sqrt((o.x[0] - p.x[0]) * (o.x[0] - p.x[0]) + (o.x[1] - p.x[1]) * (o.x[1] - p.x[1]) +
                                 (o.x[2] - p.x[2]) * (o.x[2] - p.x[2]));
      if (r - o.r - p.r < here.gap) { here.gap = r - o.r - p.r; here.other = static_cast<double>(o.id); }
    }
  }
  MPI_Bcast(&here, 6, MPI_DOUBLE, first < comm->nprocs ? first : 0, world);
  const double mach = speed * std::sqrt(3.0);
  const bool lubricated = force->pair_match("lbm/lubricate", 0) != nullptr;
  char near[600] = "";
  if (here.gap < 1.0)
    snprintf(near, sizeof(near),
             "; it %s grain %ld (gap %.3g dx): %s%scheck the DEM time step against the contact (fix check/timestep/gran)",
             here.gap < 0.0 ? "overlaps" : "nearly touches", static_cast<long>(here.other), here.gap,
             implicit_ ? "" : "explicit coupling of grains in contact grows unstable (measured at density ratios 2 to 16): use "
                              "implicit yes; ",
             lubricated ? "" : "add pair_style lbm/lubricate for gaps below 1 dx; ");
  fail("grain %ld at x = (%g,%g,%g) moves at Mach %.3g (lattice speed |U| + |Omega| R = %.3g) at step " BIGINT_FORMAT
       ", above machmax %g of fix lbm/fluid %s%s; otherwise lower its speed, or the time step (u dt/dx)",
       static_cast<long>(here.tag), here.x[0], here.x[1], here.x[2], mach, speed, update->ntimestep,
       fluid_->mach_max(), fluid_id_, near);
}

void FixLbmCoupleLadd::node_velocity(std::size_t s, int i, int j, int k, double u[3]) const {
  const int p = ladd_.owner(s);
  u[0] = u[1] = u[2] = 0.0;
  if (p < 0 || p >= static_cast<int>(parts_.size())) return;
  const lb::LbParticle &P = parts_[p];
  const double r[3] = {i - P.x[0], j - P.x[1], k - P.x[2]};
  u[0] = P.v[0] + P.omega[1] * r[2] - P.omega[2] * r[1];
  u[1] = P.v[1] + P.omega[2] * r[0] - P.omega[0] * r[2];
  u[2] = P.v[2] + P.omega[0] * r[1] - P.omega[1] * r[0];
}

// (un)covering momentum counts towards this step's exchange
void FixLbmCoupleLadd::refill_grains(lb::Lattice &lat) { ladd_.exchange(lat, parts_, ex_); }

void FixLbmCoupleLadd::bounce_grains(lb::Lattice &lat) {
  if (implicit_) implicit_velocities(lat);
  ladd_.bounce(lat, parts_, ex_);
  // hand this LB step's exchange to the atoms (ghost contributions are summed to the
  // owners after the last substep)
  const double dx = fluid_->dx(), dt = fluid_->dt_lb(), rho = fluid_->rho_ref();
  const double fscale = rho * dx * dx * dx * dx / (dt * dt), tscale = fscale * dx;
  if (!have_forces_) {
    const int nall = atom->nlocal + atom->nghost;
    if (nall > nmax_) grow_arrays(atom->nmax);
    for (int i = 0; i < nall; i++)
      for (int c = 0; c < 6; c++) hforce_[i][c] = 0.0;
    have_forces_ = true;
  }
  for (std::size_t k = 0; k < parts_.size(); k++) {
    const int i = part_atom_[k];
    for (int d = 0; d < 3; d++) {
      hforce_[i][d] += ex_.force[3 * k + d] * fscale;
      hforce_[i][3 + d] += ex_.torque[3 * k + d] * tscale;
    }
  }
  mass_change_ += ex_.mass_change * rho * dx * dx * dx;
  for (std::size_t c = 0; c < component_mass_change_.size() && c < ex_.component_mass_change.size(); c++)
    component_mass_change_[c] += ex_.component_mass_change[c] * rho * dx * dx * dx;
}

// the Shan-Chen interaction: the virtual fluid on the grains' surface nodes, then the force
// on them (the fluid's reaction), held like the momentum exchange (same units and averaging)
void FixLbmCoupleLadd::grain_virtual_fluid(const lb::Lattice &lat, const lb::ShanChen &sc,
                                           lb::ComponentFields &fields) {
  ladd_.virtual_fluid(lat, parts_, sc, fields);
}

void FixLbmCoupleLadd::grain_interaction(const lb::Lattice &lat, const lb::ShanChen &sc,
                                         const lb::ComponentFields &fields) {
  interaction_.force.assign(3 * parts_.size(), 0.0);
  interaction_.torque.assign(3 * parts_.size(), 0.0);
  ladd_.interaction_force(lat, parts_, sc, fields, interaction_);
  const double dx = fluid_->dx(), dt = fluid_->dt_lb(), rho = fluid_->rho_ref();
  const double fscale = rho * dx * dx * dx * dx / (dt * dt), tscale = fscale * dx;
  for (std::size_t k = 0; k < parts_.size(); k++) {
    const int i = part_atom_[k];
    for (int d = 0; d < 3; d++) {
      hforce_[i][d] += interaction_.force[3 * k + d] * fscale;
      hforce_[i][3 + d] += interaction_.torque[3 * k + d] * tscale;
    }
  }
}

// After the LB steps of this DEM step: average over substeps, return ghost parts to
// the owners; the result is applied every DEM step until the next LB call.
void FixLbmCoupleLadd::finish_lb_steps(int nsub) {
  if (!have_forces_) {  // no grain reaches any lattice block of this rank
    const int nall = atom->nlocal + atom->nghost;
    if (nall > nmax_) grow_arrays(atom->nmax);
    for (int i = 0; i < nall; i++)
      for (int c = 0; c < 6; c++) hforce_[i][c] = 0.0;
  }
  comm->reverse_comm_fix(this);
  const int nlocal = atom->nlocal;
  double loc[6] = {0, 0, 0, 0, 0, 0};
  for (int i = 0; i < nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    for (int c = 0; c < 6; c++) {
      hforce_[i][c] /= nsub;
      loc[c] += hforce_[i][c];
    }
  }
  MPI_Allreduce(loc, total_, 6, MPI_DOUBLE, MPI_SUM, world);
  have_forces_ = false;
}

// The implicit update needs every other force on the grains at the LB step (in fix
// lbm/fluid's post_force): fixes that add forces on them must come before it, and this
// fix after it (its held force must not be in f yet).
void FixLbmCoupleLadd::check_implicit_order() {
  int ifluid = -1, iself = -1;
  for (int i = 0; i < modify->nfix; i++) {
    if (modify->fix[i] == fluid_) ifluid = i;
    if (modify->fix[i] == this) iself = i;
  }
  if (iself < ifluid)
    fail("with implicit yes, define this fix after fix lbm/fluid %s (the lattice step must see all other "
         "forces and none of this fix's)", fluid_id_);
  for (int i = ifluid + 1; i < modify->nfix; i++) {
    Fix *f = modify->fix[i];
    if (i == iself || !(modify->fmask[i] & POST_FORCE) || !(f->groupbit & groupbit)) continue;
    if (!strncmp(f->style, "lbm/", 4) || !strncmp(f->style, "sphdem/", 7)) continue;
    fail("with implicit yes, fix %s (%s) must be defined before fix lbm/fluid %s: the implicit "
         "velocity update needs every other force on the grains at the lattice step", f->id, f->style, fluid_id_);
  }
}

// Velocity (U, Omega) that each grain's links see this LB step, from the implicit
// midpoint update over the DEM interval until the next LB call (docs/theory.md): the
// link sums of all copies go to the owner, which solves for it and sends it back.
void FixLbmCoupleLadd::implicit_velocities(const lb::Lattice &lat) {
  const int nall = atom->nlocal + atom->nghost;
  if (nall > nmax_) grow_arrays(atom->nmax);
  for (int i = 0; i < nall; i++)
    for (int c = 0; c < lb::kLinkSums; c++) link_[i][c] = 0.0;
  ladd_.link_sums(lat, parts_, sums_);
  if (lat.components() > 1) {
    // the Shan-Chen force on the grains acts over the coming interval too: the update
    // counts it among the other forces, from the fields as the last step left them (this
    // step's exist only after the bounce)
    interaction_.force.assign(3 * parts_.size(), 0.0);
    interaction_.torque.assign(3 * parts_.size(), 0.0);
    ladd_.interaction_force_estimate(lat, parts_, fluid_->interaction(), fluid_->interaction_fields(), interaction_);
    for (std::size_t k = 0; k < parts_.size(); k++)
      for (int d = 0; d < 3; d++) {
        sums_[lb::kLinkSums * k + d] += interaction_.force[3 * k + d];
        sums_[lb::kLinkSums * k + 3 + d] += interaction_.torque[3 * k + d];
      }
  }
  for (std::size_t k = 0; k < parts_.size(); k++)
    for (int c = 0; c < lb::kLinkSums; c++) link_[part_atom_[k]][c] += sums_[lb::kLinkSums * k + c];
  comm_mode_ = CommMode::kLinkSums;
  comm->reverse_comm_fix(this);
  comm_mode_ = CommMode::kForce;

  // lattice units: mass rho dx^3, force rho dx^4/dt^2, torque rho dx^5/dt^2
  const double dx = fluid_->dx(), dt = fluid_->dt_lb(), rho = fluid_->rho_ref();
  const double mscale = rho * dx * dx * dx, fscale = mscale * dx / (dt * dt), tscale = fscale * dx;
  // the held force acts over `every` DEM steps from the half-step velocity of
  // velocity-Verlet: its midpoint is every * dt_dem / 2 ahead
  const double theta = 0.5 * fluid_->every() * update->dt / dt;
  double **v = atom->v, **om = atom->omega, **f = atom->f, **t = atom->torque;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double now[6] = {v[i][0] * dt / dx, v[i][1] * dt / dx, v[i][2] * dt / dx,
                           om[i][0] * dt, om[i][1] * dt, om[i][2] * dt};
    if (!(atom->mask[i] & implicit_bits_)) {  // held or driven: it moves as it is told
      for (int c = 0; c < 6; c++) yb_[i][c] = now[c];
      continue;
    }
    const double r = atom->radius[i] / dx, m = atom->rmass[i] / mscale;
    const double other[6] = {f[i][0] / fscale, f[i][1] / fscale, f[i][2] / fscale,
                             t[i][0] / tscale, t[i][1] / tscale, t[i][2] / tscale};
    lb::implicit_velocity(link_[i], m, 0.4 * m * r * r, theta, now, other, yb_[i]);
  }
  comm->forward_comm_fix(this);
  for (std::size_t k = 0; k < parts_.size(); k++) {
    const double *y = yb_[part_atom_[k]];
    for (int d = 0; d < 3; d++) {
      parts_[k].v[d] = y[d];
      parts_[k].omega[d] = y[3 + d];
    }
  }
}

void FixLbmCoupleLadd::add_forces() {
  double **f = atom->f, **t = atom->torque;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    for (int d = 0; d < 3; d++) {
      f[i][d] += hforce_[i][d];
      t[i][d] += hforce_[i][3 + d];
    }
  }
}

// A run's first forces are the held ones (after a restart: those read back), and the
// thermo total is theirs.
void FixLbmCoupleLadd::setup(int) {
  double loc[6] = {0, 0, 0, 0, 0, 0};
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit)
      for (int c = 0; c < 6; c++) loc[c] += hforce_[i][c];
  MPI_Allreduce(loc, total_, 6, MPI_DOUBLE, MPI_SUM, world);
  add_forces();
}
void FixLbmCoupleLadd::post_force(int) { add_forces(); }

// total hydrodynamic force (3), torque (3), fluid mass created by (un)covering
// total force (3) and torque (3) on the group; the fluid mass (un)covering created; with
// several components, that mass per component
double FixLbmCoupleLadd::compute_vector(int n) {
  if (n < 6) return total_[n];
  double all = 0.0;
  MPI_Allreduce(n == 6 ? &mass_change_ : &component_mass_change_[n - 7], &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}

int FixLbmCoupleLadd::pack_reverse_comm(int n, int first, double *buf) {
  double **a = comm_mode_ == CommMode::kForce ? hforce_ : link_;
  const int size = comm_mode_ == CommMode::kForce ? 6 : lb::kLinkSums;
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int c = 0; c < size; c++) buf[m++] = a[i][c];
  return size;
}

void FixLbmCoupleLadd::unpack_reverse_comm(int n, int *list, double *buf) {
  double **a = comm_mode_ == CommMode::kForce ? hforce_ : link_;
  const int size = comm_mode_ == CommMode::kForce ? 6 : lb::kLinkSums;
  int m = 0;
  for (int k = 0; k < n; k++)
    for (int c = 0; c < size; c++) a[list[k]][c] += buf[m++];
}

// the implicit link velocity, owner to ghosts (a velocity: no periodic shift)
int FixLbmCoupleLadd::pack_comm(int n, int *list, double *buf, int, int *) {
  int m = 0;
  for (int k = 0; k < n; k++)
    for (int c = 0; c < 6; c++) buf[m++] = yb_[list[k]][c];
  return 6;
}

void FixLbmCoupleLadd::unpack_comm(int n, int first, double *buf) {
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int c = 0; c < 6; c++) yb_[i][c] = buf[m++];
}

void FixLbmCoupleLadd::grow_arrays(int nmax) {
  memory->grow(hforce_, nmax, 6, "lbm/couple/ladd:hforce");
  if (implicit_) {
    memory->grow(link_, nmax, fluids::lb::kLinkSums, "lbm/couple/ladd:link");
    memory->grow(yb_, nmax, 6, "lbm/couple/ladd:yb");
  }
  for (int i = nmax_; i < nmax; i++)
    for (int c = 0; c < 6; c++) hforce_[i][c] = 0.0;
  nmax_ = nmax;
  array_atom = hforce_;
}

void FixLbmCoupleLadd::copy_arrays(int i, int j, int) {
  for (int c = 0; c < 6; c++) hforce_[j][c] = hforce_[i][c];
}

// the held force travels with the grain between LB steps (sub-cycling)
int FixLbmCoupleLadd::pack_exchange(int i, double *buf) {
  for (int c = 0; c < 6; c++) buf[c] = hforce_[i][c];
  return 6;
}

int FixLbmCoupleLadd::unpack_exchange(int nlocal, double *buf) {
  for (int c = 0; c < 6; c++) hforce_[nlocal][c] = buf[c];
  return 6;
}

// The held force of each grain: with sub-cycling (every N) it acts until the next LB call,
// and a run's first step applies it, so a restart must keep it to continue bitwise.
int FixLbmCoupleLadd::pack_restart(int i, double *buf) {
  buf[0] = 7;
  for (int c = 0; c < 6; c++) buf[1 + c] = hforce_[i][c];
  return 7;
}

void FixLbmCoupleLadd::unpack_restart(int nlocal, int nth) {
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  for (int c = 0; c < 6; c++) hforce_[nlocal][c] = extra[nlocal][m + 1 + c];
}

int FixLbmCoupleLadd::size_restart(int) { return 7; }
int FixLbmCoupleLadd::maxsize_restart() { return 7; }

// Global restart: the fluid mass (un)covering created, in total and per component, after a
// marker (files written before components hold the total alone)
namespace {
constexpr double kRestartComponents = 31.0913;
}

void FixLbmCoupleLadd::write_restart(FILE *fp) {
  std::vector<double> mine(1 + component_mass_change_.size()), all(mine.size());
  mine[0] = mass_change_;
  for (std::size_t c = 0; c < component_mass_change_.size(); c++) mine[1 + c] = component_mass_change_[c];
  MPI_Allreduce(mine.data(), all.data(), static_cast<int>(mine.size()), MPI_DOUBLE, MPI_SUM, world);
  if (comm->me != 0) return;
  std::vector<double> buf = {kRestartComponents, static_cast<double>(component_mass_change_.size())};
  buf.insert(buf.end(), all.begin(), all.end());
  const int size = static_cast<int>(buf.size() * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(buf.data(), sizeof(double), buf.size(), fp);
}

// the totals live on rank 0 from here on (compute_vector sums over ranks); init() sizes
// the per-component ones to the lattice's components
void FixLbmCoupleLadd::restart(char *buf) {
  const double *b = reinterpret_cast<double *>(buf);
  const bool marked = b[0] == kRestartComponents;
  const double total = marked ? b[2] : b[0];
  mass_change_ = comm->me == 0 ? total : 0.0;
  component_mass_change_.clear();
  if (marked)
    for (int c = 0; c < static_cast<int>(b[1]); c++) component_mass_change_.push_back(comm->me == 0 ? b[3 + c] : 0.0);
}

double FixLbmCoupleLadd::memory_usage() {
  return static_cast<double>(nmax_) * (6 + (implicit_ ? fluids::lb::kLinkSums + 6 : 0)) * sizeof(double);
}
