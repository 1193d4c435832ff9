/* The pressure-difference form of the SPH pressure gradient with kernel-gradient
   correction (Randles & Libersky 1996; Bonet & Lok 1999):

     grad P_a = M_a^-1 sum_b V_b (P_b - P_a) grad_a W_ab,
     M_a      = sum_b V_b (x_b - x_a) (x) grad_a W_ab,

   exact for a linear pressure field on any particle arrangement. The symmetric sum form
   sum_b m_b (P_a + P_b)/(rho_a rho_b) grad W equals this one plus 2 P_a sum_b V_b grad W
   (the particle's own pressure times the zeroth-moment error of its neighbours): a force
   toward a regular arrangement whose stiffness grows with the absolute pressure. Under
   the hydrostatic pressure of a deep column that stiffness holds back buoyancy-driven
   flows of small drive (docs/theory.md, "Pressure gradient"); this form has none.
   With grad_a W_ab = F (x_a - x_b) (F = W'(r)/r < 0), the pair terms are
   M += -V_b F x_ab x_ab^T and g += V_b (P_b - P_a) F x_ab. */
#ifndef FLUIDS_CORE_SPH_PRESSURE_GRADIENT_H
#define FLUIDS_CORE_SPH_PRESSURE_GRADIENT_H

namespace fluids::sph {

// The symmetric moment matrix M_a, summed over a's neighbours.
struct Moment {
  double xx = 0.0, yy = 0.0, zz = 0.0, xy = 0.0, xz = 0.0, yz = 0.0;

  // One neighbour: w = -V_b F >= 0, (dx, dy, dz) = x_a - x_b.
  void add(double w, double dx, double dy, double dz) {
    xx += w * dx * dx;
    yy += w * dy * dy;
    zz += w * dz * dz;
    xy += w * dx * dy;
    xz += w * dx * dz;
    yz += w * dy * dz;
  }

  // g <- M^-1 g when M is well conditioned (det M > min_det; M = I in a full kernel on a
  // regular lattice, det ~ 1), else g is left as the uncorrected sum. Returns whether it
  // corrected.
  bool solve(double g[3], double min_det = 0.05) const {
    const double c00 = yy * zz - yz * yz, c01 = xz * yz - xy * zz, c02 = xy * yz - yy * xz;
    const double c11 = xx * zz - xz * xz, c12 = xy * xz - xx * yz, c22 = xx * yy - xy * xy;
    const double det = xx * c00 + xy * c01 + xz * c02;
    if (!(det > min_det)) return false;
    const double inv = 1.0 / det;
    const double gx = (c00 * g[0] + c01 * g[1] + c02 * g[2]) * inv;
    const double gy = (c01 * g[0] + c11 * g[1] + c12 * g[2]) * inv;
    const double gz = (c02 * g[0] + c12 * g[1] + c22 * g[2]) * inv;
    g[0] = gx;
    g[1] = gy;
    g[2] = gz;
    return true;
  }
};

// Share of the difference form in a particle's pressure force, from how full its kernel
// is (fill: the neighbours' volume-weighted kernel sum, 1 in the bulk; 1.004 on a simple
// cubic lattice at h = 1.5 dx with the Wendland kernel, 0.985 one layer under a free
// surface, 0.72 at it). The corrected difference form needs a full kernel: where the
// kernel is cut by a free surface M is far from isotropic, the correction amplifies noise
// and the particles there run unstable, and without the correction the gradient is low by
// the missing share (a surface wave 2% slow). The sum form is right at a free surface
// (it acts as if P = 0 beyond it), so the free-surface layers keep it and the share ramps
// from 0 at fill 0.97 to 1 at a full kernel.
inline double difference_share(double fill) {
  constexpr double from = 0.97, full = 1.0;
  const double w = (fill - from) / (full - from);
  return w < 0.0 ? 0.0 : (w > 1.0 ? 1.0 : w);
}

}  // namespace fluids::sph

#endif
