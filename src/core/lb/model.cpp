#include "core/lb/model.h"

#include <mpi.h>

namespace fluids::lb {

void LbModel::configure(const LbConfig &config) {
  config_ = config;
  const int nc = static_cast<int>(config.components.size());
  params_.assign(nc, CollisionParams());
  bool forced = false;
  for (int c = 0; c < nc; c++) {
    const double tau = config.units.tau(config.components[c].nu);
    params_[c].omega = 1.0 / tau;
    params_[c].omega_minus = 1.0 / (0.5 + config.magic / (tau - 0.5));
    for (int d = 0; d < 3; d++) {
      params_[c].accel[d] = config.units.lattice_acceleration(config.accel[d]);
      forced = forced || config.accel[d] != 0.0;
    }
  }
  single_step_ = nullptr;
  multi_step_ = nullptr;
  look_ahead_ = false;
  if (nc > 1) {
    switch (config.collision) {
      case CollisionKind::Bgk: multi_step_ = &stream_collide_components<Bgk>; break;
      case CollisionKind::Trt: multi_step_ = &stream_collide_components<Trt>; break;
      case CollisionKind::Regularized: multi_step_ = &stream_collide_components<Regularized>; break;
    }
    return;
  }
  switch (config.collision) {
    case CollisionKind::Bgk:
      single_step_ = forced ? &stream_collide<Bgk, ConstantForce> : &stream_collide<Bgk, NoForce>;
      break;
    case CollisionKind::Trt:
      single_step_ = forced ? &stream_collide<Trt, ConstantForce> : &stream_collide<Trt, NoForce>;
      break;
    case CollisionKind::Regularized:
      single_step_ = forced ? &stream_collide<Regularized, ConstantForce> : &stream_collide<Regularized, NoForce>;
      break;
  }
}

void LbModel::resize(int nx, int ny, int nz, const ProcessGrid &grid) {
  grid_ = grid;
  wrap_x_ = grid.has_left[0] && grid.has_right[0] && grid.left[0] == grid.me && grid.right[0] == grid.me;
  lat_.resize(nx, ny, nz, static_cast<int>(params_.size()), config_.layout);
  look_ahead_ = false;
  if (multicomponent()) {
    fields_.resize(lat_.components(), lat_.size());
    ahead_.resize(lat_.components(), lat_.size());
  } else {
    fields_ = ComponentFields();
    ahead_ = ComponentFields();
  }
}

void LbModel::set_geometry(const std::vector<double> *wall_velocity) {
  links_ = find_boundary_links(lat_, wall_velocity);
  surface_ = SurfaceNodes();
  any_surface_ = false;
  look_ahead_ = false;
  if (!multicomponent()) return;
  bool left[3], right[3];
  for (int d = 0; d < 3; d++) {
    left[d] = !grid_.has_left[d];
    right[d] = !grid_.has_right[d];
  }
  surface_ = find_surface_nodes(lat_, left, right);
  int mine = surface_.node.empty() ? 0 : 1, any = 0;
  MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, grid_.comm);
  any_surface_ = any != 0;
}

// Stages 1 and 2 of the interaction (shan_chen.h), with their halo exchanges; the grains'
// virtual fluid is theirs to fill (GrainHooks), and their share of the force follows.
void LbModel::interaction_fields(GrainHooks *grains) {
  if (look_ahead_) {
    // every value that a fluid node's update (or moments()) reads from the fields is written
    // anew by stages 1 and 2, so the look-ahead buffers are taken over whole, and the last
    // step's fields become the next look-ahead's
    for (int c = 0; c < lat_.components(); c++) {
      fields_.rho[c].swap(ahead_.rho[c]);
      fields_.psi[c].swap(ahead_.psi[c]);
    }
    pulled_densities(lat_, config_.interaction, fields_, pull_spans_);
  } else {
    pulled_densities(lat_, config_.interaction, fields_);
  }
  virtual_fluid_and_halo(grains);
  if (grains) {
    const double t0 = MPI_Wtime();
    grains->grain_interaction(lat_, config_.interaction, fields_);
    grain_seconds += MPI_Wtime() - t0;
  }
}

// Stage 2 once the owned nodes' densities are in fields_: the rho halo, the virtual fluid
// of walls (and grains), the psi halo with the wall layers.
void LbModel::virtual_fluid_and_halo(GrainHooks *grains) {
  if (any_surface_ || grains) {
    for (auto &r : fields_.rho) halo_.exchange_field(lat_, r, grid_);
    virtual_densities(surface_, config_.interaction, fields_);
    if (grains) grains->grain_virtual_fluid(lat_, config_.interaction, fields_);
  }
  for (auto &p : fields_.psi) halo_.exchange_field(lat_, p, grid_, true);
}

