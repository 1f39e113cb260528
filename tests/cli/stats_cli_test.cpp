// pmlab stats as a user runs it, on sweep CSVs written here with known
// repetitions (the header is the index kind's own, sweep_columns): the same
// samples are "same within noise", samples shifted by half are "slower" or
// "faster" the right way round, fewer than 5 repetitions give no verdict;
// rows without a counterpart are listed; every bad input exits 1 or 2 with a
// message naming the file; and a real sweep compared with itself changes
// nothing.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>

#include "base/statistics.h"
#include "study/sweep.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::expect_failure;
using test::run_pmlab;
using test::RunResult;
using test::write_file;

const std::vector<double> kBase = {1.00, 1.03, 0.98, 1.01, 1.05, 0.97, 1.02, 0.99, 1.04};

std::vector<double> scaled(const std::vector<double>& v, double f) {
  std::vector<double> out;
  for (double x : v) out.push_back(x * f);
  return out;
}

std::string joined(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ";") + std::to_string(x);
  return s;
}

// An index sweep's CSV: each row sets some parameters (the rest get a
// constant) and the query timing's repetitions (balance: empty).
struct Row {
  std::map<std::string, std::string> params;
  std::vector<double> query;
};

std::string index_csv(const std::vector<Row>& rows) {
  const std::unique_ptr<SweepKind> kind = make_sweep_kind("index");
  const std::vector<std::string> cols = sweep_columns(*kind);
  std::string text;
  for (const std::string& c : cols) text += (text.empty() ? "" : ",") + c;
  text += "\n";
  for (const Row& r : rows) {
    std::string line;
    for (size_t i = 0; i < cols.size(); ++i) {
      const std::string& c = cols[i];
      std::string cell;
      if (i < kind->params().size()) {
        const auto it = r.params.find(c);
        cell = it != r.params.end() ? it->second : c == "repetitions" ? "9" : "1";
      } else if (c == "query_reps_s") {
        cell = joined(r.query);
      } else if (c == "query_median_s") {
        cell = std::to_string(median(r.query));
      } else if (c == "query_min_s" && !r.query.empty()) {
        cell = std::to_string(*std::min_element(r.query.begin(), r.query.end()));
      } else if (c == "query_max_s" && !r.query.empty()) {
        cell = std::to_string(*std::max_element(r.query.begin(), r.query.end()));
      } else if (c == "cpu") {
        cell = "test";
      }
      line += (i ? "," : "") + cell;
    }
    text += line + "\n";
  }
  return text;
}

nlohmann::json stats_json(const std::vector<std::string>& args) {
  std::vector<std::string> all = {"stats"};
  all.insert(all.end(), args.begin(), args.end());
  all.push_back("--json");
  const RunResult r = run_pmlab(all);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
}

// The comparison of index `name` (B's value) at k (the first found).
const nlohmann::json* find(const nlohmann::json& j, const std::string& index,
                           const std::string& k) {
  for (const nlohmann::json& c : j["comparisons"])
    if (c["params_b"]["index"] == index && c["params_b"]["k"] == k) return &c;
  return nullptr;
}

