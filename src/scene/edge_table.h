// For every edge of the mesh, the polygons that share it. The partitioner
// walks it; `pmlab scene` counts boundary, non-manifold and inconsistently
// wound edges from it.
#pragma once

#include <cstdint>
#include <vector>

#include "scene/mesh.h"

namespace pmlab {

struct EdgeUse {
  uint32_t polygon;
  bool forward;  // the polygon walks the edge from v0 to v1
};

struct Edge {
  uint32_t v0, v1;  // welded vertex ids, v0 < v1
  uint32_t first;   // into EdgeTable::uses
  uint32_t count;   // 1 boundary, 2 manifold, more non-manifold
};

struct EdgeTable {
  std::vector<Edge> edges;  // sorted by (v0, v1)
  std::vector<EdgeUse> uses;

  size_t boundary = 0;
  size_t manifold = 0;
  size_t nonmanifold = 0;
  // Manifold edges whose two polygons walk them the same way: the polygons'
  // normals disagree about which side is the front.
  size_t inconsistent = 0;
};

// Degenerate polygons are left out. An edge that one polygon walks twice in
// opposite directions is the bridge of a polygon with a hole: it is interior
// to that polygon and left out too.
EdgeTable build_edge_table(const Mesh& mesh);

}  // namespace pmlab
