// Surface query files: world to mesh frame, unit normals, face -1 found by
// its short ray, extra columns kept as written, and every bad row named by
// file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "base/error.h"
#include "photon/surface_queries.h"
#include "scene/embree_scene.h"
#include "scene/mesh.h"
#include "scene/polygon_soup.h"
#include "scene/scene.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::write_file;

// A unit square far from the origin (so the mesh's offset matters) at
// z = 10, x and y in [100, 101], facing +z; a second square beside it at
// x in [102, 103]; and a degenerate (collinear) triangle.
struct Squares {
  Mesh mesh;
  std::unique_ptr<EmbreeScene> embree;
  Squares() {
    PolygonSoup s;
    uint32_t m = s.material_id("white");
    uint32_t g = s.group_id("squares");
    for (double x0 : {100.0, 102.0}) {
      uint32_t a = s.add_vertex({x0, 100, 10}), b = s.add_vertex({x0 + 1, 100, 10});
      uint32_t c = s.add_vertex({x0 + 1, 101, 10}), d = s.add_vertex({x0, 101, 10});
      s.add_polygon({a, b, c, d}, m, g);
    }
    uint32_t a = s.add_vertex({100, 100.5, 11}), b = s.add_vertex({101, 100.5, 11});
    uint32_t c = s.add_vertex({102, 100.5, 11});
    s.add_polygon({a, b, c}, m, g);
    mesh = build_mesh(s);
    embree = std::make_unique<EmbreeScene>(mesh);
  }
};

