/* One SPH fluid of the SPH-DEM method (Robinson, Ramaioli & Luding 2014), host-free: what
   fix sphdem/fluid holds and pair_style sphdem and fix sphdem/couple reach through it.
   It owns
   - the options (EOS, viscosity, kernel, pressure form, h = hfactor (m/rho)^(1/3), hmax),
     with the kernel x viscosity x pressure-form loops resolved once in configure(),
   - the per-atom fields of the fluid atoms, structure of arrays over local + ghost atoms,
   - the step clock of the fluid against the DEM's steps (substeps, the density step),
   - the steps: smoothing lengths, the density-rate and Omega sums, the state update (density
     advance, porosity following, EOS), the pressure and viscous forces, the cohesion forces
     of surface tension (when asked for), the fluid's local time-step figures.
   The host hands it its atoms (AtomView) and its pair lists (a half neighbour list plus the
   fluid-boundary pairs); it keeps the host's business: arguments, communication, errors. */
#ifndef FLUIDS_CORE_SPH_MODEL_H
#define FLUIDS_CORE_SPH_MODEL_H

#include <cmath>
#include <vector>

#include "core/sph/csf.h"
#include "core/sph/eos.h"
#include "core/sph/kernels.h"
#include "core/sph/pair_frame.h"
#include "core/sph/pressure_gradient.h"
#include "core/sph/surface_tension.h"
#include "core/sph/timestep.h"

