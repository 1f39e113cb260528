// Welding, Newell normals, degenerate polygons and the edge table on meshes
// made by hand.
#include <gtest/gtest.h>

#include "scene/edge_table.h"
#include "scene/mesh.h"
#include "scene/weld.h"

namespace pmlab {
namespace {

// A unit cube of 6 quads, outward normals; with `split`, every face has its
// own 4 vertices (as an unindexed export would write them).
PolygonSoup cube(bool split) {
  const Vec3d corner[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                           {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const uint32_t faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                {2, 3, 7, 6}, {0, 4, 7, 3}, {1, 2, 6, 5}};
  PolygonSoup soup;
  uint32_t m = soup.material_id("white"), g = soup.group_id("cube");
  if (!split)
    for (const Vec3d& c : corner) soup.add_vertex(c);
  for (const auto& f : faces) {
    std::vector<uint32_t> ids;
    for (uint32_t v : f) ids.push_back(split ? soup.add_vertex(corner[v]) : v);
    soup.add_polygon(ids, m, g);
  }
  return soup;
}

TEST(Weld, MergesWithinToleranceOnly) {
  std::vector<Vec3d> p = {{0, 0, 0}, {1e-7, 0, 0}, {1, 1, 1}, {1, 1, 1 + 2e-6}, {-0.0, 0, 0}};
  uint32_t count = 0;
  std::vector<uint32_t> id = weld(p, 1e-6, &count);
  EXPECT_EQ(count, 3u);
  EXPECT_EQ(id, (std::vector<uint32_t>{0, 0, 1, 2, 0}));
  id = weld(p, 0, &count);  // exact only; -0 equals +0
  EXPECT_EQ(count, 4u);
  EXPECT_EQ(id, (std::vector<uint32_t>{0, 1, 2, 3, 0}));
}

TEST(Weld, MatchesAcrossGridCells) {
  // Two points either side of a cell boundary, closer than the tolerance.
  std::vector<Vec3d> p = {{0.999999, 0, 0}, {1.0000001, 0, 0}};
  std::vector<uint32_t> id = weld(p, 1e-5);
  EXPECT_EQ(id[0], id[1]);
}

TEST(Mesh, CubeIsClosedAndConsistent) {
  for (bool split : {false, true}) {
    Mesh mesh = build_mesh(cube(split));
    EXPECT_EQ(mesh.input_vertices, split ? 24u : 8u);
    EXPECT_EQ(mesh.positions.size(), 8u);
    EdgeTable t = build_edge_table(mesh);
    EXPECT_EQ(t.edges.size(), 12u);
    EXPECT_EQ(t.manifold, 12u);
    EXPECT_EQ(t.boundary, 0u);
    EXPECT_EQ(t.nonmanifold, 0u);
    EXPECT_EQ(t.inconsistent, 0u);
    EXPECT_EQ(mesh.triangles.size(), 12u);
    for (size_t p = 0; p < 6; ++p) {
      EXPECT_NEAR(mesh.areas[p], 1.0, 1e-12);
      EXPECT_NEAR(length(mesh.normals[p]), 1.0, 1e-12);
      // Outward: away from the cube's centre (the mesh is recentred on it).
      const Polygon& poly = mesh.polygons[p];
      Vec3d c;
      for (uint32_t k = 0; k < poly.count; ++k)
        c += Vec3d(mesh.positions[mesh.indices[poly.first + k]]);
      EXPECT_GT(dot(mesh.normals[p], c), 0);
    }
  }
}

TEST(Mesh, RecentresOnBoundingBox) {
  PolygonSoup soup = cube(false);
  for (Vec3d& p : soup.positions) p += Vec3d(14678, 0, 9605);
  Mesh mesh = build_mesh(soup);
  EXPECT_EQ(mesh.offset, Vec3d(14678.5, 0.5, 9605.5));
  EXPECT_EQ(mesh.positions[0], Vec3f(-0.5f, -0.5f, -0.5f));
  EXPECT_EQ(mesh.bbox_min, Vec3d(14678, 0, 9605));
  EXPECT_EQ(mesh.world(6), Vec3d(14679, 1, 9606));
}

TEST(Mesh, WeldToleranceIsRelativeToDiagonal) {
  PolygonSoup soup = cube(true);
  soup.positions[4] += Vec3d(1e-4, 0, 0);  // a second copy of a corner, slightly off
  MeshOptions tight;
  tight.weld = 1e-6;
  EXPECT_EQ(build_mesh(soup, tight).positions.size(), 9u);
  MeshOptions loose;
  loose.weld = 1e-3;  // diagonal sqrt(3): 1.7e-3 > 1e-4
  EXPECT_EQ(build_mesh(soup, loose).positions.size(), 8u);
}

TEST(EdgeTable, InconsistentWindingIsCounted) {
  PolygonSoup soup = cube(false);
  // Flip the first face: its 4 edges are now walked the same way as by the neighbours.
  std::reverse(soup.indices.begin(), soup.indices.begin() + 4);
  EdgeTable t = build_edge_table(build_mesh(soup));
  EXPECT_EQ(t.manifold, 12u);
  EXPECT_EQ(t.inconsistent, 4u);
}

TEST(EdgeTable, NonManifoldFanAndBoundary) {
  // Three quads sharing the edge (0,0,0)-(0,0,1), like pages of a book.
  PolygonSoup soup;
  uint32_t m = soup.material_id("m"), g = soup.group_id("g");
  uint32_t a = soup.add_vertex({0, 0, 0}), b = soup.add_vertex({0, 0, 1});
  for (double angle : {0.0, 2.0, 4.0}) {
    Vec3d d(std::cos(angle), std::sin(angle), 0);
    uint32_t c = soup.add_vertex(d + Vec3d(0, 0, 1)), e = soup.add_vertex(d);
    soup.add_polygon({a, b, c, e}, m, g);
  }
  EdgeTable t = build_edge_table(build_mesh(soup));
  EXPECT_EQ(t.nonmanifold, 1u);
  EXPECT_EQ(t.boundary, 9u);
  EXPECT_EQ(t.manifold, 0u);
  const Edge& shared =
      *std::find_if(t.edges.begin(), t.edges.end(), [](const Edge& e) { return e.count == 3; });
  EXPECT_EQ(shared.v0, 0u);
  EXPECT_EQ(shared.v1, 1u);
}

TEST(EdgeTable, BridgeEdgeOfHoledPolygonIsInterior) {
  // A square with a square hole, joined by the bridge (2,0)-(1,1) walked twice.
  PolygonSoup soup;
  for (Vec3d p : {Vec3d(0, 0, 0), Vec3d(4, 0, 0), Vec3d(4, 4, 0), Vec3d(0, 4, 0), Vec3d(1, 1, 0),
                  Vec3d(1, 3, 0), Vec3d(3, 3, 0), Vec3d(3, 1, 0)})
    soup.add_vertex(p);
  soup.add_polygon({0, 1, 2, 3, 0, 4, 5, 6, 7, 4}, soup.material_id("m"), soup.group_id("g"));
  Mesh mesh = build_mesh(soup);
  EXPECT_NEAR(mesh.areas[0], 16 - 4, 1e-12);
  EXPECT_NEAR(mesh.normals[0].z, 1, 1e-12);
  EdgeTable t = build_edge_table(mesh);
  EXPECT_EQ(t.boundary, 8u);  // outer 4 + hole 4, no bridge
  EXPECT_EQ(t.edges.size(), 8u);
  double sum = 0;
  for (const auto& tri : mesh.triangles)
    sum += 0.5 * length(cross(Vec3d(mesh.positions[tri[1]] - mesh.positions[tri[0]]),
                              Vec3d(mesh.positions[tri[2]] - mesh.positions[tri[0]])));
  EXPECT_NEAR(sum, 12, 1e-9);
}

TEST(Mesh, NewellNormalOfNonPlanarQuad) {
  // A twisted quad: Newell gives the normal of the best projection, exactly
  // computable here: the quad (0,0,0) (1,0,0) (1,1,h) (0,1,0).
  PolygonSoup soup;
  const double h = 0.5;
  for (Vec3d p : {Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(1, 1, h), Vec3d(0, 1, 0)})
    soup.add_vertex(p);
  soup.add_polygon({0, 1, 2, 3}, soup.material_id("m"), soup.group_id("g"));
  Mesh mesh = build_mesh(soup);
  // Twice the area vector: sum over edges of (y_i - y_j)(z_i + z_j), ... by hand.
  const Vec3d n2(-h, -h, 2);
  EXPECT_NEAR(mesh.normals[0].x, n2.x / length(n2), 1e-12);
  EXPECT_NEAR(mesh.normals[0].y, n2.y / length(n2), 1e-12);
  EXPECT_NEAR(mesh.normals[0].z, n2.z / length(n2), 1e-12);
  EXPECT_NEAR(mesh.areas[0], 0.5 * length(n2), 1e-12);
  EXPECT_EQ(mesh.triangles.size(), 2u);
}

TEST(Mesh, CollapsedAndZeroAreaPolygonsAreDegenerate) {
  PolygonSoup soup = cube(false);
  uint32_t m = soup.material[0], g = soup.group[0];
  uint32_t near0 = soup.add_vertex({1e-9, 0, 0});                // welds onto vertex 0
  soup.add_polygon({0, near0, 1}, m, g);                         // collapses to 2 vertices
  soup.add_polygon({0, 1, soup.add_vertex({0.5, 0, 0})}, m, g);  // collinear: zero area
  Mesh mesh = build_mesh(soup);
  EXPECT_EQ(mesh.polygon_count(), 8u);
  EXPECT_TRUE(mesh.degenerate[6]);
  EXPECT_EQ(mesh.polygons[6].count, 2u);
  EXPECT_TRUE(mesh.degenerate[7]);
  EXPECT_EQ(mesh.normals[7], Vec3d());
  EXPECT_EQ(mesh.triangles.size(), 12u);  // kept out of the ray tracer
  for (uint32_t p : mesh.triangle_polygon) EXPECT_LT(p, 6u);
  EdgeTable t = build_edge_table(mesh);  // and out of the edge table
  EXPECT_EQ(t.manifold, 12u);
  EXPECT_EQ(t.nonmanifold, 0u);
  EXPECT_EQ(t.boundary, 0u);
}

}  // namespace
}  // namespace pmlab
