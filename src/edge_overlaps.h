// Boundary edges that lie along one another without being the same edge:
// T-junctions (a long edge beside several short ones) and unwelded seams
// (two copies of an edge a little apart). The partitioner's --seams option
// treats them as shared edges.
#pragma once

#include <cstdint>
#include <vector>

#include "edge_table.h"
#include "mesh.h"

namespace pmlab {

struct EdgeOverlap {
  uint32_t edge_a, edge_b;  // into EdgeTable::edges, edge_a < edge_b
  bool same_direction;      // both polygons walk the line the same way (inconsistent winding)
};

// Pairs of boundary edges (used by one polygon each, of different polygons)
// that overlap along a line within `tolerance` (absolute, scene units): both
// endpoints of the shorter edge lie within `tolerance` of the longer edge's
// line, and their projections on that line overlap by more than `tolerance`.
// Shared end vertices are allowed (a T-junction at a corner). Candidates come
// from a uniform grid over points sampled along the edges, so the cost is
// about linear in the number of boundary edges. Sorted by (edge_a, edge_b).
std::vector<EdgeOverlap> find_edge_overlaps(const Mesh& mesh, const EdgeTable& edges,
                                            double tolerance);

}  // namespace pmlab
