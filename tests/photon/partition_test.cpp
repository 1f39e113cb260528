// The topology partitioner: map counts on meshes made by hand and on the
// built-in scenes, the <= alpha rule at its edges, non-manifold and
// degenerate polygons, inconsistent winding, seams, and `pmlab partition`.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "base/error.h"
#include "mesh_builder.h"
#include "photon/partition.h"
#include "scene/edge_overlaps.h"
#include "scene/obj_loader.h"
#include "scene/scene.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace pmlab {
namespace {

using test::run_pmlab;
using test::RunResult;

constexpr double kPi = 3.14159265358979323846;

using test::Builder;

PartitionParams params(double alpha, bool seams = false, bool unoriented = false) {
  PartitionParams p;
  p.alpha_deg = alpha;
  p.seams = seams;
  p.unoriented = unoriented;
  return p;
}

Partition partition(const Mesh& mesh, const PartitionParams& p) {
  return partition_polygons(mesh, build_edge_table(mesh), p);
}

uint32_t maps(const Mesh& mesh, double alpha, bool seams = false, bool unoriented = false) {
  return partition(mesh, params(alpha, seams, unoriented)).maps;
}

// Dense ids numbered by each map's lowest polygon, counts that add up.
void expect_well_formed(const Partition& p) {
  int32_t next = 0;
  std::vector<uint32_t> count(p.maps, 0);
  for (int32_t id : p.map_of_polygon) {
    if (id < 0) continue;
    ASSERT_LE(id, next);
    if (id == next) ++next;
    ++count[size_t(id)];
  }
  EXPECT_EQ(uint32_t(next), p.maps);
  EXPECT_EQ(count, p.polygons_per_map);
  EXPECT_EQ(p.largest_map_polygons, p.maps ? *std::max_element(count.begin(), count.end()) : 0u);
}

TEST(Partition, CreaseAngle) {
  const Vec3d z(0, 0, 1), x(1, 0, 0);
  EXPECT_EQ(crease_angle_deg(z, z, false), 0);
  EXPECT_EQ(crease_angle_deg(z, x, false), 90);
  EXPECT_EQ(crease_angle_deg(z, -z, false), 180);
  EXPECT_EQ(crease_angle_deg(z, -z, true), 0);
  const Vec3d d = normalize(Vec3d(1, 0, 1));
  EXPECT_NEAR(crease_angle_deg(z, d, false), 45, 1e-12);
  EXPECT_NEAR(crease_angle_deg(z, -d, false), 135, 1e-12);
  EXPECT_NEAR(crease_angle_deg(z, -d, true), 45, 1e-12);
  // atan2 stays accurate where acos(n1 . n2) loses half the digits.
  const double tiny = 1e-5 * kPi / 180;
  EXPECT_NEAR(crease_angle_deg(z, Vec3d(std::sin(tiny), 0, std::cos(tiny)), false), 1e-5, 1e-15);
  // Below 1e-6 degrees: rounding, counted as 0.
  const double below = 5e-7 * kPi / 180;
  EXPECT_EQ(crease_angle_deg(z, Vec3d(std::sin(below), 0, std::cos(below)), false), 0);
}

TEST(Partition, CubeIsSixMaps) {
  Builder b;
  b.cube({0, 0, 0}, 1);
  Mesh mesh = b.mesh();
  Partition p = partition(mesh, params(30));
  EXPECT_EQ(p.maps, 6u);
  EXPECT_EQ(p.connected_edges, 0u);
  EXPECT_EQ(p.inconsistent_edges, 0u);
  expect_well_formed(p);
  // The exact 90-degree case: <= alpha connects, anything less does not.
  p = partition(mesh, params(90));
  EXPECT_EQ(p.maps, 1u);
  EXPECT_EQ(p.connected_edges, 12u);
  EXPECT_EQ(p.largest_map_polygons, 6u);
  EXPECT_EQ(maps(mesh, std::nextafter(90.0, 0.0)), 6u);
}

TEST(Partition, SphereJoinsAtThirtyAndSplitsAtOne) {
  Builder b;
  b.sphere(32, 64);  // neighbours differ by 5.6 degrees or less
  Mesh mesh = b.mesh();
  EXPECT_EQ(mesh.polygon_count(), 32u * 64u);
  Partition p = partition(mesh, params(30));
  EXPECT_EQ(p.maps, 1u);
  expect_well_formed(p);
  // At 1 degree only the thin wedges near the poles (whose neighbours around
  // a ring turn by 5.6 * sin(polar angle) degrees) still join.
  p = partition(mesh, params(1));
  expect_well_formed(p);
  EXPECT_GT(p.maps, mesh.polygon_count() * 3 / 4);
  EXPECT_LT(p.maps, mesh.polygon_count());
  EXPECT_EQ(maps(mesh, 0), mesh.polygon_count());
}

TEST(Partition, CylinderWithCapsIsThreeMaps) {
  Builder b;
  b.cylinder(48);
  Mesh mesh = b.mesh();
  Partition p = partition(mesh, params(30));
  EXPECT_EQ(p.maps, 3u);
  expect_well_formed(p);
  EXPECT_EQ(p.polygons_per_map, (std::vector<uint32_t>{48, 1, 1}));
  EXPECT_EQ(p.largest_map_polygons, 48u);
  EXPECT_EQ(maps(mesh, 7.4), 50u);  // sides turn by 7.5 degrees
  EXPECT_EQ(maps(mesh, 90), 1u);
}

// cornell (16 polygons, see src/builtin_scenes.cpp): the shell 0-4 (floor,
// ceiling, back, green and red walls; no front wall) shares its corner
// vertices, and its walls meet at about 90 degrees (the measured walls are a
// little off square, never by 30); each block (5-9, 10-14) is a top and four
// sides sharing vertices, all meeting at about 90 degrees, with its own
// bottom vertices (not the floor's); the light (15) has its own vertices.
// At alpha 30 nothing joins: 16 maps. At 180 the connected components
// remain: shell, short block, tall block, light = 4 maps, joined over
// 8 shell edges + 8 + 8 block edges = 24 edges. Seams add nothing: the
// blocks' bottom edges lie inside the floor polygon, not along its edges.
TEST(Partition, CornellByHand) {
  Scene scene = load_scene("cornell");
  const Mesh& mesh = scene.mesh;
  Partition p = partition(mesh, params(30));
  EXPECT_EQ(p.maps, 16u);
  EXPECT_EQ(p.connected_edges, 0u);
  expect_well_formed(p);
  for (uint32_t i = 0; i < 16; ++i) EXPECT_EQ(p.map_of_polygon[i], int32_t(i));
  p = partition(mesh, params(180));
  EXPECT_EQ(p.maps, 4u);
  EXPECT_EQ(p.connected_edges, 24u);
  EXPECT_EQ(p.polygons_per_map, (std::vector<uint32_t>{5, 5, 5, 1}));
  EXPECT_EQ(p.map_of_polygon[4], 0);
  EXPECT_EQ(p.map_of_polygon[9], 1);
  EXPECT_EQ(p.map_of_polygon[10], 2);
  EXPECT_EQ(p.map_of_polygon[15], 3);
  EXPECT_EQ(maps(mesh, 30, true), 16u);
  EXPECT_EQ(maps(mesh, 180, true), 4u);
}

// room (44 polygons, see src/builtin_scenes.cpp): the shell 0-5 meets at
// right angles: 6 maps, except that the light (43) fills the ceiling's hole
// and shares its 4 edges, coplanar and facing down like the ceiling, so it
// joins the ceiling's map (at alpha 0 too). Crate, cabinet and stool
// (6-20) are a top and 4 sides at right angles: 5 maps each; the table top
// (21-26) is a closed slab: 6; the 4 legs (27-42) are 4 sides each: 16. None
// of them shares vertices with the floor or the slab. 6 + 15 + 6 + 16 = 43
// maps at alpha 30. At 180: shell with light, crate, cabinet, stool, table
// top and 4 legs = 9.
TEST(Partition, RoomByHand) {
  Scene scene = load_scene("room");
  const Mesh& mesh = scene.mesh;
  Partition p = partition(mesh, params(30));
  EXPECT_EQ(p.maps, 43u);
  EXPECT_EQ(p.map_of_polygon[43], p.map_of_polygon[1]);
  EXPECT_EQ(p.largest_map_polygons, 2u);
  EXPECT_EQ(p.connected_edges, 4u);  // the light's edges
  expect_well_formed(p);
  EXPECT_EQ(maps(mesh, 0), 43u);
  EXPECT_EQ(maps(mesh, 89), 43u);
  p = partition(mesh, params(180));
  EXPECT_EQ(p.maps, 9u);
  EXPECT_EQ(p.polygons_per_map, (std::vector<uint32_t>{7, 5, 5, 5, 6, 4, 4, 4, 4}));
  EXPECT_EQ(maps(mesh, 30, true), 43u);
}

TEST(Partition, AlphaEqualToTheAngleConnects) {
  // Two quads hinged along the y axis at an odd angle.
  const double fold = 37.3 * kPi / 180;
  Builder b;
  b.polygon({{-1, 0, 0}, {0, 0, 0}, {0, 1, 0}, {-1, 1, 0}});
  b.polygon({{0, 0, 0},
             {std::cos(fold), 0, std::sin(fold)},
             {std::cos(fold), 1, std::sin(fold)},
             {0, 1, 0}});
  Mesh mesh = b.mesh();
  const double angle = crease_angle_deg(mesh.normals[0], mesh.normals[1], false);
  EXPECT_NEAR(angle, 37.3, 1e-5);
  EXPECT_EQ(maps(mesh, angle), 1u);
  EXPECT_EQ(maps(mesh, std::nextafter(angle, 0.0)), 2u);
  EXPECT_EQ(maps(mesh, std::nextafter(angle, 180.0)), 1u);
}

TEST(Partition, AlphaZeroJoinsOnlyExactlyCoplanarNeighbours) {
  Builder b;
  b.grid(3);  // 9 coplanar quads
  // A quad beyond the grid's x = 3 edge, bent up by 0.01 degrees.
  const double bend = 0.01 * kPi / 180;
  b.polygon({{3, 0, 0},
             {3 + std::cos(bend), 0, std::sin(bend)},
             {3 + std::cos(bend), 1, std::sin(bend)},
             {3, 1, 0}});
  Mesh mesh = b.mesh();
  Partition p = partition(mesh, params(0));
  EXPECT_EQ(p.maps, 2u);
  EXPECT_EQ(p.polygons_per_map, (std::vector<uint32_t>{9, 1}));
  EXPECT_EQ(maps(mesh, 0.02), 1u);
}

TEST(Partition, AlphaOneEightyJoinsEachConnectedComponent) {
  Builder b;
  b.cube({0, 0, 0}, 1);
  b.cube({5, 0, 0}, 1);
  Mesh mesh = b.mesh();
  Partition p = partition(mesh, params(180));
  EXPECT_EQ(p.maps, 2u);
  EXPECT_EQ(p.polygons_per_map, (std::vector<uint32_t>{6, 6}));
  EXPECT_EQ(maps(mesh, 30), 12u);
}

TEST(Partition, NonManifoldEdgeConnectsThePairsThatPass) {
  // Two floor quads and a vertical fin on their common edge x = 0.
  Builder b;
  b.polygon({{-1, 0, 0}, {0, 0, 0}, {0, 1, 0}, {-1, 1, 0}});
  b.polygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  b.polygon({{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}});
  Mesh mesh = b.mesh();
  EdgeTable edges = build_edge_table(mesh);
  EXPECT_EQ(edges.nonmanifold, 1u);
  Partition p = partition_polygons(mesh, edges, params(30));
  EXPECT_EQ(p.maps, 2u);
  EXPECT_EQ(p.map_of_polygon, (std::vector<int32_t>{0, 0, 1}));
  EXPECT_EQ(p.connected_edges, 1u);
  EXPECT_EQ(p.inconsistent_edges, 0u);  // 2 uses one way, 1 the other: they pair off
  EXPECT_EQ(maps(mesh, 90), 1u);
  // The first floor quad turned over: all three walk the edge the same way,
  // so they cannot pair off.
  Builder c;
  c.polygon({{0, 0, 0}, {-1, 0, 0}, {-1, 1, 0}, {0, 1, 0}});
  c.polygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  c.polygon({{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}});
  Mesh bad = c.mesh();
  p = partition(bad, params(30));
  EXPECT_EQ(p.inconsistent_edges, 1u);
  EXPECT_EQ(p.maps, 3u);
  EXPECT_EQ(maps(bad, 30, false, true), 2u);
}

TEST(Partition, DegeneratePolygonsGetNoMap) {
  Builder b;
  b.grid(2);
  b.polygon({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}});  // collinear: zero area
  b.polygon({{5, 5, 5}, {5, 5, 5}, {5, 5, 5}});  // collapsed
  Mesh mesh = b.mesh();
  ASSERT_TRUE(mesh.degenerate[4] && mesh.degenerate[5]);
  for (double alpha : {0.0, 30.0, 180.0}) {
    Partition p = partition(mesh, params(alpha, true));
    EXPECT_EQ(p.maps, 1u);
    EXPECT_EQ(p.degenerate_polygons, 2u);
    EXPECT_EQ(p.map_of_polygon, (std::vector<int32_t>{0, 0, 0, 0, -1, -1}));
    expect_well_formed(p);
  }
}