TEST(StatsCli, TwoCsvsKnownAnswers) {
  const std::string a = write_file("stats/A.csv", index_csv({
                                                      {{{"index", "brute"}, {"k", "10"}}, kBase},
                                                      {{{"index", "jensen"}, {"k", "10"}}, kBase},
                                                      {{{"index", "embree"}, {"k", "10"}}, kBase},
                                                      {{{"index", "brute"}, {"k", "20"}}, kBase},
                                                  }));
  const std::string b =
      write_file("stats/B.csv", index_csv({
                                    {{{"index", "brute"}, {"k", "10"}}, kBase},
                                    {{{"index", "jensen"}, {"k", "10"}}, scaled(kBase, 1.5)},
                                    {{{"index", "embree"}, {"k", "10"}}, scaled(kBase, 0.5)},
                                    {{{"index", "brute"}, {"k", "50"}}, kBase},
                                }));
  const nlohmann::json j = stats_json({a, b});
  EXPECT_EQ(j["command"], "stats");
  EXPECT_EQ(j["kind"], "index");
  EXPECT_EQ(j["alpha"], 0.05);
  // The balance timing has no repetitions in these rows: only query compared.
  ASSERT_EQ(j["comparisons"].size(), 3u) << j.dump(1);
  const nlohmann::json* same = find(j, "brute", "10");
  ASSERT_NE(same, nullptr);
  EXPECT_EQ((*same)["timing"], "query");
  EXPECT_EQ((*same)["verdict"], "same within noise");
  EXPECT_EQ((*same)["p"], 1);
  EXPECT_EQ((*same)["ratio"], 1);
  const nlohmann::json* slower = find(j, "jensen", "10");
  ASSERT_NE(slower, nullptr);
  EXPECT_EQ((*slower)["verdict"], "slower");
  EXPECT_NEAR((*slower)["ratio"].get<double>(), 1.5, 1e-9);
  EXPECT_GT((*slower)["ratio_low"].get<double>(), 1);
  // Every B above every A, 9 against 9: the exact p is 2 / C(18, 9).
  EXPECT_TRUE((*slower)["exact"].get<bool>());
  EXPECT_NEAR((*slower)["p"].get<double>(), 2.0 / 48620, 1e-12);
  const nlohmann::json* faster = find(j, "embree", "10");
  ASSERT_NE(faster, nullptr);
  EXPECT_EQ((*faster)["verdict"], "faster");
  EXPECT_LT((*faster)["ratio_high"].get<double>(), 1);
  EXPECT_EQ((*faster)["n_a"], 9);
  EXPECT_EQ((*faster)["line_a"], 4);
  // k = 20 only in A (line 5), k = 50 only in B (line 5): listed, not dropped.
  ASSERT_EQ(j["unmatched"].size(), 2u);
  EXPECT_EQ(j["unmatched"][0]["file"], a);
  EXPECT_EQ(j["unmatched"][0]["line"], 5);
  EXPECT_EQ(j["unmatched"][0]["params"]["k"], "20");
  EXPECT_EQ(j["unmatched"][1]["file"], b);
  EXPECT_EQ(j["unmatched"][1]["params"]["k"], "50");

  // The table: the varying parameters, the verdicts, the unmatched rows.
  const RunResult t = run_pmlab({"stats", a, b});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("slower"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("same within noise"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("2 rows without a counterpart:"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find(a + ":5: "), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("p < 0.05 (as Google Benchmark's compare.py)"), std::string::npos);
}

TEST(StatsCli, OneCsvByIndexAgainstTheBaseline) {
  const std::string csv =
      write_file("stats/one.csv", index_csv({
                                      {{{"index", "brute"}, {"k", "10"}}, kBase},
                                      {{{"index", "nanoflann"}, {"k", "10"}}, scaled(kBase, 0.5)},
                                      {{{"index", "jensen"}, {"k", "10"}}, {1.0, 1.1, 0.9}},
                                      {{{"index", "brute"}, {"k", "50"}}, kBase},
                                      {{{"index", "nanoflann"}, {"k", "50"}}, scaled(kBase, 1.01)},
                                      {{{"index", "jensen"}, {"k", "70"}}, kBase},
                                  }));
  nlohmann::json j = stats_json({csv});
  EXPECT_EQ(j["by"], "index");
  EXPECT_EQ(j["baseline"], "brute");  // the first value in the file
  ASSERT_EQ(j["comparisons"].size(), 3u) << j.dump(1);
  EXPECT_EQ((*find(j, "nanoflann", "10"))["verdict"], "faster");
  EXPECT_EQ((*find(j, "nanoflann", "10"))["params"]["index"], "brute");
  // 3 repetitions, however far apart: no verdict.
  EXPECT_EQ((*find(j, "jensen", "10"))["verdict"], "too few repetitions (n < 5)");
  EXPECT_EQ((*find(j, "jensen", "10"))["n_b"], 3);
  // 1 % slower, but 1.01 x kBase interleaves with kBase: within noise.
  EXPECT_EQ((*find(j, "nanoflann", "50"))["verdict"], "same within noise");
  ASSERT_EQ(j["unmatched"].size(), 1u);  // jensen at k = 70 has no brute
  EXPECT_EQ(j["unmatched"][0]["line"], 7);

  // Another baseline; another parameter as the sides.
  j = stats_json({csv, "--baseline", "nanoflann", "--timing", "query"});
  EXPECT_EQ(j["baseline"], "nanoflann");
  EXPECT_EQ((*find(j, "brute", "10"))["verdict"], "slower");
  j = stats_json({csv, "--by", "k"});
  EXPECT_EQ(j["baseline"], "10");
  // Each index's k = 50 (brute, nanoflann) or 70 (jensen) against its k = 10.
  ASSERT_EQ(j["comparisons"].size(), 3u) << j.dump(1);
  EXPECT_TRUE(j["unmatched"].empty());

  const RunResult t = run_pmlab({"stats", csv});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("index = brute (A) against each other value (B)"), std::string::npos);
  EXPECT_NE(t.out.find("brute -> nanoflann"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("too few repetitions (n < 5)"), std::string::npos) << t.out;
}

TEST(StatsCli, BadInputIsRefusedNamingIt) {
  const std::string good =
      write_file("stats/good.csv", index_csv({{{{"index", "brute"}, {"k", "10"}}, kBase}}));
  expect_failure(run_pmlab({"stats", test::temp_dir() + "/stats/missing.csv"}), 1,
                 "stats/missing.csv");
  expect_failure(run_pmlab({"stats", write_file("stats/other.csv", "a,b\n1,2\n")}), 1,
                 "other.csv:1: not a sweep CSV of this pmlab");
  // A CSV written before the raw repetitions: today's header without them
  // (and without host and rank, which came later).
  std::string old_header;
  for (const std::string& c : sweep_columns(*make_sweep_kind("index")))
    if (c != "libraries" && c != "host" && c != "rank" && c.find("_reps_s") == std::string::npos)
      old_header += (old_header.empty() ? "" : ",") + c;
  expect_failure(run_pmlab({"stats", write_file("stats/old.csv", old_header + "\n")}), 1,
                 "old.csv:1: a sweep CSV (kind index) written before the per-repetition timing "
                 "columns (<timing>_reps_s): it holds no raw times to compare: re-run the sweep");
  // Two kinds.
  std::string scene;
  for (const std::string& c : sweep_columns(*make_sweep_kind("scene")))
    scene += (scene.empty() ? "" : ",") + c;
  const std::string scene_csv = write_file("stats/scene.csv", scene + "\n");
  expect_failure(run_pmlab({"stats", good, scene_csv}), 1,
                 "good.csv is a sweep CSV of kind index, " + scene_csv + " of kind scene");
  // A repetition that is not a number, a point twice.
  std::string bad = index_csv({{{{"index", "brute"}}, kBase}});
  bad.replace(bad.find("1.000000;"), 9, "1.0;x;");
  expect_failure(run_pmlab({"stats", write_file("stats/bad.csv", bad)}), 1,
                 "bad.csv:2: query_reps_s: 'x' is not a time in seconds");
  expect_failure(run_pmlab({"stats", write_file("stats/twice.csv",
                                                index_csv({{{{"index", "brute"}}, kBase},
                                                           {{{"index", "brute"}}, kBase}}))}),
                 1, "twice.csv:3: the same point as line 2");
  // Usage errors.
  expect_failure(run_pmlab({"stats", good, "--timing", "nosuch"}), 2,
                 "--timing nosuch: not a timing of the index kind (its timings: balance, query)");
  expect_failure(run_pmlab({"stats", good, "--by", "nosuch"}), 2,
                 "--by nosuch: not a parameter of the index kind");
  expect_failure(
      run_pmlab({"stats", good, "--baseline", "embree"}), 2,
      "--baseline embree: no row of " + good + " has index = embree (its values: brute)");
  expect_failure(run_pmlab({"stats", good, good, "--baseline", "brute"}), 2, "--baseline");
  expect_failure(run_pmlab({"stats", good, good, good}), 2, "");
  expect_failure(run_pmlab({"stats"}), 2, "csv is required");
}

// A real sweep's CSV, compared with itself: every timing with its raw
// repetitions, every verdict "same within noise".
TEST(StatsCli, ARealSweepAgainstItself) {
  const std::string dir = test::fresh_dir("stats_sweep");
  const std::string cfg = write_file("stats_sweep.toml",
                                     "name = \"s\"\nkind = \"index\"\nrepetitions = 5\n[fixed]\n"
                                     "points = \"random:2000\"\nqueries = 50\nthreads = 1\n"
                                     "[build]\nindex = [\"brute\", \"nanoflann\"]\n");
  const RunResult s = run_pmlab({"sweep", cfg, "--out", dir, "--threads", "1"});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const nlohmann::json j = stats_json({dir + "/s.csv", dir + "/s.csv"});
  ASSERT_EQ(j["comparisons"].size(), 4u) << j.dump(1);  // 2 rows x balance, query
  for (const nlohmann::json& c : j["comparisons"]) {
    EXPECT_EQ(c["n_a"], 5);
    EXPECT_EQ(c["verdict"], "same within noise");
    EXPECT_EQ(c["ratio"], 1);
  }
  EXPECT_TRUE(j["unmatched"].empty());
  // One CSV: nanoflann against brute, both timings.
  const nlohmann::json one = stats_json({dir + "/s.csv"});
  ASSERT_EQ(one["comparisons"].size(), 2u) << one.dump(1);
}

}  // namespace
}  // namespace pmlab
