/* SPH smoothing kernels in 3D, support radius 2h (q = r/h <= 2).

   Each kernel provides, for a pair distance r and inverse smoothing length 1/h:
     w(r, hinv)            the kernel value W
     grad_factor(r, hinv)  F with grad_a W_ab = F * (x_a - x_b)  (F = W'(r)/r)
     dw_dh(r, hinv)        dW/dh at fixed r, for the variable-h correction Omega
   and, for the pair loops, the same two split into a per-atom factor and a function of
   q = r/h alone (grad_factor = grad_scale(hinv) grad_shape(q), dw_dh = dh_scale(hinv)
   dh_shape(q)), so that a pair pays only for the function of q.
   Kernels are plain structs with static inline functions so that the pair loops,
   templated on the kernel, inline them: no virtual call per pair. */
#ifndef FLUIDS_CORE_SPH_KERNELS_H
#define FLUIDS_CORE_SPH_KERNELS_H

#include <cmath>

namespace fluids::sph {

constexpr double kPi = 3.14159265358979323846;

// Wendland C2 (Wendland 1995; Dehnen & Aly 2012 normalisation for support 2h):
// W = 21/(256 pi h^3) (2 - q)^4 (1 + 2q).
// Arguments are r and 1/h: the pair loops keep 1/h per atom, so no division per pair.
struct WendlandC2 {
  static constexpr const char *name = "wendland";
  static constexpr double support = 2.0;  // in units of h
  static constexpr double norm = 21.0 / (256.0 * kPi);
  static inline double w(double r, double hinv) {
    const double q = r * hinv;
    double t = 2.0 - q;
    t = t > 0.0 ? t : 0.0;  // branch-free cut at the support (kernel_values vectorises)
    return norm * hinv * hinv * hinv * t * t * t * t * (1.0 + 2.0 * q);
  }
  // dW/dr = -10 norm/h^4 q (2-q)^3, so W'(r)/r = -10 norm/h^5 (2-q)^3.
  static inline double grad_factor(double r, double hinv) {
    double t = 2.0 - r * hinv;
    t = t > 0.0 ? t : 0.0;  // branch-free cut at the support
    const double h2 = hinv * hinv;
    return -10.0 * norm * h2 * h2 * hinv * t * t * t;
  }
  // dW/dh = -(3 W + q dW/dq)/h = -norm/h^4 (2-q)^3 [3 (2-q)(1+2q) - 10 q^2].
  static inline double dw_dh(double r, double hinv) {
    const double q = r * hinv;
    if (q >= 2.0) return 0.0;
    const double t = 2.0 - q;
    const double h2 = hinv * hinv;
    return -norm * h2 * h2 * t * t * t * (3.0 * t * (1.0 + 2.0 * q) - 10.0 * q * q);
  }
  // grad_factor and dw_dh together, branch-free (t = max(2 - q, 0)), for the
  // density-rate loop which needs both for every pair.
  static inline void grad_and_dh(double r, double hinv, double &grad, double &dh) {
    const double q = r * hinv;
    double t = 2.0 - q;
    t = t > 0.0 ? t : 0.0;
    const double h4 = hinv * hinv * hinv * hinv;
    const double t3n = norm * h4 * t * t * t;
    grad = -10.0 * t3n * hinv;
    dh = -t3n * (3.0 * t * (1.0 + 2.0 * q) - 10.0 * q * q);
  }
  static inline double grad_scale(double hinv) { return -10.0 * norm * hinv * hinv * hinv * hinv * hinv; }
  static inline double dh_scale(double hinv) { return -norm * hinv * hinv * hinv * hinv; }
  // grad_factor / grad_scale = (2-q)^3; dw_dh / dh_scale = (2-q)^3 (3 (2-q)(1+2q) - 10 q^2),
  // the bracket expanded to 6 + 9q - 16q^2; both 0 beyond the support (t = 0), branch-free
  // (qinv = 1/q: the cubic spline's gradient needs it; here unused, so never computed)
  static inline double grad_shape(double q, double) {
    double t = 2.0 - q;
    t = t > 0.0 ? t : 0.0;
    return t * t * t;
  }
  static inline void grad_and_dh_shapes(double q, double, double &grad, double &dh) {
    double t = 2.0 - q;
    t = t > 0.0 ? t : 0.0;
    grad = t * t * t;
    dh = grad * ((-16.0 * q + 9.0) * q + 6.0);
  }
};

// Cubic B-spline M4 (Monaghan & Lattanzio 1985), sigma = 1/(pi h^3):
// W = sigma (1 - 3/2 q^2 + 3/4 q^3) for q < 1, sigma/4 (2 - q)^3 for 1 <= q < 2.
struct CubicSpline {
  static constexpr const char *name = "cubicspline";
  static constexpr double support = 2.0;
  static constexpr double norm = 1.0 / kPi;
  static inline double shape(double q) {
    if (q < 1.0) return 1.0 - 1.5 * q * q + 0.75 * q * q * q;
    if (q < 2.0) { const double t = 2.0 - q; return 0.25 * t * t * t; }
    return 0.0;
  }
  // (1/q) d shape/dq, finite at q = 0
  static inline double dshape_over_q(double q) {
    if (q < 1.0) return -3.0 + 2.25 * q;
    if (q < 2.0) { const double t = 2.0 - q; return -0.75 * t * t / q; }
    return 0.0;
  }
  static inline double w(double r, double hinv) { return norm * hinv * hinv * hinv * shape(r * hinv); }
  static inline double grad_factor(double r, double hinv) {
    const double h2 = hinv * hinv;
    return norm * h2 * h2 * hinv * dshape_over_q(r * hinv);
  }
  static inline double dw_dh(double r, double hinv) {
    const double q = r * hinv;
    const double h2 = hinv * hinv;
    return -norm * h2 * h2 * (3.0 * shape(q) + q * q * dshape_over_q(q));
  }
  static inline void grad_and_dh(double r, double hinv, double &grad, double &dh) {
    grad = grad_factor(r, hinv);
    dh = dw_dh(r, hinv);
  }
  static inline double grad_scale(double hinv) { return norm * hinv * hinv * hinv * hinv * hinv; }
  static inline double dh_scale(double hinv) { return -norm * hinv * hinv * hinv * hinv; }
  // Branch-free, both pieces and a select; 1/q given (h/r: the pair's one division, shared
  // by both atoms), and none in dh: q^2 (-3/4 (2-q)^2/q) = -3/4 q (2-q)^2.
  static inline double grad_shape(double q, double qinv) {
    double t = 2.0 - q;
    t = t > 0.0 ? t : 0.0;
    return q < 1.0 ? -3.0 + 2.25 * q : -0.75 * t * t * qinv;
  }
  static inline void grad_and_dh_shapes(double q, double qinv, double &grad, double &dh) {
    double t = 2.0 - q;
    t = t > 0.0 ? t : 0.0;
    const double t2 = t * t;
    const bool inner = q < 1.0;
    grad = inner ? -3.0 + 2.25 * q : -0.75 * t2 * qinv;
    // 3 shape + q^2 grad: 3 - 4.5 q^2 + 2.25 q^3 - 3 q^2 + 2.25 q^3 inside, 3/4 t^2 (t - q) out
    dh = inner ? 3.0 + q * q * (4.5 * q - 7.5) : 0.75 * t2 * (t - q);
  }
};

enum class KernelKind { Wendland, CubicSpline };

// W(|x_k - p|, h) for n points with coordinates x[k], y[k], z[k] about the point p, into
// w[k]: a run of one grain's coupling candidates. Unit-stride, and branch-free with a kernel
// whose w is (WendlandC2's), so that the compiler vectorises it.
template <class Kernel>
inline void kernel_values(int n, const double *__restrict x, const double *__restrict y, const double *__restrict z,
                          const double *p, double hinv, double *__restrict w) {
  const double px = p[0], py = p[1], pz = p[2];
  for (int k = 0; k < n; k++) {
    const double dx = x[k] - px, dy = y[k] - py, dz = z[k] - pz;
    w[k] = Kernel::w(std::sqrt(dx * dx + dy * dy + dz * dz), hinv);
  }
}

}  // namespace fluids::sph

#endif
