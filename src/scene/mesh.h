// The scene geometry every stage works on: welded, recentred polygons with
// their Newell normals, areas and materials, and the triangles that the ray
// tracer sees.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "base/rgb.h"
#include "base/vec3.h"
#include "scene/material.h"
#include "scene/polygon_soup.h"

namespace pmlab {

struct Polygon {
  uint32_t first = 0;     // into Mesh::indices
  uint32_t count = 0;     // vertices after welding (consecutive repeats removed)
  uint32_t material = 0;  // into Mesh::materials
  uint32_t group = 0;     // into Mesh::groups
};

struct MeshOptions {
  // Positions closer than weld * (bounding-box diagonal) are merged; 0 merges
  // only identical positions.
  double weld = 1e-6;
  // A polygon whose area is below degenerate_area * diagonal^2 is degenerate.
  double degenerate_area = 1e-14;
};

struct Mesh {
  Vec3d offset;                  // world position = stored position + offset
  Vec3d bbox_min, bbox_max;      // world coordinates, over all input positions
  std::vector<Vec3f> positions;  // welded, relative to offset
  std::vector<uint32_t> indices;
  std::vector<Polygon> polygons;    // in input order: polygon i is the i-th face
  std::vector<Vec3d> normals;       // unit Newell normal per polygon; zero if degenerate
  std::vector<double> areas;        // per polygon
  std::vector<uint8_t> degenerate;  // per polygon: collapsed or zero area
  std::vector<Material> materials;
  std::vector<std::string> groups;
  size_t input_vertices = 0;  // positions before welding

  // Triangles of the non-degenerate polygons, in welded vertex ids, with the
  // polygon each came from.
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint32_t> triangle_polygon;

  size_t polygon_count() const { return polygons.size(); }
  const Material& material_of(uint32_t polygon) const {
    return materials[polygons[polygon].material];
  }
  Vec3d world(uint32_t vertex) const { return Vec3d(positions[vertex]) + offset; }
};

// Embree 3 asserts (RayK::valid, kept in Debian's build) that each coordinate
// of a ray's origin is within +-1.844e18 (FLT_LARGE), and aborts otherwise.
constexpr double kMaxRayCoordinate = 1.844e18;
// Geometry and query points must lie within an eighth of that of the mesh's
// centre (the origin of its frame), so that rays started just off them and
// the default camera (at most 5.2 half-extents out) stay within it.
constexpr double kSceneRange = kMaxRayCoordinate / 8;
// Whether each coordinate of p is within +-range; false for NaN.
bool within_range(const Vec3d& p, double range);
// "<what> lies beyond +-<range> of the scene's centre, ...": the message for
// a point that fails within_range.
std::string beyond_range(const std::string& what, double range);

// Recentres on the bounding box centre, welds, removes consecutive repeated
// vertices, computes normals and areas in double, flags degenerate polygons
// and triangulates the rest.
Mesh build_mesh(const PolygonSoup& soup, const MeshOptions& options = {});

}  // namespace pmlab