TEST(Partition, InconsistentWindingIsCountedAndUnorientedJoins) {
  Builder b;
  b.grid(3, 1, 1);  // the centre quad faces -z
  Mesh mesh = b.mesh();
  EXPECT_EQ(build_edge_table(mesh).inconsistent, 4u);
  Partition p = partition(mesh, params(30));
  EXPECT_EQ(p.inconsistent_edges, 4u);
  EXPECT_EQ(p.maps, 2u);  // the ring of 8 and the centre
  EXPECT_EQ(p.polygons_per_map, (std::vector<uint32_t>{8, 1}));
  p = partition(mesh, params(30, false, true));
  EXPECT_EQ(p.inconsistent_edges, 4u);  // still reported
  EXPECT_EQ(p.maps, 1u);
  EXPECT_EQ(maps(mesh, 0, false, true), 1u);
  EXPECT_EQ(maps(mesh, 180), 1u);
}

TEST(Partition, SeamsJoinTJunctions) {
  // A wall: one 2 x 1 quad below two 1 x 1 quads whose common vertex (1, 1)
  // lies on the long edge but is not one of its vertices.
  Builder b;
  b.polygon({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}});
  b.polygon({{0, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}});
  b.polygon({{1, 1, 0}, {2, 1, 0}, {2, 2, 0}, {1, 2, 0}});
  Mesh mesh = b.mesh();
  EXPECT_EQ(mesh.positions.size(),
            8u);  // corners (0,1) and (2,1) are shared, (1,1) is not the big quad's
  Partition p = partition(mesh, params(30));
  EXPECT_EQ(p.maps, 2u);
  EXPECT_EQ(p.seam_edges, 0u);
  p = partition(mesh, params(30, true));
  EXPECT_EQ(p.maps, 1u);
  EXPECT_EQ(p.seam_overlaps, 2u);
  EXPECT_EQ(p.seam_edges, 2u);
  EXPECT_EQ(p.inconsistent_seam_edges, 0u);
  EXPECT_EQ(p.connected_edges, 1u);  // the halves' shared edge
  EXPECT_EQ(maps(mesh, 0, true), 1u);
}

