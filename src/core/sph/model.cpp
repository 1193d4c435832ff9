/* The SPH fluid model: see model.h. The pair loops are templates over the kernel, the
   viscosity and the pressure form, chosen once in configure(). */
#include "core/sph/model.h"

#include <algorithm>
#include <cmath>

namespace fluids::sph {

template <class Kernel> void SphModel::select_loops() {
  density_rate_ = &SphModel::density_rate_loop<Kernel>;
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
  if (options_.kernel == KernelKind::Wendland) select_loops<WendlandC2>();
  else select_loops<CubicSpline>();
  update_state_ = options_.tension ? &SphModel::state_loop<true> : &SphModel::state_loop<false>;
}

double SphModel::support() const {
  return options_.kernel == KernelKind::Wendland ? WendlandC2::support : CubicSpline::support;
}

void SphModel::resize(int nmax) {
  if (nmax <= nmax_) return;
  SphFields &f = fields_;
  for (std::vector<double> *a : {&f.rho, &f.drho, &f.press, &f.h, &f.hinv, &f.pterm, &f.omega, &f.eps, &f.eps_prev,
                                 &f.csound, &f.omega_sum, &f.fill, &f.diff_share})
    a->resize(nmax);
  f.fsph.resize(3 * static_cast<size_t>(nmax));
  f.grad_p.resize(3 * static_cast<size_t>(nmax));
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
  f.diff_share[i] = 0.0;
}

void SphModel::copy_atom(int from, int to) {
  SphFields &f = fields_;
  for (std::vector<double> *a : {&f.rho, &f.drho, &f.press, &f.h, &f.hinv, &f.pterm, &f.omega, &f.eps, &f.eps_prev,
                                 &f.csound, &f.diff_share})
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

void SphModel::forces(const AtomView &atoms, const PairLists &pairs) { (this->*forces_)(atoms, pairs); }

// Copy what the loops read into one record per atom; State adds the values that the
// state update derives after the density step (and refreshes h).
template <bool State, bool Pressure> void SphModel::pack(const AtomView &atoms) {
  const int nall = atoms.nall;
  if (static_cast<int>(packed_.size()) < nall) packed_.resize(std::max(nall, nmax_));
  const SphFields &fl = fields_;
  for (int i = 0; i < nall; i++) {
    Packed &p = packed_[i];
    p.wall = atoms.wall(i);
    p.x = atoms.x[i][0];
    p.y = atoms.x[i][1];
    p.z = atoms.x[i][2];
    p.h = fl.h[i];
    p.hinv = fl.hinv[i];
    if (!State) {
      p.vx = atoms.v[i][0];
      p.vy = atoms.v[i][1];
      p.vz = atoms.v[i][2];
      p.m = atoms.mass[i];
      p.rho = fl.rho[i];
    } else {
      p.pterm = fl.pterm[i];
      p.rho = fl.rho[i];
      p.cs = fl.csound[i];
      // the pressure itself, for the difference form only (the state update sets it for
      // local atoms; ghosts carry rho and eps)
      if (Pressure) p.p = i < atoms.nlocal ? fl.press[i] : eos().pressure(p.rho, fl.eps[i]);
    }
  }
}

namespace {
// The separation a - b and whether it lies within the larger of the two supports
// (s2: the support squared in units of h^2); both loops start each pair with it.
template <class P>
inline bool in_support(const P &a, const P &b, double s2, double &dx, double &dy, double &dz, double &rsq) {
  dx = a.x - b.x;
  dy = a.y - b.y;
  dz = a.z - b.z;
  rsq = dx * dx + dy * dy + dz * dz;
  const double hm = a.h > b.h ? a.h : b.h;
  return rsq < s2 * hm * hm;
}
}  // namespace

// The loops visit the pairs of the half list between two mobile atoms or two boundary
// particles (walls only meet each other there, in the Omega and fill sums, unless the host
// leaves them out), then each mobile-boundary pair. Per-atom work runs over the fluid's
// local atoms (listed or not).
template <class Kernel> void SphModel::density_rate_loop(const AtomView &atoms, const PairLists &pairs) {
  pack<false, false>(atoms);
  const Packed *__restrict P = packed_.data();
  double *__restrict drho = fields_.drho.data();
  double *__restrict osum = fields_.omega_sum.data();
  double *__restrict fill = fields_.fill.data();
  const int nlocal = atoms.nlocal;
  constexpr double s2 = Kernel::support * Kernel::support;

  for (int i = 0; i < nlocal; i++) {
    if (!atoms.fluid(i)) continue;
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
  for (int ii = 0; ii < pairs.inum; ii++) {
    const int i = pairs.ilist[ii];
    const bool iwall = P[i].wall;
    double di = 0.0, oi = 0.0, fi = 0.0;
    const int *jlist = pairs.firstneigh[i];
    const int jnum = pairs.numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & pairs.index_mask;
      if (P[j].wall == iwall) pair(i, j, di, oi, fi);
    }
    drho[i] += di;
    osum[i] += oi;
    fill[i] += fi;
  }
  for (int k = 0; k < pairs.nwall_pairs; k++) {
    const AtomPair &w = pairs.wall_pairs[k];
    pair(w.i, w.j, drho[w.i], osum[w.i], fill[w.i]);
  }
  // d rho_a/dt = (1/Omega_a) sum_b m_b u_ab . grad W_ab(h_a); the neighbours' fill of the
  // kernel as a share of the room the particle itself leaves (1 in the bulk, 0 alone)
  const double *rho = fields_.rho.data();
  for (int i = 0; i < nlocal; i++) {
    if (!atoms.fluid(i)) continue;
    double om = 1.0 + P[i].h / (3.0 * rho[i]) * osum[i];
    if (om < 0.1) om = 0.1;
    drho[i] /= om;
    fill[i] /= 1.0 - P[i].m / P[i].rho * Kernel::w(0.0, P[i].hinv);
  }
}

// Tension false ('tension no'): the liquid too is floored at eps rho0.
template <bool Tension> StateCheck SphModel::state_loop(const AtomView &atoms, StepClock::Advance advance) {
  SphFields &fl = fields_;
  double *rho = fl.rho.data(), *eps = fl.eps.data(), *eps_prev = fl.eps_prev.data();
  const double *fill = fl.fill.data(), *omega_sum = fl.omega_sum.data();
  const TaitEos &eos = options_.eos;
  StateCheck check;
  for (int i = 0; i < atoms.nlocal; i++) {
    if (!atoms.fluid(i)) continue;
    if (advance.due) {
      rho[i] += advance.dt * fl.drho[i];
      // Superficial density rho = eps rho_f: where the pores tighten, the liquid keeps rho_f
      // by spreading, which continuity sees through the neighbours' motion. The part of the
      // kernel that holds no liquid (1 - fill: a splash, a front in dry pores, a wall's
      // outer side) has no neighbours to spread against, so that share of the particle's
      // volume follows the pores directly; a full kernel is left to continuity alone.
      if (eps_prev[i] > 0.0 && eps[i] != eps_prev[i]) {
        const double empty = std::fmin(1.0, std::fmax(0.0, 1.0 - fill[i]));
        rho[i] *= std::pow(eps[i] / eps_prev[i], empty);
      }
      eps_prev[i] = eps[i];
    }
    // Fixed boundary particles are never in tension: fluid leaving a wall (the rim of an
    // inlet, a jet lifting off) would otherwise expand them without bound and suck it back.
    if ((!Tension || atoms.wall(i)) && rho[i] < eps[i] * eos.rho0) rho[i] = eps[i] * eos.rho0;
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
    fl.press[i] = eos.pressure(rho[i], eps[i]);
    fl.pterm[i] = fl.press[i] / (om * rho[i] * rho[i]);
    fl.csound[i] = eos.sound_speed(rho[i], eps[i]);
  }
  return check;
}

template <class Kernel, Viscosity V, PressureForm PF>
void SphModel::force_loop(const AtomView &atoms, const PairLists &pairs) {
  pack<true, PF == PressureForm::Difference>(atoms);
  double *const *f = atoms.f;
  const Packed *__restrict P = packed_.data();
  double *const fsph = fields_.fsph.data();
  auto fs = [fsph](int i) { return fsph + 3 * static_cast<size_t>(i); };
  const double mu2 = 2.0 * options_.mu;
  const double alpha = options_.alpha;
  const int nlocal = atoms.nlocal;
  constexpr double s2 = Kernel::support * Kernel::support;

  for (int i = 0; i < nlocal; i++)
    if (atoms.fluid(i)) fs(i)[0] = fs(i)[1] = fs(i)[2] = 0.0;
  // Difference form: each atom's share w of it (1 in a full kernel, boundary particles
  // included, 0 at a free surface; the rest is the sum form) and its two sums, finished
  // after the pair loop
  constexpr bool diff = PF == PressureForm::Difference;
  if (diff) {
    diff_.assign(nlocal, DifferenceSums());
    for (int i = 0; i < nlocal; i++)
      if (atoms.fluid(i)) diff_[i].share = difference_share(fields_.fill[i]);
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
      double *fj = fs(j);
      fj[0] -= fx;
      fj[1] -= fy;
      fj[2] -= fz;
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
  for (int ii = 0; ii < pairs.inum; ii++) {
    const int i = pairs.ilist[ii];
    const bool iwall = P[i].wall;
    double fi[3] = {0.0, 0.0, 0.0};
    const int *jlist = pairs.firstneigh[i];
    const int jnum = pairs.numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & pairs.index_mask;
      if (P[j].wall == iwall) pair(i, j, fi);
    }
    double *fsi = fs(i);
    fsi[0] += fi[0];
    fsi[1] += fi[1];
    fsi[2] += fi[2];
  }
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
  return lim;
}

}  // namespace fluids::sph
