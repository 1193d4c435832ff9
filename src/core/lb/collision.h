/* Collision operators for D3Q19 with Guo et al. (2002) forcing, as small structs
   with one static function each, so that the fused stream-collide kernel is a
   template over the operator (no per-node virtual call or branch on the choice).

   All work in lattice units on one node: f[19] in (pre-collision, just streamed),
   out (post-collision). rho, u (with the half-force correction), F (force density)
   are computed by the kernel. */
#ifndef FLUIDS_CORE_LB_COLLISION_H
#define FLUIDS_CORE_LB_COLLISION_H

#include "core/lb/d3q19.h"

namespace fluids::lb {

struct CollisionParams {
  double omega = 1.0;        // 1/tau: sets nu = (tau - 1/2)/3
  double omega_minus = 1.0;  // TRT odd rate, from the magic parameter
  double accel[3] = {0, 0, 0};  // body acceleration; force density F = rho * accel
};

// Equilibrium, second order: w rho [1 + 3 c.u + 9/2 (c.u)^2 - 3/2 u.u].
inline double feq(int q, double rho, double cu, double usq) {
  return kW[q] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * usq);
}
// Guo source: w [3 (c - u) + 9 (c.u) c] . F
inline double guo(int q, double cu, double cF, double uF) {
  return kW[q] * (3.0 * (cF - uF) + 9.0 * cu * cF);
}

// Mass conservation to round-off: the weights 1/3, 1/18, 1/36 do not sum to exactly 1
// in floating point, which would make every collision lose ~1e-16 of the mass, in the
// same direction every step (measured: 7e-13 over 10^4 steps). So the rest population's
// equilibrium and source are what makes the sums exact: feq_0 = rho - sum_{q>0} feq_q,
// S_0 = -sum_{q>0} S_q.
struct Bgk {
  static constexpr const char *name = "bgk";
  static inline void collide(double *f, double rho, const double *u, const double *F, const CollisionParams &p) {
    const double usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    const double uF = u[0] * F[0] + u[1] * F[1] + u[2] * F[2];
    const double w = p.omega, sf = 1.0 - 0.5 * p.omega;
    double eq_sum = 0.0, src_sum = 0.0;
    #pragma GCC unroll 19
    for (int q = 1; q < Q; q++) {
      const double cu = kC[q][0] * u[0] + kC[q][1] * u[1] + kC[q][2] * u[2];
      const double cF = kC[q][0] * F[0] + kC[q][1] * F[1] + kC[q][2] * F[2];
      const double eq = feq(q, rho, cu, usq), src = guo(q, cu, cF, uF);
      eq_sum += eq;
      src_sum += src;
      f[q] += w * (eq - f[q]) + sf * src;
    }
    f[0] += w * ((rho - eq_sum) - f[0]) - sf * src_sum;
  }
};

// Two-relaxation-time (Ginzburg): even parts relax with omega (viscosity), odd parts
// with omega_minus; the Guo source is split the same way.
// One direction pair (q, qbar = q + 1) of the two-relaxation-time update with the Guo
// source split into even and odd parts: the one place where that update is written, used
// by Trt::collide (node by node: the unit tests' reference) and by the fused row kernels of
// stream_collide.cpp and shan_chen.cpp. eq_sum and src_sum gather the even parts, from
// which the rest population is closed (exact mass sums, see Bgk).
template <bool Forced>
__attribute__((always_inline)) inline void trt_pair(int q, double rho, double ux, double uy, double uz, double usq,
                                                    double Fx, double Fy, double Fz, double uF, double wp, double wm,
                                                    double sp, double sm, double fq, double fb, double &out_q,
                                                    double &out_b, double &eq_sum, double &src_sum) {
  const double cx = kC[q][0], cy = kC[q][1], cz = kC[q][2], w = kW[q];
  const double cu = cx * ux + cy * uy + cz * uz;
  const double eq_even = w * rho * (1.0 + 4.5 * cu * cu - 1.5 * usq);
  const double eq_odd = w * rho * 3.0 * cu;
  double s_even = 0.0, s_odd = 0.0;
  if (Forced) {
    const double cF = cx * Fx + cy * Fy + cz * Fz;
    s_even = w * (9.0 * cu * cF - 3.0 * uF);
    s_odd = w * 3.0 * cF;
  }
  const double fe = 0.5 * (fq + fb), fo = 0.5 * (fq - fb);
  const double de = -wp * (fe - eq_even) + sp * s_even;
  const double dodd = -wm * (fo - eq_odd) + sm * s_odd;
  out_q = fq + de + dodd;
  out_b = fb + de - dodd;
  eq_sum += 2.0 * eq_even;
  src_sum += 2.0 * s_even;
}

