// The cache description from recorded machines (tests/fixtures): a sysfs
// tree, this AMD virtual machine's CPUID, an Intel leaf 4 composed by hand;
// and PMLAB_CACHES overrides.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <utility>

#include "base/error.h"
#include "study/cpu_caches.h"

namespace pmlab {
namespace {

const std::string kFixtures = std::string(PMLAB_SOURCE_DIR) + "/tests/fixtures/";

// A recorded CPUID table (format in tests/fixtures/README); unlisted queries answer zeros.
CpuidFn recorded_cpuid(const std::string& name) {
  std::map<std::pair<unsigned, unsigned>, CpuidRegs> table;
  std::ifstream in(kFixtures + name);
  EXPECT_TRUE(in) << kFixtures + name;
  for (std::string line; std::getline(in, line);) {
    line = line.substr(0, line.find('#'));
    std::istringstream s(line);
    unsigned long leaf, subleaf, a, b, c, d;
    if (!(s >> std::hex >> leaf >> subleaf >> a >> b >> c >> d)) continue;
    table[{unsigned(leaf), unsigned(subleaf)}] =
        CpuidRegs{uint32_t(a), uint32_t(b), uint32_t(c), uint32_t(d)};
  }
  EXPECT_FALSE(table.empty());
  return [table](unsigned leaf, unsigned subleaf) {
    auto it = table.find({leaf, subleaf});
    return it == table.end() ? CpuidRegs{} : it->second;
  };
}

void expect_level(const CacheLevel& c, int level, CacheType type, size_t size, size_t line,
                  size_t ways, const std::string& source) {
  SCOPED_TRACE(cache_name(c));
  EXPECT_EQ(c.level, level);
  EXPECT_EQ(c.type, type);
  EXPECT_EQ(c.size_bytes, size);
  EXPECT_EQ(c.line_bytes, line);
  EXPECT_EQ(c.ways, ways);
  EXPECT_EQ(c.source, source);
}

TEST(CpuCaches, SysfsIntelFixture) {
  const CacheReport r = read_sysfs_caches(kFixtures + "sysfs-intel");
  EXPECT_EQ(r.source, "sysfs");
  ASSERT_EQ(r.levels.size(), 4u);
  expect_level(r.levels[0], 1, CacheType::Data, 48u << 10, 64, 12, "sysfs");
  expect_level(r.levels[1], 1, CacheType::Instruction, 32u << 10, 64, 8, "sysfs");
  expect_level(r.levels[2], 2, CacheType::Unified, 1280u << 10, 64, 10, "sysfs");
  expect_level(r.levels[3], 3, CacheType::Unified, 24u << 20, 64, 12, "sysfs");
  for (const CacheLevel& c : r.levels) EXPECT_EQ(c.note, "");
  EXPECT_EQ(describe_caches(r.levels),
            "L1d:48K/64B/12w/sysfs;L1i:32K/64B/8w/sysfs;L2:1280K/64B/10w/sysfs;"
            "L3:24M/64B/12w/sysfs");
}

TEST(CpuCaches, SysfsAbsentGivesNoLevels) {
  EXPECT_TRUE(read_sysfs_caches(kFixtures + "no-such-dir").levels.empty());
}

// This machine: leaves 4 and 0x8000001D are zeros, the legacy leaves answer;
// their L3 is the package's aggregate, so unknown, with the figure in the note.
TEST(CpuCaches, CpuidAmdVmLegacyLeaves) {
  const CacheReport r = decode_cpuid_caches(recorded_cpuid("cpuid-amd-vm.txt"));
  EXPECT_EQ(r.source, "cpuid 0x80000005/6 (its L3 of 508M is the package's: unknown)");
  ASSERT_EQ(r.levels.size(), 4u);
  expect_level(r.levels[0], 1, CacheType::Data, 48u << 10, 64, 12, "cpuid");
  expect_level(r.levels[1], 1, CacheType::Instruction, 32u << 10, 64, 8, "cpuid");
  expect_level(r.levels[2], 2, CacheType::Unified, 1u << 20, 64, 8, "cpuid");
  expect_level(r.levels[3], 3, CacheType::Unified, 0, 0, 0, "unknown");
  EXPECT_NE(r.levels[3].note.find("508M"), std::string::npos) << r.levels[3].note;
  EXPECT_NE(r.levels[3].note.find("PMLAB_CACHES"), std::string::npos) << r.levels[3].note;
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(r.levels[i].note, "");
  EXPECT_EQ(describe_caches(r.levels),
            "L1d:48K/64B/12w/cpuid;L1i:32K/64B/8w/cpuid;L2:1M/64B/8w/cpuid;L3:unknown");
  EXPECT_EQ(data_cache_bytes(r.levels, 1), 48u << 10);
  EXPECT_EQ(data_cache_bytes(r.levels, 2), 1u << 20);
  EXPECT_EQ(data_cache_bytes(r.levels, 3), 0u);
}

TEST(CpuCaches, CpuidIntelLeaf4) {
  const CacheReport r = decode_cpuid_caches(recorded_cpuid("cpuid-intel-leaf4.txt"));
  EXPECT_EQ(r.source, "cpuid 4");
  ASSERT_EQ(r.levels.size(), 4u);
  expect_level(r.levels[0], 1, CacheType::Data, 32u << 10, 64, 8, "cpuid");
  expect_level(r.levels[1], 1, CacheType::Instruction, 32u << 10, 64, 8, "cpuid");
  expect_level(r.levels[2], 2, CacheType::Unified, 256u << 10, 64, 4, "cpuid");
  expect_level(r.levels[3], 3, CacheType::Unified, 8u << 20, 64, 16, "cpuid");
  for (const CacheLevel& c : r.levels) EXPECT_EQ(c.note, "");
}

// Partitions multiply the size; AMD's 0x8000001D shares leaf 4's layout.
TEST(CpuCaches, CpuidDeterministicLeafPartitionsAndAmdLeaf) {
  const CpuidFn cpuid = [](unsigned leaf, unsigned subleaf) {
    if (leaf == 0) return CpuidRegs{1, 0, 0, 0};  // no leaf 4
    if (leaf == 0x80000000u) return CpuidRegs{0x80000021u, 0, 0, 0};
    // L2 unified: 8 ways, 2 partitions, 64 B, 512 sets = 512K.
    if (leaf == 0x8000001Du && subleaf == 0)
      return CpuidRegs{0x143, (7u << 22) | (1u << 12) | 63u, 511, 0};
    return CpuidRegs{};
  };
  const CacheReport r = decode_cpuid_caches(cpuid);
  EXPECT_EQ(r.source, "cpuid 0x8000001d");
  ASSERT_EQ(r.levels.size(), 1u);
  expect_level(r.levels[0], 2, CacheType::Unified, 512u << 10, 64, 8, "cpuid");
  EXPECT_TRUE(decode_cpuid_caches(CpuidFn()).levels.empty());
  EXPECT_TRUE(decode_cpuid_caches([](unsigned, unsigned) { return CpuidRegs{}; }).levels.empty());
}

TEST(CpuCaches, OverridesParse) {
  const std::vector<CacheLevel> o =
      parse_cache_overrides("L1d=48K, l2 = 1M/64/16,L3=32M,L1i=32768");
  ASSERT_EQ(o.size(), 4u);
  expect_level(o[0], 1, CacheType::Data, 48u << 10, 0, 0, "env");
  expect_level(o[1], 2, CacheType::Unified, 1u << 20, 64, 16, "env");
  expect_level(o[2], 3, CacheType::Unified, 32u << 20, 0, 0, "env");
  expect_level(o[3], 1, CacheType::Instruction, 32u << 10, 0, 0, "env");
  EXPECT_EQ(parse_cache_overrides("l1=48k").at(0).size_bytes, 48u << 10);
  EXPECT_TRUE(parse_cache_overrides("").empty());
  for (const char* bad : {"L4=1M", "L2=lots", "L2", "L2=0", "L2=1M/0", "L2=1M/64/x", "L2=1M/64/8/2",
                          "L2=1.5M", "L2=1M,L2=2M", "L1=32K,L1d=48K", "L2=99999999999999999999K",
                          "L2=1M/64K", "L2=1M/", "L2=", "L3=17179869185G" /* wraps */}) {
    try {
      parse_cache_overrides(bad);
      ADD_FAILURE() << bad << " parsed";
    } catch (const UsageError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("PMLAB_CACHES: ", 0), 0u) << what;
      const std::string item = bad;
      const std::string named = item.substr(item.find(',') + 1);  // the item at fault
      EXPECT_NE(what.find("'" + named + "'"), std::string::npos) << what;
    }
  }
}

TEST(CpuCaches, OverridesReplaceLevels) {
  CacheReport r = decode_cpuid_caches(recorded_cpuid("cpuid-amd-vm.txt"));
  const std::string hardware = r.source;
  apply_cache_overrides(r, parse_cache_overrides("L3=32M/64/16"));
  EXPECT_EQ(r.source, "PMLAB_CACHES, then " + hardware);
  ASSERT_EQ(r.levels.size(), 4u);
  expect_level(r.levels[0], 1, CacheType::Data, 48u << 10, 64, 12, "cpuid");
  expect_level(r.levels[3], 3, CacheType::Unified, 32u << 20, 64, 16, "env");
  EXPECT_EQ(r.levels[3].note, "");
  apply_cache_overrides(r, parse_cache_overrides("L1d=32K,L2=2M"));
  EXPECT_EQ(r.source, "PMLAB_CACHES");
  expect_level(r.levels[0], 1, CacheType::Data, 32u << 10, 0, 0, "env");
  expect_level(r.levels[1], 1, CacheType::Instruction, 32u << 10, 64, 8, "cpuid");
  expect_level(r.levels[2], 2, CacheType::Unified, 2u << 20, 0, 0, "env");
  EXPECT_EQ(describe_caches(r.levels),
            "L1d:32K/env;L1i:32K/64B/8w/cpuid;L2:2M/env;L3:32M/64B/16w/env");
}

TEST(CpuCaches, FormatBytes) {
  EXPECT_EQ(format_bytes(0), "0");
  EXPECT_EQ(format_bytes(512), "512");
  EXPECT_EQ(format_bytes(48u << 10), "48K");
  EXPECT_EQ(format_bytes(508u << 20), "508M");
  EXPECT_EQ(format_bytes(size_t(3) << 30), "3G");
  EXPECT_EQ(format_bytes(1536), "1536");
}

}  // namespace
}  // namespace pmlab
