/* fix lbm/fluid: see fix_lbm_fluid.h and docs/styles/fix_lbm_fluid.md. */

#include "fix_lbm_fluid.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include <unistd.h>

#include "comm.h"
#include "domain.h"
#include "error.h"
#include "style_args.h"
#include "error_shims.h"
#include "modify.h"
#include "region.h"
#include "update.h"
#include "core/io/vtk_image.h"
#include "fix_lbm_couple_ladd.h"

using namespace LAMMPS_NS;
using namespace FixConst;
namespace lb = fluids::lb;

namespace {
const char *const kFaceNames[6] = {"xlo", "xhi", "ylo", "yhi", "zlo", "zhi"};
// side-file signatures: populations only (files written before grains were kept), and
// populations followed by the covering grain's tag per node
constexpr double kMagicHeader = 19.0311;
constexpr double kMagicHeaderCovering = 19.0312;
// and (now written) a header of five numbers, the fifth the component count, followed by
// every component's populations, then the covering
constexpr double kMagicHeaderComponents = 19.0313;
}  // namespace

FixLbmFluid::FixLbmFluid(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  parse(narg, arg);
  vector_flag = 1;
  // mass, momentum (3), fastest speed, Mach; then, with components, each one's mass
  // components' masses; six per mesh; with meshes, the mass their covering created
  size_vector = 6 + (components_.size() > 1 ? static_cast<int>(components_.size()) : 0) + 6 * meshes_.count() +
                (meshes_.count() ? 1 : 0);
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
  restart_file = 1;
  time_depend = 1;
}

FixLbmFluid::~FixLbmFluid() {}

