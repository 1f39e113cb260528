// pmlab info as a user runs it: the JSON keys, PMLAB_CACHES overrides, and a
// bad PMLAB_CACHES refused with exit 2.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace pmlab {
namespace {

using test::run_pmlab;
using test::RunResult;

// The cache objects by name ("L1d", "L2", ...).
nlohmann::json by_name(const nlohmann::json& caches) {
  nlohmann::json out = nlohmann::json::object();
  for (const nlohmann::json& c : caches) out[c["name"].get<std::string>()] = c;
  return out;
}

TEST(InfoCli, JsonHasTheKeys) {
  RunResult r = run_pmlab({"info", "--json", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["command"], "info");
  EXPECT_EQ(j["threads"], 1);
  EXPECT_TRUE(j["time_s"]["total"].is_number());
  for (const char* key :
       {"cpu_model", "cache_source", "compiler", "flags", "build_type", "git_revision", "date"})
    EXPECT_TRUE(j[key].is_string()) << key;
  EXPECT_GE(j["cores"].get<int>(), 1);
  ASSERT_TRUE(j["caches"].is_array());
  const nlohmann::json caches = by_name(j["caches"]);
  for (const char* name : {"L1d", "L2", "L3"}) EXPECT_TRUE(caches.contains(name)) << name;
  for (const nlohmann::json& c : j["caches"]) {
    EXPECT_TRUE(c["level"].is_number_integer()) << c;
    EXPECT_TRUE(c["type"] == "Data" || c["type"] == "Instruction" || c["type"] == "Unified") << c;
    for (const char* key : {"size_bytes", "line_bytes", "ways"})
      EXPECT_TRUE(c[key].is_null() || c[key].get<long>() > 0) << key << " " << c;
    const std::string source = c["source"];
    EXPECT_TRUE(source == "sysfs" || source == "cpuid" || source == "env" || source == "unknown")
        << c;
    EXPECT_EQ(c["size_bytes"].is_null(), source == "unknown") << c;
    EXPECT_TRUE(c["note"].is_null() || c["note"].is_string()) << c;
  }
  EXPECT_EQ(caches["L1d"]["level"], 1);
  EXPECT_EQ(caches["L1d"]["type"], "Data");
  EXPECT_EQ(caches["L3"]["type"], "Unified");
}

TEST(InfoCli, PmlabCachesOverrideShowsEnv) {
  RunResult r = run_pmlab({"info", "--json"}, {"PMLAB_CACHES=L1d=32K,L2=2M/64/16,L3=32M"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["cache_source"], "PMLAB_CACHES");
  const nlohmann::json c = by_name(j["caches"]);
  EXPECT_EQ(c["L1d"]["size_bytes"], 32 << 10);
  EXPECT_TRUE(c["L1d"]["line_bytes"].is_null());
  EXPECT_TRUE(c["L1d"]["ways"].is_null());
  EXPECT_EQ(c["L2"]["size_bytes"], 2 << 20);
  EXPECT_EQ(c["L2"]["line_bytes"], 64);
  EXPECT_EQ(c["L2"]["ways"], 16);
  EXPECT_EQ(c["L3"]["size_bytes"], 32 << 20);
  EXPECT_TRUE(c["L3"]["note"].is_null());
  for (const char* name : {"L1d", "L2", "L3"}) EXPECT_EQ(c[name]["source"], "env") << name;
  // One level: the others keep their hardware source.
  r = run_pmlab({"info", "--json"}, {"PMLAB_CACHES=L3=16M"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json k = nlohmann::json::parse(r.out);
  EXPECT_EQ(k["cache_source"].get<std::string>().rfind("PMLAB_CACHES, then ", 0), 0u);
  EXPECT_EQ(by_name(k["caches"])["L3"]["source"], "env");
  EXPECT_NE(by_name(k["caches"])["L1d"]["source"], "env");
}

TEST(InfoCli, HumanTable) {
  RunResult r = run_pmlab({"info"}, {"PMLAB_CACHES=L1d=48K/64/12,L2=1M,L3=32M"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("cpu_model"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("L1d   Data         48K     64B   12    env"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("L2    Unified      1M      -     -     env"), std::string::npos) << r.out;
}

TEST(InfoCli, BadPmlabCachesExitsTwo) {
  for (const char* bad : {"L2=lots", "L4=1M", "L2=1M/64/0"}) {
    RunResult r = run_pmlab({"info", "--json"}, {std::string("PMLAB_CACHES=") + bad});
    test::expect_failure(r, 2, "PMLAB_CACHES");
    EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace pmlab