void LbModel::step(GrainHooks *grains) {
  const double t0 = MPI_Wtime();
  if (grains) {
    if (grains->map_grains(lat_)) halo_.exchange(lat_, false, grid_, true);
    grains->refill_grains(lat_);
  }
  const double t1 = MPI_Wtime();
  halo_.exchange(lat_, false, grid_);
  bounce_back(lat_, links_);
  const double t2 = MPI_Wtime();
  if (grains) grains->bounce_grains(lat_);
  const double t3 = MPI_Wtime();
  grain_seconds += (t1 - t0) + (t3 - t2);
  if (multi_step_) {
    // the nodes the look-ahead leaves to the step: from the geometry once, without grains;
    // with grains, from this step's covering and the last one's (shan_chen.h)
    const double t4 = MPI_Wtime();
    if (grains || !look_ahead_) find_pull_mask(lat_, wrap_x_, pull_mask_);
    if (look_ahead_ && grains) pull_spans_ = pull_spans(lat_, pull_mask_, &last_pull_mask_);
    if (grains) grain_seconds += MPI_Wtime() - t4;
    interaction_fields(grains);
    if (!look_ahead_ && !grains) pull_spans_ = pull_spans(lat_, pull_mask_, nullptr);
    multi_step_(lat_, params_, config_.interaction, fields_, &ahead_, wrap_x_);
    if (grains) last_pull_mask_.swap(pull_mask_);
    look_ahead_ = true;
  } else {
    single_step_(lat_, params_[0]);
  }
  lat_.swap();
  step_seconds += MPI_Wtime() - t0;
}

// The interaction fields of the stored (post-collision) state: its node sums, which are the
// densities the last step pulled (collision keeps each component's mass at a node), so
// that these are the fields a step would have left.
void LbModel::prepare_fields() {
  look_ahead_ = false;
  if (!multicomponent()) return;
  for (int c = 0; c < lat_.components(); c++)
    for (int k = 0; k < lat_.nz(); k++)
      for (int j = 0; j < lat_.ny(); j++)
        for (int i = 0; i < lat_.nx(); i++) {
          const std::size_t s = lat_.index(i, j, k);
          const double r = lat_.solid[s] ? 0.0 : lat_.density(s, c);
          fields_.rho[c][s] = r;
          fields_.psi[c][s] = config_.interaction.psi(r);
        }
  virtual_fluid_and_halo(nullptr);
}

void LbModel::add_half_interaction_force() {
  look_ahead_ = false;
  if (!multicomponent()) return;
  for (int k = 0; k < lat_.nz(); k++)
    for (int j = 0; j < lat_.ny(); j++)
      for (int i = 0; i < lat_.nx(); i++) {
        const std::size_t s = lat_.index(i, j, k);
        if (lat_.solid[s]) continue;
        for (int c = 0; c < lat_.components(); c++) {
          double rho = 0.0, w[3] = {0, 0, 0}, F[3];
          for (int q = 0; q < Q; q++) {
            const double f = lat_.f(q, c)[s];
            rho += f;
            for (int d = 0; d < 3; d++) w[d] += kC[q][d] * f;
          }
          if (!(rho > 0.0)) continue;
          shan_chen_force(lat_, s, c, config_.interaction, fields_, F);
          for (int d = 0; d < 3; d++) w[d] = (w[d] + 0.5 * F[d]) / rho;
          const double usq = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
          for (int q = 0; q < Q; q++)
            lat_.f(q, c)[s] = feq(q, rho, kC[q][0] * w[0] + kC[q][1] * w[1] + kC[q][2] * w[2], usq);
        }
      }
  halo_.exchange(lat_, false, grid_);
}

void LbModel::moments(std::size_t s, double *rho_c, double &rho, double *u) const {
  if (!multicomponent()) {
    node_moments(lat_, s, params_[0], rho, u);
    rho_c[0] = rho;
    return;
  }
  component_moments(lat_, s, params_, config_.interaction, fields_, rho_c, u);
  rho = 0.0;
  for (int c = 0; c < lat_.components(); c++) rho += rho_c[c];
}

std::size_t LbModel::bytes() const {
  std::size_t b = lat_.bytes();
  for (const auto &v : fields_.rho) b += v.size() * sizeof(double);
  for (const auto &v : fields_.psi) b += v.size() * sizeof(double);
  for (const auto &v : ahead_.rho) b += v.size() * sizeof(double);
  for (const auto &v : ahead_.psi) b += v.size() * sizeof(double);
  return b;
}

}  // namespace fluids::lb