// fix ID group lbm/fluid dx DX nu NU rho RHO [every N] [collision bgk|trt|regularized]
//   [magic L] [force ax ay az] [wall_velocity FACE ux uy uz] [solid REGION]
//   [init region REGION rho R vel ux uy uz] [init taylor-green U] [vtk N PREFIX]
//   [machmax M] [guard N] [progress S|no]
void FixLbmFluid::parse(int narg, char **arg) {
  const FluidsBundle::StyleArgs args(lmp, FluidsBundle::fix_prefix(style, id), narg, arg);
  auto number = [&](int iarg, const char *key) { return args.number(iarg, key); };
  auto positive = [&](int iarg, const char *key) { return args.positive(iarg, key); };
  auto whole = [&](int iarg, const char *key) { return args.whole(iarg, key); };
  auto region_id = [&](int iarg, const char *key) {
    if (iarg >= narg) fail("keyword '%s' needs a region ID", key);
    const int r = domain->find_region(arg[iarg]);
    if (r < 0) fail("keyword '%s': region '%s' does not exist", key, arg[iarg]);
    return r;
  };
  for (int iarg = 3; iarg < narg;) {
    const char *key = arg[iarg];
    if (!strcmp(key, "dx")) { dx_ = positive(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "nu")) { nu_ = positive(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "rho")) { rho_ref_ = positive(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "every")) { every_ = whole(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "substeps")) { substeps_ = whole(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "collision")) {
      if (iarg + 1 >= narg) fail("keyword 'collision' needs bgk, trt or regularized");
      const char *c = arg[iarg + 1];
      if (!strcmp(c, "bgk")) kind_ = lb::CollisionKind::Bgk;
      else if (!strcmp(c, "trt")) kind_ = lb::CollisionKind::Trt;
      else if (!strcmp(c, "regularized")) kind_ = lb::CollisionKind::Regularized;
      else fail("unknown collision operator '%s' (use bgk, trt or regularized)", c);
      iarg += 2;
    }
    else if (!strcmp(key, "magic")) { magic_ = positive(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "force")) {
      for (int d = 0; d < 3; d++) accel_[d] = number(iarg + 1 + d, key);
      iarg += 4;
    }
    else if (!strcmp(key, "wall_velocity")) {
      if (iarg + 1 >= narg) fail("keyword 'wall_velocity' needs FACE ux uy uz");
      int face = -1;
      for (int f = 0; f < 6; f++)
        if (!strcmp(arg[iarg + 1], kFaceNames[f])) face = f;
      if (face < 0) fail("keyword 'wall_velocity': unknown face '%s' (use xlo xhi ylo yhi zlo zhi)", arg[iarg + 1]);
      for (int d = 0; d < 3; d++) wall_u_[face][d] = number(iarg + 2 + d, key);
      if (wall_u_[face][face / 2] != 0.0)
        fail("keyword 'wall_velocity %s': the velocity must be tangential to the wall (got a normal component %g)",
             kFaceNames[face], wall_u_[face][face / 2]);
      wall_moving_[face] = true;
      iarg += 5;
    }
    else if (!strcmp(key, "solid")) { solid_regions_.push_back(region_id(iarg + 1, key)); iarg += 2; }
    else if (!strcmp(key, "mesh")) {
      // mesh FIXID [FIXID ...]: the IDs up to the next keyword of this fix
      static const char *const keywords[] = {"dx", "nu", "rho", "every", "substeps", "collision", "magic", "force",
                                             "wall_velocity", "solid", "mesh", "component", "shanchen", "psi", "init",
                                             "vtk", "machmax", "guard", "progress"};
      iarg++;
      const int first = iarg;
      for (; iarg < narg; iarg++) {
        bool keyword = false;
        for (const char *k : keywords) keyword = keyword || !strcmp(arg[iarg], k);
        if (keyword) break;
        meshes_.add(arg[iarg]);
      }
      if (iarg == first) fail("keyword 'mesh' needs the ID of a fix mesh/surface (one or more)");
    }
    else if (!strcmp(key, "component")) {
      // component NAME [nu NU] [rho RHO]
      if (iarg + 1 >= narg) fail("keyword 'component' needs a NAME");
      lb::ComponentSpec c;
      c.name = arg[iarg + 1];
      c.nu = c.rho = -1.0;  // the fix's nu and rho unless given
      for (const lb::ComponentSpec &o : components_)
        if (o.name == c.name) fail("keyword 'component': component '%s' is defined twice", c.name.c_str());
      iarg += 2;
      while (iarg < narg && (!strcmp(arg[iarg], "nu") || !strcmp(arg[iarg], "rho"))) {
        if (!strcmp(arg[iarg], "nu")) c.nu = positive(iarg + 1, "component nu");
        else c.rho = positive(iarg + 1, "component rho");
        iarg += 2;
      }
      components_.push_back(c);
    }
    else if (!strcmp(key, "shanchen")) {
      // shanchen A B G: the interaction strength between components A and B (lattice units)
      if (iarg + 3 >= narg) fail("keyword 'shanchen' needs A B G (two component names and the strength)");
      couplings_.push_back({arg[iarg + 1], arg[iarg + 2], number(iarg + 3, key)});
      iarg += 4;
    }
    else if (!strcmp(key, "psi")) {
      if (iarg + 1 >= narg) fail("keyword 'psi' needs exponential or density");
      if (!strcmp(arg[iarg + 1], "exponential")) psi_kind_ = lb::PsiKind::Exponential;
      else if (!strcmp(arg[iarg + 1], "density")) psi_kind_ = lb::PsiKind::Density;
      else fail("keyword 'psi': unknown form '%s' (use exponential or density)", arg[iarg + 1]);
      iarg += 2;
    }
    else if (!strcmp(key, "init")) {
      if (iarg + 1 < narg && !strcmp(arg[iarg + 1], "region")) {
        // init region REGION rho R vel ux uy uz (one fluid), or
        // init region REGION component NAME rho R [component NAME rho R ...] [vel ux uy uz]
        RegionInit ri;
        ri.region = region_id(iarg + 2, "init region");
        for (int d = 0; d < 3; d++) ri.u[d] = 0.0;
        iarg += 3;
        if (iarg + 5 < narg && !strcmp(arg[iarg], "rho") && !strcmp(arg[iarg + 2], "vel")) {
          ri.named.push_back({"", positive(iarg + 1, "init region rho")});
          for (int d = 0; d < 3; d++) ri.u[d] = number(iarg + 3 + d, "init region vel");
          iarg += 6;
        } else {
          while (iarg < narg && !strcmp(arg[iarg], "component")) {
            if (iarg + 3 >= narg || strcmp(arg[iarg + 2], "rho"))
              fail("'init region %s component %s' needs rho R", domain->regions[ri.region]->id, arg[iarg + 1]);
            ri.named.push_back({arg[iarg + 1], positive(iarg + 3, "init region component rho")});
            iarg += 4;
          }
          if (ri.named.empty())
            fail("'init region' needs REGION rho R vel ux uy uz, or REGION component NAME rho R ... [vel ux uy uz]");
          if (iarg < narg && !strcmp(arg[iarg], "vel")) {
            for (int d = 0; d < 3; d++) ri.u[d] = number(iarg + 1 + d, "init region vel");
            iarg += 4;
          }
        }
        inits_.push_back(ri);
      } else if (iarg + 1 < narg && !strcmp(arg[iarg + 1], "taylor-green")) {
        tg_amplitude_ = number(iarg + 2, "init taylor-green");
        tg_ = true;
        iarg += 3;
      } else fail("keyword 'init' takes 'region REGION rho R vel ux uy uz', 'region REGION component NAME rho R ...' "
                  "or 'taylor-green U'");
    }
    else if (!strcmp(key, "vtk")) {
      vtk_every_ = whole(iarg + 1, key);
      if (iarg + 2 >= narg) fail("keyword 'vtk' needs N PREFIX");
      vtk_prefix_ = arg[iarg + 2];
      iarg += 3;
    }
    else if (!strcmp(key, "machmax")) { mach_max_ = positive(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "guard")) { guard_every_ = whole(iarg + 1, key); iarg += 2; }
    else if (!strcmp(key, "progress")) {
      // wall seconds between progress lines, or no
      if (iarg + 1 < narg && !strcmp(arg[iarg + 1], "no")) progress_.set_interval(0.0);
      else progress_.set_interval(positive(iarg + 1, key));
      iarg += 2;
    }
    else fail("unknown keyword '%s'", key);
  }
  if (dx_ < 0) fail("keyword 'dx' is required (lattice spacing)");
  if (nu_ < 0) fail("keyword 'nu' is required (kinematic viscosity)");
  if (rho_ref_ < 0) fail("keyword 'rho' is required (fluid density)");
  // components: what each leaves unset is the fix's own nu and rho
  if (components_.size() == 1)
    fail("keyword 'component': one component '%s' is the plain fluid; give two or more components, or none",
         components_[0].name.c_str());
  for (lb::ComponentSpec &c : components_) {
    if (c.nu < 0) c.nu = nu_;
    if (c.rho < 0) c.rho = rho_ref_;
  }
  if (components_.empty()) {
    if (!couplings_.empty()) fail("keyword 'shanchen' needs components (keyword 'component NAME ...', two or more)");
    components_.push_back({"", nu_, rho_ref_});
  }
  for (const Coupling &g : couplings_)
    for (const std::string *n : {&g.a, &g.b})
      if (component_index(n->c_str()) < 0)
        fail("keyword 'shanchen %s %s %g': unknown component '%s' (components:%s)", g.a.c_str(), g.b.c_str(), g.g,
             n->c_str(), [&] {
               static std::string names;
               names.clear();
               for (const lb::ComponentSpec &c : components_) names += " " + c.name;
               return names.c_str();
             }());
  for (RegionInit &ri : inits_) {
    ri.rho.assign(components_.size(), -1.0);
    for (const auto &nv : ri.named) {
      if (nv.first.empty()) {
        if (components_.size() > 1)
          fail("'init region %s rho %g': the fluid has components; give each one's density "
               "(init region %s component NAME rho R ...)",
               domain->regions[ri.region]->id, nv.second, domain->regions[ri.region]->id);
        ri.rho[0] = nv.second;
        continue;
      }
      const int c = component_index(nv.first.c_str());
      if (c < 0 || components_.size() == 1)
        fail("'init region %s component %s': unknown component '%s'%s", domain->regions[ri.region]->id,
             nv.first.c_str(), nv.first.c_str(),
             components_.size() == 1 ? " (the fluid has no components: use init region REGION rho R vel ux uy uz)"
                                     : "");
      ri.rho[c] = nv.second;
    }
  }
}

int FixLbmFluid::component_index(const char *name) const {
  for (std::size_t c = 0; c < components_.size(); c++)
    if (components_[c].name == name) return static_cast<int>(c);
  return -1;
}

int FixLbmFluid::setmask() { return POST_FORCE; }

// fix_modify ID force ax ay az: a new body acceleration from the next run on (the lattice
// state is kept; for example to balance grains' weight once their volume is known)
int FixLbmFluid::modify_param(int narg, char **arg) {
  if (strcmp(arg[0], "force")) return 0;
  if (narg < 4) fail("fix_modify force needs ax ay az");
  const FluidsBundle::StyleArgs args(lmp, FluidsBundle::fix_prefix(style, id), narg, arg);
  for (int d = 0; d < 3; d++) accel_[d] = args.number(1 + d, "force");
  return 4;
}