// Two unit quads side by side whose touching edges are `gap` apart along x,
// the second one optionally moved by `shift` and wound the other way.
Mesh two_quads(double gap, const Vec3d& shift = {}, bool flip = false) {
  Builder b;
  b.polygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  std::vector<Vec3d> r = {{1 + gap, 0, 0}, {2 + gap, 0, 0}, {2 + gap, 1, 0}, {1 + gap, 1, 0}};
  for (Vec3d& v : r) v += shift;
  if (flip) std::reverse(r.begin(), r.end());
  b.polygon(r);
  return b.mesh();
}

TEST(Partition, SeamsJoinUnweldedSeams) {
  // Diagonal ~2.24: the weld tolerance is 2.2e-6, the seam tolerance 2.2e-4.
  const double gap = 5e-5;
  Mesh mesh = two_quads(gap);
  EXPECT_EQ(mesh.positions.size(), 8u);  // not welded
  EXPECT_EQ(maps(mesh, 30), 2u);
  Partition p = partition(mesh, params(30, true));
  EXPECT_EQ(p.maps, 1u);
  EXPECT_EQ(p.seam_edges, 1u);
  // Partly overlapping along the line: still a seam.
  EXPECT_EQ(maps(two_quads(gap, {0, 0.5, 0}), 30, true), 1u);
  // Above the seam tolerance: apart.
  EXPECT_EQ(maps(two_quads(1e-3), 30, true), 2u);
  PartitionParams wide = params(30, true);
  wide.seam_tolerance = 1e-3;
  EXPECT_EQ(partition(two_quads(1e-3), wide).maps, 1u);
  // Wound the other way: counted, and joined only when unoriented.
  Mesh flipped = two_quads(gap, {}, true);
  p = partition(flipped, params(30, true));
  EXPECT_EQ(p.maps, 2u);
  EXPECT_EQ(p.seam_overlaps, 1u);
  EXPECT_EQ(p.inconsistent_seam_edges, 1u);
  EXPECT_EQ(maps(flipped, 30, true, true), 1u);
}

