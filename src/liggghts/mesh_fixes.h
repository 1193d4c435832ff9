/* The one place that reads LIGGGHTS meshes (fix mesh/surface) for the bundle's styles:
   fix lbm/fluid's keyword `mesh` (lbm_meshes.h) and fix sphdem/wall (fix_sphdem_wall.h).
   Finding a mesh fix by ID (with the errors that name the style, keyword and value) and
   gathering its triangles, on every rank, in the host's coordinates; the callers map them
   into their own (lattice units, the SPH wall grid) and hand them to the host-free core. */
#ifndef FLUIDS_MESH_FIXES_H
#define FLUIDS_MESH_FIXES_H

#include <vector>

#include "pointers.h"
#include "core/lb/mesh_solid.h"
#include "style_args.h"

namespace LAMMPS_NS {
class FixMeshSurface;
}

namespace FluidsBundle {

// The fix mesh/surface of ID `id`, or an error of `args` naming keyword `keyword`:
// "keyword 'mesh': fix 'box' does not exist (name a fix mesh/surface)",
// "keyword 'mesh': fix 'grav' is a gravity fix, not a fix mesh/surface".
LAMMPS_NS::FixMeshSurface *find_mesh_fix(LAMMPS_NS::LAMMPS *lmp, const StyleArgs &args, const char *keyword,
                                         const char *id);

// Every triangle of the mesh (all ranks, each once, ordered by the mesh's global element id,
// so that what the callers derive does not depend on the decomposition), vertices in the
// host's coordinates; with v (the mesh's per-node velocity property, or nullptr) the node
// velocities, 9 per triangle (zero without v).
void gather_mesh(LAMMPS_NS::LAMMPS *lmp, LAMMPS_NS::FixMeshSurface *fix, double ***v,
                 std::vector<fluids::lb::Triangle> &tris, std::vector<double> &vel);

}  // namespace FluidsBundle

#endif
