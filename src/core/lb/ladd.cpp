#include "core/lb/ladd.h"

#include <algorithm>
#include <cmath>

#include "core/lb/collision.h"

namespace fluids::lb {

namespace {
constexpr std::size_t kPrefetch = 48;  // links ahead: enough misses in flight to cover the latency
// node range of a particle's bounding box, clipped to owned + halo
void bounds(const Lattice &lat, const LbParticle &p, int lo[3], int hi[3]) {
  for (int d = 0; d < 3; d++) {
    lo[d] = std::max(-1, static_cast<int>(std::ceil(p.x[d] - p.r)));
    hi[d] = std::min(lat.n(d), static_cast<int>(std::floor(p.x[d] + p.r)));
  }
}
// u = U + Omega x r, r relative to the centre
inline void surface_velocity(const LbParticle &p, const double *r, double *u) {
  u[0] = p.v[0] + p.omega[1] * r[2] - p.omega[2] * r[1];
  u[1] = p.v[1] + p.omega[2] * r[0] - p.omega[0] * r[2];
  u[2] = p.v[2] + p.omega[0] * r[1] - p.omega[1] * r[0];
}
// the arm r of a body to its nearest image along periodic directions (a no-op for grains)
inline void nearest_image(const LbParticle &p, double *r) {
  for (int d = 0; d < 3; d++)
    if (p.period[d] > 0.0) r[d] -= p.period[d] * std::round(r[d] / p.period[d]);
}
inline bool owned(const Lattice &lat, int i, int j, int k) {
  return i >= 0 && j >= 0 && k >= 0 && i < lat.nx() && j < lat.ny() && k < lat.nz();
}
// density of component c at storage node s, from its populations
inline double node_density(const Lattice &lat, std::size_t s, int c) { return lat.density(s, c); }
}  // namespace

bool LaddCoupling::mark(Lattice &lat, const std::vector<LbParticle> &particles) {
  const std::size_t n = lat.size();
  if (owner_.size() != n) {
    owner_.assign(n, -1);
    prev_id_.assign(n, -1);
    covered_.clear();
  }
  // forget last step's covering (flags and owners), keep its ids in prev_id_
  covered_prev_.swap(covered_);
  covered_.clear();
  for (std::size_t s : covered_prev_) {
    if (lat.solid[s] == flag_) lat.solid[s] = 0;
    owner_[s] = -1;
  }
  nodes_of_.resize(particles.size());
  // new covering
  for (std::size_t p = 0; p < particles.size(); p++) {
    const LbParticle &P = particles[p];
    nodes_of_[p].clear();
    if (P.nodes) {  // a body of its own shape: the nodes it names (one body per node)
      for (std::size_t s : *P.nodes) {
        if (lat.solid[s] != 0 || owner_[s] >= 0) continue;
        covered_.push_back(s);
        lat.solid[s] = flag_;
        owner_[s] = static_cast<int>(p);
      }
      continue;
    }
    int lo[3], hi[3];
    bounds(lat, P, lo, hi);
    const double r2 = P.r * P.r;
    for (int k = lo[2]; k <= hi[2]; k++)
      for (int j = lo[1]; j <= hi[1]; j++)
        for (int i = lo[0]; i <= hi[0]; i++) {
          const double d2 = (i - P.x[0]) * (i - P.x[0]) + (j - P.x[1]) * (j - P.x[1]) + (k - P.x[2]) * (k - P.x[2]);
          if (d2 >= r2) continue;
          const std::size_t s = lat.index(i, j, k);
          // static solid stays static, another coupling's node stays its own
          if (lat.solid[s] != 0 && owner_[s] < 0) continue;
          // a node inside two overlapping grains goes to the nearer centre (then the
          // smaller id): independent of the order of the particle list, hence of ranks
          const int other = owner_[s];
          if (other >= 0) {
            const LbParticle &O = particles[other];
            const double od2 = (i - O.x[0]) * (i - O.x[0]) + (j - O.x[1]) * (j - O.x[1]) + (k - O.x[2]) * (k - O.x[2]);
            if (od2 < d2 || (od2 == d2 && O.id < P.id)) continue;
          } else {
            covered_.push_back(s);
          }
          lat.solid[s] = flag_;
          owner_[s] = static_cast<int>(p);
        }
  }
  for (std::size_t s : covered_) nodes_of_[owner_[s]].push_back(s);
  // does an uncovered owned node sit next to the halo?
  for (std::size_t s : covered_prev_) {
    if (owner_[s] >= 0 || lat.solid[s] != 0) continue;
    const long t = static_cast<long>(s);
    const int sx = lat.stride(1), sxy = lat.stride(2);
    const int k = static_cast<int>(t / sxy) - 1, j = static_cast<int>((t % sxy) / sx) - 1,
              i = static_cast<int>(t % sx) - 1;
    if (i <= 0 || j <= 0 || k <= 0 || i >= lat.nx() - 1 || j >= lat.ny() - 1 || k >= lat.nz() - 1) return true;
  }
  return false;
}

void LaddCoupling::exchange(Lattice &lat, const std::vector<LbParticle> &particles, ParticleExchange &ex) {
  ex.force.assign(3 * particles.size(), 0.0);
  ex.torque.assign(3 * particles.size(), 0.0);
  ex.mass_change = 0.0;
  // transitions of owned nodes: momentum bookkeeping (each node once, by its owner rank)
  auto owned_ijk = [&](std::size_t s, int &i, int &j, int &k) {
    const int sx = lat.stride(1), sxy = lat.stride(2);
    const long t = static_cast<long>(s);
    k = static_cast<int>(t / sxy) - 1;
    j = static_cast<int>((t % sxy) / sx) - 1;
    i = static_cast<int>(t % sx) - 1;
    return i >= 0 && j >= 0 && k >= 0 && i < lat.nx() && j < lat.ny() && k < lat.nz();
  };
  const int nc = lat.components();
  ex.component_mass_change.assign(nc, 0.0);
  std::vector<double> rho_c(nc);
  for (std::size_t s : covered_) {  // covered now, fluid before
    int i, j, k;
    if (prev_id_[s] >= 0 || !owned_ijk(s, i, j, k)) continue;
    const int now = owner_[s];
    double m[3] = {0, 0, 0};
    for (int c = 0; c < nc; c++) {
      double rho = 0.0;
      for (int q = 0; q < Q; q++) {
        const double f = lat.f(q, c)[s];
        rho += f;
        for (int d = 0; d < 3; d++) m[d] += kC[q][d] * f;
        lat.f(q, c)[s] = 0.0;
      }
      ex.mass_change -= rho;
      ex.component_mass_change[c] -= rho;
    }
    for (int d = 0; d < 3; d++) ex.force[3 * now + d] += m[d];
    const LbParticle &P = particles[now];
    double r[3] = {i - P.x[0], j - P.x[1], k - P.x[2]};
    nearest_image(P, r);
    ex.torque[3 * now + 0] += r[1] * m[2] - r[2] * m[1];
    ex.torque[3 * now + 1] += r[2] * m[0] - r[0] * m[2];
    ex.torque[3 * now + 2] += r[0] * m[1] - r[1] * m[0];
  }
  for (std::size_t s : covered_prev_) {  // fluid now, covered before
    int i, j, k;
    if (owner_[s] >= 0 || lat.solid[s] != 0 || !owned_ijk(s, i, j, k)) continue;
    const long before = prev_id_[s];
    // refill with f_eq at the mean density of the fluid neighbours (each component its
    // own) and the local surface velocity of the particle that left; it gives that momentum
    int count = 0;
    for (int c = 0; c < nc; c++) rho_c[c] = 0.0;
    for (int q = 1; q < Q; q++) {
      const std::size_t nb = s + lat.offset(q);
      if (lat.solid[nb] || prev_id_[nb] >= 0) continue;
      for (int c = 0; c < nc; c++) rho_c[c] += lat.density(nb, c);
      count++;
    }
    for (int c = 0; c < nc; c++) rho_c[c] = count ? rho_c[c] / count : rho_ref_[c < static_cast<int>(rho_ref_.size()) ? c : 0];
    // of the copies with that id (periodic images), the one nearest to the node
    int p = -1;
    double best = 1e300;
    for (std::size_t c = 0; c < particles.size(); c++) {
      if (particles[c].id != before) continue;
      const double d2 = (i - particles[c].x[0]) * (i - particles[c].x[0]) +
                        (j - particles[c].x[1]) * (j - particles[c].x[1]) +
                        (k - particles[c].x[2]) * (k - particles[c].x[2]);
      if (d2 < best) { best = d2; p = static_cast<int>(c); }
    }
    double u[3] = {0.0, 0.0, 0.0};
    double arm[3] = {0.0, 0.0, 0.0};
    if (p >= 0) {
      const LbParticle &P = particles[p];
      arm[0] = i - P.x[0];
      arm[1] = j - P.x[1];
      arm[2] = k - P.x[2];
      nearest_image(P, arm);
      surface_velocity(P, arm, u);
    }
    const double usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    double rho = 0.0;
    for (int c = 0; c < nc; c++) {
      for (int q = 0; q < Q; q++)
        lat.f(q, c)[s] = feq(q, rho_c[c], kC[q][0] * u[0] + kC[q][1] * u[1] + kC[q][2] * u[2], usq);
      rho += rho_c[c];
      ex.component_mass_change[c] += rho_c[c];
    }
    if (p >= 0) {
      const double *r = arm;
      const double m[3] = {rho * u[0], rho * u[1], rho * u[2]};
      for (int d = 0; d < 3; d++) ex.force[3 * p + d] -= m[d];
      ex.torque[3 * p + 0] -= r[1] * m[2] - r[2] * m[1];
      ex.torque[3 * p + 1] -= r[2] * m[0] - r[0] * m[2];
      ex.torque[3 * p + 2] -= r[0] * m[1] - r[1] * m[0];
    }
    ex.mass_change += rho;
  }
  for (std::size_t s : covered_prev_) prev_id_[s] = -1;
  for (std::size_t s : covered_) prev_id_[s] = particles[owner_[s]].id;
}

void LaddCoupling::restore_covering(Lattice &lat, const std::vector<double> &ids) {
  const std::size_t n = lat.size();
  owner_.assign(n, -1);
  prev_id_.assign(n, -1);
  covered_.clear();
  covered_prev_.clear();
  for (std::size_t s = 0; s < n && s < ids.size(); s++) {
    if (!(ids[s] >= 0.0) || lat.solid[s] == 1) continue;
    prev_id_[s] = static_cast<long>(ids[s]);
    lat.solid[s] = flag_;
    covered_.push_back(s);
  }
}

// The fluid links of particle p: from an owned fluid node x into one of its covered
// nodes s = x + c_q. Only covered nodes within sqrt(2) (the longest D3Q19 link) of the
// surface can have one. Collected first, from the solid flags alone (one byte per node,
// cache resident), so that the loops over links that read and write populations run
// without unpredictable branches and keep many cache misses in flight.
void LaddCoupling::collect_links(const Lattice &lat, const LbParticle &P, std::size_t p,
                                 std::vector<Link> &links) const {
  const int sx = lat.stride(1), sxy = lat.stride(2);
  const double deep =
      !P.nodes && P.r > std::sqrt(2.0) ? (P.r - std::sqrt(2.0)) * (P.r - std::sqrt(2.0)) : -1.0;
  surface_.clear();
  for (std::size_t s : nodes_of_[p]) {
    const long t = static_cast<long>(s);
    const int k = static_cast<int>(t / sxy) - 1, j = static_cast<int>((t % sxy) / sx) - 1,
              i = static_cast<int>(t % sx) - 1;
    const double d2 = (i - P.x[0]) * (i - P.x[0]) + (j - P.x[1]) * (j - P.x[1]) + (k - P.x[2]) * (k - P.x[2]);
    if (d2 < deep) continue;
    // a node of the block's interior has all its neighbours owned
    const bool interior = i > 0 && j > 0 && k > 0 && i < lat.nx() - 1 && j < lat.ny() - 1 && k < lat.nz() - 1;
    surface_.push_back(SurfaceNode{s, i, j, k, interior});
  }
  // direction outer, nodes inner: the links of one direction walk one population array
  // over the grain's neighbourhood in storage order (cache lines shared along rows)
  links.clear();
  for (int q = 1; q < Q; q++) {
    const std::ptrdiff_t off = lat.offset(q);
    for (const SurfaceNode &n : surface_) {
      const int xi = n.i - kC[q][0], xj = n.j - kC[q][1], xk = n.k - kC[q][2];
      // ownership first: for a covered halo node, x may lie outside the storage
      if (!n.interior && !owned(lat, xi, xj, xk)) continue;
      const std::size_t x = n.s - off;
      if (lat.solid[x]) continue;
      // fields written in place: a temporary Link built on the stack and copied as a
      // vector stalled on store forwarding (half the cost of this function)
      Link &l = links.emplace_back();
      l.x = x;
      l.s = n.s;
      l.q = q;
      l.r[0] = xi + 0.5 * kC[q][0] - P.x[0];
      l.r[1] = xj + 0.5 * kC[q][1] - P.x[1];
      l.r[2] = xk + 0.5 * kC[q][2] - P.x[2];
      nearest_image(P, l.r);
    }
  }
}

void LaddCoupling::link_sums(const Lattice &lat, const std::vector<LbParticle> &particles,
                             std::vector<double> &sums) const {
  sums.assign(kLinkSums * particles.size(), 0.0);
  for (std::size_t p = 0; p < particles.size(); p++) {
    collect_links(lat, particles[p], p, links_);
    double *out = &sums[kLinkSums * p];
    for (const Link &l : links_) {
      const double cx = kC[l.q][0], cy = kC[l.q][1], cz = kC[l.q][2];
      const double *r = l.r;
      const double g[6] = {cx, cy, cz, r[1] * cz - r[2] * cy, r[2] * cx - r[0] * cz, r[0] * cy - r[1] * cx};
      // per component: the pressure of its reference density out of G0, its local density
      // in Z (one component: rho_ref = rho = 1)
      for (int c = 0; c < lat.components(); c++) {
        const double rho = lat.components() == 1 ? 1.0 : node_density(lat, l.x, c);
        const double a = 2.0 * (lat.f(l.q, c)[l.x] - kW[l.q] * rho_ref_[c]), w6 = 6.0 * kW[l.q] * rho;
        for (int d = 0; d < 6; d++) out[d] += a * g[d];
        double *z = out + 6;
        for (int d = 0; d < 6; d++)
          for (int e = d; e < 6; e++) *z++ += w6 * g[d] * g[e];
      }
    }
  }
}

void implicit_velocity(const double *sums, double mass, double inertia, double theta, const double y_now[6],
                       const double g_other[6], double y[6]) {
  double a[6][6], b[6];
  const double *z = sums + 6;
  for (int d = 0; d < 6; d++)
    for (int e = d; e < 6; e++) a[d][e] = a[e][d] = theta * *z++;
  for (int d = 0; d < 6; d++) {
    const double m = d < 3 ? mass : inertia;
    a[d][d] += m;
    b[d] = m * y_now[d] + theta * (g_other[d] + sums[d]);
  }
  // Cholesky a = L L^T in place (lower triangle), then two triangular solves
  for (int j = 0; j < 6; j++) {
    double s = a[j][j];
    for (int k = 0; k < j; k++) s -= a[j][k] * a[j][k];
    a[j][j] = std::sqrt(s);
    for (int i = j + 1; i < 6; i++) {
      double t = a[i][j];
      for (int k = 0; k < j; k++) t -= a[i][k] * a[j][k];
      a[i][j] = t / a[j][j];
    }
  }
  for (int i = 0; i < 6; i++) {
    double t = b[i];
    for (int k = 0; k < i; k++) t -= a[i][k] * y[k];
    y[i] = t / a[i][i];
  }
  for (int i = 5; i >= 0; i--) {
    double t = y[i];
    for (int k = i + 1; k < 6; k++) t -= a[k][i] * y[k];
    y[i] = t / a[i][i];
  }
}

void LaddCoupling::bounce(Lattice &lat, const std::vector<LbParticle> &particles, ParticleExchange &ex) const {
  if (lat.components() > 1) {
    bounce_components(lat, particles, ex);
    return;
  }
  for (std::size_t p = 0; p < particles.size(); p++) {
    const LbParticle &P = particles[p];
    collect_links(lat, P, p, links_);
    double F[3] = {0, 0, 0}, T[3] = {0, 0, 0};
    double created = 0.0;
    const std::size_t nl = links_.size();
    for (std::size_t m = 0; m < nl; m++) {
      const Link &l = links_[m];
      // the populations at the fluid nodes are cold (the last sweep went through the
      // whole lattice): ask for them well ahead
      if (m + kPrefetch < nl) {
        const Link &a = links_[m + kPrefetch];
        __builtin_prefetch(lat.f(a.q) + a.x, 0);
        __builtin_prefetch(lat.f(kOpposite[a.q]) + a.s, 1);
      }
      const int q = l.q;
      const double cx = kC[q][0], cy = kC[q][1], cz = kC[q][2];
      const double *r = l.r;
      double ub[3];
      surface_velocity(P, r, ub);
      // Ladd (1994): the moving-surface term with the mean density rho0 = 1 (the local
      // density would differ by O(Ma^2) and cost 19 loads per link)
      const double corr = 6.0 * kW[q] * (cx * ub[0] + cy * ub[1] + cz * ub[2]);
      const double fi = lat.f(q)[l.x];
      lat.f(kOpposite[q])[l.s] = fi - corr;
      // the fluid node gets corr less than it sent: over a closed surface moving rigidly
      // these cancel (a lattice line enters and leaves, c.(Omega x c) = 0), not where the
      // surface is open (a grain on a wall or touching another, whose links end there)
      created -= corr;
      // The reference pressure (w_q per link, rho0 = 1) is taken out of the exchanged
      // momentum: over a closed surface these terms cancel exactly (every lattice line
      // enters and leaves the grain), but where the surface is not closed (a grain
      // touching a wall or another grain) they would press the grain into the contact.
      const double dF = 2.0 * (fi - kW[q]) - corr;
      const double f[3] = {dF * cx, dF * cy, dF * cz};
      F[0] += f[0];
      F[1] += f[1];
      F[2] += f[2];
      T[0] += r[1] * f[2] - r[2] * f[1];
      T[1] += r[2] * f[0] - r[0] * f[2];
      T[2] += r[0] * f[1] - r[1] * f[0];
    }
    for (int d = 0; d < 3; d++) {
      ex.force[3 * p + d] += F[d];
      ex.torque[3 * p + d] += T[d];
    }
    ex.mass_change += created;
  }
}

// bounce() with several components: every component reflects on the links, the moving
// surface's term with its local density at the fluid node, the reference pressure of its
// reference density taken out of the exchanged momentum.
void LaddCoupling::bounce_components(Lattice &lat, const std::vector<LbParticle> &particles,
                                     ParticleExchange &ex) const {
  const int nc = lat.components();
  for (std::size_t p = 0; p < particles.size(); p++) {
    const LbParticle &P = particles[p];
    collect_links(lat, P, p, links_);
    double F[3] = {0, 0, 0}, T[3] = {0, 0, 0};
    for (const Link &l : links_) {
      const int q = l.q;
      const double cx = kC[q][0], cy = kC[q][1], cz = kC[q][2];
      double ub[3];
      surface_velocity(P, l.r, ub);
      const double cu = cx * ub[0] + cy * ub[1] + cz * ub[2];
      double dF = 0.0;
      for (int c = 0; c < nc; c++) {
        const double corr = 6.0 * kW[q] * node_density(lat, l.x, c) * cu;
        const double fi = lat.f(q, c)[l.x];
        lat.f(kOpposite[q], c)[l.s] = fi - corr;
        dF += 2.0 * (fi - kW[q] * rho_ref_[c]) - corr;
        // the fluid node gets back corr less than it sent: with densities that differ
        // around the grain these terms do not cancel over its surface, so they are counted
        ex.component_mass_change[c] -= corr;
        ex.mass_change -= corr;
      }
      const double f[3] = {dF * cx, dF * cy, dF * cz};
      for (int d = 0; d < 3; d++) F[d] += f[d];
      T[0] += l.r[1] * f[2] - l.r[2] * f[1];
      T[1] += l.r[2] * f[0] - l.r[0] * f[2];
      T[2] += l.r[0] * f[1] - l.r[1] * f[0];
    }
    for (int d = 0; d < 3; d++) {
      ex.force[3 * p + d] += F[d];
      ex.torque[3 * p + d] += T[d];
    }
  }
}

void LaddCoupling::wetted_nodes(const Lattice &lat, std::size_t particles,
                                std::vector<std::pair<std::size_t, int>> &out) const {
  out.clear();
  const int sx = lat.stride(1), sxy = lat.stride(2);
  for (std::size_t p = 0; p < particles && p < nodes_of_.size(); p++)
    for (std::size_t s : nodes_of_[p]) {
      const long t = static_cast<long>(s);
      const int k = static_cast<int>(t / sxy) - 1, j = static_cast<int>((t % sxy) / sx) - 1,
                i = static_cast<int>(t % sx) - 1;
      if (!owned(lat, i, j, k)) continue;  // a halo node: its owner's value comes with the psi exchange
      for (int q = 1; q < Q; q++)
        if (!lat.solid[s + lat.offset(q)]) {
          out.emplace_back(s, static_cast<int>(p));
          break;
        }
    }
}

void LaddCoupling::virtual_fluid(const Lattice &lat, const std::vector<LbParticle> &particles, const ShanChen &sc,
                                 ComponentFields &fields) const {
  wetted_nodes(lat, particles.size(), wetted_);
  const int nc = lat.components();
  std::vector<double> sum(nc);
  for (const auto &w : wetted_) {
    const std::size_t s = w.first;
    const LbParticle &P = particles[w.second];
    const std::vector<double> *shift =
        P.type >= 0 && P.type < static_cast<int>(wetting_.size()) ? &wetting_[P.type] : nullptr;
    int count = 0;
    for (int c = 0; c < nc; c++) sum[c] = 0.0;
    for (int q = 1; q < Q; q++) {
      const std::size_t nb = s + lat.offset(q);
      if (lat.solid[nb]) continue;
      for (int c = 0; c < nc; c++) sum[c] += fields.rho[c][nb];
      count++;
    }
    for (int c = 0; c < nc; c++) {
      const double v = sum[c] / count + (shift && c < static_cast<int>(shift->size()) ? (*shift)[c] : 0.0);
      fields.rho[c][s] = v;
      fields.psi[c][s] = sc.psi(v);
    }
  }
}

void LaddCoupling::add_interaction(const Lattice &lat, const std::vector<LbParticle> &particles, const ShanChen &sc,
                                   const ComponentFields &fields,
                                   const std::vector<std::pair<std::size_t, int>> &nodes, ParticleExchange &ex) const {
  const int sx = lat.stride(1), sxy = lat.stride(2);
  for (const auto &w : nodes) {
    const std::size_t s = w.first;
    const int p = w.second;
    double F[3] = {0, 0, 0};
    for (int c = 0; c < lat.components(); c++) {
      double Fc[3];
      shan_chen_force(lat, s, c, sc, fields, Fc);
      for (int d = 0; d < 3; d++) F[d] += Fc[d];
    }
    const long t = static_cast<long>(s);
    const int k = static_cast<int>(t / sxy) - 1, j = static_cast<int>((t % sxy) / sx) - 1,
              i = static_cast<int>(t % sx) - 1;
    const LbParticle &P = particles[p];
    const double r[3] = {i - P.x[0], j - P.x[1], k - P.x[2]};
    for (int d = 0; d < 3; d++) ex.force[3 * p + d] += F[d];
    ex.torque[3 * p + 0] += r[1] * F[2] - r[2] * F[1];
    ex.torque[3 * p + 1] += r[2] * F[0] - r[0] * F[2];
    ex.torque[3 * p + 2] += r[0] * F[1] - r[1] * F[0];
  }
}

void LaddCoupling::interaction_force(const Lattice &lat, const std::vector<LbParticle> &particles,
                                     const ShanChen &sc, const ComponentFields &fields, ParticleExchange &ex) const {
  add_interaction(lat, particles, sc, fields, wetted_, ex);
}

void LaddCoupling::interaction_force_estimate(const Lattice &lat, const std::vector<LbParticle> &particles,
                                              const ShanChen &sc, const ComponentFields &fields,
                                              ParticleExchange &ex) const {
  std::vector<std::pair<std::size_t, int>> nodes;
  wetted_nodes(lat, particles.size(), nodes);
  add_interaction(lat, particles, sc, fields, nodes, ex);
}

}  // namespace fluids::lb
