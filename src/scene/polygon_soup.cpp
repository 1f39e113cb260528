#include "scene/polygon_soup.h"

namespace pmlab {

uint32_t PolygonSoup::material_id(const std::string& name) {
  for (uint32_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == name) return i;
  materials.push_back(Material{name});
  return uint32_t(materials.size() - 1);
}

uint32_t PolygonSoup::group_id(const std::string& name) {
  for (uint32_t i = 0; i < groups.size(); ++i)
    if (groups[i] == name) return i;
  groups.push_back(name);
  return uint32_t(groups.size() - 1);
}

uint32_t PolygonSoup::add_vertex(const Vec3d& p) {
  positions.push_back(p);
  return uint32_t(positions.size() - 1);
}

void PolygonSoup::add_polygon(const std::vector<uint32_t>& vertex_ids, uint32_t material_id,
                              uint32_t group_id) {
  indices.insert(indices.end(), vertex_ids.begin(), vertex_ids.end());
  offsets.push_back(uint32_t(indices.size()));
  material.push_back(material_id);
  group.push_back(group_id);
}

void PolygonSoup::append(const PolygonSoup& other) {
  uint32_t base = uint32_t(positions.size());
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  std::vector<uint32_t> material_map, group_map;
  for (const Material& m : other.materials) {
    size_t before = materials.size();
    uint32_t id = material_id(m.name);
    if (materials.size() > before) materials[id] = m;
    material_map.push_back(id);
  }
  for (const std::string& g : other.groups) group_map.push_back(group_id(g));
  for (size_t p = 0; p < other.polygon_count(); ++p) {
    for (uint32_t k = other.offsets[p]; k < other.offsets[p + 1]; ++k)
      indices.push_back(base + other.indices[k]);
    offsets.push_back(uint32_t(indices.size()));
    material.push_back(material_map[other.material[p]]);
    group.push_back(group_map[other.group[p]]);
  }
}

}  // namespace pmlab
