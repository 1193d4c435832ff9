#include "core/lb/mesh_solid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace fluids::lb {

namespace {
using V3 = std::array<double, 3>;
inline V3 sub(const double *a, const double *b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const V3 &a, const V3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline V3 cross(const V3 &a, const V3 &b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline V3 unit(const V3 &a) {
  const double l = std::sqrt(dot(a, a));
  return l > 0.0 ? V3{a[0] / l, a[1] / l, a[2] / l} : V3{0.0, 0.0, 0.0};
}
// Closest point q of triangle (a, b, c) to p, by the Voronoi region of p (vertex, edge or
// face): feature 0..2 vertex a, b, c; 3..5 edge ab, bc, ca; 6 the face.
inline V3 closest_point(const double *p, const double *a, const double *b, const double *c, int &feature) {
  const V3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) { feature = 0; return {a[0], a[1], a[2]}; }
  const V3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) { feature = 1; return {b[0], b[1], b[2]}; }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    feature = 3;
    return {a[0] + v * ab[0], a[1] + v * ab[1], a[2] + v * ab[2]};
  }
  const V3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) { feature = 2; return {c[0], c[1], c[2]}; }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    feature = 5;
    return {a[0] + w * ac[0], a[1] + w * ac[1], a[2] + w * ac[2]};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    feature = 4;
    return {b[0] + w * (c[0] - b[0]), b[1] + w * (c[1] - b[1]), b[2] + w * (c[2] - b[2])};
  }
  const double den = 1.0 / (va + vb + vc), v = vb * den, w = vc * den;
  feature = 6;
  return {a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w};
}
}  // namespace

void TriangleSurface::set(const std::vector<Triangle> &tris) {
  tris_ = tris;
  const std::size_t nt = tris_.size();
  vid_.assign(nt, {0, 0, 0});
  eid_.assign(nt, {0, 0, 0});
  // vertices within 1e-8 spacings are one (copies of a vertex may differ in the last bits:
  // each triangle carries its own, moved and converted on its own)
  std::map<std::array<long long, 3>, int> vertices;
  for (std::size_t t = 0; t < nt; t++)
    for (int k = 0; k < 3; k++) {
      const std::array<long long, 3> key{std::llround(tris_[t].v[k][0] * 1e8), std::llround(tris_[t].v[k][1] * 1e8),
                                         std::llround(tris_[t].v[k][2] * 1e8)};
      auto it = vertices.emplace(key, static_cast<int>(vertices.size())).first;
      vid_[t][k] = it->second;
    }
  nvert_ = vertices.size();
  // edges by their vertex pair; the direction each triangle runs through them
  std::map<std::pair<int, int>, int> edges;
  std::vector<int> uses, forward;
  for (std::size_t t = 0; t < nt; t++)
    for (int k = 0; k < 3; k++) {
      const int a = vid_[t][k], b = vid_[t][(k + 1) % 3];
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = edges.emplace(key, static_cast<int>(edges.size())).first;
      if (it->second == static_cast<int>(uses.size())) {
        uses.push_back(0);
        forward.push_back(0);
      }
      uses[it->second]++;
      forward[it->second] += a < b ? 1 : -1;
      eid_[t][k] = it->second;
    }
  nedge_ = edges.size();
  open_edges_ = nonmanifold_edges_ = flipped_edges_ = 0;
  for (std::size_t e = 0; e < nedge_; e++) {
    if (uses[e] == 1) open_edges_++;
    else if (uses[e] > 2) nonmanifold_edges_++;
    else if (forward[e] != 0) flipped_edges_++;
  }
  normals();
}

void TriangleSurface::move(const std::vector<Triangle> &tris) {
  tris_ = tris;
  normals();
}

void TriangleSurface::normals() {
  const std::size_t nt = tris_.size();
  fn_.assign(nt, {0, 0, 0});
  en_.assign(nedge_, {0, 0, 0});
  vn_.assign(nvert_, {0, 0, 0});
  for (std::size_t t = 0; t < nt; t++) {
    const Triangle &T = tris_[t];
    const V3 n = unit(cross(sub(T.v[1], T.v[0]), sub(T.v[2], T.v[0])));
    fn_[t] = n;
    for (int k = 0; k < 3; k++) {
      V3 &e = en_[eid_[t][k]];
      for (int d = 0; d < 3; d++) e[d] += n[d];
      // the angle of the triangle at vertex k weighs its normal there
      const V3 u = unit(sub(T.v[(k + 1) % 3], T.v[k])), w = unit(sub(T.v[(k + 2) % 3], T.v[k]));
      const double angle = std::acos(std::max(-1.0, std::min(1.0, dot(u, w))));
      V3 &v = vn_[vid_[t][k]];
      for (int d = 0; d < 3; d++) v[d] += angle * n[d];
    }
  }
}

