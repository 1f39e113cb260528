// pmlab knn as a user runs it: the JSON of the brief, the neighbours file
// against a brute force computed here, and every bad input with no output
// file left behind.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "base/csv.h"
#include "base/points_csv.h"
#include "indexes/registry.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace pmlab {
namespace {

using test::run_pmlab;
using test::RunResult;
using test::write_file;
using Answers = std::vector<std::vector<Neighbor>>;

// Integer and half coordinates keep every squared distance exact, so ties
// are exact and the file must list them by id.
std::vector<Vec3f> grid_points() {
  std::vector<Vec3f> p;
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 5; ++x) p.push_back(Vec3f(float(x), float(y), float(z)));
  p.push_back(p[7]);  // duplicates: equal distances, told apart by id
  p.push_back(p[30]);
  return p;
}

std::vector<Vec3f> grid_queries() {
  return {{0, 0, 0}, {1.5f, 1.5f, 1.5f}, {2, 1, 0}, {4.5f, 3, 3}, {-2, -1, 0.5f}, {2.5f, 0, 1}};
}

std::string points_csv(const std::vector<Vec3f>& points, const std::string& extra = "") {
  std::ostringstream s;
  s << "x,y,z" << (extra.empty() ? "" : ",region") << "\n";
  for (const Vec3f& p : points)
    s << p.x << "," << p.y << "," << p.z << (extra.empty() ? "" : ",") << extra << "\n";
  return s.str();
}

// The answer computed here, sorted as the file is: by (dist2, id).
Answers brute_force(const std::vector<Vec3f>& points, const std::vector<Vec3f>& queries, size_t k,
                    float r2max) {
  Answers answers;
  for (const Vec3f& q : queries) {
    std::vector<Neighbor> all;
    for (size_t i = 0; i < points.size(); ++i) {
      float d2 = length_squared(points[i] - q);
      if (d2 <= r2max) all.push_back({uint32_t(i), d2});
    }
    std::sort(all.begin(), all.end(), [](const Neighbor& a, const Neighbor& b) {
      return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.id < b.id);
    });
    all.resize(std::min(all.size(), k));
    answers.push_back(all);
  }
  return answers;
}

// Reads a neighbours CSV back, checking its header and that ranks count up from 0.
Answers read_neighbours(const std::string& path, size_t queries) {
  CsvReader csv(path);
  EXPECT_EQ(csv.columns(), (std::vector<std::string>{"query", "rank", "id", "dist2"}));
  Answers answers(queries);
  while (csv.next()) {
    size_t q = size_t(csv.integer(0));
    EXPECT_LT(q, queries);
    if (q >= queries) break;
    EXPECT_EQ(csv.integer(1), long(answers[q].size())) << "line " << csv.line();
    answers[q].push_back({uint32_t(csv.integer(2)), float(csv.number(3))});
  }
  return answers;
}

// Which of several points tied at the k-th distance a search returns is up to
// the back end, so: the distances rank by rank equal the brute force's, each
// id is a point at that distance, no id twice, and ties are listed by id.
void expect_same(const Answers& got, const Answers& want, const std::vector<Vec3f>& points,
                 const std::vector<Vec3f>& queries, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t q = 0; q < want.size(); ++q) {
    const std::string where = what + ", query " + std::to_string(q);
    ASSERT_EQ(got[q].size(), want[q].size()) << where;
    std::vector<uint32_t> ids;
    for (size_t r = 0; r < want[q].size(); ++r) {
      const Neighbor& n = got[q][r];
      EXPECT_EQ(n.dist2, want[q][r].dist2) << where << " rank " << r;
      ASSERT_LT(n.id, points.size()) << where;
      EXPECT_EQ(n.dist2, length_squared(points[n.id] - queries[q])) << where << " rank " << r;
      if (r > 0 && n.dist2 == got[q][r - 1].dist2) {
        EXPECT_LT(got[q][r - 1].id, n.id) << where << " rank " << r << ": ties by id";
      }
      ids.push_back(n.id);
    }
    std::sort(ids.begin(), ids.end());
    EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end()) << where << ": an id twice";
  }
}

struct GridFiles {
  std::string points = write_file("knn/points.csv", points_csv(grid_points(), "a"));
  std::string queries = write_file("knn/queries.csv", points_csv(grid_queries()));
};

std::vector<std::string> knn_args(const std::string& index, const std::string& points,
                                  const std::string& queries, const std::string& k) {
  return {"knn", "--index", index, "--points", points, "--queries", queries, "--k", k};
}

