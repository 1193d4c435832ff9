/* fix sphdem/wall: see fix_sphdem_wall.h and docs/styles/fix_sphdem_wall.md. */

#include "fix_sphdem_wall.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include <mpi.h>

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "core/sph/mesh_wall.h"
#include "domain.h"
#include "fix_mesh_surface.h"
#include "lattice.h"
#include "mesh_fixes.h"
#include "modify.h"
#include "tri_mesh.h"

using namespace LAMMPS_NS;
namespace lb = fluids::lb;

namespace {
bool is_keyword(const char *w) {
  return !strcmp(w, "mesh") || !strcmp(w, "type") || !strcmp(w, "spacing") || !strcmp(w, "origin") ||
         !strcmp(w, "layers");
}
}  // namespace

// fix ID group sphdem/wall mesh MESHFIX [MESHFIX ...] type T [spacing DX] [origin OX OY OZ] [layers N]
FixSphdemWall::FixSphdemWall(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  const FluidsBundle::StyleArgs args(lmp, FluidsBundle::fix_prefix(style, id), narg, arg);
  for (int iarg = 3; iarg < narg;) {
    const char *key = arg[iarg];
    if (!strcmp(key, "mesh")) {
      iarg++;
      while (iarg < narg && !is_keyword(arg[iarg])) {
        FluidsBundle::find_mesh_fix(lmp, args, "mesh", arg[iarg]);
        meshes_.emplace_back(arg[iarg++]);
      }
      if (meshes_.empty()) fail("keyword 'mesh' needs the IDs of one or more fix mesh/surface");
    } else if (!strcmp(key, "type")) {
      type_ = args.whole(iarg + 1, key);
      if (type_ > atom->ntypes) fail("keyword 'type': atom type %s is above the box's %d types", arg[iarg + 1], atom->ntypes);
      iarg += 2;
    } else if (!strcmp(key, "spacing")) {
      dx_ = args.positive(iarg + 1, key);
      iarg += 2;
    } else if (!strcmp(key, "origin")) {
      for (int d = 0; d < 3; d++) {
        origin_[d] = args.number(iarg + 1 + d, key);
        if (origin_[d] < 0.0 || origin_[d] >= 1.0)
          fail("keyword 'origin': each value must be in [0, 1) (a fraction of the spacing; got %s)", arg[iarg + 1 + d]);
      }
      iarg += 4;
    } else if (!strcmp(key, "layers")) {
      layers_ = args.whole(iarg + 1, key);
      iarg += 2;
    } else {
      fail("unknown keyword '%s'", key);
    }
  }
  if (meshes_.empty()) fail("keyword 'mesh' is required (the fix mesh/surface IDs of the walls)");
  if (type_ == 0) fail("keyword 'type' is required (the atom type of the boundary particles)");
  if (dx_ == 0.0) {
    // the liquid's lattice: the spacing of the last `lattice sc` command
    Lattice *L = domain->lattice;
    if (!L || L->style != 1 /* SC */ || L->xlattice != L->ylattice || L->xlattice != L->zlattice)
      fail("keyword 'spacing' is required without a cubic 'lattice sc DX' (the liquid's particle spacing)");
    dx_ = L->xlattice;
  }
  if (domain->triclinic) fail("needs an orthogonal box (got a triclinic one)");
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;
  restart_global = 1;
}

void FixSphdemWall::check_static(const char *when) {
  for (const std::string &m : meshes_) {
    FixMeshSurface *f = FluidsBundle::find_mesh_fix(lmp, FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)),
                                                    "mesh", m.c_str());
    if (f->triMesh()->isMoving())
      fail("keyword 'mesh': fix %s moves (fix move/mesh)%s: moving meshes are not supported yet, the boundary "
           "particles stand still; keep the mesh still (or use fix lbm/fluid's `mesh` for a moving wall)",
           m.c_str(), when);
  }
}

