// The sweep over ranks in one process (SelfComm): its plan (largest first,
// resume and shard selection), the dispatch forecast, and a run that writes
// the rows run_sweep writes. tests/python/test_mpi_sweep.py runs it at 1-3
// ranks under mpirun.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "base/comm.h"
#include "base/csv.h"
#include "study/environment.h"
#include "study/sweep.h"
#include "study/sweep_ranks.h"
#include "test_util.h"

namespace pmlab {
namespace {

SweepConfig config(const std::string& name, const std::string& build) {
  return parse_sweep_config("name = \"" + name +
                                "\"\nkind = \"index\"\nrepetitions = 1\n[fixed]\nqueries = 20\n"
                                "threads = 1\nmaps = 1\n[build]\n" +
                                build + "\n[query]\nk = [1, 4]\n",
                            name + ".toml");
}

std::vector<uint64_t> builds_of(const SweepPlan& plan) {
  std::vector<uint64_t> b;
  for (const SweepGroup& g : plan.groups) b.push_back(g.build);
  return b;
}

TEST(SweepRanks, PlanIsLargestEstimateFirstTiesInBuildOrder) {
  const SweepConfig c =
      config("p", "points = [1000, 4000, 2000]\nindex = [\"jensen\", \"nanoflann\"]");
  auto kind = make_sweep_kind(c.kind);
  const Grid grid(c, 1);
  const SweepPlan plan = plan_sweep(c, *kind, grid, 0, 1, nullptr);
  // The model grows with points and ignores the back end: 4000 (builds 2, 3),
  // then 2000 (4, 5), then 1000 (0, 1), each pair in build order.
  EXPECT_EQ(builds_of(plan), (std::vector<uint64_t>{2, 3, 4, 5, 0, 1}));
  for (size_t i = 1; i < plan.groups.size(); ++i)
    EXPECT_GE(plan.groups[i - 1].estimate_s, plan.groups[i].estimate_s);
  EXPECT_EQ(plan.points, 12u);
  EXPECT_EQ(plan.in_shard, 12u);
  EXPECT_EQ(plan.skipped, 0u);
  for (const SweepGroup& g : plan.groups)
    EXPECT_EQ(g.points, (std::vector<uint64_t>{2 * g.build, 2 * g.build + 1}));
}

TEST(SweepRanks, PlanSkipsDonePointsAndKeepsTheShard) {
  const SweepConfig c = config("s", "points = [1000, 4000, 2000]");
  auto kind = make_sweep_kind(c.kind);
  const Grid grid(c, 1);
  // Point 3 (4000, k = 4) is in the CSV; the shard 1/2 holds the odd points.
  const SweepPlan plan = plan_sweep(c, *kind, grid, 1, 2, [](const Params& p) {
    return p.integer("points") == 4000 && p.integer("k") == 4;
  });
  EXPECT_EQ(plan.points, 6u);
  EXPECT_EQ(plan.in_shard, 3u);
  EXPECT_EQ(plan.skipped, 1u);
  ASSERT_EQ(plan.groups.size(), 2u);  // build 1 has nothing left
  EXPECT_EQ(plan.groups[0].build, 2u);
  EXPECT_EQ(plan.groups[0].points, (std::vector<uint64_t>{5}));
  EXPECT_EQ(plan.groups[1].build, 0u);
  EXPECT_EQ(plan.groups[1].points, (std::vector<uint64_t>{1}));
}

TEST(SweepRanks, ForecastGivesEachGroupToTheRankFreeFirst) {
  std::vector<SweepGroup> groups(5);
  const double seconds[] = {5, 4, 3, 2, 2};
  for (size_t i = 0; i < groups.size(); ++i) {
    groups[i].build = i;
    groups[i].points = {i};
    groups[i].estimate_s = seconds[i];
  }
  const DispatchForecast f = forecast_dispatch(groups, 2);
  // 5 -> 0, 4 -> 1, 3 -> 1 (free at 4), 2 -> 0 (free at 5), 2 -> 0 (7 = 7: the lower rank).
  EXPECT_EQ(f.rank_of, (std::vector<int>{0, 1, 1, 0, 0}));
  EXPECT_EQ(f.seconds, (std::vector<double>{9, 7}));
  EXPECT_EQ(f.groups, (std::vector<size_t>{3, 2}));
  EXPECT_DOUBLE_EQ(f.makespan_s, 9);
  const DispatchForecast one = forecast_dispatch(groups, 1);
  EXPECT_EQ(one.seconds, (std::vector<double>{16}));
}

// Rows by their parameters, without the cells a rerun changes: times,
// resident memory (measured), date, host and rank.
std::map<std::string, std::string> rows_of(const std::string& path, size_t params) {
  CsvReader csv(path);
  std::map<std::string, std::string> rows;
  while (csv.next()) {
    std::string key, rest;
    for (size_t c = 0; c < csv.columns().size(); ++c) {
      const std::string& name = csv.columns()[c];
      if (c < params) {
        key += csv.text(c) + ",";
        continue;
      }
      const bool varies = (name.size() > 2 && name.compare(name.size() - 2, 2, "_s") == 0) ||
                          name == "resident_bytes" || name == "date" || name == "host" ||
                          name == "rank";
      if (!varies) rest += name + "=" + csv.text(c) + ",";
    }
    EXPECT_TRUE(rows.emplace(key, rest).second) << "twice: " << key;
  }
  return rows;
}

SweepSummary run_ranks(const SweepConfig& c, const std::string& dir, bool resume) {
  auto kind = make_sweep_kind(c.kind);
  SweepOptions o;
  o.out_dir = dir;
  o.resume = resume;
  o.threads_default = 1;
  SelfComm self;
  return run_sweep_ranks(c, *kind, o, environment(), self);
}

TEST(SweepRanks, OneRankWritesTheRowsRunSweepWrites) {
  const SweepConfig c =
      config("same", "points = [500, 2000]\nindex = [\"jensen\", \"nanoflann:leaf=10\"]");
  const std::string one = test::fresh_dir("ranks_one"), ranks = test::fresh_dir("ranks_self");
  auto kind = make_sweep_kind(c.kind);
  SweepOptions o;
  o.out_dir = one;
  o.threads_default = 1;
  run_sweep(c, *kind, o, environment());
  const SweepSummary s = run_ranks(c, ranks, false);
  EXPECT_EQ(s.run, 8u);
  EXPECT_EQ(s.builds, 4u);
  ASSERT_EQ(s.ranks.size(), 1u);
  EXPECT_EQ(s.ranks[0].points, 8u);
  EXPECT_EQ(test::read_file(one + "/same.json"), test::read_file(ranks + "/same.json"));
  const size_t params = kind->params().size();
  const auto a = rows_of(one + "/same.csv", params), b = rows_of(ranks + "/same.csv", params);
  EXPECT_EQ(a.size(), 8u);
  EXPECT_EQ(a, b);
  // Largest first: the first row written is a point of points = 2000.
  CsvReader csv(ranks + "/same.csv");
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.text(csv.column("points")), "2000");
}

TEST(SweepRanks, ResumeRunsOnlyWhatTheCsvLacks) {
  const SweepConfig c = config("resume", "points = [500, 1000, 2000]");
  const std::string dir = test::fresh_dir("ranks_resume");
  auto kind = make_sweep_kind(c.kind);
  SweepOptions o;
  o.out_dir = dir;
  o.threads_default = 1;
  o.shard = 0;
  o.shards = 2;
  EXPECT_EQ(run_sweep(c, *kind, o, environment()).run, 3u);  // points 0, 2, 4
  const SweepSummary s = run_ranks(c, dir, true);
  EXPECT_EQ(s.skipped, 3u);
  EXPECT_EQ(s.run, 3u);
  const auto rows = rows_of(dir + "/resume.csv", kind->params().size());
  EXPECT_EQ(rows.size(), 6u);
  // Without --resume a CSV with rows is refused, as by run_sweep.
  EXPECT_THROW(run_ranks(c, dir, false), UsageError);
}

}  // namespace
}  // namespace pmlab