TEST(Partition, SeamsLeaveOtherEdgesApart) {
  const double gap = 5e-5;
  // End to end along the line (the second quad moved up by its height plus
  // the gap): the edges only touch.
  EXPECT_EQ(maps(two_quads(gap, {0, 1 + gap, 0}), 180, true), 2u);
  // Parallel, offset out of the plane or sideways by more than the tolerance.
  EXPECT_EQ(maps(two_quads(gap, {0, 0, 0.01}), 30, true), 2u);
  EXPECT_EQ(maps(two_quads(0.01), 30, true), 2u);
  // A quad standing on the first one's right edge, perpendicular: the edges
  // overlap, the angle test refuses at 30 degrees and passes at 90.
  Builder b;
  b.polygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  b.polygon({{1 + gap, 0, 0}, {1 + gap, 0, 1}, {1 + gap, 1, 1}, {1 + gap, 1, 0}});
  Mesh standing = b.mesh();
  Partition p = partition(standing, params(30, true));
  EXPECT_EQ(p.maps, 2u);
  EXPECT_EQ(p.seam_overlaps, 1u);
  EXPECT_EQ(p.seam_edges, 0u);
  EXPECT_EQ(maps(standing, 90, true), 1u);
  // A coplanar quad turned 45 degrees, its corner touching the edge: no
  // edge runs along another.
  Builder c;
  c.polygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  const double h = 0.3;
  c.polygon({{1 + gap, 0.5, 0},
             {1 + gap + h, 0.5 - h, 0},
             {1 + gap + 2 * h, 0.5, 0},
             {1 + gap + h, 0.5 + h, 0}});
  Mesh diamond = c.mesh();
  p = partition(diamond, params(180, true));
  EXPECT_EQ(p.maps, 2u);
  EXPECT_EQ(p.seam_overlaps, 0u);
}

