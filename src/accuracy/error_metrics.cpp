#include "accuracy/error_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pmlab {

namespace {

// The q-quantile by linear interpolation between order statistics (numpy's
// default), so that reports and plots agree on it.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const size_t lo = size_t(pos);
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
}

}  // namespace

double luminance(const Rgb& c) {
  return 0.2126 * double(c.r) + 0.7152 * double(c.g) + 0.0722 * double(c.b);
}

double luminance_se(const Rgb& se) {
  return 0.2126 * std::fabs(double(se.r)) + 0.7152 * std::fabs(double(se.g)) +
         0.0722 * std::fabs(double(se.b));
}

ErrorMetrics error_metrics(const std::vector<ErrorPoint>& points) {
  ErrorMetrics m;
  m.points = points.size();
  double sq = 0, diff = 0, ref = 0, se2 = 0;
  std::vector<double> rel, rel_se;
  for (const ErrorPoint& p : points) {
    const Rgb& e = p.estimate;
    if (std::isnan(e.r) || std::isnan(e.g) || std::isnan(e.b)) {
      ++m.nan;
      continue;
    }
    if (!e.isfinite()) {
      ++m.inf;
      continue;
    }
    if (e.min_component() < 0) ++m.negative;  // scored: a negative result is still a number
    ++m.scored;
    const double est = luminance(e), r = luminance(p.reference), s = luminance_se(p.reference_se);
    sq += (est - r) * (est - r);
    diff += est - r;
    ref += r;
    se2 += s * s;
    if (r > 0) {
      rel.push_back(std::fabs(est - r) / r);
      rel_se.push_back(s / r);
    } else {
      ++m.p95_excluded;
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (m.scored == 0) {
    // Nothing to score is no figure, not a perfect one (an all-NaN estimate
    // would otherwise report rmse 0).
    for (double* f : {&m.reference_mean, &m.rmse, &m.rmse_corrected, &m.rel_rmse, &m.bias,
                      &m.rel_bias, &m.bias_se, &m.p95_rel, &m.reference_se_rms})
      *f = nan;
    return m;
  }
  const double n = double(m.scored);
  const double mse = sq / n;
  m.reference_mean = ref / n;
  m.rmse = std::sqrt(mse);
  m.rmse_corrected = std::sqrt(std::max(0.0, mse - se2 / n));
  m.bias = diff / n;
  m.rel_rmse = m.reference_mean > 0 ? m.rmse / m.reference_mean : nan;
  m.rel_bias = m.reference_mean > 0 ? m.bias / m.reference_mean : nan;
  m.bias_se = std::sqrt(se2) / n;
  m.reference_se_rms = std::sqrt(se2 / n);
  m.p95_rel = quantile(rel, 0.95);
  m.rmse_reference_limited = se2 / n > kReferenceNoiseShare * mse;
  m.bias_reference_limited = std::fabs(m.bias) < 2 * m.bias_se;
  m.p95_reference_limited =
      !rel.empty() && quantile(rel_se, 0.95) > kReferenceNoiseShare * m.p95_rel;
  return m;
}

std::vector<std::pair<std::string, ErrorMetrics>> error_metrics_by_region(
    const std::vector<ErrorPoint>& points) {
  std::vector<std::string> order = {"interior", "crease", "boundary"};
  for (const ErrorPoint& p : points)
    if (!p.region.empty() && std::find(order.begin(), order.end(), p.region) == order.end())
      order.push_back(p.region);
  std::vector<std::pair<std::string, ErrorMetrics>> out = {{"all", error_metrics(points)}};
  for (const std::string& region : order) {
    std::vector<ErrorPoint> in;
    for (const ErrorPoint& p : points)
      if (p.region == region) in.push_back(p);
    if (!in.empty()) out.emplace_back(region, error_metrics(in));
  }
  return out;
}

}  // namespace pmlab
