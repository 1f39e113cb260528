// OBJ/MTL loading: the real scenes in ../shared load with the counts their
// README gives, and malformed files are refused with file and line.
#include <gtest/gtest.h>

#include <filesystem>

#include "base/error.h"
#include "scene/edge_table.h"
#include "scene/mesh.h"
#include "scene/obj_loader.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::write_file;

struct Counts {
  const char* path;  // under ../shared/scenes
  size_t vertices, faces;
};

// From ../shared/scenes/README.md (v and f lines as written in the files).
const Counts kReadme[] = {
    {"cornell-box-measured/cornell_box.obj", 76, 18},
    {"cornell-box-mcguire/CornellBox-Original.obj", 72, 18},
    {"sponza-dabrovic/sponza.obj", 39999, 66454},
    {"stanford-bunny/stanford-bunny.obj", 35947, 69451},
    {"fandisk/fandisk.obj", 6475, 12946},
    {"dragon-15k/dragon.obj", 7499, 15040},
    {"polygon-edge-cases/concave_polygon.obj", 64, 1},
    {"polygon-edge-cases/spider.obj", 762, 1368},
    {"polygon-edge-cases/catmark_torus_creases0.obj", 32, 32},
    {"polygon-edge-cases/issue-295-trianguation-failure.obj", 16, 14},
    {"polygon-edge-cases/beetle.obj", 1148, 2053},
};

TEST(ObjLoader, SharedScenesMatchReadmeCounts) {
  PMLAB_REQUIRE_SHARED(dir);
  for (const Counts& c : kReadme) {
    SCOPED_TRACE(c.path);
    std::vector<std::string> warnings;
    PolygonSoup soup = load_obj(dir + "/scenes/" + c.path, warnings);
    EXPECT_EQ(soup.positions.size(), c.vertices);
    EXPECT_EQ(soup.polygon_count(), c.faces);
    Mesh mesh = build_mesh(soup);
    EXPECT_EQ(mesh.polygon_count(), c.faces);
    EXPECT_FALSE(mesh.triangles.empty());
  }
}

TEST(ObjLoader, FireplaceRoomFilesTogether) {
  PMLAB_REQUIRE_SHARED(dir);
  size_t v = 0, f = 0, files = 0;
  PolygonSoup soup;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/scenes/fireplace-room-shell")) {
    if (e.path().extension() != ".obj") continue;
    std::vector<std::string> warnings;
    PolygonSoup part = load_obj(e.path().string(), warnings);
    v += part.positions.size();
    f += part.polygon_count();
    soup.append(part);
    ++files;
  }
  EXPECT_EQ(files, 16u);
  EXPECT_EQ(v, 66298u);
  EXPECT_EQ(f, 22213u);
  // Welded together (1e-5 m; 1e-6 of the diagonal is 7.7e-6 m): 12,268
  // positions, 2,469 boundary edges, none non-manifold (the scenes README).
  Mesh mesh = build_mesh(soup);
  EdgeTable t = build_edge_table(mesh);
  EXPECT_EQ(mesh.positions.size(), 12268u);
  EXPECT_EQ(t.boundary, 2469u);
  EXPECT_EQ(t.nonmanifold, 0u);
}

TEST(ObjLoader, MaterialsGroupsAndPolygonsStayPolygons) {
  PMLAB_REQUIRE_SHARED(dir);
  std::vector<std::string> warnings;
  PolygonSoup soup =
      load_obj(dir + "/scenes/cornell-box-mcguire/CornellBox-Original.obj", warnings);
  for (size_t p = 0; p < soup.polygon_count(); ++p)
    EXPECT_EQ(soup.offsets[p + 1] - soup.offsets[p], 4u);  // quads stay quads
  const Material* light = nullptr;
  for (const Material& m : soup.materials)
    if (m.name == "light") light = &m;
  ASSERT_NE(light, nullptr);
  EXPECT_EQ(light->emission, Rgb(17, 12, 4));  // Ke
  // 8 materials; 7 group names, as the file writes them (its short box's
  // faces come before its `g shortBox` line, which then names the tall box).
  EXPECT_EQ(soup.materials.size(), 8u);
  EXPECT_EQ(soup.groups.size(), 7u);
  EXPECT_EQ(soup.groups[soup.group[5]], "leftWall");
  EXPECT_EQ(soup.materials[soup.material[5]].name, "shortBox");
  // The 66-gon stays one polygon.
  soup = load_obj(dir + "/scenes/polygon-edge-cases/concave_polygon.obj", warnings);
  EXPECT_EQ(soup.offsets[1], 66u);
  Mesh mesh = build_mesh(soup);
  EXPECT_NEAR(mesh.areas[0], 0.2455, 5e-4);
}

