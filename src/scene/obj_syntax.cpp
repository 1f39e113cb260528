#include "scene/obj_syntax.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "base/error.h"

namespace pmlab {

namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t';
}
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
bool is_keyword_start(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
}
bool is_keyword_char(char c) {
  return is_keyword_start(c) || is_digit(c);
}

std::string_view trimmed(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && is_space(s[b])) ++b;
  while (e > b && is_space(s[e - 1])) --e;
  return s.substr(b, e - b);
}

std::string read_whole_file(const std::string& path) {
  // Only regular files: a device or a FIFO named by a scene file or an
  // mtllib line (/dev/zero) could be read forever.
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(st))
    throw InputError(path + ": cannot open file (it is a directory)");
  if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    throw InputError(path + ": cannot open file (not a regular file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file (" + std::strerror(errno) + ")");
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0)
    text.append(buffer, size_t(in.gcount()));
  if (in.bad()) throw InputError(path + ": read error");
  return text;
}

// The word without its sign, lower case, when it is one of the names strtod
// reads as a number: for a clearer message.
bool is_named(std::string_view word, std::initializer_list<const char*> names) {
  if (!word.empty() && (word[0] == '+' || word[0] == '-')) word.remove_prefix(1);
  for (const char* n : names) {
    if (word.size() != std::strlen(n)) continue;
    bool same = true;
    for (size_t i = 0; i < word.size() && same; ++i)
      same = char(word[i] | 0x20) == n[i];  // ASCII lower case; no letter maps onto another
    if (same) return true;
  }
  return false;
}

// Whether the word matches the one number syntax (obj_syntax.h).
bool is_decimal(std::string_view s) {
  size_t i = 0, n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  size_t digits = 0;
  while (i < n && is_digit(s[i])) ++i, ++digits;
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && is_digit(s[i])) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    size_t exponent = 0;
    while (i < n && is_digit(s[i])) ++i, ++exponent;
    if (exponent == 0) return false;
  }
  return i == n;
}

}  // namespace

ObjStatements::ObjStatements(const std::string& path, const char* format)
    : path_(path), format_(format), text_(read_whole_file(path)) {
  if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;  // UTF-8 byte order mark
  if (text_.compare(0, 2, "\xFE\xFF") == 0 || text_.compare(0, 2, "\xFF\xFE") == 0)
    throw InputError(located(
        path_, 1, "UTF-16 text: not a text " + format_ + " file (convert it to UTF-8 or ASCII)"));
}

bool ObjStatements::next(ObjStatement& s) {
  while (pos_ < text_.size()) {
    size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    std::string_view line(text_.data() + pos_, end - pos_);
    pos_ = end + 1;
    ++line_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    for (char c : line) {
      const unsigned char u = static_cast<unsigned char>(c);
      if (u == '\r')
        throw InputError(
            located(path_, line_, "carriage return inside a line (line ends must be LF or CRLF)"));
      if ((u < 0x20 && u != '\t') || u == 0x7F) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", u);
        throw InputError(located(
            path_, line_,
            "not a text " + format_ + " statement (" +
                (u == 0 ? std::string("NUL byte") : "control byte " + std::string(hex)) + ")"));
      }
    }
    line = trimmed(line);
    if (line.empty() || line[0] == '#') continue;
    size_t k = 0;
    while (k < line.size() && !is_space(line[k])) ++k;
    s.line = line_;
    s.keyword = line.substr(0, k);
    bool keyword = is_keyword_start(s.keyword[0]);
    for (char c : s.keyword) keyword = keyword && is_keyword_char(c);
    if (!keyword)
      throw InputError(located(path_, line_,
                               "not a text " + format_ + " statement (" + quoted_word(s.keyword) +
                                   " is not a keyword)"));
    if (line.back() == '\\')
      throw InputError(
          located(path_, line_, "line continuation ('\\' at the end of a line) is not supported"));
    s.rest = trimmed(line.substr(k));
    s.words.clear();
    for (size_t i = 0; i < s.rest.size();) {
      while (i < s.rest.size() && is_space(s.rest[i])) ++i;
      const size_t b = i;
      while (i < s.rest.size() && !is_space(s.rest[i])) ++i;
      if (i > b) s.words.push_back(s.rest.substr(b, i - b));
    }
    return true;
  }
  return false;
}

