/* The grain side of the SPH-DEM coupling: see grain_coupling.h. */

#include "core/sph/grain_coupling.h"

#include <cmath>

#include "core/sph/timestep.h"

namespace fluids::sph {

void GrainCoupling::configure(const CouplingOptions &options, double rho0) {
  options_ = options;
  rho0_ = rho0;
  if (options_.kernel == KernelKind::CubicSpline) {
    support_ = CubicSpline::support;
    porosity_ = &GrainCoupling::porosity_pass<CubicSpline>;
    capillary_grains_ = &GrainCoupling::capillary_grain_pass<CubicSpline>;
    capillary_reaction_ = &GrainCoupling::capillary_reaction_pass<CubicSpline>;
    interface_grains_ = &GrainCoupling::interface_grain_pass<CubicSpline>;
    saturation_ = &GrainCoupling::saturation_pass<CubicSpline>;
  } else {
    support_ = WendlandC2::support;
    porosity_ = &GrainCoupling::porosity_pass<WendlandC2>;
    capillary_grains_ = &GrainCoupling::capillary_grain_pass<WendlandC2>;
    capillary_reaction_ = &GrainCoupling::capillary_reaction_pass<WendlandC2>;
    interface_grains_ = &GrainCoupling::interface_grain_pass<WendlandC2>;
    saturation_ = &GrainCoupling::saturation_pass<WendlandC2>;
  }
  if (options_.drag == DragKind::DiFelice) select_force_pass<DiFeliceDrag>();
  else select_force_pass<StokesDrag>();
}

template <class Drag> void GrainCoupling::select_force_pass() {
  switch (options_.reaction) {
    case ReactionKind::Mean: grain_forces_ = &GrainCoupling::grain_force_pass<Drag, ReactionKind::Mean>; break;
    case ReactionKind::Residual: grain_forces_ = &GrainCoupling::grain_force_pass<Drag, ReactionKind::Residual>; break;
    default: grain_forces_ = &GrainCoupling::grain_force_pass<Drag, ReactionKind::Local>;
  }
}

void GrainCoupling::reset_grain(double *out, double *reaction, double *state, int reaction_cols) {
  for (int c = 0; c < kOutCols; c++) out[c] = 0.0;
  for (int c = 0; c < reaction_cols; c++) reaction[c] = 0.0;
  for (int c = 0; c < kStateCols; c++) state[c] = 0.0;
  state[kSlipStep] = state[kSlipBeforeStep] = kNoStep;
}

void GrainCoupling::clear() {
  segments_.clear();
  min_raw_porosity_ = 1.0;
  frame_.clear();
  for (int &begin : part_begin_) begin = 0;
}

// Atoms i in [from, to) that `keep` accepts into a part of the frame, binned in cells a
// third of the candidates' reach: the runs then hold 1.9x the points in reach (measured in
// the 4 g cell: 8.8 million slots for 4.6 million), where the 27 cells of a reach-sized
// list would hold ~6x; a quarter or a fifth ran no faster (more, shorter runs).
template <class Keep>
void GrainCoupling::collect(const AtomView &atoms, int from, int to, Keep keep, FramePart part, double cell) {
  std::vector<int> &index = part_atoms_[part];
  std::vector<const double *> &pos = part_x_[part];
  index.clear();
  pos.clear();
  for (int i = from; i < to; i++)
    if (keep(i)) {
      index.push_back(i);
      pos.push_back(atoms.x[i]);
    }
  part_cells_[part].build(pos.data(), static_cast<int>(pos.size()), cell);
}

// Candidate runs within the support plus the neighbour skin, per grain (local and ghost):
// local fluid atoms for every grain, ghost fluid for local grains; mobile liquid and the wet
// walls (their porosity, and the walls' share of a grain's kernel).
void GrainCoupling::build_frame(const AtomView &atoms, const GrainView &grains, const double *wet_wall,
                                double skin) {
  const int nlocal = atoms.nlocal, nall = atoms.nall;
  const int *mask = atoms.mask;
  const int wallbit = atoms.wall_bit, fluidbit = atoms.fluid_bit;
  auto liquid = [&](int i) { return (mask[i] & fluidbit) && !(mask[i] & wallbit); };
  auto wet = [&](int i) { return (mask[i] & fluidbit) && (mask[i] & wallbit) && wet_wall[i] > 0.0; };
  const double r = reach(skin);
  collect(atoms, 0, nlocal, liquid, kLocalLiquid, r / 3.0);
  collect(atoms, nlocal, nall, liquid, kGhostLiquid, r / 3.0);
  collect(atoms, 0, nlocal, wet, kLocalWall, r / 3.0);
  collect(atoms, nlocal, nall, wet, kGhostWall, r / 3.0);
  frame_.clear();
  for (int part = 0; part < kParts; part++) {
    part_begin_[part] = static_cast<int>(frame_.size());
    for (const int k : part_cells_[part].order()) frame_.push_back(part_atoms_[part][k]);
  }
  part_begin_[kParts] = static_cast<int>(frame_.size());
  segments_.clear();
  runs_.clear();
  double *const *x = atoms.x;
  for (int j = 0; j < nall; j++) {
    if (!(mask[j] & grains.bit)) continue;
    GrainSegment seg{j, static_cast<int>(runs_.size()), 0, 0, 0};
    auto take = [&](FramePart part) {
      const int offset = part_begin_[part];
      part_cells_[part].for_runs(x[j], r, [&](int s0, int s1) { runs_.push_back({offset + s0, offset + s1}); });
    };
    take(kLocalLiquid);
    seg.ghost = static_cast<int>(runs_.size());
    if (j < nlocal) take(kGhostLiquid);
    seg.walls = static_cast<int>(runs_.size());
    take(kLocalWall);
    if (j < nlocal) take(kGhostWall);
    seg.end = static_cast<int>(runs_.size());
    if (seg.end > seg.begin) segments_.push_back(seg);
  }
}

// W(r, h_c) from the grain at grain_x over a run's slots, into a scratch buffer.
template <class Kernel> const double *GrainCoupling::run_weights(const Run &run, const double *grain_x) {
  const int n = run.end - run.begin, nslots = static_cast<int>(frame_.size());
  if (static_cast<int>(run_w_.size()) < n) run_w_.resize(n);
  const double *px = frame_x_.data() + run.begin;
  kernel_values<Kernel>(n, px, px + nslots, px + 2 * static_cast<size_t>(nslots), grain_x, 1.0 / options_.hc,
                        run_w_.data());
  return run_w_.data();
}

// eps_a = 1 - sum_j W(r_aj, h_c) V_j, floored at epsmin (eq. 6 of the paper). The same
// pass lists this step's pairs within the support (a third of the runs' slots in the 4 g
// cell) for the grain-force and reaction passes.
template <class Kernel>
void GrainCoupling::porosity_pass(const AtomView &atoms, const GrainView &grains, double *porosity) {
  const int nlocal = atoms.nlocal;
  double *const *x = atoms.x;
  const int *mask = atoms.mask;
  const double *radius = grains.radius;
  const int nslots = static_cast<int>(frame_.size());
  frame_x_.resize(3 * static_cast<size_t>(nslots));
  for (int s = 0; s < nslots; s++)
    for (int d = 0; d < 3; d++) frame_x_[static_cast<size_t>(d) * nslots + s] = x[frame_[s]][d];
  frame_sum_.assign(nslots, 0.0);
  double *solid = frame_sum_.data();
  // room for every candidate: the pairs are stored without a branch, each write kept only
  // when the pair is within the support
  size_t slots_in_runs = 0;
  for (const Run &run : runs_) slots_in_runs += run.end - run.begin;
  pair_slot_.resize(slots_in_runs);
  pair_w_.resize(slots_in_runs);
  pairs_.resize(segments_.size());
  int *pslot = pair_slot_.data();
  double *pw = pair_w_.data();
  int npairs = 0;
  for (size_t g = 0; g < segments_.size(); g++) {
    const GrainSegment &seg = segments_[g];
    const int j = seg.grain;
    const double volume = (4.0 / 3.0) * kPi * radius[j] * radius[j] * radius[j];
    PairRange &range = pairs_[g];
    range.begin = npairs;
    for (int q = seg.begin; q < seg.end; q++) {
      if (q == seg.ghost) range.ghost = npairs;
      if (q == seg.walls) range.walls = npairs;
      const Run &run = runs_[q];
      const double *w = run_weights<Kernel>(run, x[j]);  // w[s - run.begin] for slot s
      for (int s = run.begin; s < run.end; s++) solid[s] += w[s - run.begin] * volume;  // vectorised
      for (int s = run.begin; s < run.end; s++) {
        pslot[npairs] = s;
        pw[npairs] = w[s - run.begin];
        npairs += w[s - run.begin] > 0.0;
      }
    }
    if (seg.ghost == seg.end) range.ghost = npairs;
    if (seg.walls == seg.end) range.walls = npairs;
    range.end = npairs;
  }
  const int fluidbit = atoms.fluid_bit;
  for (int a = 0; a < nlocal; a++)
    if (mask[a] & fluidbit) porosity[a] = 1.0;  // no grain near
  const double epsmin = options_.epsmin;
  auto set_porosity = [&](FramePart part) {
    for (int s = part_begin_[part]; s < part_begin_[part + 1]; s++)
      porosity[frame_[s]] = std::fmax(1.0 - solid[s], epsmin);
  };
  set_porosity(kLocalLiquid);
  set_porosity(kLocalWall);
  double raw_min = 1.0;
  for (int s = part_begin_[kLocalLiquid]; s < part_begin_[kLocalLiquid + 1]; s++)
    raw_min = std::fmin(raw_min, 1.0 - solid[s]);
  min_raw_porosity_ = raw_min;
}

// The pairs of this step's porosity pass, each weighed by its grain's volume and velocity.
// The grains' velocities are those the drag sees (with substeps, the step's own: the mean
// over the interval is not yet known here).
void GrainCoupling::solid_flux(const AtomView &atoms, const GrainView &grains, double *flux) const {
  const int nlocal = atoms.nlocal;
  for (int a = 0; a < nlocal; a++)
    if (atoms.fluid(a)) flux[3 * a] = flux[3 * a + 1] = flux[3 * a + 2] = 0.0;
  double *const *v = atoms.v;
  const double *radius = grains.radius;
  for (size_t g = 0; g < segments_.size(); g++) {
    const int j = segments_[g].grain;
    const double volume = (4.0 / 3.0) * kPi * radius[j] * radius[j] * radius[j];
    const PairRange &range = pairs_[g];
    for (int k = range.begin; k < range.end; k++) {
      const int a = frame_[pair_slot_[k]];
      if (a >= nlocal) continue;  // a ghost's flux comes from its owner
      const double wv = pair_w_[k] * volume;
      for (int c = 0; c < 3; c++) flux[3 * a + c] += wv * v[j][c];
    }
  }
}

// Substeps: each grain's velocity summed over the steps since the last fluid step. These
// are the half-step velocities, so their mean is the grain's displacement over the interval
// by its time: the grain's motion over the fluid step, as the liquid's drift velocity is.
// The velocity at the fluid step itself would carry the sawtooth of the fast forces (gravity
// for N - 1 steps, then the drag's impulse): a settling grain's drag would see its speed
// (N - 1) dt g / 2 above its mean, and it would settle that much slower.
void GrainCoupling::add_grain_velocities(const AtomView &atoms, const GrainView &grains, double *const *state) const {
  const int nlocal = atoms.nlocal;
  double *const *v = atoms.v;
  for (int j = 0; j < nlocal; j++)
    if (atoms.mask[j] & grains.bit) {
      double *acc = state[j] + kVelocitySum;
      for (int c = 0; c < 3; c++) acc[c] += v[j][c];
      state[j][kVelocityCount] += 1.0;
    }
}

// Fluid force on each local grain j (eq. 13):
//   f_j = chi(S_j) [ V_j <-grad P + div tau>_j + f_d(eps_j, u_f - u_j) ],
// with Shepard averages <q>_j = sum_b V_b q_b W_jb(h_c) / S_j, S_j = sum_b V_b W_jb(h_c),
// and (-grad P + div tau)_b = fsph_b / V_b from the SPH sums of pair sphdem.
template <class Drag, ReactionKind Reaction>
GrainFigures GrainCoupling::grain_force_pass(const AtomView &atoms, const GrainView &grains, const SphModel &model,
                                             const GrainArrays &arrays, const GrainStep &step) {
  const int nlocal = atoms.nlocal;
  double *const *v = atoms.v, *const *f = atoms.f;
  const double *radius = grains.radius, *rmass = atoms.mass;
  const double *porosity = arrays.porosity;
  const SphFields &fluid = model.fields();
  const double *rho = fluid.rho.data();
  const double *fsph = fluid.fsph.data();
  const double mu = model.mu(), rho_f = model.rho0();
  double total[3] = {0, 0, 0}, umax = 0.0, emin = 1.0, rate = 0.0;
  // substeps: the grain's fluid force is an impulse for the steps to the next fluid step,
  // beside its contacts and gravity at every step (the liquid's side is weighted by the
  // fluid fix, with all its forces)
  const double weight = step.weight;

  // per local grain: S, eps S, (u S)[3], (g S)[3] with g the kernel sum of fsph, and
  // S_wall, the boundary particles' share of the kernel
  constexpr int kWall = kSumWall;
  grain_sums_.assign(static_cast<size_t>(kSums) * nlocal, 0.0);
  if constexpr (Reaction == ReactionKind::Residual) residual_sums_.assign(static_cast<size_t>(kResidualSums) * nlocal, 0.0);
  int fallbacks = 0;
  const int reaction_cols = Reaction == ReactionKind::Residual ? kResidualReactionCols : kReactionCols;
  // the liquid's side packed in frame order (the reaction reuses V and V v)
  const int nslots = static_cast<int>(frame_.size());
  frame_q_.resize(static_cast<size_t>(kFrameQ) * nslots);
  for (int s = 0; s < nslots; s++) {
    const int b = frame_[s];
    double *q = &frame_q_[static_cast<size_t>(kFrameQ) * s];
    if (atoms.held(b)) {  // prescribed motion: neither drags nor is dragged (nor counts as liquid)
      for (int c = 0; c < kFrameQ; c++) q[c] = 0.0;
      continue;
    }
    q[0] = rmass[b] / rho[b];
    q[1] = q[0] * porosity[b];
    for (int d = 0; d < 3; d++) {
      q[2 + d] = q[0] * v[b][d];
      q[5 + d] = fsph[3 * static_cast<size_t>(b) + d];
    }
  }
  const double *q = frame_q_.data(), *w = pair_w_.data();
  const int *slot = pair_slot_.data();
  for (size_t g = 0; g < segments_.size(); g++) {
    const int j = segments_[g].grain;
    if (j >= nlocal) continue;
    const PairRange &range = pairs_[g];
    double acc[kSums] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    for (int k = range.begin; k < range.walls; k++) {
      const double *qb = q + static_cast<size_t>(kFrameQ) * slot[k];
      for (int c = 0; c < kFrameQ; c++) acc[c] += w[k] * qb[c];
    }
    for (int k = range.walls; k < range.end; k++) acc[kWall] += w[k] * q[static_cast<size_t>(kFrameQ) * slot[k]];
    for (int c = 0; c < kSums; c++) grain_sums_[static_cast<size_t>(kSums) * j + c] = acc[c];
    if constexpr (Reaction == ReactionKind::Residual) {
      // the liquid's moments about the grain for its linear fit (residual_fit): positions
      // relative to the grain (a ghost's image is where this rank sees it), each atom
      // weighed by V_b W_jb like the Shepard sums
      const double *fx = frame_x_.data(), *fy = fx + nslots, *fz = fx + 2 * static_cast<size_t>(nslots);
      const double xj = atoms.x[j][0], yj = atoms.x[j][1], zj = atoms.x[j][2];
      double m[kResidualSums] = {};
      for (int k = range.begin; k < range.walls; k++) {
        const int s = slot[k];
        const double *qb = q + static_cast<size_t>(kFrameQ) * s;
        const double vw = w[k] * qb[0];
        const double r[3] = {fx[s] - xj, fy[s] - yj, fz[s] - zj};
        for (int a = 0; a < 3; a++) m[a] += vw * r[a];
        m[3] += vw * r[0] * r[0];
        m[4] += vw * r[0] * r[1];
        m[5] += vw * r[0] * r[2];
        m[6] += vw * r[1] * r[1];
        m[7] += vw * r[1] * r[2];
        m[8] += vw * r[2] * r[2];
        for (int c = 0; c < 3; c++)
          for (int d = 0; d < 3; d++) m[9 + 3 * c + d] += w[k] * qb[2 + c] * r[d];
        m[18] += vw * vw;
      }
      for (int c = 0; c < kResidualSums; c++) residual_sums_[static_cast<size_t>(kResidualSums) * j + c] = m[c];
    }
  }

  for (int j = 0; j < nlocal; j++) {
    if (!(atoms.mask[j] & grains.bit)) continue;
    const double *acc = &grain_sums_[static_cast<size_t>(kSums) * j];
    const double S = acc[0];
    double *out = arrays.out[j];
    double *reaction = arrays.reaction[j];
    for (int c = 0; c < reaction_cols; c++) reaction[c] = 0.0;
    for (int c = 0; c < kOutCols; c++) out[c] = 0.0;
    // substeps: the grain's mean velocity over this interval (add_grain_velocities); taken
    // and cleared for a dry grain too, so that the first interval in which liquid reaches
    // it sees that interval's mean, not the mean since the run began
    double *prev = arrays.state[j];
    // a run's setup that continues another (a second `run`, a restart): the state holds this
    // step's own slip, and the force is the one this step made, from the stored slips; the
    // state stays as it is, so that the next step sees what it would have seen unbroken
    const bool repeat = step.setup && prev[kSlipStep] == static_cast<double>(step.step);
    double vj[3] = {v[j][0], v[j][1], v[j][2]};
    if (!repeat && prev[kVelocityCount] > 0.0) {
      for (int c = 0; c < 3; c++) {
        vj[c] = prev[kVelocitySum + c] / prev[kVelocityCount];
        prev[kVelocitySum + c] = 0.0;
      }
      prev[kVelocityCount] = 0.0;
    }
    if (S < 1e-12) continue;  // no fluid near this grain
    const double inv = 1.0 / S;
    const double eps = acc[1] * inv;
    double u[3], g[3];
    for (int d = 0; d < 3; d++) {
      u[d] = acc[2 + d] * inv;
      g[d] = acc[5 + d] * inv;
    }
    // Velocities here are half-step values (velocity Verlet); the drag belongs to the
    // end of the step. Extrapolate the slip by half a step from the previous step's
    // slip, which makes the drag second order in dt instead of lagging by dt/2. With
    // substeps both sides are means over the fluid step and the step is the fluid's.
    double slip[3] = {u[0] - vj[0], u[1] - vj[1], u[2] - vj[2]};
    if (repeat) {
      const bool had_prev = prev[kSlipBeforeStep] == static_cast<double>(step.step - step.substeps);
      for (int c = 0; c < 3; c++)
        slip[c] = prev[kSlip + c] + (had_prev ? 0.5 * (prev[kSlip + c] - prev[kSlipBefore + c]) : 0.0);
    } else {
      const bool has_prev = prev[kSlipStep] == static_cast<double>(step.step - step.substeps);
      for (int c = 0; c < 3; c++) {
        const double now = slip[c];
        if (has_prev) slip[c] = now + 0.5 * (now - prev[kSlip + c]);
        prev[kSlipBefore + c] = prev[kSlip + c];
        prev[kSlip + c] = now;
      }
      prev[kSlipBeforeStep] = prev[kSlipStep];
      prev[kSlipStep] = static_cast<double>(step.step);
    }
    const double slip_mag = std::sqrt(slip[0] * slip[0] + slip[1] * slip[1] + slip[2] * slip[2]);
    const double d = 2.0 * radius[j];
    const double beta = Drag::beta({eps, slip_mag, d, mu, rho_f});
    const double volume = (4.0 / 3.0) * kPi * radius[j] * radius[j] * radius[j];
    const double chi = immersion(S, acc[kWall]);
    // the drag coefficient: chi beta, or at partial saturation with the relative permeability
    double gamma = chi * beta, held_rate = 0.0;
    if (options_.relative_permeability)
      gamma = relative_drag(gamma, saturation_s_[j], chi, eps, rho_f, volume, rmass[j], step.dt * step.substeps,
                            held_rate);
    for (int c = 0; c < 3; c++) {
      const double drag = gamma * slip[c];
      const double fc = chi * volume * g[c] + drag;
      f[j][c] += weight * fc;
      out[c] = fc;
      out[3 + c] = drag;
      out[7 + c] = u[c];
      reaction[c] = fc * inv;
      reaction[4 + c] = u[c];
      total[c] += fc;
    }
    // with the mean reaction (eq. 14 as published) the liquid's own slip has no coefficient
    reaction[3] = Reaction != ReactionKind::Mean ? gamma * inv : 0.0;
    if constexpr (Reaction == ReactionKind::Residual)
      fallbacks += !residual_fit(&residual_sums_[static_cast<size_t>(kResidualSums) * j], acc, reaction);
    out[6] = eps;
    out[kOutPhi] = chi;
    // Relative velocity of the grain and the liquid in its pores relaxes at
    // beta (1/m_p + 1/m_f), m_f = eps rho_f V_p/(1 - eps) the liquid per grain in a uniform
    // pack (the reaction's row sum over the liquid: n beta / (eps rho_f), n = (1-eps)/V_p).
    // In a dense pack the liquid's side dominates: 5.8x the grain's at eps 0.3, rho_p 2500.
    rate = std::fmax(rate, options_.relative_permeability
                               ? held_rate
                               : chi * beta * (1.0 / rmass[j] + (1.0 - eps) / (eps * rho_f * volume)));
    umax = std::fmax(umax, std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
    emin = std::fmin(emin, eps);
  }
  residual_fallbacks_ = fallbacks;
  GrainFigures figures;
  for (int c = 0; c < 3; c++) figures.total[c] = total[c];
  figures.umax = umax;
  figures.rate = rate;
  figures.emin = emin;
  return figures;
}

// The saturation of the pores next to each local grain j (relative_permeability): in a kernel
// of width h_s = min(d_j, h_c), whose support 2 d_j reaches the grain's first shell of
// neighbours and their pores, s_j = S_s/(1 - S_s,wall) clamped to [0, 1] with
// S_s = sum_b V_b W(r_jb, h_s) over the liquid and S_s,wall over the wet walls (as chi, at
// the pores' scale rather than the coupling's). The coupling width is the grain's kernel for
// the averages; a bulb of saturated liquid smaller than it fills its kernels only partly
// (chi < 1) though its pores are full, and the saturation must say full there.
template <class Kernel>
void GrainCoupling::saturation_pass(const AtomView &atoms, const GrainView &grains, const SphModel &model) {
  const int nlocal = atoms.nlocal, nslots = static_cast<int>(frame_.size());
  double *const *x = atoms.x;
  const double *rho = model.fields().rho.data(), *mass = atoms.mass;
  const double *fx = frame_x_.data();
  const double *fy = fx + nslots, *fz = fx + 2 * static_cast<size_t>(nslots);
  const int *slot = pair_slot_.data();
  saturation_s_.assign(nlocal, 0.0);
  for (size_t g = 0; g < segments_.size(); g++) {
    const int j = segments_[g].grain;
    if (j >= nlocal) continue;
    const double hs = std::fmin(2.0 * grains.radius[j], options_.hc), hinv = 1.0 / hs;
    const double reach2 = Kernel::support * Kernel::support * hs * hs;
    const double xj = x[j][0], yj = x[j][1], zj = x[j][2];
    const PairRange &range = pairs_[g];
    double liquid = 0.0, wall = 0.0;
    for (int k = range.begin; k < range.end; k++) {
      const int s = slot[k];
      const double dx = xj - fx[s], dy = yj - fy[s], dz = zj - fz[s];
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (r2 >= reach2) continue;
      const int b = frame_[s];
      if (atoms.held(b)) continue;
      const double vw = mass[b] / rho[b] * Kernel::w(std::sqrt(r2), hinv);
      if (k < range.walls) liquid += vw;
      else wall += vw;
    }
    saturation_s_[j] = immersion(liquid, wall);
  }
}

// Equal and opposite reaction (eq. 14), with the drag taken on each liquid atom's own slip:
//   f_a = -(m_a/rho_a) sum_j W_aj(h_c) [ f_j/S_j + (chi beta_j/S_j) (u_a - u_j) ],
// u_j the kernel mean of the liquid velocity at grain j. The added term sums to zero over
// the liquid of each kernel (u_j is that mean), so the total still returns exactly -f_j and
// the grain's force is the paper's; but the liquid's velocity fluctuations about the grains
// within a kernel are braked at the local drag rate too. With the mean slip alone (eq. 14 as
// published, `reaction mean`, where the coefficient is 0) they are free: liquid spreading
// into dry pores, where no pressure holds it together, keeps the jet's speed as a random
// motion of ~1 m/s and sprays through the bed instead of seeping (docs/theory.md).
void GrainCoupling::reaction(const AtomView &atoms, const double *const *reaction, const LiquidSurface *surface,
                             double *surface_sums) {
  if (options_.reaction == ReactionKind::Residual) {
    residual_reaction(atoms, reaction);
    if (options_.capillary.on) (this->*capillary_reaction_)(atoms, reaction, surface, surface_sums);
    return;
  }
  // V_a and V_a u_a are frame_q_'s, packed by the grain-force pass at this step; local liquid
  // is the frame's first part
  const double *q = frame_q_.data();
  const int nliquid = part_begin_[kLocalLiquid + 1];
  frame_sum_.assign(3 * static_cast<size_t>(nliquid), 0.0);
  double *fs = frame_sum_.data();
  const double *w = pair_w_.data();
  const int *slot = pair_slot_.data();
  for (size_t g = 0; g < segments_.size(); g++) {
    const double *rj = reaction[segments_[g].grain];
    for (int k = pairs_[g].begin; k < pairs_[g].ghost; k++) {  // local liquid only
      const int s = slot[k];
      const double *qa = q + static_cast<size_t>(kFrameQ) * s;
      for (int c = 0; c < 3; c++) fs[3 * s + c] += w[k] * (qa[0] * (rj[c] - rj[3] * rj[4 + c]) + rj[3] * qa[2 + c]);
    }
  }
  double *const *f = atoms.f;
  for (int s = 0; s < nliquid; s++)
    for (int c = 0; c < 3; c++) f[frame_[s]][c] -= fs[3 * s + c];
  if (options_.capillary.on) (this->*capillary_reaction_)(atoms, reaction, surface, surface_sums);
}

namespace {

// The smallest eigenvalue of the symmetric 3x3 matrix (a00 a01 a02; a11 a12; a22), from the
// trigonometric solution of its characteristic cubic (the three roots are real).
double smallest_eigenvalue(double a00, double a01, double a02, double a11, double a12, double a22) {
  const double off = a01 * a01 + a02 * a02 + a12 * a12;
  const double mean = (a00 + a11 + a22) / 3.0;
  const double d0 = a00 - mean, d1 = a11 - mean, d2 = a22 - mean;
  const double p2 = (d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * off) / 6.0;
  if (p2 <= 0.0) return mean;  // a multiple of the identity
  const double p = std::sqrt(p2);
  // B = (A - mean I)/p; det(B)/2 = cos(3 phi)
  const double b00 = d0 / p, b11 = d1 / p, b22 = d2 / p, b01 = a01 / p, b02 = a02 / p, b12 = a12 / p;
  const double det = b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02);
  const double half = std::fmax(-1.0, std::fmin(1.0, 0.5 * det));
  const double phi = std::acos(half) / 3.0;
  return mean + 2.0 * p * std::cos(phi + 2.0 * kPi / 3.0);
}

}  // namespace

// `reaction residual`: grain j's linear fit of the liquid's velocity over its kernel, from the
// weighted sums of the grain-force pass (weights V_b W_jb, positions r_b = x_b - x_j):
//   x-bar_j = sum V W r/S,   M = sum V W (r - x-bar)(r - x-bar)^T = sum V W r r^T - S x-bar x-bar^T,
//   C = sum V W (u - u_j)(r - x-bar)^T = sum V W u r^T - S u_j x-bar^T,   G_j = C M^-1,
// the gradient that minimises sum V W |u_b - u_j - G (r_b - x-bar)|^2. The residual
// (u_a - u_j) - G_j (r_a - x-bar_j) then has zero weighted sum over the kernel for any G_j (the
// mean and the centroid are the same weights'), which keeps the grain's force, the exchange's
// exactness and a held bed's equilibrium those of the local and the published reaction.
// Degenerate kernels (too few effective atoms, or the liquid in a sheet: see
// kResidualMinAtoms, kResidualMinSpread) keep G_j = 0, the local reaction's friction, which a
// sparse or flat kernel needs most (liquid spreading into dry pores). Writes G_j and
// x-bar_j into the grain's reaction columns; returns false where it fell back.
bool GrainCoupling::residual_fit(const double *m, const double *acc, double *reaction) const {
  const double S = acc[0], inv = 1.0 / S;
  const double xbar[3] = {m[0] * inv, m[1] * inv, m[2] * inv};
  const double u[3] = {acc[2] * inv, acc[3] * inv, acc[4] * inv};
  for (int d = 0; d < 3; d++) reaction[kReactionCentroid + d] = xbar[d];
  double *grad = reaction + kReactionGradient;
  for (int c = 0; c < 9; c++) grad[c] = 0.0;
  if (!(m[18] > 0.0) || S * S / m[18] < kResidualMinAtoms) return false;
  const double a00 = m[3] - S * xbar[0] * xbar[0], a01 = m[4] - S * xbar[0] * xbar[1],
               a02 = m[5] - S * xbar[0] * xbar[2], a11 = m[6] - S * xbar[1] * xbar[1],
               a12 = m[7] - S * xbar[1] * xbar[2], a22 = m[8] - S * xbar[2] * xbar[2];
  if (smallest_eigenvalue(a00, a01, a02, a11, a12, a22) < kResidualMinSpread * options_.hc * options_.hc * S)
    return false;
  // M^-1 from the adjugate (M is symmetric and, past the spread's test, well conditioned)
  const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
  const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
  const double det_inv = 1.0 / (a00 * c00 + a01 * c01 + a02 * c02);
  const double minv[3][3] = {{c00 * det_inv, c01 * det_inv, c02 * det_inv},
                             {c01 * det_inv, c11 * det_inv, c12 * det_inv},
                             {c02 * det_inv, c12 * det_inv, c22 * det_inv}};
  for (int c = 0; c < 3; c++) {
    double cov[3];
    for (int d = 0; d < 3; d++) cov[d] = m[9 + 3 * c + d] - S * u[c] * xbar[d];
    for (int e = 0; e < 3; e++) grad[3 * c + e] = cov[0] * minv[0][e] + cov[1] * minv[1][e] + cov[2] * minv[2][e];
  }
  return true;
}

// The reaction with the friction on the residual (`reaction residual`):
//   f_a = -(m_a/rho_a) sum_j W_aj [ f_j/S_j + (chi beta_j/S_j) ((u_a - u_j) - G_j (r_a - x-bar_j)) ],
// r_a = x_a - x_j; the local reaction's pass with the fit's linear part taken out of the slip.
// Grouped per grain as V_a [f_j/S_j - (chi beta_j/S_j)(u_j - G_j x-bar_j)] + (chi beta_j/S_j)
// (V_a u_a - V_a G_j r_a).
void GrainCoupling::residual_reaction(const AtomView &atoms, const double *const *reaction) {
  const double *q = frame_q_.data();
  const int nliquid = part_begin_[kLocalLiquid + 1], nslots = static_cast<int>(frame_.size());
  frame_sum_.assign(3 * static_cast<size_t>(nliquid), 0.0);
  double *fs = frame_sum_.data();
  const double *w = pair_w_.data(), *fx = frame_x_.data();
  const double *fy = fx + nslots, *fz = fx + 2 * static_cast<size_t>(nslots);
  const int *slot = pair_slot_.data();
  double *const *x = atoms.x;
  for (size_t g = 0; g < segments_.size(); g++) {
    const int j = segments_[g].grain;
    const double *rj = reaction[j], *grad = rj + kReactionGradient, *xbar = rj + kReactionCentroid;
    const double coef = rj[3];
    double base[3];
    for (int c = 0; c < 3; c++)
      base[c] = rj[c] - coef * (rj[4 + c] - (grad[3 * c] * xbar[0] + grad[3 * c + 1] * xbar[1] + grad[3 * c + 2] * xbar[2]));
    const double xj = x[j][0], yj = x[j][1], zj = x[j][2];
    for (int k = pairs_[g].begin; k < pairs_[g].ghost; k++) {  // local liquid only
      const int s = slot[k];
      const double *qa = q + static_cast<size_t>(kFrameQ) * s;
      const double r[3] = {fx[s] - xj, fy[s] - yj, fz[s] - zj};
      for (int c = 0; c < 3; c++) {
        const double linear = grad[3 * c] * r[0] + grad[3 * c + 1] * r[1] + grad[3 * c + 2] * r[2];
        fs[3 * s + c] += w[k] * (qa[0] * (base[c] - coef * linear) + coef * qa[2 + c]);
      }
    }
  }
  double *const *f = atoms.f;
  for (int s = 0; s < nliquid; s++)
    for (int c = 0; c < 3; c++) f[frame_[s]][c] -= fs[3 * s + c];
}

// The wetting energy of the liquid in the bed (capillary.h): each liquid atom b of volume
// v_b = m_b/rho0 at porosity eps_b wets the grains' surface v_b S_v/eps_b, so
//   E = -sum_b v_b p_c(eps_b),   p_c(eps) = sigma cos(theta) 6 (1 - eps)/(d eps),
// and with eps_b = 1 - sum_j V_j W_bj the force on b is
//   f_b = -dE/dx_b = sum_j c_j (v_b/eps_b^2) grad_b W_bj,   c_j = sigma cos(theta) A_j,
// A_j = pi d_j^2, and grain j feels the sum of the opposites (pairwise: momentum exact).
// Where the porosity is at the floor epsmin it does not follow the grains and b feels
// nothing. This pass: each liquid slot's v/eps^2 (the slots' porosity is this step's, the
// ghosts' communicated), the grains' forces (added like their other fluid forces, to their
// total and capillary outputs), and c_j for the liquid's side (reaction).
template <class Kernel>
void GrainCoupling::capillary_grain_pass(const AtomView &atoms, const GrainView &grains, const GrainArrays &arrays,
                                         double weight, GrainFigures &figures) {
  const int nlocal = atoms.nlocal, nslots = static_cast<int>(frame_.size());
  double *const *x = atoms.x, *const *f = atoms.f;
  const double hinv = 1.0 / options_.hc, inv_rho0 = 1.0 / rho0_;
  const CapillaryOptions &cap = options_.capillary;
  const double epsmin = options_.epsmin;
  // v/eps^2 per slot. The wet walls count as the liquid they continue: a sphere in liquid
  // keeps its whole surface wetted next to a wall, but a kernel entering a wall would lose
  // the wall's share of its wetted area and push the grain off the wall (a grain resting on
  // a floor under the liquid felt 11 times its weight). They take no reaction (held).
  // with the interface, v/eps too: the atom's share of the wetting energy (its surface form)
  wetting_weight_.assign(nslots, 0.0);
  wetting_volume_.assign(cap.interface ? nslots : 0, 0.0);
  for (int s = 0; s < nslots; s++) {
    const int b = frame_[s];
    const double eps = arrays.porosity[b];
    if (eps > epsmin && !atoms.held(b)) {
      wetting_weight_[s] = atoms.mass[b] * inv_rho0 / (eps * eps);
      if (cap.interface) wetting_volume_[s] = atoms.mass[b] * inv_rho0 / eps;
    }
  }
  const double *vw = wetting_weight_.data(), *fx = frame_x_.data();
  const double *fy = fx + nslots, *fz = fx + 2 * static_cast<size_t>(nslots);
  const int *slot = pair_slot_.data();
  for (size_t g = 0; g < segments_.size(); g++) {
    const int j = segments_[g].grain;
    if (j >= nlocal) continue;
    if (grain_sums_[static_cast<size_t>(kSums) * j] < 1e-12) continue;  // dry: no coefficient either
    const double sigma_cos = cap.sigma * cap.cos_angle(grains.type ? grains.type[j] : 0);
    const double c = sigma_cos * kPi * 4.0 * grains.radius[j] * grains.radius[j];
    const PairRange &range = pairs_[g];
    const double xj = x[j][0], yj = x[j][1], zj = x[j][2];
    double grad[3] = {0.0, 0.0, 0.0};  // sum_b (v_b/eps_b^2) grad_j W_jb, liquid and wet walls
    for (int k = range.begin; k < range.end; k++) {
      const int s = slot[k];
      const double dx = xj - fx[s], dy = yj - fy[s], dz = zj - fz[s];
      const double wf = vw[s] * Kernel::grad_factor(std::sqrt(dx * dx + dy * dy + dz * dz), hinv);
      grad[0] += wf * dx;
      grad[1] += wf * dy;
      grad[2] += wf * dz;
    }
    double *out = arrays.out[j];
    for (int d = 0; d < 3; d++) {
      const double fc = c * grad[d];
      f[j][d] += weight * fc;
      out[d] += fc;
      out[kOutCapillary + d] = fc;
      figures.total[d] += fc;
    }
    arrays.reaction[j][kReactionWetting] = c;
  }
}

// The liquid's side of the wetting forces and, with `interface yes`, of the interface forces:
// both are central along grad_a W_aj, so one walk over the pairs of every grain j (local and
// ghost) in reach of local liquid atom a adds
//   f_a = (c_j v_a/eps_a^2 - (e_j/(1 - S_wall,j)) V_a) grad_a W_aj,
// c_j the wetting coefficient (capillary_grain_pass), e_j/(1 - S_wall,j) the interface's
// (interface_grain_pass; 0 without the interface or where the grain's kernel is full), v_a =
// m_a/rho0, V_a = m_a/rho_a. Without the interface the arithmetic is the wetting pass's alone
// (c v - 0 V is c v); with it the two terms share one sum per atom (round-off against adding
// them in two passes).
template <class Kernel>
void GrainCoupling::capillary_reaction_pass(const AtomView &atoms, const double *const *reaction,
                                            const LiquidSurface *liquid_surface, double *surface_sums) {
  const int nslots = static_cast<int>(frame_.size());
  double *const *x = atoms.x, *const *f = atoms.f;
  const double hinv = 1.0 / options_.hc;
  const double *vw = wetting_weight_.data(), *q = frame_q_.data(), *fx = frame_x_.data(), *w = pair_w_.data();
  const double *fy = fx + nslots, *fz = fx + 2 * static_cast<size_t>(nslots);
  const int *slot = pair_slot_.data();
  const bool surface = liquid_surface && surface_sums && options_.capillary.interface;
  if (surface)
    for (int i = 0; i < kSurfaceSums * atoms.nall; i++) surface_sums[i] = 0.0;
  for (size_t g = 0; g < segments_.size(); g++) {
    const int j = segments_[g].grain;
    const double c = reaction[j][kReactionWetting], e = reaction[j][kReactionInterface];
    if (c == 0.0 && e == 0.0) continue;
    const double xj = x[j][0], yj = x[j][1], zj = x[j][2];
    if (!surface) {
      for (int k = pairs_[g].begin; k < pairs_[g].ghost; k++) {  // local liquid only
        const int s = slot[k];
        const double dx = fx[s] - xj, dy = fy[s] - yj, dz = fz[s] - zj;
        const double coef = c * vw[s] - e * q[static_cast<size_t>(kFrameQ) * s];
        const double cwf = coef * Kernel::grad_factor(std::sqrt(dx * dx + dy * dy + dz * dz), hinv);
        double *fa = f[frame_[s]];
        fa[0] += cwf * dx;
        fa[1] += cwf * dy;
        fa[2] += cwf * dz;
      }
      continue;
    }
    const double ws = reaction[j][kReactionSurface];
    const double c_bulk = c * (1.0 - ws), c_surface = c * ws;
    double *sum = surface_sums + kSurfaceSums * static_cast<size_t>(j);
    for (int k = pairs_[g].begin; k < pairs_[g].ghost; k++) {  // local liquid only
      const int s = slot[k];
      const int a = frame_[s];
      const double dx = fx[s] - xj, dy = fy[s] - yj, dz = fz[s] - zj;
      const double va = q[static_cast<size_t>(kFrameQ) * s];
      const double gf = Kernel::grad_factor(std::sqrt(dx * dx + dy * dy + dz * dz), hinv);
      // the kernel form of the surface part (its energy's gradient, with the wetting's 1/eps_a^2
      // of the atom's own porosity) and the surface form 2 Phi_a V_a g_a, V_a Phi_a = (e V_a -
      // c v_a/eps_a) W_aj the atom's share of the grain's energy slope
      const double kernel_form = -(e * va - c_surface * vw[s]) * gf, bulk = c_bulk * vw[s] * gf;
      // W at the interface above the atom; the atom's own W where it has no normal or its
      // colour puts the interface beyond its kernel (the bulk, g ~ 0 there: a normal of the
      // bulk's disorder would carry the point a whole support off, towards any grain)
      const double *na = liquid_surface->normal + 3 * static_cast<size_t>(a);
      const double ca = liquid_surface->colour[a];
      double ws_a = w[k];
      if ((na[0] != 0.0 || na[1] != 0.0 || na[2] != 0.0) && ca < liquid_surface->profile->c[CsfProfile::n]) {
        const double depth = liquid_surface->h[a] * liquid_surface->profile->depth(ca);
        const double sx = dx + depth * na[0], sy = dy + depth * na[1], sz = dz + depth * na[2];
        ws_a = Kernel::w(std::sqrt(sx * sx + sy * sy + sz * sz), hinv);
      }
      const double ps = 2.0 * (e * va - c_surface * wetting_volume_[s]) * ws_a;
      const double *ga = liquid_surface->colour_grad + 3 * static_cast<size_t>(a);
      const double d[3] = {dx, dy, dz};
      double *fa = f[a];
      for (int m = 0; m < 3; m++) {
        fa[m] += bulk * d[m] + ps * ga[m];
        sum[m] += kernel_form * d[m] - ps * ga[m];
      }
      sum[3] += va * w[k];
    }
  }
}

// The surface form's residual (see reaction()): each local liquid atom a in the kernel of
// grain j gets D_j V_a W_aj/Q_j, from the totals over every rank in surface_sums.
void GrainCoupling::surface_residual(const AtomView &atoms, const double *surface_sums) {
  double *const *f = atoms.f;
  const double *q = frame_q_.data(), *w = pair_w_.data();
  const int *slot = pair_slot_.data();
  for (size_t g = 0; g < segments_.size(); g++) {
    const double *sum = surface_sums + kSurfaceSums * static_cast<size_t>(segments_[g].grain);
    if (!(sum[3] > 0.0)) continue;
    const double inv = 1.0 / sum[3];
    for (int k = pairs_[g].begin; k < pairs_[g].ghost; k++) {  // local liquid only
      const int s = slot[k];
      const double share = q[static_cast<size_t>(kFrameQ) * s] * w[k] * inv;
      double *fa = f[frame_[s]];
      for (int m = 0; m < 3; m++) fa[m] += share * sum[m];
    }
  }
}

// The grains' liquid-gas interface energy at the liquid's free surface (capillary.h): grain j
// with the liquid's share phi_j = chi_j = S_j/(1 - S_wall,j) of its kernel (S_j = sum_b V_b W_jb
// over the liquid, S_wall,j over the wet walls, V_b = m_b/rho_b) has
//   E_j = w_j interface_energy(sigma, A_j, phi_j),   A_j = pi d_j^2,
// w_j = interface_weight of the porosity the other grains make in its kernel (1 alone, 0 in a
// packed bed). Its force is -e_j grad_j phi_j, e_j = w_j dE/dphi, with
//   grad_j phi_j = sum_b V_b grad_j W_jb/(1 - S_wall) + S sum_walls V_w grad_j W_jw/(1 - S_wall)^2,
// and each liquid atom a feels -e_j V_a grad_a W_aj/(1 - S_wall): pairwise with the liquid
// (momentum exact; the walls' share goes to the walls, which are held). A grain whose kernel
// is full (chi clamped at 1, a grain in the bulk or a saturated bed) feels none. w_j is taken
// at this step's positions as a constant of the pass: exact gradient for a grain alone (w = 1).
// The porosity that the other grains make is the grain's Shepard porosity with its own share
// taken out: eps_j + V_j sum_b V_b W_jb^2/S_j (its own volume fills V_j W_jb of each eps_b).
template <class Kernel>
void GrainCoupling::interface_grain_pass(const AtomView &atoms, const GrainView &grains, const GrainArrays &arrays,
                                         double weight, GrainFigures &figures) {
  const int nlocal = atoms.nlocal, nslots = static_cast<int>(frame_.size());
  double *const *x = atoms.x, *const *f = atoms.f;
  const double hinv = 1.0 / options_.hc, sigma = options_.capillary.sigma, epsmin = options_.epsmin;
  const double *q = frame_q_.data(), *fx = frame_x_.data(), *w = pair_w_.data();
  const double *fy = fx + nslots, *fz = fx + 2 * static_cast<size_t>(nslots);
  const int *slot = pair_slot_.data();
  for (size_t g = 0; g < segments_.size(); g++) {
    const int j = segments_[g].grain;
    if (j >= nlocal) continue;
    const double *acc = &grain_sums_[static_cast<size_t>(kSums) * j];
    const double S = acc[0], room = 1.0 - acc[kSumWall];
    if (S < 1e-12 || room <= 1e-12) continue;
    const double phi = S / room;
    const PairRange &range = pairs_[g];
    const double xj = x[j][0], yj = x[j][1], zj = x[j][2];
    double grad_liquid[3] = {0.0, 0.0, 0.0}, grad_wall[3] = {0.0, 0.0, 0.0}, own = 0.0;
    for (int k = range.begin; k < range.end; k++) {
      const int s = slot[k];
      const double dx = xj - fx[s], dy = yj - fy[s], dz = zj - fz[s];
      const double vb = q[static_cast<size_t>(kFrameQ) * s];
      const double gf = vb * Kernel::grad_factor(std::sqrt(dx * dx + dy * dy + dz * dz), hinv);
      double *grad = k < range.walls ? grad_liquid : grad_wall;
      grad[0] += gf * dx;
      grad[1] += gf * dy;
      grad[2] += gf * dz;
      if (k < range.walls) own += vb * w[k] * w[k];
    }
    const double r = grains.radius[j];
    const double volume = (4.0 / 3.0) * kPi * r * r * r;
    const double eps_others = acc[1] / S + volume * own / S;
    const double wj = interface_weight(eps_others, epsmin);
    arrays.reaction[j][kReactionSurface] = wj;
    if (wj == 0.0 || phi >= 1.0) continue;  // a packed bed; a full kernel: no interface in reach
    const double e = wj * interface_slope(sigma, 4.0 * kPi * r * r, phi);
    double *out = arrays.out[j];
    for (int d = 0; d < 3; d++) {
      const double fc = -e * (grad_liquid[d] / room + S * grad_wall[d] / (room * room));
      f[j][d] += weight * fc;
      out[d] += fc;
      out[kOutInterface + d] = fc;
      figures.total[d] += fc;
    }
    arrays.reaction[j][kReactionInterface] = e / room;
  }
}

double GrainCoupling::drag_time_limit(const AtomView &atoms, const GrainView &grains, double mu) const {
  double loc = 1e300;
  for (int i = 0; i < atoms.nlocal; i++) {
    if (!(atoms.mask[i] & grains.bit)) continue;
    const double r = grains.radius[i];
    const double rho_p = atoms.mass[i] / ((4.0 / 3.0) * kPi * r * r * r);
    loc = std::fmin(loc, 0.2 * drag_relaxation_time(rho_p, 2.0 * r, mu));
  }
  return loc;
}

double GrainCoupling::memory_usage() const {
  return static_cast<double>(runs_.capacity()) * sizeof(Run) +
         static_cast<double>(pair_slot_.capacity()) * (sizeof(int) + sizeof(double)) +
         static_cast<double>(frame_.capacity()) * (sizeof(int) + (4 + kFrameQ) * sizeof(double)) +
         static_cast<double>(segments_.capacity()) * sizeof(GrainSegment) +
         static_cast<double>(grain_sums_.capacity() + residual_sums_.capacity()) * sizeof(double);
}

}  // namespace fluids::sph
