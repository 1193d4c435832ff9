/* Surface tension of the SPH liquid's free surface as a continuum surface force (CSF;
   Brackbill, Kothe & Zemach 1992; for free surfaces in SPH after Breinlinger, Polfer,
   Hashibon & Kraft 2013), docs/theory.md "Surface tension: continuum surface force".

   Per liquid particle a, with V_b = m_b/rho_b and the sum form's own kernel gradient,
       g_a = sum_b V_b (1/2) (F(h_a)/Omega_a + F(h_b)/Omega_b) x_ab     (F = W'(r)/r)
   is the gradient of the liquid's colour (1 in the liquid and in boundary particles, 0 in
   the void): zero in a full kernel, pointing into the liquid near a free surface. On the
   liquid side of the surface it integrates to one half across the interface (a symmetric
   kernel's half), so the force
       F_a = 2 sigma kappa_a V_a g_a
   carries sigma kappa across the interface; and since the sum form's pressure force of a
   uniform pressure P is exactly -2 P V_a g_a, a drop at P = sigma kappa is at rest particle
   by particle whatever the kernel's deficiency near the surface.
   n_a = -g_a/|g_a| is the outward normal where |g_a| h_a > normal_threshold (else none);
   kappa_a = div n, from the neighbours b with a normal, by the moment-corrected gradient
   restricted to the tangent plane of n_a (the normals vary along the surface, and the shell
   of particles with normals is too thin for a 3D moment matrix):
       G = M L^-1 on the tangent plane,  M = sum w (n_a - n_b) x_ab^T,  L = sum w x_ab x_ab^T,
   w = -V_b F >= 0, kappa = trace G; exact for a linear normal field on any neighbourhood.
   The particle sits a depth delta_a inside the interface, where the parallel surface is more
   curved; the interface's curvature is kappa/(1 + delta kappa/2) (a sphere's, exactly), with
   delta from the particle's Shepard sum c_a = sum_b V_b W_ab (self included) through the
   kernel's continuum profile across a flat surface, c(delta) = 1/2 + int_0^delta W_1D(z) dz
   (CsfProfile).
   Wetting (Breinlinger et al. 2013, their contact-angle condition): a particle whose kernel
   reaches boundary particles has the wall's normal n_w = -g_w/|g_w| (g_w: g's share from
   the boundary particles, pointing into the wall); its normal is replaced by the one the
   contact angle theta (measured through the liquid) prescribes,
       n = n_w cos theta + t sin theta,
   t the unit projection of its own normal onto the wall's plane (away from the liquid, along
   the wall). The curvature of the particles there then bends the free surface towards
   theta. */
#ifndef FLUIDS_CORE_SPH_CSF_H
#define FLUIDS_CORE_SPH_CSF_H

#include <cmath>

namespace fluids::sph {

// The colour c of a point at depth delta below a flat free surface of a continuous liquid,
// against delta/h: c = 1/2 at the interface, 1 at one support deep. depth(c) inverts it (0 below
// c = 1/2, the support above its last entry).
struct CsfProfile {
  static constexpr int n = 96;
  double support = 2.0;  // in units of h
  double c[n + 1] = {};  // c at delta/h = support k/n
  template <class Kernel> void build() {
    support = Kernel::support;
    // W_1D(z) = int_0^inf W(sqrt(z^2 + s^2)) 2 pi s ds, h = 1, by Simpson's rule
    auto w1d = [](double z) {
      const double smax = std::sqrt(std::fmax(Kernel::support * Kernel::support - z * z, 0.0));
      const int m = 400;
      double sum = 0.0;
      for (int k = 0; k <= m; k++) {
        const double s = smax * k / m;
        const double wk = (k == 0 || k == m) ? 1.0 : (k % 2 ? 4.0 : 2.0);
        sum += wk * Kernel::w(std::sqrt(z * z + s * s), 1.0) * 2.0 * M_PI * s;
      }
      return sum * smax / (3.0 * m);
    };
    const double dz = support / n;
    c[0] = 0.5;
    for (int k = 0; k < n; k++)  // Simpson's rule on each interval
      c[k + 1] = c[k] + dz / 6.0 * (w1d(k * dz) + 4.0 * w1d((k + 0.5) * dz) + w1d((k + 1) * dz));
  }
  // depth in units of h for a colour value
  double depth(double colour) const {
    if (!(colour > c[0])) return 0.0;
    if (colour >= c[n]) return support;
    int lo = 0, hi = n;
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      (c[mid] <= colour ? lo : hi) = mid;
    }
    return support / n * (lo + (colour - c[lo]) / (c[hi] - c[lo]));
  }
};