// The message of the InputError that reading `text` throws, or "no error".
std::string query_error(const Squares& sq, const std::string& name, const std::string& text) {
  const std::string path = write_file("surface-queries/" + name, text);
  try {
    read_surface_queries(path, sq.mesh, *sq.embree);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

const char* kHeader = "x,y,z,nx,ny,nz,face\n";

TEST(SurfaceQueries, ReadsRowsIntoTheMeshFrameAndKeepsExtraColumns) {
  Squares sq;
  ASSERT_TRUE(sq.mesh.degenerate[2]);
  const std::string path = write_file("surface-queries/good.csv",
                                      "region,x,y,z,nx,ny,nz,face\n"
                                      "\"left, middle\",100.5,100.5,10,0,0,2,0\n"
                                      "right,102.25,100.75,10,0,0,1,-1\n"
                                      "edge,101,100.5,10,0,0,-1,0\n");
  SurfaceQueryFile f = read_surface_queries(path, sq.mesh, *sq.embree);
  EXPECT_EQ(f.columns,
            (std::vector<std::string>{"region", "x", "y", "z", "nx", "ny", "nz", "face"}));
  EXPECT_EQ(f.face_column, 7u);
  ASSERT_EQ(f.queries.size(), 3u);
  ASSERT_EQ(f.rows.size(), 3u);
  // Fields as written, the face of -1 resolved to the polygon the ray found.
  EXPECT_EQ(f.rows[0],
            (std::vector<std::string>{"left, middle", "100.5", "100.5", "10", "0", "0", "2", "0"}));
  EXPECT_EQ(f.rows[1][7], "1");
  EXPECT_EQ(f.queries[1].polygon, 1u);
  EXPECT_EQ(f.queries[2].polygon, 0u);
  // Positions in the mesh's frame: world minus offset; normals unit.
  const Vec3d world[3] = {{100.5, 100.5, 10}, {102.25, 100.75, 10}, {101, 100.5, 10}};
  for (int i = 0; i < 3; ++i) {
    Vec3d p = Vec3d(f.queries[i].position) + sq.mesh.offset;
    EXPECT_NEAR(length(p - world[i]), 0, 1e-5) << i;
  }
  EXPECT_GT(length(sq.mesh.offset), 100);  // the frame is not the world's
  EXPECT_EQ(f.queries[0].normal, Vec3f(0, 0, 1));
  EXPECT_EQ(f.queries[2].normal, Vec3f(0, 0, -1));  // the back side, as given
}

TEST(SurfaceQueries, DistanceToPolygon) {
  Squares sq;
  auto at = [&](double x, double y, double z) { return Vec3d(x, y, z) - sq.mesh.offset; };
  EXPECT_NEAR(distance_to_polygon(sq.mesh, 0, at(100.5, 100.5, 10)), 0, 1e-5);
  EXPECT_NEAR(distance_to_polygon(sq.mesh, 0, at(100.2, 100.7, 10.25)), 0.25, 1e-5);
  // Beside the square: the distance to its nearest edge, then to a corner.
  EXPECT_NEAR(distance_to_polygon(sq.mesh, 0, at(101.3, 100.5, 10.4)), 0.5, 1e-5);
  EXPECT_NEAR(distance_to_polygon(sq.mesh, 0, at(101.3, 101.4, 10)), 0.5, 1e-5);
  EXPECT_NEAR(distance_to_polygon(sq.mesh, 1, at(100.5, 100.5, 10)), 1.5, 1e-5);
  // A degenerate polygon has no triangles: nothing is near it.
  EXPECT_TRUE(std::isinf(distance_to_polygon(sq.mesh, 2, at(101, 100.5, 11))));
}

TEST(SurfaceQueries, BadRowsNameFileAndLine) {
  Squares sq;
  const std::string ok = "100.5,100.5,10,0,0,1,0\n";
  auto expect = [&](const std::string& name, const std::string& text, const std::string& message) {
    std::string e = query_error(sq, name, text);
    EXPECT_NE(e.find(message), std::string::npos) << name << ": " << e;
    EXPECT_NE(e.find(name), std::string::npos) << name << ": " << e;
  };
  expect("missing.csv", "x,y,z,nx,ny,face\n100.5,100.5,10,0,0,0\n",
         "missing.csv:1: missing column 'nz'");
  expect("no-face.csv", "x,y,z,nx,ny,nz\n100.5,100.5,10,0,0,1\n", ":1: missing column 'face'");
  expect("number.csv", kHeader + ok + "100.5,abc,10,0,0,1,0\n",
         "number.csv:3: column 'y': not a number: 'abc'");
  expect("nan.csv", kHeader + ok + ok + "100.5,100.5,nan,0,0,1,0\n", "nan.csv:4: column 'z'");
  expect("zero-normal.csv", std::string(kHeader) + "100.5,100.5,10,0,0,0,0\n",
         "zero-normal.csv:2: the normal (nx, ny, nz) is zero");
  expect("face-range.csv", kHeader + ok + "100.5,100.5,10,0,0,1,3\n",
         "face-range.csv:3: face 3 is not a polygon of the scene (0..2");
  expect("face-negative.csv", std::string(kHeader) + "100.5,100.5,10,0,0,1,-2\n",
         "face-negative.csv:2: face -2 is not a polygon");
  expect("face-text.csv", std::string(kHeader) + "100.5,100.5,10,0,0,1,0.5\n",
         "face-text.csv:2: column 'face': not an integer");
  expect("degenerate.csv", std::string(kHeader) + "101,100.5,11,0,1,0,2\n",
         "degenerate.csv:2: face 2 is a degenerate polygon");
  // On the plane of square 0 but beside it, and above it.
  expect("far.csv", kHeader + ok + "101.5,100.5,10,0,0,1,0\n", "far.csv:3: the point lies 0.5");
  expect("above.csv", std::string(kHeader) + "100.5,100.5,10.01,0,0,1,0\n",
         "above.csv:2: the point lies 0.01");
  // Between the squares, and half a unit above square 1 (the short ray
  // stops before it).
  expect("empty-space.csv", std::string(kHeader) + "101.5,100.5,10,0,0,1,-1\n",
         "empty-space.csv:2: face -1: no polygon within");
  expect("above-ray.csv", std::string(kHeader) + "102.5,100.5,10.5,0,0,1,-1\n",
         "above-ray.csv:2: face -1: no polygon within");
  // Found by fuzz/reference_csv_fuzz: finite in float, but beyond the
  // +-1.844e18 Embree asserts on, and the process aborted.
  expect("far-away.csv", std::string(kHeader) + "100.5,100.5,4.3e18,0,0,1,-1\n",
         "far-away.csv:2: the position (x, y, z) lies beyond +-2.305e+17 of the scene's centre");
  expect("infinite-in-float.csv", std::string(kHeader) + "100.5,1e39,10,0,0,1,-1\n",
         "infinite-in-float.csv:2: the position (x, y, z) lies beyond");
  expect("no-rows.csv", kHeader, "no-rows.csv: no query rows");
  expect("short-row.csv", kHeader + ok + "1,2,3\n", "short-row.csv:3:");
  try {
    read_surface_queries(test::temp_dir() + "/no/such/queries.csv", sq.mesh, *sq.embree);
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/queries.csv: cannot open"), std::string::npos)
        << e.what();
  }
}

TEST(SurfaceQueries, ToleranceIsAFractionOfTheDiagonal) {
  Squares sq;
  const double tol = kQueryTolerance * length(sq.mesh.bbox_max - sq.mesh.bbox_min);
  auto row = [&](double dz) {
    return std::string(kHeader) + "100.5,100.5," + std::to_string(10 + dz) + ",0,0,1,0\n";
  };
  EXPECT_EQ(query_error(sq, "within.csv", row(0.5 * tol)), "no error");
  EXPECT_NE(query_error(sq, "beyond.csv", row(2 * tol)).find("beyond.csv:2: the point lies"),
            std::string::npos);
}

TEST(SurfaceQueries, BuiltinFaceIndicesFollowTheDocumentedOrder) {
  // cornell: 0 floor (y = 0), 1 ceiling, 3 green wall (x = 0); furnace: 2 y_min.
  Scene cornell = load_scene("cornell");
  EmbreeScene cornell_bvh(cornell.mesh);
  const std::string path = write_file("surface-queries/cornell.csv", std::string(kHeader) +
                                                                         "278,0,279,0,1,0,-1\n"
                                                                         "278,548.8,279,0,-1,0,-1\n"
                                                                         "0,274,279,1,0,0,-1\n");
  SurfaceQueryFile f = read_surface_queries(path, cornell.mesh, cornell_bvh);
  ASSERT_EQ(f.queries.size(), 3u);
  EXPECT_EQ(f.queries[0].polygon, 0u);
  EXPECT_EQ(f.queries[1].polygon, 1u);
  EXPECT_EQ(f.queries[2].polygon, 3u);

  Scene furnace = load_scene("furnace");
  EmbreeScene furnace_bvh(furnace.mesh);
  const std::string fpath =
      write_file("surface-queries/furnace.csv", std::string(kHeader) + "0.1,-0.5,0.2,0,1,0,-1\n");
  EXPECT_EQ(read_surface_queries(fpath, furnace.mesh, furnace_bvh).queries[0].polygon, 2u);
}

}  // namespace
}  // namespace pmlab
