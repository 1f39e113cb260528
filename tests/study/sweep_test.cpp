#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "base/csv.h"
#include "base/error.h"
#include "base/resident_memory.h"
#include "study/environment.h"
#include "study/sweep.h"
#include "test_util.h"

namespace pmlab {
namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream s(text);
  for (std::string l; std::getline(s, l);) out.push_back(l);
  return out;
}

SweepConfig index_config(const std::string& name, const std::string& extra = "") {
  return parse_sweep_config("name = \"" + name +
                                "\"\nkind = \"index\"\nrepetitions = 2\n[fixed]\npoints = 1000\n"
                                "queries = 20\nthreads = 1\n[build]\nindex = [\"jensen\", "
                                "\"flann-kdtree:trees=1\"]\nmaps = [1, 4]\n[query]\nk = [1, 8]\n" +
                                extra,
                            name + ".toml");
}

SweepSummary run(const SweepConfig& c, const std::string& dir, bool resume = false,
                 size_t shard = 0, size_t shards = 1) {
  auto kind = make_sweep_kind(c.kind);
  SweepOptions o;
  o.out_dir = dir;
  o.resume = resume;
  o.shard = shard;
  o.shards = shards;
  return run_sweep(c, *kind, o, environment());
}

TEST(Sweep, IndexKindColumnsAreStable) {
  auto kind = make_sweep_kind("index");
  std::string header;
  for (const std::string& c : sweep_columns(*kind)) header += (header.empty() ? "" : ",") + c;
  EXPECT_EQ(
      header,
      "repetitions,points,maps,index,threads,seed,data,scene,payload,locality,index_query,"
      "queries,query_data,spread,k,max_dist,radius_cap,balance_median_s,balance_min_s,"
      "balance_max_s,balance_reps_s,query_median_s,query_min_s,query_max_s,query_reps_s,"
      "recall,nodes,distances,memory_bytes,resident_bytes,payload_bytes,radius,"
      "gathered_power,gathered_facing,serialized,cpu,l1d,l2,l3,cache_source,caches,compiler,flags,"
      "libraries,git,date,host,rank");
}

TEST(Sweep, SceneKindColumnsAreStable) {
  auto kind = make_sweep_kind("scene");
  std::string header;
  for (const std::string& c : sweep_columns(*kind)) header += (header.empty() ? "" : ",") + c;
  EXPECT_EQ(
      header,
      "repetitions,scene,photons,seed,maps,alpha,seams,min_photons,merge_below,index,"
      "threads,index_query,k,max_dist,area,disc,precompute,stride,normal_cos,queries,reference,"
      "brute_check,trace_median_s,trace_min_s,trace_max_s,trace_reps_s,partition_median_s,"
      "partition_min_s,partition_max_s,partition_reps_s,balance_median_s,balance_min_s,"
      "balance_max_s,balance_reps_s,precompute_median_s,precompute_min_s,precompute_max_s,"
      "precompute_reps_s,estimate_median_s,estimate_min_s,estimate_max_s,estimate_reps_s,"
      "rel_rmse,rel_rmse_single,mean_e,map_count,largest_map,bytes_per_photon,err_rmse,"
      "err_rel_rmse,err_bias,err_rel_bias,err_p95,err_bad,err_ref_limited,err_ref_se,"
      "err_rel_rmse_interior,err_rel_rmse_crease,err_rel_rmse_boundary,"
      "err_rel_bias_interior,err_rel_bias_crease,err_rel_bias_boundary,cpu,l1d,l2,l3,"
      "cache_source,caches,compiler,flags,libraries,git,date,host,rank");
}

TEST(Sweep, OneBuildServesEveryQueryPoint) {
  const std::string dir = test::fresh_dir("sweep_builds");
  SweepSummary s = run(index_config("b"), dir);
  EXPECT_EQ(s.points, 8u);
  EXPECT_EQ(s.run, 8u);
  EXPECT_EQ(s.builds, 4u);  // 2 indexes x 2 map counts, each for both k
  std::vector<std::string> rows = lines(test::read_file(dir + "/b.csv"));
  ASSERT_EQ(rows.size(), 9u);
  EXPECT_TRUE(std::filesystem::exists(dir + "/b.json"));
  // jensen, maps 1, k 1: exact (no recall), per-point memory known.
  EXPECT_EQ(
      rows[1].rfind("2,1000,1,jensen,1,1,random,none,none,input,none,20,random,all,1,\"\",", 0), 0u)
      << rows[1];
  // flann-kdtree rows carry a recall in [0, 1].
  CsvReader csv(dir + "/b.csv");
  size_t recalls = 0;
  while (csv.next()) {
    if (csv.text(csv.column("index")).rfind("flann", 0) == 0) {
      const double r = csv.number(csv.column("recall"));
      EXPECT_GE(r, 0);
      EXPECT_LE(r, 1);
      ++recalls;
    } else {
      EXPECT_EQ(csv.text(csv.column("recall")), "");
    }
    EXPECT_GT(csv.number(csv.column("memory_bytes")), 0);
    EXPECT_LE(csv.number(csv.column("balance_min_s")), csv.number(csv.column("balance_median_s")));
    EXPECT_LE(csv.number(csv.column("query_median_s")), csv.number(csv.column("query_max_s")));
  }
  EXPECT_EQ(recalls, 4u);
}