namespace fluids::sph {

enum class Viscosity { Laminar, Stress, Artificial };
enum class PressureForm { Sum, Difference };
// surface tension's sub-model: a continuum surface force at the free surface (csf.h) or the
// pairwise cohesion (surface_tension.h)
enum class TensionModel { Csf, Cohesion };
// the boundary particles' density: integrated by continuity like the liquid's (dynamic
// boundary particles), or the Shepard average of the liquid around them (eps rho0 where
// none is), which a moving contact line needs (docs/theory.md, "Contact angle")
enum class WallDensity { Continuity, Liquid };
// how boundary particles push the liquid: their pairs' pressure (the sum form over the
// particles), or a face: a force normal to the wall, set by how much of the liquid atom's
// kernel the wall fills, at the atom's own pressure (a mirror wall; docs/theory.md, "Face
// walls")
enum class WallForce { Particles, Face };

// A local liquid atom's wall face (WallForce::Face): the face's unit normal into the liquid,
// the magnitude |g_w| of the boundary particles' share of the atom's colour gradient (how much
// of its kernel the wall fills: a half space's W_1D at the atom's distance), and the walls'
// mean velocity there; gradient 0 where no boundary particle is in the atom's kernel.
struct WallFace {
  double n[3] = {0.0, 0.0, 0.0};
  double gradient = 0.0;
  double u[3] = {0.0, 0.0, 0.0};
};

struct SphOptions {
  TaitEos eos;
  double mu = 0.0;        // dynamic viscosity
  double hfactor = 1.5;   // h = hfactor (m/rho)^(1/3)
  bool tension = true;    // false: the liquid is never stretched below eps rho0
  // with tension false: what continuity takes below eps rho0 is kept as the unfilled share
  // of the atom's pores (SphFields::unfilled), which must be filled again before it builds
  // pressure (fix sphdem/fluid `unfilled yes`, docs/theory.md)
  bool unfilled = false;
  // `unfilled kernel`: the unfilled share bounded by the kernel's empty share, (1 - fill) times
  // the floor: an atom whose kernel is full of liquid has no empty pores to claim
  bool unfilled_kernel = false;
  // with tension false: the pores' capillary retention (fix sphdem/fluid `retention SIGMA
  // ANGLE DIAMETER`): the liquid in a bed holds tension down to the pores' entry pressure
  // p_c(eps) = sigma cos(theta) 6 (1 - eps)/(d eps) before it lets gas in, so its floor is
  // the density of P = -p_c(eps), not eps rho0 (retention_floor, docs/theory.md). 0: off
  double retention_sigma_cos = 0.0;  // sigma cos(theta), N/m
  double retention_diameter = 0.0;   // the grains' diameter d, m
  KernelKind kernel = KernelKind::Wendland;
  Viscosity viscosity = Viscosity::Laminar;
  double alpha = 0.0;     // artificial viscosity coefficient
  PressureForm pressure = PressureForm::Sum;
  // surface tension (pair sphdem surface_tension, contact_angle): sigma 0 is none
  double sigma = 0.0;
  double contact_angle = 90.0;  // degrees, against boundary particles
  bool wetting = false;         // CSF: impose the contact angle at the triple line (csf.h)
  TensionModel tension_model = TensionModel::Csf;
  WallDensity wall_density = WallDensity::Continuity;
  WallForce wall_force = WallForce::Particles;
  // CSF: a surface atom's pressure in the momentum equation bounded below by its Laplace
  // pressure, its continuity expansion taken back there (pair sphdem `surface_pressure laplace`)
  bool laplace_bound = false;
  // Pressure diffusion in the continuity equation (difference form only; 0: off): its
  // coefficient delta in units of h c0 (pressure_diffusion.cpp, docs/theory.md).
  double diffusion = 0.0;
  // Continuity of the mixture (fix sphdem/fluid `continuity mixture`; false: of the liquid
  // alone, the published form). The intrinsic density rho/eps changes by the divergence of
  // the mixture's volume flux eps u + q (q the grains' flux through the porosity's own
  // kernel sum, set_solid_flux()), taken with the liquid's one SPH quadrature, and the
  // superficial density follows the porosity wholly (docs/theory.md, "Mixture continuity").
  bool mixture_continuity = false;
};

// The host's atoms, local first then ghosts, in its own arrays (x, v, f: 3 per atom).
// The fluid is the atoms with fluid_bit in mask; boundary particles have wall_bit too.
struct AtomView {
  int nlocal = 0, nall = 0;
  double *const *x = nullptr;
  double *const *v = nullptr;
  double *const *f = nullptr;
  const double *mass = nullptr;
  const int *mask = nullptr;
  int fluid_bit = 0, wall_bit = 0;
  // fluid atoms whose motion a host fix prescribes (an inlet's buffer: held at the inflow
  // velocity, their forces discarded); they take no part in the grain coupling's sums and
  // stand at the reference density eps rho0 in the state update
  int held_bit = 0;
  bool fluid(int i) const { return mask[i] & fluid_bit; }
  bool held(int i) const { return mask[i] & held_bit; }
  bool wall(int i) const { return mask[i] & wall_bit; }
  bool mobile(int i) const { return (mask[i] & fluid_bit) && !(mask[i] & wall_bit); }
};

// A pair of atoms (the first local; the second is updated too when local).
struct AtomPair {
  int i, j;
};

// The pairs of one evaluation: a half neighbour list (LAMMPS's layout: ilist, numneigh,
// firstneigh; an entry's index is entry & index_mask), whose pairs count between two mobile
// atoms or two boundary particles, then the fluid-boundary pairs.
struct PairLists {
  int inum = 0;
  const int *ilist = nullptr;
  const int *numneigh = nullptr;
  int *const *firstneigh = nullptr;
  int index_mask = ~0;
  const AtomPair *wall_pairs = nullptr;
  int nwall_pairs = 0;
  // Which build of the half list this is (e.g. the step the host built it at): the model
  // re-sorts its frame of the pairs when it changes; -1 (just built, or unknown): at every
  // call.
  long long build = -1;
};

// When the fluid is evaluated against the DEM's steps. With substeps N the fluid's forces are
// evaluated at the multiples of N (always at setup) and stand for the N steps (impulses); the
// density advances by the time since the last density step.
class StepClock {
 public:
  int substeps = 1;
  bool fluid_step(long long step, bool setup) const { return substeps == 1 || setup || step % substeps == 0; }
  // the steps this evaluation stands for, up to the next fluid step
  int fluid_weight(long long step) const { return substeps == 1 ? 1 : substeps - static_cast<int>(step % substeps); }
  // A run's setup between two fluid steps: the last fluid step's impulse and density rate
  // still cover the steps to the next one.
  bool setup_inside_interval(long long step, bool setup) const {
    return substeps > 1 && setup && density_step >= 0 && step % substeps != 0;
  }
  // A DEM step began (initial_integrate) with the time step dt.
  void begin_step(double dt) {
    density_step_due = true;
    since_density_step += dt;
  }
  // A density evaluation at this step: whether the last rate advances the density (not at
  // setup, nor with no rate yet) and by what time, and the clock set to this step.
  struct Advance {
    bool due = false;
    double dt = 0.0;
  };
  Advance density_evaluation(long long step, bool setup, double dt) {
    Advance a;
    a.dt = substeps == 1 ? dt : since_density_step;
    a.due = density_step_due && density_step >= 0 && step > density_step;
    density_step_due = false;
    if (!setup_inside_interval(step, setup)) {
      density_step = step;
      since_density_step = 0.0;
    }
    return a;
  }
  void forget_rate() { density_step = -1; }  // no fluid: the next atoms start afresh

