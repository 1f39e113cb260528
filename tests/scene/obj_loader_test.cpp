// OBJ/MTL loading: the real scenes in ../shared load with the counts their
// README gives, and malformed files are refused with file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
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

// The InputError that loading `obj` ends in, or "accepted".
std::string load_error(const std::string& obj) {
  std::vector<std::string> warnings;
  try {
    load_obj(obj, warnings);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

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
  EXPECT_EQ(load_error(obj), mtl + ":2: negative Kd");
  write_file("badmtl/m.mtl", "newmtl a\nKd 0.5 0.5 0.5\nKe nan 0 0\n");
  EXPECT_EQ(load_error(obj).rfind(mtl + ":3: ", 0), 0u) << load_error(obj);
}

// A regular n-gon of radius 1 at z = 0, then a triangle at z = 1 after it in
// the same group: the face after a large one must keep its own vertices.
std::string ngon_then_triangle(size_t n) {
  std::string text;
  char line[96];
  for (size_t i = 0; i < n; ++i) {
    const double a = 2 * M_PI * double(i) / double(n);
    std::snprintf(line, sizeof line, "v %.9f %.9f 0\n", std::cos(a), std::sin(a));
    text += line;
  }
  text += "v 0 0 1\nv 1 0 1\nv 0 1 1\ng terrain\nf";
  for (size_t i = 1; i <= n; ++i) text += " " + std::to_string(i);
  text += "\nf -3 -2 -1\n";
  return text;
}

TEST(ObjLoader, FacesOf256AndMoreVerticesKeepThemAll) {
  for (size_t n : {255u, 256u, 300u, 1000u}) {
    SCOPED_TRACE(n);
    std::string obj = write_file("ngon/" + std::to_string(n) + ".obj", ngon_then_triangle(n));
    std::vector<std::string> warnings;
    PolygonSoup soup = load_obj(obj, warnings);
    EXPECT_TRUE(warnings.empty());
    ASSERT_EQ(soup.polygon_count(), 2u);
    ASSERT_EQ(soup.offsets[1], n);
    for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(soup.indices[i], i);
    EXPECT_EQ(std::vector<uint32_t>(soup.indices.begin() + long(n), soup.indices.end()),
              (std::vector<uint32_t>{uint32_t(n), uint32_t(n + 1), uint32_t(n + 2)}));
    EXPECT_EQ(soup.group[0], soup.group[1]);
    Mesh mesh = build_mesh(soup);
    EXPECT_EQ(mesh.triangles.size(), n - 2 + 1);
    EXPECT_NEAR(mesh.areas[0], double(n) / 2 * std::sin(2 * M_PI / double(n)), 1e-6);
    EXPECT_NEAR(mesh.areas[1], 0.5, 1e-7);
  }
}

// Forms strtod or tinyobjloader read (often as 0) that are not OBJ numbers,
// and values beyond a float.
TEST(ObjLoader, NumberFormsOutsideTheSyntaxAreRefused) {
  const struct {
    const char* word;
    const char* message;
  } bad[] = {
      {"0x1p3", "non-numeric coordinate '0x1p3'"},
      {"0x10", "non-numeric coordinate '0x10'"},
      {"inf", "infinite coordinate"},
      {"-Infinity", "infinite coordinate"},
      {"nan", "NaN coordinate"},
      {"1e", "non-numeric coordinate '1e'"},
      {"1e+", "non-numeric coordinate '1e+'"},
      {".", "non-numeric coordinate '.'"},
      {"+", "non-numeric coordinate '+'"},
      {"-", "non-numeric coordinate '-'"},
      {"1.5f", "non-numeric coordinate '1.5f'"},
      {"1,5", "non-numeric coordinate '1,5'"},
      {"1d3", "non-numeric coordinate '1d3'"},
      {"--1", "non-numeric coordinate '--1'"},
      {"1e39", "coordinate outside float range '1e39'"},
      {"-3.5e38", "coordinate outside float range '-3.5e38'"},
      {"1e400", "coordinate outside float range '1e400'"},
      {"1e99999999999999999999", "coordinate outside float range"},
  };
  for (const auto& b : bad) {
    SCOPED_TRACE(b.word);
    std::string obj = write_file("numbers/bad.obj",
                                 "v 0 0 0\nv 1 0 0\nv 0 " + std::string(b.word) + " 0\nf 1 2 3\n");
    EXPECT_EQ(load_error(obj).rfind(obj + ":3: " + b.message, 0), 0u) << load_error(obj);
  }
}

TEST(ObjLoader, NumberFormsInTheSyntaxRead) {
  const struct {
    const char* word;
    double value;
  } good[] = {
      {"1.", 1},           {".5", 0.5},
      {"-.5", -0.5},       {"+1", 1},
      {"1E2", 100},        {"2.5e-1", 0.25},
      {"007", 7},          {"-0", 0},
      {"1e-400", 0},       {"1e-99999999999999999999", 0},
      {"3.4e38", 3.4e38f},
  };
  for (const auto& g : good) {
    SCOPED_TRACE(g.word);
    std::string obj = write_file("numbers/good.obj",
                                 "v 0 0 0\nv 1 0 0\nv 0 " + std::string(g.word) + " 1\nf 1 2 3\n");
    std::vector<std::string> warnings;
    PolygonSoup soup = load_obj(obj, warnings);
    EXPECT_EQ(soup.positions[2].y, double(float(g.value)));
  }
}

// Kd and Ke: one value is grey, three are r g b; anything else names the line.
TEST(ObjLoader, KdAndKeTakeOneOrThreeValues) {
  write_file("kd/m.mtl",
             "newmtl grey\nKd 0.4\nKe 2\n"
             "newmtl rgb\n  Kd 0.1 0.2 0.3 # a comment\n\tKe 1 2 3\n"
             "newmtl none\nNs 10\n"
             "newmtl textured\nmap_Kd wood.png\n");
  std::string obj = write_file("kd/a.obj",
                               "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                               "usemtl grey\nf 1 2 3\nusemtl rgb\nf 1 2 3\n"
                               "usemtl none\nf 1 2 3\nusemtl textured\nf 1 2 3\n");
  std::vector<std::string> warnings;
  PolygonSoup soup = load_obj(obj, warnings);
  EXPECT_TRUE(warnings.empty()) << warnings[0];
  ASSERT_EQ(soup.polygon_count(), 4u);
  EXPECT_EQ(soup.materials[soup.material[0]].albedo, Rgb(0.4f));
  EXPECT_EQ(soup.materials[soup.material[0]].emission, Rgb(2));
  EXPECT_EQ(soup.materials[soup.material[1]].albedo, Rgb(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(soup.materials[soup.material[1]].emission, Rgb(1, 2, 3));
  // No Kd: 0, or 0.6 with a texture (as tinyobjloader read them).
  EXPECT_EQ(soup.materials[soup.material[2]].albedo, Rgb(0));
  EXPECT_EQ(soup.materials[soup.material[3]].albedo, Rgb(0.6f));
  EXPECT_EQ(soup.materials.size(), 4u);

  const struct {
    const char* line;
    const char* message;
  } bad[] = {
      {"Kd 0.5 0.5", "Kd with 2 values (1 for grey or 3 for r g b needed)"},
      {"Kd 0.5 0.5 0.5 0.5", "Kd with 4 values"},
      {"Kd", "Kd with 0 values"},
      {"Ke 1 1", "Ke with 2 values"},
      {"Kd spectral wood.rfl 1.0", "Kd spectral is not supported"},
      {"Kd xyz 0.5 0.5 0.5", "Kd xyz is not supported"},
      {"Kd 0.5 x 0.5", "non-numeric Kd value 'x'"},
      {"Kd 0x1p-1", "non-numeric Kd value '0x1p-1'"},
      {"Ke 1e39", "Ke value outside float range"},
      {"Kd -0.5", "negative Kd"},
  };
  for (const auto& b : bad) {
    SCOPED_TRACE(b.line);
    std::string mtl = write_file("kd/m.mtl", "newmtl grey\n" + std::string(b.line) + "\n");
    EXPECT_EQ(load_error(obj).rfind(mtl + ":2: " + b.message, 0), 0u) << load_error(obj);
  }
}

TEST(ObjLoader, LeadingWhitespaceBeforeKeywords) {
  write_file("ws/m.mtl", "  newmtl red\n\t Kd 1 0 0\n");
  std::string obj = write_file("ws/a.obj",
                               "  mtllib m.mtl\n v 0 0 0\n\tv 1 0 0\n \t v 0 1 0\n"
                               "   g walls\n  usemtl red\n  f 1 2 3\n");
  std::vector<std::string> warnings;
  PolygonSoup soup = load_obj(obj, warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(soup.polygon_count(), 1u);
  EXPECT_EQ(soup.positions.size(), 3u);
  EXPECT_EQ(soup.groups[soup.group[0]], "walls");
  EXPECT_EQ(soup.materials[soup.material[0]].albedo, Rgb(1, 0, 0));
}

TEST(ObjLoader, MtllibWithSeveralFilesLoadsAndChecksEach) {
  std::string b = write_file("libs/b.mtl", "newmtl blue\nKd 0 0 1\n");
  write_file("libs/c.mtl", "newmtl green\nKd 0 1 0\n");
  std::string obj = write_file("libs/a.obj",
                               "mtllib missing.mtl b.mtl c.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                               "usemtl blue\nf 1 2 3\nusemtl green\nf 1 2 3\n");
  std::vector<std::string> warnings;
  PolygonSoup soup = load_obj(obj, warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], obj +
                             ":1: warning: material library 'missing.mtl' not found; default "
                             "materials used");
  EXPECT_EQ(soup.materials[soup.material[0]].albedo, Rgb(0, 0, 1));
  EXPECT_EQ(soup.materials[soup.material[1]].albedo, Rgb(0, 1, 0));
  // Every file named is checked, not only the first that loads.
  write_file("libs/c.mtl", "newmtl green\nKd 0 1 0\nnewmtl bad\nKd 0 nan 0\n");
  EXPECT_EQ(load_error(obj), b.substr(0, b.size() - 5) + "c.mtl:4: NaN Kd value");
}

TEST(ObjLoader, MtllibAndMaterialNamesWithSpaces) {
  write_file("spaces/my lib.mtl", "newmtl Hard Shiny Plastic\nKd 0.25 0.5 1\n");
  write_file("spaces/other lib.mtl", "newmtl two\nKd 1 1 1\n");
  std::string obj = write_file("spaces/a.obj",
                               "mtllib my lib.mtl\nmtllib other\\ lib.mtl\n"
                               "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
                               "usemtl  Hard Shiny Plastic \nf 1 2 3\nusemtl two\nf 1 2 3\n");
  std::vector<std::string> warnings;
  PolygonSoup soup = load_obj(obj, warnings);
  EXPECT_TRUE(warnings.empty()) << warnings[0];
  EXPECT_EQ(soup.materials[soup.material[0]].name, "Hard Shiny Plastic");
  EXPECT_EQ(soup.materials[soup.material[0]].albedo, Rgb(0.25f, 0.5f, 1));
  EXPECT_EQ(soup.materials[soup.material[1]].name, "two");
}

TEST(ObjLoader, CommentsAfterNames) {
  write_file("namecomments/m.mtl", "newmtl red\nKd 1 0 0\nnewmtl Material #25\nKd 0 0 1\n");
  std::string obj = write_file("namecomments/a.obj",
                               "mtllib m.mtl # the colours\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                               "usemtl red # as tinyobjloader read it\nf 1 2 3\n"
                               "usemtl Material #25\nf 1 2 3\n");
  std::vector<std::string> warnings;
  PolygonSoup soup = load_obj(obj, warnings);
  EXPECT_TRUE(warnings.empty()) << warnings[0];
  EXPECT_EQ(soup.materials[soup.material[0]].name, "red");
  EXPECT_EQ(soup.materials[soup.material[1]].name, "Material #25");  // 3ds Max names
}

TEST(ObjLoader, EmptyOrFacelessFilesAreRefused) {
  const struct {
    const char* name;
    const char* text;
    const char* message;
  } cases[] = {
      {"empty", "", ": no faces (the file is empty or only comments)"},
      {"comments", "# nothing\n\n   \n", ": no faces (the file is empty or only comments)"},
      {"vertices", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\np 3\n", ": no faces (3 vertices, no f line)"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    std::string obj = write_file(std::string("faceless/") + c.name + ".obj", c.text);
    EXPECT_EQ(load_error(obj).rfind(obj + c.message, 0), 0u) << load_error(obj);
  }
}

TEST(ObjLoader, BinaryFilesAreRefused) {
  const std::string triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const struct {
    const char* name;
    std::string text;
    std::string message;
  } cases[] = {
      {"png", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16),
       ":1: not a text OBJ statement ('\\x89PNG' is not a keyword)"},
      {"nul", triangle + std::string("f 1 2\0 3\n", 9), ":5: not a text OBJ statement (NUL byte)"},
      {"elf",
       std::string("\x7f"
                   "ELF\x02\x01\x01\0",
                   8),
       ":1: not a text OBJ statement (control byte 0x7F)"},
      {"utf16", std::string("\xFE\xFF\0v\0 \0001", 8), ":1: UTF-16 text"},
      {"word", "v 0 0 0\n{\"json\": 1}\n",
       ":2: not a text OBJ statement ('{\"json\":' is not a keyword)"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    std::string obj = write_file(std::string("binary/") + c.name + ".obj", c.text);
    EXPECT_EQ(load_error(obj).rfind(obj + c.message, 0), 0u) << load_error(obj);
  }
  // A binary MTL file is refused too, naming it.
  std::string mtl = write_file("binary/m.mtl", std::string("newmtl a\n\0\0\0", 12));
  std::string obj = write_file("binary/m.obj", "mtllib m.mtl\n" + triangle);
  EXPECT_EQ(load_error(obj), mtl + ":2: not a text MTL statement (NUL byte)");
}

TEST(ObjLoader, SkippedLinesWarnWithTheirLine) {
  write_file("skip/m.mtl", "newmtl a\nKd 1 1 1\nfoo 1\nKa 0 0 0\n");
  std::string obj = write_file("skip/a.obj",
                               "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
                               "s 1\nusemtl nosuch\nf 1/1/1 2/1/1 3//1\nbogus 1 2\nbogus\n"
                               "curv 0 1 1 2\nusemtl nosuch\nf 1 2 3\nusemtl a\nf 1 2 3\n");
  std::vector<std::string> warnings;
  PolygonSoup soup = load_obj(obj, warnings);
  ASSERT_EQ(soup.polygon_count(), 3u);
  EXPECT_EQ(soup.materials[soup.material[0]].name, "default");
  EXPECT_EQ(soup.materials[soup.material[0]].albedo, Material{}.albedo);
  EXPECT_EQ(soup.materials[soup.material[2]].name, "a");
  const std::string mtl = obj.substr(0, obj.size() - 5) + "m.mtl";
  EXPECT_EQ(warnings, (std::vector<std::string>{
                          mtl + ":3: warning: 'foo': unknown MTL statement, ignored",
                          obj + ":10: warning: 'bogus': unknown OBJ statement, ignored (2 lines)",
                          obj + ":12: warning: 'curv': free-form geometry is not read, ignored",
                          obj + ":8: warning: 'nosuch': material not in the material libraries: "
                                "default material (2 lines)",
                      }));
}

TEST(ObjLoader, TextLinesOnly) {
  const std::string triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const struct {
    const char* name;
    std::string text;
    std::string message;
  } cases[] = {
      {"continuation", triangle + "f 1 2 \\\n 3\n",
       ":4: line continuation ('\\' at the end of a line) is not supported"},
      {"cr", triangle + "f 1 2 3\rf 1 2 3\n", ":4: carriage return inside a line"},
      {"tab_ok_ff_not", triangle + "f 1 2\f3\n",
       ":4: not a text OBJ statement (control byte 0x0C)"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    std::string obj = write_file(std::string("text/") + c.name + ".obj", c.text);
    EXPECT_EQ(load_error(obj).rfind(obj + c.message, 0), 0u) << load_error(obj);
  }
  // CRLF, a UTF-8 byte order mark, trailing comments after numbers, a final
  // line without a newline.
  std::string obj = write_file("text/ok.obj",
                               "\xEF\xBB\xBFv 0 0 0 # origin\r\nv 1 0 0\r\n"
                               "v 0 1 0\r\nf 1 2 3 # the face\r\nf 3 2 1");
  std::vector<std::string> warnings;
  PolygonSoup soup = load_obj(obj, warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(soup.positions.size(), 3u);
  EXPECT_EQ(soup.polygon_count(), 2u);
}

TEST(ObjLoader, VertexReferences) {
  const std::string triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const struct {
    const char* face;
    std::string message;
  } bad[] = {
      {"f 1/ 2 3", "bad vertex reference '1/'"},
      {"f 1// 2 3", "bad vertex reference '1//'"},
      {"f 1/1/1/1 2 3", "bad vertex reference '1/1/1/1'"},
      {"f 1/x 2 3", "bad vertex reference '1/x'"},
      {"f /1 2 3", "non-numeric vertex index '/1'"},
      {"f 1.0 2 3", "non-numeric vertex index '1.0'"},
      {"f 1/0 2 3", "texture coordinate index 0 in '1/0'"},
      {"f 1//0 2 3", "normal index 0 in '1//0'"},
      {"f 1 2 99999999999999999999999",
       "vertex index 99999999999999999999999 out of range (3 "
       "vertices)"},
      {"f 1 2 4294967297", "vertex index 4294967297 out of range"},
      {"f 1 2 -99999999999999999999999", "vertex index -99999999999999999999999 out of range"},
      {"f 1 2 -4", "vertex index -4 out of range (3 vertices)"},
  };
  for (const auto& b : bad) {
    SCOPED_TRACE(b.face);
    std::string obj = write_file("refs/bad.obj", triangle + b.face + "\n");
    EXPECT_EQ(load_error(obj).rfind(obj + ":4: " + b.message, 0), 0u) << load_error(obj);
  }
  // A forward reference is allowed; vt and vn beyond their lines are a warning.
  std::string obj = write_file(
      "refs/ok.obj", "v 0 0 0\nv 1 0 0\nf 1/1 2/2 3/3\nv 0 1 0\nvt 0 0\nf 1//5 2//1 3//1\n");
  std::vector<std::string> warnings;
  PolygonSoup soup = load_obj(obj, warnings);
  EXPECT_EQ(soup.polygon_count(), 2u);
  EXPECT_EQ(warnings,
            (std::vector<std::string>{
                obj + ":3: warning: texture coordinate index out of range (1 vt lines), ignored as "
                      "pmlab reads none",
                obj + ":6: warning: normal index out of range (0 vn lines), ignored as pmlab "
                      "reads none"}));
}

TEST(ObjLoader, MaterialDefinedTwiceTakesTheLastValues) {
  std::string m1 = write_file("twice/m1.mtl", "newmtl a\nKd 1 0 0\n");
  std::string m2 = write_file("twice/m2.mtl", "newmtl b\nKd 0 1 0\nnewmtl a\nKd 0 0 1\n");
  std::string obj = write_file("twice/a.obj",
                               "mtllib m1.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n"
                               "mtllib m2.mtl\nmtllib m1.mtl\nusemtl b\nf 1 2 3\n");
  std::vector<std::string> warnings;
  PolygonSoup soup = load_obj(obj, warnings);
  ASSERT_EQ(soup.materials.size(), 2u);
  EXPECT_EQ(soup.materials[soup.material[0]].name, "a");
  EXPECT_EQ(soup.materials[soup.material[0]].albedo, Rgb(0, 0, 1));
  EXPECT_EQ(soup.materials[soup.material[1]].name, "b");
  EXPECT_EQ(warnings, (std::vector<std::string>{m2 +
                                                ":3: warning: material 'a' defined again "
                                                "(first at " +
                                                m1 + ":1); this definition is used"}));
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