// Each timing's raw seconds, in repetition order, beside its median, min and
// max (which they must give back), and the libraries measured.
TEST(Sweep, RawRepetitionsAndLibrariesAreRecorded) {
  const std::string dir = test::fresh_dir("sweep_reps");
  run(parse_sweep_config("name = \"p\"\nkind = \"index\"\nrepetitions = 3\n[fixed]\n"
                         "points = 1000\nqueries = 20\nthreads = 1\n[build]\nindex = "
                         "[\"jensen\", \"flann-kdtree:trees=1\"]\nmaps = [1, 4]\n[query]\n"
                         "k = [1, 8]\n",
                         "p.toml"),
      dir);
  CsvReader csv(dir + "/p.csv");
  size_t rows = 0;
  while (csv.next()) {
    ++rows;
    for (const char* t : {"balance", "query"}) {
      std::vector<double> reps;
      std::stringstream cell(csv.text(csv.column(std::string(t) + "_reps_s")));
      for (std::string v; std::getline(cell, v, ';');) reps.push_back(std::stod(v));
      ASSERT_EQ(reps.size(), 3u) << t;
      std::vector<double> sorted = reps;
      std::sort(sorted.begin(), sorted.end());
      // The cells are written with the same 9 digits, so they compare exactly.
      auto cell_of = [](double v) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.9g", v);
        return std::stod(buf);
      };
      EXPECT_EQ(cell_of(sorted[1]), csv.number(csv.column(std::string(t) + "_median_s"))) << t;
      EXPECT_EQ(cell_of(sorted[0]), csv.number(csv.column(std::string(t) + "_min_s"))) << t;
      EXPECT_EQ(cell_of(sorted[2]), csv.number(csv.column(std::string(t) + "_max_s"))) << t;
    }
    const std::string libraries = csv.text(csv.column("libraries"));
    EXPECT_NE(libraries.find("FLANN "), std::string::npos) << libraries;
    EXPECT_NE(libraries.find("oneTBB "), std::string::npos) << libraries;
  }
  EXPECT_EQ(rows, 8u);
  // Read back as `pmlab stats` reads it.
  const SweepCsv back = read_sweep_csv(dir + "/p.csv");
  EXPECT_EQ(back.kind, "index");
  EXPECT_EQ(back.timings, (std::vector<std::string>{"balance", "query"}));
  ASSERT_EQ(back.rows.size(), 8u);
  EXPECT_EQ(back.rows[0].line, 2);
  EXPECT_EQ(back.rows[0].params.size(), back.params.size());
  EXPECT_EQ(back.rows[0].params[3], "jensen");
  for (const SweepCsvRow& r : back.rows)
    for (const std::vector<double>& t : r.repetitions) EXPECT_EQ(t.size(), 3u);
}

// A CSV written before the raw-time columns: its header is today's without
// them. --resume refuses it saying so; read_sweep_csv too.
TEST(Sweep, CsvWithoutRawColumnsIsRefusedSayingWhy) {
  const std::string dir = test::fresh_dir("sweep_old");
  run(index_config("o"), dir);
  const std::vector<std::string> rows = lines(test::read_file(dir + "/o.csv"));
  std::vector<std::string> header;
  std::stringstream h(rows[0]);
  for (std::string c; std::getline(h, c, ',');) header.push_back(c);
  std::string old;
  for (const std::string& c : header)
    if (c != "libraries" && c != "host" && c != "rank" && c.find("_reps_s") == std::string::npos)
      old += (old.empty() ? "" : ",") + c;
  std::ofstream(dir + "/o.csv") << old << "\n";
  try {
    run(index_config("o"), dir, true);
    ADD_FAILURE() << "resumed a CSV without the raw columns";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find(":1: the CSV predates the per-repetition timing columns"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("re-run the sweep from scratch"), std::string::npos);
  }
  try {
    read_sweep_csv(dir + "/o.csv");
    ADD_FAILURE() << "read a CSV without the raw columns";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("a sweep CSV (kind index) written before the per-repetition"),
        std::string::npos)
        << e.what();
  }
}