void SkippedLines::add(std::string_view word, long line, const char* why) {
  for (Entry& e : entries_)
    if (e.word == word) {
      ++e.count;
      return;
    }
  if (entries_.size() < 20) {
    entries_.push_back({std::string(word), why, line, 1});
  } else if (others_++ == 0) {
    others_line_ = line;
  }
}

void SkippedLines::report(const std::string& path, const char* others,
                          std::vector<std::string>& warnings) const {
  const auto lines = [](size_t n) {
    return n > 1 ? " (" + std::to_string(n) + " lines)" : std::string();
  };
  for (const Entry& e : entries_)
    warnings.push_back(located(path, e.first_line,
                               "warning: " + quoted_word(e.word) + ": " + e.why + lines(e.count)));
  if (others_ > 0)
    warnings.push_back(
        located(path, others_line_, std::string("warning: ") + others + lines(others_)));
}

size_t words_before_comment(const std::vector<std::string_view>& words) {
  size_t n = 0;
  while (n < words.size() && words[n][0] != '#') ++n;
  return n;
}

float parse_obj_real(std::string_view word, const std::string& path, long line,
                     const std::string& what) {
  if (!is_decimal(word)) {
    if (is_named(word, {"nan"})) throw InputError(located(path, line, "NaN " + what));
    if (is_named(word, {"inf", "infinity"}))
      throw InputError(located(path, line, "infinite " + what));
    throw InputError(located(path, line, "non-numeric " + what + " " + quoted_word(word)));
  }
  const char* first = word.data() + (word[0] == '+' ? 1 : 0);  // from_chars takes no '+'
  double d = 0;
  const std::from_chars_result r = std::from_chars(first, word.data() + word.size(), d);
  if (r.ec == std::errc::result_out_of_range) {
    // Beyond double's range: strtod on the same plain decimal says which way
    // (HUGE_VAL on overflow, 0 or a subnormal on underflow). Under a locale
    // whose decimal point is not '.' it stops early: an error, not a misread.
    const std::string copy(word);
    char* end = nullptr;
    d = std::strtod(copy.c_str(), &end);
    if (end != copy.c_str() + copy.size())
      throw InputError(located(path, line, "non-numeric " + what + " " + quoted_word(word)));
  } else if (r.ec != std::errc() || r.ptr != word.data() + word.size()) {
    throw InputError(located(path, line, "non-numeric " + what + " " + quoted_word(word)));
  }
  const float f = static_cast<float>(d);
  if (std::isinf(f))
    throw InputError(located(path, line, what + " outside float range " + quoted_word(word)));
  return f;
}

bool parse_obj_integer(std::string_view word, int64_t& out) {
  size_t i = 0;
  bool negative = false;
  if (i < word.size() && (word[i] == '+' || word[i] == '-')) negative = word[i++] == '-';
  if (i == word.size()) return false;
  const int64_t limit = 1000000000000000000;  // 1e18
  int64_t v = 0;
  for (; i < word.size(); ++i) {
    if (!is_digit(word[i])) return false;
    v = v >= limit / 10 ? limit : v * 10 + (word[i] - '0');
  }
  out = negative ? -v : v;
  return true;
}

std::string quoted_word(std::string_view word) {
  std::string s = "'";
  size_t shown = 0;
  for (char c : word) {
    if (++shown > 40) {
      s += "...";
      break;
    }
    const unsigned char u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7F) {
      s += c;
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", u);
      s += hex;
    }
  }
  return s + "'";
}

}  // namespace pmlab
