/* fix sphdem/inlet: see fix_sphdem_inlet.h and docs/styles/fix_sphdem_inlet.md. */

#include "fix_sphdem_inlet.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_sphdem_fluid.h"
#include "group.h"
#include "modify.h"
#include "partner_fix.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

// fix ID group sphdem/inlet FLUIDFIX center X Y Z axis NX NY NZ radius R
//     rate Q m3/s|ml/min spacing DX type T [buffer B] [sweep yes|no]
FixSphdemInlet::FixSphdemInlet(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  if (narg < 4) fail("needs the ID of a fix sphdem/fluid: fix ID group sphdem/inlet FLUIDFIX ...");
  fluid_id_ = new char[strlen(arg[3]) + 1];
  strcpy(fluid_id_, arg[3]);
  const FluidsBundle::StyleArgs args(lmp, FluidsBundle::fix_prefix(style, id), narg, arg);
  bool have_center = false, have_axis = false;
  double buffer_spacings = 3.0;  // 2h = 3 dx at h = 1.5 dx: the kernel's support
  for (int iarg = 4; iarg < narg;) {
    const char *key = arg[iarg];
    if (!strcmp(key, "center")) {
      for (int d = 0; d < 3; d++) center_[d] = args.number(iarg + 1 + d, key);
      have_center = true;
      iarg += 4;
    } else if (!strcmp(key, "axis")) {
      for (int d = 0; d < 3; d++) axis_[d] = args.number(iarg + 1 + d, key);
      if (axis_[0] == 0.0 && axis_[1] == 0.0 && axis_[2] == 0.0) fail("keyword 'axis' must not be the zero vector");
      have_axis = true;
      iarg += 4;
    } else if (!strcmp(key, "radius")) {
      radius_ = args.positive(iarg + 1, key);
      iarg += 2;
    } else if (!strcmp(key, "rate")) {
      rate_ = args.positive(iarg + 1, key);
      const char *unit = args.word(iarg + 2, key, "a value and a unit, m3/s or ml/min");
      if (!strcmp(unit, "ml/min")) rate_ *= 1e-6 / 60.0;
      else if (strcmp(unit, "m3/s")) fail("keyword 'rate': unit must be m3/s or ml/min (got '%s')", unit);
      iarg += 3;
    } else if (!strcmp(key, "spacing")) {
      dx_ = args.positive(iarg + 1, key);
      iarg += 2;
    } else if (!strcmp(key, "type")) {
      type_ = args.whole(iarg + 1, key);
      if (type_ > atom->ntypes) fail("keyword 'type': %d is not an atom type (the box has %d)", type_, atom->ntypes);
      iarg += 2;
    } else if (!strcmp(key, "buffer")) {
      buffer_spacings = args.positive(iarg + 1, key);
      iarg += 2;
    } else if (!strcmp(key, "sweep")) {
      const char *v = args.word(iarg + 1, key, "yes or no");
      if (strcmp(v, "yes") && strcmp(v, "no")) fail("keyword 'sweep' takes yes or no (got '%s')", v);
      sweep_ = !strcmp(v, "yes");
      iarg += 2;
    } else {
      fail("unknown keyword '%s'", key);
    }
  }
  if (!have_center) fail("needs keyword 'center X Y Z' (the orifice's centre)");
  if (!have_axis) fail("needs keyword 'axis NX NY NZ' (the direction the liquid enters along)");
  if (radius_ <= 0.0) fail("needs keyword 'radius R' (the orifice's radius)");
  if (rate_ <= 0.0) fail("needs keyword 'rate Q m3/s|ml/min'");
  if (dx_ <= 0.0) fail("needs keyword 'spacing DX' (the fluid's particle spacing)");
  if (type_ <= 0) fail("needs keyword 'type T' (the atom type of the fluid particles)");
  if (!columns_.build(axis_, radius_, dx_, rate_))
    fail("radius %g holds no particle column at spacing %g: the orifice must be at least about 0.7 spacings "
         "wide; refine the fluid or widen the orifice", radius_, dx_);
  buffer_ = buffer_spacings * dx_;

  // the particles in the buffer form a group of their own, ID_buffer
  char name[256];
  snprintf(name, sizeof(name), "%s_buffer", id);
  if (group->find(name) < 0) {
    char *garg[2] = {name, const_cast<char *>("initialize")};  // LIGGGHTS: an empty group
    group->assign(2, garg);
  }
  buffer_group_ = group->find(name);
  buffer_bit_ = group->bitmask[buffer_group_];

  force_reneighbor = 1;
  next_reneighbor = -1;
  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extvector = 0;
  scalar_flag = 1;
  extscalar = 0;
  restart_global = 1;
  nevery = 1;
}

