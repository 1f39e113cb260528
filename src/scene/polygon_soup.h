// The unwelded polygons a loader produces: what an OBJ file, a built-in scene
// or a scene file says, in double precision and file units. build_mesh() turns
// it into a Mesh.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/vec3.h"
#include "scene/material.h"

namespace pmlab {

struct PolygonSoup {
  std::vector<Vec3d> positions;
  std::vector<uint32_t> indices;     // vertex references of all polygons, concatenated
  std::vector<uint32_t> offsets{0};  // polygon i uses indices[offsets[i] .. offsets[i + 1])
  std::vector<uint32_t> material;    // per polygon, into materials
  std::vector<uint32_t> group;       // per polygon, into groups
  std::vector<Material> materials;
  std::vector<std::string> groups;  // OBJ group / object names, built-in part names

  size_t polygon_count() const { return material.size(); }

  // Index of the material or group of that name, added when new.
  uint32_t material_id(const std::string& name);
  uint32_t group_id(const std::string& name);

  uint32_t add_vertex(const Vec3d& p);
  // Appends a polygon over existing vertex ids.
  void add_polygon(const std::vector<uint32_t>& vertex_ids, uint32_t material_id,
                   uint32_t group_id);
  // Appends the other soup; materials and groups are merged by name (the
  // first definition of a material name wins).
  void append(const PolygonSoup& other);
};

}  // namespace pmlab
