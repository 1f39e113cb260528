// Integers as pmlab reads them from text, one way everywhere: command-line
// flags (src/cli/integer_option.h), spec-string parameters (spec.h), the
// random:N points. strtoull and CLI11 wrap "-1" to 2^64-1, saturate 2^64,
// read "0x10" as 16 and "1e23" as whatever a cast makes of it; this reader
// refuses each with a reason instead.
//
// Accepted: an optional sign, decimal digits with an optional fraction and an
// optional exponent, whose value is a whole number: "200000", "2e5",
// "1.5e6", "2.0", "+7". Refused: a value with a fractional part ("1.5",
// "1e-1"), anything else ("", " 1", "0x10", "1k", "inf"), and values outside
// the range asked for ("2^64", "1e23", "-1" where lo is 0).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>

namespace pmlab {

// The value of text when it is an integer in [lo, hi] (into *value, and ""
// returned), else why not: "not an integer", "not a whole number", "must not
// be negative" (when lo is 0), "at least LO", "at most HI".
std::string parse_signed(const std::string& text, int64_t lo, int64_t hi, int64_t* value);
std::string parse_unsigned(const std::string& text, uint64_t lo, uint64_t hi, uint64_t* value);

// The same for any integer type T, [lo, hi] within T's range.
template <typename T>
std::string parse_integer(const std::string& text, T lo, T hi, T* value) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
  std::string why;
  if constexpr (std::is_signed_v<T>) {
    int64_t v = 0;
    why = parse_signed(text, int64_t(lo), int64_t(hi), &v);
    if (why.empty()) *value = T(v);
  } else {
    uint64_t v = 0;
    why = parse_unsigned(text, uint64_t(lo), uint64_t(hi), &v);
    if (why.empty()) *value = T(v);
  }
  return why;
}

// "LO..HI", for messages.
template <typename T>
std::string integer_range(T lo, T hi) {
  return std::to_string(lo) + ".." + std::to_string(hi);
}

}  // namespace pmlab