// A CSV of the revision before the host and rank columns: not resumed (its
// header differs), still read by `pmlab stats` (the same parameters and times).
TEST(Sweep, CsvWithoutHostAndRankIsNotResumedButRead) {
  const std::string dir = test::fresh_dir("sweep_norank");
  run(index_config("r"), dir);
  const std::vector<std::string> rows = lines(test::read_file(dir + "/r.csv"));
  const size_t rank_cut = std::string(",host,rank").size();
  ASSERT_EQ(rows[0].substr(rows[0].size() - rank_cut), ",host,rank");
  std::ofstream old(dir + "/r.csv");
  old << rows[0].substr(0, rows[0].size() - rank_cut) << "\n";
  for (size_t r = 1; r < rows.size(); ++r) {
    // The last two cells (host, rank) are plain: no quotes hold a comma.
    std::string row = rows[r];
    for (int cut = 0; cut < 2; ++cut) row = row.substr(0, row.rfind(','));
    old << row << "\n";
  }
  old.close();
  try {
    run(index_config("r"), dir, true);
    ADD_FAILURE() << "resumed a CSV without host and rank";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find(":1: the CSV predates the host and rank columns"),
              std::string::npos)
        << e.what();
  }
  const SweepCsv csv = read_sweep_csv(dir + "/r.csv");
  EXPECT_EQ(csv.kind, "index");
  EXPECT_EQ(csv.rows.size(), rows.size() - 1);
}

TEST(Sweep, RowsSayTheirHostAndRank) {
  const std::string dir = test::fresh_dir("sweep_host");
  run(index_config("h"), dir);
  CsvReader csv(dir + "/h.csv");
  const size_t host = csv.column("host"), rank = csv.column("rank");
  size_t n = 0;
  for (; csv.next(); ++n) {
    EXPECT_EQ(csv.text(host), environment().host);
    EXPECT_FALSE(csv.text(host).empty());
    EXPECT_EQ(csv.text(rank), "0");
  }
  EXPECT_EQ(n, 8u);
}

TEST(Sweep, ShardsCoverEveryPointOnce) {
  const SweepConfig c = index_config("sh");
  std::multiset<std::string> all;
  size_t builds = 0;
  for (size_t i = 0; i < 3; ++i) {
    const std::string dir = test::fresh_dir("shard" + std::to_string(i));
    builds += run(c, dir, false, i, 3).builds;
    std::vector<std::string> rows = lines(test::read_file(dir + "/sh.csv"));
    for (size_t r = 1; r < rows.size(); ++r) all.insert(rows[r].substr(0, rows[r].find(",\"\",")));
  }
  EXPECT_EQ(all.size(), 8u);
  EXPECT_EQ(std::set<std::string>(all.begin(), all.end()).size(), 8u);
  EXPECT_GE(builds, 4u);
}

TEST(Sweep, ResumeRedoesACutRowAndSkipsTheRest) {
  const std::string dir = test::fresh_dir("sweep_resume");
  const SweepConfig c = index_config("r");
  run(c, dir);
  std::string text = test::read_file(dir + "/r.csv");
  std::vector<std::string> rows = lines(text);
  // Keep the header and 3 rows, then half of the 4th: as a kill would.
  std::string cut = rows[0] + "\n" + rows[1] + "\n" + rows[2] + "\n" + rows[3] + "\n" +
                    rows[4].substr(0, rows[4].size() / 2);
  std::ofstream(dir + "/r.csv", std::ios::binary | std::ios::trunc) << cut;
  EXPECT_THROW(run(c, dir), UsageError);  // rows there, no --resume
  SweepSummary s = run(c, dir, true);
  EXPECT_EQ(s.skipped, 3u);
  EXPECT_EQ(s.run, 5u);
  std::vector<std::string> after = lines(test::read_file(dir + "/r.csv"));
  ASSERT_EQ(after.size(), 9u);
  std::set<std::string> keys;
  for (size_t r = 1; r < after.size(); ++r)
    keys.insert(after[r].substr(0, after[r].find(",\"\",")));
  EXPECT_EQ(keys.size(), 8u);
}

TEST(Sweep, ResumeRefusesAnotherHeader) {
  const std::string dir = test::fresh_dir("sweep_header");
  std::ofstream(dir + "/h.csv") << "a,repetitions,b\n1,2,3\n";
  try {
    run(index_config("h"), dir, true);
    ADD_FAILURE() << "resumed another header";
  } catch (const UsageError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("h.csv:1: the header differs from this sweep's"), std::string::npos) << m;
    EXPECT_NE(m.find("it lacks points, maps, index,"), std::string::npos) << m;
    EXPECT_NE(m.find("; it has a, b, not this sweep's"), std::string::npos) << m;
  }
  EXPECT_THROW(read_sweep_csv(dir + "/h.csv"), InputError);
}

