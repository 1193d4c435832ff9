/* The SPH fluid model: see model.h. The pair loops are templates over the kernel, the
   viscosity and the pressure form, chosen once in configure(). */
#include "core/sph/model.h"

#include <algorithm>
#include <cmath>

#include "core/sph/capillary.h"

namespace fluids::sph {

template <class Kernel> void SphModel::select_loops() {
  density_rate_ = &SphModel::density_rate_loop<Kernel>;
  surface_normals_ = csf_forces_ = bound_surface_pressure_ = nullptr;
  if (options_.sigma > 0.0 && options_.tension_model == TensionModel::Csf) {
    surface_normals_ = &SphModel::surface_normals_loop<Kernel>;
    csf_forces_ = &SphModel::csf_force_loop<Kernel>;
    if (options_.laplace_bound) bound_surface_pressure_ = &SphModel::bound_surface_pressure_loop<Kernel>;
    csf_.profile.build<Kernel>();
  }
  diffusion_ = options_.diffusion > 0.0 ? &SphModel::pressure_diffusion_loop<Kernel> : nullptr;
  const bool sum = options_.pressure == PressureForm::Sum;
  switch (options_.viscosity) {
    case Viscosity::Laminar:
      forces_ = sum ? &SphModel::force_loop<Kernel, Viscosity::Laminar, PressureForm::Sum>
                    : &SphModel::force_loop<Kernel, Viscosity::Laminar, PressureForm::Difference>;
      break;
    case Viscosity::Stress:
      forces_ = sum ? &SphModel::force_loop<Kernel, Viscosity::Stress, PressureForm::Sum>
                    : &SphModel::force_loop<Kernel, Viscosity::Stress, PressureForm::Difference>;
      break;
    case Viscosity::Artificial:
      forces_ = sum ? &SphModel::force_loop<Kernel, Viscosity::Artificial, PressureForm::Sum>
                    : &SphModel::force_loop<Kernel, Viscosity::Artificial, PressureForm::Difference>;
      break;
  }
}

void SphModel::configure(const SphOptions &options) {
  options_ = options;
  csf_ = Csf();
  csf_.sigma = options_.tension_model == TensionModel::Csf ? options_.sigma : 0.0;
  csf_.wetting = options_.wetting;
  csf_.cos_theta = std::cos(options_.contact_angle * M_PI / 180.0);
  csf_.sin_theta = std::sin(options_.contact_angle * M_PI / 180.0);
  if (options_.kernel == KernelKind::Wendland) select_loops<WendlandC2>();
  else select_loops<CubicSpline>();
  update_state_ = options_.tension ? &SphModel::state_loop<true> : &SphModel::state_loop<false>;
  // surface tension: a sub-model of its own, one more pass over the pairs when asked for
  tension_ = SurfaceTension();
  if (options_.sigma > 0.0 && options_.tension_model == TensionModel::Cohesion) {
    tension_.resolve(options_.sigma, std::cos(options_.contact_angle * M_PI / 180.0), support() * options_.hfactor);
    cohesion_ = &SphModel::cohesion_forces;
  } else cohesion_ = nullptr;
}

double SphModel::support() const {
  return options_.kernel == KernelKind::Wendland ? WendlandC2::support : CubicSpline::support;
}

void SphModel::resize(int nmax) {
  if (nmax <= nmax_) return;
  SphFields &f = fields_;
  for (std::vector<double> *a : {&f.rho, &f.drho, &f.press, &f.h, &f.hinv, &f.pterm, &f.omega, &f.eps, &f.eps_prev,
                                 &f.csound, &f.omega_sum, &f.fill, &f.diff_share, &f.unfilled})
    a->resize(nmax);
  f.fsph.resize(3 * static_cast<size_t>(nmax));
  if (csf_forces_) {
    f.normal.resize(3 * static_cast<size_t>(nmax));
    f.colour_grad.resize(3 * static_cast<size_t>(nmax));
    f.wall_grad.resize(3 * static_cast<size_t>(nmax));
    f.colour.resize(nmax);
    f.curvature.resize(nmax);
  }
  f.grad_p.resize(3 * static_cast<size_t>(nmax));
  f.solid_flux.resize(3 * static_cast<size_t>(nmax));
  for (int i = nmax_; i < nmax; i++) reset_atom(i);
  nmax_ = nmax;
}

void SphModel::reset_atom(int i) {
  SphFields &f = fields_;
  f.rho[i] = rho0();
  f.drho[i] = f.press[i] = 0.0;
  f.h[i] = 0.0;
  f.hinv[i] = f.pterm[i] = 0.0;
  // created at the clear fluid's density: it takes the porosity where it is at its first
  // density step (a boundary particle made inside a bed starts at eps rho0)
  f.omega[i] = f.eps[i] = f.eps_prev[i] = 1.0;
  f.csound[i] = 0.0;
  f.fsph[3 * i] = f.fsph[3 * i + 1] = f.fsph[3 * i + 2] = 0.0;
  f.grad_p[3 * i] = f.grad_p[3 * i + 1] = f.grad_p[3 * i + 2] = 0.0;
  f.solid_flux[3 * i] = f.solid_flux[3 * i + 1] = f.solid_flux[3 * i + 2] = 0.0;
  f.diff_share[i] = 0.0;
  f.unfilled[i] = 0.0;
}

void SphModel::copy_atom(int from, int to) {
  SphFields &f = fields_;
  for (std::vector<double> *a : {&f.rho, &f.drho, &f.press, &f.h, &f.hinv, &f.pterm, &f.omega, &f.eps, &f.eps_prev,
                                 &f.csound, &f.diff_share, &f.unfilled})
    (*a)[to] = (*a)[from];
  for (int c = 0; c < 3; c++) {
    f.fsph[3 * to + c] = f.fsph[3 * from + c];
    f.grad_p[3 * to + c] = f.grad_p[3 * from + c];
  }
}

void SphModel::smoothing_lengths(const AtomView &atoms) {
  for (int i = 0; i < atoms.nlocal; i++) {
    fields_.h[i] = smoothing_length(atoms.mass[i], fields_.rho[i]);
    fields_.hinv[i] = 1.0 / fields_.h[i];
  }
}

void SphModel::density_rate(const AtomView &atoms, const PairLists &pairs) {
  (this->*density_rate_)(atoms, pairs);
  if (diffusion_) (this->*diffusion_)(atoms, pairs);
}

void SphModel::forces(const AtomView &atoms, const PairLists &pairs) {
  (this->*forces_)(atoms, pairs);
  frame_fresh_ = false;
  if (cohesion_) (this->*cohesion_)(atoms, pairs);
  if (csf_forces_) (this->*csf_forces_)(atoms, pairs);
}

// CSF, first pass (csf.h): the colour gradient g and the Shepard colour c of every local
// mobile atom, over its liquid and boundary neighbours, and its outward normal.
template <class Kernel> void SphModel::surface_normals_loop(const AtomView &atoms, const PairLists &pairs) {
  SphFields &fl = fields_;
  if (static_cast<int>(fl.normal.size()) < 3 * atoms.nall) {
    fl.normal.resize(3 * static_cast<size_t>(std::max(atoms.nall, nmax_)));
    fl.colour_grad.resize(3 * static_cast<size_t>(std::max(atoms.nall, nmax_)));
    fl.wall_grad.resize(3 * static_cast<size_t>(std::max(atoms.nall, nmax_)));
    fl.colour.resize(std::max(atoms.nall, nmax_));
    fl.curvature.resize(std::max(atoms.nall, nmax_));
  }
  const int nlocal = atoms.nlocal;
  double *g = fl.colour_grad.data(), *gw = fl.wall_grad.data(), *c = fl.colour.data();
  const double *rho = fl.rho.data(), *h = fl.h.data(), *hinv = fl.hinv.data(), *omega = fl.omega.data();
  constexpr double s2 = Kernel::support * Kernel::support;
  for (int i = 0; i < nlocal; i++) {
    g[3 * i] = g[3 * i + 1] = g[3 * i + 2] = 0.0;
    gw[3 * i] = gw[3 * i + 1] = gw[3 * i + 2] = 0.0;
    c[i] = atoms.mass[i] / rho[i] * Kernel::w(0.0, hinv[i]);
  }
  auto pair = [&](int i, int j) {
    double dx = atoms.x[i][0] - atoms.x[j][0], dy = atoms.x[i][1] - atoms.x[j][1], dz = atoms.x[i][2] - atoms.x[j][2];
    const double rsq = dx * dx + dy * dy + dz * dz;
    const double hm = std::fmax(h[i], h[j]);
    if (rsq >= s2 * hm * hm) return;
    const double r = std::sqrt(rsq);
    const double fbar = 0.5 * (Kernel::grad_factor(r, hinv[i]) / omega[i] + Kernel::grad_factor(r, hinv[j]) / omega[j]);
    const double vi = atoms.mass[i] / rho[i], vj = atoms.mass[j] / rho[j];
    if (atoms.mobile(i)) {
      g[3 * i] += vj * fbar * dx;
      g[3 * i + 1] += vj * fbar * dy;
      g[3 * i + 2] += vj * fbar * dz;
      c[i] += vj * Kernel::w(r, hinv[i]);
      if (atoms.wall(j)) {
        gw[3 * i] += vj * fbar * dx;
        gw[3 * i + 1] += vj * fbar * dy;
        gw[3 * i + 2] += vj * fbar * dz;
      }
    }
    if (j < nlocal && atoms.mobile(j)) {
      g[3 * j] -= vi * fbar * dx;
      g[3 * j + 1] -= vi * fbar * dy;
      g[3 * j + 2] -= vi * fbar * dz;
      c[j] += vi * Kernel::w(r, hinv[j]);
      if (atoms.wall(i)) {
        gw[3 * j] -= vi * fbar * dx;
        gw[3 * j + 1] -= vi * fbar * dy;
        gw[3 * j + 2] -= vi * fbar * dz;
      }
    }
  };
  for (int ii = 0; ii < pairs.inum; ii++) {
    const int i = pairs.ilist[ii];
    if (!atoms.mobile(i)) continue;  // boundary-boundary pairs carry no colour gradient
    const int *jlist = pairs.firstneigh[i];
    for (int jj = 0; jj < pairs.numneigh[i]; jj++) {
      const int j = jlist[jj] & pairs.index_mask;
      if (atoms.mobile(j)) pair(i, j);
    }
  }
  for (int k = 0; k < pairs.nwall_pairs; k++) pair(pairs.wall_pairs[k].i, pairs.wall_pairs[k].j);
  double *n = fl.normal.data();
  for (int i = 0; i < nlocal; i++) {
    n[3 * i] = n[3 * i + 1] = n[3 * i + 2] = 0.0;
    if (!atoms.mobile(i)) continue;
    const double gm = std::sqrt(g[3 * i] * g[3 * i] + g[3 * i + 1] * g[3 * i + 1] + g[3 * i + 2] * g[3 * i + 2]);
    if (gm * h[i] <= Csf::normal_threshold) continue;
    for (int k = 0; k < 3; k++) n[3 * i + k] = -g[3 * i + k] / gm;
    if (csf_.wetting) csf_.impose_contact_angle(n + 3 * i, gw + 3 * i, h[i]);
  }
}

// CSF, second pass (csf.h): after the ghosts got the normals, the curvature of every local
// atom with a normal from its neighbours with normals, corrected to the interface.
template <class Kernel> void SphModel::curvature_loop(const AtomView &atoms, const PairLists &pairs) {
  SphFields &fl = fields_;
  const int nlocal = atoms.nlocal;
  const double *n = fl.normal.data(), *rho = fl.rho.data(), *h = fl.h.data(), *hinv = fl.hinv.data();
  csums_.assign(nlocal, CurvatureSums{});
  auto has_normal = [n](int i) { return n[3 * i] != 0.0 || n[3 * i + 1] != 0.0 || n[3 * i + 2] != 0.0; };
  constexpr double s2 = Kernel::support * Kernel::support;
  auto pair = [&](int i, int j) {
    if (!has_normal(i) || !has_normal(j)) return;
    const double x[3] = {atoms.x[i][0] - atoms.x[j][0], atoms.x[i][1] - atoms.x[j][1], atoms.x[i][2] - atoms.x[j][2]};
    const double rsq = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    const double hm = std::fmax(h[i], h[j]);
    if (rsq >= s2 * hm * hm) return;
    const double r = std::sqrt(rsq);
    const double fbar = 0.5 * (Kernel::grad_factor(r, hinv[i]) + Kernel::grad_factor(r, hinv[j]));
    const double dn[3] = {n[3 * i] - n[3 * j], n[3 * i + 1] - n[3 * j + 1], n[3 * i + 2] - n[3 * j + 2]};
    // the same tensors for both atoms (x_ba and n_b - n_a change sign together), weighted
    // by the other's volume
    auto add = [&](int a, double w) {
      CurvatureSums &s = csums_[a];
      for (int p = 0; p < 3; p++)
        for (int q = 0; q < 3; q++) s.M[3 * p + q] += w * dn[p] * x[q];
      s.L[0] += w * x[0] * x[0];
      s.L[1] += w * x[1] * x[1];
      s.L[2] += w * x[2] * x[2];
      s.L[3] += w * x[0] * x[1];
      s.L[4] += w * x[0] * x[2];
      s.L[5] += w * x[1] * x[2];
    };
    add(i, -atoms.mass[j] / rho[j] * fbar);
    if (j < nlocal) add(j, -atoms.mass[i] / rho[i] * fbar);
  };
  for (int ii = 0; ii < pairs.inum; ii++) {
    const int i = pairs.ilist[ii];
    if (!atoms.mobile(i)) continue;
    const int *jlist = pairs.firstneigh[i];
    for (int jj = 0; jj < pairs.numneigh[i]; jj++) {
      const int j = jlist[jj] & pairs.index_mask;
      if (atoms.mobile(j)) pair(i, j);
    }
  }
  // boundary particles have no normal: the wall pairs add nothing here
  const double *c = fl.colour.data();
  double *curv = fl.curvature.data();
  for (int i = 0; i < nlocal; i++) {
    curv[i] = 0.0;
    if (!atoms.mobile(i) || !has_normal(i)) continue;
    const double kappa = Csf::tangential_divergence(n + 3 * i, csums_[i].M, csums_[i].L);
    curv[i] = Csf::interface_curvature(kappa, h[i] * csf_.profile.depth(c[i]));
  }
  curvature_fresh_ = true;
}

// CSF, third pass: the force 2 sigma kappa V g added to f (the curvature first, unless the
// surface pressure's bound computed it for this evaluation).
template <class Kernel> void SphModel::csf_force_loop(const AtomView &atoms, const PairLists &pairs) {
  if (!curvature_fresh_) curvature_loop<Kernel>(atoms, pairs);
  curvature_fresh_ = false;
  const SphFields &fl = fields_;
  const double *g = fl.colour_grad.data(), *rho = fl.rho.data(), *curv = fl.curvature.data();
  const double two_sigma = 2.0 * csf_.sigma;
  for (int i = 0; i < atoms.nlocal; i++) {
    if (!atoms.mobile(i) || curv[i] == 0.0) continue;
    const double s = two_sigma * curv[i] * atoms.mass[i] / rho[i];
    atoms.f[i][0] += s * g[3 * i];
    atoms.f[i][1] += s * g[3 * i + 1];
    atoms.f[i][2] += s * g[3 * i + 2];
  }
}

// `surface_pressure laplace`, after the ghosts got the normals: the curvature, and each local
// surface atom's pressure in the momentum equation bounded below by its Laplace pressure
// min(0, sigma kappa): at a free surface the liquid's pressure is sigma kappa, and the tension
// continuity gives an atom whose neighbours recede (its kernel part empty) is none that a
// curvature carries (docs/theory.md, "Face walls"). Nor does continuity stretch it further:
// the last step's expansion is taken back (its mass stays; h, Omega, P and c follow the
// density as in the state update). The host sends the state to the ghosts after it.
template <class Kernel> void SphModel::bound_surface_pressure_loop(const AtomView &atoms, const PairLists &pairs) {
  curvature_loop<Kernel>(atoms, pairs);
  SphFields &fl = fields_;
  const double *n = fl.normal.data(), *curv = fl.curvature.data();
  const TaitEos &eos = options_.eos;
  for (int i = 0; i < atoms.nlocal; i++) {
    if (!atoms.mobile(i) || (n[3 * i] == 0.0 && n[3 * i + 1] == 0.0 && n[3 * i + 2] == 0.0)) continue;
    const double laplace = std::fmin(0.0, csf_.sigma * curv[i]);
    if (!(fl.press[i] < laplace)) continue;
    if (fl.drho[i] < 0.0 && advanced_dt_ > 0.0) {
      double &rho = fl.rho[i];
      rho -= advanced_dt_ * fl.drho[i];
      const double h = smoothing_length(atoms.mass[i], rho);
      double om = 1.0 + h / (3.0 * rho) * fl.omega_sum[i];
      if (om < 0.1) om = 0.1;
      fl.h[i] = h;
      fl.hinv[i] = 1.0 / h;
      fl.omega[i] = om;
      eos.pressure_and_sound_speed(rho, fl.eps[i], fl.press[i], fl.csound[i]);
    }
    fl.pterm[i] = std::fmax(fl.press[i], laplace) / (fl.omega[i] * fl.rho[i] * fl.rho[i]);
  }
}

// Pairwise cohesion (surface_tension.h): over the same pairs as the other sums, mobile-mobile
// at full strength, mobile-boundary the adhesion; boundary-boundary pairs exchange none.
void SphModel::cohesion_forces(const AtomView &atoms, const PairLists &pairs) {
  const int nall = atoms.nall, nlocal = atoms.nlocal;
  if (static_cast<int>(cpacked_.size()) < nall) cpacked_.resize(std::max(nall, nmax_));
  const double rho0inv = 1.0 / rho0();
  for (int i = 0; i < nall; i++) {
    CohesionPacked &p = cpacked_[i];
    p.x = atoms.x[i][0];
    p.y = atoms.x[i][1];
    p.z = atoms.x[i][2];
    p.dx = std::cbrt(atoms.mass[i] * rho0inv);
    p.wall = atoms.wall(i);
  }
  const CohesionPacked *__restrict P = cpacked_.data();
  double *const *f = atoms.f;
  const SurfaceTension st = tension_;
  const double kappa2 = st.kappa * st.kappa;
  // a liquid pair at the pair's mean spacing; a liquid-wall pair at the liquid atom's (the
  // adhesion is the liquid's profile, scaled: surface_tension.h)
  auto pair = [&](int i, int j, bool adhesion, double *fi) {
    const CohesionPacked &a = P[i], &b = P[j];
    const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    const double rsq = dx * dx + dy * dy + dz * dz;
    const double d = adhesion ? (a.wall ? b.dx : a.dx) : 0.5 * (a.dx + b.dx);
    if (rsq >= kappa2 * d * d || rsq == 0.0) return;
    const double r = std::sqrt(rsq);
    const double c = (adhesion ? st.adhesion(r, d, a.wall ? a.dx : b.dx) : st.force(r, d)) / r;
    fi[0] += c * dx;
    fi[1] += c * dy;
    fi[2] += c * dz;
    if (j < nlocal) {
      f[j][0] -= c * dx;
      f[j][1] -= c * dy;
      f[j][2] -= c * dz;
    }
  };
  for (int ii = 0; ii < pairs.inum; ii++) {
    const int i = pairs.ilist[ii];
    if (P[i].wall) continue;
    double fi[3] = {0.0, 0.0, 0.0};
    const int *jlist = pairs.firstneigh[i];
    const int jnum = pairs.numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & pairs.index_mask;
      if (!P[j].wall) pair(i, j, false, fi);
    }
    f[i][0] += fi[0];
    f[i][1] += fi[1];
    f[i][2] += fi[2];
  }
  for (int k = 0; k < pairs.nwall_pairs; k++) {
    const AtomPair &w = pairs.wall_pairs[k];
    pair(w.i, w.j, true, f[w.i]);
  }
}

