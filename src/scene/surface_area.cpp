#include "scene/surface_area.h"

#include <algorithm>

#include "base/error.h"

namespace pmlab {

uint32_t SurfaceArea::triangle_at(double u) const {
  const size_t j = size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
  return triangles[std::min(j, triangles.size() - 1)];
}

bool queryable(const Mesh& mesh, uint32_t polygon) {
  return !mesh.degenerate[polygon] && mesh.material_of(polygon).emission.is_black();
}

SurfaceArea surface_area(const Mesh& mesh) {
  SurfaceArea s;
  double sum = 0;
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const uint32_t poly = mesh.triangle_polygon[t];
    if (!queryable(mesh, poly)) continue;
    const auto& tr = mesh.triangles[t];
    const Vec3d a(mesh.positions[tr[0]]), b(mesh.positions[tr[1]]), c(mesh.positions[tr[2]]);
    sum += 0.5 * length(cross(b - a, c - a));
    s.cdf.push_back(sum);
    s.triangles.push_back(t);
  }
  if (s.triangles.empty() || !(sum > 0))
    throw InputError("scene has no non-emitting surface to query");
  return s;
}

}  // namespace pmlab
