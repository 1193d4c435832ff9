/* The bundle's style registry: adds every fix and pair style of this bundle to a
   LIGGGHTS instance, and keeps them registered across the `clear` command. */
#ifndef FLUIDS_STYLE_REGISTRY_H
#define FLUIDS_STYLE_REGISTRY_H

#include <cstdio>

namespace LAMMPS_NS { class LAMMPS; }

namespace FluidsBundle {

// Insert the bundle's fix, pair and compute styles into lmp->modify and lmp->force.
void register_styles(LAMMPS_NS::LAMMPS *lmp);

// Print the bundle's styles (for `liggghts -h`).
void print_styles(FILE *out);

}  // namespace FluidsBundle

#endif
