// The report of a check (tests/photon/analytic_test.cpp, tests/photon/hard_cases_test.cpp):
// every such test records what it checked, what it expected and what it
// measured as the GoogleTest properties `case`, `expectation` and `outcome`,
// so that `pmlab_tests_photon --gtest_filter='Analytic*:HardCase*'
// --gtest_output=json:F` holds the report. The outcome is also printed.
#pragma once

#include <gtest/gtest.h>

#include <cstdarg>
#include <cstdio>
#include <string>

namespace pmlab::test {

// printf into a std::string.
inline std::string strprintf(const char* format, ...) __attribute__((format(printf, 1, 2)));
inline std::string strprintf(const char* format, ...) {
  va_list args, copy;
  va_start(args, format);
  va_copy(copy, args);
  int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::string s(size_t(n > 0 ? n : 0), '\0');
  if (n > 0) std::vsnprintf(s.data(), s.size() + 1, format, args);
  va_end(args);
  return s;
}

// Records `case` and `expectation` when made and `outcome` when outcome() is
// called; a test that stops before (a failed ASSERT) still records all three,
// its outcome saying so. Call outcome() once the figures are measured and
// before asserting on them.
class CheckReport {
 public:
  CheckReport(const std::string& what, const std::string& expectation) {
    ::testing::Test::RecordProperty("case", what);
    ::testing::Test::RecordProperty("expectation", expectation);
  }
  ~CheckReport() {
    if (!recorded_) outcome("not measured: the test stopped before its figures were complete");
  }
  CheckReport(const CheckReport&) = delete;
  CheckReport& operator=(const CheckReport&) = delete;

  void outcome(const std::string& text) {
    if (recorded_) {
      ADD_FAILURE() << "CheckReport: outcome recorded twice";
      return;
    }
    recorded_ = true;
    ::testing::Test::RecordProperty("outcome", text);
    std::printf("[ outcome  ] %s\n", text.c_str());
    std::fflush(stdout);
  }

 private:
  bool recorded_ = false;
};

}  // namespace pmlab::test
