/* Pressure diffusion in the continuity equation, for the corrected difference form of the
   pressure gradient (pair_style sphdem diffusion DELTA; docs/theory.md, "Pressure diffusion").

   On a regular lattice the layer-alternating (odd-even) pressure mode P_a = (-1)^k is a null
   mode of every centred SPH gradient: the neighbours at +-s of a particle carry the same
   pressure, so the pressure force ignores it, and the continuity equation ignores the
   matching velocity mode. Continuity density lets the particles' densities drift away from
   their arrangement, and nothing pulls them back: the mode grows from the flow's noise until
   the arrangement is disordered enough to couple it to everything (the RTI past 60 ms). The
   symmetric sum form hides it behind its pull toward a regular arrangement; the difference
   form has none.

   The cure is the mass-flux correction of collocated finite volumes (Rhie & Chow 1983) in
   SPH form, i.e. delta-SPH's diffusion (Molteni & Colagrossi 2009; Antuono et al. 2010) with
   pressure for density and a one-sided linear correction:

     dP_a/dt += delta c0 sum_b hbar_ab V_b (-2 F_ab) [(P_b - P_a) + grad P_a . x_ab],
     d rho_a/dt += (dP_a/dt) / c_a^2,

   F_ab = W'(r)/r (the symmetric mean of the two smoothing lengths' values). The bracket is
   the compact two-point difference minus what the particle's own (wide, corrected) gradient
   predicts for it: zero for any linear pressure field on any arrangement, the hydrostatic
   one included, so a resting column stays at rest and no gravity vector is needed; for the
   odd-even mode, whose wide gradient is zero, it is the full SPH Laplacian, which damps it
   at 6.5 delta c0/h (simple cubic lattice, h = 1.5 dx; tests/unit). A resolved wave of number
   k is diffused at delta c0 h k^2, (k h)^2/6.5 of that. grad P_a is the corrected gradient
   of the last force evaluation (lagged by one step, which a linear field does not notice);
   each particle's term is weighted by its share of the difference form there, so the free
   surface and the cut kernels at walls, which keep the sum form, get none. */
#include <cmath>

#include "core/sph/model.h"

namespace fluids::sph {

template <class Kernel> void SphModel::pressure_diffusion_loop(const AtomView &atoms, const PairLists &pairs) {
  const int nlocal = atoms.nlocal, nall = atoms.nall;
  SphFields &fl = fields_;
  const TaitEos &eos = options_.eos;
  if (static_cast<int>(diffusion_p_.size()) < nall) diffusion_p_.resize(nall);
  diffusion_rate_.assign(nlocal, 0.0);
  double *const p = diffusion_p_.data();
  double *const rate = diffusion_rate_.data();
  // the pressure of this density step (ghosts carry rho and eps)
  for (int i = 0; i < nall; i++)
    if (atoms.fluid(i)) p[i] = eos.pressure(fl.rho[i], fl.eps[i]);
  const double *share = fl.diff_share.data(), *grad = fl.grad_p.data();
  const double *h = fl.h.data(), *hinv = fl.hinv.data(), *rho = fl.rho.data();
  const double coef = 2.0 * options_.diffusion * eos.sound_speed_ref();
  constexpr double s2 = Kernel::support * Kernel::support;

  auto pair = [&](int i, int j) {
    const bool own_i = share[i] > 0.0, own_j = j < nlocal && share[j] > 0.0;
    if (!own_i && !own_j) return;
    const double *xi = atoms.x[i], *xj = atoms.x[j];
    const double dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
    const double rsq = dx * dx + dy * dy + dz * dz;
    const double hm = h[i] > h[j] ? h[i] : h[j];
    if (rsq >= s2 * hm * hm) return;
    const double r = std::sqrt(rsq);
    // -2 F hbar delta c0 >= 0
    const double k = -coef * 0.5 * (h[i] + h[j]) * 0.5 * (Kernel::grad_factor(r, hinv[i]) + Kernel::grad_factor(r, hinv[j]));
    const double dp = p[j] - p[i];
    if (own_i) {
      const double *g = grad + 3 * static_cast<size_t>(i);
      rate[i] += share[i] * k * atoms.mass[j] / rho[j] * (dp + g[0] * dx + g[1] * dy + g[2] * dz);
    }
    if (own_j) {
      const double *g = grad + 3 * static_cast<size_t>(j);
      rate[j] += share[j] * k * atoms.mass[i] / rho[i] * (-dp - g[0] * dx - g[1] * dy - g[2] * dz);
    }
  };
  // the density-rate loop's pairs: mobile-mobile and wall-wall from the half list, then
  // the mobile-boundary pairs
  for (int ii = 0; ii < pairs.inum; ii++) {
    const int i = pairs.ilist[ii];
    if (!atoms.fluid(i)) continue;
    const bool iwall = atoms.wall(i);
    const int *jlist = pairs.firstneigh[i];
    const int jnum = pairs.numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & pairs.index_mask;
      if (atoms.fluid(j) && atoms.wall(j) == iwall) pair(i, j);
    }
  }
  for (int n = 0; n < pairs.nwall_pairs; n++) pair(pairs.wall_pairs[n].i, pairs.wall_pairs[n].j);

  double *drho = fl.drho.data();
  for (int i = 0; i < nlocal; i++) {
    if (!atoms.fluid(i) || rate[i] == 0.0) continue;
    const double c = eos.sound_speed(rho[i], fl.eps[i]);
    drho[i] += rate[i] / (c * c);
  }
}

template void SphModel::pressure_diffusion_loop<WendlandC2>(const AtomView &, const PairLists &);
template void SphModel::pressure_diffusion_loop<CubicSpline>(const AtomView &, const PairLists &);

}  // namespace fluids::sph
