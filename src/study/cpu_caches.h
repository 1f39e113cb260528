// The CPU's caches, level by level: what each is, how big, its line and
// associativity, how many cores share it, and where that came from.
//
// Sources, first that answers (detect_caches):
// 1. PMLAB_CACHES overrides per level (below); the others come from 2 or 3.
// 2. hwloc without its x86 (CPUID) component: what the OS says, on Linux
//    hwloc's reading of /sys/devices/system/cpu/cpu*/cache (source "sysfs").
// 3. hwloc with it: CPUID's caches, where the OS gives none (source "cpuid").
//    This virtual machine has no sysfs cache directory, so its caches come
//    from here.
// hwloc's caches are those above the first PU (cpu0), each with the number
// of cores in its cpuset.
//
// What hwloc cannot say, and so stays here: which CPUID leaf its x86
// component decoded (cpuid_cache_leaves). When neither leaf 4 (Intel's
// deterministic cache parameters) nor AMD's 0x8000001D answers, hwloc takes
// the legacy AMD leaves 0x80000005 (L1d, L1i) and 0x80000006 (L2, L3), whose
// L3 figure is the whole package's (on this virtual machine a 508 MiB
// aggregate), and places it on every core; L3 is then reported unknown, with
// a note saying so.
// L1d, L2 and L3 are always in the list (unknown ones with size 0, source
// "unknown" and a note); L1i when the source reports it.
//
// PMLAB_CACHES: comma-separated KEY=SIZE[/LINE[/WAYS]], e.g. "L1d=48K,L2=1M/64/16,L3=32M".
// Keys L1d (or L1), L1i, L2, L3, case-insensitive; SIZE in bytes or with a K, M
// or G suffix (binary); LINE in bytes and WAYS plain counts. An overridden
// level takes only what the override gives (line and ways unknown unless
// given, cores unknown) and has source "env".
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace pmlab {

enum class CacheType { Data, Instruction, Unified };
const char* to_string(CacheType t);  // "Data", "Instruction", "Unified"

struct CacheLevel {
  int level = 0;
  CacheType type = CacheType::Unified;
  size_t size_bytes = 0, line_bytes = 0, ways = 0;  // 0 = unknown
  size_t cores = 0;    // cores sharing this cache (its cpuset's), 0 = unknown
  std::string source;  // sysfs, cpuid, env or unknown
  std::string note;    // why it is unknown, "" when nothing to say
};

struct CacheReport {
  std::vector<CacheLevel> levels;  // by level, then Data, Instruction, Unified
  std::string source;              // one line for all: "sysfs", "cpuid 4", "PMLAB_CACHES, then ..."
};

// "L1d", "L1i", "L2", "L3" ("L2d" for a split L2).
std::string cache_name(const CacheLevel& c);

// What hwloc reads on this machine: with every component, or without its x86
// one (CPUID), so that only the operating system answers.
enum class HwlocComponents { All, NoCpuid };

// The caches hwloc reports above the first PU, by level, then Data,
// Instruction, Unified, with the cores sharing each; source "hwloc". No
// levels when it reports none. `xml` is a topology `lstopo --of xml` (or
// hwloc_topology_export_xml) wrote, "" for this machine's (where
// `components` applies, HWLOC_FSROOT and hwloc's other variables are
// honoured, and a topology hwloc cannot load gives no levels). InputError
// naming `xml` when hwloc cannot read or load it.
CacheReport read_hwloc_caches(const std::string& xml,
                              HwlocComponents components = HwlocComponents::All);

// One CPUID query; a test passes recorded register values.
struct CpuidRegs {
  uint32_t eax = 0, ebx = 0, ecx = 0, edx = 0;
};
using CpuidFn = std::function<CpuidRegs(unsigned leaf, unsigned subleaf)>;
// This CPU's CPUID; empty on machines without one.
CpuidFn native_cpuid();

// Which CPUID leaves describe the caches, the first that answers: "cpuid 4",
// "cpuid 0x8000001d", "cpuid 0x80000005/6" or "" (none, or no CPUID). For the
// legacy leaves, legacy_l3_bytes is 0x80000006's L3 figure: the package's,
// not one core's share (0 when it gives none).
struct CpuidCacheLeaves {
  std::string source;
  size_t legacy_l3_bytes = 0;
};
CpuidCacheLeaves cpuid_cache_leaves(const CpuidFn& cpuid);

// PMLAB_CACHES's text -> the levels it gives, source "env". UsageError naming
// PMLAB_CACHES and the item when one does not parse.
std::vector<CacheLevel> parse_cache_overrides(const std::string& text);
// Replaces (or adds) the overridden levels and updates report.source.
void apply_cache_overrides(CacheReport& report, const std::vector<CacheLevel>& overrides);

// Where detect_caches looks; a test gives recorded ones (tests/fixtures).
struct CacheSources {
  // hwloc topologies (see read_hwloc_caches), "" for this machine's: the
  // operating system's alone (recorded with HWLOC_COMPONENTS=-x86), and
  // hwloc's whole view, with CPUID's caches where the OS has none.
  std::string hwloc_os_xml, hwloc_xml;
  CpuidFn cpuid;          // the CPUID hwloc's x86 component read
  std::string overrides;  // PMLAB_CACHES's text, "" for none
};
// This machine's: its hwloc topologies, its CPUID, the PMLAB_CACHES variable.
CacheSources machine_cache_sources();

// hwloc's OS view, else its CPUID view (L3 unknown when it is the legacy
// leaves' package figure), completed with unknown L1d/L2/L3, then the
// overrides.
CacheReport detect_caches(const CacheSources& sources);
CacheReport detect_caches();  // this machine's: detect_caches(machine_cache_sources())

// The data or unified cache of a level (L1d for 1); nullptr when absent.
const CacheLevel* data_cache(const std::vector<CacheLevel>& caches, int level);
// Its size in bytes, 0 when unknown.
size_t data_cache_bytes(const std::vector<CacheLevel>& caches, int level);

// "L1d:48K/64B/12w/cpuid;L2:1M/64B/8w/cpuid;L3:unknown": one CSV cell; unknown
// line or ways are left out, and so are the cores (the cell keeps the form
// sweep rows have always had).
std::string describe_caches(const std::vector<CacheLevel>& caches);

// 48K, 1M, 32M, 3G, 512 (bytes): "48K" style, binary units, as short as exact.
std::string format_bytes(size_t bytes);

}  // namespace pmlab
