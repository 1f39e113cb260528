// accuracy/reference_file.h, the reference CSV of `pmlab reference --queries
// --out`: what the writer writes reads back to the same values, with and
// without the scene (the query file's own scene_id replaced by the scene's,
// quoted fields and regions kept), and every malformed input is refused
// naming file and line.
#include "accuracy/reference_file.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "base/error.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::write_file;

bool same_float(float a, float b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

bool same_rgb(const Rgb& a, const Rgb& b) {
  return same_float(a.r, b.r) && same_float(a.g, b.g) && same_float(a.b, b.b);
}

// Points of the furnace (faces 0 x_min, 3 y_max, 5 z_max, normals into the
// cube), with a region and a scene_id of the query file's own.
SurfaceQueryFile furnace_queries(const Mesh& mesh, const EmbreeScene& embree) {
  const std::string path = write_file("reference-file/Q.csv",
                                      "x,y,z,scene_id,nx,ny,nz,face,region\n"
                                      "-0.5,0.1,0.2,old,1,0,0,0,interior\n"
                                      "0,0.5,0.3,old,0,-1,0,3,\"crease, top\"\n"
                                      "-0.25,0.25,0.5,old,0,0,-1,-1,boundary\n");
  return read_surface_queries(path, mesh, embree);
}

const std::vector<Rgb> kValue = {Rgb(3.14159265f, 1.0f / 3, 3.4028235e38f), Rgb(0, 1e-45f, 2.5f),
                                 Rgb(0.1f, 0.2f, 0.3f)};
const std::vector<Rgb> kSe = {Rgb(0.001f, 0, 1e-30f), Rgb(0, 0, 0), Rgb(1, 2, 3)};

std::string write_reference(const std::string& name, const SurfaceQueryFile& q,
                            const std::string& id) {
  const std::string path = test::temp_dir() + "/reference-file/" + name;
  std::ofstream os(path);
  write_reference_csv(os, q, kValue, kSe, id);
  return path;
}

TEST(ReferenceFile, RoundTripWithoutTheScene) {
  const Scene scene = load_scene("furnace");
  const EmbreeScene embree(scene.mesh);
  const SurfaceQueryFile q = furnace_queries(scene.mesh, embree);
  const std::string path = write_reference("R.csv", q, scene_id(scene.mesh));
  std::ifstream in(path);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "x,y,z,nx,ny,nz,face,region,e_r,e_g,e_b,se_r,se_g,se_b,scene_id");
  EXPECT_EQ(first,
            "-0.5,0.1,0.2,1,0,0,0,interior,3.14159274,0.333333343,3.40282347e+38,"
            "0.00100000005,0,1e-30," +
                scene_id(scene.mesh));

  const std::vector<ReferenceRow> rows = read_reference_csv(path);
  ASSERT_EQ(rows.size(), 3u);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_TRUE(same_rgb(rows[i].value, kValue[i])) << i;
    EXPECT_TRUE(same_rgb(rows[i].se, kSe[i])) << i;
    EXPECT_EQ(rows[i].scene_id, scene_id(scene.mesh));
    EXPECT_EQ(rows[i].point.line, long(i) + 2);
    EXPECT_EQ(rows[i].point.face, long(q.queries[i].polygon));  // -1 written resolved
    ASSERT_TRUE(rows[i].point.normal);
  }
  EXPECT_EQ(rows[1].point.region, "crease, top");
  EXPECT_EQ(rows[2].point.text, "-0.25,0.25,0.5 face 5 normal 0,0,-1");
}

