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
#include "core/sph/kernels.h"

using namespace LAMMPS_NS;
using fluids::sph::CubicSpline;
using fluids::sph::WendlandC2;

PairSphdem::PairSphdem(LAMMPS *lmp) : Pair(lmp) {
  no_virial_fdotr_compute = 1;
  single_enable = 0;
  restartinfo = 0;
}

PairSphdem::~PairSphdem() {
  memory->destroy(omega_sum_);
  memory->destroy(fill_sum_);
  memory->sfree(packed_);
  if (allocated) FluidsBundle::free_type_tables(this, memory);
}

void PairSphdem::allocate() {
  allocated = 1;
  FluidsBundle::allocate_type_tables(this, atom, memory);
}

// pair_style sphdem [kernel wendland|cubicspline] [viscosity laminar | stress | artificial ALPHA]
//                   [pressure sum|difference]
void PairSphdem::settings(int narg, char **arg) {
  for (int iarg = 0; iarg < narg;) {
    if (!strcmp(arg[iarg], "kernel")) {
      if (iarg + 1 >= narg) fail("keyword 'kernel' needs wendland or cubicspline");
      if (!strcmp(arg[iarg + 1], "wendland")) kernel_ = 0;
      else if (!strcmp(arg[iarg + 1], "cubicspline")) kernel_ = 1;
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
        alpha_ = FluidsBundle::StyleArgs(lmp, "Pair sphdem", narg, arg).positive(iarg + 2, "viscosity artificial");
        viscosity_ = Viscosity::Artificial;
        iarg += 3;
      } else fail("unknown viscosity '%s' (use laminar, stress or artificial ALPHA)", arg[iarg + 1]);
    } else if (!strcmp(arg[iarg], "pressure")) {
      if (iarg + 1 >= narg) fail("keyword 'pressure' needs sum or difference");
      if (!strcmp(arg[iarg + 1], "sum")) pressure_ = PressureForm::Sum;
      else if (!strcmp(arg[iarg + 1], "difference")) pressure_ = PressureForm::Difference;
      else fail("unknown pressure form '%s' (use sum or difference)", arg[iarg + 1]);
      iarg += 2;
    } else fail("unknown keyword '%s'", arg[iarg]);
  }
}

