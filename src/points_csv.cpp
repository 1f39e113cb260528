#include "points_csv.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>

#include "error.h"

namespace pmlab {

namespace {

bool is_blank(char c) {
  return c == ' ' || c == '\t';
}

std::string trimmed(const std::string& s, size_t begin, size_t end) {
  while (begin < end && is_blank(s[begin])) ++begin;
  while (end > begin && is_blank(s[end - 1])) --end;
  return s.substr(begin, end - begin);
}

// Splits one line into fields; returns an error message, or "" when it is well formed.
std::string split_csv(const std::string& line, std::vector<std::string>& fields) {
  fields.clear();
  size_t i = 0;
  for (;;) {
    while (i < line.size() && is_blank(line[i])) ++i;
    if (i < line.size() && line[i] == '"') {
      std::string field;
      for (++i;; ++i) {
        if (i >= line.size()) return "unterminated quote";
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"', ++i;
            continue;
          }
          break;
        }
        field += line[i];
      }
      for (++i; i < line.size() && is_blank(line[i]);) ++i;
      if (i < line.size() && line[i] != ',') return "text after a closing quote";
      fields.push_back(std::move(field));
    } else {
      size_t end = std::min(line.find(',', i), line.size());
      fields.push_back(trimmed(line, i, end));
      i = end;
    }
    if (i >= line.size()) return "";
    ++i;  // the comma; a trailing one leaves an empty last field
  }
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& item : items) s += (s.empty() ? "" : ",") + item;
  return s;
}

// A decimal integer without sign, or nothing (overflow included).
std::optional<uint64_t> parse_unsigned(const std::string& s) {
  uint64_t v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

uint64_t splitmix64_at(uint64_t seed, uint64_t i) {
  uint64_t z = seed + (i + 1) * 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

float unit_float(uint64_t bits) {
  return float(bits >> 40) * 0x1p-24f;
}

// to_chars: locale-independent, and the shortest form that reads back the same.
template <typename T>
void append(std::string& s, T value, char separator) {
  char buf[32];
  s.append(buf, std::to_chars(buf, buf + sizeof buf, value).ptr);
  s += separator;
}

}  // namespace

CsvReader::CsvReader(const std::string& path) : path_(path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path_, ec)) throw InputError(path_ + ": is a directory");
  in_.open(path_, std::ios::binary);
  if (!in_) throw InputError(path_ + ": cannot open file (" + std::strerror(errno) + ")");
  if (!read_record()) throw InputError(path_ + ": empty file (no header line)");
  header_line_ = line_;
  columns_ = fields_;
  for (size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i].empty())
      throw InputError(located(path_, line_, "empty column name in the header"));
    if (std::find(columns_.begin(), columns_.begin() + long(i), columns_[i]) !=
        columns_.begin() + long(i))
      throw InputError(located(path_, line_, "column '" + columns_[i] + "' given twice"));
  }
}

bool CsvReader::read_record() {
  while (std::getline(in_, buffer_)) {
    ++line_;
    if (!buffer_.empty() && buffer_.back() == '\r') buffer_.pop_back();
    if (line_ == 1 && buffer_.compare(0, 3, "\xEF\xBB\xBF") == 0) buffer_.erase(0, 3);
    if (std::all_of(buffer_.begin(), buffer_.end(), is_blank)) continue;
    std::string error = split_csv(buffer_, fields_);
    if (!error.empty()) throw InputError(located(path_, line_, error));
    return true;
  }
  if (in_.bad()) throw InputError(located(path_, line_ + 1, "read error"));
  return false;
}

std::optional<size_t> CsvReader::find_column(const std::string& name) const {
  auto it = std::find(columns_.begin(), columns_.end(), name);
  if (it == columns_.end()) return std::nullopt;
  return size_t(it - columns_.begin());
}

size_t CsvReader::column(const std::string& name) const {
  if (auto col = find_column(name)) return *col;
  throw InputError(located(path_, header_line_,
                           "missing column '" + name + "' (header: " + join(columns_) + ")"));
}

bool CsvReader::next() {
  if (!read_record()) return false;
  if (fields_.size() != columns_.size())
    throw InputError(located(path_, line_,
                             std::to_string(fields_.size()) + " fields, expected " +
                                 std::to_string(columns_.size()) + " (" + join(columns_) + ")"));
  return true;
}