double TriangleSurface::signed_volume() const {
  double v = 0.0;
  for (const Triangle &T : tris_) {
    const V3 a{T.v[0][0], T.v[0][1], T.v[0][2]};
    v += dot(a, cross(sub(T.v[1], T.v[0]), sub(T.v[2], T.v[0]))) / 6.0;
  }
  return v;
}

double TriangleSurface::closest(std::size_t t, const double p[3], int &side) const {
  const Triangle &T = tris_[t];
  int feature;
  const V3 q = closest_point(p, T.v[0], T.v[1], T.v[2], feature);
  const V3 d{p[0] - q[0], p[1] - q[1], p[2] - q[2]};
  const V3 &n = feature < 3 ? vn_[vid_[t][feature]] : (feature < 6 ? en_[eid_[t][feature - 3]] : fn_[t]);
  side = dot(d, n) < 0.0 ? -1 : 1;
  return dot(d, d);
}

double TriangleSurface::signed_distance(const double p[3]) const {
  double best = std::numeric_limits<double>::infinity();
  int side = 1;
  for (std::size_t t = 0; t < tris_.size(); t++) {
    int s;
    const double d2 = closest(t, p, s);
    if (d2 < best) {
      best = d2;
      side = s;
    }
  }
  return side * std::sqrt(best);
}

void TriangleSurface::bounds(std::size_t t, double lo[3], double hi[3]) const {
  const Triangle &T = tris_[t];
  for (int d = 0; d < 3; d++) {
    lo[d] = std::min({T.v[0][d], T.v[1][d], T.v[2][d]});
    hi[d] = std::max({T.v[0][d], T.v[1][d], T.v[2][d]});
  }
}

bool TriangleSurface::band_nodes(std::size_t t, double band, const long lo[3], const long hi[3], long a[3],
                                 long b[3]) const {
  double blo[3], bhi[3];
  bounds(t, blo, bhi);
  bool any = true;
  for (int d = 0; d < 3; d++) {
    a[d] = std::max(lo[d], static_cast<long>(std::ceil(blo[d] - band)));
    b[d] = std::min(hi[d], static_cast<long>(std::floor(bhi[d] + band)));
    if (a[d] > b[d]) any = false;
  }
  return any;
}

MeshSolid::MeshSolid(const BlockNodes &nodes) : nodes_(nodes) {
  for (int d = 0; d < 3; d++) {
    inverse_[d].assign(nodes_.N[d], {});
    for (int i = -1; i <= nodes_.n[d]; i++) {
      const int g = nodes_.global(d, i);
      if (g >= 0) inverse_[d][g].push_back(i);
    }
  }
  best_.assign(nodes_.size(), std::numeric_limits<double>::infinity());
  side_.assign(nodes_.size(), 0);
}

void MeshSolid::rasterise(const TriangleSurface &surf, double band) {
  for (std::size_t s : touched_) best_[s] = std::numeric_limits<double>::infinity();
  touched_.clear();
  const double band2 = band * band;
  const long first[3] = {0, 0, 0}, last[3] = {nodes_.N[0] - 1, nodes_.N[1] - 1, nodes_.N[2] - 1};
  for (std::size_t t = 0; t < surf.size(); t++) {
    long glo[3], ghi[3];
    if (!surf.band_nodes(t, band, first, last, glo, ghi)) continue;
    for (long gz = glo[2]; gz <= ghi[2]; gz++) {
      const std::vector<int> &kk = inverse_[2][gz];
      if (kk.empty()) continue;
      for (long gy = glo[1]; gy <= ghi[1]; gy++) {
        const std::vector<int> &jj = inverse_[1][gy];
        if (jj.empty()) continue;
        for (long gx = glo[0]; gx <= ghi[0]; gx++) {
          const std::vector<int> &ii = inverse_[0][gx];
          if (ii.empty()) continue;
          const double p[3] = {static_cast<double>(gx), static_cast<double>(gy), static_cast<double>(gz)};
          int side;
          const double d2 = surf.closest(t, p, side);
          if (d2 > band2) continue;
          for (int k : kk)
            for (int j : jj)
              for (int i : ii) {
                const std::size_t s = nodes_.index(i, j, k);
                if (best_[s] == std::numeric_limits<double>::infinity()) touched_.push_back(s);
                // the nearer triangle decides; at equal distance (a shared edge or vertex, whose
                // pseudo-normal both see) the side is the same
                if (d2 < best_[s]) {
                  best_[s] = d2;
                  side_[s] = static_cast<std::int8_t>(side);
                }
              }
        }
      }
    }
  }
}