TEST(Partition, EdgeOverlapsOfAnUnweldedSoup) {
  // A grid of 5 x 5 quads, each with its own vertices moved by a different
  // sub-micrometre amount (not welded even at weld 0): every interior edge is
  // a seam between two boundary edges, found once.
  Builder b;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      const Vec3d c(i + 0.5 + (i * 5 + j) * 1e-7, j + 0.5 + (i * 5 + j) * 3e-7, 0);
      b.quad(c, {0.5, 0, 0}, {0, 0.5, 0});
    }
  MeshOptions exact;
  exact.weld = 0;
  Mesh mesh = build_mesh(b.soup, exact);
  ASSERT_EQ(mesh.positions.size(), 100u);
  EdgeTable edges = build_edge_table(mesh);
  EXPECT_EQ(edges.boundary, 100u);
  const double diagonal = length(mesh.bbox_max - mesh.bbox_min);
  std::vector<EdgeOverlap> o = find_edge_overlaps(mesh, edges, 1e-4 * diagonal);
  EXPECT_EQ(o.size(), 40u);  // 2 * 5 * 4 interior edges
  for (size_t i = 0; i < o.size(); ++i) {
    EXPECT_LT(o[i].edge_a, o[i].edge_b);
    EXPECT_FALSE(o[i].same_direction);
    if (i > 0) {
      EXPECT_TRUE(std::make_pair(o[i - 1].edge_a, o[i - 1].edge_b) <
                  std::make_pair(o[i].edge_a, o[i].edge_b));
    }
  }
  Partition p = partition_polygons(mesh, edges, params(0, true));
  EXPECT_EQ(p.maps, 1u);
  EXPECT_EQ(p.connected_edges, 0u);
  EXPECT_EQ(p.seam_edges, 40u);
}

TEST(Partition, BadParametersThrowNamingTheFlag) {
  Builder b;
  b.cube({0, 0, 0}, 1);
  Mesh mesh = b.mesh();
  EdgeTable edges = build_edge_table(mesh);
  for (double alpha : {-1.0, -1e-9, 180.0000001, 181.0, double(NAN), double(INFINITY)}) {
    try {
      partition_polygons(mesh, edges, params(alpha));
      ADD_FAILURE() << "no error for alpha " << alpha;
    } catch (const ParamError& e) {  // the CLI says --alpha
      EXPECT_EQ(e.param(), "alpha") << e.what();
    }
  }
  for (double t : {0.0, -1e-4, 1.0, double(NAN)}) {
    PartitionParams p = params(30, true);
    p.seam_tolerance = t;
    EXPECT_THROW(partition_polygons(mesh, edges, p), ParamError) << t;
  }
  EXPECT_NO_THROW(partition_polygons(mesh, edges, params(0)));
  EXPECT_NO_THROW(partition_polygons(mesh, edges, params(180)));
}

