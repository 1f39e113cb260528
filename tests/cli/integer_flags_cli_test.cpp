// Every integer flag of every subcommand reads one way (src/cli/integer_option.h):
// "2e5" is 200000, and a value that does not fit its flag (too large, 2^64,
// 1e23, negative, fractional, hex, trailing text, empty) exits 2 naming the
// flag, the text and why. The table below lists the flags; the first test
// checks it against the integer options every subcommand's --help shows, so
// a new integer flag cannot be left out of it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace pmlab {
namespace {

using test::expect_failure;
using test::run_pmlab;
using test::RunResult;

const std::string kU64 = "18446744073709551615", kI64 = "9223372036854775807", kU32 = "4294967295",
                  kI32 = "2147483647";

struct IntegerFlag {
  std::string command, flag, max;  // accepted: 0..max
};

// Each subcommand's integer flags and the largest value each takes (all take 0).
std::vector<IntegerFlag> integer_flags() {
  std::vector<IntegerFlag> flags;
  auto add = [&](const std::vector<std::string>& commands,
                 const std::vector<std::pair<std::string, std::string>>& list) {
    for (const std::string& c : commands)
      for (const auto& [flag, max] : list) flags.push_back({c, flag, max});
  };
  add({"scene", "knn", "trace", "partition", "irradiance", "render", "reference", "sweep", "info",
       "samples", "compare"},
      {{"--threads", "1024"}});
  add({"trace", "partition", "irradiance", "render"},
      {{"--photons", kU64}, {"--seed", kU64}, {"--max-depth", kI32}, {"--batch", kU32}});
  add({"irradiance", "render"},
      {{"--min-photons", kU64}, {"--k", kU64}, {"--min-count", kU64}, {"--stride", kU64}});
  add({"render"}, {{"--width", kI32},
                   {"--height", kI32},
                   {"--samples", kI32},
                   {"--light-samples", kI32},
                   {"--final-gather", kI32}});
  add({"reference"}, {{"--paths", kU64},
                      {"--seed", kU64},
                      {"--max-depth", kI32},
                      {"--width", kI32},
                      {"--height", kI32}});
  add({"knn"}, {{"--k", kI64}});
  add({"samples"}, {{"--n", kU64}, {"--seed", kU64}});
  return flags;
}

// A decimal number plus one ("18446744073709551615" -> "18446744073709551616").
std::string plus_one(std::string digits) {
  for (size_t i = digits.size(); i-- > 0;) {
    if (digits[i] != '9') {
      ++digits[i];
      return digits;
    }
    digits[i] = '0';
  }
  return "1" + digits;
}

std::vector<std::string> subcommands() {
  RunResult r = run_pmlab({"--help"});
  std::istringstream lines(r.out);
  std::vector<std::string> names;
  bool in_list = false;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("Subcommands:", 0) == 0) {
      in_list = true;
      continue;
    }
    // "  knn    Nearest neighbours ..." (no std::regex: gcc 12 under ASan
    // warns about its internals with -Werror).
    std::istringstream words(line);
    std::string name;
    if (in_list && line.rfind("  ", 0) == 0 && line.size() > 2 && line[2] != ' ' && words >> name &&
        name.find_first_not_of("abcdefghijklmnopqrstuvwxyz") == std::string::npos)
      names.push_back(name);
  }
  return names;
}

TEST(IntegerFlagsCli, TheTableHoldsEveryIntegerOptionOfEverySubcommand) {
  const std::vector<std::string> commands = subcommands();
  ASSERT_GE(commands.size(), 11u);
  std::set<std::string> shown, listed;
  for (const std::string& c : commands) {
    RunResult r = run_pmlab({c, "--help"});
    ASSERT_EQ(r.exit_code, 0) << c;
    std::istringstream lines(r.out);
    // CLI11 names integer types INT and UINT ("--k UINT=200", "--threads UINT:0..1024=0").
    for (std::string line; std::getline(lines, line);) {
      std::istringstream words(line);
      std::string flag, type;
      if (!(words >> flag >> type) || flag.rfind("--", 0) != 0) continue;
      const std::string base = type.substr(0, type.find_first_of(":="));
      if (base == "INT" || base == "UINT") shown.insert(c + " " + flag);
    }
  }
  for (const IntegerFlag& f : integer_flags()) listed.insert(f.command + " " + f.flag);
  EXPECT_EQ(shown, listed);
}

