/* fix lbm/fluid: a D3Q19 lattice Boltzmann fluid spanning the LIGGGHTS box, decomposed
   exactly like LIGGGHTS's subdomains: one fluid, or several components coupled by the
   Shan-Chen interaction. This adapter parses the script, maps the box, boundaries and
   regions onto the lattice and hands them to the host-free model (src/core/lb/model.h),
   which owns the units, components, geometry and the order of a step; output, restart
   files and the stability guard's errors live here. */
#ifdef FIX_CLASS

FixStyle(lbm/fluid,FixLbmFluid)

#else

#ifndef LMP_FIX_LBM_FLUID_H
#define LMP_FIX_LBM_FLUID_H

#include <string>
#include <vector>

#include "fix.h"
#include "core/lb/collision.h"
#include "core/lb/halo.h"
#include "core/lb/lattice.h"
#include "core/lb/model.h"
#include "lbm_meshes.h"
#include "progress.h"

namespace LAMMPS_NS {

class FixLbmFluid : public Fix {
 public:
  FixLbmFluid(class LAMMPS *, int, char **);
  ~FixLbmFluid();
  int setmask();
  void init();
  void setup(int);
  void post_force(int);
  void post_run();
  double compute_vector(int);
  int modify_param(int, char **);
  void write_restart(FILE *);
  void restart(char *);
  void write_restart_file(char *);
  double memory_usage();

  // for fix lbm/couple/ladd: units and this rank's block
  const fluids::lb::Lattice &lattice() const { return model_.lattice(); }
  int components() const { return static_cast<int>(components_.size()); }
  // component c's name and the density it fills the box with (lattice units); the index of
  // a component by name (-1: none)
  const std::string &component_name(int c) const { return components_[c].name; }
  double component_density(int c) const { return components_[c].rho / rho_ref_; }
  double component_nu(int c) const { return components_[c].nu; }  // script units
  int component_index(const char *name) const;
  // the interaction and its per-node fields as the last LB step left them
  const fluids::lb::ShanChen &interaction() const { return model_.config().interaction; }
  const fluids::lb::ComponentFields &interaction_fields() const { return model_.fields(); }
  // one coupling per lattice (its group may hold every grain); false if another is attached
  bool attach_particles(class FixLbmCoupleLadd *c) {
    if (particles_ && particles_ != c) return false;
    particles_ = c;
    return true;
  }
  const class FixLbmCoupleLadd *particles() const { return particles_; }
  double dx() const { return dx_; }
  double dt_lb() const { return dt_lb_; }
  double rho_ref() const { return rho_ref_; }
  double tau() const { return tau_; }
  int node_lo(int d) const { return lo_[d]; }
  int nodes(int d) const { return N_[d]; }
  int every() const { return every_; }
  int substeps() const { return substeps_; }
  double mach_max() const { return mach_max_; }
  double nu() const { return nu_; }
  bool is_trt() const { return kind_ == fluids::lb::CollisionKind::Trt; }
  // velocity of the wall at box face f (0 xlo, 1 xhi, ..., 5 zhi), script units
  void wall_velocity(int f, double *u) const {
    for (int d = 0; d < 3; d++) u[d] = wall_moving_[f] ? wall_u_[f][d] : 0.0;
  }

 private:
  // an init region: the densities it sets, by component name ("" for the one fluid), and
  // the velocity (script units); rho holds them per component index once parsed (negative:
  // that component keeps the density it fills the box with)
  struct RegionInit {
    int region;
    std::vector<std::pair<std::string, double>> named;
    std::vector<double> rho;
    double u[3];
  };
  void parse(int narg, char **arg);
  void build_geometry();
  void initialise_populations();
  void lb_step();
  void guard(bool at_setup);
  [[noreturn]] void mach_error(double mach, double speed, long fastest, bool at_setup);
  void write_vtk();
  void read_restart_side_file();
  void transfer_side_file(MPI_File fh, bool write, bool covering, int header);
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;
  int node_owner_range(int d, int &lo, int &hi) const;

  // parameters (script units unless noted)
  double dx_ = -1.0, nu_ = -1.0, rho_ref_ = -1.0;
  int every_ = 1;
  int substeps_ = 1;           // LB steps per LB call (dt_LB = every dt / substeps)
  fluids::lb::CollisionKind kind_ = fluids::lb::CollisionKind::Bgk;
  double magic_ = 3.0 / 16.0;
  double accel_[3] = {0, 0, 0};
  // components (empty: one fluid of nu_ and rho_ref_), their Shan-Chen couplings by name
  // index, and psi
  std::vector<fluids::lb::ComponentSpec> components_;
  struct Coupling { std::string a, b; double g; };
  std::vector<Coupling> couplings_;
  fluids::lb::PsiKind psi_kind_ = fluids::lb::PsiKind::Exponential;
  double wall_u_[6][3] = {};   // xlo xhi ylo yhi zlo zhi
  bool wall_moving_[6] = {};
  std::vector<int> solid_regions_;
  FluidsBundle::LbmMeshes meshes_;  // keyword mesh: fix mesh/surface walls as solids
  std::vector<RegionInit> inits_;
  double tg_amplitude_ = 0.0;  // Taylor-Green initial field, velocity amplitude
  bool tg_ = false;
  int vtk_every_ = 0;
  std::string vtk_prefix_;
  double mach_max_ = 0.3;
  int guard_every_ = 100;
  FluidsBundle::ProgressLine progress_;  // `progress S`: a line every S wall seconds

  // derived
  double dt_lb_ = 0.0, tau_ = 1.0;
  int N_[3] = {0, 0, 0}, lo_[3] = {0, 0, 0}, n_[3] = {0, 0, 0};
  fluids::lb::LbModel model_;
  fluids::lb::Lattice &lat_ = model_.lattice();  // the model's block (geometry, populations)
  fluids::lb::ProcessGrid grid_;
  std::vector<double> wall_velocity_;  // per storage node (lattice units), for moving walls
  bool populated_ = false;
  std::string restart_side_file_;
  std::vector<double> restart_covering_;  // grain tag per storage node from a restart, until setup
  class FixLbmCoupleLadd *particles_ = nullptr;
  bigint lb_steps_ = 0;
};

}  // namespace LAMMPS_NS

#include "style_args.h"
template <class... A> void LAMMPS_NS::FixLbmFluid::fail(const char *fmt, A... a) const {
  FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)).fail(fmt, a...);
}

#endif
#endif
