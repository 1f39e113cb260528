#include "scene/mesh.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "scene/newell.h"
#include "scene/triangulate.h"
#include "scene/weld.h"

namespace pmlab {

bool within_range(const Vec3d& p, double range) {
  return std::fabs(p.x) <= range && std::fabs(p.y) <= range && std::fabs(p.z) <= range;
}

std::string beyond_range(const std::string& what, double range) {
  std::ostringstream text;
  text << what << " lies beyond +-" << range
       << " of the scene's centre: Embree traces no ray from there";
  return text.str();
}

Mesh build_mesh(const PolygonSoup& soup, const MeshOptions& options) {
  Mesh mesh;
  mesh.materials = soup.materials;
  mesh.groups = soup.groups;
  mesh.input_vertices = soup.positions.size();

  // Recentre on the bounding box so float positions serve the scene's extent.
  Vec3d lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (const Vec3d& p : soup.positions) lo = min(lo, p), hi = max(hi, p);
  if (!soup.positions.empty()) {
    mesh.offset = (lo + hi) * 0.5;
    mesh.bbox_min = lo;
    mesh.bbox_max = hi;
  }
  const double diagonal = soup.positions.empty() ? 0 : length(hi - lo);

  std::vector<Vec3d> centred(soup.positions.size());
  for (size_t i = 0; i < centred.size(); ++i) centred[i] = soup.positions[i] - mesh.offset;

  uint32_t welded_count = 0;
  std::vector<uint32_t> welded = weld(centred, options.weld * diagonal, &welded_count);
  std::vector<Vec3d> welded_pos(welded_count);
  for (size_t i = centred.size(); i-- > 0;) welded_pos[welded[i]] = centred[i];  // first wins
  mesh.positions.reserve(welded_count);
  for (const Vec3d& p : welded_pos) mesh.positions.push_back(Vec3f(p));

  const size_t n = soup.polygon_count();
  mesh.polygons.resize(n);
  mesh.normals.resize(n);
  mesh.areas.resize(n);
  mesh.degenerate.resize(n);
  const double min_area = options.degenerate_area * diagonal * diagonal;
  std::vector<Vec3d> ring;
  std::vector<std::array<uint32_t, 3>> local;
  for (size_t p = 0; p < n; ++p) {
    Polygon& poly = mesh.polygons[p];
    poly.material = soup.material[p];
    poly.group = soup.group[p];
    poly.first = uint32_t(mesh.indices.size());
    // Welded ids with consecutive (and first/last) repeats removed.
    for (uint32_t k = soup.offsets[p]; k < soup.offsets[p + 1]; ++k) {
      uint32_t v = welded[soup.indices[k]];
      if (mesh.indices.size() > poly.first && mesh.indices.back() == v) continue;
      mesh.indices.push_back(v);
    }
    while (mesh.indices.size() - poly.first > 1 && mesh.indices.back() == mesh.indices[poly.first])
      mesh.indices.pop_back();
    poly.count = uint32_t(mesh.indices.size() - poly.first);

    ring.clear();
    for (uint32_t k = 0; k < poly.count; ++k)
      ring.push_back(welded_pos[mesh.indices[poly.first + k]]);
    Vec3d n2 = newell(ring);
    mesh.areas[p] = 0.5 * length(n2);
    mesh.degenerate[p] = poly.count < 3 || !(mesh.areas[p] > min_area);
    if (mesh.degenerate[p]) continue;
    mesh.normals[p] = normalize(n2);

    local.clear();
    triangulate(ring, n2, local);
    for (const auto& t : local) {
      mesh.triangles.push_back({mesh.indices[poly.first + t[0]], mesh.indices[poly.first + t[1]],
                                mesh.indices[poly.first + t[2]]});
      mesh.triangle_polygon.push_back(uint32_t(p));
    }
  }
  return mesh;
}

}  // namespace pmlab