// The boundary particles, once, when the fix is defined (so that groups and `set` commands
// after it find them, as after create_atoms); not again after a restart, whose file holds them.
void FixSphdemWall::post_create() {
  check_static("");
  if (created_ >= 0.0) return;
  const double dx = dx_;
  long lo[3], hi[3];
  for (int d = 0; d < 3; d++) {
    // the grid nodes x = (i + o) dx in [boxlo, boxhi)
    lo[d] = static_cast<long>(std::ceil(domain->boxlo[d] / dx - origin_[d]));
    hi[d] = static_cast<long>(std::ceil(domain->boxhi[d] / dx - origin_[d])) - 1;
  }
  std::vector<lb::Triangle> tris;
  std::vector<double> vel;
  std::vector<std::array<long, 3>> nodes;
  for (const std::string &m : meshes_) {
    FixMeshSurface *f = FluidsBundle::find_mesh_fix(lmp, FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)),
                                                    "mesh", m.c_str());
    FluidsBundle::gather_mesh(lmp, f, nullptr, tris, vel);
    for (lb::Triangle &T : tris)
      for (int j = 0; j < 3; j++)
        for (int d = 0; d < 3; d++) T.v[j][d] = T.v[j][d] / dx - origin_[d];
    lb::TriangleSurface surf;
    surf.set(tris);
    if (surf.size() == 0) fail("keyword 'mesh': fix %s has no triangles", m.c_str());
    if (surf.nonmanifold_edges())
      fail("keyword 'mesh': fix %s has %zu edges shared by more than two triangles: which side is behind it is not "
           "defined there; give a surface that is a manifold", m.c_str(), surf.nonmanifold_edges());
    if (surf.flipped_edges())
      fail("keyword 'mesh': fix %s has %zu edges whose two triangles face opposite ways (normals flip across them): "
           "orient the STL consistently (every triangle's vertices in the same turning sense)", m.c_str(),
           surf.flipped_edges());
    const fluids::sph::WallNodes w = fluids::sph::wall_nodes(surf, layers_, lo, hi);
    if (w.nodes.empty())
      fail("keyword 'mesh': no node of the lattice (spacing %g, origin %g %g %g) lies behind fix %s inside the box: "
           "the boundary particles lie opposite the triangles' normals (a container needs inward normals)",
           dx, origin_[0], origin_[1], origin_[2], m.c_str());
    nodes.insert(nodes.end(), w.nodes.begin(), w.nodes.end());
  }
  // a node behind two meshes (where they meet) is one particle
  std::sort(nodes.begin(), nodes.end(), [](const std::array<long, 3> &a, const std::array<long, 3> &b) {
    return a[2] != b[2] ? a[2] < b[2] : a[1] != b[1] ? a[1] < b[1] : a[0] < b[0];
  });
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  // each rank creates those in its sub-domain (the upper faces belong to the next rank)
  const int nlocal_before = atom->nlocal;
  for (const auto &n : nodes) {
    double x[3];
    bool mine = true;
    for (int d = 0; d < 3; d++) {
      x[d] = (n[d] + origin_[d]) * dx;
      if (x[d] < domain->sublo[d] || x[d] >= domain->subhi[d]) mine = false;
    }
    if (!mine) continue;
    atom->avec->create_atom(type_, x);
    atom->mask[atom->nlocal - 1] |= groupbit;
  }
  for (int i = nlocal_before; i < atom->nlocal; i++)
    for (int m = 0; m < modify->nfix; m++)
      if (modify->fix[m]->create_attribute) modify->fix[m]->set_arrays(i);
  bigint nlocal = atom->nlocal;
  MPI_Allreduce(&nlocal, &atom->natoms, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (atom->tag_enable) atom->tag_extend();
  if (atom->map_style) {
    atom->nghost = 0;
    atom->map_init();
    atom->map_set();
  }
  created_ = static_cast<double>(nodes.size());
  if (comm->me == 0) {
    char line[512];
    snprintf(line, sizeof(line),
             "Fix sphdem/wall (id %s): created %.0f boundary particles of type %d behind %zu mesh(es), %d layers of "
             "spacing %g\n", id, created_, type_, meshes_.size(), layers_, dx);
    if (screen) fputs(line, screen);
    if (logfile) fputs(line, logfile);
  }
}

void FixSphdemWall::init() { check_static(" since fix sphdem/wall made its boundary particles"); }

double FixSphdemWall::compute_scalar() { return created_; }

void FixSphdemWall::write_restart(FILE *fp) {
  if (comm->me == 0) {
    const int size = sizeof(double);  // the record's size in bytes, as read_restart expects
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&created_, sizeof(double), 1, fp);
  }
}

void FixSphdemWall::restart(char *buf) { created_ = reinterpret_cast<double *>(buf)[0]; }
