#include "base/csv.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "base/error.h"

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
    // The numbers are read with strtod, which would stop at a NUL: "1\0junk" would read as 1.
    if (const size_t nul = buffer_.find('\0'); nul != std::string::npos)
      throw InputError(located(path_, line_,
                               "NUL byte at character " + std::to_string(nul + 1) +
                                   " (a binary file, or a text file in UTF-16?)"));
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

}  // namespace pmlab