// The welded topology figures the scenes README states. Its spider figure
// of 16 non-manifold edges counts the 56 zero-area triangles, which pmlab
// keeps out of the edge table: without them no edge is non-manifold.
TEST(ObjLoader, WeldedTopologyMatchesReadme) {
  PMLAB_REQUIRE_SHARED(dir);
  struct Expect {
    const char* path;
    size_t boundary, nonmanifold, degenerate, inconsistent;
  };
  const Expect expect[] = {
      {"stanford-bunny/stanford-bunny.obj", 223, 0, 0, 0},
      {"fandisk/fandisk.obj", 0, 0, 0, 0},
      {"dragon-15k/dragon.obj", 3, 1, 0, 0},
      {"polygon-edge-cases/beetle.obj", 296, 47, 0, 0},
      {"polygon-edge-cases/spider.obj", 72, 0, 56, 10},
      {"polygon-edge-cases/catmark_torus_creases0.obj", 0, 0, 0, 0},
  };
  for (const Expect& e : expect) {
    SCOPED_TRACE(e.path);
    std::vector<std::string> warnings;
    Mesh mesh = build_mesh(load_obj(dir + "/scenes/" + e.path, warnings));
    EdgeTable t = build_edge_table(mesh);
    EXPECT_EQ(t.boundary, e.boundary);
    EXPECT_EQ(t.nonmanifold, e.nonmanifold);
    EXPECT_EQ(size_t(std::count(mesh.degenerate.begin(), mesh.degenerate.end(), 1)), e.degenerate);
    EXPECT_EQ(t.inconsistent, e.inconsistent);
  }
  // Sponza: 483 non-manifold edges after welding, about 3,500 boundary edges.
  std::vector<std::string> warnings;
  EdgeTable sponza =
      build_edge_table(build_mesh(load_obj(dir + "/scenes/sponza-dabrovic/sponza.obj", warnings)));
  EXPECT_EQ(sponza.nonmanifold, 483u);
  EXPECT_NEAR(double(sponza.boundary), 3500, 100);
}

TEST(ObjLoader, ReadsKdKeAndFaceOrder) {
  write_file("m/colours.mtl", "newmtl red\nKd 0.6 0.1 0.1\n\nnewmtl lamp\nKd 0 0 0\nKe 5 4 3\n");
  std::string obj = write_file("m/two.obj",
                               "mtllib colours.mtl\n"
                               "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\n"
                               "g first\nusemtl lamp\nf 1 2 3 4\n"
                               "g second\nusemtl red\nf 1 2 5\nf -5 -4 -1\n");
  std::vector<std::string> warnings;
  PolygonSoup soup = load_obj(obj, warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(soup.polygon_count(), 3u);
  EXPECT_EQ(soup.materials[soup.material[0]].name, "lamp");
  EXPECT_EQ(soup.materials[soup.material[0]].emission, Rgb(5, 4, 3));
  EXPECT_EQ(soup.materials[soup.material[1]].albedo, Rgb(0.6f, 0.1f, 0.1f));
  EXPECT_EQ(soup.groups[soup.group[0]], "first");
  EXPECT_EQ(soup.groups[soup.group[2]], "second");
  EXPECT_EQ(std::vector<uint32_t>(soup.indices.begin() + 7, soup.indices.end()),
            (std::vector<uint32_t>{0, 1, 4}));  // negative indices count back
}

TEST(ObjLoader, MissingMtlIsAWarning) {
  std::string obj = write_file("nomtl.obj",
                               "mtllib absent.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                               "usemtl x\nf 1 2 3\n");
  std::vector<std::string> warnings;
  PolygonSoup soup = load_obj(obj, warnings);
  EXPECT_EQ(soup.polygon_count(), 1u);
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings[0].find("absent.mtl"), std::string::npos);
  EXPECT_EQ(soup.materials[soup.material[0]].albedo, Material{}.albedo);
}

struct BadObj {
  const char* name;
  const char* text;
  const char* message;  // expected in the error, after "file:line: "
  int line;
};

const BadObj kBad[] = {
    {"nonnumeric", "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n", "non-numeric coordinate 'x'", 2},
    {"nan", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", "NaN coordinate", 3},
    {"inf", "v 0 0 0\nv 1 0 inf\nv 0 1 0\nf 1 2 3\n", "infinite coordinate", 2},
    {"float_range", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n", "coordinate outside float range", 2},
    {"short_vertex", "v 0 0\n", "vertex with 2 coordinates", 1},
    {"zero_index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "vertex index 0", 4},
    {"out_of_range", "v 0 0 0\nv 1 0 0\nv 0 1 0\n# c\nf 1 2 4\n", "vertex index 4 out of range", 5},
    {"negative_range", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n", "vertex index -3 out of range",
     3},
    {"two_vertices", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "face with 2 vertices", 4},
    {"bad_index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 b 3\n", "non-numeric vertex index 'b'", 4},
};

TEST(ObjLoader, MalformedFilesNameFileAndLine) {
  for (const BadObj& b : kBad) {
    SCOPED_TRACE(b.name);
    std::string path = write_file(std::string("bad/") + b.name + ".obj", b.text);
    std::vector<std::string> warnings;
    try {
      load_obj(path, warnings);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      std::string expect = path + ":" + std::to_string(b.line) + ": " + b.message;
      EXPECT_EQ(std::string(e.what()).substr(0, expect.size()), expect) << e.what();
    }
  }
}

TEST(ObjLoader, BadMtlValuesNameFileAndLine) {
  std::string mtl = write_file("badmtl/m.mtl", "newmtl a\nKd 0.5 -0.1 0.5\n");
  std::string obj =
      write_file("badmtl/a.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  std::vector<std::string> warnings;
  try {
    load_obj(obj, warnings);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), mtl + ":2: negative Kd");
  }
  write_file("badmtl/m.mtl", "newmtl a\nKd 0.5 0.5 0.5\nKe nan 0 0\n");
  EXPECT_THROW(load_obj(obj, warnings), InputError);
}

TEST(ObjLoader, MissingFile) {
  std::vector<std::string> warnings;
  try {
    load_obj("/nonexistent/dir/x.obj", warnings);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.obj: cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace pmlab
