// The machine and build a measurement ran on, for every sweep row and for
// `pmlab info`: CPU model, the caches, compiler and flags, the libraries
// measured with their versions, git revision, date, threads, host and rank.
//
// The caches are detect_caches()'s (study/cpu_caches.h): PMLAB_CACHES
// overrides (e.g. "L1d=48K,L2=1M/64/16,L3=32M"), else hwloc's (sysfs, else
// CPUID); L1d, L2 and L3 are always listed, unknown ones with size 0. On this
// AMD virtual machine only the legacy CPUID leaves answer, and their L3 is the
// package's aggregate (508 MiB), so L3 is unknown unless PMLAB_CACHES gives it.
// Compiler, flags, build type and git revision are fixed when CMake
// configures (a tree with uncommitted changes gets "-dirty").
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "study/cpu_caches.h"

namespace pmlab {

struct Environment {
  std::string cpu_model;
  std::vector<CacheLevel> caches;  // L1d, (L1i), L2, L3, ...
  std::string cache_source;        // one line for all of them
  std::string compiler, flags, build_type, git_revision;
  // Every index back end's library and TBB's (the runtime's version, the one
  // that ran): "nanoflann 1.4.3; FLANN 1.9.2; Embree 3.13.5; oneTBB 2021.8.0".
  std::string libraries;
  std::string date;  // UTC, ISO 8601: 2024-05-01T12:00:00Z
  int threads = 0;   // TBB's parallelism in force
  // Where the row was measured: the process's host (the MPI processor name
  // under a launcher) and its rank in the run (0 in one process).
  std::string host;
  int rank = 0;

  // The data or unified cache of a level in bytes (1: L1d), 0 when unknown.
  size_t cache_bytes(int level) const { return data_cache_bytes(caches, level); }
};

// UsageError naming PMLAB_CACHES when it does not parse.
Environment environment();

}  // namespace pmlab