TEST(Partition, PhotonsPerMap) {
  Builder b;
  b.grid(2);
  b.polygon({{0, 0, 5}, {1, 0, 5}, {0, 1, 5}});
  b.polygon({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}});  // degenerate
  Mesh mesh = b.mesh();
  Partition p = partition(mesh, params(30));
  ASSERT_EQ(p.maps, 2u);
  std::vector<Photon> photons(7);
  for (size_t i = 0; i < photons.size(); ++i) photons[i].polygon = uint32_t(i % 5);
  EXPECT_EQ(photons_per_map(p, {}), (std::vector<uint64_t>{0, 0}));
  photons.pop_back(), photons.pop_back();  // polygons 0-4
  photons[0].polygon = 3;
  EXPECT_EQ(photons_per_map(p, photons), (std::vector<uint64_t>{4, 1}));  // polygons 3,1,2,3 | 4
  photons[0].polygon = 5;                                                 // degenerate
  EXPECT_THROW(photons_per_map(p, photons), InputError);
  photons[0].polygon = 6;  // out of range
  EXPECT_THROW(photons_per_map(p, photons), InputError);
}

TEST(Partition, FacesCsv) {
  Partition p;
  p.map_of_polygon = {0, -1, 1};
  std::ostringstream s;
  write_faces_csv(s, p);
  EXPECT_EQ(s.str(), "polygon,map\n0,0\n1,-1\n2,1\n");
}

// The overlap rule of edge_overlaps.h, pair by pair.
bool overlaps_by_brute_force(const Vec3d& a1, const Vec3d& b1, const Vec3d& a2, const Vec3d& b2,
                             double tol) {
  const double l1 = length(b1 - a1), l2 = length(b2 - a2);
  if (l1 <= tol || l2 <= tol) return false;
  const bool first_longer = l1 >= l2;
  const Vec3d& a = first_longer ? a1 : a2;
  const Vec3d d = (first_longer ? b1 - a1 : b2 - a2) / std::max(l1, l2);
  double t[2];
  int k = 0;
  for (const Vec3d& p : first_longer ? std::vector<Vec3d>{a2, b2} : std::vector<Vec3d>{a1, b1}) {
    t[k] = dot(p - a, d);
    if (length(p - a - d * t[k]) > tol) return false;
    ++k;
  }
  return std::min(std::max(l1, l2), std::max(t[0], t[1])) - std::max(0.0, std::min(t[0], t[1])) >
         tol;
}

void expect_same_as_brute_force(const Mesh& mesh, const EdgeTable& edges, double tol) {
  std::vector<uint32_t> boundary;
  for (uint32_t e = 0; e < edges.edges.size(); ++e)
    if (edges.edges[e].count == 1) boundary.push_back(e);
  std::vector<std::pair<uint32_t, uint32_t>> expect;
  for (size_t i = 0; i < boundary.size(); ++i)
    for (size_t j = i + 1; j < boundary.size(); ++j) {
      const Edge& e1 = edges.edges[boundary[i]];
      const Edge& e2 = edges.edges[boundary[j]];
      if (edges.uses[e1.first].polygon == edges.uses[e2.first].polygon) continue;
      if (overlaps_by_brute_force(Vec3d(mesh.positions[e1.v0]), Vec3d(mesh.positions[e1.v1]),
                                  Vec3d(mesh.positions[e2.v0]), Vec3d(mesh.positions[e2.v1]), tol))
        expect.push_back({boundary[i], boundary[j]});
    }
  std::vector<std::pair<uint32_t, uint32_t>> found;
  for (const EdgeOverlap& o : find_edge_overlaps(mesh, edges, tol))
    found.push_back({o.edge_a, o.edge_b});
  EXPECT_FALSE(expect.empty());
  EXPECT_EQ(found, expect) << "tolerance " << tol;
  std::cout << "tolerance " << tol << ": " << expect.size() << " overlaps of " << boundary.size()
            << " boundary edges\n";
}

