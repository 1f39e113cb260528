// Boundary edges that lie along one another without being the same edge:
// T-junctions (a long edge beside several short ones) and unwelded seams
// (two copies of an edge a little apart). The partitioner's --seams option
// treats them as shared edges.
#pragma once

#include <cstdint>
#include <vector>

#include "scene/edge_table.h"
#include "scene/mesh.h"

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
// from a uniform grid: edges are filed under the cells they pass through and
// every edge end looks in the cells around it, so the cost is about linear
// in the number of boundary edges (66,000 in 0.2 s on 2 cores). Parallel
// over TBB; the result, sorted by (edge_a, edge_b), does not depend on it.
std::vector<EdgeOverlap> find_edge_overlaps(const Mesh& mesh, const EdgeTable& edges,
                                            double tolerance);

}  // namespace pmlab
