// Data sets through the CLI: pmlab knn --scene with photons:/surface:
// sources, its ground-truth cache, and the index sweep's data parameters.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "base/csv.h"
#include "photon/photon_file.h"
#include "study/dataset.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::expect_failure;
using test::run_pmlab;

TEST(DatasetCli, ScenesSourcesNeedAScene) {
  expect_failure(run_pmlab({"knn", "--index", "brute", "--points", "photons:100", "--queries",
                            "random:5", "--k", "3"}),
                 2, "--points photons:100 needs --scene");
  expect_failure(run_pmlab({"knn", "--index", "brute", "--points", "random:100", "--queries",
                            "surface:5", "--k", "3"}),
                 2, "--queries surface:5 needs --scene");
  expect_failure(run_pmlab({"knn", "--index", "brute", "--points", "photon:100", "--queries",
                            "random:5", "--k", "3", "--scene", "cornell"}),
                 2, "unknown point source 'photon:'");
  expect_failure(run_pmlab({"knn", "--index", "brute", "--points", "photons:0", "--queries",
                            "random:5", "--k", "3", "--scene", "cornell"}),
                 2, "photons:N[:seed] needs an integer N in 1..1000000000");
  expect_failure(run_pmlab({"knn", "--index", "brute", "--points", "photons:100", "--queries",
                            "random:5", "--k", "3", "--scene", "nosuch"}),
                 2, "not a built-in scene");
  // Refused up front with the estimate, before any tracing.
  expect_failure(run_pmlab({"knn", "--index", "brute", "--points", "photons:100000000", "--queries",
                            "random:5", "--k", "3", "--scene", "cornell", "--max-memory", "1G"}),
                 1, "--points photons:100000000 and --queries random:5 needs about");
}

// photons:N are the positions pmlab trace stores for the same scene and seed.
TEST(DatasetCli, PhotonsEqualTracesPhotonFile) {
  const std::string dir = test::fresh_dir("dataset_trace");
  const std::string file = dir + "/p.pmph";
  test::RunResult r = run_pmlab({"trace", "--scene", "cornell", "--photons", "2000", "--seed", "3",
                                 "--out", file, "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto scene = load_data_scene("cornell");
  const TraceResult traced = read_photon_file(file, scene->scene.mesh, nullptr);
  const std::vector<Vec3f> points =
      load_point_source(parse_point_source("photons:2000:3"), 1, scene.get());
  ASSERT_EQ(points.size(), 2000u);
  ASSERT_GE(traced.photons.size(), points.size());
  for (size_t i = 0; i < points.size(); ++i) ASSERT_EQ(points[i], traced.photons[i].position) << i;
}

TEST(DatasetCli, KnnRecordsTheDataSetAndCachesTheTruth) {
  const std::string cache = test::fresh_dir("dataset_knn_cache");
  const std::vector<std::string> args = {
      "knn",           "--index",      "flann-kdtree:trees=1,checks=8",
      "--points",      "photons:3000", "--queries",
      "surface:200:5", "--scene",      "cornell",
      "--k",           "10",           "--json",
      "--cache-dir",   cache};
  test::RunResult r = run_pmlab(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["n"], 3000);
  EXPECT_EQ(j["queries"], 200);
  EXPECT_EQ(j["data"]["points"]["source"], "photons:3000");
  EXPECT_EQ(j["data"]["points"]["kind"], "photons");
  EXPECT_EQ(j["data"]["points"]["seed"], 1);
  EXPECT_EQ(j["data"]["queries"]["kind"], "surface");
  EXPECT_EQ(j["data"]["queries"]["seed"], 5);
  EXPECT_EQ(j["data"]["scene"], "cornell");
  EXPECT_EQ(j["truth"]["cache"], "miss");
  const std::string path = j["truth"]["path"];
  EXPECT_EQ(path.rfind(cache, 0), 0u) << path;
  const double recall = j["results"][0]["recall"];
  EXPECT_GT(recall, 0.0);
  EXPECT_LE(recall, 1.0);

  // The second run reads the file; a smaller k is its prefix.
  r = run_pmlab(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["truth"]["cache"], "hit");
  EXPECT_EQ(j["truth"]["path"], path);
  std::vector<std::string> smaller = args;
  smaller[10] = "4";
  r = run_pmlab(smaller);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["truth"]["cache"], "hit");

  // Tampered: detected, said on stderr, recomputed.
  std::string bytes = test::read_file(path);
  bytes[bytes.size() - 1] ^= 1;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  r = run_pmlab(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["truth"]["cache"], "stale");
  EXPECT_NE(r.err.find("tampered"), std::string::npos) << r.err;

  // --no-cache: computed here, the file left alone; the same recall as brute's truth.
  std::vector<std::string> off = args;
  off.push_back("--no-cache");
  r = run_pmlab(off);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["truth"]["cache"], "off");
  EXPECT_TRUE(j["truth"]["path"].is_null());
  // Exact back ends only: no truth needed.
  r = run_pmlab({"knn", "--index", "jensen", "--points", "photons:500", "--queries", "surface:20",
                 "--scene", "cornell", "--k", "5", "--json", "--cache-dir", cache});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["truth"].is_null());
}