TEST(Partition, EdgeOverlapsMatchBruteForce) {
  // Random boundary edges along a few lines and planes of a 10 x 10 x 10
  // box, many of them overlapping, some nearly.
  Builder b;
  uint64_t state = 12345;
  auto uniform = [&] {  // [0, 1), the same on every platform
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) * 0x1.0p-53;
  };
  for (int k = 0; k < 400; ++k) {
    const double line = std::floor(uniform() * 6), y = line + 1e-3 * (uniform() - 0.5);
    const double x0 = uniform() * 9, len = 0.05 + uniform() * (k % 3 ? 0.5 : 4);
    const double z = (k % 5) * 2 + 1e-3 * (uniform() - 0.5);
    // A triangle whose first edge runs along x at height y in the plane z.
    b.polygon({{x0, y, z}, {x0 + len, y, z}, {x0 + len / 2, y + 0.3, z}});
  }
  Mesh mesh = b.mesh();
  EdgeTable edges = build_edge_table(mesh);
  const double diagonal = length(mesh.bbox_max - mesh.bbox_min);
  for (double tol : {1e-5, 1e-4, 1e-3}) expect_same_as_brute_force(mesh, edges, tol * diagonal);
}

// The 16 files of the fireplace room (the scenes README: they share one
// frame), in name order.
PolygonSoup fireplace_room(const std::string& shared) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(shared + "/scenes/fireplace-room-shell"))
    if (e.path().extension() == ".obj") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files.size(), 16u);
  PolygonSoup soup;
  for (const fs::path& f : files) {
    std::vector<std::string> warnings;
    soup.append(load_obj(f.string(), warnings));
  }
  return soup;
}

// The fireplace room as shipped: every triangle has its own vertices, but
// neighbours repeat coordinates exactly, so welding joins them and only 148
// pairs of its 2,469 boundary edges overlap (at 1e-4 of the 7.67 m
// diagonal): --seams joins 42 of them (the rest are corners: shelves meeting
// walls) and changes little. Its 1,674 maps at alpha 30 are real creases: the
// flat walls are already 4 maps, floor and ceiling 1 each; the rest are the
// facets of the panelling, mouldings and shelves (701 maps of 2 triangles,
// 438 of 4).
TEST(Partition, FireplaceRoomSeams) {
  PMLAB_REQUIRE_SHARED(dir);
  const PolygonSoup soup = fireplace_room(dir);
  Mesh mesh = build_mesh(soup);
  EdgeTable edges = build_edge_table(mesh);
  Partition plain = partition_polygons(mesh, edges, params(30));
  Partition seams = partition_polygons(mesh, edges, params(30, true));
  expect_well_formed(seams);
  EXPECT_EQ(plain.maps, 1674u);
  EXPECT_EQ(seams.maps, 1672u);
  EXPECT_EQ(seams.seam_overlaps, 148u);
  EXPECT_EQ(seams.seam_edges, 42u);
  expect_same_as_brute_force(mesh, edges, 1e-3 * length(mesh.bbox_max - mesh.bbox_min));

  // The same room as an exporter that rounds every copy of a vertex on its
  // own would write it: every coordinate moved by up to 1 micrometre, and
  // no welding. Every edge is then a boundary edge and almost every triangle
  // its own map; --seams finds the seams and gives back the welded room's
  // partition, give or take a join.
  PolygonSoup noisy = soup;
  uint64_t state = 1;
  for (Vec3d& p : noisy.positions)
    for (int k = 0; k < 3; ++k) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      p[k] += (double(state >> 11) * 0x1.0p-53 - 0.5) * 2e-6;
    }
  MeshOptions unwelded;
  unwelded.weld = 0;
  Mesh loose = build_mesh(noisy, unwelded);
  EdgeTable loose_edges = build_edge_table(loose);
  EXPECT_GT(loose_edges.boundary, loose_edges.edges.size() * 99 / 100);
  Partition loose_plain = partition_polygons(loose, loose_edges, params(30));
  Partition loose_seams = partition_polygons(loose, loose_edges, params(30, true));
  std::cout << "fireplace room, alpha 30: " << plain.maps << " maps, " << seams.maps
            << " with --seams; unwelded and noisy: " << loose_plain.maps << ", " << loose_seams.maps
            << " with --seams (" << loose_seams.seam_edges << " seam edges)\n";
  EXPECT_GT(loose_plain.maps, 20000u);
  EXPECT_NEAR(double(loose_seams.maps), double(seams.maps), 5);
}

// ---- pmlab partition ----

