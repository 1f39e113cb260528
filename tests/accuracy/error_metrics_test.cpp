// The error metrics against a reference with standard errors: figures
// computed by hand on a few grey points (luminance = the grey value), the
// counting of unusable estimates, each reference-limited flag set and not
// set, the order of the regions, and input with nothing to score.
#include "accuracy/error_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace pmlab {
namespace {

ErrorPoint grey(double e, double r, double se = 0, const std::string& region = "") {
  return {Rgb(float(e)), Rgb(float(r)), Rgb(float(se)), region};
}

TEST(ErrorMetrics, LuminanceOfGreyIsTheGreyValue) {
  EXPECT_NEAR(luminance(Rgb(2)), 2, 1e-12);
  EXPECT_NEAR(luminance(Rgb(1, 0, 0)), 0.2126, 1e-12);
  EXPECT_NEAR(luminance_se(Rgb(-1, 0, 0)), 0.2126, 1e-12);  // magnitudes
}

TEST(ErrorMetrics, HandComputedFigures) {
  // Differences 0, 1, 1, -2; relative errors 0, 1, 1/2, 1/3.
  const ErrorMetrics m = error_metrics({grey(1, 1), grey(2, 1), grey(3, 2), grey(4, 6)});
  EXPECT_EQ(m.points, 4u);
  EXPECT_EQ(m.scored, 4u);
  EXPECT_EQ(m.nan + m.inf + m.negative + m.p95_excluded, 0u);
  EXPECT_NEAR(m.reference_mean, 2.5, 1e-12);
  EXPECT_NEAR(m.rmse, std::sqrt(1.5), 1e-12);
  EXPECT_NEAR(m.rmse_corrected, std::sqrt(1.5), 1e-12);  // an exact reference
  EXPECT_NEAR(m.rel_rmse, std::sqrt(1.5) / 2.5, 1e-12);
  EXPECT_NEAR(m.bias, 0, 1e-12);
  EXPECT_NEAR(m.rel_bias, 0, 1e-12);
  // Sorted 0, 1/3, 1/2, 1: position 0.95 * 3 = 2.85 between 1/2 and 1.
  EXPECT_NEAR(m.p95_rel, 0.5 + 0.85 * 0.5, 1e-12);
  EXPECT_EQ(m.bias_se, 0);
  EXPECT_FALSE(m.rmse_reference_limited);
  EXPECT_FALSE(m.bias_reference_limited);
  EXPECT_FALSE(m.p95_reference_limited);

  const ErrorMetrics b = error_metrics({grey(2, 1), grey(3, 2), grey(0.5, 0)});
  EXPECT_NEAR(b.bias, (1 + 1 + 0.5) / 3, 1e-12);
  EXPECT_NEAR(b.rel_bias, b.bias / 1, 1e-12);
  EXPECT_EQ(b.p95_excluded, 1u);                    // r = 0 has no relative error
  EXPECT_NEAR(b.p95_rel, 0.5 + 0.95 * 0.5, 1e-12);  // of 1/2 and 1
}

TEST(ErrorMetrics, CountsNanInfAndNegativeEstimates) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const ErrorMetrics m = error_metrics({
      {Rgb(nan, 1, 1), Rgb(1), Rgb(0), ""},
      {Rgb(nan, inf, 1), Rgb(1), Rgb(0), ""},  // NaN first
      {Rgb(1, -inf, 1), Rgb(1), Rgb(0), ""},
      {Rgb(-1, 1, 1), Rgb(1), Rgb(0), ""},  // negative, still scored
      grey(3, 1),
  });
  EXPECT_EQ(m.points, 5u);
  EXPECT_EQ(m.nan, 2u);
  EXPECT_EQ(m.inf, 1u);
  EXPECT_EQ(m.negative, 1u);
  EXPECT_EQ(m.scored, 2u);
  const double neg = luminance(Rgb(-1, 1, 1));
  EXPECT_NEAR(m.bias, ((neg - 1) + 2) / 2, 1e-9);
  EXPECT_TRUE(std::isfinite(m.rmse));
}

