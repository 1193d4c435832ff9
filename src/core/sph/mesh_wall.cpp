#include "core/sph/mesh_wall.h"

#include <algorithm>
#include <cmath>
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

}  // namespace fluids::sph
