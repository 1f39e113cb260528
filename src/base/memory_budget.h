// The one memory budget of every command and sweep kind: work whose estimate
// exceeds it is refused up front, with the estimate, rather than failing
// (or swapping) half way (docs/design.md, "Bad input").
//
// The limit, first that is given:
// 1. --max-memory SIZE (set_max_memory; every command that allocates data has it),
// 2. PMLAB_MAX_MEMORY=SIZE in the environment,
// 3. MemAvailable (/proc/meminfo) less a headroom of max(10 % of it, 512 MiB),
//    so that a request which would leave the machine nothing is refused too;
//    the physical memory when MemAvailable cannot be read, no limit when
//    neither is known.
//
// SIZE (parse_memory_size): a non-negative decimal number of bytes (1e9 and
// 1.5e9 are numbers too), optionally followed by a unit: K, M, G, T, P or E,
// powers of 1024, case-insensitive, optionally followed by "iB" or "B"
// (512M, 8G, 2GiB, 1.5gb, 64K); "B" alone is bytes. At least 1 byte and at
// most 2^64 - 1; fractions of a byte are dropped.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace pmlab {

// The most threads a command or sweep point may ask for. TBB sizes some of
// its structures by the count asked for (max_allowed_parallelism: about 130
// B per thread, allocated where a failure terminates the process), not by
// the threads it runs, which it caps at the machine's cores.
constexpr int kMaxThreads = 1024;

// What --help and the error messages say the size syntax is.
extern const char* const kMemorySizeSyntax;

// SIZE in bytes, or nullopt when the text is not one.
std::optional<size_t> parse_memory_size(const std::string& text);

// MemAvailable of a /proc/meminfo text, in bytes (nullopt when absent).
std::optional<size_t> meminfo_available(const std::string& meminfo);

constexpr size_t kMinHeadroomBytes = size_t(512) << 20;
// available - max(available / 10, 512 MiB), 0 when that is negative.
size_t headroom_limit(size_t available);

struct MemoryBudget {
  size_t limit = SIZE_MAX;  // bytes an estimate may reach
  // How the limit was set, for the message: "--max-memory 1G",
  // "PMLAB_MAX_MEMORY=1G", "3.89 GB available less 512 MiB of headroom".
  std::string source;
};

// The budget of these sources (flag, then env, then available memory; each
// nullopt when absent). A bad flag throws ParamError "max_memory", a bad
// variable UsageError naming PMLAB_MAX_MEMORY.
MemoryBudget make_memory_budget(const std::optional<std::string>& flag,
                                const std::optional<std::string>& env,
                                std::optional<size_t> available);

// The process's --max-memory (ParamError "max_memory" for a bad size).
void set_max_memory(const std::string& text);
// Throws UsageError when PMLAB_MAX_MEMORY is set to a bad size: front ends
// call it before any work, so that the mistake is not found half way.
void check_max_memory_env();

// The process's budget: --max-memory, PMLAB_MAX_MEMORY, /proc/meminfo.
MemoryBudget memory_budget();

// MemAvailable from /proc/meminfo; when that cannot be read, the physical
// memory (sysconf); when neither is known, SIZE_MAX.
size_t available_memory_bytes();

// The refusal of bytes_needed under this budget, nullopt when it fits:
//   "<what> needs about 80.0 GB (<detail>), over the limit of 3.04 GB
//    (3.89 GB available less 512 MiB of headroom; --max-memory or
//    PMLAB_MAX_MEMORY sets another)"
// SIZE_MAX stands for an estimate that overflowed: "needs more than 18 EB".
std::optional<std::string> memory_refusal(size_t bytes_needed, const std::string& what,
                                          const std::string& detail, const MemoryBudget& budget);

// Throws InputError with memory_refusal's message under memory_budget(),
// e.g. what = "--photons 2000000000", detail = "40 B per photon + 0 B index".
void check_memory(size_t bytes_needed, const std::string& what, const std::string& detail = "");

// "80.0 GB", "512 B": bytes in decimal units, three significant figures.
std::string format_bytes(double bytes);

// n * per_item, saturating at SIZE_MAX instead of wrapping.
size_t saturating_bytes(size_t n, size_t per_item);
// a + b, saturating at SIZE_MAX.
size_t saturating_add(size_t a, size_t b);

}  // namespace pmlab
