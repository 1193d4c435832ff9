/* fix lbm/fluid's meshes: see lbm_meshes.h. */
#include "lbm_meshes.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <mpi.h>

#include "comm.h"
#include "domain.h"
#include "fix_lbm_fluid.h"
#include "fix_mesh_surface.h"
#include "mesh_fixes.h"
#include "modify.h"
#include "multi_vector_container.h"
#include "style_args.h"
#include "tri_mesh.h"
#include "update.h"

using namespace LAMMPS_NS;
namespace lb = fluids::lb;

namespace FluidsBundle {

template <class... A> void LbmMeshes::fail(const char *fmt, A... a) const {
  StyleArgs(lmp_, fix_prefix(fluid_->style, fluid_->id)).fail(fmt, a...);
}

void LbmMeshes::find(LAMMPS *lmp, FixLbmFluid *fluid) {
  lmp_ = lmp;
  fluid_ = fluid;
  for (Mesh &m : meshes_) {
    m.fix = find_mesh_fix(lmp, StyleArgs(lmp_, fix_prefix(fluid_->style, fluid_->id)), "mesh", m.id.c_str());
    const bool moving = m.fix->triMesh()->isMoving();
    // the lattice holds a static mesh's nodes as static solid, a moving one's as a body: which
    // it is was settled when the lattice was set up
    if (set_up_ && moving != m.moving)
      fail("keyword 'mesh': fix %s %s since the lattice was set up (its first run); define (or unfix) fix "
           "move/mesh before the first run", m.id.c_str(), moving ? "moves" : "no longer moves");
    m.moving = moving;
    if (m.moving && fluid->components() > 1)
      fail("keyword 'mesh': fix %s moves (fix move/mesh), and moving meshes in a fluid of several components are "
           "not supported (a static mesh is); keep it still or use one component", m.id.c_str());
  }
}

// Every triangle of the mesh, on every rank, ordered by the mesh's global element id
// (mesh_fixes.h), in lattice coordinates of the global lattice (node g at g) and lattice
// velocities.
void LbmMeshes::gather(Mesh &m, std::vector<lb::Triangle> &tris, std::vector<double> &vel, bool need_velocity) {
  double ***v = nullptr;
  if (m.moving) {
    auto *c = m.fix->triMesh()->prop().getElementProperty<MultiVectorContainer<double, 3, 3>>("v");
    if (!c && need_velocity)
      fail("keyword 'mesh': fix %s moves but carries no node velocities ('v'): move it with fix move/mesh",
           m.id.c_str());
    if (c) v = c->begin();
  }
  gather_mesh(lmp_, m.fix, v, tris, vel);
  const double dx = fluid_->dx(), vs = fluid_->dt_lb() / dx;
  for (lb::Triangle &T : tris)
    for (int j = 0; j < 3; j++)
      for (int d = 0; d < 3; d++) T.v[j][d] = (T.v[j][d] - lmp_->domain->boxlo[d]) / dx - 0.5;
  for (double &u : vel) u *= vs;
}

// The mesh's rigid motion from its nodes' velocities (least squares: V the mean velocity,
// Omega from the inertia tensor of the nodes about their mean), referred to the point of
// the rotation axis nearest the nodes' mean (their mean for a translation): the point its
// torque is reported about.
void LbmMeshes::rigid_motion(Mesh &m, const std::vector<lb::Triangle> &tris, const std::vector<double> &vel) {
  const std::size_t nv = 3 * tris.size();
  double xm[3] = {0, 0, 0}, vm[3] = {0, 0, 0};
  for (std::size_t t = 0; t < tris.size(); t++)
    for (int j = 0; j < 3; j++)
      for (int d = 0; d < 3; d++) {
        xm[d] += tris[t].v[j][d] / nv;
        vm[d] += vel[9 * t + 3 * j + d] / nv;
      }
  double I[3][3] = {}, b[3] = {0, 0, 0}, vmax = 0.0;
  for (std::size_t t = 0; t < tris.size(); t++)
    for (int j = 0; j < 3; j++) {
      double r[3], u[3];
      for (int d = 0; d < 3; d++) {
        r[d] = tris[t].v[j][d] - xm[d];
        u[d] = vel[9 * t + 3 * j + d] - vm[d];
      }
      const double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
      for (int a = 0; a < 3; a++)
        for (int c = 0; c < 3; c++) I[a][c] += (a == c ? r2 : 0.0) - r[a] * r[c];
      b[0] += r[1] * u[2] - r[2] * u[1];
      b[1] += r[2] * u[0] - r[0] * u[2];
      b[2] += r[0] * u[1] - r[1] * u[0];
      const double *w = &vel[9 * t + 3 * j];
      vmax = std::fmax(vmax, std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
    }
  // I Omega = b (Cramer: I is symmetric positive definite for any mesh with an area)
  const double det = I[0][0] * (I[1][1] * I[2][2] - I[1][2] * I[2][1]) - I[0][1] * (I[1][0] * I[2][2] - I[1][2] * I[2][0]) +
                     I[0][2] * (I[1][0] * I[2][1] - I[1][1] * I[2][0]);
  double om[3] = {0, 0, 0};
  if (det > 0.0)
    for (int c = 0; c < 3; c++) {
      double A[3][3];
      for (int a = 0; a < 3; a++)
        for (int e = 0; e < 3; e++) A[a][e] = e == c ? b[a] : I[a][e];
      om[c] = (A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
               A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0])) / det;
    }
  const double w2 = om[0] * om[0] + om[1] * om[1] + om[2] * om[2];
  double c[3] = {xm[0], xm[1], xm[2]}, vc[3] = {vm[0], vm[1], vm[2]};
  double extent2 = 0.0;
  for (const lb::Triangle &T : tris)
    for (int j = 0; j < 3; j++) {
      double d2 = 0.0;
      for (int d = 0; d < 3; d++) d2 += (T.v[j][d] - xm[d]) * (T.v[j][d] - xm[d]);
      extent2 = std::fmax(extent2, d2);
    }
  if (w2 > 0.0) {
    // the axis point nearest xm: c = xm + Omega x V / |Omega|^2, where the velocity is axial;
    // only if it lies within the mesh's reach (a translation's round-off Omega puts it
    // anywhere, and the arms must stay short for the periodic images: ladd.h)
    const double oxv[3] = {om[1] * vm[2] - om[2] * vm[1], om[2] * vm[0] - om[0] * vm[2], om[0] * vm[1] - om[1] * vm[0]};
    const double ov = om[0] * vm[0] + om[1] * vm[1] + om[2] * vm[2];
    const double shift2 = (oxv[0] * oxv[0] + oxv[1] * oxv[1] + oxv[2] * oxv[2]) / (w2 * w2);
    if (shift2 <= extent2)
      for (int d = 0; d < 3; d++) {
        c[d] = xm[d] + oxv[d] / w2;
        vc[d] = om[d] * ov / w2;
      }
  }
  // a mesh that deforms has no rigid motion: its nodes' velocities say so
  double resid = 0.0;
  for (std::size_t t = 0; t < tris.size(); t++)
    for (int j = 0; j < 3; j++) {
      double r[3];
      for (int d = 0; d < 3; d++) r[d] = tris[t].v[j][d] - c[d];
      const double u[3] = {vc[0] + om[1] * r[2] - om[2] * r[1], vc[1] + om[2] * r[0] - om[0] * r[2],
                           vc[2] + om[0] * r[1] - om[1] * r[0]};
      for (int d = 0; d < 3; d++) resid = std::fmax(resid, std::fabs(u[d] - vel[9 * t + 3 * j + d]));
    }
  if (resid > 1e-6 * vmax + 1e-14)
    fail("keyword 'mesh': fix %s deforms (its nodes' velocities differ from a rigid motion by %.3g in lattice units); "
         "moving meshes must move rigidly (fix move/mesh linear, rotate, wiggle, riggle, ...)", m.id.c_str(), resid);
  // the lattice's Mach bound holds for the wall too: its fastest node
  if (vmax * std::sqrt(3.0) > fluid_->mach_max())
    fail("keyword 'mesh': fix %s moves at Mach %.3g at step " BIGINT_FORMAT " (fastest node: lattice speed u dt/dx = "
         "%.3g), above machmax %g; slow the fix move/mesh, or lower the time step (or 'every')",
         m.id.c_str(), vmax * std::sqrt(3.0), lmp_->update->ntimestep, vmax, fluid_->mach_max());
  for (int d = 0; d < 3; d++) {
    m.v[d] = vc[d];
    m.omega[d] = om[d];
    m.centre[d] = c[d];
  }
}

