// Newell's method: twice the area vector of a polygon ring. Exact for planar
// polygons (including weakly simple rings with bridge edges, which cancel);
// for non-planar ones, the normal of the best projection.
#pragma once

#include <vector>

#include "base/vec3.h"

namespace pmlab {

inline Vec3d newell(const std::vector<Vec3d>& ring) {
  Vec3d n;
  for (size_t i = 0, k = ring.size(); i < k; ++i) {
    const Vec3d& a = ring[i];
    const Vec3d& b = ring[(i + 1) % k];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

}  // namespace pmlab