std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Runs with --out into an empty directory: the run must fail with `code` and
// `message` on stderr, nothing on stdout, and leave the directory empty.
void expect_failure(const std::vector<std::string>& args, int code, const std::string& message) {
  fs::path dir = fs::path(test::fresh_dir("knn-fail"));
  std::vector<std::string> all = args;
  if (std::find(all.begin(), all.end(), "--out") == all.end())
    all = all + std::vector<std::string>{"--out", (dir / "n.csv").string()};
  RunResult r = run_pmlab(all);
  std::string shown;
  for (const std::string& a : all) shown += " " + a;
  EXPECT_EQ(r.signal, 0) << shown;
  EXPECT_EQ(r.exit_code, code) << shown << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << shown << "\nstderr: " << r.err;
  EXPECT_TRUE(r.out.empty()) << shown << "\nstdout: " << r.out;
  EXPECT_TRUE(fs::is_empty(dir)) << shown << ": left a file behind";
}

TEST(KnnCli, JsonHasExactlyTheBriefsKeys) {
  RunResult r = run_pmlab(knn_args("brute", "random:300", "random:40:5", "6") +
                          std::vector<std::string>{"--json", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(r.out);
  std::vector<std::string> keys;
  for (const auto& [key, value] : j.items()) keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"command", "threads", "n", "queries", "k", "max_dist",
                                            "data", "truth", "time_s", "results"}));
  EXPECT_EQ(j["data"]["points"],
            (nlohmann::ordered_json{{"source", "random:300"}, {"kind", "random"}, {"seed", 1}}));
  EXPECT_EQ(j["data"]["queries"]["seed"], 5);
  EXPECT_TRUE(j["data"]["scene"].is_null());
  EXPECT_TRUE(j["truth"].is_null());  // brute is exact: no truth needed
  EXPECT_EQ(j["command"], "knn");
  EXPECT_EQ(j["threads"], 1);
  EXPECT_EQ(j["n"], 300);
  EXPECT_EQ(j["queries"], 40);
  EXPECT_EQ(j["k"], 6);
  EXPECT_TRUE(j["max_dist"].is_null());
  EXPECT_TRUE(j["time_s"]["load"].is_number());
  EXPECT_TRUE(j["time_s"]["total"].is_number());
  EXPECT_EQ(j["time_s"].size(), 2u);
  ASSERT_EQ(j["results"].size(), 1u);
  const auto& res = j["results"][0];
  keys.clear();
  for (const auto& [key, value] : res.items()) keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"index", "spec", "build_s", "query_mean_s",
                                            "query_median_s", "memory_bytes", "resident_bytes",
                                            "nodes_visited_mean", "distances_mean", "recall",
                                            "serialized"}));
  EXPECT_EQ(res["index"], "brute");
  EXPECT_EQ(res["spec"], "brute");
  for (const char* key : {"build_s", "query_mean_s", "query_median_s", "memory_bytes"})
    EXPECT_GE(res[key].get<double>(), 0) << key;
  EXPECT_TRUE(res["nodes_visited_mean"].is_null());  // brute has no nodes
  EXPECT_EQ(res["distances_mean"], 300.0);
  EXPECT_TRUE(res["recall"].is_null());  // exact
  EXPECT_EQ(res["serialized"], false);

  r = run_pmlab(knn_args("brute", "random:10", "random:3", "2") +
                std::vector<std::string>{"--json", "--max-dist", "0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["max_dist"], 0.5);
}

// ANN's searches run one at a time: on more than one thread its result says
// so, beside a concurrent back end's.
TEST(KnnCli, SerializedMarksAnnOnMoreThanOneThread) {
  for (const char* threads : {"1", "2"}) {
    RunResult r = run_pmlab(std::vector<std::string>{
        "knn", "--index", "ann", "--index", "nanoflann", "--points", "random:500", "--queries",
        "random:20:3", "--k", "5", "--json", "--threads", threads});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["results"].size(), 2u);
    EXPECT_EQ(j["results"][0]["index"], "ann");
    EXPECT_EQ(j["results"][0]["serialized"], std::string(threads) == "2") << threads;
    EXPECT_EQ(j["results"][1]["serialized"], false) << threads;
  }
}