FixSphdemInlet::~FixSphdemInlet() { delete[] fluid_id_; }

int FixSphdemInlet::setmask() { return PRE_EXCHANGE | POST_FORCE | END_OF_STEP; }

void FixSphdemInlet::init() {
  fluid_ = static_cast<FixSphdemFluid *>(FluidsBundle::partner_fix(
      modify, FluidsBundle::StyleArgs(lmp, FluidsBundle::fix_prefix(style, id)), fluid_id_, "sphdem/fluid"));
  if (!atom->radius_flag || !atom->rmass_flag)
    fail("needs per-atom radius and mass: use atom_style granular (or sphere)");
  // The buffer is a reservoir whose velocity is held and whose forces are discarded: coupled
  // to grains, it would drag them without losing momentum itself (in the poppy-seed cell
  // 0.14 N on the seeds over the orifice 0.4 ms after opening, 25 times the jet's momentum
  // flux, digging a cavity above the orifice; docs/validation.md)
  fluid_->add_held_groupbits(buffer_bit_);
  if (domain->triclinic) fail("does not support triclinic boxes");
  // a column must not pass a whole feed pitch in one step: the feed would fall behind
  const double umax = columns_.speed(), pitch = columns_.pitch();
  if (umax * update->dt >= pitch)
    fail("the inflow at %g m/s moves %g feed spacings per time step (the pitch %g): lower the time step below "
         "%g (pitch/u)", umax, umax * update->dt / pitch, pitch, pitch / umax);
  // The liquid is weakly compressible: its density departs by ~(u/c0)^2 at the speed u, and a
  // jet's start into standing liquid is a water hammer of ~u/c0 (docs/choosing_parameters.md:
  // c0 >= 10 u). Fed near the sound speed it expands at the orifice's rim until h passes hmax,
  // whose error then names hmax, not the cause; say it first. The threshold leaves room for the
  // lattice's staircase (the speed up to ~1.3 Q/(pi R^2)) over a c0 of 10 Q/(pi R^2).
  const double c0 = fluid_->model().eos().sound_speed_ref();
  if (!warned_mach_ && umax > kInflowMachWarn * c0) {
    warned_mach_ = true;  // once per fix
    if (comm->me == 0) {
      char msg[700];
      snprintf(msg, sizeof(msg),
               "Fix sphdem/inlet (id %s): the inflow at %g m/s is %.2f of fix sphdem/fluid %s's sound speed c0 = %g "
               "m/s: the weakly compressible liquid's density departs by ~(u/c0)^2 = %.0f%% (1%% at c0 = 10 u); "
               "give fix sphdem/fluid 'soundspeed %g' or 'umax %g'",
               id, umax, umax / c0, fluid_->id, c0, 100.0 * (umax / c0) * (umax / c0), 10.0 * umax, umax);
      error->warning(FLERR, msg);
    }
  }
  // the orifice's centre must lie in the box
  for (int d = 0; d < 3; d++)
    if (center_[d] < domain->boxlo[d] || center_[d] > domain->boxhi[d])
      fail("center %g %g %g lies outside the simulation box", center_[0], center_[1], center_[2]);
  // the orifice (a disc of the radius across the axis) must fit the box: its extent along
  // box direction d is R sqrt(1 - n_d^2); across a periodic side it may wrap, but not
  // overlap itself
  const double *n = columns_.axis();
  const char *dim = "xyz";
  for (int d = 0; d < 3; d++) {
    const double extent = radius_ * std::sqrt(std::fmax(0.0, 1.0 - n[d] * n[d]));
    const double lo = domain->boxlo[d], hi = domain->boxhi[d];
    if (domain->periodicity[d] ? 2.0 * extent > hi - lo
                               : center_[d] - extent < lo - 1e-12 * (hi - lo) || center_[d] + extent > hi + 1e-12 * (hi - lo))
      fail("the orifice (radius %g about center %g %g %g) reaches %g to %g in %c, beyond the box (%g to %g): "
           "narrow the radius or move the center inside", radius_, center_[0], center_[1], center_[2],
           center_[d] - extent, center_[d] + extent, dim[d], lo, hi);
  }
}