  long long density_step = -1;      // step of the last density evaluation (its rate holds since)
  double since_density_step = 0.0;  // time since then
  bool density_step_due = false;
};

// The per-atom fields (local + ghost), one array each.
struct SphFields {
  std::vector<double> rho;       // superficial density (the only evolved state)
  std::vector<double> drho;      // d rho / dt from the last evaluation
  std::vector<double> press;     // pressure
  std::vector<double> h;         // smoothing length
  std::vector<double> hinv;      // 1/h (the pair loops multiply, never divide)
  std::vector<double> pterm;     // P / (Omega rho^2), the pressure factor of the momentum equation
  std::vector<double> omega;     // variable-h correction Omega
  std::vector<double> eps;       // porosity (1 without two-way coupling)
  std::vector<double> eps_prev;  // porosity at the last density step (0: not known)
  std::vector<double> unfilled;  // `unfilled`: density below the floor eps rho0 that continuity took (>= 0)
  std::vector<double> csound;    // local sound speed
  std::vector<double> fsph;      // force of the SPH sums (pressure + viscosity), 3 per atom (x y z)
  std::vector<double> omega_sum; // sum_b m_b dW_ab/dh_a (local atoms)
  std::vector<double> fill;      // how full each local atom's kernel is (1 in the bulk)
  // continuum surface force (csf.h), with surface tension csf only
  std::vector<double> normal;    // outward unit normal (local + ghost), 0 0 0: none
  std::vector<double> colour_grad;  // g, 3 per local atom
  std::vector<double> wall_grad;    // g's share from boundary particles, 3 per local atom
  std::vector<double> colour;       // Shepard sum c per local atom
  std::vector<double> curvature;    // the interface's curvature at each local atom (0: none)
  // What the pressure diffusion reads of the last force evaluation (local atoms): the
  // corrected pressure gradient (3 per atom) and the difference form's share there, 0 where
  // the gradient was not corrected or is not known (a new or arrived atom).
  std::vector<double> grad_p;
  std::vector<double> diff_share;
  // mixture continuity: the grains' volume flux q at each atom (3 per atom, local + ghost)
  std::vector<double> solid_flux;
};

// What update_state() found wrong, for the host's error.
struct StateCheck {
  int bad = -1;           // an atom whose density became non-positive or non-finite
  int widest = -1;        // the atom with the largest h
  double hwidest = 0.0;
};

// The fluid's local figures of the stable time step (over the mobile liquid); the host
// reduces them over its ranks.
struct StepFigures {
  double hmin = 1e300, vsig = 0.0, amax = 0.0;
};

class SphModel {
 public:
  // Resolves the loops for the kernel, viscosity and pressure form.
  void configure(const SphOptions &options);
  const SphOptions &options() const { return options_; }
  const TaitEos &eos() const { return options_.eos; }
  double rho0() const { return options_.eos.rho0; }
  double mu() const { return options_.mu; }
  double support() const;  // of the kernel, in units of h
  double smoothing_length(double mass, double rho) const { return options_.hfactor * std::cbrt(mass / rho); }