namespace {
// Points the records' fields into storage of `capacity` slots each.
template <class Arrays> void point_into(Arrays &p, std::vector<double> &storage, size_t capacity) {
  double **fields[] = {&p.x, &p.y, &p.z, &p.h, &p.hinv, &p.vx, &p.vy, &p.vz,
                       &p.m, &p.vol, &p.rho, &p.rinv, &p.pr, &p.cs, &p.p, &p.wall, &p.kg, &p.kd};
  constexpr size_t nfields = sizeof(fields) / sizeof(fields[0]);
  storage.assign(nfields * capacity, 0.0);
  for (size_t k = 0; k < nfields; k++) *fields[k] = storage.data() + k * capacity;
}
}  // namespace

// Atom i's record into slot k: what the density-rate sums read (State false), or the state
// the force sums read on top (State true; Pressure: the pressure itself, for the difference
// form), which the state update derived after the density step. Motion false: position,
// velocity, mass and wall flag left as the density-rate pass of this evaluation wrote them.
template <class Kernel, bool State, bool Pressure, bool Motion>
inline void SphModel::write_record(PackedArrays &p, int k, const AtomView &atoms, int i) const {
  const SphFields &fl = fields_;
  if (Motion) {
    p.wall[k] = atoms.wall(i) ? 1.0 : 0.0;
    p.x[k] = atoms.x[i][0];
    p.y[k] = atoms.x[i][1];
    p.z[k] = atoms.x[i][2];
    p.vx[k] = atoms.v[i][0];
    p.vy[k] = atoms.v[i][1];
    p.vz[k] = atoms.v[i][2];
    p.m[k] = atoms.mass[i];
  }
  p.h[k] = fl.h[i];
  p.hinv[k] = fl.hinv[i];
  p.rho[k] = fl.rho[i];
  if (State) {
    p.pr[k] = fl.pterm[i];  // times rho in derive_records()
    p.cs[k] = fl.csound[i];
    // the pressure itself, for the difference form only (the state update sets it for
    // local atoms; ghosts carry rho and eps)
    if (Pressure) p.p[k] = i < atoms.nlocal ? fl.press[i] : eos().pressure(p.rho[k], fl.eps[i]);
  }
}

