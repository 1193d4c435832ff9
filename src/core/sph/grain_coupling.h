/* The grain side of the SPH-DEM method (Robinson, Ramaioli & Luding 2014, eqs. 6, 13, 14),
   host-free: what fix sphdem/couple holds. It owns
   - the coupling's options (drag law, local, mean or residual reaction, kernel and its width
     h_c, the porosity floor), with the drag x reaction and the kernel resolved once in
     configure(),
   - the frame: the fluid atoms that can meet a grain, in four parts (local liquid, ghost
     liquid, local wet walls, ghost wet walls), each binned in a cell list (cell_list.h) and
     kept in its cell order, and each grain's candidates as runs of consecutive slots,
   - this step's pairs within the support (slot and kernel value), and the Shepard sums,
   - the passes: the porosity of the fluid atoms from the grains' volumes, the Shepard
     interpolation at the grains (velocity, porosity, -grad P + div tau), the drag law and the
     fluid force on each grain, the equal and opposite reaction on the liquid, the grains'
     drag relaxation limit.
   The host hands it its atoms (AtomView, the grains' bit and radii), the fluid model (its
   fields and constants) and the per-atom arrays it keeps for LIGGGHTS (GrainArrays: it
   grows, migrates, restarts and communicates them); it keeps communication, the wet-wall
   flags, reductions over ranks, output and errors. */
#ifndef FLUIDS_CORE_SPH_GRAIN_COUPLING_H
#define FLUIDS_CORE_SPH_GRAIN_COUPLING_H

#include <vector>

#include "core/sph/capillary.h"
#include "core/sph/cell_list.h"
#include "core/sph/csf.h"
#include "core/sph/drag.h"
#include "core/sph/kernels.h"
#include "core/sph/model.h"