TEST(Sweep, UnwritableOutIsAnInputError) {
  const std::string file = test::write_file("not_a_dir", "x");
  EXPECT_THROW(run(index_config("u"), file + "/sub"), InputError);
}

TEST(Sweep, BadPointValuesFailBeforeAnyWork) {
  const std::string dir = test::fresh_dir("sweep_bad");
  SweepConfig c = parse_sweep_config(
      "name = \"x\"\nkind = \"index\"\n[fixed]\npoints = 10\n[build]\nmaps = [1, 20]\n", "x.toml");
  try {
    run(c, dir);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("x.toml:6: maps = 20: must not exceed points (10) "
                                          "(point repetitions=3 points=10 maps=20 ",
                                          0),
              0u)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.csv"));
}

// What run_sweep throws for a point, or "" when it runs.
std::string point_error(const std::string& toml, const std::string& dir) {
  try {
    run(parse_sweep_config(toml, "p.toml"), dir);
  } catch (const ParamError& e) {
    return std::string("a ParamError escaped: ") + e.what();  // main would print it as a flag
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// A library validator's ParamError (check_partition_params, validate
// (EstimateParams), parse_map_mode) reaches the user as the TOML key with the
// file and the line of the value, and the point.
TEST(Sweep, LibraryParamErrorsNameTheKeyFileAndLine) {
  const std::string dir = test::fresh_dir("sweep_param_error");
  const std::string head = "name = \"x\"\nkind = \"scene\"\n[fixed]\nphotons = 100\n";
  std::string e = point_error(head + "[build]\nalpha = [\n  30,\n  200,\n]\n", dir);
  EXPECT_EQ(e.rfind("p.toml:8: alpha = 200: must be an angle in [0, 180] degrees, got 200 (point "
                    "repetitions=3 scene=cornell photons=100 seed=1 maps=topology alpha=200 ",
                    0),
            0u)
      << e;
  e = point_error(head + "[query]\nk = [1, 0]\n", dir);
  EXPECT_EQ(e.rfind("p.toml:6: k = 0: must be at least 1 (point ", 0), 0u) << e;
  e = point_error(head + "maps = \"two\"\n", dir);
  EXPECT_EQ(e.rfind("p.toml:5: maps = \"two\": unknown mode 'two' (known: single, topology, "
                    "auto, merged)",
                    0),
            0u)
      << e;
  e = point_error(head + "maps = \"merged\"\nmerge_below = -1\n", dir);
  EXPECT_EQ(e.rfind("p.toml:6: merge_below = -1: must be a finite number >= 0", 0), 0u) << e;
  e = point_error(head + "[query]\nprecompute = true\nnormal_cos = 2\n", dir);
  EXPECT_EQ(e.rfind("p.toml:7: normal_cos = 2: must be in [-1, 1]", 0), 0u) << e;
  // The kind's own checks and the fields' ranges say it the same way.
  e = point_error(head + "[query]\nmax_dist = 0\n", dir);
  EXPECT_EQ(e.rfind("p.toml:6: max_dist = 0: must be > 0 or \"none\" (point ", 0), 0u) << e;
  e = point_error(head + "seed = -1\n", dir);
  EXPECT_EQ(e.rfind("p.toml:5: seed = -1: must be >= 0 (point ", 0), 0u) << e;
  e = point_error(head + "index = \"nope\"\n", dir);
  EXPECT_EQ(e.rfind("p.toml:5: index = \"nope\": index 'nope': unknown back end 'nope'", 0), 0u)
      << e;
  // A default's fault has no line.
  e = point_error("name = \"x\"\nkind = \"index\"\n[fixed]\npoints = 10\nmaps = 20\n", dir);
  EXPECT_EQ(e.rfind("p.toml:5: maps = 20: must not exceed points (10)", 0), 0u) << e;
  e = point_error("name = \"x\"\nkind = \"index\"\n[fixed]\nmaps = 200000\n", dir);
  EXPECT_EQ(e.rfind("p.toml:4: maps = 200000: must not exceed points (100000)", 0), 0u) << e;
  // load_scene's ParamError, said by the validation before any build.
  e = point_error(head + "scene = \"no-such-scene\"\n", dir);
  EXPECT_EQ(e.rfind("p.toml:5: scene = \"no-such-scene\": 'no-such-scene': no such file, and not "
                    "a built-in scene (",
                    0),
            0u)
      << e;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.csv"));
}

// Every registered kind makes a kind whose tables are whole: documented
// parameters, the common ones among them, named timings and figures.
TEST(Sweep, EveryRegisteredKindIsWhole) {
  ASSERT_FALSE(sweep_kind_registry().empty());
  for (const SweepKindInfo& info : sweep_kind_registry()) {
    EXPECT_FALSE(info.summary.empty()) << info.name;
    const std::unique_ptr<SweepKind> kind = info.make();
    EXPECT_EQ(&kind->params(), &sweep_kind_params(info.name)) << info.name;
    std::set<std::string> names;
    size_t common = 0;
    for (const ParamDef& d : kind->params()) {
      EXPECT_TRUE(names.insert(d.name).second) << d.name;
      EXPECT_FALSE(d.doc.empty()) << info.name << " " << d.name;
      common += d.common;
    }
    EXPECT_EQ(common, sweep_common_params().size()) << info.name;
    for (const ParamDef& d : sweep_common_params()) EXPECT_EQ(names.count(d.name), 1u) << d.name;
    EXPECT_FALSE(kind->timings().empty()) << info.name;
    EXPECT_FALSE(kind->figures().empty()) << info.name;
    for (const auto* columns : {&kind->timings(), &kind->figures()})
      for (const ColumnDef& c : *columns) EXPECT_FALSE(c.doc.empty()) << info.name << " " << c.name;
  }
  try {
    make_sweep_kind("nope");
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("(known: index, scene, cachesim)"), std::string::npos);
  }
}

// The payload and locality axes: every record layout gathers, the exact back
// ends gather the same neighbours' power whichever the order of the points,
// and only the layouts with a direction count facing photons.
TEST(Sweep, PayloadAndLocalityAxes) {
  const std::string dir = test::fresh_dir("sweep_payload");
  SweepConfig c = parse_sweep_config(
      "name = \"p\"\nkind = \"index\"\nrepetitions = 1\n[fixed]\npoints = 3000\nqueries = 30\n"
      "threads = 1\nmaps = 3\n[build]\nindex = [\"jensen\", \"jensen:record=soa\", \"nanoflann\", "
      "\"brute\"]\npayload = [\"none\", \"40\", \"28\", \"16\"]\n"
      "locality = [\"input\", \"tree\"]\n[query]\nk = [1, 20]\n",
      "p.toml");
  SweepSummary s = run(c, dir);
  EXPECT_EQ(s.run, 64u);
  CsvReader csv(dir + "/p.csv");
  // (index, payload, k) -> gathered_power, gathered_facing of locality = input
  std::map<std::string, std::pair<double, std::string>> input;
  std::map<std::string, double> power_of_layout;  // (payload, k) -> power
  size_t compared = 0;
  while (csv.next()) {
    const std::string index = csv.text(csv.column("index")),
                      payload = csv.text(csv.column("payload")), k = csv.text(csv.column("k")),
                      facing = csv.text(csv.column("gathered_facing"));
    const std::string key = index + "|" + payload + "|" + k;
    EXPECT_EQ(csv.number(csv.column("payload_bytes")), payload == "none" ? 0 : std::stod(payload));
    if (payload == "none") {
      EXPECT_EQ(csv.text(csv.column("gathered_power")), "");
      EXPECT_EQ(facing, "");
      continue;
    }
    const double power = csv.number(csv.column("gathered_power"));
    EXPECT_GT(power, 0) << key;
    EXPECT_LT(power, 3 * std::stod(k)) << key;  // r + g + b < 3 per neighbour
    EXPECT_EQ(facing.empty(), payload == "16") << key;
    if (!facing.empty()) {
      EXPECT_LE(std::stod(facing), std::stod(k)) << key;
    }
    if (csv.text(csv.column("locality")) == "input") {
      input[key] = {power, facing};
      power_of_layout[payload + "|" + k] = power;  // the same for every exact back end
    } else {
      ASSERT_EQ(input.count(key), 1u) << key;
      EXPECT_NEAR(power, input[key].first, 1e-9 * power) << key;
      EXPECT_EQ(facing, input[key].second) << key;
      ++compared;
    }
    EXPECT_NEAR(power, power_of_layout[payload + "|" + k], 1e-9 * power) << key;
  }
  EXPECT_EQ(compared, 4u * 3 * 2);
}

// radius_cap = estimate: the estimate's default radius over the data's
// extent (5 % of the cube's diagonal, or of the scene's), recorded in the
// radius column; and the resident memory figure every back end gets.
TEST(Sweep, RadiusCapOfTheEstimateAndResidentMemory) {
  const std::string dir = test::fresh_dir("sweep_radius_cap");
  SweepConfig c = parse_sweep_config(
      "name = \"r\"\nkind = \"index\"\nrepetitions = 1\n[fixed]\npoints = 200000\n"
      "queries = 20\nthreads = 1\nk = 10\n[build]\nindex = [\"jensen\", \"nanoflann\"]\n"
      "[query]\nradius_cap = [\"max_dist\", \"estimate\"]\n",
      "r.toml");
  EXPECT_EQ(run(c, dir).run, 4u);
  CsvReader csv(dir + "/r.csv");
  size_t rows = 0;
  while (csv.next()) {
    ++rows;
    const bool estimate = csv.text(csv.column("radius_cap")) == "estimate";
    EXPECT_EQ(csv.text(csv.column("radius")).empty(), !estimate);
    if (estimate) {
      EXPECT_NEAR(csv.number(csv.column("radius")), 0.05 * std::sqrt(3.0), 1e-9);
    }
    // 200,000 points: their index holds megabytes, far above the page
    // granularity. Empty only where smaps_rollup cannot be read.
    const bool readable = resident_anonymous_bytes().has_value();
    EXPECT_EQ(csv.text(csv.column("resident_bytes")).empty(), !readable);
    if (readable) {
      EXPECT_GT(csv.number(csv.column("resident_bytes")), 4.0);
      EXPECT_LT(csv.number(csv.column("resident_bytes")), 200.0);
    }
  }
  EXPECT_EQ(rows, 4u);

  SweepConfig both = parse_sweep_config(
      "name = \"b\"\nkind = \"index\"\n[fixed]\npoints = 10\nmax_dist = 0.1\n"
      "radius_cap = \"estimate\"\n",
      "b.toml");
  try {
    run(both, test::fresh_dir("sweep_radius_cap_both"));
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("radius_cap"), std::string::npos) << e.what();
  }
}

