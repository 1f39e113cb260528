// pmlab irradiance as a user runs it: the furnace's known answer through the
// CLI, the output CSV (query columns carried through, face -1 resolved), the
// JSON of the CLI contract in every mode, photon-file reuse, thread-count
// independence, and every bad input with its exit code, a message naming the
// flag, file or line, and no output file (not even a temporary) left behind.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "base/csv.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace pmlab {
namespace {

using test::expect_failure;
using test::run_pmlab;
using test::RunResult;
using test::stray_files;
using test::write_file;
using Args = std::vector<std::string>;

constexpr double kPi = 3.14159265358979323846;

// The furnace's faces (builtin_scenes.cpp): 0 x_min, 1 x_max, 2 y_min, 3 y_max,
// 4 z_min, 5 z_max of the cube [-0.5, 0.5]^3, normals into the cube.
const char* const kFaceNames[6] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};

// A 5 x 5 grid over the middle 60 % of every face, at least a search radius
// from the edges; every other row asks pmlab to find the face (-1). An extra
// leading column `region` (the face's name, one quoted) is carried through.
std::string furnace_queries() {
  std::ostringstream s;
  s << "region,x,y,z,nx,ny,nz,face\n";
  int row = 0;
  for (int f = 0; f < 6; ++f) {
    const int axis = f / 2;
    const double sign = f % 2 == 0 ? 1 : -1;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j, ++row) {
        double p[3], n[3] = {0, 0, 0};
        p[axis] = -sign * 0.5;
        p[(axis + 1) % 3] = 0.6 * (i / 4.0 - 0.5);
        p[(axis + 2) % 3] = 0.6 * (j / 4.0 - 0.5);
        n[axis] = sign;
        s << (row == 7 ? "\"face, x_min\"" : kFaceNames[f]) << "," << p[0] << "," << p[1] << ","
          << p[2] << "," << n[0] << "," << n[1] << "," << n[2] << "," << (row % 2 ? -1 : f) << "\n";
      }
  }
  return s.str();
}

using test::cornell_queries;

struct Row {
  std::vector<std::string> fields;
  double e[3];
  long n_found;
  double r2;
};

struct Output {
  std::vector<std::string> columns;
  std::vector<Row> rows;
  double mean_e_g = 0;
};

Output read_output(const std::string& path) {
  CsvReader csv(path);
  Output o;
  o.columns = csv.columns();
  const size_t er = csv.column("e_r"), eg = csv.column("e_g"), eb = csv.column("e_b");
  const size_t nf = csv.column("n_found"), r2 = csv.column("r2");
  while (csv.next()) {
    Row r;
    for (size_t c = 0; c < o.columns.size(); ++c) r.fields.push_back(csv.text(c));
    r.e[0] = csv.number(er), r.e[1] = csv.number(eg), r.e[2] = csv.number(eb);
    r.n_found = csv.integer(nf);
    r.r2 = csv.number(r2);
    o.mean_e_g += r.e[1];
    o.rows.push_back(r);
  }
  if (!o.rows.empty()) o.mean_e_g /= double(o.rows.size());
  return o;
}

// The CLI contract and issue 4's keys, in every JSON of the command.
void expect_contract(const nlohmann::json& j, const std::vector<std::string>& phases) {
  EXPECT_EQ(j["command"], "irradiance");
  EXPECT_TRUE(j["threads"].is_number_integer());
  EXPECT_GE(j["threads"].get<int>(), 1);
  for (const std::string& phase : phases) {
    EXPECT_TRUE(j["time_s"][phase].is_number()) << phase;
    if (j["time_s"][phase].is_number()) {
      EXPECT_GE(j["time_s"][phase].get<double>(), 0) << phase;
    }
  }
  for (const char* key : {"maps", "emitted", "stored"})
    EXPECT_TRUE(j[key].is_number_unsigned()) << key;
  EXPECT_GE(j["stored"].get<uint64_t>(), 1u);
  for (const char* key : {"index", "payload", "total"})
    EXPECT_GT(j["bytes_per_photon"][key].get<double>(), 0) << key;
}

