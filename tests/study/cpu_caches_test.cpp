// The cache description from recorded machines (tests/fixtures): this AMD
// virtual machine's hwloc topologies and CPUID, an Intel sysfs tree read by
// hwloc, a synthetic hwloc topology with shared caches, an Intel leaf 4
// composed by hand; and PMLAB_CACHES overrides.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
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

// This machine as recorded: hwloc's OS view (no caches: no sysfs cache
// directory), its whole view (CPUID's caches) and the CPUID it read.
CacheSources amd_vm() {
  CacheSources s;
  s.hwloc_os_xml = kFixtures + "hwloc-amd-vm-os.xml";
  s.hwloc_xml = kFixtures + "hwloc-amd-vm.xml";
  s.cpuid = recorded_cpuid("cpuid-amd-vm.txt");
  return s;
}

// Sets an environment variable for a scope, then puts back what was there.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// hwloc on this machine: L1d, L1i and L2 per core from the legacy AMD
// leaves, and the legacy L3 figure (the package's 508 MiB aggregate, ways
// unknown) taken for a cache of each core's own.
TEST(CpuCaches, HwlocAmdVmXml) {
  const CacheReport r = read_hwloc_caches(kFixtures + "hwloc-amd-vm.xml");
  EXPECT_EQ(r.source, "hwloc");
  ASSERT_EQ(r.levels.size(), 4u);
  expect_level(r.levels[0], 1, CacheType::Data, 48u << 10, 64, 12, "hwloc");
  expect_level(r.levels[1], 1, CacheType::Instruction, 32u << 10, 64, 8, "hwloc");
  expect_level(r.levels[2], 2, CacheType::Unified, 1u << 20, 64, 8, "hwloc");
  expect_level(r.levels[3], 3, CacheType::Unified, 508u << 20, 64, 0, "hwloc");
  for (const CacheLevel& c : r.levels) EXPECT_EQ(c.cores, 1u) << cache_name(c);
  for (const CacheLevel& c : r.levels) EXPECT_EQ(c.note, "") << cache_name(c);
}

// Without its x86 component hwloc finds no cache here.
TEST(CpuCaches, HwlocAmdVmOsViewHasNoCaches) {
  EXPECT_TRUE(read_hwloc_caches(kFixtures + "hwloc-amd-vm-os.xml").levels.empty());
}

// Sharing: 4 cores of 2 threads; L2 shared by 2 cores, L3 by all 4.
TEST(CpuCaches, HwlocSyntheticSharing) {
  const CacheReport r = read_hwloc_caches(kFixtures + "hwloc-synthetic.xml");
  ASSERT_EQ(r.levels.size(), 4u);
  expect_level(r.levels[0], 1, CacheType::Data, 48u << 10, 64, 0, "hwloc");
  expect_level(r.levels[1], 1, CacheType::Instruction, 32u << 10, 64, 0, "hwloc");
  expect_level(r.levels[2], 2, CacheType::Unified, 2u << 20, 64, 0, "hwloc");
  expect_level(r.levels[3], 3, CacheType::Unified, 32u << 20, 64, 0, "hwloc");
  EXPECT_EQ(r.levels[0].cores, 1u);  // 2 threads, 1 core
  EXPECT_EQ(r.levels[1].cores, 1u);
  EXPECT_EQ(r.levels[2].cores, 2u);
  EXPECT_EQ(r.levels[3].cores, 4u);
}

