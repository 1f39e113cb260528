#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <set>
#include <sstream>
#include <thread>

#include "test_util.h"

namespace pmlab {
namespace {

namespace fs = std::filesystem;
using test::run_pmlab;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream s(text);
  for (std::string l; std::getline(s, l);) out.push_back(l);
  return out;
}

const char* kConfig = R"(name = "c"
kind = "index"
repetitions = 1
[fixed]
points = 1000
queries = 20
[build]
maps = [1, 2]
[query]
k = [1, 5, 9]
)";

TEST(SweepCli, RunsAndReportsJson) {
  const std::string cfg = test::write_file("cli/c.toml", kConfig);
  const std::string out = test::fresh_dir("cli_out");
  test::RunResult r = run_pmlab({"sweep", cfg, "--out", out, "--json", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["command"], "sweep");
  EXPECT_EQ(j["threads"], 1);
  EXPECT_EQ(j["run"], 6);
  EXPECT_EQ(j["skipped"], 0);
  EXPECT_EQ(j["builds"], 2);
  EXPECT_TRUE(j["time_s"]["total"].is_number());
  EXPECT_EQ(j["csv"], out + "/c.csv");
  EXPECT_EQ(lines(test::read_file(out + "/c.csv")).size(), 7u);
  nlohmann::json copy = nlohmann::json::parse(test::read_file(out + "/c.json"));
  EXPECT_EQ(copy["build"]["maps"].size(), 2u);
  // Again with --resume: nothing left to do.
  r = run_pmlab({"sweep", cfg, "--out", out, "--json", "--resume", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["skipped"], 6);
}

TEST(SweepCli, DryRunPrintsPointsAndWritesNothing) {
  const std::string cfg = test::write_file("cli/d.toml", kConfig);
  const std::string out = test::temp_dir() + "/dry_out";
  test::RunResult r = run_pmlab({"sweep", cfg, "--out", out, "--dry-run", "--shard", "1/2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> l = lines(r.out);
  ASSERT_EQ(l.size(), 4u);  // points 1, 3, 5 and the estimate
  EXPECT_EQ(l[0].rfind("1: ", 0), 0u);
  EXPECT_NE(l[0].find("maps=1"), std::string::npos);
  EXPECT_NE(l[0].find("k=5"), std::string::npos);
  EXPECT_NE(l[3].find("3 points of 6, estimated"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
}

TEST(SweepCli, BadInputExitCodes) {
  const std::string cfg = test::write_file("cli/e.toml", kConfig);
  test::RunResult r = run_pmlab({"sweep", test::temp_dir() + "/missing.toml"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.toml"), std::string::npos);
  r = run_pmlab({"sweep", test::write_file("cli/bad.toml",
                                           "name = \"b\"\nkind = \"index\"\n"
                                           "[build]\nleaf = [1]\n")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.toml:4: [build] leaf: unknown parameter"), std::string::npos);
  r = run_pmlab({"sweep",
                 test::write_file("cli/bad2.toml",
                                  "name = \"b\"\nkind = \"index\"\n"
                                  "[build]\nindex = [\"nope\"]\n"),
                 "--dry-run"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope"), std::string::npos);
  for (const char* shard : {"2/2", "1", "a/b", "-1/2", "0/0"}) {
    r = run_pmlab({"sweep", cfg, "--shard", shard, "--dry-run"});
    EXPECT_EQ(r.exit_code, 2) << shard;
    EXPECT_NE(r.err.find("--shard"), std::string::npos);
  }
  const std::string file = test::write_file("cli/plain", "x");
  r = run_pmlab({"sweep", cfg, "--out", file});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(file), std::string::npos);
}

// The environment columns: the caches column describes every level; a bad
// PMLAB_CACHES is a usage error that writes nothing, even with --dry-run.
TEST(SweepCli, CachesColumnAndBadPmlabCaches) {
  const std::string cfg = test::write_file("cli/caches.toml", kConfig);
  const std::string out = test::fresh_dir("cli_caches");
  test::RunResult r =
      run_pmlab({"sweep", cfg, "--out", out, "--threads", "1"}, {"PMLAB_CACHES=L2=2M/64/16"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> l = lines(test::read_file(out + "/c.csv"));
  ASSERT_EQ(l.size(), 7u);
  EXPECT_NE(l[0].find(",l1d,l2,l3,cache_source,caches,compiler,"), std::string::npos) << l[0];
  EXPECT_NE(l[1].find(",2097152,"), std::string::npos) << l[1];
  EXPECT_NE(l[1].find(";L2:2M/64B/16w/env;L3:"), std::string::npos) << l[1];
  const std::string bad_out = test::temp_dir() + "/cli_caches_bad";
  for (bool dry : {false, true}) {
    std::vector<std::string> args = {"sweep", cfg, "--out", bad_out};
    if (dry) args.push_back("--dry-run");
    r = run_pmlab(args, {"PMLAB_CACHES=L2=big"});
    test::expect_failure(r, 2, "PMLAB_CACHES: cannot read 'L2=big'");
    EXPECT_FALSE(fs::exists(bad_out));
  }
}

// Waits until the CSV holds at least `rows` rows (header excluded).
bool wait_rows(const std::string& csv, size_t rows) {
  for (int i = 0; i < 3000; ++i) {
    if (lines(test::read_file(csv)).size() >= rows + 1) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(SweepCli, ResumeAfterSigintAndSigkill) {
  // 24 points of a few tens of ms each.
  const std::string cfg = test::write_file("cli/k.toml", R"(name = "k"
kind = "index"
repetitions = 1
[fixed]
points = 1000
queries = 20000
threads = 1
[build]
seed = [1, 2, 3, 4, 5, 6]
[query]
k = [20, 21, 22, 23]
)");
  const std::string out = test::fresh_dir("kill_out");
  const std::string csv = out + "/k.csv";
  int pid = test::spawn_pmlab({"sweep", cfg, "--out", out});
  ASSERT_TRUE(wait_rows(csv, 1));
  ::kill(pid, SIGINT);
  test::RunResult r = test::wait_pmlab(pid);
  const size_t after_int = lines(test::read_file(csv)).size() - 1;

  pid = test::spawn_pmlab({"sweep", cfg, "--out", out, "--resume"});
  ASSERT_TRUE(wait_rows(csv, after_int + 1));
  ::kill(pid, SIGKILL);
  r = test::wait_pmlab(pid);
  EXPECT_EQ(r.signal, SIGKILL);

  r = run_pmlab({"sweep", cfg, "--out", out, "--resume", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["skipped"].get<int>(), 2);
  std::vector<std::string> rows = lines(test::read_file(csv));
  ASSERT_EQ(rows.size(), 25u);
  std::set<std::string> keys;
  for (size_t i = 1; i < rows.size(); ++i) keys.insert(rows[i].substr(0, rows[i].find(",\"\",")));
  EXPECT_EQ(keys.size(), 24u);  // no duplicate, none lost
  EXPECT_EQ(test::read_file(csv).back(), '\n');
}

}  // namespace
}  // namespace pmlab
