// The surface that query points are drawn from: the triangles of the
// non-degenerate, non-emitting polygons (a query on a light measures
// nothing the photon maps hold), with the running sum of their areas, so a
// uniform number picks a triangle in proportion to its area. The scene
// sweep's random queries and the sample sets (src/sample_set.h) share it.
#pragma once

#include <cstdint>
#include <vector>

#include "scene/mesh.h"

namespace pmlab {

struct SurfaceArea {
  std::vector<uint32_t> triangles;  // into Mesh::triangles, in mesh order
  std::vector<double> cdf;          // cdf[i]: area of triangles[0..i], mesh frame, double

  double total() const { return cdf.empty() ? 0 : cdf.back(); }
  // The triangle (into Mesh::triangles) in which the running sum passes u,
  // u in [0, total()); the last one for u >= total().
  uint32_t triangle_at(double u) const;
};

// Whether queries are drawn from this polygon: not degenerate, not emitting.
bool queryable(const Mesh& mesh, uint32_t polygon);

// InputError when the scene has no such triangle or their area is 0.
SurfaceArea surface_area(const Mesh& mesh);

}  // namespace pmlab