void CsvReader::fail(size_t col, const std::string& what) const {
  throw InputError(located(path_, line_, "column '" + columns_.at(col) + "': " + what));
}

double CsvReader::any_number(size_t col) const {
  const std::string& s = text(col);
  if (s.empty()) fail(col, "empty field");
  char* end = nullptr;
  const double d = std::strtod(s.c_str(), &end);
  if (*end != '\0') fail(col, "not a number: '" + s + "'");
  return d;
}

double CsvReader::number(size_t col) const {
  const std::string& s = text(col);
  errno = 0;
  const double d = any_number(col);
  if (std::isnan(d)) fail(col, "NaN");
  if (std::isinf(d)) fail(col, (errno == ERANGE ? "out of range: '" : "infinite: '") + s + "'");
  return d;
}

long CsvReader::integer(size_t col) const {
  const std::string& s = text(col);
  if (s.empty()) fail(col, "empty field");
  errno = 0;
  char* end = nullptr;
  long i = std::strtol(s.c_str(), &end, 10);
  if (*end != '\0') fail(col, "not an integer: '" + s + "'");
  if (errno == ERANGE) fail(col, "out of range: '" + s + "'");
  return i;
}

std::string csv_field(const std::string& text) {
  bool plain = !text.empty() && !is_blank(text.front()) && !is_blank(text.back()) &&
               text.find_first_of(",\"\r\n") == std::string::npos;
  if (plain) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string csv_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::vector<Vec3f> read_points_csv(const std::string& path) {
  CsvReader csv(path);
  const size_t cols[3] = {csv.column("x"), csv.column("y"), csv.column("z")};
  std::vector<Vec3f> points;
  while (csv.next()) {
    Vec3f p;
    for (int c = 0; c < 3; ++c) {
      double d = csv.number(cols[c]);
      if (!std::isfinite(float(d)))
        throw InputError(located(path, csv.line(),
                                 "column '" + csv.columns()[cols[c]] + "': " + csv.text(cols[c]) +
                                     " is outside float range"));
      p[c] = float(d);
    }
    points.push_back(p);
  }
  if (points.empty()) throw InputError(path + ": no points after the header");
  if (points.size() > std::numeric_limits<uint32_t>::max())
    throw InputError(path + ": more points than 32-bit ids can name");
  return points;
}

std::vector<Vec3f> random_points(size_t n, uint64_t seed) {
  std::vector<Vec3f> points(n);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    for (int c = 0; c < 3; ++c) points[i][c] = unit_float(splitmix64_at(seed, 3 * i + c));
  });
  return points;
}

std::vector<Vec3f> load_points(const std::string& source, uint64_t default_seed) {
  const std::string prefix = "random:";
  if (source.compare(0, prefix.size(), prefix) != 0) return read_points_csv(source);
  std::string rest = source.substr(prefix.size());
  size_t colon = rest.find(':');
  std::optional<uint64_t> n = parse_unsigned(rest.substr(0, colon));
  if (!n || *n < 1 || *n > 1000000000)
    throw UsageError("'" + source + "': random:N[:seed] needs an integer N in 1..1000000000");
  uint64_t seed = default_seed;
  if (colon != std::string::npos) {
    std::optional<uint64_t> s = parse_unsigned(rest.substr(colon + 1));
    if (!s) throw UsageError("'" + source + "': random:N[:seed] needs a seed in 0..2^64-1");
    seed = *s;
  }
  return random_points(size_t(*n), seed);
}

void write_neighbours_csv(std::ostream& os, const std::vector<std::vector<Neighbor>>& answers) {
  os << "query,rank,id,dist2\n";
  std::vector<Neighbor> sorted;
  std::string rows;
  for (size_t q = 0; q < answers.size(); ++q) {
    sorted = answers[q];
    std::sort(sorted.begin(), sorted.end(), [](const Neighbor& a, const Neighbor& b) {
      return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.id < b.id);
    });
    rows.clear();
    for (size_t rank = 0; rank < sorted.size(); ++rank) {
      append(rows, q, ',');
      append(rows, rank, ',');
      append(rows, sorted[rank].id, ',');
      append(rows, sorted[rank].dist2, '\n');
    }
    os.write(rows.data(), std::streamsize(rows.size()));
  }
}

}  // namespace pmlab
