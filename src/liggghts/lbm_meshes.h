/* The meshes of fix lbm/fluid's keyword `mesh`: LIGGGHTS fix mesh/surface walls as lattice
   solids (docs/styles/fix_lbm_fluid.md). This adapter only reads each mesh's triangles (and,
   for a mesh that fix move/mesh moves, its node velocities) and hands them, in lattice
   coordinates, to the host-free core: src/core/lb/mesh_solid.h says which nodes lie behind
   them, src/core/lb/ladd.h (a coupling of its own, flag kMesh) covers and uncovers the
   nodes of moving ones and bounces their links back with the wall's velocity, which gives
   the force and torque on each mesh. A static mesh's nodes are static solid (flag 1), like
   a `solid` region's. */
#ifndef FLUIDS_LBM_MESHES_H
#define FLUIDS_LBM_MESHES_H

#include <memory>
#include <string>
#include <vector>

#include "pointers.h"
#include "core/lb/ladd.h"
#include "core/lb/mesh_solid.h"
#include "core/lb/model.h"

namespace LAMMPS_NS {
class FixLbmFluid;
class FixMeshSurface;
}

namespace FluidsBundle {

class LbmMeshes : public fluids::lb::GrainHooks {
 public:
  void add(const char *id) { meshes_.push_back(Mesh{id}); }
  int count() const { return static_cast<int>(meshes_.size()); }
  // whether the lattice step must call this object's hooks (moving meshes, or the force on
  // static ones)
  bool active() const { return !meshes_.empty(); }
  bool any_moving() const {
    for (const Mesh &m : meshes_)
      if (m.moving) return true;
    return false;
  }
  // At every init: find the fixes (errors name fix lbm/fluid's keyword), moving or not.
  void find(LAMMPS_NS::LAMMPS *lmp, LAMMPS_NS::FixLbmFluid *fluid);
  // Once, with the geometry: the static meshes' nodes into lat.solid (1), before the wall
  // links are found; then (after them) the moving meshes' covering.
  void static_solids(fluids::lb::Lattice &lat);
  void moving_covering(fluids::lb::Lattice &lat);
  // the grain coupling, which runs after the meshes in each hook
  void set_grains(fluids::lb::GrainHooks *grains) { grains_ = grains; }

  bool map_grains(fluids::lb::Lattice &lat) override;
  void refill_grains(fluids::lb::Lattice &lat) override;
  void bounce_grains(fluids::lb::Lattice &lat) override;
  void grain_virtual_fluid(const fluids::lb::Lattice &lat, const fluids::lb::ShanChen &sc,
                           fluids::lb::ComponentFields &fields) override {
    if (grains_) grains_->grain_virtual_fluid(lat, sc, fields);
  }
  void grain_interaction(const fluids::lb::Lattice &lat, const fluids::lb::ShanChen &sc,
                         const fluids::lb::ComponentFields &fields) override {
    if (grains_) grains_->grain_interaction(lat, sc, fields);
  }
  // after the LB steps of a DEM step: the mean force and torque of each moving mesh
  void finish_lb_steps(int nsub);
  // force (c 0..2) and torque about the mesh's reference point (3..5), script units
  double output(int mesh, int c) const { return meshes_[mesh].out[c]; }
  // lattice velocity at block node (i, j, k) of the moving mesh covering storage node s
  bool node_velocity(std::size_t s, int i, int j, int k, double u[3]) const;
  // nodes re-evaluated by the incremental updates since the last reset (all ranks;
  // collective), for the end-of-run line
  double updated_nodes() const;
  void reset_counters() { updated_ = 0.0; }
  // fluid mass the moving meshes created (+) or removed (-) by covering and uncovering since
  // the start, script units: this rank's share (collective sum: created_mass()); a restart
  // puts the total on rank 0
  double created_mass() const;
  double created_share() const { return created_; }
  void set_created_share(double m) { created_ = m; }

 private:
  struct Mesh {
    std::string id;
    LAMMPS_NS::FixMeshSurface *fix = nullptr;
    bool moving = false;
    fluids::lb::TriangleSurface surface;
    std::vector<fluids::lb::Triangle> at;  // the positions the classification is of
    std::vector<std::uint8_t> behind;      // per storage node
    std::vector<std::size_t> nodes;        // the nodes behind it (moving meshes)
    double v[3] = {0, 0, 0}, omega[3] = {0, 0, 0}, centre[3] = {0, 0, 0};  // rigid motion, lattice
    // a static mesh: the links from owned fluid nodes into its nodes (fluid node, direction)
    std::vector<std::pair<std::size_t, int>> links;
    double sum[6] = {0, 0, 0, 0, 0, 0};    // exchange of this DEM step's LB steps, lattice units
    double out[6] = {0, 0, 0, 0, 0, 0};
  };
  template <class... A> [[noreturn]] void fail(const char *fmt, A... a) const;
  // every triangle of mesh m (all ranks, by global id) in global lattice coordinates, and the
  // lattice velocities of their nodes (9 per triangle) for a moving mesh (zero where it
  // carries none yet, before its fix move/mesh set up; need_velocity: an error then)
  void gather(Mesh &m, std::vector<fluids::lb::Triangle> &tris, std::vector<double> &vel, bool need_velocity = false);
  void rigid_motion(Mesh &m, const std::vector<fluids::lb::Triangle> &tris, const std::vector<double> &vel);
  void classify(Mesh &m, const std::vector<fluids::lb::Triangle> &tris);
  void check(const Mesh &m);

  LAMMPS_NS::LAMMPS *lmp_ = nullptr;
  LAMMPS_NS::FixLbmFluid *fluid_ = nullptr;
  std::vector<Mesh> meshes_;
  fluids::lb::BlockNodes block_;
  std::unique_ptr<fluids::lb::MeshSolid> solid_;
  std::vector<fluids::lb::Triangle> tris_;  // scratch of the per-step gather
  std::vector<double> vel_;
  std::vector<std::size_t> flips_;
  fluids::lb::LaddCoupling ladd_{fluids::lb::LaddCoupling::kMesh};
  fluids::lb::ParticleExchange ex_;
  std::vector<fluids::lb::LbParticle> bodies_;
  std::vector<int> body_mesh_;
  fluids::lb::GrainHooks *grains_ = nullptr;
  double updated_ = 0.0;
  double created_ = 0.0;  // script units, this rank
  bool set_up_ = false;  // the lattice's geometry holds the meshes
};

}  // namespace FluidsBundle

#endif