void FixSphdemInlet::setup(int) {
  hold_buffer();
  if (due_) next_reneighbor = update->ntimestep + 1;
}

// Feed the due columns. Runs in pre_exchange of the step that end_of_step() asked for,
// after initial_integrate has moved every other particle by this step's u dt.
void FixSphdemInlet::pre_exchange() {
  if (next_reneighbor != update->ntimestep || !due_) return;
  due_ = false;
  const double *n = columns_.axis();
  double fed_liquid = 0.0;
  const int fluidbit = fluid_->groupbit;
  double *sublo = domain->sublo, *subhi = domain->subhi;
  const int nlocal_before = atom->nlocal;
  const int fed = columns_.feed(update->dt, [&](const fluids::sph::InletColumns::Column &c, double along) {
    double x[3];
    fed_liquid += c.volume;  // every rank counts every column; only the owner creates
    for (int d = 0; d < 3; d++) x[d] = center_[d] + c.offset[d] + along * n[d];
    domain->remap(x);
    for (int d = 0; d < 3; d++)
      if (x[d] < sublo[d] || x[d] >= subhi[d]) return;  // another rank's column point
    atom->avec->create_atom(type_, x);
    const int i = atom->nlocal - 1;
    atom->mask[i] = 1 | groupbit | fluidbit | buffer_bit_;
    atom->radius[i] = 0.5 * dx_;
    // the liquid its column carried: in a porous region, that of the pores only (eps dx^3)
    atom->rmass[i] = fluid_->rho0() * c.volume;
    for (int d = 0; d < 3; d++) atom->v[i][d] = columns_.speed() * n[d];
    fluid_->model().reset_atom(i);  // the model's fresh state (fix sphdem/fluid is no create_attribute fix)
    for (int m = 0; m < modify->nfix; m++)
      if (modify->fix[m]->create_attribute) modify->fix[m]->set_arrays(i);
  });
  int local = atom->nlocal - nlocal_before, total = 0;
  MPI_Allreduce(&local, &total, 1, MPI_INT, MPI_SUM, world);
  if (total != fed)
    fail("fed %d particles of %d at step " BIGINT_FORMAT ": a column point fell outside every subdomain", total,
         fed, update->ntimestep);
  fluid_->note_fluid_atoms(fed);
  fed_ += fed;
  fed_volume_ += fed_liquid;
  if (atom->tag_enable) {
    atom->tag_extend();
    atom->natoms += fed;
    if (atom->map_style) {
      atom->nghost = 0;
      atom->map_init();
      atom->map_set();
    }
  }
}

// Buffer particles are a reservoir: the inflow velocity, no force, and the reference
// density (they slide past the orifice's rim, whose particles would compress some and
// expand others; released like that, the jet scattered).
void FixSphdemInlet::post_force(int) { hold_buffer(); }

void FixSphdemInlet::hold_buffer() {
  const double *n = columns_.axis();
  const double u = columns_.speed();
  double **v = atom->v, **f = atom->f;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & buffer_bit_)) continue;
    for (int d = 0; d < 3; d++) {
      f[i][d] = 0.0;
      v[i][d] = u * n[d];
    }
    // the reference superficial density: eps rho0 where grains take part of the volume
    fluid_->model().hold_at_reference(i);
  }
}