// The neighbours file of photons and surface queries equals brute's.
TEST(DatasetCli, ExactAnswersOnPhotonData) {
  const std::string dir = test::fresh_dir("dataset_exact");
  for (const char* index : {"brute", "jensen"}) {
    test::RunResult r =
        run_pmlab({"knn", "--index", index, "--points", "photons:2000", "--queries", "surface:50",
                   "--scene", "room", "--k", "8", "--out", dir + "/" + index + ".csv"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  auto dists = [](const std::string& path) {
    CsvReader csv(path);
    std::vector<std::pair<long, double>> out;
    while (csv.next()) out.push_back({long(csv.number(0)), csv.number(3)});
    std::sort(out.begin(), out.end());
    return out;
  };
  EXPECT_EQ(dists(dir + "/brute.csv"), dists(dir + "/jensen.csv"));
}

const char kPhotonSweep[] = R"(name = "ph"
kind = "index"
repetitions = 1
[fixed]
points = 2000
queries = 100
data = "photons"
scene = "cornell"
query_data = "surface"
[build]
index = ["jensen", "flann-kdtree:trees=1,checks=8"]
[query]
k = [5, 20]
)";

TEST(DatasetCli, SweepDescribesAndRunsPhotonData) {
  test::RunResult r = run_pmlab({"sweep", "--describe", "index"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* p : {"data", "scene", "query_data"})
    EXPECT_NE(r.out.find(std::string("\n  ") + p + " "), std::string::npos) << p << "\n" << r.out;

  const std::string cache = test::fresh_dir("dataset_sweep_cache");
  const std::string out = test::fresh_dir("dataset_sweep");
  const std::string cfg = test::write_file("dataset/ph.toml", kPhotonSweep);
  r = run_pmlab({"sweep", cfg, "--out", out, "--threads", "2"}, {"XDG_CACHE_HOME=" + cache});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  CsvReader csv(out + "/ph.csv");
  const size_t index = csv.column("index"), data = csv.column("data"),
               recall = csv.column("recall"), scene = csv.column("scene");
  size_t rows = 0, scored = 0;
  while (csv.next()) {
    ++rows;
    EXPECT_EQ(csv.text(data), "photons");
    EXPECT_EQ(csv.text(scene), "cornell");
    if (csv.text(index).rfind("flann-kdtree", 0) == 0) {
      ++scored;
      EXPECT_GT(csv.number(recall), 0);
      EXPECT_LE(csv.number(recall), 1);
    } else {
      EXPECT_EQ(csv.text(recall), "");
    }
  }
  EXPECT_EQ(rows, 4u);
  EXPECT_EQ(scored, 2u);
  EXPECT_TRUE(std::filesystem::is_directory(cache + "/pmlab/ground-truth"));
}

TEST(DatasetCli, SweepRefusesBadDataParameters) {
  auto config = [](const std::string& extra) {
    return test::write_file("dataset/bad.toml", std::string("name = \"b\"\nkind = \"index\"\n"
                                                            "[fixed]\nqueries = 1000\n") +
                                                    extra);
  };
  test::RunResult r = run_pmlab({"sweep", config("data = \"photons\"\n"), "--dry-run"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("scene"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is needed by data = photons"), std::string::npos) << r.err;
  r = run_pmlab(
      {"sweep", config("data = \"photons\"\nscene = \"cornell\"\nmaps = 2\n"), "--dry-run"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("must be 1 with data = photons"), std::string::npos) << r.err;
  r = run_pmlab({"sweep", config("data = \"uniform\"\n"), "--dry-run"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("must be random or photons"), std::string::npos) << r.err;
  r = run_pmlab({"sweep", config("query_data = \"surface\"\nscene = \"nosuch\"\n"), "--dry-run"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a built-in scene"), std::string::npos) << r.err;
  // The memory refusal counts the traced photon: fits as random points, not as photons.
  const std::string big = "points = 20000000\nscene = \"cornell\"\nindex = \"brute\"\n";
  r = run_pmlab({"sweep", config(big), "--dry-run", "--max-memory", "600M"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run_pmlab(
      {"sweep", config(big + "data = \"photons\"\n"), "--dry-run", "--max-memory", "600M"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("traced photon"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pmlab