TEST(ErrorMetrics, RmseFlagFollowsTheReferenceNoise) {
  // e - r = 1 everywhere: MSE 1; mean se^2 1 (flagged) or 0.01 (not).
  const ErrorMetrics noisy = error_metrics({grey(2, 1, 1), grey(3, 2, 1)});
  EXPECT_TRUE(noisy.rmse_reference_limited);
  EXPECT_NEAR(noisy.rmse_corrected, 0, 1e-6);
  EXPECT_NEAR(noisy.reference_se_rms, 1, 1e-12);
  const ErrorMetrics clean = error_metrics({grey(2, 1, 0.1), grey(3, 2, 0.1)});
  EXPECT_FALSE(clean.rmse_reference_limited);
  EXPECT_NEAR(clean.rmse_corrected, std::sqrt(1 - 0.01), 1e-6);
}

TEST(ErrorMetrics, BiasFlagWhenNotDistinguishableFromZero) {
  // Four points of bias 1: bias_se = sqrt(4 se^2) / 4 = se / 2.
  const auto four = [](double se) {
    return error_metrics({grey(2, 1, se), grey(3, 2, se), grey(4, 3, se), grey(5, 4, se)});
  };
  const ErrorMetrics wide = four(2);  // 2 bias_se = 2 > 1
  EXPECT_NEAR(wide.bias_se, 1, 1e-6);
  EXPECT_TRUE(wide.bias_reference_limited);
  const ErrorMetrics narrow = four(0.5);  // 2 bias_se = 0.5 < 1
  EXPECT_NEAR(narrow.bias_se, 0.25, 1e-6);
  EXPECT_FALSE(narrow.bias_reference_limited);
}

TEST(ErrorMetrics, P95FlagComparesTheReferencesRelativeNoise) {
  // e = 2 r: every relative error 1; se / r 0.5 (flagged) or 0.05 (not).
  const ErrorMetrics noisy = error_metrics({grey(2, 1, 0.5), grey(4, 2, 1)});
  EXPECT_NEAR(noisy.p95_rel, 1, 1e-12);
  EXPECT_TRUE(noisy.p95_reference_limited);
  const ErrorMetrics clean = error_metrics({grey(2, 1, 0.05), grey(4, 2, 0.1)});
  EXPECT_FALSE(clean.p95_reference_limited);
}

TEST(ErrorMetrics, RegionsInTheirFixedOrderThenByFirstAppearance) {
  const auto rows = error_metrics_by_region({grey(1, 1, 0, "boundary"), grey(1, 1, 0, "zone"),
                                             grey(2, 1, 0, "interior"), grey(1, 1, 0, "boundary"),
                                             grey(1, 1, 0, "attic")});
  std::vector<std::string> names;
  for (const auto& r : rows) names.push_back(r.first);
  EXPECT_EQ(names, (std::vector<std::string>{"all", "interior", "boundary", "zone", "attic"}));
  EXPECT_EQ(rows[0].second.points, 5u);
  EXPECT_EQ(rows[1].second.points, 1u);
  EXPECT_NEAR(rows[1].second.bias, 1, 1e-12);
  EXPECT_EQ(rows[2].second.points, 2u);
  EXPECT_NEAR(rows[2].second.rmse, 0, 1e-12);

  const auto none = error_metrics_by_region({grey(1, 1), grey(2, 1)});
  ASSERT_EQ(none.size(), 1u);
  EXPECT_EQ(none[0].first, "all");
}

TEST(ErrorMetrics, NothingToScoreGivesNoFigures) {
  const ErrorMetrics empty = error_metrics({});
  EXPECT_EQ(empty.points, 0u);
  EXPECT_EQ(empty.scored, 0u);
  EXPECT_TRUE(std::isnan(empty.rmse));
  EXPECT_TRUE(std::isnan(empty.rel_rmse));
  EXPECT_TRUE(std::isnan(empty.bias));
  EXPECT_TRUE(std::isnan(empty.p95_rel));
  EXPECT_FALSE(empty.rmse_reference_limited || empty.bias_reference_limited ||
               empty.p95_reference_limited);
  const auto rows = error_metrics_by_region({});
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].second.points, 0u);

  // Every estimate NaN: counted, and not reported as a perfect rmse of 0.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const ErrorMetrics all_nan = error_metrics({{Rgb(nan), Rgb(1), Rgb(0), ""}});
  EXPECT_EQ(all_nan.nan, 1u);
  EXPECT_EQ(all_nan.scored, 0u);
  EXPECT_TRUE(std::isnan(all_nan.rmse));
}

}  // namespace
}  // namespace pmlab