  // Room for nmax atoms; new slots start as reset_atom() leaves them.
  void resize(int nmax);
  int capacity() const { return nmax_; }
  // A new atom: at rest at the reference density and porosity 1.
  void reset_atom(int i);
  void copy_atom(int from, int to);
  // An atom held at the reference superficial density eps rho0 (an inlet's buffer).
  void hold_at_reference(int i) {
    fields_.rho[i] = fields_.eps[i] * rho0();
    fields_.drho[i] = 0.0;
  }
  // Two-way coupling: the grains' porosity of every fluid atom (local + ghost) enters the EOS.
  void set_porosity(const AtomView &atoms, const double *porosity) {
    for (int i = 0; i < atoms.nall; i++)
      if (atoms.fluid(i)) fields_.eps[i] = porosity[i];
  }
  // Mixture continuity: the grains' volume flux q at every fluid atom (local + ghost, 3 per
  // atom), from the same pass as the porosity.
  void set_solid_flux(const AtomView &atoms, const double *flux) {
    for (int i = 0; i < atoms.nall; i++)
      if (atoms.fluid(i))
        for (int c = 0; c < 3; c++) fields_.solid_flux[3 * static_cast<size_t>(i) + c] = flux[3 * i + c];
  }
  SphFields &fields() { return fields_; }
  const SphFields &fields() const { return fields_; }
  StepClock &clock() { return clock_; }
  const StepClock &clock() const { return clock_; }

  // --- one evaluation, in this order (the host communicates ghosts in between) ----------
  // h and 1/h of every local atom from its mass and density.
  void smoothing_lengths(const AtomView &atoms);
  // After the ghosts got rho, eps and mass: h and 1/h of a ghost.
  void ghost_smoothing_length(int i, double mass) {
    fields_.h[i] = smoothing_length(mass, fields_.rho[i]);
    fields_.hinv[i] = 1.0 / fields_.h[i];
  }
  // d rho/dt, the Omega and fill sums of the local fluid.
  void density_rate(const AtomView &atoms, const PairLists &pairs);
  // Advances the density if due, lets the empty share of each kernel follow the porosity,
  // floors it (walls; the liquid under tension no) and derives h, P, Omega, c.
  StateCheck update_state(const AtomView &atoms, StepClock::Advance advance) {
    return (this->*update_state_)(atoms, advance);
  }
  // After the ghosts got the new state: pressure and viscous forces into fsph, added to f;
  // with surface tension, its cohesion forces added to f too (not to fsph, which is the
  // liquid's stress divergence that fix sphdem/couple reads at the grains).
  void forces(const AtomView &atoms, const PairLists &pairs);
  // The surface tension resolved in configure() (sigma 0: none).
  const SurfaceTension &surface_tension() const { return tension_; }
  // Cohesion forces alone, added to f (forces() calls it when sigma > 0).
  void cohesion_forces(const AtomView &atoms, const PairLists &pairs);
  // Continuum surface force: whether the model needs the normals pass; the pass (after the
  // ghosts got the new state including Omega), whose normals the host sends to the ghosts
  // before forces(), which adds the CSF force to f.
  bool needs_surface_normals() const { return csf_forces_ != nullptr; }
  const Csf &csf() const { return csf_; }
  // WallForce::Face: each local atom's face of the last density-rate pass (sized nlocal)
  const std::vector<WallFace> &wall_faces() const { return faces_; }
  void surface_normals(const AtomView &atoms, const PairLists &pairs) { (this->*surface_normals_)(atoms, pairs); }
  // `surface_pressure laplace` (SphOptions::laplace_bound): after the normals' exchange, the
  // curvature and the surface atoms' pressure terms bounded at their Laplace pressure; the
  // host sends the state to the ghosts before forces().
  bool bounds_surface_pressure() const { return bound_surface_pressure_ != nullptr; }
  void bound_surface_pressure(const AtomView &atoms, const PairLists &pairs) {
    (this->*bound_surface_pressure_)(atoms, pairs);
  }