// What the records' copied fields give, over contiguous slots (a vector loop, apart from
// the gathering copy): m/rho, 1/rho, the kernel's factors and P/(Omega rho).
template <class Kernel, bool State> void SphModel::derive_records(PackedArrays &p, int n) const {
  double *__restrict vol = p.vol, *__restrict rinv = p.rinv, *__restrict kg = p.kg, *__restrict kd = p.kd;
  double *__restrict pr = p.pr;
  const double *__restrict m = p.m, *__restrict rho = p.rho, *__restrict hinv = p.hinv;
#pragma omp simd
  for (int k = 0; k < n; k++) {
    vol[k] = m[k] / rho[k];
    rinv[k] = 1.0 / rho[k];
    kg[k] = Kernel::grad_scale(hinv[k]);
    kd[k] = Kernel::dh_scale(hinv[k]);
    if (State) pr[k] *= rho[k];
  }
}

// Mixture continuity: the records' velocities (slots 0..n) replaced by the mixture's volume
// flux eps u + q of their atoms (atom(slot)), for the density-rate sums.
template <class Slot> void SphModel::mixture_fluxes(PackedArrays &p, int n, Slot atom) const {
  const double *eps = fields_.eps.data(), *q = fields_.solid_flux.data();
  for (int s = 0; s < n; s++) {
    const size_t i = static_cast<size_t>(atom(s));
    p.vx[s] = eps[i] * p.vx[s] + q[3 * i];
    p.vy[s] = eps[i] * p.vy[s] + q[3 * i + 1];
    p.vz[s] = eps[i] * p.vz[s] + q[3 * i + 2];
  }
}

