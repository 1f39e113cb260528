// Integers read one way (base/parse_integer.h): decimal and exact scientific
// forms in range, every other text refused with its reason, never wrapped or
// saturated; and the spec-string parameters that read through it.
#include <gtest/gtest.h>

#include <climits>
#include <cstdint>

#include "base/error.h"
#include "base/parse_integer.h"
#include "base/spec.h"

namespace pmlab {
namespace {

uint64_t u64(const std::string& text) {
  uint64_t v = 12345;
  const std::string why = parse_unsigned(text, 0, UINT64_MAX, &v);
  EXPECT_EQ(why, "") << text;
  return v;
}

std::string u64_why(const std::string& text, uint64_t lo = 0, uint64_t hi = UINT64_MAX) {
  uint64_t v = 12345;
  const std::string why = parse_unsigned(text, lo, hi, &v);
  EXPECT_EQ(v, 12345u) << text << ": written on failure";
  return why;
}

int64_t i64(const std::string& text) {
  int64_t v = 12345;
  EXPECT_EQ(parse_signed(text, INT64_MIN, INT64_MAX, &v), "") << text;
  return v;
}

std::string i64_why(const std::string& text, int64_t lo = INT64_MIN, int64_t hi = INT64_MAX) {
  int64_t v = 12345;
  return parse_signed(text, lo, hi, &v);
}

TEST(ParseInteger, DecimalAndExactScientificForms) {
  EXPECT_EQ(u64("0"), 0u);
  EXPECT_EQ(u64("200000"), 200000u);
  EXPECT_EQ(u64("007"), 7u);
  EXPECT_EQ(u64("+7"), 7u);
  EXPECT_EQ(u64("2e5"), 200000u);
  EXPECT_EQ(u64("2E5"), 200000u);
  EXPECT_EQ(u64("2e+5"), 200000u);
  EXPECT_EQ(u64("1.5e6"), 1500000u);
  EXPECT_EQ(u64("0.02e2"), 2u);
  EXPECT_EQ(u64("2.0"), 2u);
  EXPECT_EQ(u64("2."), 2u);
  EXPECT_EQ(u64(".5e1"), 5u);
  EXPECT_EQ(u64("1200e-2"), 12u);
  EXPECT_EQ(u64("0e999999999999"), 0u);
  EXPECT_EQ(u64("-0"), 0u);
  EXPECT_EQ(u64("18446744073709551615"), UINT64_MAX);
  EXPECT_EQ(u64("1.8446744073709551615e19"), UINT64_MAX);  // exact: no rounding through double
  EXPECT_EQ(u64("9007199254740993"), 9007199254740993u);   // 2^53 + 1
  EXPECT_EQ(u64("9.007199254740993e15"), 9007199254740993u);
  EXPECT_EQ(i64("-9223372036854775808"), INT64_MIN);
  EXPECT_EQ(i64("9223372036854775807"), INT64_MAX);
  EXPECT_EQ(i64("-1.5e3"), -1500);
}

TEST(ParseInteger, RefusesWhatDoesNotFitWithTheReason) {
  EXPECT_EQ(u64_why("18446744073709551616"), "at most 18446744073709551615");
  EXPECT_EQ(u64_why("1e23"), "at most 18446744073709551615");
  EXPECT_EQ(u64_why("1e999999999999999999"), "at most 18446744073709551615");
  EXPECT_EQ(u64_why("99999999999999999999999999"), "at most 18446744073709551615");
  EXPECT_EQ(u64_why("1025", 0, 1024), "at most 1024");
  EXPECT_EQ(u64_why("-1"), "must not be negative");
  EXPECT_EQ(u64_why("-1e30"), "must not be negative");
  EXPECT_EQ(u64_why("0", 1, 10), "at least 1");
  EXPECT_EQ(u64_why("-3", 1, 10), "at least 1");
  EXPECT_EQ(u64_why("1.5"), "not a whole number");
  EXPECT_EQ(u64_why("1e-1"), "not a whole number");
  EXPECT_EQ(u64_why("1.25e1"), "not a whole number");
  EXPECT_EQ(u64_why("1e-99999999999"), "not a whole number");
  for (const char* junk : {"",  " 1", "1 ", "0x10", "1k",   "12abc", "inf", "nan", "-",   "+",
                           ".", "e5", "1e", "1e+",  "1..2", "1,000", "--1", "+-1", "\t1", "1_000"})
    EXPECT_EQ(u64_why(junk), "not an integer") << "'" << junk << "'";

  EXPECT_EQ(i64_why("9223372036854775808"), "at most 9223372036854775807");
  EXPECT_EQ(i64_why("-9223372036854775809"), "at least -9223372036854775808");
  EXPECT_EQ(i64_why("-1e19"), "at least -9223372036854775808");
  EXPECT_EQ(i64_why("-1", 0, 100), "must not be negative");
  EXPECT_EQ(i64_why("-11", -10, 100), "at least -10");
  EXPECT_EQ(i64_why("2147483648", 0, INT_MAX), "at most 2147483647");
}

TEST(ParseInteger, TheTemplateReadsAnyIntegerType) {
  int i = 0;
  EXPECT_EQ(parse_integer<int>("1e3", 0, INT_MAX, &i), "");
  EXPECT_EQ(i, 1000);
  EXPECT_EQ(parse_integer<int>("3e9", 0, INT_MAX, &i), "at most 2147483647");
  uint32_t u = 0;
  EXPECT_EQ(parse_integer<uint32_t>("4294967296", 0, UINT32_MAX, &u), "at most 4294967295");
  size_t s = 0;
  EXPECT_EQ(parse_integer<size_t>("2e5", 0, SIZE_MAX, &s), "");
  EXPECT_EQ(s, 200000u);
  EXPECT_EQ(integer_range<int>(0, 1024), "0..1024");
}

// The message of the UsageError that f throws, or "no error".
template <typename F>
std::string usage_error(F&& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SpecReader, IntegersReadAsEveryIntegerOfPmlab) {
  SpecReader r(parse_spec("x:a=2e1,b=-7,s=18446744073709551615"));
  EXPECT_EQ(r.integer("a", 0), 20);
  EXPECT_EQ(r.integer("b", 0), -7);
  EXPECT_EQ(r.unsigned_integer("s", 0), UINT64_MAX);
  EXPECT_EQ(r.integer("absent", 5), 5);
  EXPECT_EQ(r.unsigned_integer("absent2", 6), 6u);
  r.finish();

  auto integer = [](const std::string& text) {
    return usage_error([&] { SpecReader(parse_spec(text)).integer("a", 0); });
  };
  EXPECT_EQ(integer("x:a=1.5"), "'x:a=1.5': a = '1.5': not a whole number");
  EXPECT_EQ(integer("x:a=0x10"), "'x:a=0x10': a = '0x10': not an integer");
  EXPECT_EQ(integer("x:a= 3"), "'x:a= 3': a = ' 3': not an integer");
  EXPECT_EQ(integer("x:a="), "'x:a=': a = '': not an integer");
  EXPECT_EQ(integer("x:a=1e23"), "'x:a=1e23': a = '1e23': at most 9223372036854775807");
  auto seed = [](const std::string& text) {
    return usage_error([&] { SpecReader(parse_spec(text)).unsigned_integer("seed", 0); });
  };
  EXPECT_EQ(seed("x:seed=-1"), "'x:seed=-1': seed = '-1': must not be negative");
  EXPECT_EQ(seed("x:seed=18446744073709551616"),
            "'x:seed=18446744073709551616': seed = '18446744073709551616': at most "
            "18446744073709551615");
}

}  // namespace
}  // namespace pmlab
