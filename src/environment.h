// The machine and build a measurement ran on, for every sweep row: CPU model,
// cache sizes, compiler and flags, git revision, date, threads.
//
// Cache sizes, first source that answers:
// 1. PMLAB_CACHES, e.g. "L1d=48K,L2=1M,L3=32M" (keys L1d, L2, L3, case-insensitive;
//    sizes in bytes or with a K, M or G suffix, binary). Keys it gives override;
//    the others come from the sources below.
// 2. /sys/devices/system/cpu/cpu0/cache/index*/{level,type,size}.
// 3. CPUID leaf 4 (deterministic cache parameters), else AMD's 0x8000001D,
//    else the legacy AMD leaves 0x80000005 (L1d) and 0x80000006 (L2, L3).
//    The legacy L3 figure is the whole package's (on this virtual machine a
//    508 MiB aggregate), not one core's share, so it is reported as unknown;
//    cache_source says so.
// Compiler, flags, build type and git revision are fixed when CMake
// configures (a tree with uncommitted changes gets "-dirty").
#pragma once

#include <cstddef>
#include <string>

namespace pmlab {

struct Environment {
  std::string cpu_model;
  size_t l1d_bytes = 0, l2_bytes = 0, l3_bytes = 0;  // 0 = unknown
  std::string cache_source;                          // where the sizes came from
  std::string compiler, flags, build_type, git_revision;
  std::string date;  // UTC, ISO 8601: 2024-05-01T12:00:00Z
  int threads = 0;   // TBB's parallelism in force
};

// UsageError naming PMLAB_CACHES when it does not parse.
Environment environment();

// "L1d=48K,L2=1M" -> sizes in bytes (unset ones 0); exposed for its tests.
struct CacheSizes {
  size_t l1d = 0, l2 = 0, l3 = 0;
};
CacheSizes parse_cache_sizes(const std::string& text);

// 48K, 1M, 32M, 3G, 512 (bytes): "48K" style, binary units, as short as exact.
std::string format_bytes(size_t bytes);

}  // namespace pmlab