// Copy what the loops read into one record per atom, in the host's order (for the wall
// pairs and the difference form's list walk).
template <class Kernel, bool State, bool Pressure> void SphModel::pack(const AtomView &atoms) {
  const int nall = atoms.nall;
  if (packed_capacity_ < static_cast<size_t>(nall)) {
    packed_capacity_ = std::max(nall, nmax_);
    point_into(packed_, packed_storage_, packed_capacity_);
  }
  for (int i = 0; i < nall; i++) write_record<Kernel, State, Pressure, true>(packed_, i, atoms, i);
  derive_records<Kernel, State>(packed_, nall);
}

// The frame again when the host's list is another than the one it was sorted from; cells
// of about one particle spacing keep each row of neighbours in a run.
void SphModel::update_frame(const AtomView &atoms, const PairLists &pairs) {
  FrameKey key;
  key.build = pairs.build;
  key.ilist = pairs.ilist;
  key.inum = pairs.inum;
  key.nlocal = atoms.nlocal;
  key.nall = atoms.nall;
  if (pairs.build >= 0 && key == frame_key_) return;
  frame_key_ = key;
  // cells of the liquid's rest spacing (m/rho0)^(1/3): a constant of the atoms, so that a
  // restarted run sorts its frame as the run it continues
  double mmax = 0.0;
  for (int ii = 0; ii < pairs.inum; ii++) mmax = std::max(mmax, atoms.mass[pairs.ilist[ii]]);
  const double spacing = mmax > 0.0 ? std::cbrt(mmax / rho0()) : 1.0;
  frame_.build(atoms, pairs, spacing);
  frame_spacing_ = spacing;
  prune_due_ = true;
  const size_t capacity = frame_.slots() + PairFrame::width;
  if (framed_storage_.size() < sizeof(Packed) / sizeof(double) * capacity) point_into(framed_, framed_storage_, capacity);
  // the padding after the last slot: finite values that masked lanes may read
  for (int k = frame_.slots(); k < frame_.slots() + PairFrame::width; k++) {
    framed_.h[k] = framed_.hinv[k] = framed_.m[k] = framed_.rho[k] = 1.0;
    framed_.x[k] = framed_.y[k] = framed_.z[k] = framed_.vx[k] = framed_.vy[k] = framed_.vz[k] = 0.0;
    framed_.rinv[k] = 1.0;
    framed_.vol[k] = framed_.pr[k] = framed_.cs[k] = framed_.p[k] = framed_.wall[k] = 0.0;
    framed_.kg[k] = framed_.kd[k] = 0.0;
  }
  frame_sums_.assign(3 * capacity, 0.0);
  prune_x_.assign(3 * capacity, 0.0);
}

// The records in the frame's slot order (once per sum, a copy of nslots records), and the
// pruned chunks checked against the atoms' motion and widths.
template <class Kernel, bool State> void SphModel::pack_frame(const AtomView &atoms, bool motion) {
  const int ns = frame_.slots();
  if (motion)
    for (int s = 0; s < ns; s++) write_record<Kernel, State, false, true>(framed_, s, atoms, frame_.atom(s));
  else
    for (int s = 0; s < ns; s++) write_record<Kernel, State, false, false>(framed_, s, atoms, frame_.atom(s));
  derive_records<Kernel, State>(framed_, ns);
  const size_t capacity = ns + PairFrame::width;
  const double *x0 = prune_x_.data(), *y0 = x0 + capacity, *z0 = y0 + capacity;
  const PackedArrays F = framed_;
  double hmax = 0.0, moved2 = 0.0;
  for (int s = 0; s < ns; s++) {
    const double dx = F.x[s] - x0[s], dy = F.y[s] - y0[s], dz = F.z[s] - z0[s];
    const double d2 = dx * dx + dy * dy + dz * dz;
    moved2 = d2 > moved2 ? d2 : moved2;  // not fmax, which is a call here
    hmax = F.h[s] > hmax ? F.h[s] : hmax;
  }
  keep_pruned(hmax, moved2);
}

namespace {
// The pruned frame's allowances, in units of the rest spacing: how far an atom may move
// (the bench box's fastest atoms move 0.004 spacings a step: a prune every ~5 steps) and
// how much wider than at the prune a kernel may grow (h ~ rho^(-1/3): 1% in density is
// 0.005 spacings at h = 1.5 spacings). Each costs twice itself in the pruning radius.
constexpr double kPruneMove = 0.02, kPruneGrowth = 0.01;
}  // namespace

void SphModel::keep_pruned(double hmax, double moved2) {
  if (!prune_due_ && (!pruning_ || (hmax <= prune_h_ && moved2 <= prune_move_ * prune_move_))) return;
  prune_due_ = false;
  if (!pruning_) {
    frame_.prune(framed_.x, framed_.y, framed_.z, HUGE_VAL);
    return;
  }
  prunes_++;
  prune_h_ = hmax + kPruneGrowth * frame_spacing_;
  prune_move_ = kPruneMove * frame_spacing_;
  const size_t capacity = frame_.slots() + PairFrame::width;
  std::copy(framed_.x, framed_.x + capacity, prune_x_.begin());
  std::copy(framed_.y, framed_.y + capacity, prune_x_.begin() + capacity);
  std::copy(framed_.z, framed_.z + capacity, prune_x_.begin() + 2 * capacity);
  // the reach for h up to prune_h_ (its relative 1e-12: the kernels' cut at q = 2 is
  // reached through a rounded 1/h), plus both atoms' allowed motion
  frame_.prune(framed_.x, framed_.y, framed_.z, support() * prune_h_ * (1.0 + 1e-12) + 2.0 * prune_move_);
}

namespace {
// The separation a - b and whether it lies within the larger of the two supports
// (s2: the support squared in units of h^2), for the difference form's moment sums.
template <class P>
inline bool in_support(const P &a, const P &b, double s2, double &dx, double &dy, double &dz, double &rsq) {
  dx = a.x - b.x;
  dy = a.y - b.y;
  dz = a.z - b.z;
  rsq = dx * dx + dy * dy + dz * dz;
  const double hm = a.h > b.h ? a.h : b.h;
  return rsq < s2 * hm * hm;
}

// The separation a - b and its square.
template <class P> inline void separation(const P &a, const P &b, double &dx, double &dy, double &dz, double &rsq) {
  dx = a.x - b.x;
  dy = a.y - b.y;
  dz = a.z - b.z;
  rsq = dx * dx + dy * dy + dz * dz;
}

// The density-rate sums' terms of one pair, a's and b's: d rho/dt (before 1/Omega), the
// Omega sum and the fill. Zero where the pair is not one of the sums' pairs (counts: 0),
// without a branch, so that the list loop vectorises; beyond a kernel's support its terms
// are zero already (the kernels cut at 2h without a branch: the terms are exact zeros of
// either sign there), so the pair needs no support test.
struct DensityTerms {
  double drho_a, omega_a, fill_a, drho_b, omega_b, fill_b;
};
template <class Kernel, class P> inline DensityTerms density_terms(const P &a, const P &b, double counts) {
  double dx, dy, dz, rsq;
  separation(a, b, dx, dy, dz, rsq);
  const bool in = counts != 0.0;
  const double r = std::sqrt(rsq);
  const double udotx = (a.vx - b.vx) * dx + (a.vy - b.vy) * dy + (a.vz - b.vz) * dz;
  double gi, dhi, gj, dhj;
  const double rinv = 1.0 / r;  // for the cubic spline's 1/q only (optimised out otherwise)
  Kernel::grad_and_dh_shapes(r * a.hinv, a.h * rinv, gi, dhi);
  Kernel::grad_and_dh_shapes(r * b.hinv, b.h * rinv, gj, dhj);
  gi *= a.kg;
  dhi *= a.kd;
  gj *= b.kg;
  dhj *= b.kd;
  DensityTerms t;
  t.drho_a = in ? b.m * udotx * gi : 0.0;
  t.omega_a = in ? b.m * dhi : 0.0;
  // W = h^-3 f(r/h) gives W = -(h dW/dh + r^2 F)/3: the fill costs no kernel call (its
  // factor 1/3 is taken once per atom, when the sum is finished)
  t.fill_a = in ? b.vol * -(a.h * dhi + rsq * gi) : 0.0;
  t.drho_b = in ? a.m * udotx * gj : 0.0;
  t.omega_b = in ? a.m * dhj : 0.0;
  t.fill_b = in ? a.vol * -(b.h * dhj + rsq * gj) : 0.0;
  return t;
}
}  // namespace

