/* compute fluids/atom: see compute_fluids_atom.h and docs/styles/compute_fluids_atom.md. */

#include "compute_fluids_atom.h"

#include <cstring>

#include "atom.h"
#include "fix.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

using namespace LAMMPS_NS;

// compute ID group fluids/atom FIXID
ComputeFluidsAtom::ComputeFluidsAtom(LAMMPS *lmp, int &iarg, int narg, char **arg)
    : Compute(lmp, iarg, narg, arg) {
  if (narg != 4) fail("needs exactly the ID of a fix with per-atom output: compute ID group fluids/atom FIXID");
  fix_id_ = new char[strlen(arg[3]) + 1];
  strcpy(fix_id_, arg[3]);
  // the column count must be known now: dump custom and variables check c_ID[i] against it
  // when they are defined, so the fix must exist before this compute
  const Fix *fix = source();
  ncols_ = fix->size_peratom_cols;
  peratom_flag = 1;
  size_peratom_cols = ncols_;
}

ComputeFluidsAtom::~ComputeFluidsAtom() {
  delete[] fix_id_;
  memory->destroy(vec_);
  memory->destroy(arr_);
}

Fix *ComputeFluidsAtom::source() const {
  const int ifix = modify->find_fix(fix_id_);
  if (ifix < 0) fail("fix '%s' does not exist (define the fix before this compute)", fix_id_);
  Fix *fix = modify->fix[ifix];
  if (!fix->peratom_flag) fail("fix '%s' (style %s) has no per-atom output", fix_id_, fix->style);
  return fix;
}

void ComputeFluidsAtom::init() {
  // a fix redefined under the same ID between runs may have another shape
  if (source()->size_peratom_cols != ncols_)
    fail("fix '%s' now has %d per-atom columns, not the %d this compute was defined with (define the compute again)",
         fix_id_, source()->size_peratom_cols, ncols_);
}

void ComputeFluidsAtom::compute_peratom() {
  invoked_peratom = update->ntimestep;
  const Fix *fix = source();
  // the same rule as a dump's or a variable's f_ID: the fix's per-atom values are current
  // only on steps that are multiples of its peratom_freq
  if (fix->peratom_freq > 0 && update->ntimestep % fix->peratom_freq)
    fail("fix '%s' is not current at step " BIGINT_FORMAT " (its per-atom output is made every %d steps)",
         fix_id_, update->ntimestep, fix->peratom_freq);

  const int nlocal = atom->nlocal;
  if (atom->nmax > nmax_) {
    nmax_ = atom->nmax;
    if (ncols_ == 0) {
      memory->destroy(vec_);
      memory->create(vec_, nmax_, "fluids/atom:vector");
      vector_atom = vec_;
    } else {
      memory->destroy(arr_);
      memory->create(arr_, nmax_, ncols_, "fluids/atom:array");
      array_atom = arr_;
    }
  }
  const int *mask = atom->mask;
  for (int i = 0; i < nlocal; i++) {
    const bool in_group = mask[i] & groupbit;
    if (ncols_ == 0) {
      vec_[i] = in_group ? fix->vector_atom[i] : 0.0;
    } else {
      for (int k = 0; k < ncols_; k++) arr_[i][k] = in_group ? fix->array_atom[i][k] : 0.0;
    }
  }
}

double ComputeFluidsAtom::memory_usage() { return static_cast<double>(nmax_) * (ncols_ ? ncols_ : 1) * sizeof(double); }
