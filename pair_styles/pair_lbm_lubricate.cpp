/* pair_style lbm/lubricate: see pair_lbm_lubricate.h and docs/styles/pair_lbm_lubricate.md. */

#include "pair_lbm_lubricate.h"

#include <cmath>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_lbm_fluid.h"
#include "partner_fix.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "pair_type_tables.h"
#include "update.h"
#include "core/lb/ladd.h"

using namespace LAMMPS_NS;
namespace lb = fluids::lb;

PairLbmLubricate::PairLbmLubricate(LAMMPS *lmp) : Pair(lmp) {
  no_virial_fdotr_compute = 1;
  single_enable = 0;
  restartinfo = 0;
}

PairLbmLubricate::~PairLbmLubricate() {
  if (allocated) FluidsBundle::free_type_tables(this, memory);
}

void PairLbmLubricate::allocate() {
  allocated = 1;
  FluidsBundle::allocate_type_tables(this, atom, memory);
}

// pair_style lbm/lubricate LBFIX [normal HN] [tangential HT] [hmin HMIN] [delta D]  (lattice spacings)
void PairLbmLubricate::settings(int narg, char **arg) {
  if (narg < 1) fail("needs the ID of a fix lbm/fluid: pair_style lbm/lubricate LBFIX ...");
  fluid_id_ = arg[0];
  FluidsBundle::StyleArgs args(lmp, "Pair lbm/lubricate", narg, arg);
  for (int iarg = 1; iarg < narg;) {
    if (!strcmp(arg[iarg], "normal")) { hn_ = args.positive(iarg + 1, "normal"); iarg += 2; }
    else if (!strcmp(arg[iarg], "tangential")) { ht_ = args.positive(iarg + 1, "tangential"); iarg += 2; }
    else if (!strcmp(arg[iarg], "hmin")) { hmin_ = args.positive(iarg + 1, "hmin"); iarg += 2; }
    else if (!strcmp(arg[iarg], "delta")) { delta_ = args.number(iarg + 1, "delta"); delta_user_ = true; iarg += 2; }
    else fail("unknown keyword '%s'", arg[iarg]);
  }
  if (hmin_ >= hn_ || hmin_ >= ht_) fail("hmin %g must be below both cutoffs (normal %g, tangential %g)", hmin_, hn_, ht_);
}

void PairLbmLubricate::coeff(int narg, char **arg) {
  if (narg != 2) fail("pair_coeff takes only the two type ranges (got %d arguments)", narg);
  if (!allocated) allocate();
  if (FluidsBundle::mark_type_pairs(this, force, atom, arg[0], arg[1]) == 0)
    fail("pair_coeff %s %s matches no type pair", arg[0], arg[1]);
}

void PairLbmLubricate::init_style() {
  if (force->newton_pair) fail("requires 'newton off' (as pair gran does)");
  if (!atom->radius_flag || !atom->omega_flag || !atom->torque_flag) fail("requires atom_style granular (spheres)");
  fluid_ = static_cast<FixLbmFluid *>(FluidsBundle::partner_fix(
      modify, FluidsBundle::StyleArgs(lmp, "Pair lbm/lubricate"), fluid_id_.c_str(), "lbm/fluid"));
  const double dx = fluid_->dx();
  params_.mu = fluid_->nu() * fluid_->rho_ref();
  mu_unit_.clear();
  if (fluid_->components() > 1)
    for (int c = 0; c < fluid_->components(); c++) mu_unit_.push_back(fluid_->component_nu(c) * fluid_->rho_ref());
  rho_c_.assign(mu_unit_.size(), 0.0);
  params_.hc_normal = hn_ * dx;
  params_.hc_tangential = ht_ * dx;
  params_.hmin = hmin_ * dx;
  // default: the calibrated hydrodynamic radius of the lattice's operator
  // (tau from the fix's parameters: its init() runs after the pair's)
  const double dt_lb = fluid_->every() * update->dt / fluid_->substeps();
  const double tau = 0.5 + 3.0 * fluid_->nu() * dt_lb / (dx * dx);
  if (!delta_user_) delta_ = fluids::lb::hydrodynamic_radius_shift(fluid_->is_trt(), tau);
  shift_ = delta_ * dx;
  double r = 0.0;
  for (int i = 0; i < atom->nlocal; i++) r = std::fmax(r, atom->radius[i]);
  MPI_Allreduce(&r, &maxrad_, 1, MPI_DOUBLE, MPI_MAX, world);
  neighbor->request(this);
}

