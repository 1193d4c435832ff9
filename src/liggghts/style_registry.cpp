/* The one place where the bundle reaches into LIGGGHTS to register its styles.

   Two facts of LIGGGHTS 3.8 shape this file:
   1. Force::pair_map is public, but Modify::fix_map and Modify::compute_map are private.
      The C++ rule that explicit template instantiations may name private members gives a
      standard, well-defined way to obtain a pointer-to-member for them (FixMapAccess,
      ComputeMapAccess below).
   2. The `clear` command destroys Modify and Force and builds new ones through
      LAMMPS::create(), which drops every registration. libliggghts.so calls create()
      through its PLT, both from the LAMMPS constructor and from Input::clear(), so an
      executable that defines LAMMPS::create() itself (and exports it, -rdynamic) is
      called instead. Our definition runs the stock create() (found with
      dlsym(RTLD_NEXT)) and then registers the bundle's styles, so they exist in every
      LAMMPS instance this driver makes, after `clear` too. No LIGGGHTS source is changed. */

#include "style_registry.h"

#include <dlfcn.h>
#include <cstdlib>
#include <map>
#include <string>

#include "compute.h"
#include "force.h"
#include "lammps.h"
#include "modify.h"

// style headers, declarations
#include "bundle_style_compute.h"
#include "bundle_style_fix.h"
#include "bundle_style_pair.h"

using namespace LAMMPS_NS;

namespace {

using FixCreatorFn = Fix *(*)(LAMMPS *, int, char **);
using FixMap = std::map<std::string, FixCreatorFn>;
// LIGGGHTS 3.8's creator passes the argument index that Compute's constructor advances
using ComputeCreatorFn = Compute *(*)(LAMMPS *, int, int, char **);
using ComputeMap = std::map<std::string, ComputeCreatorFn>;

// Pointer-to-private-member through explicit instantiation (see the file comment).
struct FixMapAccess { using type = FixMap *Modify::*; };
template <typename Tag, typename Tag::type Member>
struct PrivateMember { friend typename Tag::type member_of(Tag) { return Member; } };
typename FixMapAccess::type member_of(FixMapAccess);
template struct PrivateMember<FixMapAccess, &Modify::fix_map>;
struct ComputeMapAccess { using type = ComputeMap *Modify::*; };
typename ComputeMapAccess::type member_of(ComputeMapAccess);
template struct PrivateMember<ComputeMapAccess, &Modify::compute_map>;

template <typename T> Fix *make_fix(LAMMPS *lmp, int narg, char **arg) { return new T(lmp, narg, arg); }
template <typename T> Pair *make_pair(LAMMPS *lmp) { return new T(lmp); }
template <typename T> Compute *make_compute(LAMMPS *lmp, int iarg, int narg, char **arg) {
  return new T(lmp, iarg, narg, arg);
}

const char *const fix_style_names[] = {
#define FIX_CLASS
#define FixStyle(key, Class) #key,
#include "bundle_style_fix.h"
#undef FixStyle
#undef FIX_CLASS
    nullptr};

const char *const pair_style_names[] = {
#define PAIR_CLASS
#define PairStyle(key, Class) #key,
#include "bundle_style_pair.h"
#undef PairStyle
#undef PAIR_CLASS
    nullptr};

const char *const compute_style_names[] = {
#define COMPUTE_CLASS
#define ComputeStyle(key, Class) #key,
#include "bundle_style_compute.h"
#undef ComputeStyle
#undef COMPUTE_CLASS
    nullptr};

}  // namespace

namespace FluidsBundle {

void register_styles(LAMMPS *lmp) {
  FixMap &fixes = *(lmp->modify->*member_of(FixMapAccess()));
#define FIX_CLASS
#define FixStyle(key, Class) fixes[#key] = &make_fix<Class>;
#include "bundle_style_fix.h"
#undef FixStyle
#undef FIX_CLASS

  auto &pairs = *lmp->force->pair_map;
#define PAIR_CLASS
#define PairStyle(key, Class) pairs[#key] = &make_pair<Class>;
#include "bundle_style_pair.h"
#undef PairStyle
#undef PAIR_CLASS

  ComputeMap &computes = *(lmp->modify->*member_of(ComputeMapAccess()));
#define COMPUTE_CLASS
#define ComputeStyle(key, Class) computes[#key] = &make_compute<Class>;
#include "bundle_style_compute.h"
#undef ComputeStyle
#undef COMPUTE_CLASS
}

void print_styles(FILE *out) {
  std::fprintf(out, "\nFluid styles of this bundle (registered in build/bin/liggghts):\n\n* Fix styles:\n");
  for (const char *const *s = fix_style_names; *s; ++s) std::fprintf(out, "  %s\n", *s);
  std::fprintf(out, "* Pair styles:\n");
  for (const char *const *s = pair_style_names; *s; ++s) std::fprintf(out, "  %s\n", *s);
  std::fprintf(out, "* Compute styles:\n");
  for (const char *const *s = compute_style_names; *s; ++s) std::fprintf(out, "  %s\n", *s);
  std::fprintf(out, "\n");
}

}  // namespace FluidsBundle

// Interposes libliggghts.so's LAMMPS::create(); see the file comment.
void LAMMPS_NS::LAMMPS::create() {
  using CreateFn = void (*)(LAMMPS *);
  static CreateFn stock_create =
      reinterpret_cast<CreateFn>(dlsym(RTLD_NEXT, "_ZN9LAMMPS_NS6LAMMPS6createEv"));
  if (!stock_create) {
    std::fprintf(stderr, "ERROR: fluids bundle: LAMMPS::create() not found in libliggghts.so (%s)\n",
                 dlerror());
    std::abort();
  }
  stock_create(this);
  FluidsBundle::register_styles(this);
}
