#include "base/resident_memory.h"

#include <malloc.h>

#include <cstdlib>
#include <fstream>

namespace pmlab {

namespace {

// The "KEY: N kB" line of a /proc file, in bytes.
std::optional<size_t> kilobytes_field(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.compare(0, key.size(), key) != 0) continue;
    char* end = nullptr;
    const unsigned long long kb = std::strtoull(line.c_str() + key.size(), &end, 10);
    if (end == line.c_str() + key.size()) return std::nullopt;  // no digits
    return size_t(kb) * 1024;
  }
  return std::nullopt;
}

}  // namespace

std::optional<size_t> resident_anonymous_bytes(const std::string& smaps_rollup) {
  return kilobytes_field(smaps_rollup, "Anonymous:");
}

std::optional<size_t> peak_resident_bytes(const std::string& status) {
  return kilobytes_field(status, "VmHWM:");
}

std::optional<size_t> trimmed_resident_anonymous_bytes() {
  malloc_trim(0);
  return resident_anonymous_bytes();
}

}  // namespace pmlab