namespace fluids::sph {

// How the grains' force returns to the liquid (docs/theory.md, "Reaction (two-way)"):
// - Local: each liquid atom is braked by its own slip against the grain (the default),
// - Mean: the grain's force spread by W_aj/S_j alone (the published eq. 14),
// - Residual: as Local, but the friction acts on the liquid velocity's residual about its
//   weighted linear fit over the grain's kernel, so that a flow linear across a kernel is
//   not damped (no coupling viscosity) while the particle-scale motion still is.
enum class ReactionKind { Local, Mean, Residual };

struct CouplingOptions {
  DragKind drag = DragKind::Stokes;
  bool two_way = true;
  ReactionKind reaction = ReactionKind::Local;
  KernelKind kernel = KernelKind::Wendland;
  double hc = -1.0;     // coupling kernel smoothing length (the host may set it later: set_width)
  double epsmin = 0.37; // porosity floor (the authors' clamp)
  CapillaryOptions capillary;  // the pores' own suction (capillary.h); off by default
  // The drag at partial saturation (relative_drag below): Irmay's relative permeability
  // k_r = s^3, s the wetted fraction of the grain's kernel; off by default
  bool relative_permeability = false;
};

// The coupled grains among the host's atoms: those with bit in AtomView::mask; their masses
// are AtomView::mass.
struct GrainView {
  int bit = 0;
  const double *radius = nullptr;
  const int *type = nullptr;  // atom types (1..n): needed only for per-type contact angles
};

// Per-atom arrays over local + ghost atoms that the host keeps (LIGGGHTS migrates and
// restarts them, and the host communicates them between the passes).
struct GrainArrays {
  double *porosity = nullptr;           // per fluid atom: from the grains' volumes
  double *const *out = nullptr;         // per grain, kOutCols: fx fy fz (total), dfx dfy dfz (drag), eps, ux uy uz,
                                        // cfx cfy cfz (capillary), ifx ify ifz (interface), phi (chi)
  double *const *reaction = nullptr;    // per grain, reaction_cols(): f_j/S_j (3), chi beta/S_j, u_j (3), c_j (capillary),
                                        // e_j/(1 - S_wall,j) (interface), w_j (surface); with the residual
                                        // reaction also G_j (9, row-major) and x-bar_j - x_j (3)
  double *const *state = nullptr;       // per grain, kStateCols (see below)
};

// One fluid step of the grains' side.
struct GrainStep {
  long long step = 0;   // the DEM step
  int substeps = 1;     // the fluid's substeps (its step is substeps DEM steps)
  double weight = 1.0;  // the DEM steps the grains' fluid force stands for
  double dt = 0.0;      // the timestep (s); the fluid's is substeps of it (bounds relative_drag)
  bool setup = false;   // a run's setup: repeats this step's force where the state holds it
};

// This rank's figures of the grain-force pass; the host reduces them over its ranks.
// The liquid's free surface as the CSF sees it (local atoms, from the SPH sums of this step):
// the colour gradient g, the outward normal (0 0 0 where none), the Shepard colour and h,
// and the kernel's colour profile, which places the interface depth(c) h outside an atom
// along its normal.
struct LiquidSurface {
  const double *colour_grad = nullptr, *normal = nullptr, *colour = nullptr, *h = nullptr;
  const CsfProfile *profile = nullptr;
};

struct GrainFigures {
  double total[3] = {0.0, 0.0, 0.0};  // fluid force on the local grains
  double umax = 0.0;                  // largest interpolated fluid speed at a grain
  double rate = 0.0;                  // largest beta (1/m_p + (1-eps)/(eps rho_f V_p))
  double emin = 1.0;                  // smallest interpolated porosity at a grain
};

// Wetted fraction of a grain's coupling kernel: the fluid's share S of the room that is not
// wall, 1 - S_wall (boundary particles fill the wall side of the kernel). A grain in the
// liquid next to a wall is fully wetted; one at a free surface or beside a thin jet in a
// dry bed is wetted by S alone. With f_j = chi F_j and the reaction F_j chi/S W_aj V_a, the
// liquid feels the full local drag density of the grains wherever it is.
inline double immersion(double S, double S_wall) {
  const double room = 1.0 - S_wall;
  if (room <= 1e-12) return S > 0.0 ? 1.0 : 0.0;
  const double chi = S / room;
  return chi > 1.0 ? 1.0 : chi;
}

// Drag coefficient of a grain in liquid of saturation s (docs/theory.md, "Relative
// permeability"): in Darcy's law for a partly saturated bed the liquid's drag per bulk volume
// is the saturated one times s^2/k_r(s); Irmay's k_r = s^3 (Kozeny's hydraulic radius of the
// liquid's share s of the pores, the grains' whole surface wetted) makes it 1/s, i.e. 1/s^2
// per unit of liquid. The coupling's drag is chi beta per grain (chi the wetted fraction of
// its kernel: the saturated drag per unit of liquid), so the grain's coefficient is
// chi beta/s^2, with s the saturation of the pores next to the grain (GrainCoupling's
// saturation pass). Liquid at low saturation is then held: its relaxation rate to the
// grains' velocity, r = gamma (1/m_p + (1 - eps)/(chi eps rho_f V_p)) (the grain and the
// liquid chi eps rho_f V_p/(1 - eps) of its kernel), grows like 1/s^2, and beyond
// r dt = kHeldRate the liquid comes to the grains' velocity within a few steps whatever the
// rate; there the coefficient is held at r dt = kHeldRate, half the explicit drag's stability
// bound with the half-step slip extrapolation (r dt < 1). Returns gamma, and the rate in `rate`.
constexpr double kHeldRate = 0.5;
constexpr double kDrySaturation = 1e-9;  // below it the pores next to a grain hold no liquid
inline double relative_drag(double chi_beta, double s, double chi, double eps, double rho_f, double volume,
                            double grain_mass, double dt, double &rate) {
  const double sat = s > kDrySaturation ? s : kDrySaturation;
  double gamma = chi_beta / (sat * sat);
  rate = gamma * (1.0 / grain_mass + (1.0 - eps) / (chi * eps * rho_f * volume));
  if (dt > 0.0 && rate * dt > kHeldRate) {
    gamma *= kHeldRate / (rate * dt);
    rate = kHeldRate / dt;
  }
  return gamma;
}

class GrainCoupling {
 public:
  static constexpr int kOutCols = 17, kReactionCols = 10;
  static constexpr int kOutCapillary = 10, kReactionWetting = 7;
  // the grains' interface force (3) and the liquid's share phi of the grain's kernel (the
  // wetted fraction chi), and the interface coefficient for the liquid's side
  static constexpr int kOutInterface = 13, kOutPhi = 16, kReactionInterface = 8;
  // the share of the grain's wetting reaction that acts on the liquid's surface (the interface
  // weight w_j; 0 without the interface): see capillary_reaction_pass
  static constexpr int kReactionSurface = 9;
  // `reaction residual`: the liquid's weighted least-squares velocity gradient over the
  // grain's kernel, G_j[c][d] = du_c/dx_d (row-major, 0 where the fit falls back to the local
  // reaction), and the kernel's Shepard centroid relative to the grain, x-bar_j - x_j (an
  // offset, so that a ghost grain's periodic image places it right); only the residual
  // reaction allocates and communicates them (reaction_cols())
  static constexpr int kReactionGradient = 10, kReactionCentroid = 19, kResidualReactionCols = 22;
  // The residual fit's degenerate kernels, where it falls back to the local reaction (G = 0):
  // fewer than kResidualMinAtoms effective liquid atoms n_eff = S^2/sum (V W)^2 (the fit has
  // four unknowns per component, the mean and the gradient; at n_eff = 4 it passes through
  // every atom and leaves no residual to brake, and with few more it takes most of the random
  // motion as a gradient), or liquid spread along some direction by a variance below
  // kResidualMinSpread h_c^2 (a sheet: the gradient across it is not determined; the full
  // Wendland kernel's is 0.267 h_c^2 per direction, a half kernel's at a wall or surface
  // ~0.1 h_c^2, two planes of atoms a spacing h_c/1.5 apart 0.11 h_c^2, a single plane 0 to
  // its disorder).
  static constexpr double kResidualMinAtoms = 8.0, kResidualMinSpread = 2.5e-3;
  // The reaction columns the options need: the residual reaction's gradient and centroid
  // only where it is chosen (a scene pays only for what it asks for).
  static int reaction_cols(const CouplingOptions &options) {
    return options.reaction == ReactionKind::Residual ? kResidualReactionCols : kReactionCols;
  }
  int reaction_cols() const { return reaction_cols(options_); }
  // per grain state: the slip of the last fluid step and that step's number; with substeps
  // the sum of the grain's velocities since then and their count; the fluid step's before
  // that (slip and number), so that a run's setup can make the last step's force again
  static constexpr int kSlip = 0, kSlipStep = 3, kVelocitySum = 4, kVelocityCount = 7, kSlipBefore = 8,
                       kSlipBeforeStep = 11, kStateCols = 12;
  // the step of a slip not known yet: matches no step (not even step 0 - 1, a first run's
  // setup at step 0, which would read it as the previous step's and extrapolate from zero)
  static constexpr double kNoStep = -1e300;
  // the Shepard sums per local grain: S, eps S, (u S)[3], (g S)[3], S_wall
  static constexpr int kSums = 9, kSumWall = 8;

