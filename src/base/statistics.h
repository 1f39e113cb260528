// Statistics of measured values, one copy for every caller: the median (the
// knn command's query latencies, the sweep's timings, the reference's
// relative standard errors) and what `pmlab stats` says about two samples of
// repeated timings: a bootstrap interval of the ratio of their medians and
// the Mann-Whitney U test, as Google Benchmark's compare.py tests them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pmlab {

// The middle value, or the mean of the two middle values of an even count
// ((lower + upper) / 2). NaN when empty. The values must not be NaN.
// Linear time (nth_element): the copy is reordered, the caller's values not.
double median(std::vector<double> values);

// The Mann-Whitney U test of two samples, two-sided (SciPy's
// mannwhitneyu(x=a, y=b, alternative="two-sided") with method "auto"'s
// choice widened):
//  - exact when no value is tied and a side has at most 8 values or both at
//    most 30: the permutation distribution of U (all C(n1+n2, n1) rankings
//    equally likely), its tail doubled and capped at 1;
//  - otherwise the normal approximation with the tie correction of the
//    variance and a continuity correction of 1/2 (SciPy's "asymptotic").
// SciPy's auto is exact only when a side has at most 8 values and there are
// no ties; where both are exact the p-values agree.
struct MannWhitney {
  double u_a = 0;  // U of a: the pairs (a_i, b_j) with a_i > b_j, ties 1/2
  double p = 1;    // two-sided p-value
  bool exact = false;
};
// NaN values are not allowed; an empty side gives p = 1 (no evidence).
MannWhitney mann_whitney_u(const std::vector<double>& a, const std::vector<double>& b);

// The ratio median(b) / median(a) and a percentile bootstrap interval of
// it: `resamples` times, each sample is resampled with replacement on its
// own (a stream of base/rng.h named by seed), the ratio of the resampled
// medians taken; the interval is the (1-level)/2 and (1+level)/2 quantiles
// of those ratios (linear interpolation between order statistics, numpy's
// default). Deterministic for a seed. NaN where a median of a is 0 or a side
// is empty.
struct RatioInterval {
  double ratio = 0, low = 0, high = 0;
};
constexpr size_t kBootstrapResamples = 10000;
constexpr uint64_t kBootstrapSeed = 0x5747'5354;  // fixed: the same interval every run
RatioInterval bootstrap_median_ratio(const std::vector<double>& a, const std::vector<double>& b,
                                     size_t resamples = kBootstrapResamples, double level = 0.95,
                                     uint64_t seed = kBootstrapSeed);

// Whether b differs from a. Google Benchmark's compare.py calls a
// difference significant when the U test's p < 0.05; here the bootstrap
// interval must also exclude 1, so that "faster" and "slower" agree with the
// ratio shown. Fewer than kMinRepetitions values on a side: no verdict (at 3
// against 3 the exact two-sided p is never below 0.1).
enum class Verdict { too_few, same, faster, slower };
constexpr double kAlpha = 0.05;
constexpr size_t kMinRepetitions = 5;

struct SampleComparison {
  size_t n_a = 0, n_b = 0;
  double median_a = 0, median_b = 0;
  RatioInterval ratio;  // b over a
  MannWhitney u;
  Verdict verdict = Verdict::too_few;
};
// a: the baseline; "faster" means b's values are smaller.
SampleComparison compare_samples(const std::vector<double>& a, const std::vector<double>& b,
                                 double alpha = kAlpha, size_t resamples = kBootstrapResamples);

// "faster", "slower", "same within noise", "too few repetitions (n < 5)".
std::string verdict_text(Verdict v);

}  // namespace pmlab