TEST(ReferenceFile, RoundTripAgainstTheScene) {
  const Scene scene = load_scene("furnace");
  const EmbreeScene embree(scene.mesh);
  const SurfaceQueryFile q = furnace_queries(scene.mesh, embree);
  const ReferenceSet set =
      read_reference_file(write_reference("RS.csv", q, scene_id(scene.mesh)), scene.mesh, embree);
  ASSERT_EQ(set.queries.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(set.queries[i].polygon, q.queries[i].polygon);
    EXPECT_EQ(set.queries[i].position.x, q.queries[i].position.x);
    EXPECT_TRUE(same_rgb(set.value[i], kValue[i])) << i;
    EXPECT_TRUE(same_rgb(set.se[i], kSe[i])) << i;
  }
  EXPECT_EQ(set.region, (std::vector<std::string>{"interior", "crease, top", "boundary"}));

  // Another scene's id (its materials, say), at the first row.
  const std::string other = write_reference("other.csv", q, "0123456789abcdef");
  try {
    read_reference_file(other, scene.mesh, embree);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(other +
                                         ":2: scene_id 0123456789abcdef is another "
                                         "scene's (this scene's: " +
                                         scene_id(scene.mesh) + ")"),
              std::string::npos)
        << e.what();
  }
  // A file written by hand without scene_id or region: taken as it is.
  const std::string hand = write_file("reference-file/hand.csv",
                                      "x,y,z,nx,ny,nz,face,e_r,e_g,e_b,se_r,se_g,se_b\n"
                                      "-0.5,0.1,0.2,1,0,0,0,1,2,3,0,0,0\n");
  const ReferenceSet h = read_reference_file(hand, scene.mesh, embree);
  EXPECT_EQ(h.region, std::vector<std::string>{""});
  EXPECT_EQ(h.value[0].b, 3);
}

std::string error_of(const std::string& name, const std::string& text) {
  const std::string path = write_file("reference-bad/" + name, text);
  try {
    read_reference_csv(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ReferenceFile, MalformedInputNamesFileAndLine) {
  const std::string dir = test::temp_dir() + "/reference-bad/";
  const std::string h = "x,y,z,face,e_r,e_g,e_b,se_r,se_g,se_b\n";
  const std::string good = "0,0,0,0,1,1,1,0,0,0\n";
  const struct {
    const char* name;
    std::string text, message;
  } cases[] = {
      {"no-se.csv", "x,y,z,face,e_r,e_g,e_b,se_r,se_b\n", "no-se.csv:1: missing column 'se_g'"},
      {"no-e.csv", "x,y,z,face,e_r,se_r,e_b,se_g,se_b\n", "no-e.csv:1: missing column 'e_g'"},
      {"no-face.csv", "x,y,z,e_r,e_g,e_b,se_r,se_g,se_b\n", "no-face.csv:1: missing column 'face'"},
      {"fields.csv", h + good + "0,0,0,0,1,1,1,0,0\n", "fields.csv:3: 9 fields, expected 10"},
      {"y.csv", h + good + "0,why,0,0,1,1,1,0,0,0\n", "y.csv:3: column 'y': not a number: 'why'"},
      {"face.csv", h + "0,0,0,-,1,1,1,0,0,0\n", "face.csv:2: column 'face': not an integer: '-'"},
      {"e-nan.csv", h + "0,0,0,0,nan,1,1,0,0,0\n", "e-nan.csv:2: column 'e_r': NaN"},
      {"e-inf.csv", h + "0,0,0,0,1,1,-inf,0,0,0\n", "e-inf.csv:2: column 'e_b': infinite: '-inf'"},
      {"e-range.csv", h + "0,0,0,0,1,1e39,1,0,0,0\n",
       "e-range.csv:2: column 'e_g': outside float range: 1e39"},
      {"se-range.csv", h + "0,0,0,0,1,1,1,0,0,-4e38\n",
       "se-range.csv:2: column 'se_b': outside float range: -4e38"},
      {"se-negative.csv", h + good + "0,0,0,0,1,1,1,0,-1,0\n",
       "se-negative.csv:3: column 'se_g': a standard error must be >= 0: -1"},
      {"se-empty.csv", h + "0,0,0,0,1,1,1,,0,0\n", "se-empty.csv:2: column 'se_r': empty field"},
      {"normal.csv",
       "x,y,z,nx,ny,nz,face,e_r,e_g,e_b,se_r,se_g,se_b\n0,0,0,0,nan,0,0,1,1,1,0,0,0\n",
       "normal.csv:2: column 'ny': NaN"},
  };
  for (const auto& c : cases) {
    const std::string message = error_of(c.name, c.text);
    EXPECT_NE(message.find(dir + c.message), std::string::npos)
        << c.name << ": wanted '" << c.message << "' in: " << message;
  }
}

}  // namespace
}  // namespace pmlab