// Face walls: each local liquid atom's face from the boundary particles in its kernel
// (docs/theory.md, "Face walls"): their share of its colour gradient g_w = sum_w V_w
// grad_a W_aw(h_a) (pointing into the wall), whose direction is the face's normal
// n = -g_w/|g_w| and whose magnitude is how much of the atom's kernel the wall fills (the
// half space's W_1D at the atom's distance), and the walls' velocity there (their Shepard
// mean). Reads the records of this density-rate pass.
template <class Kernel> void SphModel::face_sums(const AtomView &atoms, const PairLists &pairs) {
  const int nlocal = atoms.nlocal;
  faces_.assign(nlocal, WallFace());
  std::vector<double> &share = wall_face_share_;
  share.assign(nlocal, 0.0);
  const PackedArrays P = packed_;
  for (int k = 0; k < pairs.nwall_pairs; k++) {
    const AtomPair &w = pairs.wall_pairs[k];
    const int wall = atoms.wall(w.i) ? w.i : w.j, liquid = wall == w.i ? w.j : w.i;
    if (liquid >= nlocal) continue;
    const double dx = P.x[liquid] - P.x[wall], dy = P.y[liquid] - P.y[wall], dz = P.z[liquid] - P.z[wall];
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double hinv = P.hinv[liquid];
    const double wk = P.vol[wall] * Kernel::w(r, hinv);
    const double fk = P.vol[wall] * Kernel::grad_factor(r, hinv);
    WallFace &fc = faces_[liquid];
    share[liquid] += wk;
    fc.n[0] += fk * dx;  // g_w, turned into the normal below
    fc.n[1] += fk * dy;
    fc.n[2] += fk * dz;
    fc.u[0] += wk * P.vx[wall];
    fc.u[1] += wk * P.vy[wall];
    fc.u[2] += wk * P.vz[wall];
  }
  for (int i = 0; i < nlocal; i++) {
    WallFace &fc = faces_[i];
    const double gm = std::sqrt(fc.n[0] * fc.n[0] + fc.n[1] * fc.n[1] + fc.n[2] * fc.n[2]);
    if (!atoms.mobile(i) || !(share[i] > 0.0) || !(gm > 0.0)) {
      fc = WallFace();
      continue;
    }
    for (int k = 0; k < 3; k++) {
      fc.n[k] = -fc.n[k] / gm;
      fc.u[k] /= share[i];
    }
    fc.gradient = gm;
  }
}

// The loops visit the pairs of the half list between two mobile atoms or two boundary
// particles (walls only meet each other there, in the Omega and fill sums, unless the host
// leaves them out), then each mobile-boundary pair. Per-atom work runs over the fluid's
// local atoms (listed or not).
// The list's pairs go through the frame (pair_frame.h): for each owner, its chunks as
// vectors of `width` consecutive slots, its own terms summed lane by lane, its partners'
// added to the per-slot sums; then the sums of the local slots go to their atoms.
template <class Kernel> void SphModel::density_rate_loop(const AtomView &atoms, const PairLists &pairs) {
  update_frame(atoms, pairs);
  pack_frame<Kernel, false>(atoms, true);
  frame_fresh_ = true;
  if (pairs.nwall_pairs > 0) pack<Kernel, false, false>(atoms);
  const bool mixture = options_.mixture_continuity;
  if (mixture) {
    // the sums below then take the mixture's volume flux j = eps u + q for the velocity, and
    // the force pass packs the velocities again
    mixture_fluxes(framed_, frame_.slots(), [this](int s) { return frame_.atom(s); });
    if (pairs.nwall_pairs > 0) mixture_fluxes(packed_, atoms.nall, [](int i) { return i; });
    frame_fresh_ = false;
  }
  double *__restrict drho = fields_.drho.data();
  double *__restrict osum = fields_.omega_sum.data();
  double *__restrict fill = fields_.fill.data();
  const int nlocal = atoms.nlocal;
  constexpr int width = PairFrame::width;

  const double *h = fields_.h.data(), *hinv = fields_.hinv.data();
  for (int i = 0; i < nlocal; i++) {
    if (!atoms.fluid(i)) continue;
    drho[i] = 0.0;
    osum[i] = atoms.mass[i] * Kernel::dw_dh(0.0, hinv[i]);  // self term
    fill[i] = 0.0;
  }
  const PackedArrays F = framed_;
  const size_t capacity = frame_.slots() + width;
  std::fill(frame_sums_.begin(), frame_sums_.begin() + 3 * capacity, 0.0);
  double *__restrict sd = frame_sums_.data(), *__restrict so = sd + capacity, *__restrict sf = so + capacity;
  for (int k = 0; k < frame_.owners(); k++) {
    const int s = frame_.owner(k);
    const Packed a = F[s];
    double di[width] = {}, oi[width] = {}, fi[width] = {};
    for (int c = frame_.chunk_begin(k); c < frame_.chunk_begin(k + 1); c++) {
      const int start = frame_.chunk_start(c);
      const double *lane = PairFrame::lanes(frame_.chunk_mask(c));
      double *__restrict dj = sd + start, *__restrict oj = so + start, *__restrict fj = sf + start;
#pragma omp simd
      for (int l = 0; l < width; l++) {
        const DensityTerms t = density_terms<Kernel>(a, F[start + l], lane[l]);
        di[l] += t.drho_a;
        oi[l] += t.omega_a;
        fi[l] += t.fill_a;
        dj[l] += t.drho_b;
        oj[l] += t.omega_b;
        fj[l] += t.fill_b;
      }
    }
    for (int l = 0; l < width; l++) {
      sd[s] += di[l];
      so[s] += oi[l];
      sf[s] += fi[l];
    }
  }
  for (int s = 0; s < frame_.slots(); s++) {
    const int i = frame_.atom(s);
    if (i >= nlocal) continue;
    drho[i] += sd[s];
    osum[i] += so[s];
    fill[i] += sf[s];
  }
  const PackedArrays P = packed_;
  if (options_.wall_density == WallDensity::Liquid) {
    // each local boundary particle's Shepard sums over its liquid neighbours (the liquid's
    // intrinsic density rho/eps), at the densities of this step's start
    wall_liquid_rho_.assign(nlocal, 0.0);
    wall_liquid_weight_.assign(nlocal, 0.0);
    const double *eps = fields_.eps.data();
    for (int k = 0; k < pairs.nwall_pairs; k++) {
      const AtomPair &w = pairs.wall_pairs[k];
      const int wall = atoms.wall(w.i) ? w.i : w.j, liquid = wall == w.i ? w.j : w.i;
      if (wall >= nlocal) continue;
      const double dx = P.x[wall] - P.x[liquid], dy = P.y[wall] - P.y[liquid], dz = P.z[wall] - P.z[liquid];
      const double wk = P.vol[liquid] * Kernel::w(std::sqrt(dx * dx + dy * dy + dz * dz), P.hinv[wall]);
      wall_liquid_rho_[wall] += wk * P.rho[liquid] / eps[liquid];
      wall_liquid_weight_[wall] += wk;
    }
  }
  // with face walls the liquid's compression against the wall is the face's (below), not
  // the particles' pairs: a liquid atom's share of those pairs' d rho/dt is left out
  const bool face = options_.wall_force == WallForce::Face;
  for (int k = 0; k < pairs.nwall_pairs; k++) {
    const AtomPair &w = pairs.wall_pairs[k];
    const DensityTerms t = density_terms<Kernel>(P[w.i], P[w.j], 1.0);
    if (!face || atoms.wall(w.i)) drho[w.i] += t.drho_a;
    osum[w.i] += t.omega_a;
    fill[w.i] += t.fill_a;
    if (w.j < nlocal) {
      if (!face || atoms.wall(w.j)) drho[w.j] += t.drho_b;
      osum[w.j] += t.omega_b;
      fill[w.j] += t.fill_b;
    }
  }
  if (face) {
    face_sums<Kernel>(atoms, pairs);
    // d rho_a/dt = rho_a |g_w| (u_w - u_a) . n_a: the particles' pairs with a mirror of the
    // atom's density, their normal share only (sum_w m_w u_aw . grad W = rho_a u_aw . g_w)
    for (int i = 0; i < nlocal; i++) {
      const WallFace &fc = faces_[i];
      if (!atoms.mobile(i) || fc.gradient == 0.0) continue;
      const double *u = atoms.v[i];
      const double un = (fc.u[0] - u[0]) * fc.n[0] + (fc.u[1] - u[1]) * fc.n[1] + (fc.u[2] - u[2]) * fc.n[2];
      drho[i] += fields_.rho[i] * fc.gradient * un;
    }
  }
  // d rho_a/dt = (1/Omega_a) sum_b m_b u_ab . grad W_ab(h_a); the neighbours' fill of the
  // kernel as a share of the room the particle itself leaves (1 in the bulk, 0 alone).
  // Mixture continuity: (1/(eps_a Omega_a)) sum_b m_b j_ab . grad W_ab(h_a), -rho_a div j,
  // the rate of the superficial density at fixed porosity (the state update lets it follow
  // the porosity's change on top).
  const double *rho = fields_.rho.data(), *eps = fields_.eps.data();
  for (int i = 0; i < nlocal; i++) {
    if (!atoms.fluid(i)) continue;
    double om = 1.0 + h[i] / (3.0 * rho[i]) * osum[i];
    if (om < 0.1) om = 0.1;
    drho[i] /= mixture ? om * eps[i] : om;
    fill[i] /= 3.0 * (1.0 - atoms.mass[i] / rho[i] * Kernel::w(0.0, hinv[i]));
  }
}