// Two-relaxation-time (Ginzburg): even parts relax with omega (viscosity), odd parts
// with omega_minus; the Guo source is split the same way.
struct Trt {
  static constexpr const char *name = "trt";
  static inline void collide(double *f, double rho, const double *u, const double *F, const CollisionParams &p) {
    const double usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    const double uF = u[0] * F[0] + u[1] * F[1] + u[2] * F[2];
    const double wp = p.omega, wm = p.omega_minus;
    const double sp = 1.0 - 0.5 * wp, sm = 1.0 - 0.5 * wm;
    double eq_sum = 0.0, src_sum = 0.0;  // even parts only: odd parts cancel in pairs
    #pragma GCC unroll 9
    for (int q = 1; q < Q; q += 2)
      trt_pair<true>(q, rho, u[0], u[1], u[2], usq, F[0], F[1], F[2], uF, wp, wm, sp, sm, f[q], f[q + 1], f[q],
                     f[q + 1], eq_sum, src_sum);
    f[0] += wp * ((rho - eq_sum) - f[0]) - sp * src_sum;  // see Bgk: exact mass sums
  }
};

// Regularized BGK (Latt & Chopard 2006): the non-equilibrium part is projected on the
// Hermite moments of order 1 and 2 before relaxation, which removes the ghost modes
// that make BGK unstable at low viscosity. The first-order part (-F/2 under Guo
// forcing) is kept so that momentum gains exactly F per step.
struct Regularized {
  static constexpr const char *name = "regularized";
  static inline void collide(double *f, double rho, const double *u, const double *F, const CollisionParams &p) {
    const double usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    const double uF = u[0] * F[0] + u[1] * F[1] + u[2] * F[2];
    double eq[Q];
    double pxx = 0, pyy = 0, pzz = 0, pxy = 0, pxz = 0, pyz = 0;
    double eq_sum = 0.0;
    #pragma GCC unroll 19
    for (int q = 1; q < Q; q++) {
      const double cu = kC[q][0] * u[0] + kC[q][1] * u[1] + kC[q][2] * u[2];
      eq[q] = feq(q, rho, cu, usq);
      eq_sum += eq[q];
    }
    eq[0] = rho - eq_sum;  // see Bgk: exact mass sums
    #pragma GCC unroll 19
    for (int q = 0; q < Q; q++) {
      const double ne = f[q] - eq[q];
      pxx += ne * kC[q][0] * kC[q][0];
      pyy += ne * kC[q][1] * kC[q][1];
      pzz += ne * kC[q][2] * kC[q][2];
      pxy += ne * kC[q][0] * kC[q][1];
      pxz += ne * kC[q][0] * kC[q][2];
      pyz += ne * kC[q][1] * kC[q][2];
    }
    const double tr = pxx + pyy + pzz;
    const double keep = 1.0 - p.omega, sf = 1.0 - 0.5 * p.omega;
    double neq_sum = 0.0, src_sum = 0.0;
    #pragma GCC unroll 19
    for (int q = 1; q < Q; q++) {
      const double cx = kC[q][0], cy = kC[q][1], cz = kC[q][2];
      const double cF = cx * F[0] + cy * F[1] + cz * F[2];
      const double cu = cx * u[0] + cy * u[1] + cz * u[2];
      const double cpc = cx * cx * pxx + cy * cy * pyy + cz * cz * pzz +
                         2.0 * (cx * cy * pxy + cx * cz * pxz + cy * cz * pyz);
      const double neq = kW[q] * (-1.5 * cF + 4.5 * cpc - 1.5 * tr);  // 3 c.(-F/2) = -1.5 c.F
      const double src = guo(q, cu, cF, uF);
      neq_sum += neq;
      src_sum += src;
      f[q] = eq[q] + keep * neq + sf * src;
    }
    f[0] = eq[0] - keep * neq_sum - sf * src_sum;
  }
};

enum class CollisionKind { Bgk, Trt, Regularized };

}  // namespace fluids::lb

#endif
