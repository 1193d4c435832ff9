/* One lattice Boltzmann system on this rank's block: what the host adapter (fix lbm/fluid)
   hands over once it has parsed the script and mapped the box. It owns
   - the unit conversion (LbUnits),
   - the components: their relaxation times and, with several, the Shan-Chen interaction,
   - the geometry shared by them (Lattice::solid, the wall links, the wall nodes' virtual
     fluid for the interaction) and the per-node fields of the staged step,
   - the sub-models resolved once (collision operator x forcing), and
   - the order of one LB step, step(), with the hooks of a grain coupling.
   The adapter keeps the host's business: arguments, regions, output, restart files, errors. */
#ifndef FLUIDS_CORE_LB_MODEL_H
#define FLUIDS_CORE_LB_MODEL_H

#include <string>
#include <vector>

#include "core/lb/collision.h"
#include "core/lb/halo.h"
#include "core/lb/lattice.h"
#include "core/lb/shan_chen.h"
#include "core/lb/stream_collide.h"

namespace fluids::lb {

// Script units per lattice unit: spacing dx, LB time step dt, reference density rho
// (lattice density 1).
struct LbUnits {
  double dx = 1.0, dt = 1.0, rho = 1.0;
  double velocity() const { return dx / dt; }
  double mass() const { return rho * dx * dx * dx; }
  // a body acceleration in lattice units
  double lattice_acceleration(double a) const { return a * dt * dt / dx; }
  // relaxation time of a kinematic viscosity nu: nu = c_s^2 (tau - 1/2) dx^2/dt
  double tau(double nu) const { return 0.5 + 3.0 * nu * dt / (dx * dx); }
};

// One fluid component as the script gives it (script units).
struct ComponentSpec {
  std::string name;
  double nu = 0.0;   // kinematic viscosity
  double rho = 0.0;  // bulk density it fills the box with (before init regions)
};

struct LbConfig {
  LbUnits units;
  CollisionKind collision = CollisionKind::Bgk;
  double magic = 3.0 / 16.0;      // TRT's Lambda
  std::vector<ComponentSpec> components;  // one: a single fluid
  double accel[3] = {0, 0, 0};    // body acceleration, script units
  ShanChen interaction;           // with several components (G in lattice units)
  // how the populations are stored (lattice.h): in place by default; TwoBuffers gives the
  // same bits with twice the memory (the unit tests' reference for the in-place step)
  PopulationLayout layout = PopulationLayout::InPlace;
};

// What a coupling of resolved grains does inside a step (fix lbm/couple/ladd).
class GrainHooks {
 public:
  virtual ~GrainHooks() = default;
  // cover and uncover nodes; true if an uncovered node needs its halo neighbours current
  virtual bool map_grains(Lattice &lat) = 0;
  virtual void refill_grains(Lattice &lat) = 0;
  virtual void bounce_grains(Lattice &lat) = 0;
  // with several components: the grains' virtual fluid (after the rho_c halo exchange,
  // before the psi_c one), and the interaction's force on the grains (after it)
  virtual void grain_virtual_fluid(const Lattice &, const ShanChen &, ComponentFields &) {}
  virtual void grain_interaction(const Lattice &, const ShanChen &, const ComponentFields &) {}
};

class LbModel {
 public:
  // Resolves the sub-models; the taus it derives are in tau(c) (the adapter checks them).
  void configure(const LbConfig &config);
  // This rank's block (nodes) and its place on the process grid.
  void resize(int nx, int ny, int nz, const ProcessGrid &grid);
  // After the solid flags (walls, obstacles) are set: wall links, and the wall nodes whose
  // virtual fluid the interaction needs. wall_velocity: 3 per storage node, lattice units
  // (nullptr: every wall at rest).
  void set_geometry(const std::vector<double> *wall_velocity);

  Lattice &lattice() { return lat_; }
  const Lattice &lattice() const { return lat_; }
  const LbConfig &config() const { return config_; }
  const LbUnits &units() const { return config_.units; }
  int components() const { return lat_.components(); }
  bool multicomponent() const { return lat_.components() > 1; }
  double tau(int c) const { return 1.0 / params_[c].omega; }
  const CollisionParams &params(int c = 0) const { return params_[c]; }
  // lattice body acceleration (the same for every component)
  const double *accel() const { return params_[0].accel; }

  // One LB step: the grains' covering, the halo, bounce-back on walls and grains, the
  // interaction's fields, stream and collide, swap. With several components it looks
  // stage 1 of the next step ahead (shan_chen.h); the grains' hooks may change solid flags
  // and populations inside a step only (map, refill, bounce), which it accounts for.
  void step(GrainHooks *grains);
  // Forget the look-ahead, so that the next step pulls every node itself: for whoever
  // changes populations or solid flags between two steps outside the grains' hooks
  // (configure(), resize(), set_geometry(), prepare_fields() and
  // add_half_interaction_force() do it themselves).
  void discard_look_ahead() { look_ahead_ = false; }
  // The interaction's fields of the present state (after the populations were set or read
  // back), so that moments() of that state is complete; a no-op with one component.
  void prepare_fields();
  // A state set up at equilibrium (f_eq of each component's density and velocity, the
  // body force's half already in the velocity) gets the half of the interaction force that
  // post-collision populations carry, so that its fluid velocity is the one set up; then
  // the halo is exchanged. After prepare_fields(); a no-op with one component.
  void add_half_interaction_force();

  // Moments of owned fluid node s: each component's density into rho_c (components()
  // values), the total density and the fluid velocity (lattice units).
  void moments(std::size_t s, double *rho_c, double &rho, double *u) const;

  HaloExchange &halo() { return halo_; }
  const ProcessGrid &grid() const { return grid_; }
  const ComponentFields &fields() const { return fields_; }

  // seconds spent in step() and, of them, in the grain hooks
  double step_seconds = 0.0, grain_seconds = 0.0;

  std::size_t bytes() const;

 private:
  void interaction_fields(GrainHooks *grains);
  void virtual_fluid_and_halo(GrainHooks *grains);
  LbConfig config_;
  Lattice lat_;
  ProcessGrid grid_;
  HaloExchange halo_;
  std::vector<CollisionParams> params_{1};
  std::vector<BoundaryLink> links_;
  SurfaceNodes surface_;
  bool any_surface_ = false;  // on any rank: the rho halo exchange is needed only then
  ComponentFields fields_;
  // the look-ahead of stage 1: the next step's fields of the nodes outside pull_spans_,
  // valid while look_ahead_ is set; wrap_x_: this rank alone along a periodic x
  ComponentFields ahead_;
  std::vector<PullSpan> pull_spans_;
  // per storage node, 1 where the step pulls stage 1 itself: for this step's geometry and,
  // with grains, for the last step's (whose collision made the look-ahead)
  std::vector<std::uint8_t> pull_mask_, last_pull_mask_;
  bool look_ahead_ = false, wrap_x_ = false;
  using SingleStep = void (*)(Lattice &, const CollisionParams &);
  using MultiStep = void (*)(Lattice &, const std::vector<CollisionParams> &, const ShanChen &,
                             const ComponentFields &, ComponentFields *, bool);
  SingleStep single_step_ = nullptr;
  MultiStep multi_step_ = nullptr;
};

}  // namespace fluids::lb

#endif