void LbmMeshes::check(const Mesh &m) {
  const lb::TriangleSurface &s = m.surface;
  if (s.size() == 0) fail("keyword 'mesh': fix %s has no triangles", m.id.c_str());
  if (s.nonmanifold_edges())
    fail("keyword 'mesh': fix %s has %zu edges shared by more than two triangles: which side is behind it is not "
         "defined there; give a surface that is a manifold", m.id.c_str(), s.nonmanifold_edges());
  if (s.flipped_edges())
    fail("keyword 'mesh': fix %s has %zu edges whose two triangles face opposite ways (normals flip across them): "
         "orient the STL consistently (every triangle's vertices in the same turning sense)", m.id.c_str(),
         s.flipped_edges());
  if (m.moving && !s.closed())
    fail("keyword 'mesh': fix %s moves (fix move/mesh) but is open (%zu edges of one triangle only): a moving mesh "
         "bounds a body, whose nodes it covers and uncovers; close the mesh (caps on a tube or a blade)",
         m.id.c_str(), s.open_edges());
}

void LbmMeshes::classify(Mesh &m, const std::vector<lb::Triangle> &tris) {
  m.surface.set(tris);
  m.at = tris;
  check(m);
  int where[3] = {0, 0, 0};
  const long conflicts = solid_->classify(m.surface, m.behind, where);
  long all = 0;
  MPI_Allreduce(&conflicts, &all, 1, MPI_LONG, MPI_SUM, lmp_->world);
  if (all > 0) {
    struct { long n; int rank; } mine = {conflicts, lmp_->comm->me}, first;
    MPI_Allreduce(&mine, &first, 1, MPI_LONG_INT, MPI_MAXLOC, lmp_->world);
    MPI_Bcast(where, 3, MPI_INT, first.rank, lmp_->world);
    const double dx = fluid_->dx();
    fail("keyword 'mesh': fix %s is open (%zu edges of one triangle only) and does not divide the box: node (%d,%d,%d) "
         "at x = (%g,%g,%g) is both in front of and behind it (one can walk around its rim); close the mesh, or "
         "extend it to the walls or periodic faces of the box",
         m.id.c_str(), m.surface.open_edges(), where[0], where[1], where[2],
         lmp_->domain->boxlo[0] + (where[0] + 0.5) * dx, lmp_->domain->boxlo[1] + (where[1] + 0.5) * dx,
         lmp_->domain->boxlo[2] + (where[2] + 0.5) * dx);
  }
}