TEST(IntegerFlagsCli, EveryIntegerFlagRefusesWhatDoesNotFitWithExitTwo) {
  // The flag alone: its value is read before the required options are
  // checked. (More forms in tests/base/parse_integer_test.cpp.)
  for (const IntegerFlag& f : integer_flags()) {
    const std::string to = "0.." + f.max;
    const std::vector<std::pair<std::string, std::string>> cases = {
        {plus_one(f.max), f.flag + " " + plus_one(f.max) + ": at most " + f.max},
        {"18446744073709551616", f.flag + " 18446744073709551616: at most " + f.max},
        {"1e23", f.flag + " 1e23: at most " + f.max},
        {"-1", f.flag + " -1: must not be negative"},
        {"1.5", f.flag + " '1.5': not a whole number (an integer in " + to},
        {"0x10", f.flag + " '0x10': not an integer (an integer in " + to},
        {"12abc", f.flag + " '12abc': not an integer"},
        {"", f.flag + " '': not an integer"},
    };
    std::vector<int> pids;  // the cases of one flag run side by side
    for (const auto& c : cases) pids.push_back(test::spawn_pmlab({f.command, f.flag, c.first}));
    for (size_t i = 0; i < cases.size(); ++i) {
      SCOPED_TRACE(f.command + " " + f.flag + " '" + cases[i].first + "'");
      expect_failure(test::wait_pmlab(pids[i]), 2, cases[i].second);
    }
  }
}

TEST(IntegerFlagsCli, EveryIntegerFlagTakesTheScientificForm) {
  // Parsing gets past the flag: the run then stops at a missing required
  // option, or runs (info).
  for (const IntegerFlag& f : integer_flags()) {
    const std::vector<std::string> values = {"2e0", "0.02e2", "2"};
    std::vector<int> pids;
    for (const std::string& v : values) pids.push_back(test::spawn_pmlab({f.command, f.flag, v}));
    for (size_t i = 0; i < values.size(); ++i) {
      const std::string& value = values[i];
      SCOPED_TRACE(f.command + " " + f.flag + " " + value);
      RunResult r = test::wait_pmlab(pids[i]);
      EXPECT_EQ(r.signal, 0);
      EXPECT_EQ(r.err.find(f.flag + " " + value), std::string::npos) << r.err;
      EXPECT_EQ(r.err.find(f.flag + " '" + value), std::string::npos) << r.err;
      if (r.exit_code != 0) {
        EXPECT_EQ(r.exit_code, 2) << r.err;
        EXPECT_NE(r.err.find("is required"), std::string::npos) << r.err;
      }
    }
  }
}