struct Csf {
  double sigma = 0.0;
  bool wetting = false;  // impose the contact angle at boundary particles
  double cos_theta = 0.0, sin_theta = 1.0;
  // |g| h below which a particle has no normal (Morris 2000's 0.01/h for the colour gradient)
  static constexpr double normal_threshold = 0.01;
  // |g_w| h above which a particle lies on the wall (the first layer of liquid: on the simple
  // cubic lattice |g_w| h = 0.64 there, 0.19 one layer up, 0.03 two up)
  static constexpr double contact_threshold = 0.3;
  // the tangential share of a wall particle's own normal below which it lies under a free
  // surface parallel to the wall rather than at the triple line: sin(15 deg), an actual
  // angle of 30 degrees (docs/theory.md, "Contact angle")
  static constexpr double film_tilt = 0.2588;
  CsfProfile profile;
  // The normal n (unit, outward) of a particle whose kernel reaches boundary particles, with
  // g_w the boundary particles' share of its colour gradient: replaced by the contact angle's.
  void impose_contact_angle(double n[3], const double gw[3], double h) const {
    const double gwm = std::sqrt(gw[0] * gw[0] + gw[1] * gw[1] + gw[2] * gw[2]);
    if (gwm * h <= contact_threshold) return;
    const double nw[3] = {-gw[0] / gwm, -gw[1] / gwm, -gw[2] / gwm};
    const double nn = n[0] * nw[0] + n[1] * nw[1] + n[2] * nw[2];
    double t[3] = {n[0] - nn * nw[0], n[1] - nn * nw[1], n[2] - nn * nw[2]};
    const double tm = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    // the free surface parallel to the wall (a film, or liquid above a spreading foot): no
    // triple line here. At the triple line of an actual angle theta' the particle's own
    // normal leans theta'/2 off the wall's (its kernel misses the gas wedge of pi - theta',
    // whose bisector that is), so tm = sin(theta'/2); below film_tilt the liquid is a film.
    if (tm < film_tilt) return;
    for (int k = 0; k < 3; k++) n[k] = nw[k] * cos_theta + t[k] / tm * sin_theta;
  }
  // the interface's curvature from the particle's normal divergence kappa at depth delta
  static double interface_curvature(double kappa, double delta) {
    return kappa / std::fmax(1.0 + 0.5 * delta * kappa, 0.25);
  }
  // the tangential trace of M L^-1 at a normal n (M full 3x3 row-major, L symmetric as
  // xx yy zz xy xz yz); 0 where the tangent plane's moment is singular (a lone particle)
  static double tangential_divergence(const double n[3], const double M[9], const double L[6]) {
    // a tangent basis t1, t2 of n
    double e[3] = {1.0, 0.0, 0.0};
    if (std::fabs(n[0]) > 0.9) e[0] = 0.0, e[1] = 1.0;
    double t1[3] = {n[1] * e[2] - n[2] * e[1], n[2] * e[0] - n[0] * e[2], n[0] * e[1] - n[1] * e[0]};
    const double l1 = 1.0 / std::sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    for (double &v : t1) v *= l1;
    const double t2[3] = {n[1] * t1[2] - n[2] * t1[1], n[2] * t1[0] - n[0] * t1[2], n[0] * t1[1] - n[1] * t1[0]};
    const double *t[2] = {t1, t2};
    const double Ls[9] = {L[0], L[3], L[4], L[3], L[1], L[5], L[4], L[5], L[2]};
    double m2[2][2], l2[2][2];
    for (int p = 0; p < 2; p++)
      for (int q = 0; q < 2; q++) {
        double sm = 0.0, sl = 0.0;
        for (int i = 0; i < 3; i++)
          for (int j = 0; j < 3; j++) {
            sm += t[p][i] * M[3 * i + j] * t[q][j];
            sl += t[p][i] * Ls[3 * i + j] * t[q][j];
          }
        m2[p][q] = sm;
        l2[p][q] = sl;
      }
    const double det = l2[0][0] * l2[1][1] - l2[0][1] * l2[1][0];
    // L ~ I x (tangential share) in a full kernel; a few neighbours on a line leave it singular
    if (!(det > 1e-3 * (l2[0][0] * l2[0][0] + l2[1][1] * l2[1][1]) && det > 0.0)) return 0.0;
    // trace(m2 l2^-1)
    return (m2[0][0] * l2[1][1] - m2[0][1] * l2[1][0] - m2[1][0] * l2[0][1] + m2[1][1] * l2[0][0]) / det;
  }
};

}  // namespace fluids::sph

#endif
