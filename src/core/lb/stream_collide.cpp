#include "core/lb/stream_collide.h"

#include <cstdint>

namespace fluids::lb {

std::vector<BoundaryLink> find_boundary_links(const Lattice &lat, const std::vector<double> *wall_velocity) {
  std::vector<BoundaryLink> links;
  for (int k = 0; k < lat.nz(); k++)
    for (int j = 0; j < lat.ny(); j++)
      for (int i = 0; i < lat.nx(); i++) {
        const std::size_t x = lat.index(i, j, k);
        if (lat.solid[x]) continue;
        #pragma GCC unroll 19
        for (int q = 1; q < Q; q++) {
          const std::size_t s = x + lat.offset(q);
          if (!lat.solid[s]) continue;
          double uc = 0.0;
          if (wall_velocity)
            for (int d = 0; d < 3; d++) uc += kC[q][d] * (*wall_velocity)[3 * s + d];
          links.push_back({x, s, q, uc});
        }
      }
  return links;
}

void bounce_back(Lattice &lat, const std::vector<BoundaryLink> &links) {
  // every component reflects on the same links, a moving wall's term with its own density
  for (int c = 0; c < lat.components(); c++)
    for (const BoundaryLink &l : links) {
      double value = lat.f(l.q, c)[l.src];
      if (l.uw_dot_c != 0.0) {
        double rho = 0.0;
        #pragma GCC unroll 19
        for (int q = 0; q < Q; q++) rho += lat.f(q, c)[l.src];
        value -= 6.0 * kW[l.q] * rho * l.uw_dot_c;
      }
      lat.f(kOpposite[l.q], c)[l.dst] = value;
    }
}

namespace {

// Row buffers for the kernels below: one x-row of moments, kept in L1.
struct RowWork {
  std::vector<double> rho, ux, uy, uz, fx, fy, fz;
  void size(int n) {
    if (static_cast<int>(rho.size()) >= n) return;
    for (auto *v : {&rho, &ux, &uy, &uz, &fx, &fy, &fz})
      v->assign(n, 0.0);
  }
};

// Moments of one pulled row: rho, u (half-force corrected), F = rho a.
template <bool Forced>
inline void row_moments(const double *const *src, int n, const CollisionParams &p, RowWork &w) {
  double *__restrict rho = w.rho.data(), *__restrict ux = w.ux.data(), *__restrict uy = w.uy.data(),
                     *__restrict uz = w.uz.data();
  for (int i = 0; i < n; i++) rho[i] = ux[i] = uy[i] = uz[i] = 0.0;
#pragma GCC unroll 19
  for (int q = 0; q < Q; q++) {
    const double *__restrict s = src[q];
    const double cx = kC[q][0], cy = kC[q][1], cz = kC[q][2];
#pragma omp simd
    for (int i = 0; i < n; i++) {
      const double v = s[i];
      rho[i] += v;
      ux[i] += cx * v;
      uy[i] += cy * v;
      uz[i] += cz * v;
    }
  }
  double *__restrict fx = w.fx.data(), *__restrict fy = w.fy.data(), *__restrict fz = w.fz.data();
  const double ax = p.accel[0], ay = p.accel[1], az = p.accel[2];
#pragma omp simd
  for (int i = 0; i < n; i++) {
    const double inv = 1.0 / rho[i];
    const double Fx = Forced ? rho[i] * ax : 0.0, Fy = Forced ? rho[i] * ay : 0.0, Fz = Forced ? rho[i] * az : 0.0;
    ux[i] = (ux[i] + 0.5 * Fx) * inv;
    uy[i] = (uy[i] + 0.5 * Fy) * inv;
    uz[i] = (uz[i] + 0.5 * Fz) * inv;
    fx[i] = Fx;
    fy[i] = Fy;
    fz[i] = Fz;
  }
}

// The row kernels apply the operators of collision.h to a whole row at once, loops over
// q outside and over nodes inside, so that the compiler vectorises across nodes. They
// compute exactly what Op::collide computes node by node (tests/unit checks that).
template <class Op, bool Forced> struct RowKernel;

// BGK and TRT share one fused row loop: BGK is TRT with omega_minus = omega. The loop
// body is written with fold expressions over the direction pairs, so that it is plain
// scalar code per node (no local arrays) which the compiler vectorises across nodes.
template <int... P> struct PairList {};
using Pairs = PairList<1, 3, 5, 7, 9, 11, 13, 15, 17>;  // q and q+1 = opposite(q)

template <bool Forced, int... P>
inline void trt_row(PairList<P...>, const double *const *src, double *const *dst, int n, double wp, double wm,
                    const double *accel) {
  const double sp = 1.0 - 0.5 * wp, sm = 1.0 - 0.5 * wm;
  const double ax = accel[0], ay = accel[1], az = accel[2];
  // Row pointers, not restrict: streamed in place (lattice.h) direction q's destination is
  // direction opp(q)'s source row. A node reads all 19 values before it writes any (every
  // output needs rho and j) and no other node touches its slots, so the loop has no
  // dependence across nodes, which omp simd tells the compiler.
  const double *s0 = src[0];
  double *d0 = dst[0];
#define FLUIDS_ROW_PTRS(q) const double *s##q = src[q]; double *d##q = dst[q];
  FLUIDS_ROW_PTRS(1) FLUIDS_ROW_PTRS(2) FLUIDS_ROW_PTRS(3) FLUIDS_ROW_PTRS(4) FLUIDS_ROW_PTRS(5)
  FLUIDS_ROW_PTRS(6) FLUIDS_ROW_PTRS(7) FLUIDS_ROW_PTRS(8) FLUIDS_ROW_PTRS(9) FLUIDS_ROW_PTRS(10)
  FLUIDS_ROW_PTRS(11) FLUIDS_ROW_PTRS(12) FLUIDS_ROW_PTRS(13) FLUIDS_ROW_PTRS(14) FLUIDS_ROW_PTRS(15)
  FLUIDS_ROW_PTRS(16) FLUIDS_ROW_PTRS(17) FLUIDS_ROW_PTRS(18)
#undef FLUIDS_ROW_PTRS
#pragma omp simd
  for (int i = 0; i < n; i++) {
    const double f0 = s0[i], f1 = s1[i], f2 = s2[i], f3 = s3[i], f4 = s4[i], f5 = s5[i], f6 = s6[i],
                 f7 = s7[i], f8 = s8[i], f9 = s9[i], f10 = s10[i], f11 = s11[i], f12 = s12[i], f13 = s13[i],
                 f14 = s14[i], f15 = s15[i], f16 = s16[i], f17 = s17[i], f18 = s18[i];
    const double fv[Q] = {f0, f1, f2, f3, f4, f5, f6, f7, f8, f9, f10, f11, f12, f13, f14, f15, f16, f17, f18};
    const double rho = f0 + ((fv[P] + fv[P + 1]) + ...);
    const double jx = ((kC[P][0] * (fv[P] - fv[P + 1])) + ...);
    const double jy = ((kC[P][1] * (fv[P] - fv[P + 1])) + ...);
    const double jz = ((kC[P][2] * (fv[P] - fv[P + 1])) + ...);
    const double Fx = Forced ? rho * ax : 0.0, Fy = Forced ? rho * ay : 0.0, Fz = Forced ? rho * az : 0.0;
    const double inv = 1.0 / rho;
    const double ux = (jx + 0.5 * Fx) * inv, uy = (jy + 0.5 * Fy) * inv, uz = (jz + 0.5 * Fz) * inv;
    const double usq = ux * ux + uy * uy + uz * uz;
    const double uF = ux * Fx + uy * Fy + uz * Fz;
    double eq_sum = 0.0, src_sum = 0.0;
    double out[Q];
    (trt_pair<Forced>(P, rho, ux, uy, uz, usq, Fx, Fy, Fz, uF, wp, wm, sp, sm, fv[P], fv[P + 1], out[P], out[P + 1],
                      eq_sum, src_sum),
     ...);
    d0[i] = f0 + wp * ((rho - eq_sum) - f0) - sp * src_sum;  // exact mass sums (collision.h)
    d1[i] = out[1]; d2[i] = out[2]; d3[i] = out[3]; d4[i] = out[4]; d5[i] = out[5]; d6[i] = out[6];
    d7[i] = out[7]; d8[i] = out[8]; d9[i] = out[9]; d10[i] = out[10]; d11[i] = out[11]; d12[i] = out[12];
    d13[i] = out[13]; d14[i] = out[14]; d15[i] = out[15]; d16[i] = out[16]; d17[i] = out[17]; d18[i] = out[18];
  }
}

template <bool Forced> struct RowKernel<Bgk, Forced> {
  static void run(const double *const *src, double *const *dst, int n, const CollisionParams &p, RowWork &) {
    trt_row<Forced>(Pairs{}, src, dst, n, p.omega, p.omega, p.accel);
  }
};

template <bool Forced> struct RowKernel<Trt, Forced> {
  static void run(const double *const *src, double *const *dst, int n, const CollisionParams &p, RowWork &) {
    trt_row<Forced>(Pairs{}, src, dst, n, p.omega, p.omega_minus, p.accel);
  }
};

// Regularized: no row form (it needs every population's non-equilibrium part before any
// output); node by node through Regularized::collide.
template <bool Forced> struct RowKernel<Regularized, Forced> {
  static void run(const double *const *src, double *const *dst, int n, const CollisionParams &p, RowWork &w) {
    row_moments<Forced>(src, n, p, w);
    for (int i = 0; i < n; i++) {
      double f[Q];
      for (int q = 0; q < Q; q++) f[q] = src[q][i];
      const double u[3] = {w.ux[i], w.uy[i], w.uz[i]}, F[3] = {w.fx[i], w.fy[i], w.fz[i]};
      Regularized::collide(f, w.rho[i], u, F, p);
      for (int q = 0; q < Q; q++) dst[q][i] = f[q];
    }
  }
};

}  // namespace

template <class Op, class Force> void stream_collide(Lattice &lat, const CollisionParams &p) {
  constexpr bool Forced = Force::kActive;
  const int nx = lat.nx();
  std::ptrdiff_t off[Q];
  for (int q = 0; q < Q; q++) off[q] = lat.offset(q);
  static thread_local RowWork work;
  work.size(nx);
  for (int k = 0; k < lat.nz(); k++)
    for (int j = 0; j < lat.ny(); j++) {
      const std::size_t base = lat.index(0, j, k);
      const std::uint8_t *solid = lat.solid.data() + base;
      const double *src[Q];
      double *dst[Q];
      for (int q = 0; q < Q; q++) {
        src[q] = lat.f(q) + base - off[q];  // pull: f_q(x) comes from x - c_q
        dst[q] = lat.f_next(q) + base;
      }
      RowKernel<Op, Forced>::run(src, dst, nx, p, work);
      // Solid nodes were collided too (branch-free rows, so that they vectorise); their
      // meaningless values are replaced by zeros here, before anything reads them.
      for (int i = 0; i < nx; i++)
        if (solid[i])
          for (int q = 0; q < Q; q++) dst[q][i] = 0.0;
    }
}

void node_moments(const Lattice &lat, std::size_t idx, const CollisionParams &p, double &rho, double *u) {
  rho = 0.0;
  double j[3] = {0, 0, 0};
  #pragma GCC unroll 19
  for (int q = 0; q < Q; q++) {
    const double fq = lat.f(q)[idx];
    rho += fq;
    for (int d = 0; d < 3; d++) j[d] += kC[q][d] * fq;
  }
  // Post-collision populations carry j + F (the force acted during collision); the
  // physical velocity at the node is the mean of before and after, j + F/2.
  for (int d = 0; d < 3; d++) u[d] = (j[d] - 0.5 * rho * p.accel[d]) / rho;
}

template void stream_collide<Bgk, NoForce>(Lattice &, const CollisionParams &);
template void stream_collide<Bgk, ConstantForce>(Lattice &, const CollisionParams &);
template void stream_collide<Trt, NoForce>(Lattice &, const CollisionParams &);
template void stream_collide<Trt, ConstantForce>(Lattice &, const CollisionParams &);
template void stream_collide<Regularized, NoForce>(Lattice &, const CollisionParams &);
template void stream_collide<Regularized, ConstantForce>(Lattice &, const CollisionParams &);

}  // namespace fluids::lb
