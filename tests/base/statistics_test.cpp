// base/statistics.h: the median of odd and even counts, NaN when empty, the
// caller's values left alone, and the same value, bit for bit, as sorting
// and taking the middle (the form the sweep and the reference used before).
#include "base/statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace pmlab {
namespace {

TEST(Statistics, MedianOfOddAndEvenCounts) {
  EXPECT_EQ(median({5}), 5);
  EXPECT_EQ(median({3, 1, 2}), 2);
  EXPECT_EQ(median({4, 1, 3, 2}), 2.5);
  EXPECT_EQ(median({2, 2, 2, 9}), 2);
  EXPECT_EQ(median({-1, 1}), 0);
  EXPECT_TRUE(std::isnan(median({})));
}

TEST(Statistics, MedianLeavesTheValuesAlone) {
  const std::vector<double> v = {9, 1, 8, 2, 7};
  EXPECT_EQ(median(v), 7);
  EXPECT_EQ(v, (std::vector<double>{9, 1, 8, 2, 7}));
}

TEST(Statistics, MedianIsTheSortedMiddleBitForBit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  for (size_t n = 1; n < 200; ++n) {
    std::vector<double> v(n);
    for (double& x : v) x = u(rng);
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    const double sorted = n % 2 ? s[n / 2] : (s[n / 2 - 1] + s[n / 2]) / 2;
    EXPECT_EQ(median(v), sorted) << n;  // exactly: no output may change
    EXPECT_EQ(median(v), n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2])) << n;
  }
}

}  // namespace
}  // namespace pmlab