double PairLbmLubricate::init_one(int i, int j) {
  if (setflag[i][j] == 0 && setflag[j][i] == 0) fail("pair_coeff %d %d is not set", i, j);
  return 2.0 * (maxrad_ + std::fmax(shift_, 0.0)) + std::fmax(params_.hc_normal, params_.hc_tangential);
}

void PairLbmLubricate::compute(int eflag, int vflag) {
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = 0;
  double **x = atom->x, **v = atom->v, **om = atom->omega, **f = atom->f, **t = atom->torque;
  const double *radius = atom->radius;
  const int nlocal = atom->nlocal;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      double n[3] = {x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]};
      const double r = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      const double ai = radius[i] + shift_, aj = radius[j] + shift_;  // hydrodynamic radii
      const double h = r - ai - aj;
      if (h >= std::fmax(params_.hc_normal, params_.hc_tangential) || r <= 0.0) continue;
      for (int d = 0; d < 3; d++) n[d] /= r;
      double u12[3];
      lb::surface_velocity(n, v[i], om[i], ai, v[j], om[j], aj, u12);
      lb::LubricationParams p = params_;
      p.mu = gap_viscosity(x[i], n, ai, h);
      const lb::LubricationForce lf = lb::lubrication(n, h, u12, ai, aj, p);
      for (int d = 0; d < 3; d++) {
        f[i][d] += lf.f1[d];
        t[i][d] += lf.t1[d];
      }
      if (j < nlocal) {
        const double *ft = lf.f1_tangential;
        const double tj[3] = {aj * (n[1] * ft[2] - n[2] * ft[1]), aj * (n[2] * ft[0] - n[0] * ft[2]),
                              aj * (n[0] * ft[1] - n[1] * ft[0])};
        for (int d = 0; d < 3; d++) {
          f[j][d] -= lf.f1[d];
          t[j][d] += tj[d];
        }
      }
    }
  }
  wall_forces();
}

// Lattice walls are the box faces of non-periodic dimensions (a2 -> infinity limit),
// moving with the lattice fix's wall velocity.
void PairLbmLubricate::wall_forces() {
  double **x = atom->x, **v = atom->v, **om = atom->omega, **f = atom->f, **t = atom->torque;
  const double *radius = atom->radius;
  const int *type = atom->type;
  const double hc = std::fmax(params_.hc_normal, params_.hc_tangential);
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    if (!setflag[type[i]][type[i]]) continue;
    for (int d = 0; d < 3; d++) {
      if (domain->periodicity[d]) continue;
      for (int side = 0; side < 2; side++) {
        const double ai = radius[i] + shift_;
        const double h = side == 0 ? x[i][d] - domain->boxlo[d] - ai : domain->boxhi[d] - x[i][d] - ai;
        if (h >= hc) continue;
        double n[3] = {0, 0, 0};
        n[d] = side == 0 ? -1.0 : 1.0;
        double uw[3];
        fluid_->wall_velocity(2 * d + side, uw);
        const double zero[3] = {0, 0, 0};
        double u12[3];
        lb::surface_velocity(n, v[i], om[i], ai, uw, zero, 0.0, u12);
        lb::LubricationParams p = params_;
        p.mu = gap_viscosity(x[i], n, ai, h);
        const lb::LubricationForce lf = lb::lubrication(n, h, u12, ai, 0.0, p);
        for (int c = 0; c < 3; c++) {
          f[i][c] += lf.f1[c];
          t[i][c] += lf.t1[c];
        }
      }
    }
  }
}

// With several components the fluid in a gap may be either (a grain at an interface, a
// droplet between two grains): its dynamic viscosity sum_c rho_c rho_ref nu_c, from the
// densities the last LB step found around the gap's middle (the node cell there; its solid
// corners inside the grains left out, the grains' surface nodes holding the virtual fluid).
// The middle of a gap at a subdomain's edge may lie past this rank's halo: then the nearest
// cell of the storage. Where no fluid node is near (a gap closed inside a solid), the fix's
// nu and rho.
double PairLbmLubricate::gap_viscosity(const double x1[3], const double n[3], double a1, double h) {
  if (mu_unit_.empty()) return params_.mu;
  const double dx = fluid_->dx();
  const double along = a1 + 0.5 * std::fmax(h, 0.0);
  double p[3];
  for (int d = 0; d < 3; d++)
    p[d] = (x1[d] + along * n[d] - domain->boxlo[d]) / dx - 0.5 - fluid_->node_lo(d);
  if (!lb::local_composition(fluid_->lattice(), fluid_->interaction_fields(), p, rho_c_.data())) return params_.mu;
  double mu = 0.0;
  for (std::size_t c = 0; c < mu_unit_.size(); c++) mu += rho_c_[c] * mu_unit_[c];
  return mu;
}
