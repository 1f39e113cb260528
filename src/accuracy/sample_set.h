// Sample sets for accuracy studies (issue 7): surface query points spread by
// area over the scene, plus a share concentrated near its edges, where photon
// maps go wrong (one map leaks light across creases; one map per partition
// is biased at its boundary), each tagged with the region it lies in, so the
// error can be reported per region (src/error_metrics.h).
//
// Regions, by the 3D distance from the point to the nearest edge of each
// class over all edges of the mesh (emitters' too), the classes being the
// partitioner's at alpha (EdgeClass, src/partition.h):
//   crease    within d of a crease edge: shared by >= 2 polygons (with
//             --seams: overlapping another boundary edge) that the rule at
//             alpha does not connect;
//   boundary  within d of a boundary edge (used by one polygon, overlapping
//             none with --seams), and not crease;
//   interior  otherwise.
// "Within d" is distance <= d.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "photon/irradiance.h"
#include "photon/partition.h"
#include "scene/edge_table.h"
#include "scene/mesh.h"

namespace pmlab {

enum class Region : uint8_t { interior, crease, boundary };
constexpr size_t kRegions = 3;
const char* region_name(Region region);  // "interior", "crease", "boundary"

// The region of every point (mesh frame). The crease and boundary edges are
// cut into pieces no longer than about d and filed in a uniform grid of cells
// about 1.5 d by their midpoints, so a point looks at the 27 cells around it:
// linear in points + edges, not their product.
std::vector<Region> classify_regions(const Mesh& mesh, const EdgeTable& edges,
                                     const std::vector<EdgeClass>& edge_class, double edge_dist,
                                     const std::vector<Vec3f>& points);

// The parameters by the names a ParamError gives them (pmlab samples sets
// each with the flag of that name: edge_dist by --edge-dist).
struct SampleSetParams {
  size_t n = 1000;       // points, in [1, 1e9]
  double edge_dist = 0;  // d: scene units, > 0
  // edge_fraction F in [0, 1]: the share of points drawn near edges. The
  // edge bands are a small part of the area, so area sampling alone puts
  // few points where the methods differ; a quarter gives the crease and
  // boundary figures enough points while three quarters keep "all" close
  // to an area average.
  double edge_fraction = 0.25;
  uint64_t seed = 1;
  PartitionParams partition;  // alpha, seams, unoriented, seam_tolerance
};

// ParamError naming n, edge_dist, edge_fraction, or a partition parameter
// (check_partition_params).
void check_sample_set_params(const SampleSetParams& params);

struct SamplePoint {
  SurfaceQuery query;  // mesh frame; the polygon's unit front-side normal
  Region region;
  bool near_edge;  // drawn by the edge sampler (else stratified by area)
};

struct SampleSet {
  // round((1 - F) N) points stratified by area first: systematic sampling of
  // the area CDF over the triangles of the non-degenerate, non-emitting
  // polygons (stratum i of M holds u = (i + xi_i) / M, xi_i jittered), so
  // every polygon gets its share, each then uniform in its triangle. Then the
  // edge points: a side of a crease or boundary edge (an edge and one of its
  // non-emitting polygons) in proportion to the edge's length, a point along
  // it and an in-plane offset in [0, d) perpendicular to it into the polygon,
  // redrawn while the point falls outside the polygon: uniform within d of
  // the edge set where the polygons next to it are wider than d, each side
  // of an edge counted (overlapping bands near corners get more); where they
  // are narrower (scanned meshes) the points crowd into those polygons. Without such edges every
  // point is stratified (and a warning says so). Point i is drawn from its own stream Rng(seed,
  // ...): the set does not depend on the thread count.
  std::vector<SamplePoint> points;
  size_t area_points = 0, edge_points = 0;
  std::array<size_t, kRegions> region_points{};                      // indexed by Region
  size_t connected_edges = 0, crease_edges = 0, boundary_edges = 0;  // of the edge table
  double area = 0;         // of the sampled polygons (scene units squared)
  double edge_length = 0;  // of the crease and boundary edges next to a sampled polygon
  std::vector<std::string> warnings;
};

// Checks the parameters (UsageError), partitions the edges at alpha and
// draws the points. InputError when the scene has no surface to sample, or
// when an edge point cannot be placed inside its polygon in a bounded number
// of tries (a self-intersecting polygon). Points are tested against, and
// lifted onto, the polygon's triangles seen along its normal, so polygons
// that are not quite planar (OBJ quads) get their share.
SampleSet make_sample_set(const Mesh& mesh, const SampleSetParams& params);

// The sample set CSV, `pmlab samples --out`: a surface query file
// (photon/surface_queries.h) x,y,z,nx,ny,nz,face,region in world
// coordinates, numbers in the shortest form that reads back to the same
// value (position: a double, the normal: a float).
void write_sample_set_csv(std::ostream& os, const Mesh& mesh, const SampleSet& set);

// The region of a name region_name gives; nullopt for any other text.
std::optional<Region> parse_region(const std::string& name);

// A sample set CSV read back: its points in the mesh's frame, with the
// normal as written and the region named (near_edge, which the file does not
// hold, false). Points written by write_sample_set_csv for this mesh read
// back to the same values. InputError naming the file and line for: a
// missing column (at the header), a field count that differs from the
// header's, a number that is not finite, a zero normal, a face that is not a
// non-degenerate polygon of the mesh, an unknown region, and a file without
// rows. (Irradiance and reference read it as any query file,
// read_surface_queries, which also checks that each point lies on its face.)
std::vector<SamplePoint> read_sample_set_csv(const std::string& path, const Mesh& mesh);

}  // namespace pmlab