TEST(Sweep, BadPayloadOrLocalityIsRefusedNamingIt) {
  for (const char* bad : {"payload = [\"none\", \"20\"]", "locality = [\"input\", \"heap\"]"}) {
    const std::string dir = test::fresh_dir("sweep_bad_axis");
    SweepConfig c = parse_sweep_config(
        "name = \"x\"\nkind = \"index\"\n[fixed]\npoints = 10\n[build]\n" + std::string(bad) + "\n",
        "x.toml");
    try {
      run(c, dir);
      FAIL() << bad;
    } catch (const UsageError& e) {
      const std::string name = std::string(bad).substr(0, std::string(bad).find(' '));
      const std::string value = name == "payload" ? "\"20\"" : "\"heap\"";
      EXPECT_NE(std::string(e.what()).find("x.toml:6: " + name + " = " + value + ": must be"),
                std::string::npos)
          << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(dir + "/x.csv"));
  }
}

TEST(Sweep, SceneKindMeasuresThePipeline) {
  const std::string dir = test::fresh_dir("sweep_scene");
  SweepConfig c = parse_sweep_config(
      "name = \"s\"\nkind = \"scene\"\nrepetitions = 1\n[fixed]\nphotons = 20000\nqueries = 50\n"
      "threads = 2\n[build]\nmaps = [\"single\", \"topology\"]\n[query]\nk = [50]\n"
      "precompute = [false, true]\narea = [\"disc\", \"surface\"]\n",
      "s.toml");
  SweepSummary s = run(c, dir);
  EXPECT_EQ(s.builds, 2u);
  EXPECT_EQ(s.run, 8u);
  CsvReader csv(dir + "/s.csv");
  int row = 0;
  while (csv.next()) {
    const bool pre = csv.text(csv.column("precompute")) == "true";
    const bool single = csv.text(csv.column("maps")) == "single";
    // Jensen is exact: the same answer as brute, to rounding (with the
    // surface area too: brute's maps get their own MapSurfaces).
    if (!pre) {
      EXPECT_LT(csv.number(csv.column("rel_rmse")), 1e-5) << row;
    }
    if (single && !pre) {
      EXPECT_LT(csv.number(csv.column("rel_rmse_single")), 1e-5);
    }
    EXPECT_EQ(csv.text(csv.column("precompute_median_s")).empty(), !pre);
    EXPECT_GT(csv.number(csv.column("mean_e")), 0);
    EXPECT_EQ(csv.number(csv.column("map_count")) == 1, single);  // Cornell: 16 at alpha 30
    EXPECT_GT(csv.number(csv.column("bytes_per_photon")), 0);
    EXPECT_GT(csv.number(csv.column("trace_median_s")), 0);
    ++row;
  }
  EXPECT_EQ(row, 8);
}