// Owned node range along d: nodes whose centres lie in [sublo, subhi).
int FixLbmFluid::node_owner_range(int d, int &lo, int &hi) const {
  auto first_at_or_after = [&](double b) {
    return static_cast<int>(std::ceil((b - domain->boxlo[d]) / dx_ - 0.5 - 1e-9));
  };
  lo = first_at_or_after(domain->sublo[d]);
  hi = comm->myloc[d] == comm->procgrid[d] - 1 ? N_[d] : first_at_or_after(domain->subhi[d]);
  return hi - lo;
}

void FixLbmFluid::init() {
  if (domain->triclinic) fail("needs an orthogonal box");
  // the lattice is laid on the box once: a shrink-wrapped face would move it
  for (int d = 0; d < 3; d++)
    for (int side = 0; side < 2; side++)
      if (domain->boundary[d][side] >= 2)
        fail("boundary '%c' in %c is shrink-wrapped: the lattice is laid on a fixed box; use f (a wall) or p",
             domain->boundary[d][side] == 2 ? 's' : 'm', "xyz"[d]);
  for (int i = 0; i < modify->nfix; i++)
    if (modify->fix[i] != this && !strcmp(modify->fix[i]->style, "lbm/fluid"))
      fail("fix %s is a second lbm/fluid: one lattice fills the box (several fluids are components of one "
           "fix); unfix one of them", modify->fix[i]->id);
  particles_ = nullptr;  // a fix lbm/couple/ladd (re-)attaches in its init(), which comes later
  meshes_.find(lmp, this);
  dt_lb_ = every_ * update->dt / substeps_;
  for (int d = 0; d < 3; d++) {
    const double ratio = domain->prd[d] / dx_;
    const int n = static_cast<int>(std::lround(ratio));
    if (n < 1 || std::fabs(ratio - n) > 1e-9 * ratio)
      fail("dx must divide the box length in %c (got box length %g / dx %g = %.12g nodes)", "xyz"[d],
           domain->prd[d], dx_, ratio);
    if (populated_ && n != N_[d]) fail("the box changed size after the lattice was set up; lbm/fluid needs a fixed box");
    N_[d] = n;
  }
  lb::LbConfig config;
  config.units.dx = dx_;
  config.units.dt = dt_lb_;
  config.units.rho = rho_ref_;
  config.collision = kind_;
  config.magic = magic_;
  config.components = components_;
  for (int d = 0; d < 3; d++) config.accel[d] = accel_[d];
  const int nc = static_cast<int>(components_.size());
  config.interaction.components = nc;
  config.interaction.psi_kind = psi_kind_;
  config.interaction.G.assign(static_cast<std::size_t>(nc) * nc, 0.0);
  for (const Coupling &g : couplings_) {
    const int a = component_index(g.a.c_str()), b = component_index(g.b.c_str());
    config.interaction.G[a * nc + b] = config.interaction.G[b * nc + a] = g.g;
  }
  const char *kind_name =
      kind_ == lb::CollisionKind::Bgk ? "bgk" : (kind_ == lb::CollisionKind::Trt ? "trt" : "regularized");
  const double tau_min = kind_ == lb::CollisionKind::Bgk ? 0.51 : 0.5005;
  for (const lb::ComponentSpec &c : components_) {
    const double tau = config.units.tau(c.nu);
    char which[160] = "";
    if (nc > 1) snprintf(which, sizeof(which), " of component %s", c.name.c_str());
    if (tau < tau_min)
      fail("tau%s = %.6g is too close to 1/2 for collision %s (tau = 1/2 + 3 nu dt/dx^2 = 1/2 + 3 * %g * %g / %g^2); "
           "raise nu, the time step (or 'every'), or refine less (larger dx)%s",
           which, tau, kind_name, c.nu, dt_lb_, dx_,
           kind_ == lb::CollisionKind::Bgk ? ", or use collision trt or regularized" : "");
  }
  if (populated_ && nc != model_.components())
    fail("the number of components changed after the lattice was set up (%d, now %d)", model_.components(), nc);
  model_.configure(config);
  tau_ = model_.tau(0);
  // Prescribed speeds are known before the run: check their Mach number now.
  for (int f = 0; f < 6; f++) {
    if (!wall_moving_[f]) continue;
    const double u = std::sqrt(wall_u_[f][0] * wall_u_[f][0] + wall_u_[f][1] * wall_u_[f][1] + wall_u_[f][2] * wall_u_[f][2]) *
                     dt_lb_ / dx_;
    if (u / std::sqrt(lb::kCs2) > mach_max_)
      fail("wall_velocity %s gives Mach number %.3g above machmax %g (lattice speed u dt/dx = %.3g): "
           "lower the wall speed or the time step, or raise machmax",
           kFaceNames[f], u / std::sqrt(lb::kCs2), mach_max_, u);
  }
  grid_.comm = world;
  grid_.me = comm->me;
  for (int d = 0; d < 3; d++) {
    grid_.left[d] = comm->procneigh[d][0];
    grid_.right[d] = comm->procneigh[d][1];
    grid_.has_left[d] = domain->periodicity[d] || comm->myloc[d] > 0;
    grid_.has_right[d] = domain->periodicity[d] || comm->myloc[d] < comm->procgrid[d] - 1;
  }
  if (!populated_) {
    for (int d = 0; d < 3; d++) {
      int hi;
      n_[d] = node_owner_range(d, lo_[d], hi);
      // every rank must reach the error together (error->all), not only the empty ones
      int fewest = 0;
      MPI_Allreduce(&n_[d], &fewest, 1, MPI_INT, MPI_MIN, world);
      if (fewest < 1)
        fail("a subdomain holds no lattice node in %c (%d nodes over %d processors): use fewer processors or a "
             "smaller dx (processors keyword, or processors * 1 1 style layouts)", "xyz"[d], N_[d], comm->procgrid[d]);
    }
    model_.resize(n_[0], n_[1], n_[2], grid_);
    build_geometry();
    const bool restarted = !restart_side_file_.empty();
    if (restarted) read_restart_side_file();
    else initialise_populations();
    model_.halo().exchange(lat_, false, grid_);
    model_.prepare_fields();
    if (!restarted) model_.add_half_interaction_force();
    populated_ = true;
  }
}