template <class Kernel> PairSphdem::LoopFn PairSphdem::select_force_loop() const {
  if (pressure_ == PressureForm::Sum) {
    if (viscosity_ == Viscosity::Laminar) return &PairSphdem::force_loop<Kernel, Viscosity::Laminar, PressureForm::Sum>;
    if (viscosity_ == Viscosity::Stress) return &PairSphdem::force_loop<Kernel, Viscosity::Stress, PressureForm::Sum>;
    return &PairSphdem::force_loop<Kernel, Viscosity::Artificial, PressureForm::Sum>;
  }
  if (viscosity_ == Viscosity::Laminar) return &PairSphdem::force_loop<Kernel, Viscosity::Laminar, PressureForm::Difference>;
  if (viscosity_ == Viscosity::Stress) return &PairSphdem::force_loop<Kernel, Viscosity::Stress, PressureForm::Difference>;
  return &PairSphdem::force_loop<Kernel, Viscosity::Artificial, PressureForm::Difference>;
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
  if (!fluid_) fail("requires fix sphdem/fluid on the fluid atoms");
  check_hybrid_coeffs();
  // The fluid fix decides hmax (and with it the cutoff) in its init(); make sure it
  // has done so before init_one() reads it.
  fluid_->init();

  if (kernel_ == 0) {
    density_rate_ = &PairSphdem::density_rate_loop<WendlandC2>;
    forces_ = select_force_loop<WendlandC2>();
  } else {
    density_rate_ = &PairSphdem::density_rate_loop<CubicSpline>;
    forces_ = select_force_loop<CubicSpline>();
  }
  neighbor->request(this);  // half list, newton off
  membership_checked_ = false;
  wall_pairs_built_ = -1;  // a new run's setup re-orders atoms, possibly at the same step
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

const std::vector<PairSphdem::WallPair> &PairSphdem::wall_pairs() {
  if (wall_pairs_built_ != neighbor->lastcall || wall_pairs_nall_ != atom->nlocal + atom->nghost)
    build_wall_pairs();
  return wall_pairs_;
}

// Fluid-boundary pairs within the cutoff plus the skin, rebuilt at each re-neighbouring:
// local mobile fluid with every boundary particle, then local boundary particles with
// ghost mobile fluid (a ghost-ghost pair touches nothing local).
void PairSphdem::build_wall_pairs() {
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  const int *mask = atom->mask;
  double **x = atom->x;
  const int wallbit = fluid_->boundary_groupbit(), fluidbit = fluid_->groupbit;
  const double reach = fluid_->cutoff() + neighbor->skin, reach2 = reach * reach;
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

double PairSphdem::init_one(int i, int j) {
  if (setflag[i][j] == 0 && setflag[j][i] == 0) fail("pair_coeff %d %d is not set", i, j);
  return fluid_ ? fluid_->cutoff() : 0.0;
}

/* One step of the fluid, as called by Verlet:
   1. ghosts get density, porosity and mass (h follows);
   2. density-rate loop: d rho/dt and the Omega sum;
   3. the fluid fix advances rho (if a step is due) and derives h, P, Omega, c;
   4. ghosts get the new state; 5. force loop: pressure and viscosity. */
void PairSphdem::compute(int eflag, int vflag) {
  const double t0 = MPI_Wtime();
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = 0;
  // with fix sphdem/fluid's substeps the sums run at the fluid steps only; the fluid fix
  // applies their forces as impulses and advances the density over the whole interval
  if (!fluid_->fluid_step() || !fluid_->has_fluid_atoms()) return;

  if (atom->nmax > nmax_) {
    nmax_ = atom->nmax;
    memory->destroy(omega_sum_);
    memory->create(omega_sum_, nmax_, "pair:omega_sum");
    memory->destroy(fill_sum_);
    memory->create(fill_sum_, nmax_, "pair:fill_sum");
  }
  // again when atoms arrived (an insertion fix's grains join group 'all', maybe the fluid's)
  if (!membership_checked_ || membership_natoms_ != atom->natoms) check_membership();
  wall_pairs();
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    fluid_->hsml[i] = fluid_->smoothing_length(atom->rmass[i], fluid_->rho[i]);
    fluid_->hinv[i] = 1.0 / fluid_->hsml[i];
  }
  fluid_->communicate(FixSphdemFluid::COMM_DENSITY);
  pack_atoms(false);
  (this->*density_rate_)();
  fluid_->update_state(omega_sum_, fill_sum_);
  fluid_->communicate(FixSphdemFluid::COMM_STATE);
  pack_atoms(true);
  (this->*forces_)();
  fluid_->add_sph_seconds(MPI_Wtime() - t0);
}

// Copy what the loops read into one record per atom; `state` adds the values that the
// fluid fix derives after the density step (and refreshes h).
void PairSphdem::pack_atoms(bool state) {
  const int nall = atom->nlocal + atom->nghost;
  if (nall > npacked_) {
    npacked_ = atom->nmax;
    packed_ = static_cast<Packed *>(memory->srealloc(packed_, sizeof(Packed) * npacked_, "pair:packed"));
  }
  double **x = atom->x, **v = atom->v;
  const double *rmass = atom->rmass;
  const double *h = fluid_->hsml, *hinv = fluid_->hinv;
  const int *mask = atom->mask;
  const int wallbit = fluid_->boundary_groupbit();
  const bool diff = pressure_ == PressureForm::Difference;
  for (int i = 0; i < nall; i++) {
    Packed &p = packed_[i];
    p.wall = mask[i] & wallbit;
    p.x = x[i][0];
    p.y = x[i][1];
    p.z = x[i][2];
    p.h = h[i];
    p.hinv = hinv[i];
    if (!state) {
      p.vx = v[i][0];
      p.vy = v[i][1];
      p.vz = v[i][2];
      p.m = rmass[i];
      p.rho = fluid_->rho[i];
    } else {
      p.pterm = fluid_->pterm[i];
      p.rho = fluid_->rho[i];
      p.cs = fluid_->csound[i];
      // the pressure itself, for the difference form only (the fluid fix holds it for its
      // local atoms; ghosts carry rho and eps)
      if (diff) p.p = i < atom->nlocal ? fluid_->press[i] : fluid_->eos().pressure(p.rho, fluid_->eps[i]);
    }
  }
}

// The loops visit the pairs of LIGGGHTS's half list between two mobile atoms or two
// boundary particles (walls only meet each other there, in the Omega and fill sums, unless
// the script excludes them), then each mobile-boundary pair of wall_pairs_. Per-atom work
// runs over the fluid group's local atoms (listed by LIGGGHTS or not).
template <class Kernel> void PairSphdem::density_rate_loop() {
  const Packed *__restrict P = packed_;
  double *__restrict drho = fluid_->drho;
  double *__restrict osum = omega_sum_;
  double *__restrict fill = fill_sum_;
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const int fluidbit = fluid_->groupbit;
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  constexpr double s2 = Kernel::support * Kernel::support;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & fluidbit)) continue;
    drho[i] = 0.0;
    osum[i] = P[i].m * Kernel::dw_dh(0.0, P[i].hinv);  // self term
    fill[i] = 0.0;
  }
  // one pair: i's sums into di, oi, fi; j's straight into its arrays when j is local
  auto pair = [&](int i, int j, double &di, double &oi, double &fi) {
    const Packed &a = P[i], &b = P[j];
    double dx, dy, dz, rsq;
    if (!in_support(a, b, s2, dx, dy, dz, rsq)) return;
    const double r = std::sqrt(rsq);
    const double udotx = (a.vx - b.vx) * dx + (a.vy - b.vy) * dy + (a.vz - b.vz) * dz;
    double gi, dhi;
    Kernel::grad_and_dh(r, a.hinv, gi, dhi);
    di += b.m * udotx * gi;
    oi += b.m * dhi;
    // W = h^-3 f(r/h) gives W = -(h dW/dh + r^2 F)/3: the fill costs no kernel call
    fi += b.m / b.rho * -(a.h * dhi + rsq * gi) / 3.0;
    if (j < nlocal) {
      double gj, dhj;
      Kernel::grad_and_dh(r, b.hinv, gj, dhj);
      drho[j] += a.m * udotx * gj;
      osum[j] += a.m * dhj;
      fill[j] += a.m / a.rho * -(b.h * dhj + rsq * gj) / 3.0;
    }
  };
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const bool iwall = P[i].wall;
    double di = 0.0, oi = 0.0, fi = 0.0;
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (P[j].wall == iwall) pair(i, j, di, oi, fi);
    }
    drho[i] += di;
    osum[i] += oi;
    fill[i] += fi;
  }
  for (const WallPair &w : wall_pairs_) pair(w.i, w.j, drho[w.i], osum[w.i], fill[w.i]);
  // d rho_a/dt = (1/Omega_a) sum_b m_b u_ab . grad W_ab(h_a); the neighbours' fill of the
  // kernel as a share of the room the particle itself leaves (1 in the bulk, 0 alone)
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & fluidbit)) continue;
    double om = 1.0 + P[i].h / (3.0 * fluid_->rho[i]) * osum[i];
    if (om < 0.1) om = 0.1;
    drho[i] /= om;
    fill[i] /= 1.0 - P[i].m / P[i].rho * Kernel::w(0.0, P[i].hinv);
  }
}