// merged maps depend on k, a query parameter: each k gets its own merge, and
// the brute-force check uses the same maps (Jensen is exact against it).
TEST(Sweep, SceneKindMergesForEachK) {
  const std::string dir = test::fresh_dir("sweep_merged");
  SweepConfig c = parse_sweep_config(
      "name = \"s\"\nkind = \"scene\"\nrepetitions = 1\n[fixed]\nphotons = 20000\nqueries = 50\n"
      "threads = 2\nindex = \"jensen\"\n[build]\nmaps = [\"topology\", \"merged\"]\n"
      "[query]\nk = [25, 400]\n",
      "s.toml");
  SweepSummary s = run(c, dir);
  EXPECT_EQ(s.builds, 2u);
  EXPECT_EQ(s.run, 4u);
  CsvReader csv(dir + "/s.csv");
  std::map<std::string, double> maps;  // by mode and k
  while (csv.next()) {
    const std::string key = csv.text(csv.column("maps")) + " " + csv.text(csv.column("k"));
    EXPECT_EQ(csv.text(csv.column("merge_below")), "2");
    EXPECT_LT(csv.number(csv.column("rel_rmse")), 1e-5) << key;
    maps[key] = csv.number(csv.column("map_count"));
  }
  ASSERT_EQ(maps.size(), 4u);
  EXPECT_EQ(maps["topology 25"], maps["topology 400"]);
  EXPECT_LE(maps["merged 25"], maps["topology 25"]);
  EXPECT_LT(maps["merged 400"], maps["merged 25"]);  // 800 photons a map: more merges
}