void LbmMeshes::static_solids(lb::Lattice &lat) {
  for (int d = 0; d < 3; d++) {
    block_.n[d] = lat.n(d);
    block_.lo[d] = fluid_->node_lo(d);
    block_.N[d] = fluid_->nodes(d);
    block_.periodic[d] = lmp_->domain->periodicity[d];
  }
  solid_ = std::make_unique<lb::MeshSolid>(block_);
  set_up_ = true;
  std::vector<lb::Triangle> tris;
  std::vector<double> vel;
  std::vector<int> which(lat.size(), -1);  // the static mesh a node is behind (the first)
  for (std::size_t k = 0; k < meshes_.size(); k++) {
    Mesh &m = meshes_[k];
    gather(m, tris, vel);
    classify(m, tris);
    if (m.moving) continue;
    for (std::size_t s = 0; s < lat.size(); s++)
      if (m.behind[s] && !lat.solid[s]) {
        lat.solid[s] = 1;
        which[s] = static_cast<int>(k);
      }
    m.behind.clear();
    m.behind.shrink_to_fit();
    // its torque refers to its nodes' mean
    for (int d = 0; d < 3; d++) m.centre[d] = 0.0;
    for (const lb::Triangle &T : tris)
      for (int j = 0; j < 3; j++)
        for (int d = 0; d < 3; d++) m.centre[d] += T.v[j][d] / (3.0 * tris.size());
  }
  // the links of each static mesh, for its force: owned fluid node -> a node behind it
  for (int k = 0; k < lat.nz(); k++)
    for (int j = 0; j < lat.ny(); j++)
      for (int i = 0; i < lat.nx(); i++) {
        const std::size_t s = lat.index(i, j, k);
        if (lat.solid[s]) continue;
        for (int q = 1; q < lb::Q; q++) {
          const int m = which[s + lat.offset(q)];
          if (m >= 0) meshes_[m].links.emplace_back(s, q);
        }
      }
}

