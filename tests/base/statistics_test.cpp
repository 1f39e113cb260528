// base/statistics.h: the median of odd and even counts, NaN when empty, the
// caller's values left alone, and the same value, bit for bit, as sorting
// and taking the middle (the form the sweep and the reference used before);
// the Mann-Whitney U test against SciPy's numbers, the bootstrap interval of
// a ratio of medians, and the verdicts of known cases.
#include "base/statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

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

// The expected p-values were computed once with SciPy 1.10.1 (Debian 12's
// /usr/bin/python3): scipy.stats.mannwhitneyu(a, b, alternative="two-sided",
// method=M), M as each test says.
TEST(MannWhitney, ExactMatchesSciPy) {
  // method="auto" (exact): every a below every b, 5 against 5: 2 / C(10, 5).
  MannWhitney r = mann_whitney_u({1, 2, 3, 4, 5}, {6, 7, 8, 9, 10});
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.u_a, 0);
  EXPECT_NEAR(r.p, 0.007936507936507936, 1e-12);
  // The same at 3 against 3: 2 / C(6, 3), the smallest p there is.
  r = mann_whitney_u({1, 2, 3}, {4, 5, 6});
  EXPECT_NEAR(r.p, 0.1, 1e-12);
  // method="exact", interleaved, 7 against 8.
  r = mann_whitney_u({1.0, 3.5, 4.2, 7.7, 9.1, 11.0, 12.5},
                     {2.2, 3.9, 5.0, 6.1, 8.8, 10.2, 13.4, 14.0});
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.u_a, 24);
  EXPECT_NEAR(r.p, 0.6943278943278944, 1e-12);
  // method="exact", 12 against 15 (SciPy's auto would take the normal
  // approximation here, 0.003156230282702002; ours is exact up to 30 a side).
  r = mann_whitney_u(
      {0.93, 1.07, 1.21, 0.88, 1.15, 1.02, 0.97, 1.11, 1.30, 0.85, 1.05, 0.99},
      {1.12, 1.25, 1.08, 1.31, 1.19, 1.40, 1.01, 1.22, 1.28, 1.17, 1.35, 1.09, 1.24, 1.13, 1.45});
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.u_a, 29);
  EXPECT_NEAR(r.p, 0.002117366338661264, 1e-12);
  // method="auto" (exact: a side of 5), 5 against 50.
  std::vector<double> b;
  for (int x = 0; x < 50; ++x) b.push_back(x + 0.25);
  r = mann_whitney_u({1.5, 2.5, 3.5, 4.5, 5.5}, b);
  EXPECT_TRUE(r.exact);
  EXPECT_NEAR(r.p, 0.0006467820008330552, 1e-12);
}

TEST(MannWhitney, NormalApproximationMatchesSciPy) {
  // method="auto" (asymptotic: ties), 9 against 9.
  MannWhitney r = mann_whitney_u({1, 2, 2, 3, 3, 3, 4, 5, 6}, {2, 3, 4, 4, 5, 6, 6, 7, 8});
  EXPECT_FALSE(r.exact);
  EXPECT_EQ(r.u_a, 19);
  EXPECT_NEAR(r.p, 0.060552067813171816, 1e-12);
  // method="auto" (asymptotic: both sides above 30), no ties, 40 against 35:
  // a_i = 1 + ((37 i) mod 101) / 1000 + i 1e-5, b_i = 1.02 + ((53 i) mod 97) / 1000 + i 1e-5.
  std::vector<double> a, b;
  for (int i = 0; i < 40; ++i) a.push_back(1 + ((i * 37) % 101) / 1000.0 + i * 1e-5);
  for (int i = 0; i < 35; ++i) b.push_back(1.02 + ((i * 53) % 97) / 1000.0 + i * 1e-5);
  r = mann_whitney_u(a, b);
  EXPECT_FALSE(r.exact);
  EXPECT_NEAR(r.p, 0.039884054155015836, 1e-12);
}

TEST(MannWhitney, DegenerateSamples) {
  EXPECT_EQ(mann_whitney_u({}, {1, 2}).p, 1);
  EXPECT_EQ(mann_whitney_u({3, 3, 3, 3, 3}, {3, 3, 3, 3, 3}).p, 1);  // every value tied
  EXPECT_EQ(mann_whitney_u({1, 2, 3, 4, 5}, {1, 2, 3, 4, 5}).p, 1);
}

// SciPy 1.10.1's scipy.stats.bootstrap((a, b), median(b) / median(a),
// paired=False, method="percentile", n_resamples=100000, random_state=3)
// gives [1.1553398058252426, 1.25]; ours draws other resamples, so it
// agrees within an order statistic's step.
TEST(Bootstrap, MedianRatioIntervalMatchesSciPy) {
  const std::vector<double> a = {1.00, 1.03, 0.98, 1.01, 1.05, 0.97, 1.02, 0.99, 1.04};
  const std::vector<double> b = {1.21, 1.18, 1.25, 1.19, 1.22, 1.30, 1.17, 1.20, 1.24};
  const RatioInterval r = bootstrap_median_ratio(a, b);
  EXPECT_NEAR(r.ratio, 1.21 / 1.01, 1e-15);
  EXPECT_NEAR(r.low, 1.1553398058252426, 0.01);
  EXPECT_NEAR(r.high, 1.25, 0.01);
  EXPECT_LE(r.low, r.ratio);
  EXPECT_GE(r.high, r.ratio);
}

