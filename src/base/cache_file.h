// The container format of pmlab's disk caches (the reference cache,
// accuracy/reference_cache.h; the ground truth, study/ground_truth.h;
// docs/formats.md): one file per key,
//
//   # pmlab-<kind> <summary>                 the key summary, "key=<hex> ..."
//   # <name=value ...> payload_bytes=B payload_fnv=<16 hex>
//   <B bytes of payload>
//
// The reader takes a file only when its first line is this kind's and this
// summary, its second line records the payload's size and FNV-1a 64 hash and
// the payload has that size and hash; each cache then checks its own figures
// and decodes its payload. Never a partial file: writes go through AtomicFile.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace pmlab {

// 16 lower-case hex digits: how keys and hashes are written.
std::string hex(uint64_t v);

// A decimal integer as pmlab writes one (digits only: no sign, no space);
// false for anything else or a value beyond 64 bits.
bool parse_u64(const std::string& text, uint64_t& v);

// The "name=value" fields of a line (after a leading '#'); words without '='
// are skipped, a repeated name keeps its last value.
std::map<std::string, std::string> fields(const std::string& line);

// The second line's fields beyond the payload's, in the order written.
using CacheFigures = std::vector<std::pair<std::string, std::string>>;

struct CacheEntry {
  std::map<std::string, std::string> figures;  // payload_bytes and payload_fnv included
  std::string payload;                         // its size and hash verified
};

enum class CacheFileState {
  valid,
  missing,     // no file (or one that cannot be opened): compute it
  not_a_file,  // a directory or another non-regular file sits at the path
  invalid,     // unreadable, or another kind, key, size or hash: stale
};

// The entry at `path` when it is a valid one of `kind` ("reference",
// "ground-truth") for `summary`; otherwise nullopt, `state` says which case
// and `why` the reason, for a message after the path: "its key line
// differs", "truncated or oversized: ...", or for not_a_file "the <kind>
// cache entry is a directory, not a file (remove it, ...)".
std::optional<CacheEntry> read_cache_file(const std::string& path, const std::string& kind,
                                          const std::string& summary, CacheFileState& state,
                                          std::string& why);

// Writes the entry atomically, creating the directory first. InputError (or
// UsageError, as AtomicFile) when it cannot: callers warn, the result is
// still good. Names and values must hold no whitespace, the summary no
// newline (logic_error otherwise).
void write_cache_file(const std::string& path, const std::string& kind, const std::string& summary,
                      const CacheFigures& figures, const std::string& payload);

}  // namespace pmlab
