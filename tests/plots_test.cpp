// The plots scripts and the report writer on small real outputs of pmlab:
// each writes its PNG (or report.md). Skipped when Debian's Python lacks
// matplotlib (the scripts run with /usr/bin/python3, DESIGN.md).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_util.h"

namespace pmlab {
namespace {

namespace fs = std::filesystem;
using test::run_pmlab;

const std::string kPython = "/usr/bin/python3";

bool have_matplotlib() {
  return std::system((kPython + " -c 'import matplotlib, numpy' >/dev/null 2>&1").c_str()) == 0;
}

// Runs a script of the source tree with arguments; its exit status.
int run_script(const std::string& script, const std::string& args) {
  std::string cmd =
      kPython + " " + PMLAB_SOURCE_DIR + "/" + script + " " + args + " >/dev/null 2>&1";
  return std::system(cmd.c_str());
}

bool is_png(const std::string& path) {
  return test::read_file(path).rfind("\x89PNG\r\n\x1a\n", 0) == 0;
}

#define PMLAB_REQUIRE_MATPLOTLIB() \
  if (!have_matplotlib()) GTEST_SKIP() << kPython << " cannot import matplotlib: skipping plots"

void sweep(const std::string& config_name, const std::string& toml, const std::string& out) {
  const std::string config = test::write_file("plots/" + config_name + ".toml", toml);
  test::RunResult r = run_pmlab({"sweep", config, "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

TEST(Plots, IndexFiguresFromASweep) {
  PMLAB_REQUIRE_MATPLOTLIB();
  const std::string dir = test::fresh_dir("plots_index");
  // fig5 and fig6 read points x index; fig7 maps x index x spread.
  sweep("fig5",
        "name = \"fig5\"\nkind = \"index\"\nrepetitions = 1\n[fixed]\nqueries = 20\nk = 5\n"
        "[build]\nindex = [\"jensen\", \"nanoflann\"]\npoints = [1000, 4000]\n",
        dir);
  sweep("fig7",
        "name = \"fig7\"\nkind = \"index\"\nrepetitions = 1\n[fixed]\npoints = 4000\n"
        "queries = 20\nk = 5\n[build]\nindex = [\"jensen\"]\nmaps = [1, 10]\n[query]\n"
        "spread = [\"all\", \"one\"]\n",
        dir);
  for (const char* fig : {"fig5", "fig6"}) {
    const std::string png = dir + "/" + fig + ".png";
    ASSERT_EQ(run_script(std::string("plots/") + fig + ".py", dir + "/fig5.csv " + png), 0) << fig;
    EXPECT_TRUE(is_png(png)) << fig;
  }
  ASSERT_EQ(run_script("plots/fig7.py", dir + "/fig7.csv " + dir + "/fig7.png"), 0);
  EXPECT_TRUE(is_png(dir + "/fig7.png"));
  // A script given no arguments says how to call it and fails.
  EXPECT_NE(run_script("plots/fig7.py", ""), 0);
}

TEST(Plots, SceneFiguresAndTheReport) {
  PMLAB_REQUIRE_MATPLOTLIB();
  const std::string dir = test::fresh_dir("plots_scene");
  sweep("fig8",
        "name = \"fig8\"\nkind = \"scene\"\nrepetitions = 1\n[fixed]\nphotons = 5000\n"
        "precompute = true\nqueries = 50\n[build]\nscene = [\"cornell\"]\n"
        "maps = [\"single\", \"topology\"]\nindex = [\"jensen\"]\nthreads = [1]\n",
        dir);
  ASSERT_EQ(run_script("plots/fig8.py", dir + "/fig8.csv " + dir + "/fig8.png"), 0);
  EXPECT_TRUE(is_png(dir + "/fig8.png"));

  for (const char* mode : {"single", "topology"}) {
    test::RunResult r =
        run_pmlab({"render", "--scene", "cornell", "--photons", "5000", "--maps", mode, "--width",
                   "16", "--height", "12", "--out", dir + "/" + mode + ".pfm"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  test::RunResult r =
      run_pmlab({"reference", "--scene", "cornell", "--image", dir + "/reference.pfm", "--width",
                 "16", "--height", "12", "--paths", "4", "--no-cache"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(run_script("plots/fig9_10.py", dir + "/single.pfm " + dir + "/topology.pfm " + dir +
                                               "/fig9_10 " + dir + "/reference.pfm"),
            0);
  for (const char* part : {"single", "topology", "difference", "reference"})
    EXPECT_TRUE(is_png(dir + "/fig9_10-" + part + ".png")) << part;

  // The report writes a section for each experiment whose CSV is there.
  ASSERT_EQ(run_script("experiments/report.py", dir), 0);
  const std::string report = test::read_file(dir + "/report.md");
  EXPECT_NE(report.find("## Figure 8"), std::string::npos) << report;
  EXPECT_EQ(report.find("## Figure 7"), std::string::npos);
}

// The accuracy group's pipeline on cornell at toy sizes, as experiments/run
// runs it: sample points, their reference, the sweeps accuracy_configs.py
// writes (--quick), joined, plotted and reported.
TEST(Plots, AccuracyFiguresAndTheReport) {
  PMLAB_REQUIRE_MATPLOTLIB();
  const std::string dir = test::fresh_dir("plots_accuracy");
  const std::string samples = dir + "/cornell_samples.csv", ref = dir + "/cornell_reference.csv";
  test::RunResult r = run_pmlab({"samples", "--scene", "cornell", "--n", "60", "--alpha", "30",
                                 "--edge-dist", "20", "--out", samples});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_pmlab({"reference", "--scene", "cornell", "--queries", samples, "--paths", "64",
                 "--no-cache", "--out", ref, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ofstream(dir + "/cornell_reference.json") << r.out;
  const std::string list = dir + "/configs.txt";
  ASSERT_EQ(std::system((kPython + " " + PMLAB_SOURCE_DIR + "/experiments/accuracy_configs.py " +
                         "--quick " + PMLAB_SOURCE_DIR + "/experiments/accuracy.toml configs " +
                         "cornell cornell " + ref + " " + dir + " >" + list)
                            .c_str()),
            0);
  std::ifstream names(list);
  std::string name, joined;
  while (std::getline(names, name)) {
    r = run_pmlab({"sweep", dir + "/" + name + ".toml", "--out", dir});
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    joined += " " + name;
  }
  EXPECT_NE(joined.find("accuracy_cornell_grid"), std::string::npos) << joined;
  ASSERT_EQ(run_script("experiments/accuracy_configs.py", "join " + dir + " cornell" + joined), 0);
  EXPECT_FALSE(fs::exists(dir + "/accuracy_cornell_grid.csv"));  // joined into cornell.csv
  EXPECT_TRUE(fs::exists(dir + "/cornell_grid.json"));
  ASSERT_EQ(run_script("plots/accuracy.py", dir + "/cornell.csv " + dir + "/cornell.png"), 0);
  EXPECT_TRUE(is_png(dir + "/cornell.png"));
  ASSERT_EQ(run_script("experiments/accuracy_report.py", dir), 0);
  const std::string report = test::read_file(dir + "/report.md");
  for (const char* part :
       {"## Answers", "**3. Does auto", "## cornell", "Pareto-optimal", "lit points with se < 1 %"})
    EXPECT_NE(report.find(part), std::string::npos) << part << "\n" << report;
}

// The cache group's plots and report on tiny sweeps (the cachegrind ones
// only when valgrind is there).
TEST(Plots, CacheFiguresAndTheReport) {
  PMLAB_REQUIRE_MATPLOTLIB();
  const std::string dir = test::fresh_dir("plots_cache");
  sweep("cache_knee",
        "name = \"cache_knee\"\nkind = \"index\"\nrepetitions = 1\n[fixed]\n"
        "threads = 1\nqueries = 20\nk = 20\n[build]\nindex = [\"jensen:record=40\", "
        "\"jensen:record=soa\"]\npoints = [500, 1000, 2000, 4000, 8000, 16000]\n",
        dir);
  sweep("cache_locality",
        "name = \"cache_locality\"\nkind = \"index\"\nrepetitions = 1\n"
        "[fixed]\nthreads = 1\nqueries = 20\nk = 20\n[build]\nindex = [\"nanoflann\"]\n"
        "payload = [\"40\"]\nlocality = [\"input\", \"tree\"]\npoints = [2000]\n",
        dir);
  const bool sim = std::system("valgrind --version >/dev/null 2>&1") == 0;
  if (sim) {
    sweep("cache_sim",
          "name = \"cache_sim\"\nkind = \"cachesim\"\n[fixed]\nqueries = 10\n"
          "k = 10\n[build]\nkernel = [\"balance\", \"lookup\"]\nindex = [\"jensen:record=40\"]\n"
          "llc = [262144, 1048576]\npoints = [500, 1000, 2000, 4000, 8000, 16000]\n",
          dir);
    sweep("cache_split",
          "name = \"cache_split\"\nkind = \"cachesim\"\n[fixed]\npoints = 4000\n"
          "queries = 10\nk = 10\n[build]\nkernel = [\"balance\", \"lookup\"]\n"
          "llc = [262144]\nmaps = [1, 10]\n",
          dir);
  }
  for (const std::string fig : {"cache_knee", "cache_sim", "cache_split"}) {
    if (fig != "cache_knee" && !sim) continue;
    const std::string png = dir + "/" + fig + ".png";
    ASSERT_EQ(run_script("plots/" + fig + ".py", dir + "/" + fig + ".csv " + png), 0) << fig;
    EXPECT_TRUE(is_png(png)) << fig;
  }
  test::RunResult info = run_pmlab({"info", "--json"});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  std::ofstream(dir + "/machine.json") << info.out;
  ASSERT_EQ(run_script("experiments/cache_report.py", dir), 0);
  const std::string report = test::read_file(dir + "/report.md");
  for (const char* part : {"## The machine", "| L1d |", "## cache_knee", "knee x bytes / cache",
                           "## cache_locality", "input / tree"})
    EXPECT_NE(report.find(part), std::string::npos) << part << "\n" << report;
  EXPECT_EQ(report.find("## cache_sim") != std::string::npos, sim) << report;
  EXPECT_EQ(report.find("## cache_split") != std::string::npos, sim) << report;
}

TEST(Plots, GoogleBenchmarkJson) {
  PMLAB_REQUIRE_MATPLOTLIB();
  const std::string dir = test::fresh_dir("plots_bench");
  // The shape of pmlab-bench --benchmark_format=json, medians of repetitions.
  std::string runs;
  for (const char* index : {"jensen", "nanoflann"})
    for (int n : {1000, 10000, 1000000}) {
      const std::string base = std::string(index) + "/n:" + std::to_string(n);
      for (const std::string& name : {"Build/" + base, "Query/" + base + "/k:500"})
        runs += std::string(runs.empty() ? "" : ",") + "{\"run_name\": \"" + name +
                "\", \"run_type\": \"aggregate\", \"aggregate_name\": \"median\", "
                "\"real_time\": " +
                std::to_string(n / 10 + 100) + ", \"time_unit\": \"us\"}";
    }
  for (int maps : {1, 10, 100})
    for (const std::string& name :
         {"Split/jensen/maps:" + std::to_string(maps) + "/total:100000",
          "SplitQuery/jensen/maps:" + std::to_string(maps) + "/total:100000/k:500"})
      runs += ",{\"run_name\": \"" + name + "\", \"real_time\": " + std::to_string(1000 / maps) +
              ", \"time_unit\": \"us\"}";
  const std::string json =
      test::write_file("plots_bench/bench.json", "{\"benchmarks\": [" + runs + "]}");
  ASSERT_EQ(run_script("plots/bench.py", json + " " + dir + "/bench"), 0);
  for (const char* fig : {"fig5", "fig6", "fig7"})
    EXPECT_TRUE(is_png(dir + "/bench-" + fig + ".png")) << fig;
  // A JSON without those runs is an error.
  const std::string empty = test::write_file("plots_bench/empty.json", "{\"benchmarks\": []}");
  EXPECT_NE(run_script("plots/bench.py", empty + " " + dir + "/none"), 0);
}

}  // namespace
}  // namespace pmlab
