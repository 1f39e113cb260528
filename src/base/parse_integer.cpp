#include "base/parse_integer.h"

#include <cctype>

namespace pmlab {

namespace {

// A whole number as sign and magnitude; `huge` when the magnitude exceeds
// 2^64-1 (then magnitude is meaningless). Empty `why` when it is one.
struct Whole {
  std::string why;
  bool negative = false, huge = false;
  uint64_t magnitude = 0;
};

bool is_digit(char c) {
  return std::isdigit(static_cast<unsigned char>(c)) != 0;
}

// Exact in decimal: the digits are kept as text and shifted by the exponent,
// so "1.5e6" is 1500000 and "1e23" is known to be too large, with no
// floating-point rounding.
Whole read_whole(const std::string& text) {
  Whole w;
  size_t i = 0;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) w.negative = text[i++] == '-';
  std::string digits;   // of the mantissa, the point removed
  long long scale = 0;  // the value is digits * 10^scale
  bool any = false;
  for (; i < text.size() && is_digit(text[i]); ++i) digits += text[i], any = true;
  if (i < text.size() && text[i] == '.') {
    for (++i; i < text.size() && is_digit(text[i]); ++i) digits += text[i], --scale, any = true;
  }
  if (!any) return {"not an integer"};
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    bool minus = false;
    if (i < text.size() && (text[i] == '-' || text[i] == '+')) minus = text[i++] == '-';
    if (i == text.size() || !is_digit(text[i])) return {"not an integer"};
    long long exponent = 0;
    for (; i < text.size() && is_digit(text[i]); ++i)
      if (exponent < 1000000) exponent = exponent * 10 + (text[i] - '0');  // far past any digits
    scale += minus ? -exponent : exponent;
  }
  if (i != text.size()) return {"not an integer"};

  const size_t first = digits.find_first_not_of('0');
  if (first == std::string::npos) return w;  // zero, whatever the exponent and sign
  digits.erase(0, first);
  if (scale < 0) {
    // The digits shifted out must all be zeros.
    const size_t cut = size_t(-scale);
    if (cut >= digits.size() ||
        digits.find_first_not_of('0', digits.size() - cut) != std::string::npos)
      return {"not a whole number"};
    digits.resize(digits.size() - cut);
  } else if (scale > 0) {
    if (digits.size() + size_t(scale) > 20) {  // 2^64 has 20 digits
      w.huge = true;
      return w;
    }
    digits.append(size_t(scale), '0');
  }
  for (char c : digits) {
    const uint64_t d = uint64_t(c - '0');
    if (w.magnitude > (UINT64_MAX - d) / 10) {
      w.huge = true;
      return w;
    }
    w.magnitude = w.magnitude * 10 + d;
  }
  return w;
}

std::string below(int64_t lo) {
  return lo == 0 ? "must not be negative" : "at least " + std::to_string(lo);
}

}  // namespace

std::string parse_signed(const std::string& text, int64_t lo, int64_t hi, int64_t* value) {
  const Whole w = read_whole(text);
  if (!w.why.empty()) return w.why;
  // |INT64_MIN| = 2^63 is one past INT64_MAX.
  const uint64_t limit = w.negative ? uint64_t(INT64_MAX) + 1 : uint64_t(INT64_MAX);
  if (w.huge || w.magnitude > limit)
    return w.negative ? below(lo) : "at most " + std::to_string(hi);
  const int64_t v = w.negative ? int64_t(0 - w.magnitude) : int64_t(w.magnitude);
  if (v < lo) return below(lo);
  if (v > hi) return "at most " + std::to_string(hi);
  *value = v;
  return "";
}

std::string parse_unsigned(const std::string& text, uint64_t lo, uint64_t hi, uint64_t* value) {
  const Whole w = read_whole(text);
  if (!w.why.empty()) return w.why;
  if (w.negative && (w.huge || w.magnitude > 0)) return below(int64_t(lo));
  if (w.huge || w.magnitude > hi) return "at most " + std::to_string(hi);
  if (w.magnitude < lo) return "at least " + std::to_string(lo);
  *value = w.magnitude;
  return "";
}

}  // namespace pmlab
