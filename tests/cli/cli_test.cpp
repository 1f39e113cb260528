// The pmlab binary as a user runs it: the CLI contract's JSON, exit codes
// and messages, and every bad input of issue 2.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "base/error.h"
#include "scene/scene.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::expect_failure;
using test::run_pmlab;
using test::RunResult;
using test::write_file;

const char* kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

TEST(Cli, SceneJsonHasTheContractKeys) {
  RunResult r =
      run_pmlab({"scene", "--scene", "furnace:le=2,rho=0.25", "--json", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["command"], "scene");
  EXPECT_EQ(j["threads"], 1);
  EXPECT_TRUE(j["time_s"]["load"].is_number());
  EXPECT_TRUE(j["time_s"]["total"].is_number());
  for (const char* key : {"polygons", "triangles", "vertices", "welded_vertices", "area",
                          "bbox_min", "bbox_max", "lights", "emitted_power", "boundary_edges",
                          "nonmanifold_edges", "degenerate_polygons", "inconsistent_edges"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["polygons"], 6);
  EXPECT_EQ(j["triangles"], 12);
  EXPECT_EQ(j["lights"], 6);
  EXPECT_EQ(j["boundary_edges"], 0);
  EXPECT_NEAR(j["area"].get<double>(), 6.0, 1e-12);
  // Every face of a unit cube emits pi * Le * area.
  EXPECT_NEAR(j["emitted_power"][0].get<double>(), M_PI * 2 * 6, 1e-4);
  EXPECT_EQ(j["bbox_max"][0].get<double>() - j["bbox_min"][0].get<double>(), 1.0);
}

TEST(Cli, TextOutputWithoutJson) {
  RunResult r = run_pmlab({"scene", "--scene", "room"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("polygons"), std::string::npos);
  EXPECT_NE(r.out.find("boundary_edges"), std::string::npos);
}

TEST(Cli, HelpOnEverySubcommand) {
  for (auto args : {std::vector<std::string>{"--help"}, {"scene", "--help"}}) {
    RunResult r = run_pmlab(args);
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("--"), std::string::npos);
  }
  RunResult r = run_pmlab({"scene", "--help"});
  EXPECT_NE(r.out.find("--weld"), std::string::npos);
  EXPECT_NE(r.out.find("1e-06"), std::string::npos);  // defaults are shown
}

TEST(Cli, UsageErrorsExit2) {
  expect_failure(run_pmlab({}), 2, "subcommand");
  expect_failure(run_pmlab({"scene"}), 2, "--scene");
  expect_failure(run_pmlab({"scene", "--scene", "room", "--bogus"}), 2, "--bogus");
  expect_failure(run_pmlab({"scene", "--scene", "room", "--threads", "-1"}), 2, "--threads");
  expect_failure(run_pmlab({"scene", "--scene", "kitchen"}), 2, "cornell, room, furnace");
  expect_failure(run_pmlab({"scene", "--scene", "furnace:rho=2"}), 2, "rho");
  expect_failure(run_pmlab({"scene", "--scene", "furnace:colour=red"}), 2, "colour");
  expect_failure(run_pmlab({"scene", "--scene", "room", "--emitter", "nosuch=1"}), 2, "nosuch");
  expect_failure(run_pmlab({"scene", "--scene", "room", "--emitter", "x"}), 2, "MATERIAL=R");
  expect_failure(run_pmlab({"scene", "--scene", "room", "--albedo-scale", "-1"}), 2,
                 "--albedo-scale");
  expect_failure(run_pmlab({"scene", "--scene", "room", "--weld", "nan"}), 2, "--weld");
}

TEST(Cli, InputErrorsExit1WithFileAndLine) {
  expect_failure(run_pmlab({"scene", "--scene", "/nonexistent/scene.obj"}), 1,
                 "/nonexistent/scene.obj: cannot open");
  std::string obj = write_file("cli/nan.obj", std::string(kTriangle) + "v nan 0 0\nf 1 2 3\n");
  expect_failure(run_pmlab({"scene", "--scene", obj}), 1, obj + ":4: NaN coordinate");
  obj = write_file("cli/index.obj", std::string(kTriangle) + "f 1 2 9\n");
  expect_failure(run_pmlab({"scene", "--scene", obj}), 1, obj + ":4: vertex index 9 out of range");
  std::string ply = write_file("cli/scene.ply", "ply\n");
  expect_failure(run_pmlab({"scene", "--scene", ply}), 1, "unknown scene format");
  write_file("cli/neg.mtl", "newmtl a\nKd -1 0 0\n");
  obj = write_file("cli/neg.obj",
                   "mtllib neg.mtl\n" + std::string(kTriangle) + "usemtl a\nf 1 2 3\n");
  expect_failure(run_pmlab({"scene", "--scene", obj}), 1, "neg.mtl:2: negative Kd");
  std::string toml = write_file("cli/bad.toml", "[[mesh]]\nbuiltin = \"furnace\"\nrotate = 1\n");
  expect_failure(run_pmlab({"scene", "--scene", toml}), 1, toml + ":3");
  toml = write_file("cli/syntax.toml", "[[mesh]\n");
  expect_failure(run_pmlab({"scene", "--scene", toml}), 1, toml + ":1");
}

TEST(Cli, WarningsDoNotFailTheSummary) {
  std::string obj =
      write_file("cli/nomtl.obj", "mtllib gone.mtl\n" + std::string(kTriangle) + "f 1 2 3\n");
  RunResult r = run_pmlab({"scene", "--scene", obj, "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("gone.mtl"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(r.out)["polygons"], 1);

  write_file("cli/bright.mtl", "newmtl a\nKd 1.5 0.5 0.5\n");
  obj = write_file("cli/bright.obj",
                   "mtllib bright.mtl\n" + std::string(kTriangle) + "usemtl a\nf 1 2 3\n");
  r = run_pmlab({"scene", "--scene", obj});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("above 1"), std::string::npos);
}

TEST(Cli, EmitterAndAlbedoScale) {
  PMLAB_REQUIRE_SHARED(dir);
  std::string box = dir + "/scenes/cornell-box-measured/cornell_box.obj";
  RunResult r = run_pmlab({"scene", "--scene", box, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["lights"], 0);  // the MTL marks no emitter
  r = run_pmlab(
      {"scene", "--scene", box, "--json", "--emitter", "light=20", "--albedo-scale", "0.8"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["lights"], 1);
  // The light quad is 130 x 105 mm: power = pi * 20 * area.
  EXPECT_NEAR(j["emitted_power"][1].get<double>(), M_PI * 20 * 130 * 105,
              0.01 * M_PI * 20 * 130 * 105);
}

TEST(Scene, TracingRefusesNoEmitterAndAlbedoAboveOne) {
  std::string obj = write_file("trace/dark.obj", std::string(kTriangle) + "f 1 2 3\n");
  EXPECT_THROW(check_traceable(load_scene(obj)), InputError);
  EXPECT_NO_THROW(check_traceable(load_scene("cornell")));
  SceneOptions bright;
  bright.albedo_scale = 1.5;  // white 0.725 -> 1.09
  Scene scene = load_scene("cornell", bright);
  EXPECT_FALSE(scene.warnings.empty());
  EXPECT_THROW(check_traceable(scene), InputError);
  SceneOptions lit;
  lit.emitters.push_back(parse_emitter("default=1,2,3"));
  EXPECT_NO_THROW(check_traceable(load_scene(obj, lit)));
  EXPECT_EQ(parse_emitter("a=b=0.5").material, "a=b");
  EXPECT_EQ(parse_emitter("w=2").radiance, Rgb(2, 2, 2));
  EXPECT_THROW(parse_emitter("w=1,2"), UsageError);
}

}  // namespace
}  // namespace pmlab
