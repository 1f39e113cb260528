// The built-in scenes: names and parameters, topology (closed where the
// construction says so), orientation, areas, emission, and the Cornell
// numbers against the published data file.
#include "scene/builtin_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <numeric>
#include <set>
#include <sstream>
#include <utility>

#include "base/error.h"
#include "scene/edge_table.h"
#include "scene/mesh.h"
#include "test_util.h"

namespace pmlab {
namespace {

std::string usage_error(const std::string& spec) {
  try {
    make_builtin(spec);
  } catch (const UsageError& e) {
    return e.what();
  }
  ADD_FAILURE() << spec << ": no UsageError";
  return "";
}

const std::string& group_of(const Mesh& mesh, uint32_t p) {
  return mesh.groups[mesh.polygons[p].group];
}

bool is_shell(const std::string& group) {
  static const std::set<std::string> shell = {
      "floor",    "ceiling", "back_wall", "front_wall", "left_wall", "right_wall", "green_wall",
      "red_wall", "x_min",   "x_max",     "y_min",      "y_max",     "z_min",      "z_max"};
  return shell.count(group) > 0;
}

// The bounding box of the welded vertices, in world coordinates.
std::pair<Vec3d, Vec3d> bounds(const Mesh& mesh) {
  Vec3d lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (uint32_t v = 0; v < mesh.positions.size(); ++v)
    lo = min(lo, mesh.world(v)), hi = max(hi, mesh.world(v));
  return {lo, hi};
}

Vec3d centroid(const Mesh& mesh, uint32_t p) {
  const Polygon& poly = mesh.polygons[p];
  Vec3d sum;
  for (uint32_t k = 0; k < poly.count; ++k) sum += mesh.world(mesh.indices[poly.first + k]);
  return sum / double(poly.count);
}

// A soup of only the polygons of the chosen groups (all positions kept).
PolygonSoup subset(const PolygonSoup& soup, const std::function<bool(const std::string&)>& keep) {
  PolygonSoup out;
  out.positions = soup.positions;
  out.materials = soup.materials;
  out.groups = soup.groups;
  for (size_t p = 0; p < soup.polygon_count(); ++p) {
    if (!keep(soup.groups[soup.group[p]])) continue;
    std::vector<uint32_t> ids(soup.indices.begin() + soup.offsets[p],
                              soup.indices.begin() + soup.offsets[p + 1]);
    out.add_polygon(ids, soup.material[p], soup.group[p]);
  }
  return out;
}

// Per polygon, the centre of the vertices of its connected piece (polygons
// joined through shared welded vertices): a block's or a leg's own centre.
std::vector<Vec3d> piece_centres(const Mesh& mesh) {
  std::vector<uint32_t> parent(mesh.positions.size());
  std::iota(parent.begin(), parent.end(), 0u);
  std::function<uint32_t(uint32_t)> root = [&](uint32_t v) {
    return parent[v] == v ? v : parent[v] = root(parent[v]);
  };
  for (const Polygon& poly : mesh.polygons)
    for (uint32_t k = 1; k < poly.count; ++k)
      parent[root(mesh.indices[poly.first + k])] = root(mesh.indices[poly.first]);
  std::vector<Vec3d> sum(mesh.positions.size());
  std::vector<double> count(mesh.positions.size());
  std::vector<bool> used(mesh.positions.size());
  for (const Polygon& poly : mesh.polygons)
    for (uint32_t k = 0; k < poly.count; ++k) used[mesh.indices[poly.first + k]] = true;
  for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
    if (!used[v]) continue;
    sum[root(v)] += mesh.world(v);
    count[root(v)] += 1;
  }
  std::vector<Vec3d> centres;
  for (const Polygon& poly : mesh.polygons) {
    uint32_t r = root(mesh.indices[poly.first]);
    centres.push_back(sum[r] / count[r]);
  }
  return centres;
}

struct Topology {
  std::string spec;
  size_t polygons, boundary, manifold;
};

// Expected counts from the construction (see the comment in builtin_scenes.cpp):
// cornell: the shell's 8 shared edges, 8 per bottomless block; boundary: the
//   front opening 4, the light 4, the block bottoms 4 + 4.
// room: the closed shell with the light in its ceiling's hole 12 + 4, 8 per
//   bottomless box (3), the closed table top 12, 4 per leg (4); boundary: 4
//   per box bottom, 8 per open-ended leg.
// furnace: a closed cube.
const Topology kTopology[] = {
    {"cornell", 16, 16, 24},
    {"room", 44, 3 * 4 + 4 * 8, 16 + 3 * 8 + 12 + 4 * 4},
    {"furnace", 6, 0, 12},
};

TEST(BuiltinScenes, Names) {
  EXPECT_EQ(builtin_names(), (std::vector<std::string>{"cornell", "room", "furnace", "terrain"}));
  EXPECT_TRUE(is_builtin("terrain:n=16,rough=0.5,seed=2"));
  EXPECT_TRUE(is_builtin("cornell"));
  EXPECT_TRUE(is_builtin("room:le=2"));
  EXPECT_TRUE(is_builtin("furnace:le=1,rho=0.5"));
  EXPECT_FALSE(is_builtin("cornell.obj"));
  EXPECT_FALSE(is_builtin("rooms"));
  EXPECT_FALSE(is_builtin(""));
}

TEST(BuiltinScenes, UnknownNameListsTheNames) {
  std::string message = usage_error("sponza:le=1");
  EXPECT_NE(message.find("sponza"), std::string::npos) << message;
  for (const std::string& name : builtin_names())
    EXPECT_NE(message.find(name), std::string::npos) << message;
}

TEST(BuiltinScenes, BadParametersAreUsageErrors) {
  EXPECT_NE(usage_error("furnace:rho=1").find("rho"), std::string::npos);
  EXPECT_NE(usage_error("furnace:rho=1.5").find("rho"), std::string::npos);
  EXPECT_NE(usage_error("furnace:rho=-0.1").find("rho"), std::string::npos);
  EXPECT_NE(usage_error("furnace:le=-1").find("le"), std::string::npos);
  EXPECT_NE(usage_error("furnace:bogus=1").find("bogus"), std::string::npos);
  EXPECT_NE(usage_error("furnace:le=abc").find("le"), std::string::npos);
  EXPECT_NE(usage_error("furnace:le=inf").find("le"), std::string::npos);
  EXPECT_NE(usage_error("cornell:x=1").find("'x'"), std::string::npos);
  EXPECT_NE(usage_error("cornell:le=-2").find("le"), std::string::npos);
  EXPECT_NE(usage_error("room:rho=0.5").find("rho"), std::string::npos);
  EXPECT_NO_THROW(make_builtin("furnace:rho=0"));
  EXPECT_NO_THROW(make_builtin("furnace:le=0,rho=0.999"));
  EXPECT_NO_THROW(make_builtin("cornell:le=0"));
}

TEST(BuiltinScenes, PolygonOrderAsDocumented) {
  auto groups = [](const std::string& spec) {
    PolygonSoup soup = make_builtin(spec).soup;
    std::vector<std::string> out;
    for (uint32_t g : soup.group) out.push_back(soup.groups[g]);
    return out;
  };
  auto repeat = [](std::vector<std::string> v, const std::string& s, int n) {
    v.insert(v.end(), n, s);
    return v;
  };
  std::vector<std::string> cornell = {"floor", "ceiling", "back_wall", "green_wall", "red_wall"};
  cornell = repeat(repeat(repeat(cornell, "short_block", 5), "tall_block", 5), "light", 1);
  EXPECT_EQ(groups("cornell"), cornell);

  std::vector<std::string> room = {"floor",      "ceiling",   "back_wall",
                                   "front_wall", "left_wall", "right_wall"};
  room = repeat(repeat(repeat(room, "crate", 5), "cabinet", 5), "stool", 5);
  room = repeat(repeat(repeat(room, "table_top", 6), "table_leg", 16), "light", 1);
  EXPECT_EQ(groups("room"), room);

  EXPECT_EQ(groups("furnace"),
            (std::vector<std::string>{"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"}));
}

TEST(BuiltinScenes, PolygonsAreQuadsButTheHoledCeiling) {
  for (const Topology& t : kTopology) {
    Mesh mesh = build_mesh(make_builtin(t.spec).soup);
    ASSERT_EQ(mesh.polygon_count(), t.polygons) << t.spec;
    for (uint32_t p = 0; p < mesh.polygon_count(); ++p) {
      bool holed = t.spec == "room" && group_of(mesh, p) == "ceiling";
      EXPECT_EQ(mesh.polygons[p].count, holed ? 10u : 4u) << t.spec << " polygon " << p;
    }
  }
}

TEST(BuiltinScenes, Topology) {
  for (const Topology& t : kTopology) {
    SCOPED_TRACE(t.spec);
    Mesh mesh = build_mesh(make_builtin(t.spec).soup);
    for (uint32_t p = 0; p < mesh.polygon_count(); ++p)
      EXPECT_FALSE(mesh.degenerate[p]) << "polygon " << p;
    EdgeTable edges = build_edge_table(mesh);
    EXPECT_EQ(edges.nonmanifold, 0u);
    EXPECT_EQ(edges.inconsistent, 0u);
    EXPECT_EQ(edges.boundary, t.boundary);
    EXPECT_EQ(edges.manifold, t.manifold);
  }
}

TEST(BuiltinScenes, RoomShellWithLightIsClosed) {
  PolygonSoup soup = make_builtin("room").soup;
  auto shell = [](const std::string& g) { return is_shell(g); };
  auto shell_and_light = [](const std::string& g) { return is_shell(g) || g == "light"; };

  EdgeTable closed = build_edge_table(build_mesh(subset(soup, shell_and_light)));
  EXPECT_EQ(closed.boundary, 0u);
  EXPECT_EQ(closed.manifold, 16u);  // a box's 12 and the hole's 4
  EXPECT_EQ(closed.inconsistent, 0u);

  // Without the light, the hole's rim is open and the bridge is not an edge.
  EdgeTable open = build_edge_table(build_mesh(subset(soup, shell)));
  EXPECT_EQ(open.boundary, 4u);
  EXPECT_EQ(open.manifold, 12u);
}

TEST(BuiltinScenes, CornellShellIsOpenOnlyAtTheFront) {
  PolygonSoup soup = make_builtin("cornell").soup;
  EdgeTable shell = build_edge_table(build_mesh(subset(soup, is_shell)));
  EXPECT_EQ(shell.boundary, 4u);
  EXPECT_EQ(shell.manifold, 8u);
  EXPECT_EQ(shell.inconsistent, 0u);
}

TEST(BuiltinScenes, NormalsFaceTheLight) {
  for (const Topology& t : kTopology) {
    SCOPED_TRACE(t.spec);
    Mesh mesh = build_mesh(make_builtin(t.spec).soup);
    auto [lo, hi] = bounds(mesh);
    Vec3d centre = (lo + hi) * 0.5;
    std::vector<Vec3d> pieces = piece_centres(mesh);
    for (uint32_t p = 0; p < mesh.polygon_count(); ++p) {
      const std::string& g = group_of(mesh, p);
      const Vec3d& n = mesh.normals[p];
      EXPECT_NEAR(length(n), 1.0, 1e-9) << "polygon " << p;
      if (is_shell(g))
        EXPECT_GT(dot(n, normalize(centre - centroid(mesh, p))), 0.1) << g << " polygon " << p;
      else if (g == "light")
        EXPECT_LT(n.y, -0.999999) << "polygon " << p;
      else
        EXPECT_GT(dot(n, normalize(centroid(mesh, p) - pieces[p])), 0.1) << g << " polygon " << p;
    }
  }
}

TEST(BuiltinScenes, Areas) {
  Mesh furnace = build_mesh(make_builtin("furnace").soup);
  double total = 0;
  for (double a : furnace.areas) total += a;
  EXPECT_NEAR(total, 6.0, 1e-12);

  // The floor from the shoelace formula over its published (x, z) corners.
  const double fx[4] = {552.8, 0, 0, 549.6}, fz[4] = {0, 0, 559.2, 559.2};
  double twice = 0;
  for (int i = 0; i < 4; ++i) twice += fx[i] * fz[(i + 1) % 4] - fx[(i + 1) % 4] * fz[i];
  Mesh cornell = build_mesh(make_builtin("cornell").soup);
  EXPECT_NEAR(cornell.areas[0], std::fabs(twice) / 2, 1e-6);
  EXPECT_NEAR(cornell.areas[15], 130.0 * 105.0, 1e-6);  // the light

  Mesh room = build_mesh(make_builtin("room").soup);
  EXPECT_NEAR(room.areas[1], 6.0 * 5.0 - 1.0 * 1.0, 1e-9);  // the ceiling: outer minus hole
  EXPECT_NEAR(room.areas[43], 1.0, 1e-9);                   // the light that fills it
  EXPECT_NEAR(room.areas[0], 30.0, 1e-9);
}

// The triangles' areas, projected on the polygon's normal (so a flipped
// triangle counts negative), sum to the polygon's area.
TEST(BuiltinScenes, TrianglesCoverTheirPolygons) {
  for (const Topology& t : kTopology) {
    SCOPED_TRACE(t.spec);
    Mesh mesh = build_mesh(make_builtin(t.spec).soup);
    ASSERT_EQ(mesh.triangles.size(), mesh.triangle_polygon.size());
    std::vector<double> sum(mesh.polygon_count());
    std::vector<size_t> count(mesh.polygon_count());
    for (size_t i = 0; i < mesh.triangles.size(); ++i) {
      uint32_t p = mesh.triangle_polygon[i];
      const auto& tri = mesh.triangles[i];
      Vec3d a = mesh.world(tri[0]), b = mesh.world(tri[1]), c = mesh.world(tri[2]);
      double area = 0.5 * dot(cross(b - a, c - a), mesh.normals[p]);
      EXPECT_GT(area, 0) << "triangle " << i << " of polygon " << p;
      sum[p] += area;
      ++count[p];
    }
    for (uint32_t p = 0; p < mesh.polygon_count(); ++p) {
      EXPECT_EQ(count[p], mesh.polygons[p].count - 2) << "polygon " << p;
      EXPECT_NEAR(sum[p], mesh.areas[p], 1e-5 * mesh.areas[p]) << "polygon " << p;
    }
  }
}

TEST(BuiltinScenes, Emission) {
  Mesh furnace = build_mesh(make_builtin("furnace:le=2.5,rho=0.3").soup);
  for (uint32_t p = 0; p < furnace.polygon_count(); ++p) {
    EXPECT_EQ(furnace.material_of(p).emission, Rgb(2.5f));
    EXPECT_EQ(furnace.material_of(p).albedo, Rgb(0.3f));
  }
  Mesh furnace_default = build_mesh(make_builtin("furnace").soup);
  EXPECT_EQ(furnace_default.material_of(0).emission, Rgb(1.0f));
  EXPECT_EQ(furnace_default.material_of(0).albedo, Rgb(0.5f));

  struct Case {
    std::string spec;
    uint32_t light;
    Rgb emission;
  };
  const Case cases[] = {{"cornell", 15, Rgb(17, 12, 4)},
                        {"cornell:le=0.5", 15, Rgb(8.5f, 6, 2)},
                        {"room", 43, Rgb(10)},
                        {"room:le=2", 43, Rgb(20)}};
  for (const Case& c : cases) {
    Mesh mesh = build_mesh(make_builtin(c.spec).soup);
    std::vector<uint32_t> emitting;
    for (uint32_t p = 0; p < mesh.polygon_count(); ++p)
      if (!mesh.material_of(p).emission.is_black()) emitting.push_back(p);
    EXPECT_EQ(emitting, std::vector<uint32_t>{c.light}) << c.spec;
    EXPECT_EQ(mesh.material_of(c.light).emission, c.emission) << c.spec;
    for (uint32_t p = 0; p < mesh.polygon_count(); ++p) {
      const Rgb& a = mesh.material_of(p).albedo;
      EXPECT_TRUE(a.min_component() >= 0 && a.max_component() < 1) << c.spec << " polygon " << p;
    }
  }
}

// terrain: 2 n^2 triangles facing up, a heightfield sharing its grid
// vertices (3 n^2 - 2 n manifold edges, 4 n on its rim), in a box whose 4
// walls and ceiling share their 8 edges (the walls' 4 bottom edges and the
// light's 4 are boundary).
TEST(BuiltinScenes, TerrainIsAHeightfieldInAClosedBox) {
  for (long n : {1, 8, 32}) {
    const std::string spec = "terrain:n=" + std::to_string(n) + ",seed=3";
    SCOPED_TRACE(spec);
    BuiltinScene scene = make_builtin(spec);
    Mesh mesh = build_mesh(scene.soup);
    const uint32_t tris = uint32_t(2 * n * n);
    ASSERT_EQ(mesh.polygon_count(), tris + 6);
    std::vector<std::string> tail;
    for (uint32_t p = tris; p < tris + 6; ++p) tail.push_back(group_of(mesh, p));
    EXPECT_EQ(tail, (std::vector<std::string>{"wall_x_min", "wall_x_max", "wall_z_min",
                                              "wall_z_max", "ceiling", "light"}));
    double area = 0;
    for (uint32_t p = 0; p < tris; ++p) {
      EXPECT_EQ(mesh.polygons[p].count, 3u) << "polygon " << p;
      EXPECT_FALSE(mesh.degenerate[p]) << "polygon " << p;
      EXPECT_GT(mesh.normals[p].y, 0) << "polygon " << p;
      area += mesh.areas[p] * mesh.normals[p].y;  // projected on the ground plane
    }
    EXPECT_NEAR(area, 100.0, 1e-6);
    EdgeTable edges = build_edge_table(mesh);
    EXPECT_EQ(edges.nonmanifold, 0u);
    EXPECT_EQ(edges.inconsistent, 0u);
    EXPECT_EQ(edges.boundary, size_t(4 * n + 8));
    EXPECT_EQ(edges.manifold, size_t(3 * n * n - 2 * n + 8));
    // The walls and ceiling face in, the light down, with the camera inside.
    auto [lo, hi] = bounds(mesh);
    Vec3d centre = (lo + hi) * 0.5;
    for (uint32_t p = tris; p < tris + 5; ++p)
      EXPECT_GT(dot(mesh.normals[p], normalize(centre - centroid(mesh, p))), 0.1) << p;
    EXPECT_LT(mesh.normals[tris + 5].y, -0.999999);
    EXPECT_EQ(mesh.material_of(tris + 5).emission, Rgb(10));
    for (int i = 0; i < 3; ++i) {
      EXPECT_GT(scene.camera.eye[i], lo[i]);
      EXPECT_LT(scene.camera.eye[i], hi[i]);
    }
  }
  // The same spec gives the same terrain, another seed another one.
  auto heights = [](const std::string& spec) {
    std::vector<double> y;
    for (const Vec3d& p : make_builtin(spec).soup.positions) y.push_back(p.y);
    return y;
  };
  EXPECT_EQ(heights("terrain:n=16,seed=4"), heights("terrain:n=16,seed=4"));
  EXPECT_NE(heights("terrain:n=16,seed=4"), heights("terrain:n=16,seed=5"));
  // Rougher is steeper: the mean slope of the finest triangles grows with rough.
  auto mean_tilt = [](const std::string& spec) {
    Mesh mesh = build_mesh(make_builtin(spec).soup);
    double sum = 0;
    for (uint32_t p = 0; p < 2 * 64 * 64; ++p) sum += std::acos(mesh.normals[p].y);
    return sum / (2 * 64 * 64);
  };
  EXPECT_LT(mean_tilt("terrain:n=64,rough=0.4"), mean_tilt("terrain:n=64,rough=0.7"));
  EXPECT_EQ(make_builtin("terrain:le=2").soup.materials.back().emission, Rgb(20));

  EXPECT_NE(usage_error("terrain:n=48").find("power of 2"), std::string::npos);
  EXPECT_NE(usage_error("terrain:n=0").find("n must"), std::string::npos);
  EXPECT_NE(usage_error("terrain:n=2048").find("n must"), std::string::npos);
  EXPECT_NE(usage_error("terrain:rough=0").find("rough"), std::string::npos);
  EXPECT_NE(usage_error("terrain:rough=1.5").find("rough"), std::string::npos);
  EXPECT_NE(usage_error("terrain:seed=-1").find("seed"), std::string::npos);
  EXPECT_NE(usage_error("terrain:le=-1").find("le"), std::string::npos);
  EXPECT_NE(usage_error("terrain:alpha=1").find("alpha"), std::string::npos);
}

TEST(BuiltinScenes, CamerasLookIntoTheScene) {
  BuiltinScene cornell = make_builtin("cornell");
  EXPECT_EQ(cornell.camera.eye, Vec3d(278, 273, -800));
  EXPECT_EQ(cornell.camera.look, Vec3d(278, 273, 0));
  EXPECT_NEAR(cornell.camera.fov_deg, 39.3, 0.05);
  for (const std::string spec : {"room", "furnace"}) {
    BuiltinScene scene = make_builtin(spec);
    Mesh mesh = build_mesh(scene.soup);
    auto [lo, hi] = bounds(mesh);
    for (int i = 0; i < 3; ++i) {
      EXPECT_GT(scene.camera.eye[i], lo[i]) << spec;
      EXPECT_LT(scene.camera.eye[i], hi[i]) << spec;
    }
  }
}

// Every vertex of the built-in Cornell box is a vertex of the published data
// (tinyobjloader's copy, which has the light 0.8 mm below the ceiling too).
TEST(BuiltinScenes, CornellMatchesPublishedData) {
  PMLAB_REQUIRE_SHARED(dir);
  std::ifstream in(dir + "/scenes/cornell-box-measured/cornell_box.obj");
  ASSERT_TRUE(in) << dir;
  std::vector<Vec3d> published;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    Vec3d v;
    if (s >> tag && tag == "v" && s >> v.x >> v.y >> v.z) published.push_back(v);
  }
  ASSERT_EQ(published.size(), 76u);
  PolygonSoup soup = make_builtin("cornell").soup;
  for (size_t p = 0; p < soup.polygon_count(); ++p) {
    for (uint32_t k = soup.offsets[p]; k < soup.offsets[p + 1]; ++k) {
      const Vec3d& v = soup.positions[soup.indices[k]];
      bool found = false;
      for (const Vec3d& q : published) found = found || length(v - q) < 1e-3;
      EXPECT_TRUE(found) << soup.groups[soup.group[p]] << " vertex (" << v.x << ", " << v.y << ", "
                         << v.z << ")";
    }
  }
}

}  // namespace
}  // namespace pmlab
