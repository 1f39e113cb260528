#include "base/memory_budget.h"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "base/error.h"

namespace pmlab {

size_t available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::string key, unit;
    unsigned long long kib = 0;
    if (s >> key >> kib >> unit && key == "MemAvailable:" && unit == "kB")
      return size_t(kib) * 1024;
  }
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page > 0) return size_t(pages) * size_t(page);
  return std::numeric_limits<size_t>::max();
}

std::string format_bytes(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (bytes >= 1000 && u < 6) bytes /= 1000, ++u;
  char buf[32];
  if (u == 0)
    std::snprintf(buf, sizeof buf, "%.0f B", bytes);
  else
    std::snprintf(buf, sizeof buf,
                  bytes < 10    ? "%.2f %s"
                  : bytes < 100 ? "%.1f %s"
                                : "%.0f %s",
                  bytes, units[u]);
  return buf;
}

size_t saturating_bytes(size_t n, size_t per_item) {
  if (per_item != 0 && n > std::numeric_limits<size_t>::max() / per_item)
    return std::numeric_limits<size_t>::max();
  return n * per_item;
}

void check_memory(size_t bytes_needed, const std::string& what, const std::string& detail) {
  const size_t available = available_memory_bytes();
  if (bytes_needed <= available) return;
  throw InputError(what + " needs about " + format_bytes(double(bytes_needed)) +
                   (detail.empty() ? "" : " (" + detail + ")") + ", " +
                   format_bytes(double(available)) + " available");
}

}  // namespace pmlab