const std::vector<std::string> kPhases = {"load",    "trace",    "partition",
                                          "balance", "estimate", "total"};

RunResult irradiance(const Args& extra) {
  Args args{"irradiance"};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_pmlab(args);
}

// Appends the flags, and --photons 2e4 unless they set the photons.
void with_photons(Args& args, const Args& flags) {
  args.insert(args.end(), flags.begin(), flags.end());
  if (std::find(flags.begin(), flags.end(), "--photons") == flags.end() &&
      std::find(flags.begin(), flags.end(), "--photons-in") == flags.end()) {
    args.push_back("--photons");
    args.push_back("2e4");
  }
}

// The brief's run: topology maps, k = 200, face-interior queries.
TEST(IrradianceCli, FurnaceTopologyGivesTheAnalyticIrradiance) {
  const std::string queries = write_file("irr-furnace/q.csv", furnace_queries());
  const std::string dir = test::fresh_dir("irr-furnace-out");
  const std::string out = dir + "/E.csv";
  RunResult r = irradiance({"--scene", "furnace", "--photons", "200000", "--maps", "topology",
                            "--k", "200", "--queries", queries, "--out", out, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  expect_contract(j, kPhases);
  EXPECT_EQ(j["mode"], "topology");
  EXPECT_EQ(j["maps"], 6);
  EXPECT_EQ(j["k"], 200);
  EXPECT_EQ(j["queries"], 150);
  EXPECT_EQ(j["precomputed"], false);
  EXPECT_FALSE(j.contains("auto"));
  EXPECT_FALSE(j["time_s"].contains("precompute"));
  EXPECT_GE(j["stored"].get<uint64_t>(), 200000u);
  // Default --max-dist: 5 % of the diagonal sqrt(3).
  EXPECT_NEAR(j["max_dist"].get<double>(), 0.05 * std::sqrt(3.0), 1e-6);
  EXPECT_NE(r.err.find("photon maps (topology)"), std::string::npos) << r.err;  // the summary

  Output o = read_output(out);
  EXPECT_EQ(o.columns, (std::vector<std::string>{"region", "x", "y", "z", "nx", "ny", "nz", "face",
                                                 "e_r", "e_g", "e_b", "n_found", "r2"}));
  ASSERT_EQ(o.rows.size(), 150u);
  const double expected = kPi * 1 * 0.5 / (1 - 0.5);
  const double r2max = std::pow(j["max_dist"].get<double>(), 2);
  double face_sum[6] = {};
  for (size_t i = 0; i < o.rows.size(); ++i) {
    const Row& row = o.rows[i];
    const int f = int(i / 25);
    EXPECT_EQ(row.fields[0], i == 7 ? "face, x_min" : kFaceNames[f]) << i;  // carried through
    EXPECT_EQ(row.fields[7], std::to_string(f)) << i;                       // -1 resolved
    EXPECT_EQ(row.e[0], row.e[1]) << i;                                     // a grey scene
    EXPECT_EQ(row.e[1], row.e[2]) << i;
    EXPECT_EQ(row.n_found, 200) << i;  // interior: k photons within the radius, all in front
    EXPECT_GT(row.r2, 0) << i;
    EXPECT_LE(row.r2, r2max * (1 + 1e-6)) << i;
    face_sum[f] += row.e[1];
  }
  EXPECT_NEAR(o.mean_e_g / expected, 1, 0.05) << o.mean_e_g;
  for (int f = 0; f < 6; ++f) EXPECT_NEAR(face_sum[f] / 25 / expected, 1, 0.10) << kFaceNames[f];
  EXPECT_EQ(stray_files(dir), "E.csv ");

  // Christensen's precomputation: close values, and its own phase and figures.
  const std::string pre_out = dir + "/P.csv";
  RunResult p =
      irradiance({"--scene", "furnace", "--photons", "200000", "--maps", "topology", "--k", "200",
                  "--precompute", "--queries", queries, "--out", pre_out, "--json"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  nlohmann::json jp = nlohmann::json::parse(p.out);
  std::vector<std::string> phases = kPhases;
  phases.push_back("precompute");
  expect_contract(jp, phases);
  EXPECT_EQ(jp["precomputed"], true);
  EXPECT_EQ(jp["precompute"]["stride"], 4);
  EXPECT_NEAR(jp["precompute"]["photons"].get<double>(), jp["stored"].get<double>() / 4, 1);
  EXPECT_EQ(jp["precompute"]["payload_bytes_per_photon"]["topology"], 24);
  EXPECT_EQ(jp["precompute"]["payload_bytes_per_photon"]["single"], 36);
  EXPECT_EQ(jp["emitted"], j["emitted"]);  // the same photons
  Output po = read_output(pre_out);
  ASSERT_EQ(po.rows.size(), 150u);
  EXPECT_NEAR(po.mean_e_g / expected, 1, 0.05) << po.mean_e_g;
  EXPECT_NEAR(po.mean_e_g / o.mean_e_g, 1, 0.03);
  double diff2 = 0;
  for (size_t i = 0; i < po.rows.size(); ++i) {
    EXPECT_EQ(po.rows[i].n_found, 1) << i;  // a precomputed photon answered
    // Its squared distance: far below the search radius at this density.
    EXPECT_LT(po.rows[i].r2, 0.1 * r2max) << i;
    diff2 += std::pow(po.rows[i].e[1] / o.rows[i].e[1] - 1, 2);
  }
  // The estimate at a photon nearby: differs by about the estimate's own noise.
  EXPECT_LT(std::sqrt(diff2 / 150), 0.15);
}

TEST(IrradianceCli, SingleAutoHullAndSurface) {
  const std::string queries = write_file("irr-modes/q.csv", furnace_queries());
  const std::string dir = test::fresh_dir("irr-modes-out");
  const double expected = kPi;
  struct Case {
    Args flags;
    std::string mode, area;
    size_t maps;
  };
  const std::vector<Case> cases = {
      {{"--maps", "single"}, "single", "disc", 1},
      {{"--maps", "auto"}, "auto", "disc", 6},
      {{"--maps", "auto", "--min-photons", "1000000"}, "auto", "disc", 1},
      {{"--area", "hull"}, "topology", "hull", 6},
      {{"--maps", "single", "--area", "hull", "--index", "nanoflann"}, "single", "hull", 1},
      {{"--area", "surface"}, "topology", "surface", 6},
      {{"--maps", "single", "--area", "surface"}, "single", "surface", 1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.flags[1] + (c.flags.size() > 2 ? " " + c.flags[2] + " " + c.flags[3] : ""));
    const std::string out = dir + "/E.csv";
    Args args{"--scene", "furnace", "--photons", "1e5",   "--queries",
              queries,   "--out",   out,         "--json"};
    args.insert(args.end(), c.flags.begin(), c.flags.end());
    RunResult r = irradiance(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    nlohmann::json j = nlohmann::json::parse(r.out);
    expect_contract(j, kPhases);
    EXPECT_EQ(j["mode"], c.mode);
    EXPECT_EQ(j["area"], c.area);
    EXPECT_EQ(j["maps"], c.maps);
    EXPECT_EQ(j["partitions"], 6);
    if (c.mode == "auto") {
      EXPECT_EQ(j["auto"]["chose"], c.maps == 1 ? "single" : "topology");
      EXPECT_TRUE(j["auto"]["reason"].is_string());
      EXPECT_FALSE(j["auto"]["reason"].get<std::string>().empty());
      EXPECT_NE(r.err.find(j["auto"]["reason"].get<std::string>()), std::string::npos) << r.err;
    } else {
      EXPECT_FALSE(j.contains("auto"));
    }
    Output o = read_output(out);
    ASSERT_EQ(o.rows.size(), 150u);
    EXPECT_NEAR(o.mean_e_g / expected, 1, 0.06) << o.mean_e_g;
    EXPECT_EQ(stray_files(dir), "E.csv ");
  }
}

TEST(IrradianceCli, PhotonsInGivesTheSameIrradianceAsTracing) {
  const std::string queries = write_file("irr-reuse/q.csv", furnace_queries());
  const std::string dir = test::fresh_dir("irr-reuse-out");
  const std::string photons = dir + "/f.pmph";
  ASSERT_EQ(run_pmlab({"trace", "--scene", "furnace", "--photons", "30000", "--seed", "7", "--out",
                       photons})
                .exit_code,
            0);
  for (const char* precompute : {"", "--precompute"}) {
    Args traced{"--scene", "furnace",   "--photons", "30000", "--seed",
                "7",       "--queries", queries,     "--out", dir + "/traced.csv"};
    Args reused{"--scene", "furnace", "--photons-in",      photons, "--queries",
                queries,   "--out",   dir + "/reused.csv", "--json"};
    if (*precompute) traced.push_back(precompute), reused.push_back(precompute);
    ASSERT_EQ(irradiance(traced).exit_code, 0);
    RunResult r = irradiance(reused);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_GE(j["stored"].get<uint64_t>(), 30000u);
    const std::string a = test::read_file(dir + "/traced.csv");
    EXPECT_FALSE(a.empty());
    EXPECT_EQ(a, test::read_file(dir + "/reused.csv")) << precompute;
  }
  // Another seed gives other values (the comparison above can fail).
  ASSERT_EQ(irradiance({"--scene", "furnace", "--photons", "30000", "--seed", "8", "--queries",
                        queries, "--out", dir + "/other.csv"})
                .exit_code,
            0);
  EXPECT_NE(test::read_file(dir + "/other.csv"), test::read_file(dir + "/traced.csv"));
}

TEST(IrradianceCli, OneAndTwoThreadsWriteTheSameFile) {
  const std::string queries = write_file("irr-threads/q.csv", cornell_queries());
  const std::string dir = test::fresh_dir("irr-threads-out");
  for (const Args& mode : {Args{"--maps", "topology", "--precompute"}, Args{"--maps", "single"},
                           Args{"--maps", "single", "--precompute", "--area", "hull"}}) {
    std::string files[2];
    for (int t = 1; t <= 2; ++t) {
      const std::string out = dir + "/E" + std::to_string(t) + ".csv";
      Args args{"--scene",   "cornell",         "--photons", "40000", "--seed", "5",
                "--threads", std::to_string(t), "--queries", queries, "--out",  out};
      args.insert(args.end(), mode.begin(), mode.end());
      RunResult r = irradiance(args);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      files[t - 1] = test::read_file(out);
    }
    EXPECT_EQ(files[0], files[1]) << mode[1];
    Output o = read_output(dir + "/E1.csv");
    ASSERT_EQ(o.rows.size(), 6u);
    EXPECT_EQ(o.rows[1].fields[6], "0");  // the floor
    EXPECT_EQ(o.rows[3].fields[6], "2");  // the back wall
    EXPECT_EQ(o.rows[5].fields[6], "5");  // the short block's top
    for (const Row& row : o.rows) EXPECT_GT(row.e[0], 0);
  }
}

TEST(IrradianceCli, UsageErrorsExitTwoBeforeAnyWork) {
  const std::string queries = write_file("irr-usage/q.csv", furnace_queries());
  const std::string dir = test::fresh_dir("irr-usage-out");
  const std::string out = dir + "/E.csv";
  auto run = [&](const Args& flags) {
    Args args{"--scene", "furnace", "--queries", queries, "--out", out};
    with_photons(args, flags);
    return irradiance(args);
  };
  expect_failure(run({"--maps", "many"}), 2,
                 "--maps: unknown mode 'many' (known: single, topology, auto, merged)");
  expect_failure(run({"--index", "octree"}), 2, "unknown back end 'octree' (known: brute");
  expect_failure(run({"--k", "0"}), 2, "--k must be at least 1");
  expect_failure(run({"--k", "-1"}), 2, "--k -1: must not be negative");
  expect_failure(run({"--k", "1.5"}), 2, "--k");
  expect_failure(run({"--alpha", "-1"}), 2, "--alpha must be an angle in [0, 180] degrees, got -1");
  expect_failure(run({"--alpha", "181"}), 2,
                 "--alpha must be an angle in [0, 180] degrees, got 181");
  expect_failure(run({"--alpha", "nan"}), 2,
                 "--alpha must be an angle in [0, 180] degrees, got nan");
  expect_failure(run({"--max-dist", "0"}), 2, "--max-dist must be a positive distance");
  expect_failure(run({"--max-dist", "-0.1"}), 2, "--max-dist must be a positive distance");
  expect_failure(run({"--max-dist", "nan"}), 2, "--max-dist must be a positive distance");
  expect_failure(run({"--max-dist", "inf"}), 2, "--max-dist must be a positive distance");
  expect_failure(run({"--area", "square"}), 2,
                 "--area: unknown method 'square' (known: disc, hull, surface)");
  expect_failure(run({"--stride", "0"}), 2, "--stride must be at least 1");
  expect_failure(run({"--stride", "-4"}), 2, "--stride -4: must not be negative");
  expect_failure(run({"--normal-cos", "2"}), 2, "--normal-cos must be in [-1, 1]");
  expect_failure(run({"--disc", "-1"}), 2, "--disc must be a fraction >= 0");
  expect_failure(run({"--min-count", "-1"}), 2, "--min-count -1: must not be negative");
  expect_failure(run({"--min-photons", "-1"}), 2, "--min-photons -1: must not be negative");
  expect_failure(run({"--photons", "0"}), 2, "--photons must be at least 1");
  expect_failure(run({"--photons", "-5"}), 2, "--photons");
  expect_failure(run({"--seam-tolerance", "0"}), 2, "--seam-tolerance");
  expect_failure(irradiance({"--scene", "furnace", "--queries", queries}), 2, "--out is required");
  EXPECT_EQ(stray_files(dir), "");

  // Usage errors come first: before the scene is loaded, before the query
  // file is read, and before the memory estimate of the trace.
  const std::string dark = write_file("irr-usage/dark.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  expect_failure(irradiance({"--scene", dark, "--k", "0", "--queries", queries, "--out", out}), 2,
                 "--k must be at least 1");
  expect_failure(irradiance({"--scene", "furnace", "--photons", "0", "--queries",
                             dir + "/absent.csv", "--out", out}),
                 2, "--photons must be at least 1");
  expect_failure(run({"--photons", "1e15", "--stride", "0"}), 2, "--stride must be at least 1");
  expect_failure(irradiance({"--scene", "furnace", "--maps", "x", "--queries", queries, "--out",
                             dir + "/no/such/dir/E.csv"}),
                 2, "--maps");
  EXPECT_EQ(stray_files(dir), "");
}

TEST(IrradianceCli, InputErrorsExitOneAndLeaveNoFile) {
  const std::string dir = test::fresh_dir("irr-input-out");
  const std::string out = dir + "/E.csv";
  const std::string good = write_file("irr-input/good.csv", furnace_queries());
  auto run = [&](const std::string& queries, const Args& flags = {}) {
    Args args{"--scene", "furnace", "--queries", queries, "--out", out};
    with_photons(args, flags);
    return irradiance(args);
  };
  auto queries = [](const std::string& name, const std::string& rows) {
    return write_file("irr-input/" + name, "x,y,z,nx,ny,nz,face\n" + rows);
  };
  const std::string face_ok = "-0.5,0.1,0.1,1,0,0,0\n";

  const std::string dark =
      write_file("irr-input/dark.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n");
  expect_failure(irradiance({"--scene", dark, "--queries", good, "--out", out}), 1,
                 dark + ": no emitting polygon");
  expect_failure(run(good, {"--albedo-scale", "3"}), 1,
                 "furnace: material 'furnace' has albedo (1.5, 1.5, 1.5) above 1");

  const std::string range = queries("range.csv", face_ok + "-0.5,0.1,0.1,1,0,0,6\n");
  expect_failure(run(range), 1, range + ":3: face 6 is not a polygon of the scene (0..5");
  const std::string far = queries("far.csv", face_ok + face_ok + "-0.4,0.1,0.1,1,0,0,0\n");
  expect_failure(run(far), 1, far + ":4: the point lies 0.1");
  const std::string empty = queries("empty.csv", "0,0,0,1,0,0,-1\n");
  expect_failure(run(empty), 1, empty + ":2: face -1: no polygon within");
  const std::string columns =
      write_file("irr-input/columns.csv", "x,y,z,nx,ny,face\n-0.5,0.1,0.1,1,0,0\n");
  expect_failure(run(columns), 1, columns + ":1: missing column 'nz'");
  const std::string number = queries("number.csv", face_ok + "-0.5,0.1,0.1x,1,0,0,0\n");
  expect_failure(run(number), 1, number + ":3: column 'z': not a number: '0.1x'");
  const std::string zero = queries("zero.csv", "-0.5,0.1,0.1,0,0,0,0\n");
  expect_failure(run(zero), 1, zero + ":2: the normal (nx, ny, nz) is zero");
  const std::string none = queries("none.csv", "");
  expect_failure(run(none), 1, none + ": no query rows");
  expect_failure(run(dir + "/absent.csv"), 1, dir + "/absent.csv: cannot open");
  EXPECT_EQ(stray_files(dir), "");

  // A photon file of another scene, of another version, or not one at all.
  const std::string pdir = test::fresh_dir("irr-input-photons");
  const std::string photons = pdir + "/f.pmph";
  ASSERT_EQ(
      run_pmlab({"trace", "--scene", "furnace", "--photons", "20000", "--out", photons}).exit_code,
      0);
  const std::string cornell = write_file("irr-input/cornell.csv", cornell_queries());
  expect_failure(irradiance({"--scene", "cornell", "--photons-in", photons, "--queries", cornell,
                             "--out", out}),
                 1, photons + ": photon file of another scene");
  std::string bytes = test::read_file(photons);
  ASSERT_GT(bytes.size(), 8u);
  bytes[4] = 7;  // the format version, little-endian u32 at offset 4
  const std::string version = pdir + "/version.pmph";
  std::ofstream(version, std::ios::binary) << bytes;
  expect_failure(run(good, {"--photons-in", version}), 1,
                 version + ": photon file format version 7");
  expect_failure(run(good, {"--photons-in", good}), 1, good + ": not a photon file");
  EXPECT_EQ(stray_files(dir), "");

  // Too many photons for the memory: refused up front, with the estimate:
  // the record, the map's 44-byte payload and bucketkd's 16.5 B of index.
  expect_failure(run(good, {"--photons", "1e15"}), 1,
                 "--photons 1000000000000000 needs about 101 PB (40 B per photon + 61 B for the "
                 "command)");
  // The estimate is the back end's: embree's BVH takes about 100 B more a photon.
  RunResult big = run(good, {"--photons", "1e15", "--index", "embree"});
  EXPECT_EQ(big.exit_code, 1) << big.err;
  EXPECT_EQ(big.err.find("+ 61 B for the command"), std::string::npos) << big.err;
  EXPECT_NE(big.err.find("needs about"), std::string::npos) << big.err;
  EXPECT_EQ(stray_files(dir), "");

  // An unwritable --out.
  expect_failure(irradiance({"--scene", "furnace", "--photons", "2e4", "--queries", good, "--out",
                             dir + "/no/such/dir/E.csv"}),
                 1, dir + "/no/such/dir/E.csv: cannot write");
  expect_failure(
      irradiance({"--scene", "furnace", "--photons", "2e4", "--queries", good, "--out", dir}), 2,
      dir + ": is a directory");
  EXPECT_EQ(stray_files(dir), "");

  // An existing output is left as it was.
  const std::string keep = dir + "/keep.csv";
  std::ofstream(keep) << "old";
  expect_failure(
      irradiance({"--scene", "furnace", "--photons", "2e4", "--queries", far, "--out", keep}), 1,
      "the point lies");
  EXPECT_EQ(test::read_file(keep), "old");
  EXPECT_EQ(stray_files(dir), "keep.csv ");
}

}  // namespace
}  // namespace pmlab
