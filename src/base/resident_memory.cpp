#include "base/resident_memory.h"

#include <malloc.h>

#include <cstdlib>
#include <fstream>

namespace pmlab {

std::optional<size_t> resident_anonymous_bytes(const std::string& smaps_rollup) {
  std::ifstream in(smaps_rollup);
  const std::string key = "Anonymous:";
  for (std::string line; std::getline(in, line);) {
    if (line.compare(0, key.size(), key) != 0) continue;
    char* end = nullptr;
    const unsigned long long kb = std::strtoull(line.c_str() + key.size(), &end, 10);
    if (end == line.c_str() + key.size()) return std::nullopt;  // no digits
    return size_t(kb) * 1024;
  }
  return std::nullopt;
}

std::optional<size_t> peak_resident_bytes(const std::string& status) {
  std::ifstream in(status);
  const std::string key = "VmHWM:";
  for (std::string line; std::getline(in, line);) {
    if (line.compare(0, key.size(), key) != 0) continue;
    char* end = nullptr;
    const unsigned long long kb = std::strtoull(line.c_str() + key.size(), &end, 10);
    if (end == line.c_str() + key.size()) return std::nullopt;
    return size_t(kb) * 1024;
  }
  return std::nullopt;
}

std::optional<size_t> trimmed_resident_anonymous_bytes() {
  malloc_trim(0);
  return resident_anonymous_bytes();
}

}  // namespace pmlab