// The liquid's floor under tension no at porosity eps: eps rho0, or with the pores' retention
// the density of P = -p_c(eps). Liquid in a bed's pores holds a tension up to the pores' entry
// (capillary) pressure before gas enters them: spreading a wetted region's liquid over more
// pores means new menisci, which the suction p_c resists. Clear liquid (eps = 1) has no pores
// and keeps the floor eps rho0.
double SphModel::retention_floor(double eps) const {
  const double d = options_.retention_diameter;
  if (!(d > 0.0) || !(eps < 1.0)) return eps * options_.eos.rho0;
  return options_.eos.floor_density(eps, capillary_pressure(options_.retention_sigma_cos, eps, d));
}

// Tension false ('tension no'): the liquid too is floored at eps rho0. With `unfilled` the
// density continuity takes below the floor is kept (u = unfilled): with the virtual density
// rv = rho - u after the step (what continuity alone would give), rho = max(rv, floor) and
// u = max(0, floor - rv). An atom spread into dry pores (a spray) stays at the floor (P = 0)
// as before, but when liquid comes back into its kernel continuity first fills the pores it
// left empty (u back to 0) and only then raises the pressure (docs/theory.md, "Unfilled
// pores"). With the pores' retention the floor is the density of P = -p_c(eps) (retention_floor).
template <bool Tension> StateCheck SphModel::state_loop(const AtomView &atoms, StepClock::Advance advance) {
  SphFields &fl = fields_;
  double *rho = fl.rho.data(), *eps = fl.eps.data(), *eps_prev = fl.eps_prev.data();
  double *unfilled = fl.unfilled.data();
  const bool keep_unfilled = !Tension && options_.unfilled;
  const bool mixture = options_.mixture_continuity;
  const double *fill = fl.fill.data(), *omega_sum = fl.omega_sum.data();
  const TaitEos &eos = options_.eos;
  StateCheck check;
  advanced_dt_ = advance.due ? advance.dt : 0.0;
  // the sums of the last density-rate pass, for its local atoms
  const bool liquid_walls = options_.wall_density == WallDensity::Liquid &&
                            static_cast<int>(wall_liquid_weight_.size()) >= atoms.nlocal;
  for (int i = 0; i < atoms.nlocal; i++) {
    if (!atoms.fluid(i)) continue;
    if (advance.due) {
      rho[i] += advance.dt * fl.drho[i];
      // Superficial density rho = eps rho_f: where the pores tighten, the liquid keeps rho_f
      // by spreading, which continuity sees through the neighbours' motion. The part of the
      // kernel that holds no liquid (1 - fill: a splash, a front in dry pores, a wall's
      // outer side) has no neighbours to spread against, so that share of the particle's
      // volume follows the pores directly; a full kernel is left to continuity alone.
      // With mixture continuity the whole volume follows the pores: continuity's rate is
      // then the intrinsic density's, from the mixture's flux (density_rate_loop).
      if (eps_prev[i] > 0.0 && eps[i] != eps_prev[i]) {
        const double empty = mixture ? 1.0 : std::fmin(1.0, std::fmax(0.0, 1.0 - fill[i]));
        const double follow = std::pow(eps[i] / eps_prev[i], empty);
        rho[i] *= follow;
        if (keep_unfilled) unfilled[i] *= follow;  // the virtual density follows alike
      }
      eps_prev[i] = eps[i];
    }
    // wall_density liquid: a boundary particle has the density of the liquid around it
    // (continuity would keep what an advancing contact line compressed it to after the
    // liquid stopped or left: a repulsive ring that pins the line; docs/theory.md)
    if (liquid_walls && atoms.wall(i))
      rho[i] = wall_liquid_weight_[i] > 0.0 ? eps[i] * wall_liquid_rho_[i] / wall_liquid_weight_[i] : eps[i] * eos.rho0;
    // Fixed boundary particles are never in tension: fluid leaving a wall (the rim of an
    // inlet, a jet lifting off) would otherwise expand them without bound and suck it back.
    // Held atoms (an inlet's buffer) stand at the reference density eps rho0 through the
    // forces too: stepped like the liquid, they entered the forces with one step of
    // compression, P ~ 7 B dt div u (16 kPa behind the first liquid stopped in the poppy-seed
    // cell's bed: a piston pressure of the time step, not of the flow)
    if (atoms.held(i)) {
      rho[i] = eps[i] * eos.rho0;
      unfilled[i] = 0.0;
    } else if (keep_unfilled && !atoms.wall(i)) {
      const double floor = retention_floor(eps[i]), virtual_rho = rho[i] - unfilled[i];
      rho[i] = virtual_rho > floor ? virtual_rho : floor;
      unfilled[i] = virtual_rho > floor ? 0.0 : floor - virtual_rho;
      // `unfilled kernel`: continuity's record of spreading can outlast it (liquid packed
      // again by the drag or fed in beside it is not seen by continuity as coming back), and
      // an atom whose kernel is full of liquid has no empty pores: the share is bounded by
      // the kernel's empty share
      if (options_.unfilled_kernel) {
        const double empty = std::fmin(1.0, std::fmax(0.0, 1.0 - fill[i]));
        unfilled[i] = std::fmin(unfilled[i], empty * floor);
      }
    } else if (atoms.wall(i)) {
      if (rho[i] < eps[i] * eos.rho0) rho[i] = eps[i] * eos.rho0;
    } else if (!Tension) {
      const double floor = retention_floor(eps[i]);
      if (rho[i] < floor) rho[i] = floor;
    }
    if (!(rho[i] > 0.0) || !std::isfinite(rho[i])) {
      check.bad = i;
      break;
    }
    const double h = smoothing_length(atoms.mass[i], rho[i]);
    fl.h[i] = h;
    if (h > check.hwidest) {
      check.hwidest = h;
      check.widest = i;
    }
    // Omega = 1 - (dh/drho) sum_b m_b dW_ab/dh, with dh/drho = -h/(3 rho).
    double om = 1.0 + h / (3.0 * rho[i]) * omega_sum[i];
    if (om < 0.1) om = 0.1;  // isolated particles: keep the correction bounded
    fl.omega[i] = om;
    fl.hinv[i] = 1.0 / h;
    eos.pressure_and_sound_speed(rho[i], eps[i], fl.press[i], fl.csound[i]);
    fl.pterm[i] = fl.press[i] / (om * rho[i] * rho[i]);
  }
  return check;
}

