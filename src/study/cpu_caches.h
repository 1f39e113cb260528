// The CPU's caches, level by level: what each is, how big, its line and
// associativity, and where that came from.
//
// Sources, first that answers (detect_caches):
// 1. PMLAB_CACHES overrides per level (below); the others come from 2 or 3.
// 2. sysfs: <root>/cpu0/cache/index*/{level,type,size,coherency_line_size,
//    ways_of_associativity}, root /sys/devices/system/cpu.
// 3. CPUID: leaf 4 (Intel's deterministic cache parameters), else AMD's
//    0x8000001D (the same layout), else the legacy AMD leaves 0x80000005
//    (L1d, L1i) and 0x80000006 (L2, L3). The legacy L3 figure is the whole
//    package's (on this virtual machine a 508 MiB aggregate), not one core's
//    share, so L3 is then reported unknown, with a note saying so.
// L1d, L2 and L3 are always in the list (unknown ones with size 0, source
// "unknown" and a note); L1i when the source reports it.
//
// PMLAB_CACHES: comma-separated KEY=SIZE[/LINE[/WAYS]], e.g. "L1d=48K,L2=1M/64/16,L3=32M".
// Keys L1d (or L1), L1i, L2, L3, case-insensitive; SIZE in bytes or with a K, M
// or G suffix (binary); LINE in bytes and WAYS plain counts. An overridden
// level takes only what the override gives (line and ways unknown unless
// given) and has source "env".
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
  std::string source;                               // sysfs, cpuid, env or unknown
  std::string note;                                 // why it is unknown, "" when nothing to say
};

struct CacheReport {
  std::vector<CacheLevel> levels;  // by level, then Data, Instruction, Unified
  std::string source;              // one line for all: "sysfs", "cpuid 4", "PMLAB_CACHES, then ..."
};

// "L1d", "L1i", "L2", "L3" ("L2d" for a split L2).
std::string cache_name(const CacheLevel& c);

// The caches under <root>/cpu0/cache; no levels when the directory is absent.
CacheReport read_sysfs_caches(const std::string& root);

// One CPUID query; a test passes recorded register values.
struct CpuidRegs {
  uint32_t eax = 0, ebx = 0, ecx = 0, edx = 0;
};
using CpuidFn = std::function<CpuidRegs(unsigned leaf, unsigned subleaf)>;
// This CPU's CPUID; empty on machines without one.
CpuidFn native_cpuid();
// The caches CPUID describes; no levels when no leaf answers.
CacheReport decode_cpuid_caches(const CpuidFn& cpuid);

// PMLAB_CACHES's text -> the levels it gives, source "env". UsageError naming
// PMLAB_CACHES and the item when one does not parse.
std::vector<CacheLevel> parse_cache_overrides(const std::string& text);
// Replaces (or adds) the overridden levels and updates report.source.
void apply_cache_overrides(CacheReport& report, const std::vector<CacheLevel>& overrides);

// sysfs, else CPUID, completed with unknown L1d/L2/L3, then PMLAB_CACHES.
CacheReport detect_caches();

// The data or unified cache of a level (L1d for 1); nullptr when absent.
const CacheLevel* data_cache(const std::vector<CacheLevel>& caches, int level);
// Its size in bytes, 0 when unknown.
size_t data_cache_bytes(const std::vector<CacheLevel>& caches, int level);

// "L1d:48K/64B/12w/cpuid;L2:1M/64B/8w/cpuid;L3:unknown": one CSV cell; unknown
// line or ways are left out.
std::string describe_caches(const std::vector<CacheLevel>& caches);

// 48K, 1M, 32M, 3G, 512 (bytes): "48K" style, binary units, as short as exact.
std::string format_bytes(size_t bytes);

}  // namespace pmlab