  // Resolves the kernel and the drag x reaction passes; rho0, the liquid's reference density,
  // gives the liquid atoms' volumes m/rho0 for the capillary sub-model.
  void configure(const CouplingOptions &options, double rho0 = 1.0);
  const CouplingOptions &options() const { return options_; }
  void set_width(double hc) { options_.hc = hc; }
  double hc() const { return options_.hc; }
  // the candidates' search radius: the kernel's support plus the host's neighbour skin
  // (atoms move up to skin/2 between two frame builds)
  double reach(double skin) const { return support_ * options_.hc + skin; }

  // A new grain slot: no output, no reaction (its reaction_cols columns), no slip yet.
  static void reset_grain(double *out, double *reaction, double *state, int reaction_cols = kReactionCols);

  // --- the frame, built when the host re-neighbours ---------------------------------------
  // wet_wall[i] > 0: boundary particle i is next to mobile fluid (in its sums).
  void build_frame(const AtomView &atoms, const GrainView &grains, const double *wet_wall, double skin);
  void clear();  // no fluid: no frame, no pairs
  int frame_size() const { return static_cast<int>(frame_.size()); }

  // --- the passes of one fluid step, in this order ---------------------------------------
  // eps_a = max(1 - sum_j W(r_aj, h_c) V_j, epsmin) of the local fluid (eq. 6), 1 where no
  // grain is near; lists this step's pairs within the support for the passes below.
  void porosity(const AtomView &atoms, const GrainView &grains, double *porosity) {
    (this->*porosity_)(atoms, grains, porosity);
  }
  // After porosity(): the grains' volume flux through the same kernel sum,
  // q_a = sum_j W(r_aj, h_c) V_j v_j (3 per atom), of the local fluid (0 where no grain is
  // near). Its divergence is the rate at which the grains empty the pores,
  // d eps/dt = div q at a fixed point, and continuity's mixture form reads it
  // (SphOptions::mixture_continuity, docs/theory.md, "Mixture continuity").
  void solid_flux(const AtomView &atoms, const GrainView &grains, double *flux) const;
  // Substeps: the grains' velocities summed over the DEM steps since the last fluid step.
  void add_grain_velocities(const AtomView &atoms, const GrainView &grains, double *const *state) const;
  // After the ghosts got the porosity and fsph: the Shepard sums at each local grain, its
  // drag and fluid force (eq. 13), added to f weighted, and its outputs and reaction
  // coefficients.
  // With capillarity, each grain's wetting force (capillary.h) is added to its force and
  // output, and its coefficient c_j to its reaction coefficients; with the interface too, the
  // force of the grain's liquid-gas interface energy (capillary.h, interface_grain_pass).
  GrainFigures grain_forces(const AtomView &atoms, const GrainView &grains, const SphModel &fluid,
                            const GrainArrays &arrays, const GrainStep &step) {
    if (options_.relative_permeability) (this->*saturation_)(atoms, grains, fluid);
    GrainFigures figures = (this->*grain_forces_)(atoms, grains, fluid, arrays, step);
    if (options_.capillary.on) (this->*capillary_grains_)(atoms, grains, arrays, step.weight, figures);
    if (options_.capillary.on && options_.capillary.interface)
      (this->*interface_grains_)(atoms, grains, arrays, step.weight, figures);
    return figures;
  }
  // After the ghost grains got their reaction coefficients: the equal and opposite reaction
  // on the local liquid (eq. 14, in the chosen ReactionKind's form; the residual form reads
  // each grain's G_j and x-bar_j from its reaction columns), subtracted from f; with
  // capillarity, the liquid's side of the wetting forces, and with the interface, of the
  // interface forces.
  //
  // With `interface yes` and the liquid's colour gradient g (the CSF's, pair sphdem
  // surface_tension; nullptr without it), the grains' wetting (its share w_j) and interface
  // energy act on the liquid as a pressure on its free surface, 2 Phi_a V_a g_a with
  // Phi_a = E'_j W_aj (docs/theory.md, "A grain at the liquid's free surface"), instead of the
  // kernel form, whose interior part an incompressible liquid takes up as the suction -Phi.
  // Phi_a is taken at the interface above atom a (depth(c_a) h_a along its normal), where the
  // surface pressure acts, not at the atom up to two spacings inside it.
  // The surface sum is minus the grain's force only to its discretisation, so the difference
  // D_j = sum_a (kernel form - surface form) and the weight Q_j = sum_a V_a W_aj of each grain
  // slot (local and ghost) are summed over this rank's liquid into surface_sums (kSurfaceSums
  // per atom, all atoms); the host adds the ghost slots' sums into their owners', sends the
  // totals back to the ghosts, and surface_residual() then gives each liquid atom
  // D_j V_a W_aj/Q_j: the liquid's total is again exactly minus the grains'.
  void reaction(const AtomView &atoms, const double *const *reaction, const LiquidSurface *surface = nullptr,
                double *surface_sums = nullptr);
  static constexpr int kSurfaceSums = 4;
  void surface_residual(const AtomView &atoms, const double *surface_sums);

