// The paper's topology partitioner: polygons that share an edge across which
// the surface bends by at most alpha degrees belong to one photon map
// (union-find over the connected edges; docs/pipeline.md,
// "Partition").
#pragma once

#include <cstdint>
#include <ostream>
#include <vector>

#include "photon/photon.h"
#include "scene/edge_table.h"
#include "scene/mesh.h"

namespace pmlab {

// Field names are the CLI flag names (--alpha, --seams, --unoriented,
// --seam-tolerance).
struct PartitionParams {
  double alpha_deg = 30;    // connect across edges whose crease angle is <= this, in [0, 180]
  bool seams = false;       // also connect boundary edges that overlap along a line
  bool unoriented = false;  // compare |n1 . n2|: neighbours wound the other way still join
  // --seams: edges overlap when within this fraction of the bounding-box
  // diagonal of each other's line (1e-4: 0.8 mm in a 7.7 m room, 100 times
  // the default weld tolerance), in (0, 1).
  double seam_tolerance = 1e-4;
};

// How the partition rule classes an edge of the edge table (the sample sets'
// regions build on it, src/sample_set.h).
enum class EdgeClass : uint8_t {
  // Used by one polygon and, with --seams, overlapping no other edge.
  boundary,
  // Shared (by >= 2 polygons, or with --seams overlapping another boundary
  // edge) and at least one pair of its polygons passed the angle test.
  connected,
  // Shared, but no pair passed: the surface folds by more than alpha there.
  crease,
};

struct Partition {
  std::vector<int32_t> map_of_polygon;  // -1 for degenerate polygons
  std::vector<EdgeClass> edge_class;    // per EdgeTable::edges
  uint32_t maps = 0;
  std::vector<uint32_t> polygons_per_map;
  uint32_t largest_map_polygons = 0;
  size_t degenerate_polygons = 0;
  // Shared edges (manifold or not) across which at least one pair of its
  // polygons passed the angle test.
  size_t connected_edges = 0;
  // Shared edges whose uses cannot be paired into opposite directions
  // (|forward - backward| > 1; for a manifold edge: both walk it the same
  // way): their polygons disagree about which side is the front.
  size_t inconsistent_edges = 0;
  // With --seams: overlapping boundary-edge pairs found, those that passed the
  // angle test and connected, and those whose polygons walk the line the same way.
  size_t seam_overlaps = 0;
  size_t seam_edges = 0;
  size_t inconsistent_seam_edges = 0;
};

// atan2(|n1 x n2|, n1 . n2) in degrees, in [0, 180] (with unoriented,
// |n1 . n2|: in [0, 90]); below 1e-6 degrees it is 0, so rounding does not
// split coplanar polygons.
double crease_angle_deg(const Vec3d& n1, const Vec3d& n2, bool unoriented);

// ParamError naming alpha when alpha is NaN or outside [0, 180], naming
// seam_tolerance when that is outside (0, 1).
void check_partition_params(const PartitionParams& params);

// Map ids are dense, 0..maps-1, numbered in the order of each map's lowest
// polygon index, so the result does not depend on how the sets were merged.
// A non-manifold edge connects every pair of its polygons that passes.
Partition partition_polygons(const Mesh& mesh, const EdgeTable& edges,
                             const PartitionParams& params);

// Photons per map. InputError when a photon's polygon is out of range or has
// no map (photons of another scene).
std::vector<uint64_t> photons_per_map(const Partition& partition,
                                      const std::vector<Photon>& photons);

// The faces CSV: header `polygon,map`, one row per polygon (map -1 for
// degenerate polygons).
void write_faces_csv(std::ostream& os, const Partition& partition);

}  // namespace pmlab