// Solid flags (owned nodes and halo) and wall velocities, from the box boundaries and
// the solid regions; a halo node across a periodic face is evaluated at its image.
void FixLbmFluid::build_geometry() {
  wall_velocity_.assign(3 * lat_.size(), 0.0);
  bool any_moving = false;
  const double vscale = dt_lb_ / dx_;
  for (int k = -1; k <= n_[2]; k++)
    for (int j = -1; j <= n_[1]; j++)
      for (int i = -1; i <= n_[0]; i++) {
        const int g[3] = {lo_[0] + i, lo_[1] + j, lo_[2] + k};
        const std::size_t s = lat_.index(i, j, k);
        int wall_face = -1;
        double x[3];
        for (int d = 0; d < 3; d++) {
          int gd = g[d];
          if (gd < 0 || gd >= N_[d]) {
            if (domain->periodicity[d]) gd = (gd + N_[d]) % N_[d];
            else wall_face = 2 * d + (gd < 0 ? 0 : 1);  // the last dimension wins at edges
          }
          x[d] = domain->boxlo[d] + (gd + 0.5) * dx_;
        }
        if (wall_face >= 0) {
          lat_.solid[s] = 1;
          if (wall_moving_[wall_face]) {
            for (int d = 0; d < 3; d++) wall_velocity_[3 * s + d] = wall_u_[wall_face][d] * vscale;
            any_moving = true;
          }
          continue;
        }
        lat_.solid[s] = 0;
        for (int r : solid_regions_)
          if (domain->regions[r]->match(x[0], x[1], x[2])) lat_.solid[s] = 1;
      }
  if (meshes_.count()) meshes_.static_solids(lat_);
  for (int f = 0; f < 6; f++)
    if (wall_moving_[f] && domain->periodicity[f / 2])
      fail("wall_velocity %s: the box is periodic in %c, so there is no wall there", kFaceNames[f], "xyz"[f / 2]);
  model_.set_geometry(any_moving ? &wall_velocity_ : nullptr);
  if (meshes_.any_moving()) meshes_.moving_covering(lat_);
}

void FixLbmFluid::initialise_populations() {
  const double vscale = dt_lb_ / dx_;
  const double kx = 2.0 * M_PI / N_[0], ky = 2.0 * M_PI / N_[1];
  std::vector<double> rho(lat_.components());
  for (int k = 0; k < n_[2]; k++)
    for (int j = 0; j < n_[1]; j++)
      for (int i = 0; i < n_[0]; i++) {
        const std::size_t s = lat_.index(i, j, k);
        const int nc = lat_.components();
        if (lat_.solid[s]) {
          for (int c = 0; c < nc; c++)
            for (int q = 0; q < lb::Q; q++) lat_.f(q, c)[s] = 0.0;
          continue;
        }
        double u[3] = {0, 0, 0};
        for (int c = 0; c < nc; c++) rho[c] = components_[c].rho / rho_ref_;
        const double x[3] = {domain->boxlo[0] + (lo_[0] + i + 0.5) * dx_, domain->boxlo[1] + (lo_[1] + j + 0.5) * dx_,
                             domain->boxlo[2] + (lo_[2] + k + 0.5) * dx_};
        for (const RegionInit &ri : inits_)
          if (domain->regions[ri.region]->match(x[0], x[1], x[2])) {
            for (int c = 0; c < nc; c++)
              if (ri.rho[c] >= 0.0) rho[c] = ri.rho[c] / rho_ref_;
            for (int d = 0; d < 3; d++) u[d] = ri.u[d] * vscale;
          }
        if (tg_) {
          // 2D Taylor-Green vortex in x-y, uniform in z: an exact decaying solution.
          const double a = tg_amplitude_ * vscale;
          const double gx = lo_[0] + i + 0.5, gy = lo_[1] + j + 0.5;
          u[0] = -a * std::cos(kx * gx) * std::sin(ky * gy);
          u[1] = a * std::sin(kx * gx) * std::cos(ky * gy);
          u[2] = 0.0;
          rho[0] = 1.0 - 0.75 * a * a * (std::cos(2 * kx * gx) + std::cos(2 * ky * gy));
        }
        // The stored populations are post-collision values, whose momentum includes the
        // half force of the step (the moments subtract it again).
        for (int d = 0; d < 3; d++) u[d] += 0.5 * model_.accel()[d];
        const double usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        for (int c = 0; c < nc; c++)
          for (int q = 0; q < lb::Q; q++) {
            const double cu = lb::kC[q][0] * u[0] + lb::kC[q][1] * u[1] + lb::kC[q][2] * u[2];
            lat_.f(q, c)[s] = lb::feq(q, rho[c], cu, usq);
          }
      }
}

void FixLbmFluid::setup(int) {
  // Grains of a coupling that was unfixed leave their nodes behind: give them back to the
  // fluid (at rest, reference density) so that nothing pulls from dead nodes.
  // A restart with resolved grains: their nodes as the last step left them, so that the
  // next step covers and uncovers exactly as the unbroken run would (not a fresh covering,
  // which would take the stale inside of every grain for fluid).
  if (particles_ && !restart_covering_.empty()) particles_->restore_covering(lat_, restart_covering_);
  restart_covering_.clear();
  progress_.start(lmp);
  if (comm->me == 0) {
    // what the keywords became on the lattice, so that a user sees tau and the speed
    // bound without the docs (docs/choosing_parameters.md)
    const double c_lattice = dx_ / dt_lb_;
    char msg[700];
    snprintf(msg, sizeof(msg),
             "Fix lbm/fluid (id %s): %d x %d x %d nodes of dx %g, dt_LB %g (every %d, substeps %d), tau %.6g (%s), "
             "lattice viscosity %.4g, body force %.3g %.3g %.3g (lattice units); one lattice speed dx/dt_LB = %g, "
             "sound speed %g, machmax %g stops fluid or grain speeds above %g\n",
             id, N_[0], N_[1], N_[2], dx_, dt_lb_, every_, substeps_, tau_,
             kind_ == lb::CollisionKind::Bgk ? "bgk" : (kind_ == lb::CollisionKind::Trt ? "trt" : "regularized"),
             (tau_ - 0.5) / 3.0, model_.accel()[0], model_.accel()[1], model_.accel()[2], c_lattice,
             c_lattice * std::sqrt(lb::kCs2), mach_max_, mach_max_ * c_lattice * std::sqrt(lb::kCs2));
    if (screen) fputs(msg, screen);
    if (logfile) fputs(msg, logfile);
    const int nc = model_.components();
    if (nc > 1) {
      // the components on the lattice: tau, starting density, and the interaction
      std::string line = "Fix lbm/fluid (id " + std::string(id) + "): " + std::to_string(nc) +
                         " components, Shan-Chen psi " +
                         (psi_kind_ == lb::PsiKind::Exponential ? "1 - exp(-rho)" : "rho") + " (lattice densities):";
      for (int c = 0; c < nc; c++) {
        snprintf(msg, sizeof(msg), " %s tau %.6g rho %.4g;", components_[c].name.c_str(), model_.tau(c),
                 components_[c].rho / rho_ref_);
        line += msg;
      }
      line += " G";
      for (int a = 0; a < nc; a++)
        for (int b = a; b < nc; b++) {
          snprintf(msg, sizeof(msg), " %s-%s %g", components_[a].name.c_str(), components_[b].name.c_str(),
                   model_.config().interaction.g(a, b));
          line += msg;
        }
      line += "\n";
      if (screen) fputs(line.c_str(), screen);
      if (logfile) fputs(line.c_str(), logfile);
    }
  }
  if (!particles_) {
    for (std::size_t s = 0; s < lat_.size(); s++) {
      if (lat_.solid[s] != lb::LaddCoupling::kParticle) continue;
      lat_.solid[s] = 0;
      for (int c = 0; c < lat_.components(); c++) {
        const double rho = lat_.components() == 1 ? 1.0 : components_[c].rho / rho_ref_;
        for (int q = 0; q < lb::Q; q++) lat_.f(q, c)[s] = lb::kW[q] * rho;
      }
    }
  }
  // between runs nodes may have been given back or restored (above), grains added or taken
  // away: the first step pulls every node's densities itself
  model_.discard_look_ahead();
  guard(true);
}

