#include "core/sph/mesh_wall.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace fluids::sph {

WallNodes wall_nodes(const lb::TriangleSurface &surf, double depth, const long lo[3], const long hi[3]) {
  struct Best {
    double d2;
    int side;
  };
  // the nearest triangle of every node within the depth of one (a node's key: its index in
  // the [lo, hi] block)
  const long nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1;
  std::unordered_map<long long, Best> best;
  const double depth2 = depth * depth;
  for (std::size_t t = 0; t < surf.size(); t++) {
    long a[3], b[3];
    if (!surf.band_nodes(t, depth, lo, hi, a, b)) continue;
    for (long k = a[2]; k <= b[2]; k++)
      for (long j = a[1]; j <= b[1]; j++)
        for (long i = a[0]; i <= b[0]; i++) {
          const double p[3] = {static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)};
          int side;
          const double d2 = surf.closest(t, p, side);
          if (d2 >= depth2) continue;
          const long long key = ((k - lo[2]) * ny + (j - lo[1])) * nx + (i - lo[0]);
          auto it = best.find(key);
          // the nearer triangle decides; at equal distance (a shared edge or vertex, whose
          // pseudo-normal both see) the side is the same
          if (it == best.end()) best.emplace(key, Best{d2, side});
          else if (d2 < it->second.d2) it->second = Best{d2, side};
        }
  }
  WallNodes out;
  std::vector<long long> keys;
  for (const auto &kv : best)
    if (kv.second.side < 0 && kv.second.d2 > 0.0) keys.push_back(kv.first);
  std::sort(keys.begin(), keys.end());
  out.nodes.reserve(keys.size());
  for (long long key : keys)
    out.nodes.push_back({lo[0] + static_cast<long>(key % nx), lo[1] + static_cast<long>((key / nx) % ny),
                         lo[2] + static_cast<long>(key / (static_cast<long long>(nx) * ny))});
  return out;
}

double RigidMotion::angle() const {
  const double c = 0.5 * (R[0][0] + R[1][1] + R[2][2] - 1.0);
  return std::acos(std::fmax(-1.0, std::fmin(1.0, c)));
}

namespace {
using Mat = double[3][3];

double det3(const Mat &A) {
  return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
         A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
}

// the orthogonal factor Q of A = Q S (S symmetric positive definite) by Newton's iteration
// Q <- (Q + Q^-T) / 2, quadratically convergent for a non-singular A; false if A is singular
// or a reflection (a rigid motion never is)
bool polar_rotation(const Mat &A, Mat &Q) {
  double norm = 0.0;
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) norm += A[a][b] * A[a][b];
  if (!(norm > 0.0)) return false;
  norm = std::sqrt(norm);
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) Q[a][b] = A[a][b] / norm;
  if (!(det3(Q) > 1e-12)) return false;
  for (int it = 0; it < 100; it++) {
    const double d = det3(Q);
    // Q^-T = cofactor(Q) / det
    Mat C;
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) {
        const int a1 = (a + 1) % 3, a2 = (a + 2) % 3, b1 = (b + 1) % 3, b2 = (b + 2) % 3;
        C[a][b] = (Q[a1][b1] * Q[a2][b2] - Q[a1][b2] * Q[a2][b1]) / d;
      }
    double change = 0.0;
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) {
        const double q = 0.5 * (Q[a][b] + C[a][b]);
        change = std::fmax(change, std::fabs(q - Q[a][b]));
        Q[a][b] = q;
      }
    if (change < 1e-15) break;
  }
  return true;
}
}  // namespace

RigidMotion fit_rigid_motion(const std::vector<lb::Triangle> &from, const std::vector<lb::Triangle> &to,
                             double &residual, double &moved) {
  RigidMotion m;
  residual = 0.0;
  moved = 0.0;
  const std::size_t nt = std::min(from.size(), to.size());
  // the points: 3 vertices and a point a unit normal above the centroid per triangle (the
  // normal's length the mesh's size, so that it weighs as much as the vertices)
  std::vector<std::array<double, 3>> p, q;
  p.reserve(4 * nt);
  q.reserve(4 * nt);
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t t = 0; t < nt; t++)
    for (int j = 0; j < 3; j++)
      for (int d = 0; d < 3; d++) {
        lo[d] = std::fmin(lo[d], from[t].v[j][d]);
        hi[d] = std::fmax(hi[d], from[t].v[j][d]);
      }
  const double size = nt ? std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                     (hi[2] - lo[2]) * (hi[2] - lo[2]))
                         : 0.0;
  auto add = [&](const lb::Triangle &T, std::vector<std::array<double, 3>> &pts) {
    for (int j = 0; j < 3; j++) pts.push_back({T.v[j][0], T.v[j][1], T.v[j][2]});
    double e1[3], e2[3];
    for (int d = 0; d < 3; d++) {
      e1[d] = T.v[1][d] - T.v[0][d];
      e2[d] = T.v[2][d] - T.v[0][d];
    }
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const double s = len > 0.0 ? size / len : 0.0;
    pts.push_back({(T.v[0][0] + T.v[1][0] + T.v[2][0]) / 3 + s * n[0], (T.v[0][1] + T.v[1][1] + T.v[2][1]) / 3 + s * n[1],
                   (T.v[0][2] + T.v[1][2] + T.v[2][2]) / 3 + s * n[2]});
  };
  for (std::size_t t = 0; t < nt; t++) {
    add(from[t], p);
    add(to[t], q);
    for (int j = 0; j < 3; j++) {
      double d2 = 0.0;
      for (int d = 0; d < 3; d++) d2 += (to[t].v[j][d] - from[t].v[j][d]) * (to[t].v[j][d] - from[t].v[j][d]);
      moved = std::fmax(moved, std::sqrt(d2));
    }
  }
  if (moved == 0.0) return m;  // standing still: the identity, exactly
  double pc[3] = {0, 0, 0}, qc[3] = {0, 0, 0};
  for (std::size_t k = 0; k < p.size(); k++)
    for (int d = 0; d < 3; d++) {
      pc[d] += p[k][d] / p.size();
      qc[d] += q[k][d] / q.size();
    }
  Mat H = {};  // sum of (q - qc)(p - pc)^T: R maximises tr(R^T H), the polar factor of H
  for (std::size_t k = 0; k < p.size(); k++)
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) H[a][b] += (q[k][a] - qc[a]) * (p[k][b] - pc[b]);
  if (!polar_rotation(H, m.R)) {
    residual = std::numeric_limits<double>::infinity();
    return m;
  }
  for (int a = 0; a < 3; a++) m.t[a] = qc[a] - (m.R[a][0] * pc[0] + m.R[a][1] * pc[1] + m.R[a][2] * pc[2]);
  for (std::size_t t = 0; t < nt; t++)
    for (int j = 0; j < 3; j++) {
      double x[3];
      m.apply(from[t].v[j], x);
      double d2 = 0.0;
      for (int d = 0; d < 3; d++) d2 += (x[d] - to[t].v[j][d]) * (x[d] - to[t].v[j][d]);
      residual = std::fmax(residual, std::sqrt(d2));
    }
  return m;
}

}  // namespace fluids::sph