// A reference file for the furnace (faces 0..5: x_min, x_max, y_min, y_max,
// z_min, z_max of [-0.5, 0.5]^3, normals inward), whose indirect irradiance
// is pi Le rho / (1 - rho) everywhere: pi at le = 1, rho = 0.5. A 4 x 4 grid
// over the middle of every face, tagged interior, and one row per face near
// an edge, tagged boundary; `face` of the last row is `last_face`.
std::string furnace_reference(int last_face = 5) {
  std::ostringstream s;
  s << "x,y,z,nx,ny,nz,face,region,e_r,e_g,e_b,se_r,se_g,se_b\n";
  for (int f = 0; f < 6; ++f) {
    const int axis = f / 2;
    const double sign = f % 2 == 0 ? 1 : -1;
    for (int i = 0; i <= 16; ++i) {
      double p[3], n[3] = {0, 0, 0};
      p[axis] = -sign * 0.5;
      p[(axis + 1) % 3] = i < 16 ? 0.4 * ((i / 4) / 3.0 - 0.5) : 0.48;
      p[(axis + 2) % 3] = i < 16 ? 0.4 * ((i % 4) / 3.0 - 0.5) : 0;
      n[axis] = sign;
      s << p[0] << "," << p[1] << "," << p[2] << "," << n[0] << "," << n[1] << "," << n[2] << ","
        << (f == 5 && i == 16 ? last_face : f) << "," << (i < 16 ? "interior" : "boundary")
        << ",3.14159265,3.14159265,3.14159265,0.001,0.001,0.001\n";
    }
  }
  return s.str();
}

TEST(Sweep, SceneKindScoresAgainstAReference) {
  const std::string dir = test::fresh_dir("sweep_reference");
  const std::string ref = dir + "/furnace_ref.csv";
  test::write_file(ref, furnace_reference());
  SweepConfig c = parse_sweep_config(
      "name = \"s\"\nkind = \"scene\"\nrepetitions = 1\n[fixed]\nscene = \"furnace\"\n"
      "photons = 50000\nthreads = 2\nmax_dist = 0.2\nbrute_check = false\nreference = \"" +
          ref +
          "\"\n"
          "[query]\nk = [50, 400]\n",
      "s.toml");
  run(c, dir);
  CsvReader csv(dir + "/s.csv");
  std::map<long, double> interior;
  while (csv.next()) {
    auto num = [&](const char* col) { return csv.number(csv.column(col)); };
    auto empty = [&](const char* col) { return csv.text(csv.column(col)).empty(); };
    EXPECT_TRUE(empty("rel_rmse")) << "brute_check = false";
    EXPECT_EQ(num("err_bad"), 0);
    EXPECT_EQ(num("err_ref_limited"), 0);
    EXPECT_NEAR(num("err_ref_se"), 0.001 / 3.14159265, 1e-6);
    // Interior points of a uniform field: the estimate's noise, 1 / sqrt(k) at most.
    EXPECT_LT(num("err_rel_rmse_interior"), 1 / std::sqrt(num("k")));
    EXPECT_TRUE(empty("err_rel_rmse_crease"));  // no such points
    // Near an edge the disc is partly empty in topology mode: biased low.
    EXPECT_LT(num("err_rel_bias_boundary"), num("err_rel_bias_interior"));
    EXPECT_NEAR(num("err_rel_rmse") * 3.14159265, num("err_rmse"), 1e-6);
    interior[long(num("k"))] = num("err_rel_rmse_interior");
  }
  ASSERT_EQ(interior.size(), 2u);
  EXPECT_LT(interior[400], interior[50]);  // more photons per estimate, less noise
}

