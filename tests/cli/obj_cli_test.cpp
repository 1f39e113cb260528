// OBJ/MTL files through `pmlab scene` as a user runs it (issue 14, class 1):
// each input either loads as written or stops with exit 1 naming the file,
// the line and the reason; none changes the scene silently.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace pmlab {
namespace {

using test::expect_failure;
using test::run_pmlab;
using test::RunResult;
using test::write_file;

const char* kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

nlohmann::json scene_json(const std::string& obj) {
  RunResult r = run_pmlab({"scene", "--scene", obj, "--json", "--threads", "1"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
}

// A regular n-gon of radius 1 (a terrain outline, an n-gon cap), then a unit
// right triangle in the same group that must keep its own vertices.
TEST(ObjCli, LargeFacesKeepAllTheirVertices) {
  for (size_t n : {256u, 300u, 1000u}) {
    SCOPED_TRACE(n);
    std::string text;
    char line[96];
    for (size_t i = 0; i < n; ++i) {
      const double a = 2 * M_PI * double(i) / double(n);
      std::snprintf(line, sizeof line, "v %.9f %.9f 0\n", std::cos(a), std::sin(a));
      text += line;
    }
    text += "v 3 0 0\nv 4 0 0\nv 3 1 0\ng terrain\nf";
    for (size_t i = 1; i <= n; ++i) text += " " + std::to_string(i);
    text += "\nf -3 -2 -1\n";
    const nlohmann::json j = scene_json(write_file("cli_obj/ngon.obj", text));
    EXPECT_EQ(j["polygons"], 2);
    EXPECT_EQ(j["triangles"], n - 2 + 1);
    EXPECT_EQ(j["vertices"], n + 3);
    EXPECT_NEAR(j["area"].get<double>(), double(n) / 2 * std::sin(2 * M_PI / double(n)) + 0.5,
                1e-6);
    EXPECT_EQ(j["degenerate_polygons"], 0);
  }
}

TEST(ObjCli, NumbersOutsideTheObjSyntaxNameFileLineAndWord) {
  for (const char* word : {"0x1p3", "1e", ".", "+", "1.5f", "1,5"}) {
    SCOPED_TRACE(word);
    std::string obj =
        write_file("cli_obj/number.obj", std::string(kTriangle) + "v 1 " + word + " 0\nf 1 2 3\n");
    expect_failure(run_pmlab({"scene", "--scene", obj}), 1,
                   obj + ":4: non-numeric coordinate '" + word + "'");
  }
  std::string obj = write_file("cli_obj/inf.obj", std::string(kTriangle) + "v 1 inf 0\nf 1 2 3\n");
  expect_failure(run_pmlab({"scene", "--scene", obj}), 1, obj + ":4: infinite coordinate");
  for (const char* word : {"1e39", "1e400", "1e99999999999999999999"}) {
    SCOPED_TRACE(word);
    obj = write_file("cli_obj/range.obj", std::string(kTriangle) + "v 1 " + word + " 0\nf 1 2 3\n");
    expect_failure(run_pmlab({"scene", "--scene", obj}), 1,
                   obj + ":4: coordinate outside float range");
  }
  // A value below the float range is 0, as any loader reads it.
  obj = write_file("cli_obj/tiny.obj", "v 0 0 1e-400\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(scene_json(obj)["bbox_max"][2], 0.0);
}

TEST(ObjCli, KdAndKeWithOneTwoOrThreeValues) {
  // One value is grey: Ke 2 emits the same in every channel.
  write_file("cli_obj/grey.mtl", "newmtl lamp\nKd 0\nKe 2\n");
  std::string obj = write_file(
      "cli_obj/grey.obj", "mtllib grey.mtl\n" + std::string(kTriangle) + "usemtl lamp\nf 1 2 3\n");
  nlohmann::json j = scene_json(obj);
  EXPECT_EQ(j["lights"], 1);
  EXPECT_NEAR(j["emitted_power"][0].get<double>(), M_PI * 2 * 0.5, 1e-6);  // float radiance
  EXPECT_EQ(j["emitted_power"][1], j["emitted_power"][0]);
  EXPECT_EQ(j["emitted_power"][2], j["emitted_power"][0]);
  // Kd 1.5 is grey too: the albedo warning shows all three channels.
  write_file("cli_obj/bright.mtl", "newmtl a\nKd 1.5\n");
  obj = write_file("cli_obj/bright.obj",
                   "mtllib bright.mtl\n" + std::string(kTriangle) + "usemtl a\nf 1 2 3\n");
  RunResult r = run_pmlab({"scene", "--scene", obj});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("albedo (1.5, 1.5, 1.5) above 1"), std::string::npos) << r.err;
  // Three values are r g b.
  write_file("cli_obj/rgb.mtl", "newmtl lamp\nKd 0 0 0\nKe 1 2 3\n");
  obj = write_file("cli_obj/rgb.obj",
                   "mtllib rgb.mtl\n" + std::string(kTriangle) + "usemtl lamp\nf 1 2 3\n");
  j = scene_json(obj);
  EXPECT_NEAR(j["emitted_power"][1].get<double>(), 2 * j["emitted_power"][0].get<double>(), 1e-6);
  // Two values, or more than three, or a form pmlab does not read.
  for (const char* kd : {"Kd 0.5 0.5", "Kd 0.5 0.5 0.5 0.5", "Ke 1 1", "Kd spectral a.rfl"}) {
    SCOPED_TRACE(kd);
    std::string mtl = write_file("cli_obj/bad.mtl", "newmtl a\n" + std::string(kd) + "\n");
    obj = write_file("cli_obj/bad.obj",
                     "mtllib bad.mtl\n" + std::string(kTriangle) + "usemtl a\nf 1 2 3\n");
    expect_failure(run_pmlab({"scene", "--scene", obj}), 1,
                   mtl + ":2: " + std::string(kd).substr(0, 2));
  }
}

TEST(ObjCli, LeadingWhitespaceBeforeKeywords) {
  std::string obj =
      write_file("cli_obj/indented.obj", "  v 0 0 0\n\tv 1 0 0\n v 0 1 0\n  f 1 2 3\n");
  nlohmann::json j = scene_json(obj);
  EXPECT_EQ(j["polygons"], 1);
  EXPECT_EQ(j["vertices"], 3);
  EXPECT_NEAR(j["area"].get<double>(), 0.5, 1e-12);
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];
}

TEST(ObjCli, MtllibWithTwoFilesWarnsForTheMissingOneAndChecksTheOther) {
  write_file("cli_obj/two/lamp.mtl", "newmtl lamp\nKd 0 0 0\nKe 4 4 4\n");
  std::string obj =
      write_file("cli_obj/two/a.obj", "mtllib missing.mtl lamp.mtl\n" + std::string(kTriangle) +
                                          "usemtl lamp\nf 1 2 3\n");
  nlohmann::json j = scene_json(obj);
  EXPECT_EQ(j["lights"], 1);
  ASSERT_EQ(j["warnings"].size(), 1u) << j["warnings"];
  EXPECT_EQ(j["warnings"][0], obj +
                                  ":1: warning: material library 'missing.mtl' not found; "
                                  "default materials used");
  // The one that exists is checked like any MTL file.
  std::string mtl = write_file("cli_obj/two/lamp.mtl", "newmtl lamp\nKd 0 0 0\nKe 4 nan 4\n");
  expect_failure(run_pmlab({"scene", "--scene", obj}), 1, mtl + ":3: NaN Ke value");
  mtl = write_file("cli_obj/two/lamp.mtl", "newmtl lamp\nKd 0 0 0\nKe 4 -4 4\n");
  expect_failure(run_pmlab({"scene", "--scene", obj}), 1, mtl + ":3: negative Ke");
}

TEST(ObjCli, EmptyAndFacelessFilesAreRefused) {
  std::string obj = write_file("cli_obj/empty.obj", "");
  expect_failure(run_pmlab({"scene", "--scene", obj}), 1, obj + ": no faces");
  obj = write_file("cli_obj/points.obj", std::string(kTriangle) + "p 1 2 3\n");
  expect_failure(run_pmlab({"scene", "--scene", obj}), 1, obj + ": no faces");
}

TEST(ObjCli, BinaryFilesAreRefused) {
  std::string obj =
      write_file("cli_obj/image.obj", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16));
  expect_failure(run_pmlab({"scene", "--scene", obj}), 1, obj + ":1: not a text OBJ statement");
  obj = write_file("cli_obj/nul.obj", std::string(kTriangle) + std::string("f 1 2 3\0\0\0\n", 11));
  expect_failure(run_pmlab({"scene", "--scene", obj}), 1,
                 obj + ":4: not a text OBJ statement (NUL byte)");
}

}  // namespace
}  // namespace pmlab