TEST(Bootstrap, DeterministicForASeedAndMovedByAnother) {
  const std::vector<double> a = {1.0, 1.2, 0.9, 1.1, 1.05, 0.95, 1.3};
  const std::vector<double> b = {1.1, 1.0, 1.25, 0.92, 1.15, 1.02, 1.4};
  const RatioInterval x = bootstrap_median_ratio(a, b), y = bootstrap_median_ratio(a, b);
  EXPECT_EQ(x.low, y.low);
  EXPECT_EQ(x.high, y.high);
  std::set<double> lows;
  for (uint64_t seed = 1; seed <= 5; ++seed)
    lows.insert(bootstrap_median_ratio(a, b, 200, 0.95, seed).low);
  EXPECT_GT(lows.size(), 1u);  // the seed is used
}

TEST(Bootstrap, UndefinedRatios) {
  EXPECT_TRUE(std::isnan(bootstrap_median_ratio({}, {1}).ratio));
  EXPECT_TRUE(std::isnan(bootstrap_median_ratio({0, 0, 0}, {1, 2}).ratio));
}

// The known answers: identical samples are not significant, clearly
// shifted ones are, in the right direction, and too few repetitions say so.
TEST(CompareSamples, KnownAnswers) {
  const std::vector<double> a = {1.00, 1.03, 0.98, 1.01, 1.05, 0.97, 1.02, 0.99, 1.04};
  SampleComparison same = compare_samples(a, a);
  EXPECT_EQ(same.verdict, Verdict::same);
  EXPECT_EQ(same.ratio.ratio, 1);
  EXPECT_GT(same.u.p, 0.9);

  std::vector<double> slow, fast;
  for (double v : a) slow.push_back(v * 1.2), fast.push_back(v * 0.8);
  const SampleComparison s = compare_samples(a, slow), f = compare_samples(a, fast);
  EXPECT_EQ(s.verdict, Verdict::slower);
  EXPECT_EQ(f.verdict, Verdict::faster);
  EXPECT_LT(s.u.p, 1e-3);
  EXPECT_GT(s.ratio.low, 1);
  EXPECT_LT(f.ratio.high, 1);
  EXPECT_EQ(verdict_text(s.verdict), "slower");
  EXPECT_EQ(verdict_text(f.verdict), "faster");

  // Noise larger than the shift: within noise.
  const SampleComparison noisy = compare_samples({1.0, 1.4, 0.7, 1.2, 0.9, 1.3, 0.8},
                                                 {1.05, 0.75, 1.35, 0.95, 1.25, 0.85, 1.1});
  EXPECT_EQ(noisy.verdict, Verdict::same);
  EXPECT_EQ(verdict_text(noisy.verdict), "same within noise");

  // 4 against 9, however far apart: no verdict; and 3 against 3 could never
  // reach p < 0.05 anyway.
  const SampleComparison few = compare_samples({1, 1.01, 0.99, 1.02}, slow);
  EXPECT_EQ(few.verdict, Verdict::too_few);
  EXPECT_EQ(verdict_text(few.verdict), "too few repetitions (n < 5)");
  EXPECT_GE(compare_samples({1, 2, 3}, {10, 11, 12}).u.p, 0.1);
  EXPECT_EQ(compare_samples({1, 2, 3}, {10, 11, 12}).verdict, Verdict::too_few);
}

// The exact tail sums to 1 over the support and is symmetric: checked
// through p at the centre (1) and the two extremes (equal).
TEST(MannWhitney, ExactDistributionIsSymmetric) {
  for (size_t n1 = 1; n1 <= 12; ++n1)
    for (size_t n2 = 1; n2 <= 12; ++n2) {
      std::vector<double> a, b, lo, hi;
      for (size_t i = 0; i < n1; ++i) a.push_back(double(i)), hi.push_back(double(100 + i));
      for (size_t i = 0; i < n2; ++i) b.push_back(double(50 + i)), lo.push_back(double(-50.0 + i));
      const double p1 = mann_whitney_u(a, b).p, p2 = mann_whitney_u(a, lo).p;
      EXPECT_NEAR(p1, p2, 1e-12) << n1 << " " << n2;
      // Every a below every b: p = 2 / C(n1 + n2, n1), capped at 1.
      double choose = 1;
      for (size_t i = 1; i <= n1; ++i) choose = choose * double(n2 + i) / double(i);
      EXPECT_NEAR(p1, std::min(1.0, 2 / choose), 1e-12 * (1 + 2 / choose)) << n1 << " " << n2;
    }
}

}  // namespace
}  // namespace pmlab