namespace {
// The pressure and viscous force of one pair, the one place that says what it is: the force
// on a is m_a m_b (-s x_ab + qv u_ab) (f), b gets the opposite; s_sum is the sum form's
// pressure factor alone (for the difference form's share), fbar the pair's mean kernel
// gradient factor. Zero where the pair is not one of the sums' pairs (counts: 0), without a
// branch, so that the list loop vectorises, and beyond both supports (the kernels' cut; in:
// whether the pair is within them, tested for the difference form's sums only).
struct ForceTerms {
  double f[3];
  double dx, dy, dz, s_sum, fbar;
  bool in;
};
template <class Kernel, Viscosity V, PressureForm PF, class P>
inline ForceTerms force_terms(const P &a, const P &b, double s2, double counts, double mu2, double alpha) {
  ForceTerms t;
  double rsq;
  bool in = counts != 0.0;
  if (PF == PressureForm::Difference) in = in_support(a, b, s2, t.dx, t.dy, t.dz, rsq) & in;
  else separation(a, b, t.dx, t.dy, t.dz, rsq);
  t.in = in;
  const double dx = t.dx, dy = t.dy, dz = t.dz;
  const double r = std::sqrt(rsq);
  const double rinv = 1.0 / r;  // for the cubic spline's 1/q only (optimised out otherwise)
  const double fi_k = a.kg * Kernel::grad_shape(r * a.hinv, a.h * rinv);
  const double fj_k = b.kg * Kernel::grad_shape(r * b.hinv, b.h * rinv);
  // pressure: -(P_a/(Omega_a rho_a rho_b) grad W(h_a) + P_b/(Omega_b rho_a rho_b) grad W(h_b))
  // (P/(Omega rho) and 1/rho per atom: the loop multiplies instead of dividing)
  t.s_sum = a.pr * fi_k * b.rinv + b.pr * fj_k * a.rinv;
  double s = PF == PressureForm::Difference ? 0.0 : t.s_sum;
  const double fbar = 0.5 * (fi_k + fj_k);  // symmetric kernel gradient for viscosity
  t.fbar = fbar;
  const double ux = a.vx - b.vx, uy = a.vy - b.vy, uz = a.vz - b.vz;
  double qv = 0.0;
  if (V == Viscosity::Laminar) {
    // Morris et al. (1997): 2 mu/(rho_a rho_b) (x_ab.grad W)/(r^2 + 0.01 h^2) u_ab
    const double hbar = 0.5 * (a.h + b.h);
    qv = mu2 * (a.rinv * b.rinv) * fbar * rsq / (rsq + 0.01 * hbar * hbar);
  } else if (V == Viscosity::Stress) {
    // The full viscous stress's dissipation (Monaghan & Gingold 1983, Espanol & Revenga 2003):
    // 2 (d + 2) mu/(rho_a rho_b) (u_ab.x_ab)/(r^2 + 0.01 h^2) grad W-bar, along x_ab, which is
    // nu (lap u + 2 grad div u) in full kernels and dissipates 2 mu e:e (+ mu (div u)^2), so a
    // free surface is stress-free for potential flow (docs/theory.md); enters like a pressure.
    const double hbar = 0.5 * (a.h + b.h);
    const double udotx = ux * dx + uy * dy + uz * dz;
    s -= 5.0 * mu2 * (a.rinv * b.rinv) * fbar * udotx / (rsq + 0.01 * hbar * hbar);
  } else {
    // Monaghan (1992, 1997): Pi_ab = -alpha v_sig w_ab / (2 rho_ab), w_ab = u_ab.x_ab/r < 0,
    // v_sig = c_a + c_b - 2 w_ab; enters like a pressure term, for approaching pairs only.
    const double udotx = ux * dx + uy * dy + uz * dz;
    const double w = udotx / r;
    const double vsig = a.cs + b.cs - 2.0 * w;
    const double approaching = s + -alpha * vsig * w / (a.rho + b.rho) * fbar;
    s = udotx < 0.0 ? approaching : s;
  }
  const double mm = a.m * b.m, sm = mm * s;
  if (V == Viscosity::Laminar) {
    const double qm = mm * qv;
    t.f[0] = in ? qm * ux - sm * dx : 0.0;
    t.f[1] = in ? qm * uy - sm * dy : 0.0;
    t.f[2] = in ? qm * uz - sm * dz : 0.0;
  } else {  // the viscosity entered s
    t.f[0] = in ? -sm * dx : 0.0;
    t.f[1] = in ? -sm * dy : 0.0;
    t.f[2] = in ? -sm * dz : 0.0;
  }
  return t;
}
}  // namespace