template <class Kernel, PairSphdem::Viscosity V, PairSphdem::PressureForm PF> void PairSphdem::force_loop() {
  double **f = atom->f;
  const Packed *__restrict P = packed_;
  double **fs = fluid_->fsph;
  const double mu2 = 2.0 * fluid_->mu();
  const double alpha = alpha_;
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const int fluidbit = fluid_->groupbit;
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  constexpr double s2 = Kernel::support * Kernel::support;

  for (int i = 0; i < nlocal; i++)
    if (mask[i] & fluidbit) fs[i][0] = fs[i][1] = fs[i][2] = 0.0;
  // Difference form: each atom's share w of it (1 in a full kernel, boundary particles
  // included, 0 at a free surface; the rest is the sum form) and its two sums, finished
  // after the pair loop
  constexpr bool diff = PF == PressureForm::Difference;
  if (diff) {
    diff_.assign(nlocal, DifferenceSums());
    for (int i = 0; i < nlocal; i++)
      if (mask[i] & fluidbit) diff_[i].share = fluids::sph::difference_share(fill_sum_[i]);
  }
  // one pair: the force on i into fi[3]; j gets the opposite when local (the difference
  // form's pair terms go to the two atoms' own sums instead)
  auto pair = [&](int i, int j, double *fi) {
    const Packed &a = P[i], &b = P[j];
    double dx, dy, dz, rsq;
    if (!in_support(a, b, s2, dx, dy, dz, rsq)) return;
    const double r = std::sqrt(rsq);
    const double fi_k = Kernel::grad_factor(r, a.hinv), fj_k = Kernel::grad_factor(r, b.hinv);
    // pressure: -(P_a/(Omega_a rho_a rho_b) grad W(h_a) + P_b/(Omega_b rho_a rho_b) grad W(h_b))
    const double rr = a.rho / b.rho;
    const double s_sum = a.pterm * fi_k * rr + b.pterm * fj_k / rr;
    double s = diff ? 0.0 : s_sum;
    const double fbar = 0.5 * (fi_k + fj_k);  // symmetric kernel gradient for viscosity
    const double ux = a.vx - b.vx, uy = a.vy - b.vy, uz = a.vz - b.vz;
    // The pair force on i is m_i m_j (-s x_ab + qv u_ab); j gets the opposite.
    double qv = 0.0;
    if (V == Viscosity::Laminar) {
      // Morris et al. (1997): 2 mu/(rho_a rho_b) (x_ab.grad W)/(r^2 + 0.01 h^2) u_ab
      const double hbar = 0.5 * (a.h + b.h);
      qv = mu2 / (a.rho * b.rho) * fbar * rsq / (rsq + 0.01 * hbar * hbar);
    } else if (V == Viscosity::Stress) {
      // The full viscous stress's dissipation (Monaghan & Gingold 1983, Espanol & Revenga 2003):
      // 2 (d + 2) mu/(rho_a rho_b) (u_ab.x_ab)/(r^2 + 0.01 h^2) grad W-bar, along x_ab, which is
      // nu (lap u + 2 grad div u) in full kernels and dissipates 2 mu e:e (+ mu (div u)^2), so a
      // free surface is stress-free for potential flow (docs/theory.md); enters like a pressure.
      const double hbar = 0.5 * (a.h + b.h);
      const double udotx = ux * dx + uy * dy + uz * dz;
      s -= 5.0 * mu2 / (a.rho * b.rho) * fbar * udotx / (rsq + 0.01 * hbar * hbar);
    } else {
      // Monaghan (1992, 1997): Pi_ab = -alpha v_sig w_ab / (2 rho_ab), w_ab = u_ab.x_ab/r < 0,
      // v_sig = c_a + c_b - 2 w_ab; enters like a pressure term.
      const double udotx = ux * dx + uy * dy + uz * dz;
      if (udotx < 0.0) {
        const double w = udotx / r;
        const double vsig = a.cs + b.cs - 2.0 * w;
        s += -alpha * vsig * w / (a.rho + b.rho) * fbar;
      }
    }
    const double mm = a.m * b.m;
    const double fx = mm * (-s * dx + qv * ux);
    const double fy = mm * (-s * dy + qv * uy);
    const double fz = mm * (-s * dz + qv * uz);
    fi[0] += fx;
    fi[1] += fy;
    fi[2] += fz;
    if (j < nlocal) {
      fs[j][0] -= fx;
      fs[j][1] -= fy;
      fs[j][2] -= fz;
    }
    if (diff) {
      // the sum form's pair force, by each atom's share of it
      const double c = mm * s_sum;
      DifferenceSums &di = diff_[i];
      const double ci = c * (1.0 - di.share);
      fi[0] -= ci * dx;
      fi[1] -= ci * dy;
      fi[2] -= ci * dz;
      // moment and gradient sums; b's use x_ba and P_a - P_b, so the same vector
      const double dp = b.p - a.p;
      const double wb = -b.m / b.rho * fbar, wa = -a.m / a.rho * fbar;
      di.moment.add(wb, dx, dy, dz);
      di.grad[0] -= wb * dp * dx;
      di.grad[1] -= wb * dp * dy;
      di.grad[2] -= wb * dp * dz;
      if (j < nlocal) {
        DifferenceSums &dj = diff_[j];
        const double cj = c * (1.0 - dj.share);
        fs[j][0] += cj * dx;
        fs[j][1] += cj * dy;
        fs[j][2] += cj * dz;
        dj.moment.add(wa, dx, dy, dz);
        dj.grad[0] -= wa * dp * dx;
        dj.grad[1] -= wa * dp * dy;
        dj.grad[2] -= wa * dp * dz;
      }
    }
  };
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const bool iwall = P[i].wall;
    double fi[3] = {0.0, 0.0, 0.0};
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (P[j].wall == iwall) pair(i, j, fi);
    }
    fs[i][0] += fi[0];
    fs[i][1] += fi[1];
    fs[i][2] += fi[2];
  }
  for (const WallPair &w : wall_pairs_) pair(w.i, w.j, fs[w.i]);
  if (diff)
    for (int i = 0; i < nlocal; i++) {
      DifferenceSums &di = diff_[i];
      if (!(mask[i] & fluidbit) || di.share == 0.0) continue;
      // -m_a/rho_a grad P_a, the corrected gradient by the atom's share
      double *g = di.grad;
      di.moment.solve(g);
      const double c = -di.share * atom->rmass[i] / fluid_->rho[i];
      fs[i][0] += c * g[0];
      fs[i][1] += c * g[1];
      fs[i][2] += c * g[2];
    }
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & fluidbit)) continue;
    f[i][0] += fs[i][0];
    f[i][1] += fs[i][1];
    f[i][2] += fs[i][2];
  }
}
