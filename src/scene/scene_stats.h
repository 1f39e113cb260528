// What `pmlab scene` reports about a scene: sizes, lights and the topology
// counts that decide how well the partitioner can split it.
#pragma once

#include <cstddef>

#include "base/rgb.h"
#include "base/vec3.h"
#include "scene/scene.h"

namespace pmlab {

struct SceneStats {
  size_t polygons = 0, triangles = 0, vertices = 0, welded_vertices = 0;
  double area = 0;  // of the non-degenerate polygons
  Vec3d bbox_min, bbox_max;
  size_t lights = 0;  // emitting polygons
  Rgb emitted_power;  // W
  size_t boundary_edges = 0, manifold_edges = 0, nonmanifold_edges = 0;
  size_t degenerate_polygons = 0, inconsistent_edges = 0;
};

SceneStats scene_stats(const Mesh& mesh);

}  // namespace pmlab