  // The local figures of the stable step; weight: the steps the liquid's forces stand for.
  StepFigures step_figures(const AtomView &atoms, double weight) const;
  // The fluid's limits from the figures of all ranks (the grains' limits are the coupling's).
  StepLimits step_limits(const StepFigures &all) const;

  // The sums' pair frame (pair_frame.h) and how often it was pruned, for diagnostics.
  const PairFrame &frame() const { return frame_; }
  long long prunes() const { return prunes_; }
  // Off: the loops walk every built chunk (the same sums: tests and benchmarks compare).
  void set_frame_pruning(bool on) {
    pruning_ = on;
    prune_due_ = true;
  }

 private:
  using Loop = void (SphModel::*)(const AtomView &, const PairLists &);
  using StateLoop = StateCheck (SphModel::*)(const AtomView &, StepClock::Advance);
  template <class Kernel> void density_rate_loop(const AtomView &atoms, const PairLists &pairs);
  template <class Kernel, Viscosity V, PressureForm P> void force_loop(const AtomView &atoms, const PairLists &pairs);
  template <bool Tension> StateCheck state_loop(const AtomView &atoms, StepClock::Advance advance);
  // the liquid's floor under tension no at porosity eps (eps rho0; lower with `retention`)
  double retention_floor(double eps) const;
  template <class Kernel> void select_loops();
  template <class Kernel> void surface_normals_loop(const AtomView &atoms, const PairLists &pairs);
  template <class Kernel> void csf_force_loop(const AtomView &atoms, const PairLists &pairs);
  template <class Kernel> void curvature_loop(const AtomView &atoms, const PairLists &pairs);
  template <class Kernel> void bound_surface_pressure_loop(const AtomView &atoms, const PairLists &pairs);
  // What the density-rate sums read (State false), or the state the force sums read on top
  // (State true; Pressure: the pressure itself, for the difference form).
  template <class Kernel, bool State, bool Pressure> void pack(const AtomView &atoms);
  // Adds the pressure diffusion's share of d rho/dt (pressure_diffusion.cpp).
  template <class Kernel> void pressure_diffusion_loop(const AtomView &atoms, const PairLists &pairs);

  // Per-atom values the pair loops read, one record per atom (local + ghost). All doubles:
  // the vectorised pair loops gather every field alike.
  struct Packed {
    double x, y, z, h, hinv, vx, vy, vz, m, vol, rho, rinv, pr, cs, p;  // vol = m/rho, rinv = 1/rho
    double wall;  // 1: a boundary particle (its pairs with mobile fluid come from the wall pairs)
    double kg, kd;  // the kernel's grad_scale(1/h) and dh_scale(1/h) (kernels.h)
    // pr: P/(Omega rho), the momentum equation's pressure factor P/(Omega rho^2) times rho
  };
  // The records' storage, one array per field (structure of arrays, so that a vector of
  // neighbours' fields is one gather with unit scale); operator[] reads one atom's record,
  // of which the compiler loads only the fields a loop uses.
  struct PackedArrays {
    double *x, *y, *z, *h, *hinv, *vx, *vy, *vz, *m, *vol, *rho, *rinv, *pr, *cs, *p, *wall, *kg, *kd;
    Packed operator[](int i) const {
      return {x[i], y[i],   z[i],   h[i],    hinv[i], vx[i], vy[i], vz[i],  m[i],
              vol[i], rho[i], rinv[i], pr[i], cs[i], p[i],  wall[i], kg[i], kd[i]};
    }
  };
  // The difference form's per-local-atom state: the atom's share of that form, the moment
  // matrix and the uncorrected gradient sum_b V_b (P_b - P_a) grad W.
  struct DifferenceSums {
    double share = 0.0;
    Moment moment;
    double grad[3] = {0.0, 0.0, 0.0};
  };