TEST(KnnCli, OutMatchesAnIndependentBruteForce) {
  GridFiles files;
  fs::path dir = fs::path(test::fresh_dir("knn-out"));
  std::string out = (dir / "n.csv").string();
  RunResult r = run_pmlab(knn_args("brute", files.points, files.queries, "7") +
                          std::vector<std::string>{"--out", out, "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("brute"), std::string::npos);  // the table, without --json
  const Answers want = brute_force(grid_points(), grid_queries(), 7, INFINITY);
  EXPECT_EQ(want[1][6].dist2, 0.75f);  // 8 points tie at the 7th distance
  expect_same(read_neighbours(out, grid_queries().size()), want, grid_points(), grid_queries(),
              "brute");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);

  // Random points and queries: the same generator as the test's.
  r = run_pmlab(knn_args("brute", "random:500:3", "random:20", "4") +
                std::vector<std::string>{"--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<Vec3f> points = random_points(500, 3), queries = random_points(20, 2);
  expect_same(read_neighbours(out, 20), brute_force(points, queries, 4, INFINITY), points, queries,
              "random");
}

TEST(KnnCli, KLargerThanNReturnsEveryPoint) {
  std::string points = write_file("knn/five.csv", "x,y,z\n0,0,0\n1,0,0\n0,2,0\n0,0,3\n1,1,1\n");
  std::string out = (fs::path(test::fresh_dir("knn-big-k")) / "n.csv").string();
  RunResult r = run_pmlab(knn_args("brute", points, "random:4", "100") +
                          std::vector<std::string>{"--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("k = 100 > 5 points"), std::string::npos) << r.err;
  Answers got = read_neighbours(out, 4);
  for (const auto& a : got) EXPECT_EQ(a.size(), 5u);
  const std::vector<Vec3f> p = read_points_csv(points), q = random_points(4, 2);
  expect_same(got, brute_force(p, q, 100, INFINITY), p, q, "k > n");
}

TEST(KnnCli, MaxDistLimitsTheAnswers) {
  GridFiles files;
  std::string out = (fs::path(test::fresh_dir("knn-radius")) / "n.csv").string();
  RunResult r = run_pmlab(knn_args("brute", files.points, files.queries, "20") +
                          std::vector<std::string>{"--max-dist", "1.5", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Answers got = read_neighbours(out, grid_queries().size());
  for (const auto& a : got)
    for (const Neighbor& n : a) EXPECT_LE(n.dist2, 2.25f);
  Answers want = brute_force(grid_points(), grid_queries(), 20, 2.25f);
  EXPECT_TRUE(want[4].empty());  // the query outside the grid finds nothing
  EXPECT_LT(want[1].size(), 20u);
  expect_same(got, want, grid_points(), grid_queries(), "--max-dist 1.5");
  // A radius of 0 finds only coincident points: the query at the origin.
  r = run_pmlab(knn_args("brute", files.points, files.queries, "3") +
                std::vector<std::string>{"--max-dist", "0", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same(read_neighbours(out, grid_queries().size()),
              brute_force(grid_points(), grid_queries(), 3, 0), grid_points(), grid_queries(),
              "--max-dist 0");
}

TEST(KnnCli, HelpShowsDefaultsAndBackEnds) {
  RunResult r = run_pmlab({"knn", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const IndexBackend& b : index_backends())
    EXPECT_NE(r.out.find(b.name), std::string::npos) << b.name;
  for (const char* s : {"--index", "--points", "--queries", "--k", "--max-dist", "--out", "--json",
                        "--threads", "random:N[:seed]", "=inf"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

TEST(KnnCli, ListShowsEveryBackEndWithItsParameters) {
  RunResult r = run_pmlab({"knn", "--list", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  std::vector<std::string> listed;
  for (const auto& b : j["backends"]) {
    listed.push_back(b["name"]);
    for (const char* key : {"spec", "summary", "library", "exact", "concurrent", "build", "query"})
      EXPECT_TRUE(b.contains(key)) << b["name"] << ": " << key;
  }
  for (const IndexBackend& b : index_backends()) {
    if (b.needs_params) continue;
    EXPECT_NE(std::find(listed.begin(), listed.end(), b.name), listed.end()) << b.name;
  }
  auto flann = std::find(listed.begin(), listed.end(), "flann-kdtree") - listed.begin();
  const auto& f = j["backends"][flann];
  EXPECT_FALSE(f["exact"].get<bool>());
  EXPECT_EQ(f["build"][0]["key"], "trees");
  EXPECT_EQ(f["query"][0]["key"], "checks");
  EXPECT_EQ(f["query"][0]["default"], "32");

  r = run_pmlab({"knn", "--list"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("query checks=32"), std::string::npos) << r.out;
  expect_failure({"knn", "--list", "--index", "nanoflann:leaves=3"}, 2, "unknown parameter");
}

TEST(KnnCli, UsageErrorsExit2) {
  GridFiles files;
  const std::string p = files.points, q = files.queries;
  expect_failure(knn_args("kdtree", p, q, "3"), 2,
                 "unknown back end 'kdtree' (known: brute, jensen, bucketkd, nanoflann");
  expect_failure(knn_args("brute:x=1", p, q, "3"), 2, "unknown parameter 'x'");
  expect_failure(knn_args("brute", p, q, "0"), 2, "--k must be at least 1, got 0");
  expect_failure(knn_args("brute", p, q, "-1"), 2, "--k -1: must not be negative");
  expect_failure(knn_args("brute", p, q, "two"), 2, "--k");
  expect_failure(knn_args("brute", p, q, "3") + std::vector<std::string>{"--max-dist", "-1"}, 2,
                 "--max-dist must be a non-negative distance, got -1");
  expect_failure(knn_args("brute", p, q, "3") + std::vector<std::string>{"--max-dist", "nan"}, 2,
                 "--max-dist");
  expect_failure(knn_args("brute", "random:0", q, "3"), 2, "random:N[:seed]");
  expect_failure(knn_args("brute", p, "random:5:x", "3"), 2, "random:N[:seed]");
  expect_failure({"knn", "--points", p, "--queries", q, "--k", "3"}, 2, "--index");
  fs::path dir = fs::path(test::fresh_dir("knn-fail"));
  expect_failure(
      knn_args("brute", p, q, "3") +
          std::vector<std::string>{"--index", "brute", "--out", (dir / "n.csv").string()},
      2, "--out takes the answers of one --index");
}

TEST(KnnCli, InputErrorsExit1NamingFileAndLine) {
  GridFiles files;
  const std::string q = files.queries;
  std::string nan = write_file("knn/nan.csv", "x,y,z\n0,0,0\n1,nan,1\n");
  expect_failure(knn_args("brute", nan, q, "1"), 1, nan + ":3: column 'y': NaN");
  expect_failure(knn_args("brute", files.points, nan, "1"), 1, nan + ":3");
  std::string header = write_file("knn/header.csv", "x,y\n0,0\n");
  expect_failure(knn_args("brute", header, q, "1"), 1, header + ":1: missing column 'z'");
  std::string short_row = write_file("knn/short.csv", "x,y,z\n0,0,0\n1,2\n");
  expect_failure(knn_args("brute", short_row, q, "1"), 1, short_row + ":3: 2 fields, expected 3");
  std::string empty = write_file("knn/empty.csv", "");
  expect_failure(knn_args("brute", empty, q, "1"), 1, empty + ": empty file");
  const std::string missing = test::temp_dir() + "/knn/missing.csv";
  expect_failure(knn_args("brute", missing, q, "1"), 1, missing + ": cannot open");

  // An unwritable --out: its directory does not exist; nothing is created.
  const std::string nowhere = test::temp_dir() + "/knn/no-such-dir/n.csv";
  expect_failure(
      knn_args("brute", files.points, q, "1") + std::vector<std::string>{"--out", nowhere}, 1,
      nowhere + ": cannot write");
  EXPECT_FALSE(fs::exists(fs::path(nowhere).parent_path()));
  fs::path dir = fs::path(test::fresh_dir("knn-fail"));
  expect_failure(
      knn_args("brute", files.points, q, "1") + std::vector<std::string>{"--out", dir.string()}, 2,
      dir.string() + ": is a directory");
}

// The other back ends, as they land: every exact one writes brute's file.
TEST(KnnCli, ExactBackEndsWriteBrutesAnswer) {
  GridFiles files;
  const Answers want = brute_force(grid_points(), grid_queries(), 9, INFINITY);
  std::string out = (fs::path(test::fresh_dir("knn-exact")) / "n.csv").string();
  for (const IndexBackend& b : index_backends()) {
    if (b.name == "flann-kdtree") continue;  // approximate
    if (b.needs_params) continue;            // a plugin: tests/cli/plugin_cli_test.cpp
    RunResult r = run_pmlab(knn_args(b.name, files.points, files.queries, "9") +
                            std::vector<std::string>{"--out", out, "--json"});
    ASSERT_EQ(r.exit_code, 0) << b.name << ": " << r.err;
    EXPECT_TRUE(nlohmann::json::parse(r.out)["results"][0]["recall"].is_null()) << b.name;
    expect_same(read_neighbours(out, grid_queries().size()), want, grid_points(), grid_queries(),
                b.name);
  }
}

TEST(KnnCli, ApproximateBackEndsGetARecall) {
  std::vector<std::string> common = {"--points", "random:2000", "--queries", "random:50",
                                     "--k",      "10",          "--json"};
  RunResult r = run_pmlab(
      std::vector<std::string>{"knn", "--index", "flann-kdtree:trees=4", "--index", "brute"} +
      common);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["results"].size(), 2u);
  EXPECT_EQ(j["results"][0]["index"], "flann-kdtree");  // in the order given
  const double recall = j["results"][0]["recall"].get<double>();
  EXPECT_GT(recall, 0.0);
  EXPECT_LE(recall, 1.0);
  EXPECT_TRUE(j["results"][1]["recall"].is_null());
  // Without an exact --index, brute is run for the truth and not reported.
  r = run_pmlab(std::vector<std::string>{"knn", "--index", "flann-kdtree"} + common);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["results"].size(), 1u);
  EXPECT_TRUE(j["results"][0]["recall"].is_number());
}

}  // namespace
}  // namespace pmlab
