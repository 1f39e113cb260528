#include "base/memory_budget.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "base/error.h"

namespace pmlab {

const char* const kMemorySizeSyntax =
    "bytes, or a number with a unit K, M, G, T, P or E (powers of 1024, optionally followed by iB "
    "or B), e.g. 512M, 8G, 2GiB, 1e9";

std::optional<size_t> parse_memory_size(const std::string& text) {
  // A number first: strtod, but not its whitespace, signs, hex, inf or nan.
  if (text.empty() || !(std::isdigit(static_cast<unsigned char>(text[0])) || text[0] == '.'))
    return std::nullopt;
  if (text.find_first_of("xX") != std::string::npos) return std::nullopt;
  const char* begin = text.c_str();
  char* end = nullptr;
  const double number = std::strtod(begin, &end);
  if (end == begin) return std::nullopt;
  // Then the unit ("1E" is an exbibyte: strtod leaves an E without digits).
  std::string unit(end);
  for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
  double scale = 1;
  static const char kUnits[] = "KMGTPE";
  if (!unit.empty() && std::strchr(kUnits, unit[0])) {
    scale = std::ldexp(1.0, 10 * int(std::strchr(kUnits, unit[0]) - kUnits + 1));
    unit.erase(0, 1);
    if (unit == "IB") unit.clear();
  }
  if (unit == "B") unit.clear();
  if (!unit.empty()) return std::nullopt;
  const double bytes = std::floor(number * scale);
  // 2^64 is the first double that does not fit.
  if (!(bytes >= 1) || bytes >= std::ldexp(1.0, 64)) return std::nullopt;
  return size_t(bytes);
}

std::optional<size_t> meminfo_available(const std::string& meminfo) {
  std::istringstream in(meminfo);
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::string key, unit;
    unsigned long long kib = 0;
    if (s >> key >> kib >> unit && key == "MemAvailable:" && unit == "kB")
      return saturating_bytes(size_t(kib), 1024);
  }
  return std::nullopt;
}

size_t headroom_limit(size_t available) {
  const size_t headroom = std::max(available / 10, kMinHeadroomBytes);
  return available > headroom ? available - headroom : 0;
}

namespace {

std::string size_error(const std::string& text) {
  return " '" + text + "' is not a size: expected " + kMemorySizeSyntax +
         " (at least 1 byte, less than 2^64)";
}

}  // namespace

MemoryBudget make_memory_budget(const std::optional<std::string>& flag,
                                const std::optional<std::string>& env,
                                std::optional<size_t> available) {
  MemoryBudget b;
  if (flag) {
    const std::optional<size_t> size = parse_memory_size(*flag);
    if (!size) throw ParamError("max_memory", size_error(*flag));
    b.limit = *size;
    b.source = "--max-memory " + *flag;
  } else if (env) {
    const std::optional<size_t> size = parse_memory_size(*env);
    if (!size) throw UsageError("PMLAB_MAX_MEMORY" + size_error(*env));
    b.limit = *size;
    b.source = "PMLAB_MAX_MEMORY=" + *env;
  } else if (available) {
    b.limit = headroom_limit(*available);
    b.source = format_bytes(double(*available)) + " available less " +
               (*available / 10 > kMinHeadroomBytes ? "10 %" : "512 MiB") + " of headroom";
  } else {
    b.source = "the available memory is unknown";
  }
  return b;
}

namespace {

std::optional<std::string>& max_memory_flag() {
  static std::optional<std::string> flag;
  return flag;
}

std::optional<std::string> max_memory_env() {
  const char* env = std::getenv("PMLAB_MAX_MEMORY");
  if (!env) return std::nullopt;
  return std::string(env);
}

}  // namespace

void set_max_memory(const std::string& text) {
  make_memory_budget(text, std::nullopt, std::nullopt);  // throws for a bad size
  max_memory_flag() = text;
}

void check_max_memory_env() {
  make_memory_budget(std::nullopt, max_memory_env(), std::nullopt);
}

size_t available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::stringstream text;
  text << in.rdbuf();
  if (const std::optional<size_t> available = meminfo_available(text.str())) return *available;
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page > 0) return saturating_bytes(size_t(pages), size_t(page));
  return std::numeric_limits<size_t>::max();
}

MemoryBudget memory_budget() {
  const std::optional<std::string>& flag = max_memory_flag();
  const std::optional<std::string> env = max_memory_env();
  if (flag || env) return make_memory_budget(flag, env, std::nullopt);
  const size_t available = available_memory_bytes();
  return make_memory_budget(
      std::nullopt, std::nullopt,
      available == SIZE_MAX ? std::nullopt : std::optional<size_t>(available));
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

size_t saturating_add(size_t a, size_t b) {
  return a > std::numeric_limits<size_t>::max() - b ? std::numeric_limits<size_t>::max() : a + b;
}

std::optional<std::string> memory_refusal(size_t bytes_needed, const std::string& what,
                                          const std::string& detail, const MemoryBudget& budget) {
  if (bytes_needed <= budget.limit) return std::nullopt;
  // A saturated estimate is not a figure: 18.4 EB would be SIZE_MAX itself.
  const std::string amount = bytes_needed == std::numeric_limits<size_t>::max()
                                 ? "more than 18 EB"
                                 : "about " + format_bytes(double(bytes_needed));
  const bool flagged = budget.source.rfind("--max-memory", 0) == 0 ||
                       budget.source.rfind("PMLAB_MAX_MEMORY", 0) == 0;
  return what + " needs " + amount + (detail.empty() ? "" : " (" + detail + ")") +
         ", over the limit of " + format_bytes(double(budget.limit)) + " (" + budget.source +
         (flagged ? "" : "; --max-memory or PMLAB_MAX_MEMORY sets another") + ")";
}

void check_memory(size_t bytes_needed, const std::string& what, const std::string& detail) {
  if (std::optional<std::string> refusal =
          memory_refusal(bytes_needed, what, detail, memory_budget()))
    throw InputError(*refusal);
}

}  // namespace pmlab
