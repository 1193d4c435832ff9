/* LIGGGHTS meshes for the bundle's styles: see mesh_fixes.h. */
#include "mesh_fixes.h"

#include <algorithm>
#include <cstring>

#include <mpi.h>

#include "comm.h"
#include "fix_mesh_surface.h"
#include "modify.h"
#include "tri_mesh.h"

using namespace LAMMPS_NS;
namespace lb = fluids::lb;

namespace FluidsBundle {

FixMeshSurface *find_mesh_fix(LAMMPS *lmp, const StyleArgs &args, const char *keyword, const char *id) {
  const int i = lmp->modify->find_fix(id);
  if (i < 0) args.fail("keyword '%s': fix '%s' does not exist (name a fix mesh/surface)", keyword, id);
  Fix *f = lmp->modify->fix[i];
  if (std::strncmp(f->style, "mesh/surface", 12))
    args.fail("keyword '%s': fix '%s' is a %s fix, not a fix mesh/surface", keyword, id, f->style);
  return static_cast<FixMeshSurface *>(f);
}

void gather_mesh(LAMMPS *lmp, FixMeshSurface *fix, double ***v, std::vector<lb::Triangle> &tris,
                 std::vector<double> &vel) {
  TriMesh *mesh = fix->triMesh();
  const int n = mesh->sizeLocal();
  constexpr int kPer = 19;  // id, 9 coordinates, 9 velocities
  std::vector<double> mine(static_cast<std::size_t>(n) * kPer);
  for (int i = 0; i < n; i++) {
    double *o = &mine[static_cast<std::size_t>(i) * kPer];
    o[0] = mesh->id(i);
    for (int j = 0; j < 3; j++) {
      double x[3];
      mesh->node(i, j, x);
      for (int d = 0; d < 3; d++) {
        o[1 + 3 * j + d] = x[d];
        o[10 + 3 * j + d] = v ? v[i][j][d] : 0.0;
      }
    }
  }
  const int nprocs = lmp->comm->nprocs;
  std::vector<int> counts(nprocs), displs(nprocs);
  int count = static_cast<int>(mine.size());
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, lmp->world);
  int total = 0;
  for (int p = 0; p < nprocs; p++) {
    displs[p] = total;
    total += counts[p];
  }
  std::vector<double> all(total);
  MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, lmp->world);
  const int nt = total / kPer;
  std::vector<int> order(nt);
  for (int t = 0; t < nt; t++) order[t] = t;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return all[a * kPer] < all[b * kPer]; });
  tris.clear();
  vel.clear();
  double last = -1.0;
  for (int t : order) {
    const double *o = &all[static_cast<std::size_t>(t) * kPer];
    if (o[0] == last) continue;  // before LIGGGHTS distributes a mesh every rank holds it
    last = o[0];
    lb::Triangle T;
    for (int j = 0; j < 3; j++)
      for (int d = 0; d < 3; d++) T.v[j][d] = o[1 + 3 * j + d];
    tris.push_back(T);
    vel.insert(vel.end(), o + 10, o + 19);
  }
}

}  // namespace FluidsBundle