// One LB step, in the order the model keeps (src/core/lb/model.h): the grains' covering
// first (through the coupling's hooks), then the halo, the walls' and the grains'
// bounce-back, the interaction's fields with several components, stream and collide.
void FixLbmFluid::lb_step() {
  // moving meshes cover and uncover first, then the grains (meshes_ hands on to them)
  meshes_.set_grains(particles_);
  model_.step(meshes_.active() ? static_cast<lb::GrainHooks *>(&meshes_) : particles_);
  lb_steps_++;
}

void FixLbmFluid::post_force(int) {
  const bigint step = update->ntimestep;
  if (step % every_ == 0) {
    for (int s = 0; s < substeps_; s++) {
      lb_step();
      if (lb_steps_ % guard_every_ == 0) guard(false);
    }
    if (particles_) particles_->finish_lb_steps(substeps_);
    if (meshes_.active()) meshes_.finish_lb_steps(substeps_);
    progress_.tick(lmp, FluidsBundle::fix_prefix(style, id));
  }
  if (vtk_every_ && step % vtk_every_ == 0) write_vtk();
}

// NaN anywhere, a negative component density or Mach above the bound stops the run,
// saying where and what to change.
void FixLbmFluid::guard(bool at_setup) {
  double umax = 0.0;
  long bad = -1, fastest = -1;
  int negative = -1;  // the component whose density went negative at node `bad`
  const int nc = lat_.components();
  std::vector<double> rc(nc);
  double rc_bad = 0.0;
  for (int k = 0; k < n_[2] && bad < 0; k++)
    for (int j = 0; j < n_[1] && bad < 0; j++)
      for (int i = 0; i < n_[0]; i++) {
        const std::size_t s = lat_.index(i, j, k);
        if (lat_.solid[s]) continue;
        double rho, u[3];
        model_.moments(s, rc.data(), rho, u);
        const double speed2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        if (!std::isfinite(rho) || !std::isfinite(speed2) || !(rho > 0.0)) {
          bad = (static_cast<long>(k) * n_[1] + j) * n_[0] + i;
          break;
        }
        for (int c = 0; c < nc && nc > 1 && negative < 0; c++)
          if (rc[c] < 0.0) {
            negative = c;
            rc_bad = rc[c];
          }
        if (negative >= 0) {
          bad = (static_cast<long>(k) * n_[1] + j) * n_[0] + i;
          break;
        }
        if (speed2 > umax * umax) {
          umax = std::sqrt(speed2);
          fastest = (static_cast<long>(k) * n_[1] + j) * n_[0] + i;
        }
      }
  if (bad >= 0) {
    const int i = static_cast<int>(bad % n_[0]), j = static_cast<int>((bad / n_[0]) % n_[1]),
              k = static_cast<int>(bad / (static_cast<long>(n_[0]) * n_[1]));
    char where[256], msg[1024];
    snprintf(where, sizeof(where), "at node (%d,%d,%d), x = (%g,%g,%g), step " BIGINT_FORMAT, lo_[0] + i, lo_[1] + j,
             lo_[2] + k, domain->boxlo[0] + (lo_[0] + i + 0.5) * dx_, domain->boxlo[1] + (lo_[1] + j + 0.5) * dx_,
             domain->boxlo[2] + (lo_[2] + k + 0.5) * dx_, update->ntimestep);
    std::string strengths;
    for (const Coupling &g : couplings_) {
      char one[160];
      snprintf(one, sizeof(one), "%sshanchen %s %s %g", strengths.empty() ? "" : ", ", g.a.c_str(), g.b.c_str(), g.g);
      strengths += one;
    }
    if (negative >= 0)
      snprintf(msg, sizeof(msg),
               "Fix lbm/fluid (id %s): the density of component %s went negative (%.3g in lattice units) %s: the "
               "Shan-Chen interaction is stronger than the lattice holds (%s); lower the strengths (with psi "
               "exponential and densities near 1, G above about 7.5 empties the minority phase below zero), raise "
               "the component's tau, or start nearer the coexisting densities",
               id, components_[negative].name.c_str(), rc_bad, where, strengths.c_str());
    else
      snprintf(msg, sizeof(msg),
               "Fix lbm/fluid (id %s): density or velocity is not finite %s: the fluid went unstable; lower the Mach "
               "number (force, wall speed or dt) or raise tau (nu dt/dx^2)%s%s",
               id, where, kind_ == lb::CollisionKind::Regularized ? "" : ", or use collision regularized (the most robust here)",
               nc > 1 ? ", or lower the shanchen strengths" : "");
    FluidsBundle::error_one(lmp, FLERR, msg);
  }
  double umax_all = 0.0;
  MPI_Allreduce(&umax, &umax_all, 1, MPI_DOUBLE, MPI_MAX, world);
  const double mach = umax_all / std::sqrt(lb::kCs2);
  if (mach > mach_max_) mach_error(mach, umax_all, umax == umax_all ? fastest : -1, at_setup);
}

