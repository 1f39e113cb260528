#include "environment.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#define PMLAB_HAVE_CPUID 1
#endif

#include "error.h"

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

namespace fs = std::filesystem;

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower((unsigned char)c));
  return s;
}

// "48K" -> 49152; 0 when it does not parse.
size_t parse_size(const std::string& text) {
  std::string t = trim(text);
  if (t.empty() || !std::isdigit((unsigned char)t[0])) return 0;
  size_t pos = 0;
  unsigned long long v = std::stoull(t, &pos);
  std::string unit = lower(trim(t.substr(pos)));
  if (unit == "k" || unit == "kb" || unit == "kib") return size_t(v) << 10;
  if (unit == "m" || unit == "mb" || unit == "mib") return size_t(v) << 20;
  if (unit == "g" || unit == "gb" || unit == "gib") return size_t(v) << 30;
  if (unit.empty() || unit == "b") return size_t(v);
  return 0;
}

std::string read_line(const fs::path& p) {
  std::ifstream in(p);
  std::string s;
  std::getline(in, s);
  return trim(s);
}

CacheSizes from_sys() {
  CacheSizes c;
  std::error_code ec;
  const fs::path dir = "/sys/devices/system/cpu/cpu0/cache";
  if (!fs::is_directory(dir, ec)) return c;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().filename().string().rfind("index", 0) != 0) continue;
    const std::string level = read_line(entry.path() / "level");
    const std::string type = read_line(entry.path() / "type");
    const size_t size = parse_size(read_line(entry.path() / "size"));
    if (type == "Instruction") continue;
    if (level == "1") c.l1d = size;
    if (level == "2") c.l2 = size;
    if (level == "3") c.l3 = size;
  }
  return c;
}

#ifdef PMLAB_HAVE_CPUID
// Leaf 4 or 0x8000001D: one subleaf per cache, type 0 ends the list.
CacheSizes from_deterministic_leaf(unsigned leaf) {
  CacheSizes c;
  unsigned a, b, cc, d;
  if (!__get_cpuid_count(leaf & 0x80000000u, 0, &a, &b, &cc, &d) || a < leaf) return c;
  for (unsigned i = 0; i < 16; ++i) {
    __cpuid_count(leaf, i, a, b, cc, d);
    const unsigned type = a & 0x1f, level = (a >> 5) & 7;
    if (type == 0) break;
    if (type == 2) continue;  // instruction
    const size_t size =
        size_t((b >> 22) + 1) * (((b >> 12) & 0x3ff) + 1) * ((b & 0xfff) + 1) * (size_t(cc) + 1);
    if (level == 1) c.l1d = size;
    if (level == 2) c.l2 = size;
    if (level == 3) c.l3 = size;
  }
  return c;
}
#endif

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

// The first source with at least one size, its name in `source`.
CacheSizes hardware_caches(std::string& source) {
  CacheSizes c = from_sys();
  if (c.l1d || c.l2 || c.l3) {
    source = "sysfs";
    return c;
  }
#ifdef PMLAB_HAVE_CPUID
  c = from_deterministic_leaf(4);
  if (c.l1d || c.l2 || c.l3) {
    source = "cpuid 4";
    return c;
  }
  c = from_deterministic_leaf(0x8000001Du);
  if (c.l1d || c.l2 || c.l3) {
    source = "cpuid 0x8000001d";
    return c;
  }
  unsigned a, b, cc, d;
  if (__get_cpuid(0x80000000u, &a, &b, &cc, &d) && a >= 0x80000006u) {
    __get_cpuid(0x80000005u, &a, &b, &cc, &d);
    c.l1d = size_t(cc >> 24) << 10;
    __get_cpuid(0x80000006u, &a, &b, &cc, &d);
    c.l2 = size_t(cc >> 16) << 10;
    const size_t l3 = size_t(d >> 18) * (size_t(512) << 10);
    source = "cpuid 0x80000005/6";
    if (l3) source += " (its L3 of " + format_bytes(l3) + " is the package's: unknown)";
    return c;
  }
#endif
  source = "unknown";
  return c;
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

CacheSizes parse_cache_sizes(const std::string& text) {
  CacheSizes c;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, ',');) {
    item = trim(item);
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    const std::string key = eq == std::string::npos ? item : lower(trim(item.substr(0, eq)));
    const size_t size = eq == std::string::npos ? 0 : parse_size(item.substr(eq + 1));
    size_t* slot = key == "l1d" || key == "l1" ? &c.l1d
                   : key == "l2"               ? &c.l2
                   : key == "l3"               ? &c.l3
                                               : nullptr;
    if (!slot || size == 0)
      throw UsageError("PMLAB_CACHES: cannot read '" + item +
                       "' (expected e.g. L1d=48K,L2=1M,L3=32M; keys L1d, L2, L3; sizes in bytes "
                       "or with K, M, G)");
    *slot = size;
  }
  return c;
}

std::string format_bytes(size_t bytes) {
  if (bytes == 0) return "0";
  const char* units[] = {"", "K", "M", "G"};
  int u = 0;
  while (u < 3 && bytes % 1024 == 0) bytes /= 1024, ++u;
  return std::to_string(bytes) + units[u];
}

Environment environment() {
  Environment e;
  e.cpu_model = cpu_model();
  std::string source;
  CacheSizes c = hardware_caches(source);
  if (const char* env = std::getenv("PMLAB_CACHES"); env && *env) {
    const CacheSizes o = parse_cache_sizes(env);
    const bool all = o.l1d && o.l2 && o.l3;
    if (o.l1d) c.l1d = o.l1d;
    if (o.l2) c.l2 = o.l2;
    if (o.l3) c.l3 = o.l3;
    source = all ? "PMLAB_CACHES" : "PMLAB_CACHES, then " + source;
  }
  e.l1d_bytes = c.l1d, e.l2_bytes = c.l2, e.l3_bytes = c.l3;
  e.cache_source = source;
  e.compiler = PMLAB_COMPILER;
  e.flags = trim(PMLAB_FLAGS);
  e.build_type = PMLAB_BUILD_TYPE;
  e.git_revision = PMLAB_GIT_REVISION;
  e.date = utc_now();
  e.threads = int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  return e;
}

}  // namespace pmlab
