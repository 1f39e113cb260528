// Memory an index holds, measured the same way for every back end, whether
// its library reports it or not: the process's resident anonymous memory
// (heap and anonymous mappings alike: malloc, aligned_alloc, Embree's own
// mmap'd blocks) before and after the build, each read after malloc_trim(0)
// so that the build's freed temporaries are returned first. Page-granular
// (4 KiB; 2 MiB huge pages count whole), so meaningful from ~1e5 points up.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace pmlab {

// The "Anonymous:" figure of a smaps_rollup file in bytes; nullopt when the
// file cannot be read or has none (not Linux, an old kernel). The path is a
// parameter so that the reading is testable from recorded files.
std::optional<size_t> resident_anonymous_bytes(
    const std::string& smaps_rollup = "/proc/self/smaps_rollup");

// The process's peak resident set ("VmHWM:" of a /proc/PID/status file) in
// bytes: what a run needed at most, heap, mappings and code alike; nullopt
// when it cannot be read.
std::optional<size_t> peak_resident_bytes(const std::string& status = "/proc/self/status");

// malloc_trim(0), then resident_anonymous_bytes() of this process.
std::optional<size_t> trimmed_resident_anonymous_bytes();

// Measures what `work` leaves resident: the trimmed figure after it minus
// the one before (0 when it shrank); nullopt when either is unknown.
template <class Work>
std::optional<size_t> resident_growth(Work&& work) {
  const std::optional<size_t> before = trimmed_resident_anonymous_bytes();
  work();
  const std::optional<size_t> after = trimmed_resident_anonymous_bytes();
  if (!before || !after) return std::nullopt;
  return *after > *before ? *after - *before : 0;
}

}  // namespace pmlab