// The moving meshes' first covering, as if the last step had left it (no momentum to hand
// over: the fluid is set up around them).
void LbmMeshes::moving_covering(lb::Lattice &lat) {
  std::vector<double> ids(lat.size(), -1.0);
  for (std::size_t k = 0; k < meshes_.size(); k++) {
    Mesh &m = meshes_[k];
    if (!m.moving) continue;
    m.nodes.clear();
    for (std::size_t s = 0; s < lat.size(); s++)
      if (m.behind[s] && !lat.solid[s] && ids[s] < 0.0) {
        m.nodes.push_back(s);
        ids[s] = static_cast<double>(k);
      }
  }
  ladd_.restore_covering(lat, ids);
}

bool LbmMeshes::map_grains(lb::Lattice &lat) {
  bodies_.clear();
  body_mesh_.clear();
  std::vector<lb::Triangle> &tris = tris_;
  std::vector<double> &vel = vel_;
  std::vector<std::size_t> &flips = flips_;
  for (std::size_t k = 0; k < meshes_.size(); k++) {
    Mesh &m = meshes_[k];
    if (!m.moving) continue;
    gather(m, tris, vel, true);
    rigid_motion(m, tris, vel);
    // the largest node displacement since the positions behind[] is of
    double moved = 0.0;
    for (std::size_t t = 0; t < tris.size() && t < m.at.size(); t++)
      for (int j = 0; j < 3; j++) {
        double d2 = 0.0;
        for (int d = 0; d < 3; d++) d2 += (tris[t].v[j][d] - m.at[t].v[j][d]) * (tris[t].v[j][d] - m.at[t].v[j][d]);
        moved = std::fmax(moved, std::sqrt(d2));
      }
    if (moved > 2.0) {
      // a jump of several spacings (a large `every`): classify afresh, then list what changed
      m.surface.move(tris);
      m.at = tris;
      std::vector<std::uint8_t> before;
      before.swap(m.behind);
      int where[3];
      solid_->classify(m.surface, m.behind, where);
      updated_ += static_cast<double>(m.behind.size());
      flips.clear();
      for (std::size_t s = 0; s < m.behind.size(); s++)
        if (m.behind[s] != before[s]) flips.push_back(s);
    } else if (moved > 0.0) {
      m.surface.move(tris);
      m.at = tris;
      updated_ += static_cast<double>(solid_->update(m.surface, moved, m.behind, flips));
    }
    if (moved > 0.0) {
      // the covered list follows the nodes that changed side (no pass over the block)
      bool removed = false;
      for (std::size_t s : flips) {
        if (m.behind[s]) m.nodes.push_back(s);
        else removed = true;
      }
      if (removed)
        m.nodes.erase(std::remove_if(m.nodes.begin(), m.nodes.end(), [&](std::size_t s) { return !m.behind[s]; }),
                      m.nodes.end());
    }
    lb::LbParticle p;
    for (int d = 0; d < 3; d++) {
      p.x[d] = m.centre[d] - block_.lo[d];
      p.v[d] = m.v[d];
      p.omega[d] = m.omega[d];
    }
    p.r = 0.0;
    for (int d = 0; d < 3; d++) p.period[d] = block_.periodic[d] ? block_.N[d] : 0.0;
    p.id = static_cast<long>(k);
    p.nodes = &m.nodes;
    bodies_.push_back(p);
    body_mesh_.push_back(static_cast<int>(k));
  }
  int any = 0;
  if (any_moving()) {  // static meshes only: no covering (and no per-node arrays for it)
    const int near_halo = ladd_.mark(lat, bodies_) ? 1 : 0;
    MPI_Allreduce(&near_halo, &any, 1, MPI_INT, MPI_MAX, lmp_->world);
  }
  const bool g = grains_ ? grains_->map_grains(lat) : false;
  return any != 0 || g;
}

void LbmMeshes::refill_grains(lb::Lattice &lat) {
  if (any_moving()) ladd_.exchange(lat, bodies_, ex_);
  if (grains_) grains_->refill_grains(lat);
}