TEST(Sweep, ReferenceOfAnotherSceneIsRefusedBeforeAnyRow) {
  const std::string dir = test::fresh_dir("sweep_reference_bad");
  const std::string ref = dir + "/ref.csv";
  test::write_file(ref, furnace_reference(6));  // the furnace has faces 0..5
  SweepConfig c = parse_sweep_config(
      "name = \"s\"\nkind = \"scene\"\nrepetitions = 1\n[fixed]\nscene = \"furnace\"\n"
      "photons = 2000\nthreads = 1\nreference = \"" +
          ref + "\"\n",
      "s.toml");
  try {
    run(c, dir);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ref.csv:103: face 6 is not a polygon"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/s.csv"));

  // The same polygons, but the id of another scene (its materials, say).
  std::istringstream rows(furnace_reference());
  std::string line, tagged;
  for (bool header = true; std::getline(rows, line); header = false)
    tagged += line + (header ? ",scene_id\n" : ",0123456789abcdef\n");
  test::write_file(ref, tagged);
  try {
    run(c, dir);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ref.csv:2: scene_id 0123456789abcdef is another scene's"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/s.csv"));
  c = parse_sweep_config(
      "name = \"s\"\nkind = \"scene\"\n[fixed]\nreference = \"" + dir + "/absent.csv\"\n",
      "s.toml");
  try {
    run(c, dir);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.csv: cannot read"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/s.csv"));
}

TEST(Environment, FieldsAreFilled) {
  Environment e = environment();
  EXPECT_FALSE(e.cpu_model.empty());
  EXPECT_FALSE(e.cache_source.empty());
  for (int level = 1; level <= 3; ++level) EXPECT_NE(data_cache(e.caches, level), nullptr);
  for (const CacheLevel& c : e.caches) EXPECT_FALSE(c.source.empty()) << cache_name(c);
  EXPECT_FALSE(e.compiler.empty());
  EXPECT_FALSE(e.git_revision.empty());
  EXPECT_FALSE(e.build_type.empty());
  EXPECT_NE(e.libraries.find("oneTBB 20"), std::string::npos) << e.libraries;
  EXPECT_EQ(e.date.size(), 20u);  // 2024-05-01T12:00:00Z
  EXPECT_EQ(e.date.back(), 'Z');
  EXPECT_GE(e.threads, 1);
}

TEST(Environment, PmlabCachesOverrides) {
  ::setenv("PMLAB_CACHES", "L1d=32K,L2=2M/64/16,L3=16M", 1);
  Environment e = environment();
  ::unsetenv("PMLAB_CACHES");
  EXPECT_EQ(e.cache_bytes(1), 32u << 10);
  EXPECT_EQ(e.cache_bytes(2), 2u << 20);
  EXPECT_EQ(e.cache_bytes(3), 16u << 20);
  EXPECT_EQ(data_cache(e.caches, 2)->ways, 16u);
  EXPECT_EQ(data_cache(e.caches, 3)->source, "env");
  EXPECT_EQ(e.cache_source, "PMLAB_CACHES");
  ::setenv("PMLAB_CACHES", "L3=8M", 1);
  e = environment();
  ::unsetenv("PMLAB_CACHES");
  EXPECT_EQ(e.cache_bytes(3), 8u << 20);
  EXPECT_EQ(e.cache_source.rfind("PMLAB_CACHES, then ", 0), 0u);
  ::setenv("PMLAB_CACHES", "L2=lots", 1);
  EXPECT_THROW(environment(), UsageError);
  ::unsetenv("PMLAB_CACHES");
}

// The harness-cost figure: a grid of near-empty points (1 point,
// 1 query), where what run_sweep adds (grid, CSV rows, key matching) is
// all there is beside the kind's own work. Printed, not asserted: no timed tests.
TEST(Sweep, HarnessCostOfNearEmptyPoints) {
  const std::string dir = test::fresh_dir("sweep_harness");
  SweepConfig c = parse_sweep_config(
      "name = \"n\"\nkind = \"index\"\nrepetitions = 1\n[fixed]\npoints = 1\nqueries = 1\n"
      "threads = 1\n[build]\nseed = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n[query]\n"
      "k = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n",
      "n.toml");
  SweepSummary s = run(c, dir);
  EXPECT_EQ(s.run, 100u);
  const double harness = s.total_s - s.kind_s;
  EXPECT_GE(harness, 0);
  std::cout << "[ harness  ] " << s.run << " points: total " << s.total_s * 1e3 << " ms, kind "
            << s.kind_s * 1e3 << " ms, harness " << harness / double(s.run) * 1e6
            << " us per point\n";
}

}  // namespace
}  // namespace pmlab
