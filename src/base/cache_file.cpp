#include "base/cache_file.h"

#include <charconv>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "base/atomic_file.h"
#include "base/fnv1a.h"

namespace pmlab {

namespace {

std::string magic_line(const std::string& kind) {
  return "# pmlab-" + kind + " ";
}

uint64_t payload_hash(const std::string& bytes) {
  Fnv1a h;
  h.add(bytes.data(), bytes.size());
  return h.value();
}

bool has_space(const std::string& s) {
  return s.find_first_of(" \t\n\r\v\f") != std::string::npos;
}

// The entry in the file's bytes, or why it is not a valid one.
std::optional<CacheEntry> parse(const std::string& data, const std::string& kind,
                                const std::string& summary, std::string& why) {
  const std::string magic = magic_line(kind);
  const size_t eol1 = data.find('\n');
  if (eol1 == std::string::npos || data.compare(0, eol1, magic + summary) != 0) {
    why = eol1 == std::string::npos || data.rfind(magic, 0) != 0 ? "not a " + kind + " cache file"
                                                                 : "its key line differs";
    return std::nullopt;
  }
  const size_t eol2 = data.find('\n', eol1 + 1);
  if (eol2 == std::string::npos) {
    why = "truncated header";
    return std::nullopt;
  }
  CacheEntry e;
  e.figures = fields(data.substr(eol1 + 1, eol2 - eol1 - 1));
  uint64_t bytes = 0;
  if (!parse_u64(e.figures["payload_bytes"], bytes)) {
    why = "unparsable figures line";
    return std::nullopt;
  }
  e.payload = data.substr(eol2 + 1);
  if (e.payload.size() != bytes) {
    why = "truncated or oversized: " + std::to_string(e.payload.size()) + " payload bytes, " +
          std::to_string(bytes) + " expected";
    return std::nullopt;
  }
  if (e.figures["payload_fnv"] != hex(payload_hash(e.payload))) {
    why = "the payload's hash differs (tampered with?)";
    return std::nullopt;
  }
  return e;
}

}  // namespace

std::string hex(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
  return buf;
}

bool parse_u64(const std::string& text, uint64_t& v) {
  // from_chars takes no sign and no space for an unsigned type.
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  return !text.empty() && ec == std::errc() && ptr == end;
}

std::map<std::string, std::string> fields(const std::string& line) {
  std::map<std::string, std::string> out;
  std::istringstream s(line.substr(line.rfind('#', 0) == 0 ? 1 : 0));
  std::string word;
  while (s >> word) {
    const size_t eq = word.find('=');
    if (eq != std::string::npos) out[word.substr(0, eq)] = word.substr(eq + 1);
  }
  return out;
}

std::optional<CacheEntry> read_cache_file(const std::string& path, const std::string& kind,
                                          const std::string& summary, CacheFileState& state,
                                          std::string& why) {
  // A directory opens as a stream, and reading it throws libstdc++'s
  // "basic_filebuf::underflow" message: say what is at the path instead.
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st)) {
    state = CacheFileState::not_a_file;
    why = "the " + kind + " cache entry is " +
          (std::filesystem::is_directory(st) ? "a directory" : "not a regular file") +
          ", not a file (remove it, or run with --no-cache or another --cache-dir)";
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    state = CacheFileState::missing;
    why = "no such file";
    return std::nullopt;
  }
  std::string data;
  try {
    data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::exception&) {
    in.setstate(std::ios::badbit);  // as a failed read
  }
  std::optional<CacheEntry> e;
  if (in.bad())
    why = "read error";
  else
    e = parse(data, kind, summary, why);
  state = e ? CacheFileState::valid : CacheFileState::invalid;
  return e;
}

void write_cache_file(const std::string& path, const std::string& kind, const std::string& summary,
                      const CacheFigures& figures, const std::string& payload) {
  if (summary.find('\n') != std::string::npos)
    throw std::logic_error("cache file: a newline in the key summary");
  std::string line = "#";
  for (const auto& [name, value] : figures) {
    if (has_space(name) || has_space(value) || name.find('=') != std::string::npos)
      throw std::logic_error("cache file: figure '" + name + "=" + value + "' cannot be read back");
    line += " " + name + "=" + value;
  }
  line += " payload_bytes=" + std::to_string(payload.size()) +
          " payload_fnv=" + hex(payload_hash(payload)) + "\n";
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);  // AtomicFile reports a failure
  AtomicFile file(path);
  file.stream() << magic_line(kind) << summary << "\n" << line;
  file.stream().write(payload.data(), std::streamsize(payload.size()));
  file.commit();
}

}  // namespace pmlab
