// How every integer flag of pmlab is declared, so that all read alike
// (base/parse_integer.h): "200000", "2e5" and "1.5e6" are accepted; a
// negative value, a fraction, a value beyond the flag's range (2^64, 1e23),
// hex and trailing text are refused with exit 2 and "pmlab: --flag TEXT:
// why". CLI11's own conversion would wrap "-1" to 2^64-1, saturate 2^64,
// read "0x10" as 16 and truncate "1e23".
#pragma once

#include <CLI/CLI.hpp>

#include <limits>
#include <string>
#include <type_traits>

#include "base/parse_integer.h"

namespace pmlab::cli {

// Throws UsageError "FLAG TEXT: why", with the range when the text is not a
// whole number.
[[noreturn]] void throw_integer_error(const std::string& flag, const std::string& text,
                                      const std::string& why, const std::string& range);

// Adds `flag` (one long name) bound to `value`, accepting the integers in
// [lo, hi] (by default every non-negative value of T: no pmlab integer flag
// takes a negative one). Bounds that depend on other flags or on the scene
// stay with the library's checks (ParamError).
template <typename T>
CLI::Option* add_integer_option(CLI::App& cmd, const std::string& flag, T& value,
                                const std::string& help, T lo = 0,
                                T hi = std::numeric_limits<T>::max()) {
  const bool full = lo == 0 && hi == std::numeric_limits<T>::max();
  CLI::Validator read(
      [flag, lo, hi](std::string& text) {
        T v = 0;
        const std::string why = parse_integer(text, lo, hi, &v);
        if (!why.empty()) throw_integer_error(flag, text, why, integer_range(lo, hi));
        text = std::to_string(v);  // what CLI11 converts exactly
        return std::string();
      },
      full ? "" : integer_range(lo, hi));
  bool negative = false;
  if constexpr (std::is_signed_v<T>) negative = lo < 0;
  return cmd.add_option(flag, value, help)->transform(read)->type_name(negative ? "INT" : "UINT");
}

}  // namespace pmlab::cli
