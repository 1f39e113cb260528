// How far estimates are from a reference with a known standard error (issue
// 7): RMSE, relative RMSE, signed bias, the 95th-percentile relative error
// and the count of unusable results, over all points and per region, each
// with a flag saying when the reference's own noise is too large for the
// figure to mean what it says. `pmlab compare` and the scene sweep use it.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "base/rgb.h"

namespace pmlab {

// The scalar that is scored: Rec. 709 luminance of linear RGB.
double luminance(const Rgb& c);

// A conservative standard error of luminance(reference) from the channels'
// standard errors (their correlation unknown: the weighted sum bounds it).
double luminance_se(const Rgb& se);

struct ErrorPoint {
  Rgb estimate;
  Rgb reference;
  Rgb reference_se;
  std::string region;  // "" when the data has none
};

// When the reference's noise is "not small" against a figure (the flags):
// - RMSE: E[measured MSE] = true MSE + mean(se^2); flagged when mean(se^2)
//   is more than kReferenceNoiseShare of the measured MSE;
// - bias: flagged when |bias| < 2 * bias_se (not distinguishable from 0);
// - p95: flagged when the 95th percentile of se / reference exceeds
//   kReferenceNoiseShare * p95_rel.
constexpr double kReferenceNoiseShare = 0.1;

struct ErrorMetrics {
  size_t points = 0;    // rows
  size_t nan = 0;       // estimates with a NaN channel
  size_t inf = 0;       // ... an infinite channel (and no NaN)
  size_t negative = 0;  // ... a negative channel (finite)
  size_t scored = 0;    // finite estimates: the figures below are over these
  double reference_mean = 0;
  double rmse = 0;              // sqrt(mean (e - r)^2)
  double rmse_corrected = 0;    // sqrt(max(0, MSE - mean se^2)): the reference's noise removed
  double rel_rmse = 0;          // rmse / reference_mean (NaN when the mean is not positive)
  double bias = 0;              // mean (e - r), signed
  double rel_bias = 0;          // bias / reference_mean
  double bias_se = 0;           // sqrt(sum se^2) / scored: the reference's share of bias's error
  double p95_rel = 0;           // 95th percentile of |e - r| / r over points with r > 0
  size_t p95_excluded = 0;      // scored points with r <= 0, left out of p95_rel
  double reference_se_rms = 0;  // sqrt(mean se^2)
  bool rmse_reference_limited = false;
  bool bias_reference_limited = false;
  bool p95_reference_limited = false;
};

// Over all the points (their regions ignored). With no point scored (none
// given, or every estimate NaN or infinite) the counts are filled in, every
// figure is NaN and no flag is set.
ErrorMetrics error_metrics(const std::vector<ErrorPoint>& points);

// "all" first, then each region present: interior, crease, boundary in that
// order, any other name after them in order of first appearance. Without
// regions (all "") only "all".
std::vector<std::pair<std::string, ErrorMetrics>> error_metrics_by_region(
    const std::vector<ErrorPoint>& points);

}  // namespace pmlab
