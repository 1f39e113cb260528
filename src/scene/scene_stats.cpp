#include "scene/scene_stats.h"

#include "scene/edge_table.h"

namespace pmlab {

SceneStats scene_stats(const Mesh& mesh) {
  SceneStats s;
  s.polygons = mesh.polygon_count();
  s.triangles = mesh.triangles.size();
  s.vertices = mesh.input_vertices;
  s.welded_vertices = mesh.positions.size();
  s.bbox_min = mesh.bbox_min;
  s.bbox_max = mesh.bbox_max;
  for (uint32_t p = 0; p < mesh.polygon_count(); ++p) {
    if (mesh.degenerate[p]) {
      ++s.degenerate_polygons;
      continue;
    }
    s.area += mesh.areas[p];
    if (!mesh.material_of(p).emission.is_black()) ++s.lights;
  }
  s.emitted_power = emitted_power(mesh);
  EdgeTable edges = build_edge_table(mesh);
  s.boundary_edges = edges.boundary;
  s.manifold_edges = edges.manifold;
  s.nonmanifold_edges = edges.nonmanifold;
  s.inconsistent_edges = edges.inconsistent;
  return s;
}

}  // namespace pmlab
