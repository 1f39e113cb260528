#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "study/sweep.h"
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

// A job array's form: shards run apart, then --join checks that every point
// is in exactly one CSV and writes the one-process CSV's rows in point order.
TEST(SweepCli, JoinShardsIntoOneCsvInPointOrder) {
  const std::string cfg = test::write_file("cli/j.toml", kConfig);
  const std::string dir = test::fresh_dir("cli_join");
  std::vector<std::string> csvs;
  for (const char* shard : {"0/3", "1/3", "2/3"}) {
    const std::string out = dir + "/shard" + std::string(1, shard[0]);
    test::RunResult r = run_pmlab({"sweep", cfg, "--out", out, "--shard", shard, "--threads", "1"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    csvs.push_back(out + "/c.csv");
  }
  // Given in any order; the rows come out by point number.
  std::vector<std::string> args = {"sweep", cfg,      "--out", dir + "/all", "--json", "--threads",
                                   "1",     "--join", csvs[2], csvs[0],      csvs[1]};
  test::RunResult r = run_pmlab(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["points"], 6);
  EXPECT_EQ(j["csv"], dir + "/all/c.csv");
  const std::vector<std::string> joined = lines(test::read_file(dir + "/all/c.csv"));
  ASSERT_EQ(joined.size(), 7u);
  EXPECT_EQ(joined[0], lines(test::read_file(csvs[0]))[0]);  // the header
  for (size_t point = 0; point < 6; ++point) {
    // Point p is the (p / 3 + 1)-th row of shard p % 3, copied as written.
    EXPECT_EQ(joined[point + 1], lines(test::read_file(csvs[point % 3]))[point / 3 + 1]) << point;
  }
  // Refused, writing nothing: the output exists; a shard missing (the
  // points named); a shard twice; a CSV of another config; with --shard.
  r = run_pmlab(args);
  test::expect_failure(r, 2, "c.csv: exists");
  r = run_pmlab(
      {"sweep", cfg, "--out", dir + "/two", "--threads", "1", "--join", csvs[0], csvs[1]});
  test::expect_failure(r, 1, "2 of 6 points of " + cfg + " are in no file given (2, 5)");
  r = run_pmlab({"sweep", cfg, "--out", dir + "/dup", "--threads", "1", "--join", csvs[0], csvs[1],
                 csvs[2], csvs[1]});
  test::expect_failure(r, 1, csvs[1] + ":2: point 1 again (also " + csvs[1] + ":2)");
  std::string other_config = kConfig;
  other_config.replace(other_config.find("points = 1000"), 13, "points = 2000");
  const std::string other = test::write_file("cli/j2.toml", other_config);
  r = run_pmlab({"sweep", other, "--out", dir + "/other", "--threads", "1", "--join", csvs[0],
                 csvs[1], csvs[2]});
  test::expect_failure(r, 1, csvs[0] + ":2: a row of no point of " + other);
  // Shards that ran on one thread are not the points of a run on two.
  r = run_pmlab({"sweep", cfg, "--out", dir + "/t2", "--threads", "2", "--join", csvs[0]});
  test::expect_failure(r, 1, csvs[0] + ":2: a row of no point of " + cfg);
  r = run_pmlab({"sweep", cfg, "--out", dir + "/s", "--shard", "1/2", "--join", csvs[0]});
  test::expect_failure(r, 2, "--join writes a new CSV from finished shards");
  for (const char* d : {"/two", "/dup", "/other", "/t2", "/s"})
    EXPECT_FALSE(fs::exists(dir + d + "/c.csv"));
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

// A point's bad value is refused naming its TOML key, file and line, not
// the flag a library's ParamError would become in other commands.
TEST(SweepCli, PointErrorsNameTheKeyFileAndLine) {
  const std::string cfg = test::write_file("cli/k0.toml",
                                           "name = \"b\"\nkind = \"scene\"\n[fixed]\n"
                                           "photons = 100\n[query]\nk = [10, 0]\n");
  for (bool dry : {true, false}) {
    std::vector<std::string> args = {"sweep", cfg, "--out", test::temp_dir() + "/k0_out"};
    if (dry) args.push_back("--dry-run");
    test::RunResult r = run_pmlab(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.rfind("pmlab: " + cfg + ":6: k = 0: must be at least 1 (point ", 0), 0u)
        << r.err;
    EXPECT_EQ(r.err.find("--k"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(test::temp_dir() + "/k0_out"));
}

TEST(SweepCli, DescribeListsEveryRegisteredKind) {
  test::RunResult r = run_pmlab({"sweep", "--describe"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string& kind : sweep_kinds()) {
    EXPECT_NE(r.out.find("kind = \"" + kind + "\": "), std::string::npos) << kind;
    // Every parameter and column of the kind is in its block.
    const std::unique_ptr<SweepKind> k = make_sweep_kind(kind);
    const std::string block = r.out.substr(r.out.find("kind = \"" + kind + "\""));
    for (const ParamDef& d : k->params())
      EXPECT_NE(r.out.find("  " + d.name + " "), std::string::npos) << kind << " " << d.name;
    for (const std::string& c : sweep_columns(*k))
      EXPECT_NE(block.find(c), std::string::npos) << kind << " " << c;
  }
  EXPECT_NE(r.out.find("20000 (CLI default 100000)"), std::string::npos) << r.out;

  r = run_pmlab({"sweep", "--describe", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["kinds"].size(), sweep_kinds().size());
  for (size_t i = 0; i < sweep_kinds().size(); ++i) {
    const nlohmann::json& k = j["kinds"][i];
    EXPECT_EQ(k["name"], sweep_kinds()[i]);
    EXPECT_FALSE(k["description"].get<std::string>().empty());
    const std::unique_ptr<SweepKind> kind = make_sweep_kind(sweep_kinds()[i]);
    EXPECT_EQ(k["params"].size() + j["common"].size(), kind->params().size());
    EXPECT_EQ(k["timings"].size(), kind->timings().size());
    EXPECT_EQ(k["figures"].size(), kind->figures().size());
    for (const nlohmann::json& p : k["params"]) {
      for (const char* key : {"name", "type", "default", "role", "doc"})
        EXPECT_TRUE(p.contains(key)) << p.dump();
      EXPECT_TRUE(p["role"] == "build" || p["role"] == "query") << p.dump();
      EXPECT_TRUE(p["type"] == "int" || p["type"] == "float" || p["type"] == "string" ||
                  p["type"] == "bool")
          << p.dump();
    }
  }
  const nlohmann::json& scene = j["kinds"][1];
  ASSERT_EQ(scene["name"], "scene");
  const nlohmann::json& photons = scene["params"][1];
  EXPECT_EQ(photons.dump(), nlohmann::json::parse(R"({"name": "photons", "type": "int",
      "default": 20000, "cli_default": 100000, "role": "build", "doc": ")" +
                                                  photons["doc"].get<std::string>() + "\"}")
                                .dump());
  EXPECT_EQ(j["common"][0]["name"], "repetitions");
  EXPECT_EQ(j["common"][0]["default"], 3);

  r = run_pmlab({"sweep", "--describe", "scene", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["kinds"].size(), 1u);
  test::expect_failure(run_pmlab({"sweep", "--describe", "nope"}), 2,
                       "unknown sweep kind 'nope' (known: index, scene, cachesim)");
}

// --describe's defaults are what a config without the key runs (--dry-run's
// first point), for every kind: the table is the one place they are stated.
TEST(SweepCli, DescribeDefaultsAreWhatAConfigWithoutTheKeyRuns) {
  test::RunResult r = run_pmlab({"sweep", "--describe", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const nlohmann::json& k : j["kinds"]) {
    const std::string name = k["name"];
    const std::string cfg = test::write_file("cli/defaults_" + name + ".toml",
                                             "name = \"d\"\nkind = \"" + name + "\"\n");
    test::RunResult dry = run_pmlab({"sweep", cfg, "--dry-run", "--threads", "3"});
    ASSERT_EQ(dry.exit_code, 0) << dry.err;
    const std::string first = lines(dry.out).at(0);  // "0: name=value name=value ..."
    ASSERT_EQ(first.rfind("0: ", 0), 0u) << first;
    std::map<std::string, std::string> shown;
    std::istringstream words(first.substr(3));
    for (std::string w; words >> w;) shown[w.substr(0, w.find('='))] = w.substr(w.find('=') + 1);
    nlohmann::json params = k["params"];
    for (const nlohmann::json& p : j["common"]) params.push_back(p);
    EXPECT_EQ(params.size(), shown.size()) << name;
    for (const nlohmann::json& p : params) {
      const std::string key = p["name"];
      ASSERT_EQ(shown.count(key), 1u) << name << " " << key;
      const std::string& text = shown[key];
      const nlohmann::json& d = p["default"];
      if (key == "threads") {
        EXPECT_EQ(d, 0);       // pmlab sweep's --threads
        EXPECT_EQ(text, "3");  // as given
      } else if (d.is_null()) {
        EXPECT_EQ(text, "none") << name << " " << key;
      } else if (d.is_string()) {
        EXPECT_EQ(text, d.get<std::string>()) << name << " " << key;
      } else if (d.is_boolean()) {
        EXPECT_EQ(text, d.get<bool>() ? "true" : "false") << name << " " << key;
      } else if (p["type"] == "int") {
        EXPECT_EQ(text, std::to_string(d.get<long long>())) << name << " " << key;
      } else {
        EXPECT_EQ(std::stod(text), d.get<double>()) << name << " " << key;
      }
    }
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