TEST(CpuCaches, HwlocUnreadableXmlIsAnInputError) {
  const std::string path = kFixtures + "no-such-topology.xml";
  try {
    read_hwloc_caches(path);
    ADD_FAILURE() << "loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

// hwloc's Linux component reads the recorded Intel sysfs tree (as a file
// system root, HWLOC_FSROOT): what pmlab's own sysfs reader read from it.
TEST(CpuCaches, HwlocReadsSysfsIntelFixture) {
  const ScopedEnv root("HWLOC_FSROOT", kFixtures + "sysfs-intel");
  const CacheReport h = read_hwloc_caches("", HwlocComponents::NoCpuid);
  ASSERT_EQ(h.levels.size(), 4u);
  for (const CacheLevel& c : h.levels) EXPECT_EQ(c.cores, 1u) << cache_name(c);  // cpu0 alone
  CacheSources sources;  // this "machine": its OS view answers, CPUID is not asked
  const CacheReport r = detect_caches(sources);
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

// This machine from its recordings, as `pmlab info` describes it: CPUID's
// caches through hwloc, the legacy L3 unknown, with the figure in the note.
TEST(CpuCaches, DetectAmdVmFromRecordings) {
  const CacheReport r = detect_caches(amd_vm());
  EXPECT_EQ(r.source, "cpuid 0x80000005/6 (its L3 of 508M is the package's: unknown)");
  ASSERT_EQ(r.levels.size(), 4u);
  expect_level(r.levels[0], 1, CacheType::Data, 48u << 10, 64, 12, "cpuid");
  expect_level(r.levels[1], 1, CacheType::Instruction, 32u << 10, 64, 8, "cpuid");
  expect_level(r.levels[2], 2, CacheType::Unified, 1u << 20, 64, 8, "cpuid");
  expect_level(r.levels[3], 3, CacheType::Unified, 0, 0, 0, "unknown");
  EXPECT_EQ(r.levels[3].note,
            "CPUID 0x80000006 gives 508M: the whole package's L3, on a virtual machine an "
            "aggregate, not one core's share; PMLAB_CACHES=L3=SIZE gives it");
  EXPECT_EQ(r.levels[3].cores, 0u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.levels[i].note, "");
    EXPECT_EQ(r.levels[i].cores, 1u);
  }
  EXPECT_EQ(describe_caches(r.levels),
            "L1d:48K/64B/12w/cpuid;L1i:32K/64B/8w/cpuid;L2:1M/64B/8w/cpuid;L3:unknown");
  EXPECT_EQ(data_cache_bytes(r.levels, 1), 48u << 10);
  EXPECT_EQ(data_cache_bytes(r.levels, 2), 1u << 20);
  EXPECT_EQ(data_cache_bytes(r.levels, 3), 0u);
}

// The OS view wins over CPUID, and its L3 is taken as it is.
TEST(CpuCaches, DetectOsViewFirst) {
  CacheSources s = amd_vm();
  s.hwloc_os_xml = kFixtures + "hwloc-synthetic.xml";
  const CacheReport r = detect_caches(s);
  EXPECT_EQ(r.source, "sysfs");
  ASSERT_EQ(r.levels.size(), 4u);
  for (const CacheLevel& c : r.levels) EXPECT_EQ(c.source, "sysfs") << cache_name(c);
  EXPECT_EQ(data_cache_bytes(r.levels, 3), 32u << 20);
  EXPECT_EQ(r.levels[3].cores, 4u);
}

// An L3 that is not the legacy leaves' figure is hwloc's own: kept.
TEST(CpuCaches, DetectKeepsAnL3ThatIsNotTheLegacyFigure) {
  CacheSources s = amd_vm();
  s.hwloc_xml = kFixtures + "hwloc-synthetic.xml";
  const CacheReport r = detect_caches(s);
  EXPECT_EQ(r.source, "cpuid 0x80000005/6");
  ASSERT_EQ(r.levels.size(), 4u);
  expect_level(r.levels[3], 3, CacheType::Unified, 32u << 20, 64, 0, "cpuid");
  EXPECT_EQ(r.levels[3].note, "");
}

TEST(CpuCaches, DetectWithNoCachesGivesUnknownLevels) {
  CacheSources s = amd_vm();
  s.hwloc_xml = s.hwloc_os_xml;
  const CacheReport r = detect_caches(s);
  EXPECT_EQ(r.source, "unknown");
  ASSERT_EQ(r.levels.size(), 3u);
  for (const CacheLevel& c : r.levels) {
    EXPECT_EQ(c.source, "unknown") << cache_name(c);
    EXPECT_EQ(c.size_bytes, 0u) << cache_name(c);
    EXPECT_EQ(c.note, "hwloc reports no caches: neither sysfs nor CPUID describes them");
  }
  EXPECT_EQ(describe_caches(r.levels), "L1d:unknown;L2:unknown;L3:unknown");
}

// This machine: leaves 4 and 0x8000001D are zeros, the legacy leaves answer;
// their L3 figure is the package's aggregate.
TEST(CpuCaches, CpuidAmdVmLegacyLeaves) {
  const CpuidCacheLeaves l = cpuid_cache_leaves(recorded_cpuid("cpuid-amd-vm.txt"));
  EXPECT_EQ(l.source, "cpuid 0x80000005/6");
  EXPECT_EQ(l.legacy_l3_bytes, size_t(508) << 20);
}

TEST(CpuCaches, CpuidIntelLeaf4) {
  const CpuidCacheLeaves l = cpuid_cache_leaves(recorded_cpuid("cpuid-intel-leaf4.txt"));
  EXPECT_EQ(l.source, "cpuid 4");
  EXPECT_EQ(l.legacy_l3_bytes, 0u);
}

// AMD's 0x8000001D, leaf 4's layout, when leaf 4 is absent; nothing without CPUID.
TEST(CpuCaches, CpuidAmdLeafAndNone) {
  const CpuidFn cpuid = [](unsigned leaf, unsigned subleaf) {
    if (leaf == 0) return CpuidRegs{1, 0, 0, 0};  // no leaf 4
    if (leaf == 0x80000000u) return CpuidRegs{0x80000021u, 0, 0, 0};
    // L2 unified: 8 ways, 2 partitions, 64 B, 512 sets = 512K.
    if (leaf == 0x8000001Du && subleaf == 0)
      return CpuidRegs{0x143, (7u << 22) | (1u << 12) | 63u, 511, 0};
    return CpuidRegs{};
  };
  const CpuidCacheLeaves l = cpuid_cache_leaves(cpuid);
  EXPECT_EQ(l.source, "cpuid 0x8000001d");
  EXPECT_EQ(l.legacy_l3_bytes, 0u);
  EXPECT_EQ(cpuid_cache_leaves(CpuidFn()).source, "");
  EXPECT_EQ(cpuid_cache_leaves([](unsigned, unsigned) { return CpuidRegs{}; }).source, "");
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
  CacheReport r = detect_caches(amd_vm());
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
  // The same through the sources' PMLAB_CACHES text.
  CacheSources s = amd_vm();
  s.overrides = "L3=32M/64/16,L1d=32K,L2=2M";
  EXPECT_EQ(describe_caches(detect_caches(s).levels), describe_caches(r.levels));
  s.overrides = "L2=lots";
  EXPECT_THROW(detect_caches(s), UsageError);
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