// The fastest node, its place and, where it touches a grain, that grain: the fluid at a
// grain's surface moves with the grain, so the remedy is then the grains' (their contacts,
// lubrication, the DEM step), not the lattice's. Collective; `fastest` is the local node
// index on the rank(s) holding the fastest node, -1 elsewhere.
void FixLbmFluid::mach_error(double mach, double speed, long fastest, bool at_setup) {
  struct { double x[3]; double tag; double node[3]; } there = {{0, 0, 0}, -1.0, {0, 0, 0}};
  int holder = fastest >= 0 ? comm->me : comm->nprocs, first = 0;
  MPI_Allreduce(&holder, &first, 1, MPI_INT, MPI_MIN, world);
  if (comm->me == first) {
    const int g[3] = {static_cast<int>(fastest % n_[0]), static_cast<int>((fastest / n_[0]) % n_[1]),
                      static_cast<int>(fastest / (static_cast<long>(n_[0]) * n_[1]))};
    for (int d = 0; d < 3; d++) {
      there.x[d] = domain->boxlo[d] + (lo_[d] + g[d] + 0.5) * dx_;
      there.node[d] = lo_[d] + g[d];
    }
    const std::size_t s = lat_.index(g[0], g[1], g[2]);
    for (int q = 1; q < lb::Q && particles_; q++) {
      const std::size_t nb = s + lat_.offset(q);
      if (lat_.solid[nb] == lb::LaddCoupling::kParticle) {
        there.tag = static_cast<double>(particles_->covering_id(nb));
        break;
      }
    }
  }
  MPI_Bcast(&there, 7, MPI_DOUBLE, first < comm->nprocs ? first : 0, world);
  char where[200];
  snprintf(where, sizeof(where), " at node (%d,%d,%d), x = (%g,%g,%g)", static_cast<int>(there.node[0]),
           static_cast<int>(there.node[1]), static_cast<int>(there.node[2]), there.x[0], there.x[1], there.x[2]);
  if (there.tag >= 0.0)
    fail("Mach number %.3g exceeds machmax %g at step " BIGINT_FORMAT "%s (lattice speed %.3g), next to grain %ld "
         "of fix lbm/couple/ladd: the fluid there moves with the grain. %sIf grains touch or nearly touch "
         "(gaps below 1 dx), add pair_style lbm/lubricate; check the DEM time step against the contacts "
         "(fix check/timestep/gran); or lower the grains' lattice speed (u dt/dx: a smaller time step or "
         "'every')%s",
         mach, mach_max_, update->ntimestep, where, speed, static_cast<long>(there.tag),
         particles_ && !particles_->is_implicit()
             ? "Grains resting against a wall or each other go unstable with explicit coupling (measured at density "
               "ratios 2 to 16; the film between them): use implicit yes in fix lbm/couple/ladd. "
             : "",
         at_setup ? " (initial state)" : "");
  fail("Mach number %.3g exceeds machmax %g at step " BIGINT_FORMAT "%s (lattice speed %.3g): lower the force or "
       "wall speed, or the time step (u dt/dx), or raise machmax%s",
       mach, mach_max_, update->ntimestep, where, speed, at_setup ? " (initial state)" : "");
}

