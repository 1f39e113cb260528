#include "study/environment.h"

#include <tbb/global_control.h>
#include <tbb/version.h>

#include <ctime>
#include <fstream>

#include "base/comm.h"
#include "base/trim.h"
#include "indexes/registry.h"

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#define PMLAB_HAVE_CPUID 1
#endif

// Set by CMake on this file only (see CMakeLists.txt).
#ifndef PMLAB_COMPILER
#define PMLAB_COMPILER "unknown"
#endif
#ifndef PMLAB_FLAGS
#define PMLAB_FLAGS ""
#endif
#ifndef PMLAB_BUILD_TYPE
#define PMLAB_BUILD_TYPE ""
#endif
#ifndef PMLAB_GIT_REVISION
#define PMLAB_GIT_REVISION "unknown"
#endif

namespace pmlab {

namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) {
      size_t colon = line.find(':');
      if (colon != std::string::npos) return trim(line.substr(colon + 1));
    }
  }
#ifdef PMLAB_HAVE_CPUID
  unsigned r[12] = {};
  if (__get_cpuid(0x80000000u, &r[0], &r[1], &r[2], &r[3]) && r[0] >= 0x80000004u) {
    for (unsigned i = 0; i < 3; ++i)
      __get_cpuid(0x80000002u + i, &r[4 * i], &r[4 * i + 1], &r[4 * i + 2], &r[4 * i + 3]);
    return trim(std::string(reinterpret_cast<const char*>(r), sizeof r).c_str());
  }
#endif
  return "unknown";
}

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

Environment environment() {
  Environment e;
  e.cpu_model = cpu_model();
  CacheReport caches = detect_caches();
  e.caches = std::move(caches.levels);
  e.cache_source = std::move(caches.source);
  e.compiler = PMLAB_COMPILER;
  e.flags = trim(PMLAB_FLAGS);
  e.build_type = PMLAB_BUILD_TYPE;
  e.git_revision = PMLAB_GIT_REVISION;
  const std::string indexes = index_libraries();
  e.libraries = indexes + (indexes.empty() ? "" : "; ") + "oneTBB " + TBB_runtime_version();
  e.date = utc_now();
  e.host = world().host();
  e.rank = world().rank();
  e.threads = int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  return e;
}

}  // namespace pmlab
