#include "core/lb/shan_chen.h"

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>

namespace fluids::lb {

void ShanChen::psi_row(const double *rho, int n, double *out) const {
  if (psi_kind == PsiKind::Exponential) {
#pragma omp simd
    for (int i = 0; i < n; i++) out[i] = 1.0 - exp_negative(rho[i]);
  } else {
    for (int i = 0; i < n; i++) out[i] = rho[i];
  }
}

SurfaceNodes find_surface_nodes(const Lattice &lat, const bool has_wall_left[3], const bool has_wall_right[3]) {
  SurfaceNodes out;
  auto inside = [&](int v, int d) { return v >= -1 && v <= lat.n(d); };
  for (int k = -1; k <= lat.nz(); k++)
    for (int j = -1; j <= lat.ny(); j++)
      for (int i = -1; i <= lat.nx(); i++) {
        const int g[3] = {i, j, k};
        bool mine = true;  // owned, or in the halo layer of a wall face
        for (int d = 0; d < 3; d++)
          if ((g[d] < 0 && !has_wall_left[d]) || (g[d] >= lat.n(d) && !has_wall_right[d])) mine = false;
        const std::size_t s = lat.index(i, j, k);
        if (!mine || !lat.solid[s]) continue;
        const std::size_t first = out.neighbour.size();
        for (int q = 1; q < Q; q++) {
          const int a = i + kC[q][0], b = j + kC[q][1], c = k + kC[q][2];
          if (!inside(a, 0) || !inside(b, 1) || !inside(c, 2)) continue;
          const std::size_t nb = lat.index(a, b, c);
          if (!lat.solid[nb]) out.neighbour.push_back(nb);
        }
        if (out.neighbour.size() == first) continue;
        out.node.push_back(s);
        out.first.push_back(first);
      }
  out.first.push_back(out.neighbour.size());
  return out;
}

namespace {

// The populations a node pulls come from three planes of the lattice: c_z = +1 from the
// plane below, 0 from its own, -1 from the one above. Every stage 1 sums them in the same
// order, plane by plane, (below + own) + above, each plane's share in the order of these
// lists (row j+1 before j before j-1 of that plane, q ascending within a row): the order in
// which the look-ahead of stream_collide_components() can sum them while the plane is in
// cache. One order for both makes a node's density the same bits whichever way it was
// summed, and so independent of the decomposition.
using FromBelow = std::integer_sequence<int, 15, 5, 11, 14, 18>;
using FromOwnPlane = std::integer_sequence<int, 3, 7, 10, 0, 1, 2, 4, 8, 9>;
using FromAbove = std::integer_sequence<int, 17, 6, 12, 13, 16>;
// one plane's share of node i's pulled density (node i's value along q is src[q][i])
template <int... Qs>
inline double plane_share(std::integer_sequence<int, Qs...>, const double *const *src, int i) {
  return (... + src[Qs][i]);
}

// The stage-1 density of nodes begin..end-1 of a row, pulled from one component's
// populations, 0 at solid nodes, and its psi (rho, psi and solid point at the row's node 0).
void pull_row(const double *const *src, int begin, int end, const std::uint8_t *solid, const ShanChen &sc,
              double *rho, double *psi) {
#pragma omp simd
  for (int i = begin; i < end; i++)
    rho[i] = (plane_share(FromBelow{}, src, i) + plane_share(FromOwnPlane{}, src, i)) +
             plane_share(FromAbove{}, src, i);
  for (int i = begin; i < end; i++)
    if (solid[i]) rho[i] = 0.0;
  sc.psi_row(rho + begin, end - begin, psi + begin);
}

// src[q] for the row at storage index base of populations f (f[q]: direction q's array)
void row_sources(const double *const *f, const std::ptrdiff_t *off, std::size_t base, const double **src) {
  for (int q = 0; q < Q; q++) src[q] = f[q] + base - off[q];
}

}  // namespace

void find_pull_mask(const Lattice &lat, bool wrap_x, std::vector<std::uint8_t> &mask) {
  const int nx = lat.nx();
  mask.assign(lat.size(), 0);
  std::ptrdiff_t off[Q];
  for (int q = 0; q < Q; q++) off[q] = lat.offset(q);
  for (int k = 0; k < lat.nz(); k++)
    for (int j = 0; j < lat.ny(); j++) {
      const std::size_t base = lat.index(0, j, k);
      std::uint8_t *__restrict m = mask.data() + base;
      // the look-ahead's rows (stream_collide_components): every pull source owned
      if (j < 1 || j > lat.ny() - 2 || k < 1 || k > lat.nz() - 2) {
        for (int i = 0; i < nx; i++) m[i] = 1;
        continue;
      }
      // the node itself or any node it pulls from solid (the row's neighbours in x too)
      const std::uint8_t *solid = lat.solid.data() + base;
      for (int i = 0; i < nx; i++) m[i] = solid[i] != 0;
      for (int q = 1; q < Q; q++) {
        const std::uint8_t *__restrict from = solid - off[q];
#pragma omp simd
        for (int i = 0; i < nx; i++) m[i] |= from[i] != 0;
      }
      if (!wrap_x) {
        m[0] = m[nx - 1] = 1;  // their sources across x are another rank's or a wall's
        continue;
      }
      // one rank along a periodic x: across x a row end's value comes from the other end
      // (the halo exchange), which must not be solid either
      for (int q = 1; q < Q; q++) {
        if (kC[q][0] == 1) m[0] |= solid[nx - off[q]] != 0;
        if (kC[q][0] == -1) m[nx - 1] |= solid[-1 - off[q]] != 0;
      }
    }
}

std::vector<PullSpan> pull_spans(const Lattice &lat, const std::vector<std::uint8_t> &mask,
                                 const std::vector<std::uint8_t> *also) {
  std::vector<PullSpan> spans;
  const int nx = lat.nx();
  for (int k = 0; k < lat.nz(); k++)
    for (int j = 0; j < lat.ny(); j++) {
      const std::size_t base = lat.index(0, j, k);
      for (int i = 0; i < nx; i++) {
        if (!mask[base + i] && !(also && (*also)[base + i])) continue;
        if (!spans.empty() && spans.back().base == base && spans.back().end == i) spans.back().end = i + 1;
        else spans.push_back({base, i, i + 1});
      }
    }
  return spans;
}


void pulled_densities(const Lattice &lat, const ShanChen &sc, ComponentFields &fields) {
  std::vector<PullSpan> rows;
  for (int k = 0; k < lat.nz(); k++)
    for (int j = 0; j < lat.ny(); j++) rows.push_back({lat.index(0, j, k), 0, lat.nx()});
  pulled_densities(lat, sc, fields, rows);
}

void pulled_densities(const Lattice &lat, const ShanChen &sc, ComponentFields &fields,
                      const std::vector<PullSpan> &spans) {
  std::ptrdiff_t off[Q];
  for (int q = 0; q < Q; q++) off[q] = lat.offset(q);
  for (int c = 0; c < lat.components(); c++) {
    const double *f[Q], *src[Q];
    for (int q = 0; q < Q; q++) f[q] = lat.f(q, c);
    for (const PullSpan &span : spans) {
      row_sources(f, off, span.base, src);
      pull_row(src, span.begin, span.end, lat.solid.data() + span.base, sc,
               fields.rho[c].data() + span.base, fields.psi[c].data() + span.base);
    }
  }
}

void virtual_densities(const SurfaceNodes &surface, const ShanChen &sc, ComponentFields &fields) {
  for (std::size_t c = 0; c < fields.rho.size(); c++) {
    std::vector<double> &rho = fields.rho[c];
    for (std::size_t m = 0; m < surface.node.size(); m++) {
      double sum = 0.0;
      for (std::size_t n = surface.first[m]; n < surface.first[m + 1]; n++) sum += rho[surface.neighbour[n]];
      const double mean = sum / static_cast<double>(surface.first[m + 1] - surface.first[m]);
      rho[surface.node[m]] = mean;
      fields.psi[c][surface.node[m]] = sc.psi(mean);
    }
  }
}

bool local_composition(const Lattice &lat, const ComponentFields &fields, const double p[3], double *rho) {
  const int nc = static_cast<int>(fields.rho.size());
  int lo[3];
  for (int d = 0; d < 3; d++) {
    const double f = std::floor(p[d]);
    // the cell's low corner, clamped so that both corners are storage nodes (-1 .. n)
    lo[d] = f < -1.0 ? -1 : f > lat.n(d) - 1.0 ? lat.n(d) - 1 : static_cast<int>(f);
  }
  for (int c = 0; c < nc; c++) rho[c] = 0.0;
  int count = 0;
  for (int corner = 0; corner < 8; corner++) {
    const std::size_t s = lat.index(lo[0] + (corner & 1), lo[1] + ((corner >> 1) & 1), lo[2] + ((corner >> 2) & 1));
    double total = 0.0;
    for (int c = 0; c < nc; c++) total += fields.rho[c][s];
    if (!(total > 0.0)) continue;
    for (int c = 0; c < nc; c++) rho[c] += fields.rho[c][s];
    count++;
  }
  if (count == 0) return false;
  for (int c = 0; c < nc; c++) rho[c] /= count;
  return true;
}

void shan_chen_force(const Lattice &lat, std::size_t s, int c, const ShanChen &sc, const ComponentFields &fields,
                     double *F) {
  F[0] = F[1] = F[2] = 0.0;
  for (int b = 0; b < sc.components; b++) {
    const double g = sc.g(c, b);
    if (g == 0.0) continue;
    double S[3] = {0, 0, 0};
    for (int q = 1; q < Q; q++) {
      const double v = kW[q] * fields.psi[b][s + lat.offset(q)];
      for (int d = 0; d < 3; d++) S[d] += v * kC[q][d];
    }
    for (int d = 0; d < 3; d++) F[d] -= g * S[d];
  }
  for (int d = 0; d < 3; d++) F[d] *= fields.psi[c][s];
}

void component_moments(const Lattice &lat, std::size_t s, const std::vector<CollisionParams> &params,
                       const ShanChen &sc, const ComponentFields &fields, double *rho, double *u) {
  double total = 0.0, j[3] = {0, 0, 0};
  for (int c = 0; c < lat.components(); c++) {
    double r = 0.0;
    for (int q = 0; q < Q; q++) {
      const double fq = lat.f(q, c)[s];
      r += fq;
      for (int d = 0; d < 3; d++) j[d] += kC[q][d] * fq;
    }
    rho[c] = r;
    total += r;
    double F[3];
    shan_chen_force(lat, s, c, sc, fields, F);
    // post-collision populations carry j + F of the step: take half of it out again
    for (int d = 0; d < 3; d++) j[d] -= 0.5 * (F[d] + r * params[c].accel[d]);
  }
  for (int d = 0; d < 3; d++) u[d] = j[d] / total;
}

namespace {

// Row buffers of the staged kernel: per component its moments and force, and the
// common velocity; sized once, kept in L1/L2 for one x-row.
struct ComponentRows {
  int n = 0, components = 0;
  std::vector<double> rho, jx, jy, jz, fx, fy, fz;  // component c's row at c * n
  std::vector<double> ux, uy, uz, wsum, sx, sy, sz;
  void size(int nx, int nc) {
    if (nx <= n && nc <= components) return;
    n = nx;
    components = nc;
    for (auto *v : {&rho, &jx, &jy, &jz, &fx, &fy, &fz}) v->assign(static_cast<std::size_t>(nx) * nc, 0.0);
    for (auto *v : {&ux, &uy, &uz, &wsum, &sx, &sy, &sz}) v->assign(nx, 0.0);
  }
};

template <int... P> struct PairList {};
using Pairs = PairList<1, 3, 5, 7, 9, 11, 13, 15, 17>;

// The row loops below name every direction's row by its own restrict pointer and load the
// 19 values of a node into scalars, as the single-component kernel does, so that the
// compiler vectorises across the nodes of the row.
#define FLUIDS_SRC_PTRS                                                                                         \
  const double *__restrict s0 = src[0], *__restrict s1 = src[1], *__restrict s2 = src[2], *__restrict s3 = src[3], \
                            *__restrict s4 = src[4], *__restrict s5 = src[5], *__restrict s6 = src[6],           \
                            *__restrict s7 = src[7], *__restrict s8 = src[8], *__restrict s9 = src[9],           \
                            *__restrict s10 = src[10], *__restrict s11 = src[11], *__restrict s12 = src[12],     \
                            *__restrict s13 = src[13], *__restrict s14 = src[14], *__restrict s15 = src[15],     \
                            *__restrict s16 = src[16], *__restrict s17 = src[17], *__restrict s18 = src[18];
#define FLUIDS_LOAD_NODE                                                                                       \
  const double fv[Q] = {s0[i],  s1[i],  s2[i],  s3[i],  s4[i],  s5[i],  s6[i],  s7[i],  s8[i], s9[i],           \
                        s10[i], s11[i], s12[i], s13[i], s14[i], s15[i], s16[i], s17[i], s18[i]};

// Density and momentum of one component's pulled row.
template <int... P>
void moments_row(PairList<P...>, const double *const *src, int n, double *__restrict rho, double *__restrict jx,
                 double *__restrict jy, double *__restrict jz) {
  FLUIDS_SRC_PTRS
#pragma omp simd
  for (int i = 0; i < n; i++) {
    FLUIDS_LOAD_NODE
    rho[i] = fv[0] + ((fv[P] + fv[P + 1]) + ...);
    jx[i] = ((kC[P][0] * (fv[P] - fv[P + 1])) + ...);
    jy[i] = ((kC[P][1] * (fv[P] - fv[P + 1])) + ...);
    jz[i] = ((kC[P][2] * (fv[P] - fv[P + 1])) + ...);
  }
}

// S = sum_i w_i psi(x + c_i) c_i along a row; psi points at the row's first node.
template <int... P>
void psi_gradient_row(PairList<P...>, const double *psi, const std::ptrdiff_t *off, int n, double *__restrict sx,
                      double *__restrict sy, double *__restrict sz) {
  const double *__restrict p0 = psi;
  const double *pv[Q];
  for (int q = 0; q < Q; q++) pv[q] = psi + off[q];
  const double *__restrict p1 = pv[1], *__restrict p2 = pv[2], *__restrict p3 = pv[3], *__restrict p4 = pv[4],
                             *__restrict p5 = pv[5], *__restrict p6 = pv[6], *__restrict p7 = pv[7],
                             *__restrict p8 = pv[8], *__restrict p9 = pv[9], *__restrict p10 = pv[10],
                             *__restrict p11 = pv[11], *__restrict p12 = pv[12], *__restrict p13 = pv[13],
                             *__restrict p14 = pv[14], *__restrict p15 = pv[15], *__restrict p16 = pv[16],
                             *__restrict p17 = pv[17], *__restrict p18 = pv[18];
  (void)p0;
#pragma omp simd
  for (int i = 0; i < n; i++) {
    const double v[Q] = {0.0,    p1[i],  p2[i],  p3[i],  p4[i],  p5[i],  p6[i],  p7[i],  p8[i], p9[i],
                         p10[i], p11[i], p12[i], p13[i], p14[i], p15[i], p16[i], p17[i], p18[i]};
    sx[i] = ((kW[P] * kC[P][0] * (v[P] - v[P + 1])) + ...);
    sy[i] = ((kW[P] * kC[P][1] * (v[P] - v[P + 1])) + ...);
    sz[i] = ((kW[P] * kC[P][2] * (v[P] - v[P + 1])) + ...);
  }
}

// The TRT (and BGK: wm = wp) update of one row of one component around given moments:
// the same trt_pair as the single-component row kernel, with rho, u and F read per node.
// The node body repeats trt_row's (stream_collide.cpp) instead of sharing a function with
// it: as one shared always-inline function the single-component kernel ran at 20 instead
// of 33 MLUPS (128^3, measured 2026-12-20).
template <int... P>
void trt_row_given(PairList<P...>, const double *const *src, double *const *dst, int n, double wp, double wm,
                   const double *__restrict rho_, const double *__restrict ux_, const double *__restrict uy_,
                   const double *__restrict uz_, const double *__restrict fx_, const double *__restrict fy_,
                   const double *__restrict fz_) {
  const double sp = 1.0 - 0.5 * wp, sm = 1.0 - 0.5 * wm;
  // Not restrict: streamed in place (lattice.h) direction q's destination is direction
  // opp(q)'s source row (the pair's two values swap slots). A node reads its pair before it
  // writes it, and no other node touches those slots, so the loop is still free of
  // dependences across nodes, which omp simd tells the compiler.
  const double *s0 = src[0], *s1 = src[1], *s2 = src[2], *s3 = src[3], *s4 = src[4], *s5 = src[5], *s6 = src[6],
               *s7 = src[7], *s8 = src[8], *s9 = src[9], *s10 = src[10], *s11 = src[11], *s12 = src[12],
               *s13 = src[13], *s14 = src[14], *s15 = src[15], *s16 = src[16], *s17 = src[17], *s18 = src[18];
  double *d0 = dst[0], *d1 = dst[1], *d2 = dst[2], *d3 = dst[3], *d4 = dst[4], *d5 = dst[5], *d6 = dst[6],
         *d7 = dst[7], *d8 = dst[8], *d9 = dst[9], *d10 = dst[10], *d11 = dst[11], *d12 = dst[12], *d13 = dst[13],
         *d14 = dst[14], *d15 = dst[15], *d16 = dst[16], *d17 = dst[17], *d18 = dst[18];
#pragma omp simd
  for (int i = 0; i < n; i++) {
    FLUIDS_LOAD_NODE
    const double rho = rho_[i], ux = ux_[i], uy = uy_[i], uz = uz_[i], Fx = fx_[i], Fy = fy_[i], Fz = fz_[i];
    const double usq = ux * ux + uy * uy + uz * uz;
    const double uF = ux * Fx + uy * Fy + uz * Fz;
    double eq_sum = 0.0, src_sum = 0.0;
    double out[Q];
    (trt_pair<true>(P, rho, ux, uy, uz, usq, Fx, Fy, Fz, uF, wp, wm, sp, sm, fv[P], fv[P + 1], out[P], out[P + 1],
                    eq_sum, src_sum),
     ...);
    d0[i] = fv[0] + wp * ((rho - eq_sum) - fv[0]) - sp * src_sum;
    d1[i] = out[1]; d2[i] = out[2]; d3[i] = out[3]; d4[i] = out[4]; d5[i] = out[5]; d6[i] = out[6];
    d7[i] = out[7]; d8[i] = out[8]; d9[i] = out[9]; d10[i] = out[10]; d11[i] = out[11]; d12[i] = out[12];
    d13[i] = out[13]; d14[i] = out[14]; d15[i] = out[15]; d16[i] = out[16]; d17[i] = out[17]; d18[i] = out[18];
  }
}
#undef FLUIDS_SRC_PTRS
#undef FLUIDS_LOAD_NODE


// The rate at which a component's momentum relaxes towards rho_c u under operator Op: the
// weight that makes the common velocity conserve the total momentum (shan_chen.h). BGK
// relaxes it with omega, TRT with its odd rate; the regularized operator rebuilds the
// first-order part from the force alone, as if the rate were 1.
template <class Op> double momentum_rate(const CollisionParams &p) { return p.omega; }
template <> double momentum_rate<Trt>(const CollisionParams &p) { return p.omega_minus; }
template <> double momentum_rate<Regularized>(const CollisionParams &) { return 1.0; }

template <class Op> struct ComponentRowCollide {
  static void run(const double *const *src, double *const *dst, int n, const CollisionParams &p, const double *rho,
                  const double *ux, const double *uy, const double *uz, const double *fx, const double *fy,
                  const double *fz) {
    trt_row_given(Pairs{}, src, dst, n, p.omega, std::is_same<Op, Bgk>::value ? p.omega : p.omega_minus, rho, ux,
                  uy, uz, fx, fy, fz);
  }
};
template <> struct ComponentRowCollide<Regularized> {
  static void run(const double *const *src, double *const *dst, int n, const CollisionParams &p, const double *rho,
                  const double *ux, const double *uy, const double *uz, const double *fx, const double *fy,
                  const double *fz) {
    for (int i = 0; i < n; i++) {
      double f[Q];
      for (int q = 0; q < Q; q++) f[q] = src[q][i];
      const double u[3] = {ux[i], uy[i], uz[i]}, F[3] = {fx[i], fy[i], fz[i]};
      Regularized::collide(f, rho[i], u, F, p);
      for (int q = 0; q < Q; q++) dst[q][i] = f[q];
    }
  }
};

}  // namespace

template <class Op>
void stream_collide_components(Lattice &lat, const std::vector<CollisionParams> &params, const ShanChen &sc,
                               const ComponentFields &fields, ComponentFields *ahead, bool wrap_x) {
  const int nx = lat.nx(), nc = lat.components();
  std::ptrdiff_t off[Q];
  for (int q = 0; q < Q; q++) off[q] = lat.offset(q);
  static thread_local ComponentRows w;
  w.size(nx, nc);
  const double ax = params[0].accel[0], ay = params[0].accel[1], az = params[0].accel[2];
  for (int k = 0; k < lat.nz(); k++)
    for (int j = 0; j < lat.ny(); j++) {
      const std::size_t base = lat.index(0, j, k);
      // 1. each component's pulled moments. This light loop is also the populations' one read
      // from memory, at the bus's rate; the collisions below then find them in L2. Taking
      // rho_c and j_c from the look-ahead instead, without this pass, made the collisions read
      // from memory and cost as much as this pass and they had together (docs/validation.md,
      // "Two components, where the time goes").
      for (int c = 0; c < nc; c++) {
        const double *src[Q];
        for (int q = 0; q < Q; q++) src[q] = lat.f(q, c) + base - off[q];
        moments_row(Pairs{}, src, nx, &w.rho[c * nx], &w.jx[c * nx], &w.jy[c * nx], &w.jz[c * nx]);
      }
      // 2. forces: F_c = -psi_c sum_b G_cb S_b + rho_c a, S_b = sum_i w_i psi_b(x + c_i) c_i
      for (int c = 0; c < nc; c++) {
        double *fx = &w.fx[c * nx], *fy = &w.fy[c * nx], *fz = &w.fz[c * nx];
        const double *rho = &w.rho[c * nx];
        for (int i = 0; i < nx; i++) {
          fx[i] = rho[i] * ax;
          fy[i] = rho[i] * ay;
          fz[i] = rho[i] * az;
        }
      }
      for (int b = 0; b < nc; b++) {
        bool used = false;
        for (int c = 0; c < nc; c++) used = used || sc.g(c, b) != 0.0;
        if (!used) continue;
        double *__restrict Sx = w.sx.data(), *__restrict Sy = w.sy.data(), *__restrict Sz = w.sz.data();
        psi_gradient_row(Pairs{}, fields.psi[b].data() + base, off, nx, Sx, Sy, Sz);
        for (int c = 0; c < nc; c++) {
          const double g = sc.g(c, b);
          if (g == 0.0) continue;
          const double *__restrict psi_c = fields.psi[c].data() + base;
          double *__restrict fx = &w.fx[c * nx], *__restrict fy = &w.fy[c * nx], *__restrict fz = &w.fz[c * nx];
#pragma omp simd
          for (int i = 0; i < nx; i++) {
            const double a = -g * psi_c[i];
            fx[i] += a * Sx[i];
            fy[i] += a * Sy[i];
            fz[i] += a * Sz[i];
          }
        }
      }
      // 3. the common velocity, weighted by the momentum relaxation rates (conserving)
      double *__restrict ux = w.ux.data(), *__restrict uy = w.uy.data(), *__restrict uz = w.uz.data(),
                         *__restrict ws = w.wsum.data();
      for (int i = 0; i < nx; i++) ux[i] = uy[i] = uz[i] = ws[i] = 0.0;
      for (int c = 0; c < nc; c++) {
        const double om = momentum_rate<Op>(params[c]);
        const double *rho = &w.rho[c * nx], *jx = &w.jx[c * nx], *jy = &w.jy[c * nx], *jz = &w.jz[c * nx];
        const double *fx = &w.fx[c * nx], *fy = &w.fy[c * nx], *fz = &w.fz[c * nx];
#pragma omp simd
        for (int i = 0; i < nx; i++) {
          ux[i] += om * (jx[i] + 0.5 * fx[i]);
          uy[i] += om * (jy[i] + 0.5 * fy[i]);
          uz[i] += om * (jz[i] + 0.5 * fz[i]);
          ws[i] += om * rho[i];
        }
      }
      const std::uint8_t *solid = lat.solid.data() + base;
#pragma omp simd
      for (int i = 0; i < nx; i++) {
        // solid nodes pull meaningless values (their output is zeroed below): keep them
        // finite; the division is done for all, so that the loop vectorises
        const double inv = 1.0 / ws[i];
        const double scale = solid[i] || !(ws[i] > 0.0) ? 0.0 : inv;
        ux[i] *= scale;
        uy[i] *= scale;
        uz[i] *= scale;
      }
      // 4. each component's collision
      for (int c = 0; c < nc; c++) {
        const double *src[Q];
        double *dst[Q];
        for (int q = 0; q < Q; q++) {
          src[q] = lat.f(q, c) + base - off[q];
          dst[q] = lat.f_next(q, c) + base;
        }
        ComponentRowCollide<Op>::run(src, dst, nx, params[c], &w.rho[c * nx], ux, uy, uz, &w.fx[c * nx],
                                     &w.fy[c * nx], &w.fz[c * nx]);
        for (int i = 0; i < nx; i++)
          if (solid[i])
            for (int q = 0; q < Q; q++) dst[q][i] = 0.0;
      }
      // 5. look-ahead (shan_chen.h)
      if (!ahead) continue;
      if (wrap_x)
        // one rank along a periodic x: the halo exchange will copy each end of this row into
        // the other end's halo; copied now already, so that the look-ahead pulls whole rows
        for (int c = 0; c < nc; c++)
          for (int q = 0; q < Q; q++) {
            double *f = lat.f_next(q, c) + base;
            if (kC[q][0] == 1) f[-1] = f[nx - 1];
            if (kC[q][0] == -1) f[nx] = f[0];
          }
      // rows j-2, j-1 and j of this plane are written: row j-1 of the planes above, here
      // and below has its share of this plane (in L1 still); the plane below's row is then
      // complete. Only inner rows and planes: the step pulls the others itself.
      if (j < 2) continue;
      const int begin = wrap_x ? 0 : 1, end = wrap_x ? nx : nx - 1;
      for (int c = 0; c < nc; c++) {
        const double *f[Q], *src[Q];
        for (int q = 0; q < Q; q++) f[q] = lat.f_next(q, c);
        double *acc = ahead->rho[c].data();
        if (k + 1 <= lat.nz() - 2) {  // the plane above: its first share
          const std::size_t row = lat.index(0, j - 1, k + 1);
          row_sources(f, off, row, src);
          double *__restrict r = acc + row;
#pragma omp simd
          for (int i = begin; i < end; i++) r[i] = plane_share(FromBelow{}, src, i);
        }
        if (k >= 1 && k <= lat.nz() - 2) {  // this plane: its own share
          const std::size_t row = lat.index(0, j - 1, k);
          row_sources(f, off, row, src);
          double *__restrict r = acc + row;
#pragma omp simd
          for (int i = begin; i < end; i++) r[i] += plane_share(FromOwnPlane{}, src, i);
        }
        if (k >= 2) {  // the plane below: its last share, then its psi
          const std::size_t row = lat.index(0, j - 1, k - 1);
          row_sources(f, off, row, src);
          double *__restrict r = acc + row;
#pragma omp simd
          for (int i = begin; i < end; i++) r[i] += plane_share(FromAbove{}, src, i);
          sc.psi_row(r + begin, end - begin, ahead->psi[c].data() + row + begin);
        }
      }
    }
}

template void stream_collide_components<Bgk>(Lattice &, const std::vector<CollisionParams> &, const ShanChen &,
                                             const ComponentFields &, ComponentFields *, bool);
template void stream_collide_components<Trt>(Lattice &, const std::vector<CollisionParams> &, const ShanChen &,
                                             const ComponentFields &, ComponentFields *, bool);
template void stream_collide_components<Regularized>(Lattice &, const std::vector<CollisionParams> &,
                                                     const ShanChen &, const ComponentFields &,
                                                     ComponentFields *, bool);

}  // namespace fluids::lb