void LbmMeshes::bounce_grains(lb::Lattice &lat) {
  // static meshes: the momentum their resting links exchange, 2 (f_i - w_i rho_ref) c_i per
  // link and component (the reference pressure taken out, as for grains), torque about
  // their nodes' mean
  const int nc = lat.components();
  for (Mesh &m : meshes_) {
    if (m.moving) continue;
    for (const auto &l : m.links) {
      const std::size_t x = l.first;
      const int q = l.second;
      double a = 0.0;
      for (int c = 0; c < nc; c++) a += 2.0 * (lat.f(q, c)[x] - lb::kW[q] * (nc > 1 ? fluid_->component_density(c) : 1.0));
      const double f[3] = {a * lb::kC[q][0], a * lb::kC[q][1], a * lb::kC[q][2]};
      const long t = static_cast<long>(x);
      const int sx = lat.stride(1), sxy = lat.stride(2);
      const double r[3] = {t % sx - 1 + block_.lo[0] + 0.5 * lb::kC[q][0] - m.centre[0],
                           (t % sxy) / sx - 1 + block_.lo[1] + 0.5 * lb::kC[q][1] - m.centre[1],
                           t / sxy - 1 + block_.lo[2] + 0.5 * lb::kC[q][2] - m.centre[2]};
      for (int d = 0; d < 3; d++) m.sum[d] += f[d];
      m.sum[3] += r[1] * f[2] - r[2] * f[1];
      m.sum[4] += r[2] * f[0] - r[0] * f[2];
      m.sum[5] += r[0] * f[1] - r[1] * f[0];
    }
  }
  if (any_moving()) {
    ladd_.bounce(lat, bodies_, ex_);
    // this step's (un)covering and moving links (exchange() reset it), in script units
    const double dx = fluid_->dx();
    created_ += ex_.mass_change * fluid_->rho_ref() * dx * dx * dx;
  }
  for (std::size_t b = 0; b < bodies_.size(); b++) {
    Mesh &m = meshes_[body_mesh_[b]];
    for (int d = 0; d < 3; d++) {
      m.sum[d] += ex_.force[3 * b + d];
      m.sum[3 + d] += ex_.torque[3 * b + d];
    }
  }
  if (grains_) grains_->bounce_grains(lat);
}

double LbmMeshes::created_mass() const {
  if (meshes_.empty() || !lmp_) return created_;  // the same on every rank: no collective call
  const double mine = created_share();
  double all = 0.0;
  MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, MPI_SUM, lmp_->world);
  return all;
}

void LbmMeshes::finish_lb_steps(int nsub) {
  const double dx = fluid_->dx(), dt = fluid_->dt_lb(), rho = fluid_->rho_ref();
  const double fscale = rho * dx * dx * dx * dx / (dt * dt), tscale = fscale * dx;
  for (Mesh &m : meshes_) {
    double all[6];
    MPI_Allreduce(m.sum, all, 6, MPI_DOUBLE, MPI_SUM, lmp_->world);
    for (int c = 0; c < 6; c++) {
      m.out[c] = all[c] / nsub * (c < 3 ? fscale : tscale);
      m.sum[c] = 0.0;
    }
  }
}

bool LbmMeshes::node_velocity(std::size_t s, int i, int j, int k, double u[3]) const {
  const int b = ladd_.owner(s);
  if (b < 0 || b >= static_cast<int>(bodies_.size())) return false;
  const lb::LbParticle &P = bodies_[b];
  double r[3] = {i - P.x[0], j - P.x[1], k - P.x[2]};
  for (int d = 0; d < 3; d++)
    if (P.period[d] > 0.0) r[d] -= P.period[d] * std::round(r[d] / P.period[d]);
  u[0] = P.v[0] + P.omega[1] * r[2] - P.omega[2] * r[1];
  u[1] = P.v[1] + P.omega[2] * r[0] - P.omega[0] * r[2];
  u[2] = P.v[2] + P.omega[0] * r[1] - P.omega[1] * r[0];
  return true;
}

double LbmMeshes::updated_nodes() const {
  double all = 0.0;
  MPI_Allreduce(&updated_, &all, 1, MPI_DOUBLE, MPI_SUM, lmp_->world);
  return all;
}

}  // namespace FluidsBundle
