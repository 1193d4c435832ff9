/* fix sphdem/outlet: see fix_sphdem_outlet.h and docs/styles/fix_sphdem_outlet.md. */

#include "fix_sphdem_outlet.h"

#include <cmath>
#include <cstring>

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_sphdem_fluid.h"
#include "group.h"
#include "modify.h"
#include "partner_fix.h"
#include "region.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

// fix ID group sphdem/outlet FLUIDFIX plane PX PY PZ NX NY NZ | region REGION [every N]
FixSphdemOutlet::FixSphdemOutlet(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  if (narg < 4) fail("needs the ID of a fix sphdem/fluid: fix ID group sphdem/outlet FLUIDFIX plane|region ...");
  fluid_id_ = new char[strlen(arg[3]) + 1];
  strcpy(fluid_id_, arg[3]);
  const FluidsBundle::StyleArgs args(lmp, FluidsBundle::fix_prefix(style, id), narg, arg);
  nevery = 1;
  for (int iarg = 4; iarg < narg;) {
    const char *key = arg[iarg];
    if (!strcmp(key, "plane")) {
      for (int d = 0; d < 3; d++) point_[d] = args.number(iarg + 1 + d, key);
      for (int d = 0; d < 3; d++) normal_[d] = args.number(iarg + 4 + d, key);
      const double len = std::sqrt(normal_[0] * normal_[0] + normal_[1] * normal_[1] + normal_[2] * normal_[2]);
      if (len == 0.0) fail("keyword 'plane': the normal must not be the zero vector");
      for (double &c : normal_) c /= len;
      use_plane_ = true;
      iarg += 7;
    } else if (!strcmp(key, "region")) {
      const char *r = args.word(iarg + 1, key, "a region ID");
      if (domain->find_region(r) < 0) fail("keyword 'region': region '%s' does not exist", r);
      region_id_ = new char[strlen(r) + 1];
      strcpy(region_id_, r);
      iarg += 2;
    } else if (!strcmp(key, "every")) {
      nevery = args.whole(iarg + 1, key);
      iarg += 2;
    } else {
      fail("unknown keyword '%s'", key);
    }
  }
  if (use_plane_ == (region_id_ != nullptr))
    fail("needs exactly one of 'plane PX PY PZ NX NY NZ' (removes what passes it along the normal) and "
         "'region REGION' (removes what leaves the region)");
  force_reneighbor = 1;
  next_reneighbor = -1;
  vector_flag = 1;
  size_vector = 2;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
}

FixSphdemOutlet::~FixSphdemOutlet() {
  delete[] fluid_id_;
  delete[] region_id_;
}

int FixSphdemOutlet::setmask() { return PRE_EXCHANGE | END_OF_STEP; }

void FixSphdemOutlet::init() {
  fluid_ = static_cast<FixSphdemFluid *>(FluidsBundle::partner_fix(
      modify, FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)), fluid_id_, "sphdem/fluid"));
  if (region_id_) {
    const int ireg = domain->find_region(region_id_);
    if (ireg < 0) fail("region '%s' does not exist", region_id_);
    region_ = domain->regions[ireg];
  }
  // only liquid leaves: the group's boundary particles of the fluid, if any, stay
  if (groupbit == fluid_->boundary_groupbit())
    fail("the group is the boundary group of fix sphdem/fluid %s: use the fluid's free particles", fluid_id_);
  // it deletes the atoms of its group that cross: a grain in the group would be deleted too
  int loc = 0, all = 0, type = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & groupbit) && !(atom->mask[i] & fluid_->groupbit)) { loc++; type = atom->type[i]; }
  int counts[2] = {loc, type}, sums[2];
  MPI_Allreduce(counts, sums, 2, MPI_INT, MPI_MAX, world);
  MPI_Allreduce(&loc, &all, 1, MPI_INT, MPI_SUM, world);
  if (all > 0)
    fail("group '%s' holds %d atoms that are not in the group '%s' of fix sphdem/fluid %s (e.g. of type %d: "
         "grains): the outlet deletes only liquid, so give it the fluid's group or a group of fluid atoms",
         group->names[igroup], all, group->names[fluid_->igroup], fluid_id_, sums[1]);
}

bool FixSphdemOutlet::removable(int i) const {
  return (atom->mask[i] & groupbit) && !(atom->mask[i] & fluid_->boundary_groupbit());
}

void FixSphdemOutlet::setup(int) { next_reneighbor = -1; }

// Every N steps: a cheap scan; only when liquid has crossed does the outlet ask for the
// re-neighbouring that deletes it (a re-neighbouring of the whole cell, walls included, is
// far dearer than the scan).
void FixSphdemOutlet::end_of_step() {
  int local = 0, any = 0;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal && !local; i++)
    if (removable(i) && outside(atom->x[i])) local = 1;
  MPI_Allreduce(&local, &any, 1, MPI_INT, MPI_MAX, world);
  if (any) next_reneighbor = update->ntimestep + 1;
}

bool FixSphdemOutlet::outside(const double *x) const {
  if (use_plane_)
    return (x[0] - point_[0]) * normal_[0] + (x[1] - point_[1]) * normal_[1] + (x[2] - point_[2]) * normal_[2] > 0.0;
  return !region_->match(x[0], x[1], x[2]);
}

// At every re-neighbouring (asked for by end_of_step or due anyway): delete what is out.
void FixSphdemOutlet::pre_exchange() {
  int nlocal = atom->nlocal;
  double local[2] = {0.0, 0.0};
  const double rho0 = fluid_->rho0();
  for (int i = 0; i < nlocal;) {
    if (removable(i) && outside(atom->x[i])) {
      local[0] += 1.0;
      local[1] += atom->rmass[i] / rho0;
      atom->avec->copy(nlocal - 1, i, 1);
      nlocal--;
    } else {
      i++;
    }
  }
  atom->nlocal = nlocal;
  double all[2];
  MPI_Allreduce(local, all, 2, MPI_DOUBLE, MPI_SUM, world);
  if (all[0] == 0.0) return;
  fluid_->note_fluid_atoms(-static_cast<bigint>(all[0]));  // removed on purpose: not lost
  removed_ += all[0];
  removed_volume_ += all[1];
  bigint nblocal = atom->nlocal;
  MPI_Allreduce(&nblocal, &atom->natoms, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (atom->map_style) {
    atom->nghost = 0;
    atom->map_init();
    atom->map_set();
  }
}

// liquid volume removed (m3, at the reference density), particles removed
double FixSphdemOutlet::compute_vector(int n) { return n == 0 ? removed_volume_ : removed_; }

void FixSphdemOutlet::write_restart(FILE *fp) {
  if (comm->me != 0) return;
  const double buf[2] = {removed_, removed_volume_};
  int size = 2 * static_cast<int>(sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(buf, sizeof(double), 2, fp);
}

void FixSphdemOutlet::restart(char *buf) {
  const double *list = reinterpret_cast<double *>(buf);
  removed_ = list[0];
  removed_volume_ = list[1];
}