  // The smallest raw porosity 1 - sum_j W V_j over the local liquid at the last porosity pass
  // (before the epsmin floor; 1 where no grain is near): below epsmin the liquid there sees
  // the clamp while the grains fill 1 - raw of it.
  double min_raw_porosity() const { return min_raw_porosity_; }

  // Smallest drag relaxation limit t_d/5 over the local grains, t_d = rho_p d^2/(18 mu).
  double drag_time_limit(const AtomView &atoms, const GrainView &grains, double mu) const;

  // With relative_permeability: the saturation of the pores next to local grain j at the
  // last grain-force pass, the liquid's share of the room that is not wall in a kernel of
  // width min(d_j, h_c) (its nearest neighbours' pores).
  double saturation(int j) const { return saturation_s_[j]; }
  // The Shepard sums of local grain j from the last grain-force pass (kSums values).
  const double *sums(int j) const { return &grain_sums_[static_cast<size_t>(kSums) * j]; }
  // `reaction residual`: the local grains whose fit fell back to the local reaction at the
  // last grain-force pass (too few atoms, or a sheet of liquid)
  int residual_fallbacks() const { return residual_fallbacks_; }
  double memory_usage() const;

 private:
  enum FramePart { kLocalLiquid, kGhostLiquid, kLocalWall, kGhostWall, kParts };
  using PorosityPass = void (GrainCoupling::*)(const AtomView &, const GrainView &, double *);
  using ForcePass = GrainFigures (GrainCoupling::*)(const AtomView &, const GrainView &, const SphModel &,
                                                    const GrainArrays &, const GrainStep &);
  template <class Kernel> void porosity_pass(const AtomView &atoms, const GrainView &grains, double *porosity);
  template <class Drag, ReactionKind Reaction>
  GrainFigures grain_force_pass(const AtomView &atoms, const GrainView &grains, const SphModel &fluid,
                                const GrainArrays &arrays, const GrainStep &step);
  template <class Drag> void select_force_pass();
  using CapillaryGrainPass = void (GrainCoupling::*)(const AtomView &, const GrainView &, const GrainArrays &, double,
                                                     GrainFigures &);
  using CapillaryReactionPass = void (GrainCoupling::*)(const AtomView &, const double *const *,
                                                        const LiquidSurface *, double *);
  template <class Kernel>
  void capillary_grain_pass(const AtomView &atoms, const GrainView &grains, const GrainArrays &arrays, double weight,
                            GrainFigures &figures);
  template <class Kernel>
  void capillary_reaction_pass(const AtomView &atoms, const double *const *reaction,
                               const LiquidSurface *liquid_surface, double *surface_sums);
  template <class Kernel>
  void interface_grain_pass(const AtomView &atoms, const GrainView &grains, const GrainArrays &arrays, double weight,
                            GrainFigures &figures);
  using SaturationPass = void (GrainCoupling::*)(const AtomView &, const GrainView &, const SphModel &);
  template <class Kernel> void saturation_pass(const AtomView &atoms, const GrainView &grains, const SphModel &fluid);
  template <class Keep> void collect(const AtomView &atoms, int from, int to, Keep keep, FramePart part, double cell);