// As the density-rate loop: the sum form's list pairs through the frame, vectorised; the
// difference form, whose pairs also feed the two atoms' moment and gradient sums, in one
// scalar walk of the host's list over the same force_terms(); the wall pairs scalar.
template <class Kernel, Viscosity V, PressureForm PF>
void SphModel::force_loop(const AtomView &atoms, const PairLists &pairs) {
  constexpr bool diff = PF == PressureForm::Difference;
  if (diff || pairs.nwall_pairs > 0) pack<Kernel, true, diff>(atoms);
  double *const *f = atoms.f;
  double *const fsph = fields_.fsph.data();
  auto fs = [fsph](int i) { return fsph + 3 * static_cast<size_t>(i); };
  const double mu2 = 2.0 * options_.mu;
  const double alpha = options_.alpha;
  const int nlocal = atoms.nlocal;
  constexpr double s2 = Kernel::support * Kernel::support;
  constexpr int width = PairFrame::width;

  for (int i = 0; i < nlocal; i++)
    if (atoms.fluid(i)) fs(i)[0] = fs(i)[1] = fs(i)[2] = 0.0;
  // Difference form: each atom's share w of it (1 in a full kernel, boundary particles
  // included, 0 at a free surface; the rest is the sum form) and its two sums, finished
  // after the pair loop
  if (diff) {
    diff_.assign(nlocal, DifferenceSums());
    for (int i = 0; i < nlocal; i++)
      if (atoms.fluid(i)) diff_[i].share = difference_share(fields_.fill[i]);
  }
  const PackedArrays P = packed_;
  // one pair in the host's order: the force on i into fi[3]; j gets the opposite when local
  // (the difference form's pair terms go to the two atoms' own sums instead)
  auto pair = [&](int i, int j, double *fi) {
    const Packed a = P[i], b = P[j];
    const ForceTerms t = force_terms<Kernel, V, PF>(a, b, s2, 1.0, mu2, alpha);
    fi[0] += t.f[0];
    fi[1] += t.f[1];
    fi[2] += t.f[2];
    if (j < nlocal) {
      double *fj = fs(j);
      fj[0] -= t.f[0];
      fj[1] -= t.f[1];
      fj[2] -= t.f[2];
    }
    if (diff && t.in) {
      const double dx = t.dx, dy = t.dy, dz = t.dz;
      // the sum form's pair force, by each atom's share of it
      const double c = a.m * b.m * t.s_sum;
      DifferenceSums &di = diff_[i];
      const double ci = c * (1.0 - di.share);
      fi[0] -= ci * dx;
      fi[1] -= ci * dy;
      fi[2] -= ci * dz;
      // moment and gradient sums; b's use x_ba and P_a - P_b, so the same vector
      const double dp = b.p - a.p;
      const double wb = -b.m / b.rho * t.fbar, wa = -a.m / a.rho * t.fbar;
      di.moment.add(wb, dx, dy, dz);
      di.grad[0] -= wb * dp * dx;
      di.grad[1] -= wb * dp * dy;
      di.grad[2] -= wb * dp * dz;
      if (j < nlocal) {
        DifferenceSums &dj = diff_[j];
        const double cj = c * (1.0 - dj.share);
        double *fj = fs(j);
        fj[0] += cj * dx;
        fj[1] += cj * dy;
        fj[2] += cj * dz;
        dj.moment.add(wa, dx, dy, dz);
        dj.grad[0] -= wa * dp * dx;
        dj.grad[1] -= wa * dp * dy;
        dj.grad[2] -= wa * dp * dz;
      }
    }
  };
  if (diff) {
    const int mask = pairs.index_mask;
    for (int ii = 0; ii < pairs.inum; ii++) {
      const int i = pairs.ilist[ii];
      double fi[3] = {0.0, 0.0, 0.0};
      const int *jlist = pairs.firstneigh[i];
      const int jnum = pairs.numneigh[i];
      for (int jj = 0; jj < jnum; jj++) {
        const int j = jlist[jj] & mask;
        if (P.wall[j] == P.wall[i]) pair(i, j, fi);
      }
      double *fsi = fs(i);
      fsi[0] += fi[0];
      fsi[1] += fi[1];
      fsi[2] += fi[2];
    }
  } else {
    // after this evaluation's density-rate pass the frame and its positions, velocities
    // and masses are current (the host changes none in between)
    const bool fresh = frame_fresh_;
    if (!fresh) update_frame(atoms, pairs);
    pack_frame<Kernel, true>(atoms, !fresh);
    const PackedArrays F = framed_;
    const size_t capacity = frame_.slots() + width;
    std::fill(frame_sums_.begin(), frame_sums_.begin() + 3 * capacity, 0.0);
    double *__restrict sx = frame_sums_.data(), *__restrict sy = sx + capacity, *__restrict sz = sy + capacity;
    for (int k = 0; k < frame_.owners(); k++) {
      const int s = frame_.owner(k);
      const Packed a = F[s];
      double fx[width] = {}, fy[width] = {}, fz[width] = {};
      for (int c = frame_.chunk_begin(k); c < frame_.chunk_begin(k + 1); c++) {
        const int start = frame_.chunk_start(c);
        const double *lane = PairFrame::lanes(frame_.chunk_mask(c));
        double *__restrict jx = sx + start, *__restrict jy = sy + start, *__restrict jz = sz + start;
#pragma omp simd
        for (int l = 0; l < width; l++) {
          const ForceTerms t = force_terms<Kernel, V, PF>(a, F[start + l], s2, lane[l], mu2, alpha);
          fx[l] += t.f[0];
          fy[l] += t.f[1];
          fz[l] += t.f[2];
          jx[l] -= t.f[0];
          jy[l] -= t.f[1];
          jz[l] -= t.f[2];
        }
      }
      for (int l = 0; l < width; l++) {
        sx[s] += fx[l];
        sy[s] += fy[l];
        sz[s] += fz[l];
      }
    }
    for (int s = 0; s < frame_.slots(); s++) {
      const int i = frame_.atom(s);
      if (i >= nlocal) continue;
      double *fsi = fs(i);
      fsi[0] += sx[s];
      fsi[1] += sy[s];
      fsi[2] += sz[s];
    }
  }
  if (options_.wall_force == WallForce::Face) {
    // face walls: the particles' pairs keep their viscous (no-slip) share only; the
    // pressure is the face's, 2 V_a (P_a/Omega_a) |g_w| n_a (the sum form's pairs with a
    // mirror of the atom, P_w = P_a, their normal share only)
    for (int k = 0; k < pairs.nwall_pairs; k++) {
      const AtomPair &w = pairs.wall_pairs[k];
      Packed a = P[w.i], b = P[w.j];
      a.pr = b.pr = 0.0;
      const ForceTerms t = force_terms<Kernel, V, PF>(a, b, s2, 1.0, mu2, alpha);
      double *fi = fs(w.i);
      for (int c = 0; c < 3; c++) fi[c] += t.f[c];
      if (w.j < nlocal) {
        double *fj = fs(w.j);
        for (int c = 0; c < 3; c++) fj[c] -= t.f[c];
      }
    }
    const double *rho = fields_.rho.data(), *pterm = fields_.pterm.data();
    for (int i = 0; i < nlocal && i < static_cast<int>(faces_.size()); i++) {
      const WallFace &fc = faces_[i];
      if (!atoms.mobile(i) || fc.gradient == 0.0) continue;
      const double c = 2.0 * atoms.mass[i] * pterm[i] * rho[i] * fc.gradient;
      double *fsi = fs(i);
      for (int k = 0; k < 3; k++) fsi[k] += c * fc.n[k];
    }
  } else
    for (int k = 0; k < pairs.nwall_pairs; k++) {
      const AtomPair &w = pairs.wall_pairs[k];
      pair(w.i, w.j, fs(w.i));
    }
  if (diff)
    for (int i = 0; i < nlocal; i++) {
      DifferenceSums &di = diff_[i];
      fields_.diff_share[i] = 0.0;
      if (!atoms.fluid(i) || di.share == 0.0) continue;
      // -m_a/rho_a grad P_a, the corrected gradient by the atom's share
      double *g = di.grad;
      if (di.moment.solve(g)) {
        // kept for the pressure diffusion at the next density step
        fields_.diff_share[i] = di.share;
        for (int c = 0; c < 3; c++) fields_.grad_p[3 * static_cast<size_t>(i) + c] = g[c];
      }
      const double c = -di.share * atoms.mass[i] / fields_.rho[i];
      double *fsi = fs(i);
      fsi[0] += c * g[0];
      fsi[1] += c * g[1];
      fsi[2] += c * g[2];
    }
  for (int i = 0; i < nlocal; i++) {
    if (!atoms.fluid(i)) continue;
    const double *fsi = fs(i);
    f[i][0] += fsi[0];
    f[i][1] += fsi[1];
    f[i][2] += fsi[2];
  }
}

StepFigures SphModel::step_figures(const AtomView &atoms, double weight) const {
  StepFigures s;
  const SphFields &fl = fields_;
  for (int i = 0; i < atoms.nlocal; i++) {
    if (!atoms.mobile(i)) continue;
    const double *v = atoms.v[i], *f = atoms.f[i];
    const double h = smoothing_length(atoms.mass[i], fl.rho[i]);
    const double speed = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const double c = eos().sound_speed(fl.rho[i], fl.eps[i]);
    const double a = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) / (weight * atoms.mass[i]);
    s.hmin = std::fmin(s.hmin, h);
    s.vsig = std::fmax(s.vsig, c + speed);
    s.amax = std::fmax(s.amax, a);
  }
  return s;
}

StepLimits SphModel::step_limits(const StepFigures &all) const {
  StepLimits lim;
  lim.courant = courant_limit(all.hmin, all.vsig);
  lim.viscous = viscous_limit(all.hmin, options_.mu / rho0());
  lim.accel = accel_limit(all.hmin, all.amax);
  lim.capillary = capillary_limit(all.hmin, rho0(), options_.sigma);
  return lim;
}

}  // namespace fluids::sph