long MeshSolid::classify(const TriangleSurface &surf, std::vector<std::uint8_t> &behind, int conflict[3]) {
  const std::size_t n = nodes_.size();
  behind.assign(n, 0);
  // state: 0 unknown, 1 front, 2 behind; nodes that are no node (non-periodic halo) stay 0
  std::vector<std::uint8_t> state(n, 0), valid(n, 0);
  for (int k = -1; k <= nodes_.n[2]; k++)
    for (int j = -1; j <= nodes_.n[1]; j++)
      for (int i = -1; i <= nodes_.n[0]; i++)
        valid[nodes_.index(i, j, k)] =
            nodes_.global(0, i) >= 0 && nodes_.global(1, j) >= 0 && nodes_.global(2, k) >= 0;
  rasterise(surf, 1.0);
  std::vector<std::size_t> queue;
  queue.reserve(n);
  for (std::size_t s : touched_) {
    state[s] = side_[s] < 0 ? 2 : 1;
    queue.push_back(s);
  }
  const int sx = nodes_.n[0] + 2, sxy = sx * (nodes_.n[1] + 2);
  const std::ptrdiff_t offs[6] = {1, -1, sx, -sx, sxy, -sxy};
  long conflicts = 0;
  auto coords = [&](std::size_t s, int &i, int &j, int &k) {
    const long t = static_cast<long>(s);
    k = static_cast<int>(t / sxy) - 1;
    j = static_cast<int>((t % sxy) / sx) - 1;
    i = static_cast<int>(t % sx) - 1;
  };
  auto flood = [&](std::size_t head) {
    for (; head < queue.size(); head++) {
      const std::size_t s = queue[head];
      int i, j, k;
      coords(s, i, j, k);
      const int c[3] = {i, j, k};
      for (int q = 0; q < 6; q++) {
        const int d = q / 2, step = (q % 2) ? -1 : 1;
        if (c[d] + step < -1 || c[d] + step > nodes_.n[d]) continue;
        const std::size_t nb = s + offs[q];
        if (!valid[nb] || best_[nb] != std::numeric_limits<double>::infinity()) continue;  // band: known exactly
        if (state[nb] == 0) {
          state[nb] = state[s];
          queue.push_back(nb);
        } else if (state[nb] != state[s]) {
          if (conflicts++ == 0) {
            int a, b, e;
            coords(nb, a, b, e);
            conflict[0] = nodes_.global(0, a);
            conflict[1] = nodes_.global(1, b);
            conflict[2] = nodes_.global(2, e);
          }
        }
      }
    }
  };
  flood(0);
  // regions the band does not reach: one exact query each
  for (std::size_t s = 0; s < n; s++) {
    if (!valid[s] || state[s]) continue;
    int i, j, k;
    coords(s, i, j, k);
    const double p[3] = {static_cast<double>(nodes_.global(0, i)), static_cast<double>(nodes_.global(1, j)),
                         static_cast<double>(nodes_.global(2, k))};
    state[s] = surf.signed_distance(p) < 0.0 ? 2 : 1;
    const std::size_t head = queue.size();
    queue.push_back(s);
    flood(head);
  }
  for (std::size_t s = 0; s < n; s++) behind[s] = state[s] == 2;
  return conflicts;
}

std::size_t MeshSolid::update(const TriangleSurface &surf, double moved, std::vector<std::uint8_t> &behind,
                              std::vector<std::size_t> &changed) {
  changed.clear();
  // a node exactly at the swept distance may have changed: a little more than `moved`
  rasterise(surf, moved * (1.0 + 1e-9) + 1e-12);
  for (std::size_t s : touched_) {
    const std::uint8_t b = side_[s] < 0;
    if (b != behind[s]) {
      behind[s] = b;
      changed.push_back(s);
    }
  }
  return touched_.size();
}

}  // namespace fluids::lb