  SphOptions options_;
  Loop density_rate_ = nullptr, forces_ = nullptr, cohesion_ = nullptr, diffusion_ = nullptr;
  SurfaceTension tension_;
  Csf csf_;
  // wall_density liquid: per local boundary particle, sum_f V_f W rho_f/eps_f and sum_f V_f W
  // over its liquid neighbours f (the density-rate pass), for the state update
  std::vector<double> wall_liquid_rho_, wall_liquid_weight_;
  // WallForce::Face: the faces of the local liquid (the density-rate pass), and the walls'
  // Shepard weight per local atom while they are summed
  std::vector<WallFace> faces_;
  std::vector<double> wall_face_share_;
  template <class Kernel> void face_sums(const AtomView &atoms, const PairLists &pairs);
  Loop surface_normals_ = nullptr, csf_forces_ = nullptr, bound_surface_pressure_ = nullptr;
  bool curvature_fresh_ = false;  // this evaluation's curvature is computed (forces() uses it)
  double advanced_dt_ = 0.0;      // the time the last state update advanced the density by
  // the curvature's sums per local atom: M (3x3, row-major) and the symmetric L (csf.h)
  struct CurvatureSums {
    double M[9];
    double L[6];
  };
  std::vector<CurvatureSums> csums_;
  // position, spacing cbrt(m/rho0) and wall flag per atom, for the cohesion loop
  struct CohesionPacked {
    double x, y, z, dx;
    bool wall;
  };
  std::vector<CohesionPacked> cpacked_;
  StateLoop update_state_ = nullptr;
  SphFields fields_;
  StepClock clock_;
  int nmax_ = 0;
  template <class Kernel, bool State, bool Pressure, bool Motion>
  void write_record(PackedArrays &p, int k, const AtomView &atoms, int i) const;
  template <class Kernel, bool State> void derive_records(PackedArrays &p, int n) const;
  template <class Slot> void mixture_fluxes(PackedArrays &p, int n, Slot atom) const;
  std::vector<double> packed_storage_;  // the PackedArrays' fields, capacity each
  PackedArrays packed_{};
  size_t packed_capacity_ = 0;
  // The list's pairs in cell-ordered chunks (pair_frame.h), the records in its slot order
  // (with `width` padding slots after the last) and the partners' per-slot sums; the frame
  // is re-sorted when the host's list changes (frame_key_).
  struct FrameKey {
    long long build = -2;
    const int *ilist = nullptr;
    int inum = -1, nlocal = -1, nall = -1;
    bool operator==(const FrameKey &o) const {
      return build == o.build && ilist == o.ilist && inum == o.inum && nlocal == o.nlocal && nall == o.nall;
    }
  };
  void update_frame(const AtomView &atoms, const PairLists &pairs);
  template <class Kernel, bool State> void pack_frame(const AtomView &atoms, bool motion);
  // The frame's pruned chunks stand while no atom moved farther than prune_move_ from its
  // position at the prune (prune_x_: x, y, z arrays in slot order) and no h grew past
  // prune_h_: a pair left out was then farther apart than the kernel's reach for
  // prune_h_ plus twice prune_move_, so it still lies beyond both supports. Else (or after
  // a build) the frame is pruned again, at the widest h now plus a growth allowance.
  void keep_pruned(double hmax, double moved2);
  PairFrame frame_;
  FrameKey frame_key_;
  double frame_spacing_ = 1.0;
  std::vector<double> prune_x_;
  double prune_h_ = 0.0, prune_move_ = 0.0;
  bool prune_due_ = true, pruning_ = true;
  // the density-rate pass of this evaluation sorted (if due) and packed the frame; forces()
  // reuses it (at a step the host rebuilt its list, the frame is built once, not twice)
  bool frame_fresh_ = false;
  long long prunes_ = 0;
  std::vector<double> framed_storage_, frame_sums_;
  PackedArrays framed_{};
  std::vector<DifferenceSums> diff_;
  std::vector<double> diffusion_p_, diffusion_rate_;  // the diffusion's pressures and dP/dt
};

}  // namespace fluids::sph

#endif