TEST(IntegerFlagsCli, TheScientificFormIsTheIntegerItNames) {
  RunResult r =
      run_pmlab({"trace", "--scene", "cornell", "--photons", "2e3", "--seed", "1.5e1",
                 "--max-depth", "1e1", "--batch", "1.28e2", "--threads", "2e0", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["photons"], 2000);
  EXPECT_EQ(j["seed"], 15);
  EXPECT_EQ(j["threads"], 2);
  RunResult plain = run_pmlab({"trace", "--scene", "cornell", "--photons", "2000", "--seed", "15",
                               "--max-depth", "10", "--batch", "128", "--threads", "2", "--json"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  nlohmann::json p = nlohmann::json::parse(plain.out);
  EXPECT_EQ(j["stored"], p["stored"]);
  EXPECT_EQ(j["emitted"], p["emitted"]);
  EXPECT_EQ(j["stored_power"], p["stored_power"]);

  RunResult knn = run_pmlab({"knn", "--index", "brute", "--points", "random:1e3", "--queries",
                             "random:1e1", "--k", "1e1", "--json"});
  ASSERT_EQ(knn.exit_code, 0) << knn.err;
  nlohmann::json k = nlohmann::json::parse(knn.out);
  EXPECT_EQ(k["k"], 10);
  EXPECT_EQ(k["n"], 1000);
  EXPECT_EQ(k["queries"], 10);
}

TEST(IntegerFlagsCli, SeedsTakeEverySixtyFourBitValueInEveryCommand) {
  RunResult r =
      run_pmlab({"trace", "--scene", "cornell", "--photons", "100", "--seed", kU64, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["seed"].get<uint64_t>(), UINT64_MAX);
  // reference took "-1" as 2^64-1 while trace refused it: both refuse it now.
  for (const char* command : {"trace", "reference", "samples", "irradiance"})
    expect_failure(run_pmlab({command, "--scene", "cornell", "--seed", "-1"}), 2,
                   "--seed -1: must not be negative");
}

TEST(IntegerFlagsCli, ThreadsAreAtMost1024AndZeroIsAllCores) {
  expect_failure(run_pmlab({"scene", "--scene", "cornell", "--threads", "5000"}), 2,
                 "--threads 5000: at most 1024");
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--photons", "100", "--threads", "1e9"}),
                 2, "--threads 1e9: at most 1024");
  for (const char* threads : {"0", "1024"}) {
    RunResult r = run_pmlab({"scene", "--scene", "cornell", "--threads", threads, "--json"});
    EXPECT_EQ(r.exit_code, 0) << threads << ": " << r.err;
  }
}

TEST(IntegerFlagsCli, SpecParametersReadIntegersTheSameWay) {
  // terrain's n as 2^6, its seed through 2^64-1, nanoflann's leaf as 2e1.
  RunResult r = run_pmlab({"scene", "--scene", "terrain:n=6.4e1,seed=" + kU64, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  RunResult same = run_pmlab({"scene", "--scene", "terrain:n=64,seed=" + kU64, "--json"});
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["bbox_max"], nlohmann::json::parse(same.out)["bbox_max"]);
  expect_failure(run_pmlab({"scene", "--scene", "terrain:seed=-1"}), 2,
                 "'terrain:seed=-1': seed = '-1': must not be negative");
  expect_failure(run_pmlab({"scene", "--scene", "terrain:seed=18446744073709551616"}), 2,
                 "seed = '18446744073709551616': at most " + kU64);
  expect_failure(run_pmlab({"scene", "--scene", "terrain:n=0x40"}), 2,
                 "n = '0x40': not an integer");
  expect_failure(run_pmlab({"scene", "--scene", "terrain:n=1e99"}), 2,
                 "n = '1e99': at most " + kI64);
  const std::vector<std::string> knn = {"knn",       "--points", "random:100", "--queries",
                                        "random:10", "--k",      "2",          "--index"};
  auto with = [&](const std::string& spec) {
    std::vector<std::string> a = knn;
    a.push_back(spec);
    return a;
  };
  EXPECT_EQ(run_pmlab(with("nanoflann:leaf=2e1")).exit_code, 0);
  expect_failure(run_pmlab(with("nanoflann:leaf=2.5")), 2,
                 "'nanoflann:leaf=2.5': leaf = '2.5': not a whole number");
  expect_failure(run_pmlab(with("nanoflann:leaf=1e23")), 2, "leaf = '1e23': at most " + kI64);
  // random:N[:seed] too.
  expect_failure(run_pmlab({"knn", "--points", "random:1.5", "--queries", "random:10", "--k", "2",
                            "--index", "brute"}),
                 2, "random:N[:seed] needs an integer N in 1..1000000000");
  expect_failure(run_pmlab({"knn", "--points", "random:10:-1", "--queries", "random:10", "--k", "2",
                            "--index", "brute"}),
                 2, "random:N[:seed] needs a seed in 0..2^64-1");
}

}  // namespace
}  // namespace pmlab
