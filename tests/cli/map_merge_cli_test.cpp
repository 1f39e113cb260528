// `--maps merged --merge-below F` as a user runs it: the JSON's merge record
// against the topology run of the same photons, F = 0 giving topology's
// numbers exactly, a large F merging every connected part of the Cornell box
// into one map (as many as --alpha 180 makes), the text summary, and bad
// values of --merge-below refused with exit 2 naming the flag.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace pmlab {
namespace {

using test::expect_failure;
using test::read_file;
using test::run_pmlab;
using test::RunResult;
using test::write_file;
using Args = std::vector<std::string>;

struct Outcome {
  nlohmann::json json;
  std::string csv;
};

Outcome irradiance(const std::string& name, const Args& flags) {
  const std::string queries = write_file("merge-cli/q.csv", test::cornell_queries());
  const std::string out = test::temp_dir() + "/merge-cli-" + name + ".csv";
  Args args{"irradiance", "--scene",   "cornell", "--photons", "20000", "--k",
            "50",         "--queries", queries,   "--out",     out,     "--json"};
  args.insert(args.end(), flags.begin(), flags.end());
  RunResult r = run_pmlab(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return {};
  return {nlohmann::json::parse(r.out), read_file(out)};
}

TEST(MapMergeCli, TheJsonRecordsTheMerges) {
  const Outcome topo = irradiance("topology", {"--maps", "topology"});
  const Outcome merged = irradiance("merged", {"--maps", "merged", "--merge-below", "4"});
  ASSERT_FALSE(topo.json.is_null());
  ASSERT_FALSE(merged.json.is_null());
  EXPECT_FALSE(topo.json.contains("merge"));
  EXPECT_EQ(merged.json["mode"], "merged");
  const nlohmann::json& m = merged.json["merge"];
  ASSERT_TRUE(m.is_object()) << merged.json.dump();
  EXPECT_EQ(m["merge_below"], 4.0);
  EXPECT_EQ(m["min_photons"], 200);  // ceil(4 * 50)
  EXPECT_EQ(m["partitions"], topo.json["partitions"]);
  EXPECT_EQ(m["maps_before"], topo.json["maps"]);
  EXPECT_EQ(m["maps_after"], merged.json["maps"]);
  EXPECT_LT(m["maps_after"].get<int>(), m["maps_before"].get<int>()) << m.dump();
  EXPECT_GE(m["merges"].get<int>(), m["maps_before"].get<int>() - m["maps_after"].get<int>());
  EXPECT_GT(m["largest_crease_deg"].get<double>(), 30);  // creases are above alpha
  EXPECT_LE(m["largest_crease_deg"].get<double>(), 180);
  EXPECT_TRUE(merged.json["time_s"]["merge"].is_number());
  EXPECT_EQ(merged.json["stored"], topo.json["stored"]);  // the same photons
}

TEST(MapMergeCli, ZeroIsTopology) {
  const Outcome topo = irradiance("topology0", {"--maps", "topology"});
  const Outcome zero = irradiance("zero", {"--maps", "merged", "--merge-below", "0"});
  ASSERT_FALSE(zero.json.is_null());
  EXPECT_EQ(zero.json["merge"]["merges"], 0);
  EXPECT_TRUE(zero.json["merge"]["largest_crease_deg"].is_null());
  EXPECT_EQ(zero.json["maps"], topo.json["maps"]);
  EXPECT_EQ(zero.csv, topo.csv);
}

TEST(MapMergeCli, ALargeThresholdMergesEveryConnectedPart) {
  // --alpha 180 joins every connected part: the maps a huge F leaves.
  const Outcome parts = irradiance("parts", {"--maps", "topology", "--alpha", "180"});
  const Outcome all = irradiance("all", {"--maps", "merged", "--merge-below", "1e9"});
  ASSERT_FALSE(all.json.is_null());
  const nlohmann::json& m = all.json["merge"];
  EXPECT_EQ(all.json["maps"], parts.json["maps"]);
  EXPECT_EQ(m["maps_after"], parts.json["maps"]);
  EXPECT_EQ(m["small_left"], m["maps_after"]);  // all still below 5e10, none with a neighbour
  EXPECT_EQ(m["merges"].get<int>(),
            all.json["partitions"].get<int>() - parts.json["partitions"].get<int>());
  EXPECT_EQ(m["min_photons"].get<uint64_t>(), 50000000000u);
}

TEST(MapMergeCli, TheSummarySaysWhatMerged) {
  const std::string queries = write_file("merge-cli/q.csv", test::cornell_queries());
  RunResult r = run_pmlab({"irradiance", "--scene", "cornell", "--photons", "20000", "--k", "50",
                           "--maps", "merged", "--queries", queries, "--out",
                           test::temp_dir() + "/merge-cli-text.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = r.out + r.err;
  EXPECT_NE(text.find("photon maps (merged): "), std::string::npos) << text;
  EXPECT_NE(text.find("of maps below 100 photons"), std::string::npos) << text;
}

TEST(MapMergeCli, BadValuesExitTwoNamingTheFlag) {
  const std::string queries = write_file("merge-cli/q.csv", test::cornell_queries());
  for (const char* bad : {"-1", "nan", "inf"}) {
    RunResult r = run_pmlab({"irradiance", "--scene", "cornell", "--photons", "1000", "--maps",
                             "merged", "--merge-below", bad, "--queries", queries, "--out",
                             test::temp_dir() + "/merge-cli-bad.csv"});
    expect_failure(r, 2, "--merge-below must be a finite number >= 0");
  }
  RunResult mode = run_pmlab({"irradiance", "--scene", "cornell", "--maps", "merge", "--queries",
                              queries, "--out", test::temp_dir() + "/merge-cli-bad.csv"});
  expect_failure(mode, 2, "known: single, topology, auto, merged");
  RunResult help = run_pmlab({"render", "--help"});
  EXPECT_NE(help.out.find("--merge-below"), std::string::npos);
}

}  // namespace
}  // namespace pmlab
