// `--index plugin:path=...` as a user gives it: the example plugin
// (build/pmlab-plugin-example.so) answers like brute force in pmlab knn and
// like jensen in pmlab irradiance, runs in a sweep, lists its parameters, and
// every failure mode exits 1 or 2 with a message, never a signal, leaving no
// output behind (the broken plugins: tests/indexes/broken_plugin.cpp).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "test_util.h"

namespace fs = std::filesystem;

namespace pmlab {
namespace {

using test::run_pmlab;
using test::RunResult;
using Args = std::vector<std::string>;

const std::string kExample = PMLAB_PLUGIN_EXAMPLE;
const std::string kSpec = "plugin:path=" + kExample;

std::string broken(const std::string& mode) {
  return std::string("plugin:path=") + PMLAB_TEST_PLUGIN_DIR + "/pmlab-plugin-broken-" + mode +
         ".so";
}

Args operator+(Args a, const Args& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

Args knn(const std::string& index, const std::string& out) {
  return {"knn", "--index", index,   "--points", "random:2000", "--queries", "random:50",
          "--k", "10",      "--out", out};
}

TEST(PluginCli, KnnAnswersLikeBrute) {
  const std::string dir = test::fresh_dir("plugin-knn");
  RunResult r = run_pmlab(knn("brute", dir + "/brute.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string want = test::read_file(dir + "/brute.csv");
  ASSERT_GT(std::count(want.begin(), want.end(), '\n'), 500);  // 50 queries x 10 ranks
  // Random float points: no ties, so the (dist2, id)-sorted files are equal.
  for (const std::string extra : {"", ",axis=none", ",axis=z,partial=0"}) {
    r = run_pmlab(knn(kSpec + extra, dir + "/plugin.csv") + Args{"--json", "--threads", "2"});
    ASSERT_EQ(r.exit_code, 0) << extra << ": " << r.err;
    EXPECT_EQ(test::read_file(dir + "/plugin.csv"), want) << extra;
    const nlohmann::json res = nlohmann::json::parse(r.out)["results"][0];
    EXPECT_EQ(res["index"], "plugin");
    EXPECT_EQ(res["spec"].get<std::string>().rfind(kSpec + ",axis=", 0), 0u) << res["spec"];
    EXPECT_TRUE(res["recall"].is_null());  // exact
    EXPECT_TRUE(res["nodes_visited_mean"].is_null());
    EXPECT_GT(res["memory_bytes"].get<double>(), 0);
  }
}

TEST(PluginCli, IrradianceAnswersLikeJensen) {
  const std::string dir = test::fresh_dir("plugin-irr");
  const std::string q = dir + "/q.csv";
  RunResult r = run_pmlab({"samples", "--scene", "cornell", "--n", "40", "--alpha", "30",
                           "--edge-dist", "0.01", "--out", q});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string& index : {std::string("jensen"), kSpec}) {
    r = run_pmlab({"irradiance", "--scene", "cornell", "--photons", "2e4", "--queries", q,
                   "--index", index, "--out", dir + "/" + index.substr(0, 6) + ".csv"});
    ASSERT_EQ(r.exit_code, 0) << index << ": " << r.err;
  }
  const std::string want = test::read_file(dir + "/jensen.csv");
  EXPECT_NE(want.find("e_r"), std::string::npos);
  EXPECT_EQ(test::read_file(dir + "/plugin.csv"), want);
}

TEST(PluginCli, RunsInASweep) {
  const std::string cfg = test::write_file("plugin/s.toml", R"(name = "s"
kind = "index"
repetitions = 1
[fixed]
points = 1000
queries = 20
[build]
index = [")" + kSpec + R"(,axis=x", "brute"]
[query]
k = [1, 8]
)");
  const std::string out = test::fresh_dir("plugin-sweep");
  RunResult r = run_pmlab({"sweep", cfg, "--out", out, "--json", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["run"], 4);
  const std::string csv = test::read_file(out + "/s.csv");
  std::istringstream lines(csv);
  int with_plugin = 0, rows = -1;
  for (std::string l; std::getline(lines, l); ++rows)
    with_plugin += l.find("\"" + kSpec + ",axis=x\"") != std::string::npos;
  EXPECT_EQ(rows, 4);
  EXPECT_EQ(with_plugin, 2) << csv;  // the spec as given: it makes the same index
  // Its query parameters as the sweep's index_query, resumed from that spec.
  const std::string cfg2 = test::write_file("plugin/q.toml", R"(name = "q"
kind = "index"
repetitions = 1
[fixed]
points = 500
queries = 10
k = 4
index = ")" + kSpec + R"("
[query]
index_query = ["plugin:partial=0", "plugin:partial=1"]
)");
  r = run_pmlab({"sweep", cfg2, "--out", out, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["run"], 2);
  // A broken plugin fails the sweep with its message, not a signal.
  const std::string cfg3 = test::write_file("plugin/b.toml", R"(name = "b"
kind = "index"
repetitions = 1
[fixed]
points = 500
queries = 10
index = ")" + broken("abi") + R"("
)");
  r = run_pmlab({"sweep", cfg3, "--out", out});
  EXPECT_EQ(r.signal, 0);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("plugin ABI version 42"), std::string::npos) << r.err;
}

TEST(PluginCli, ListShowsItsParameters) {
  RunResult r = run_pmlab({"knn", "--list", "--json", "--index", kSpec});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json list = nlohmann::json::parse(r.out)["backends"];
  const nlohmann::json* plugin = nullptr;
  for (const auto& b : list) {
    EXPECT_NE(b["spec"], "plugin");  // not listed without a path
    if (b["spec"] == kSpec) plugin = &b;
  }
  ASSERT_NE(plugin, nullptr) << r.out;
  EXPECT_EQ((*plugin)["name"], "plugin");
  EXPECT_EQ((*plugin)["exact"], true);
  ASSERT_EQ((*plugin)["build"].size(), 2u);
  EXPECT_EQ((*plugin)["build"][0]["key"], "path");
  EXPECT_EQ((*plugin)["build"][1]["key"], "axis");
  EXPECT_EQ((*plugin)["build"][1]["default"], "auto");
  ASSERT_EQ((*plugin)["query"].size(), 1u);
  EXPECT_EQ((*plugin)["query"][0]["key"], "partial");
  EXPECT_EQ((*plugin)["query"][0]["type"], "unsigned");
  EXPECT_FALSE((*plugin)["query"][0]["doc"].get<std::string>().empty());
  // The text form too, and a plugin that cannot be loaded fails the listing.
  r = run_pmlab({"knn", "--list", "--index", kSpec});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("query partial=1"), std::string::npos) << r.out;
  r = run_pmlab({"knn", "--list", "--index", broken("no_destroy")});
  EXPECT_EQ(r.exit_code, 1) << r.err;
}

// Exit code, message, nothing on stdout, no file in the output directory.
void expect_failure(const std::string& index, int code, const std::string& message) {
  const fs::path dir = test::fresh_dir("plugin-fail");
  RunResult r = run_pmlab(knn(index, (dir / "n.csv").string()));
  EXPECT_EQ(r.signal, 0) << index;
  EXPECT_EQ(r.exit_code, code) << index << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << index << "\nstderr: " << r.err;
  EXPECT_TRUE(r.out.empty()) << index << "\nstdout: " << r.out;
  EXPECT_TRUE(fs::is_empty(dir)) << index << ": left a file behind";
}

TEST(PluginCli, EachFailureModeExitsWithAMessage) {
  expect_failure("plugin", 2, "path is required");
  expect_failure("plugin:path=pmlab-plugin-example.so", 2, "is not absolute");
  expect_failure("plugin:path=/nonexistent/x.so", 1, "No such file or directory");
  expect_failure("plugin:path=" + std::string(PMLAB_SOURCE_DIR) + "/README.md", 1,
                 "cannot load it");
  expect_failure(broken("no_destroy"), 1, "no function pmlab_index_destroy");
  expect_failure(broken("abi"), 1, "built for plugin ABI version 42, this pmlab's is");
  expect_failure(broken("factory_throws"), 1, "the factory is broken on purpose");
  expect_failure(broken("factory_null"), 1, "pmlab_index_create made no index");
  expect_failure(broken("search_throws"), 1, "knn failed: knn is broken on purpose");
  expect_failure(kSpec + ",bogus=1", 2, "unknown parameter 'bogus' for plugin (known: path, axis");
  expect_failure(kSpec + ",axis=w", 2, "axis = 'w'");
  expect_failure(kSpec + ",partial=2", 2, "partial = 2: 0 or 1");
}

}  // namespace
}  // namespace pmlab