// Release particles that have left the buffer; plan the next feed. With `sweep` (the
// default) the liquid that has come back into the buffer's cylinder (within the radius, from
// a buffer's length below the orifice to the buffer's end) joins it: the inflow fills the
// orifice, so liquid there moves with it. Left free, such an atom sits in the stream of held
// atoms, whose creation continuity never sees but whose departure it does: its density
// falls at every layer fed (the unfilled share of `unfilled yes` grew to 11 eps rho0 in the
// poppy-seed cell) while its kernel fills with the new layers, up to 3 times its own share
// at zero pressure (docs/validation.md, "The criterion run at dx 0.3 mm").
void FixSphdemInlet::end_of_step() {
  const double *n = columns_.axis();
  double **x = atom->x;
  int *mask = atom->mask;
  double sum[2] = {0.0, 0.0};
  for (int i = 0; i < atom->nlocal; i++) {
    if (sweep_ && !(mask[i] & buffer_bit_) && fluid_->mobile_liquid(mask[i])) {
      double r[3] = {x[i][0] - center_[0], x[i][1] - center_[1], x[i][2] - center_[2]};
      domain->minimum_image(r);
      const double along = r[0] * n[0] + r[1] * n[1] + r[2] * n[2];
      const double across2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] - along * along;
      if (along >= -buffer_ && along < buffer_ && across2 < radius_ * radius_) {
        mask[i] |= buffer_bit_;
      }
    }
    if (!(mask[i] & buffer_bit_)) continue;
    sum[0] += fluid_->model().fields().eps[i];
    sum[1] += 1.0;
    const double along = (x[i][0] - center_[0]) * n[0] + (x[i][1] - center_[1]) * n[1] + (x[i][2] - center_[2]) * n[2];
    if (along >= buffer_) atom->mask[i] &= ~buffer_bit_;
  }
  // Porosity at the orifice (grains resting on it): the buffer's mean. The liquid then
  // fills the pores only: particles of mass eps rho0 dx^3 at the interstitial speed
  // Q / (eps N dx^2), so that the superficial density is eps rho0 and the rate still Q.
  double all[2];
  MPI_Allreduce(sum, all, 2, MPI_DOUBLE, MPI_SUM, world);
  eps_in_ = all[1] > 0.0 ? all[0] / all[1] : 1.0;
  const double u = columns_.speed_for(rate_ / eps_in_);
  const double pitch = columns_.pitch();
  if (u * update->dt >= pitch)
    fail("the inflow at %g m/s (interstitial, porosity %g at the orifice) moves %g feed spacings per time step "
         "at step " BIGINT_FORMAT ": lower the time step below %g (pitch/u)", u, eps_in_, u * update->dt / pitch,
         update->ntimestep, pitch / u);
  columns_.set_speed(u);
  // every rank keeps every column's travel (the same arithmetic): they agree on when
  if (columns_.advance(update->dt, rate_)) {
    due_ = true;
    next_reneighbor = update->ntimestep + 1;
  }
}

// fed volume (m3), fed particles, mean inflow speed (m/s)
double FixSphdemInlet::compute_vector(int n) {
  if (n == 0) return fed_volume_;
  if (n == 1) return fed_;
  return columns_.speed();
}

double FixSphdemInlet::compute_scalar() { return fed_volume_; }

// the columns' progress and the liquid each carries towards its next particle, so that a
// restarted run feeds the same particles with the same masses on the same lattice. The
// column count is stored negated to mark this layout (travel, volume per column); a file
// with it positive holds the travel alone.
void FixSphdemInlet::write_restart(FILE *fp) {
  if (comm->me != 0) return;
  const auto &cols = columns_.columns();
  const int n = 3 + 2 * static_cast<int>(cols.size());
  std::vector<double> buf;
  buf.push_back(fed_);
  buf.push_back(fed_volume_);
  buf.push_back(-static_cast<double>(cols.size()));
  for (const auto &c : cols) {
    buf.push_back(c.travel);
    buf.push_back(c.volume);
  }
  int size = n * static_cast<int>(sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(buf.data(), sizeof(double), n, fp);
}

void FixSphdemInlet::restart(char *buf) {
  const double *list = reinterpret_cast<double *>(buf);
  auto &cols = columns_.columns();
  const bool with_volume = list[2] < 0.0;
  const auto stored = static_cast<std::size_t>(std::fabs(list[2]));
  if (stored != cols.size())
    fail("the restart file's inlet has %d columns, this one %d: keep center, axis, radius and spacing",
         static_cast<int>(stored), static_cast<int>(cols.size()));
  fed_ = list[0];
  fed_volume_ = list[1];
  for (std::size_t c = 0; c < cols.size(); c++) {
    cols[c].travel = list[3 + (with_volume ? 2 * c : c)];
    if (with_volume) cols[c].volume = list[4 + 2 * c];
    cols[c].due = false;
  }
}