// mass, momentum (3), maximum speed, maximum Mach number, then each component's mass, in
// script units
double FixLbmFluid::compute_vector(int n) {
  const int nc = lat_.components();
  // after the components' masses: each mesh's force and torque, held from the last LB call
  const int nmass = nc > 1 ? nc : 0;
  if (n == 6 + nmass + 6 * meshes_.count()) return meshes_.created_mass();
  if (n >= 6 + nmass) return meshes_.output((n - 6 - nmass) / 6, (n - 6 - nmass) % 6);
  std::vector<double> loc(5 + nc, 0.0), rc(nc);
  for (int k = 0; k < n_[2]; k++)
    for (int j = 0; j < n_[1]; j++)
      for (int i = 0; i < n_[0]; i++) {
        const std::size_t s = lat_.index(i, j, k);
        if (lat_.solid[s]) continue;
        double rho, u[3];
        model_.moments(s, rc.data(), rho, u);
        loc[0] += rho;
        for (int d = 0; d < 3; d++) loc[1 + d] += rho * u[d];
        loc[4] = std::fmax(loc[4], std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
        for (int c = 0; c < nc; c++) loc[5 + c] += rc[c];
      }
  std::vector<double> sum(5 + nc);
  double umax;
  MPI_Allreduce(loc.data(), sum.data(), 5 + nc, MPI_DOUBLE, MPI_SUM, world);
  MPI_Allreduce(&loc[4], &umax, 1, MPI_DOUBLE, MPI_MAX, world);
  const double mass_unit = rho_ref_ * dx_ * dx_ * dx_, vel_unit = dx_ / dt_lb_;
  if (n == 0) return sum[0] * mass_unit;
  if (n <= 3) return sum[n] * mass_unit * vel_unit;
  if (n == 4) return umax * vel_unit;
  if (n == 5) return umax / std::sqrt(lb::kCs2);
  return sum[5 + (n - 6)] * mass_unit;
}

void FixLbmFluid::write_vtk() {
  namespace io = fluids::io;
  // Solid nodes carry the reference density (so that they do not stretch a colour map of
  // the fluid's) and the velocity of what fills them (a grain's rigid motion at the node,
  // zero in walls and obstacles); the field "solid" tells them apart: 0 fluid, 1 wall or
  // obstacle, 2 grain. With components: each one's density ("density_NAME", zero in
  // solids) and the order parameter (rho_first - rho_others) / rho (zero in solids), -1..1,
  // whose zero is the interface.
  io::VtkField rho{"density", 1, {}}, vel{"velocity", 3, {}}, solid{"solid", 1, {}}, order{"order", 1, {}};
  const int nc = lat_.components();
  std::vector<io::VtkField> parts(nc > 1 ? nc : 0);
  for (int c = 0; c < static_cast<int>(parts.size()); c++) parts[c] = {"density_" + components_[c].name, 1, {}};
  rho.values.reserve(lat_.owned());
  vel.values.reserve(3 * lat_.owned());
  solid.values.reserve(lat_.owned());
  const double vel_unit = dx_ / dt_lb_;
  std::vector<double> rc(nc);
  for (int k = 0; k < n_[2]; k++)
    for (int j = 0; j < n_[1]; j++)
      for (int i = 0; i < n_[0]; i++) {
        const std::size_t s = lat_.index(i, j, k);
        double r = 1.0, u[3] = {0, 0, 0};
        for (int c = 0; c < nc; c++) rc[c] = 0.0;
        if (!lat_.solid[s]) model_.moments(s, rc.data(), r, u);
        else if (lat_.solid[s] == lb::LaddCoupling::kParticle && particles_) particles_->node_velocity(s, i, j, k, u);
        else if (lat_.solid[s] == lb::LaddCoupling::kMesh) meshes_.node_velocity(s, i, j, k, u);
        rho.values.push_back(r * rho_ref_);
        for (int d = 0; d < 3; d++) vel.values.push_back(u[d] * vel_unit);
        solid.values.push_back(lat_.solid[s]);
        if (nc > 1) {
          double others = 0.0;
          for (int c = 0; c < nc; c++) {
            parts[c].values.push_back(rc[c] * rho_ref_);
            if (c > 0) others += rc[c];
          }
          order.values.push_back(lat_.solid[s] ? 0.0 : (rc[0] - others) / r);
        }
      }
  std::vector<io::VtkField> fields = {rho, vel, solid};
  if (nc > 1) {
    for (io::VtkField &p : parts) fields.push_back(p);
    fields.push_back(order);
  }
  io::VtkExtent mine;
  for (int d = 0; d < 3; d++) {
    mine.lo[d] = lo_[d];
    mine.hi[d] = lo_[d] + n_[d];
  }
  char name[512];
  snprintf(name, sizeof(name), "%s_" BIGINT_FORMAT "_p%d.vti", vtk_prefix_.c_str(), update->ntimestep, comm->me);
  if (!io::write_vti(name, mine, domain->boxlo, dx_, fields)) {
    char msg[600];
    snprintf(msg, sizeof(msg), "Fix lbm/fluid (id %s): cannot write VTK file %s", id, name);
    FluidsBundle::error_one(lmp, FLERR, msg);
  }
  int ext[6] = {mine.lo[0], mine.hi[0], mine.lo[1], mine.hi[1], mine.lo[2], mine.hi[2]};
  std::vector<int> all(6 * comm->nprocs);
  MPI_Gather(ext, 6, MPI_INT, all.data(), 6, MPI_INT, 0, world);
  if (comm->me == 0) {
    std::vector<io::VtkExtent> pieces(comm->nprocs);
    std::vector<std::string> files(comm->nprocs);
    for (int p = 0; p < comm->nprocs; p++) {
      for (int d = 0; d < 3; d++) {
        pieces[p].lo[d] = all[6 * p + 2 * d];
        pieces[p].hi[d] = all[6 * p + 2 * d + 1];
      }
      std::string base = vtk_prefix_;
      const auto slash = base.find_last_of('/');
      if (slash != std::string::npos) base = base.substr(slash + 1);
      char piece[512];
      snprintf(piece, sizeof(piece), "%s_" BIGINT_FORMAT "_p%d.vti", base.c_str(), update->ntimestep, p);
      files[p] = piece;
    }
    io::VtkExtent whole{{0, 0, 0}, {N_[0], N_[1], N_[2]}};
    snprintf(name, sizeof(name), "%s_" BIGINT_FORMAT ".pvti", vtk_prefix_.c_str(), update->ntimestep);
    io::write_pvti(name, whole, domain->boxlo, dx_, pieces, files, fields);
  }
}

void FixLbmFluid::post_run() {
  if (lb_steps_ % guard_every_ != 0) guard(false);  // the last steps were not checked yet
  double t = 0.0, tg = 0.0;
  MPI_Allreduce(&model_.step_seconds, &t, 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&model_.grain_seconds, &tg, 1, MPI_DOUBLE, MPI_MAX, world);
  // moving meshes: the nodes their incremental updates re-evaluated (collective)
  const double updated = meshes_.any_moving() ? meshes_.updated_nodes() : 0.0;
  if (comm->me == 0 && lb_steps_ > 0 && t > 0.0) {
    const double nodes = static_cast<double>(N_[0]) * N_[1] * N_[2];
    char msg[640];
    int n = snprintf(msg, sizeof(msg),
                     "Fix lbm/fluid (id %s): %lld LB steps on %d x %d x %d nodes, %.2f MLUPS (%.3f s), %.0f bytes per node\n",
                     id, static_cast<long long>(lb_steps_), N_[0], N_[1], N_[2], nodes * lb_steps_ / t * 1e-6, t,
                     static_cast<double>(model_.bytes()) / lat_.size());
    // the grains' share, measured in the same steps: robust to a busy machine
    // (and the moving meshes', which run through the same hooks)
    const char *what = particles_ ? (meshes_.any_moving() ? "grain and mesh coupling" : "grain coupling")
                                  : "mesh coupling";
    if ((particles_ || meshes_.any_moving()) && n > 0 && n < static_cast<int>(sizeof(msg)) && t > tg)
      snprintf(msg + n, sizeof(msg) - n,
               "Fix lbm/fluid (id %s): %s %.3f s, %.1f%% on top of the fluid step (slowest rank)\n", id, what,
               tg, 100.0 * tg / (t - tg));
    const int used = static_cast<int>(strlen(msg));
    if (meshes_.any_moving() && used < static_cast<int>(sizeof(msg)))
      snprintf(msg + used, sizeof(msg) - used,
               "Fix lbm/fluid (id %s): moving meshes re-evaluated %.1f nodes per LB step (the lattice has %.0f)\n",
               id, updated / lb_steps_, nodes);
    if (screen) fputs(msg, screen);
    if (logfile) fputs(msg, logfile);
  }
  lb_steps_ = 0;
  meshes_.reset_counters();
  model_.step_seconds = 0.0;
  model_.grain_seconds = 0.0;
}

// --- restart: the lattice goes to a side file (MPI-IO, decomposition independent);
// the restart file itself records that file's name --------------------------------
// write_restart() runs before write_restart_file() and is not told the file name; the
// open stream is, so its path comes from /proc (Linux). The side file is
// <restart file>.<fix ID>.lbm; a relative fallback handles restart files moved with it.
void FixLbmFluid::write_restart(FILE *fp) {
  const double mesh_mass = meshes_.created_mass();  // collective: before rank 0 goes on alone
  if (comm->me != 0) return;
  std::string side;
  char link[64], path[4096];
  snprintf(link, sizeof(link), "/proc/self/fd/%d", fileno(fp));
  const ssize_t len = readlink(link, path, sizeof(path) - 1);
  if (len > 0) {
    path[len] = '\0';
    side = std::string(path) + "." + id + ".lbm";
  }
  // the side file's name, then the fluid mass the moving meshes' covering created (a sum
  // over the ranks, called on all of them by LIGGGHTS's write_restart)
  const int n = static_cast<int>(side.size()) + 1;
  const int size = n + static_cast<int>(sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(side.c_str(), sizeof(char), n, fp);
  fwrite(&mesh_mass, sizeof(double), 1, fp);
}

void FixLbmFluid::restart(char *buf) {
  restart_side_file_ = buf;
  double mesh_mass = 0.0;
  memcpy(&mesh_mass, buf + restart_side_file_.size() + 1, sizeof(double));
  meshes_.set_created_share(comm->me == 0 ? mesh_mass : 0.0);
  if (restart_side_file_.empty() || access(restart_side_file_.c_str(), R_OK) != 0) {
    const auto slash = restart_side_file_.find_last_of('/');
    if (slash != std::string::npos) restart_side_file_ = restart_side_file_.substr(slash + 1);
  }
}

void FixLbmFluid::write_restart_file(char *file) {
  // write_restart() has already recorded the name: derive it the same way
  const std::string side = std::string(file) + "." + id + ".lbm";
  MPI_File fh;
  if (MPI_File_open(world, side.c_str(), MPI_MODE_CREATE | MPI_MODE_WRONLY, MPI_INFO_NULL, &fh) != MPI_SUCCESS) {
    char msg[600];
    snprintf(msg, sizeof(msg), "Fix lbm/fluid (id %s): cannot open restart side file %s", id, side.c_str());
    error->all(FLERR, msg);
  }
  MPI_File_set_size(fh, 0);
  const double header[5] = {kMagicHeaderComponents, static_cast<double>(N_[0]), static_cast<double>(N_[1]),
                            static_cast<double>(N_[2]), static_cast<double>(lat_.components())};
  if (comm->me == 0) MPI_File_write_at(fh, 0, header, 5, MPI_DOUBLE, MPI_STATUS_IGNORE);
  transfer_side_file(fh, true, true, 5);
  MPI_File_close(&fh);
}

// Side-file body, after a header of `header` numbers: for each component and each q the
// global N2 x N1 x N0 array of populations, then (with `covering`) one more of the tag of
// the grain covering each node (-1: none), each rank reading or writing its own block
// through a subarray view (any decomposition).
void FixLbmFluid::transfer_side_file(MPI_File fh, bool write, bool covering, int header) {
  int sizes[3] = {N_[2], N_[1], N_[0]}, subs[3] = {n_[2], n_[1], n_[0]}, starts[3] = {lo_[2], lo_[1], lo_[0]};
  MPI_Datatype block;
  MPI_Type_create_subarray(3, sizes, subs, starts, MPI_ORDER_C, MPI_DOUBLE, &block);
  MPI_Type_commit(&block);
  std::vector<double> buf(lat_.owned());
  const MPI_Offset per_q = static_cast<MPI_Offset>(N_[0]) * N_[1] * N_[2] * sizeof(double);
  const int nc = lat_.components();
  for (int c = 0; c < nc; c++)
  for (int q = 0; q < lb::Q; q++) {
    MPI_File_set_view(fh, header * sizeof(double) + (c * lb::Q + q) * per_q, MPI_DOUBLE, block, "native",
                      MPI_INFO_NULL);
    if (!write) MPI_File_read_all(fh, buf.data(), static_cast<int>(buf.size()), MPI_DOUBLE, MPI_STATUS_IGNORE);
    std::size_t m = 0;
    for (int k = 0; k < n_[2]; k++)
      for (int j = 0; j < n_[1]; j++)
        for (int i = 0; i < n_[0]; i++, m++) {
          double &f = lat_.f(q, c)[lat_.index(i, j, k)];
          if (write) buf[m] = f;
          else f = buf[m];
        }
    if (write) MPI_File_write_all(fh, buf.data(), static_cast<int>(buf.size()), MPI_DOUBLE, MPI_STATUS_IGNORE);
  }
  if (covering) {
    MPI_File_set_view(fh, header * sizeof(double) + nc * lb::Q * per_q, MPI_DOUBLE, block, "native", MPI_INFO_NULL);
    if (write) {
      std::size_t m = 0;
      for (int k = 0; k < n_[2]; k++)
        for (int j = 0; j < n_[1]; j++)
          for (int i = 0; i < n_[0]; i++, m++)
            buf[m] = particles_ ? static_cast<double>(particles_->covering_id(lat_.index(i, j, k))) : -1.0;
      MPI_File_write_all(fh, buf.data(), static_cast<int>(buf.size()), MPI_DOUBLE, MPI_STATUS_IGNORE);
    } else {
      MPI_File_read_all(fh, buf.data(), static_cast<int>(buf.size()), MPI_DOUBLE, MPI_STATUS_IGNORE);
      restart_covering_.assign(lat_.size(), -1.0);
      std::size_t m = 0;
      bool any = false;
      for (int k = 0; k < n_[2]; k++)
        for (int j = 0; j < n_[1]; j++)
          for (int i = 0; i < n_[0]; i++, m++) {
            restart_covering_[lat_.index(i, j, k)] = buf[m];
            any = any || buf[m] >= 0.0;
          }
      int any_all = 0, mine = any ? 1 : 0;
      MPI_Allreduce(&mine, &any_all, 1, MPI_INT, MPI_MAX, world);
      if (!any_all) {
        restart_covering_.clear();
      } else {
        // the refill of a node uncovered next step reads its neighbours' covering, halo too;
        // until then the covered nodes are particle nodes (the guard and VTK skip them)
        model_.halo().exchange_field(lat_, restart_covering_, grid_);
        for (std::size_t s = 0; s < lat_.size(); s++)
          if (restart_covering_[s] >= 0.0 && lat_.solid[s] != 1) lat_.solid[s] = lb::LaddCoupling::kParticle;
      }
    }
  }
  MPI_Type_free(&block);
}

void FixLbmFluid::read_restart_side_file() {
  MPI_File fh;
  if (MPI_File_open(world, restart_side_file_.c_str(), MPI_MODE_RDONLY, MPI_INFO_NULL, &fh) != MPI_SUCCESS)
    fail("cannot open the lattice restart file %s (written beside the restart file by write_restart)",
         restart_side_file_.c_str());
  double header[5] = {0, 0, 0, 0, 1};
  MPI_File_read_at_all(fh, 0, header, 4, MPI_DOUBLE, MPI_STATUS_IGNORE);
  if (header[0] != kMagicHeader && header[0] != kMagicHeaderCovering && header[0] != kMagicHeaderComponents)
    fail("%s is not a lattice restart file", restart_side_file_.c_str());
  const bool with_components = header[0] == kMagicHeaderComponents;
  if (with_components) MPI_File_read_at_all(fh, 4 * sizeof(double), header + 4, 1, MPI_DOUBLE, MPI_STATUS_IGNORE);
  for (int d = 0; d < 3; d++)
    if (static_cast<int>(header[1 + d]) != N_[d])
      fail("lattice restart file %s holds %d nodes in %c, this run has %d", restart_side_file_.c_str(),
           static_cast<int>(header[1 + d]), "xyz"[d], N_[d]);
  if (static_cast<int>(header[4]) != lat_.components())
    fail("lattice restart file %s holds %d fluid component(s), this fix defines %d: declare the same components "
         "(keyword 'component') as the run that wrote it",
         restart_side_file_.c_str(), static_cast<int>(header[4]), lat_.components());
  transfer_side_file(fh, false, header[0] != kMagicHeader, with_components ? 5 : 4);
  MPI_File_close(&fh);
}

double FixLbmFluid::memory_usage() { return static_cast<double>(model_.bytes()); }
