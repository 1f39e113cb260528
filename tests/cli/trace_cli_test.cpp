// pmlab trace as a user runs it: the JSON of the CLI contract, the photon
// file and its reuse with --photons-in, and every bad input with its exit code
// and no output file left behind.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstring>
#include <filesystem>

#include "photon/photon_file.h"
#include "scene/scene.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace pmlab {
namespace {

using test::expect_failure;
using test::run_pmlab;
using test::RunResult;
using test::write_file;

TEST(TraceCli, JsonHasTheContractKeysAndTheFileIsWritten) {
  const std::string out = test::fresh_dir("trace-json") + "/photons.pmph";
  RunResult r = run_pmlab({"trace", "--scene", "cornell", "--photons", "5e3", "--seed", "3",
                           "--out", out, "--json", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["command"], "trace");
  EXPECT_EQ(j["threads"], 2);
  EXPECT_EQ(j["scene"], "cornell");
  EXPECT_EQ(j["photons"], 5000);
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["map"], "indirect");
  for (const char* phase : {"load", "trace", "total"})
    EXPECT_TRUE(j["time_s"][phase].is_number()) << phase;
  for (const char* key : {"emitted", "stored", "rays", "depth_capped", "escaped"})
    EXPECT_TRUE(j[key].is_number_unsigned()) << key;
  for (const char* key : {"photons_per_s", "rays_per_s", "paths_per_s"})
    EXPECT_GT(j[key].get<double>(), 0) << key;
  EXPECT_EQ(j["emitted_power"].size(), 3u);
  EXPECT_EQ(j["stored_power"].size(), 3u);
  EXPECT_GE(j["stored"].get<uint64_t>(), 5000u);
  EXPECT_GT(j["rays"].get<uint64_t>(), j["emitted"].get<uint64_t>());
  EXPECT_NE(r.err.find("photons stored"), std::string::npos) << r.err;  // the summary

  // The file holds what the JSON says, for this scene only.
  TraceParams params;
  TraceResult file = read_photon_file(out, load_scene("cornell").mesh, &params);
  EXPECT_EQ(file.stats.stored, j["stored"].get<uint64_t>());
  EXPECT_EQ(file.stats.emitted, j["emitted"].get<uint64_t>());
  EXPECT_EQ(params.seed, 3u);

  // The same photons with one thread and without a file.
  RunResult one = run_pmlab({"trace", "--scene", "cornell", "--photons", "5000", "--seed", "3",
                             "--json", "--threads", "1"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  nlohmann::json j1 = nlohmann::json::parse(one.out);
  EXPECT_EQ(j1["emitted"], j["emitted"]);
  EXPECT_EQ(j1["stored_power"], j["stored_power"]);
}

TEST(TraceCli, PhotonsInReusesTheFileAndChecksTheFlags) {
  const std::string dir = test::fresh_dir("trace-in");
  const std::string file = dir + "/p.pmph";
  ASSERT_EQ(
      run_pmlab({"trace", "--scene", "room", "--photons", "2000", "--map", "global", "--out", file})
          .exit_code,
      0);
  RunResult r = run_pmlab({"trace", "--scene", "room", "--photons-in", file, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["photons"], 2000);
  EXPECT_EQ(j["map"], "global");
  EXPECT_EQ(j["photons_in"], file);
  EXPECT_GE(j["stored"].get<uint64_t>(), 2000u);
  // Flags that agree with the file are accepted; others are usage errors.
  EXPECT_EQ(run_pmlab({"trace", "--scene", "room", "--photons-in", file, "--photons", "2e3",
                       "--map", "global", "--seed", "1"})
                .exit_code,
            0);
  expect_failure(run_pmlab({"trace", "--scene", "room", "--photons-in", file, "--seed", "2"}), 2,
                 "--seed 2 differs from the 1");
  expect_failure(run_pmlab({"trace", "--scene", "room", "--photons-in", file, "--photons", "100"}),
                 2, "--photons 100 differs");
  expect_failure(run_pmlab({"trace", "--scene", "room", "--photons-in", file, "--map", "indirect"}),
                 2, "--map indirect differs");
  expect_failure(run_pmlab({"trace", "--scene", "room", "--photons-in", file, "--max-depth", "3"}),
                 2, "--max-depth 3 differs");
  // Another scene, or the same one with other materials.
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--photons-in", file}), 1,
                 file + ": photon file of another scene");
  expect_failure(
      run_pmlab({"trace", "--scene", "room", "--albedo-scale", "0.5", "--photons-in", file}), 1,
      "another scene");
}

TEST(TraceCli, UsageErrorsExitTwo) {
  const std::string dir = test::fresh_dir("trace-usage");
  const std::string out = dir + "/p.pmph";
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--photons", "0", "--out", out}), 2,
                 "--photons must be at least 1");
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--map", "direct", "--out", out}), 2,
                 "--map");
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--photons", "-5", "--out", out}), 2,
                 "--photons");
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--photons", "1.5", "--out", out}), 2,
                 "--photons");
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--max-depth", "-1", "--out", out}), 2,
                 "--max-depth");
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--batch", "0", "--out", out}), 2,
                 "--batch");
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(TraceCli, InputErrorsExitOneAndLeaveNoFile) {
  const std::string dir = test::fresh_dir("trace-input");
  const std::string out = dir + "/p.pmph";
  const std::string dark =
      write_file("trace-input-dark.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  expect_failure(run_pmlab({"trace", "--scene", dark, "--out", out}), 1, "no emitting polygon");
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--albedo-scale", "3", "--out", out}), 1,
                 "above 1");
  // Refused up front, with the estimate.
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--photons", "1e15", "--out", out}), 1,
                 "--photons 1000000000000000 needs about 40.0 PB (40 B per photon), ");
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--photons-in", dark, "--out", out}), 1,
                 dark + ": not a photon file");
  EXPECT_TRUE(fs::is_empty(dir));
  // An existing output is left as it was.
  write_file("trace-input-keep.pmph", "old");
  const std::string keep = test::temp_dir() + "/trace-input-keep.pmph";
  expect_failure(run_pmlab({"trace", "--scene", dark, "--out", keep}), 1, "no emitting polygon");
  EXPECT_EQ(test::read_file(keep), "old");
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--out", dir + "/no/such/dir/p.pmph"}),
                 1, "no/such/dir");
}

}  // namespace
}  // namespace pmlab