  CouplingOptions options_;
  double support_ = WendlandC2::support;
  PorosityPass porosity_ = nullptr;
  ForcePass grain_forces_ = nullptr;
  CapillaryGrainPass capillary_grains_ = nullptr;
  CapillaryReactionPass capillary_reaction_ = nullptr;
  CapillaryGrainPass interface_grains_ = nullptr;
  SaturationPass saturation_ = nullptr;
  std::vector<double> saturation_s_;  // relative_permeability: per local grain, its pores' saturation

  // The frame: each part binned in a cell list and kept in its cell order. A grain's
  // candidates are then runs of consecutive slots (a row of cells each), and each pass first
  // packs what it reads of the atoms into slot order: one gather per atom instead of one per
  // pair, and unit-stride loops over the pairs.
  std::vector<int> part_atoms_[kParts];
  std::vector<const double *> part_x_[kParts];
  CellList part_cells_[kParts];
  int part_begin_[kParts + 1] = {0, 0, 0, 0, 0};  // the parts' first slots
  std::vector<int> frame_;         // the atom of each slot
  std::vector<double> frame_x_;    // positions: all x, then all y, then all z
  std::vector<double> frame_q_;    // for the grain sums, kFrameQ per slot: V, V eps, V v (3), fsph (3)
  std::vector<double> frame_sum_;  // per slot: the solid volume of the porosity pass, the reaction's force (3)
  static constexpr int kFrameQ = 8;
  // `reaction residual`: the fit's sums per local grain (kResidualSums, residual_fit)
  std::vector<double> residual_sums_;
  static constexpr int kResidualSums = 19;
  bool residual_fit(const double *sums, const double *grain_sums, double *reaction) const;
  void residual_reaction(const AtomView &atoms, const double *const *reaction);
  // Candidates of each grain within the support + skin, found when the host re-neighbours
  // (atom indices change only then, and no atom moves more than skin/2 in between): the
  // per-step passes evaluate the kernel on these runs only, like a Verlet list. Grain-major,
  // so that a pass keeps one grain's position and sums in registers. A segment's runs
  // runs_[begin, end) come in three groups: local liquid [begin, ghost), ghost liquid
  // [ghost, walls) (a local grain's only: ghost-ghost pairs touch nothing local) and wet
  // boundary particles [walls, end).
  struct Run {
    int begin, end;  // slots
  };
  struct GrainSegment {
    int grain, begin, ghost, walls, end;
  };
  std::vector<Run> runs_;
  std::vector<GrainSegment> segments_;
  // W(r, h_c) over one run at this step's positions (0 beyond the support)
  template <class Kernel> const double *run_weights(const Run &run, const double *grain_x);
  std::vector<double> run_w_;
  // The pairs within the support at this step, found by the porosity pass and walked by the
  // grain-force and reaction passes (which see the same positions): slot and kernel value,
  // per segment in the same three groups as its runs, pairs_[segment] their bounds.
  std::vector<int> pair_slot_;
  std::vector<double> pair_w_;
  struct PairRange {
    int begin, ghost, walls, end;
  };
  std::vector<PairRange> pairs_;
  std::vector<double> grain_sums_;  // per local grain: kSums
  double rho0_ = 1.0;
  std::vector<double> wetting_weight_;  // capillary: per liquid slot v/eps^2 (0 at the porosity floor)
  std::vector<double> wetting_volume_;  // capillary: per liquid slot v/eps (0 at the porosity floor)
  double min_raw_porosity_ = 1.0;
  int residual_fallbacks_ = 0;
};

}  // namespace fluids::sph

#endif