TEST(PartitionCli, JsonOnCornell) {
  RunResult r =
      run_pmlab({"partition", "--scene", "cornell", "--alpha", "180", "--json", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["command"], "partition");
  EXPECT_EQ(j["threads"], 1);
  for (const char* t : {"load", "partition", "total"}) EXPECT_TRUE(j["time_s"][t].is_number()) << t;
  EXPECT_EQ(j["scene"], "cornell");
  EXPECT_EQ(j["alpha"], 180.0);
  EXPECT_EQ(j["seams"], false);
  EXPECT_EQ(j["unoriented"], false);
  EXPECT_EQ(j["maps"], 4);
  EXPECT_EQ(j["polygons"], 16);
  EXPECT_EQ(j["largest_map_polygons"], 5);
  EXPECT_EQ(j["degenerate_polygons"], 0);
  EXPECT_EQ(j["connected_edges"], 24);
  EXPECT_EQ(j["seam_edges"], 0);
  EXPECT_EQ(j["inconsistent_edges"], 0);
  EXPECT_NE(r.err.find("maps"), std::string::npos);  // the summary, on stderr

  r = run_pmlab({"partition", "--scene", "cornell", "--json", "--seams", "--unoriented"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["alpha"], 30.0);  // the default
  EXPECT_EQ(j["maps"], 16);
  EXPECT_EQ(j["seams"], true);
  EXPECT_EQ(j["unoriented"], true);
  EXPECT_EQ(j["seam_overlaps"], 0);

  r = run_pmlab({"partition", "--scene", "room"});  // text on stdout
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("maps"), std::string::npos);
  EXPECT_NE(r.out.find("43"), std::string::npos);
}

TEST(PartitionCli, FacesFile) {
  const std::string dir = test::fresh_dir("partition_faces");
  const std::string out = dir + "/faces.csv";
  RunResult r = run_pmlab({"partition", "--scene", "cornell", "--alpha", "180", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string expect = "polygon,map\n";
  for (int p = 0; p < 16; ++p)
    expect += std::to_string(p) + "," +
              std::to_string(p < 5    ? 0
                             : p < 10 ? 1
                             : p < 15 ? 2
                                      : 3) +
              "\n";
  EXPECT_EQ(test::read_file(out), expect);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(PartitionCli, PhotonsPerMap) {
  RunResult r = run_pmlab({"partition", "--scene", "cornell", "--photons", "20000", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["photons_per_map"].size(), 16u);
  uint64_t sum = 0;
  for (const auto& n : j["photons_per_map"]) sum += n.get<uint64_t>();
  EXPECT_EQ(sum, j["stored"].get<uint64_t>());
  EXPECT_GE(sum, 20000u);
  EXPECT_TRUE(j["time_s"]["trace"].is_number());
  // The floor (map 0) is lit.
  EXPECT_GT(j["photons_per_map"][0].get<uint64_t>(), 0u);

  // A scene that cannot be traced fails, and leaves no faces file.
  const std::string dir = test::fresh_dir("partition_photons");
  const std::string out = dir + "/faces.csv";
  r = run_pmlab({"partition", "--scene", "cornell", "--albedo-scale", "3", "--photons", "1000",
                 "--out", out});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0);
  // Without --photons there is no photon figure.
  r = run_pmlab({"partition", "--scene", "cornell", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(nlohmann::json::parse(r.out).contains("photons_per_map"));
}

TEST(PartitionCli, WarnsAboutInconsistentWinding) {
  // Two quads sharing the edge 2-5, the second wound the other way.
  const std::string flip = test::write_file(
      "partition_flip/grid.obj",
      "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\nf 1 2 5 4\nf 2 5 6 3\n");
  RunResult r = run_pmlab({"partition", "--scene", flip, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["inconsistent_edges"], 1);
  EXPECT_EQ(j["maps"], 2);
  EXPECT_NE(r.err.find("--unoriented"), std::string::npos) << r.err;
  r = run_pmlab({"partition", "--scene", flip, "--json", "--unoriented"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["maps"], 1);
  EXPECT_EQ(r.err.find("--unoriented"), std::string::npos) << r.err;
}

TEST(PartitionCli, BadAlphaIsAUsageErrorWithNoFile) {
  const std::string dir = test::fresh_dir("partition_bad");
  const std::string out = dir + "/faces.csv";
  for (const char* alpha : {"-1", "181", "nan"}) {
    RunResult r = run_pmlab({"partition", "--scene", "cornell", "--alpha", alpha, "--out", out});
    EXPECT_EQ(r.signal, 0);
    EXPECT_EQ(r.exit_code, 2) << alpha << ": " << r.err;
    EXPECT_NE(r.err.find("--alpha"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  RunResult r = run_pmlab(
      {"partition", "--scene", "cornell", "--seams", "--seam-tolerance", "0", "--out", out});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--seam-tolerance"), std::string::npos) << r.err;
  r = run_pmlab({"partition", "--scene", dir + "/missing.obj", "--out", out});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0);
}

}  // namespace
}  // namespace pmlab
