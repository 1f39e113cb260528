#include "base/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "base/rng.h"

namespace pmlab {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(mid), v.end());
  if (v.size() % 2) return v[mid];
  // After nth_element the lower half holds the smaller values: its largest
  // is the lower middle one.
  return (*std::max_element(v.begin(), v.begin() + long(mid)) + v[mid]) / 2;
}

namespace {

// The exact test's limits: the distribution has n1 n2 + 1 terms, computed
// in O(min(n1, n2) n1 n2).
constexpr size_t kExactSmallSide = 8, kExactBothSides = 30, kExactMaxTerms = 1000000;

// P(U >= u) under the null hypothesis, no ties: the counts of U are the
// coefficients of the Gaussian binomial [m+n choose m]_q =
// prod_{i=1..m} (1 - q^(n+i)) / (1 - q^i) (Mann & Whitney 1947), divided by
// C(m+n, m), their sum. long double: the counts reach C(60, 30) ~ 1e17.
double exact_upper_tail(size_t m, size_t n, size_t u) {
  if (m > n) std::swap(m, n);
  const size_t deg = m * n;
  std::vector<long double> c(deg + 1, 0.0L);
  c[0] = 1;
  for (size_t i = 1; i <= m; ++i) {
    for (size_t k = deg; k >= n + i; --k) c[k] -= c[k - n - i];  // times (1 - q^(n+i))
    for (size_t k = i; k <= deg; ++k) c[k] += c[k - i];          // over (1 - q^i)
  }
  long double total = 0, tail = 0;
  for (size_t k = 0; k <= deg; ++k) {
    total += c[k];
    if (k >= u) tail += c[k];
  }
  return double(tail / total);
}

// The values' ranks in a then b together, ties given their mean rank; and
// sum(t^3 - t) over the groups of t tied values.
std::vector<double> ranks(const std::vector<double>& a, const std::vector<double>& b,
                          double& tie_term) {
  std::vector<double> all(a);
  all.insert(all.end(), b.begin(), b.end());
  std::vector<size_t> order(all.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return all[x] < all[y]; });
  std::vector<double> rank(all.size());
  tie_term = 0;
  for (size_t i = 0; i < order.size();) {
    size_t j = i + 1;
    while (j < order.size() && all[order[j]] == all[order[i]]) ++j;
    const double mean_rank = (double(i + 1) + double(j)) / 2;  // ranks i+1 .. j
    for (size_t k = i; k < j; ++k) rank[order[k]] = mean_rank;
    const double t = double(j - i);
    tie_term += t * t * t - t;
    i = j;
  }
  return rank;
}

// Linear interpolation between order statistics (numpy's default):
// sorted must be sorted and not empty.
double quantile(const std::vector<double>& sorted, double q) {
  const double h = double(sorted.size() - 1) * q;
  const size_t lo = size_t(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - double(lo)) * (sorted[lo + 1] - sorted[lo]);
}

}  // namespace

MannWhitney mann_whitney_u(const std::vector<double>& a, const std::vector<double>& b) {
  MannWhitney r;
  const size_t n1 = a.size(), n2 = b.size();
  if (n1 == 0 || n2 == 0) return r;
  double tie_term = 0;
  const std::vector<double> rank = ranks(a, b, tie_term);
  double rank_sum_a = 0;
  for (size_t i = 0; i < n1; ++i) rank_sum_a += rank[i];
  const double nn = double(n1) * double(n2);
  r.u_a = rank_sum_a - double(n1) * double(n1 + 1) / 2;
  const double u = std::max(r.u_a, nn - r.u_a);  // the larger U's upper tail, doubled
  const bool small = std::min(n1, n2) <= kExactSmallSide || std::max(n1, n2) <= kExactBothSides;
  if (tie_term == 0 && small && n1 * n2 < kExactMaxTerms) {
    r.exact = true;
    r.p = std::min(1.0, 2 * exact_upper_tail(n1, n2, size_t(std::lround(u))));
    return r;
  }
  const double n = double(n1 + n2);
  const double sd = std::sqrt(nn / 12 * ((n + 1) - tie_term / (n * (n - 1))));
  if (!(sd > 0)) return r;  // every value equal: no evidence either way
  // Continuity: the upper tail of a discrete U starts half a step lower.
  const double z = (u - nn / 2 - 0.5) / sd;
  r.p = std::min(1.0, std::erfc(z / std::sqrt(2.0)));  // 2 * (1 - Phi(z))
  return r;
}

RatioInterval bootstrap_median_ratio(const std::vector<double>& a, const std::vector<double>& b,
                                     size_t resamples, double level, uint64_t seed) {
  RatioInterval r;
  r.ratio = r.low = r.high = NAN;
  if (a.empty() || b.empty()) return r;
  const double ma = median(a);
  if (ma == 0) return r;
  r.ratio = median(b) / ma;
  if (resamples == 0) return r;
  std::vector<double> ratios;
  ratios.reserve(resamples);
  std::vector<double> sa(a.size()), sb(b.size());
  auto resample = [](Rng& rng, const std::vector<double>& from, std::vector<double>& to) {
    // Lemire's multiply-shift: an index in [0, size) from 32 random bits.
    for (double& v : to) v = from[size_t((uint64_t(rng.next_u32()) * from.size()) >> 32)];
    return median(to);
  };
  for (size_t i = 0; i < resamples; ++i) {
    Rng rng(seed, i);  // one stream per resample: the same draws in any order
    const double da = resample(rng, a, sa), db = resample(rng, b, sb);
    const double q = db / da;
    if (std::isnan(q)) return r;  // 0/0: no interval
    ratios.push_back(q);
  }
  std::sort(ratios.begin(), ratios.end());
  r.low = quantile(ratios, (1 - level) / 2);
  r.high = quantile(ratios, (1 + level) / 2);
  return r;
}

SampleComparison compare_samples(const std::vector<double>& a, const std::vector<double>& b,
                                 double alpha, size_t resamples) {
  SampleComparison c;
  c.n_a = a.size();
  c.n_b = b.size();
  c.median_a = median(a);
  c.median_b = median(b);
  c.ratio = bootstrap_median_ratio(a, b, resamples);
  c.u = mann_whitney_u(a, b);
  // The interval must exclude 1; where it is undefined (a median of a is 0,
  // or a resample's), the medians give the direction.
  const bool defined = std::isfinite(c.ratio.low) && std::isfinite(c.ratio.high);
  const bool below = defined ? c.ratio.high < 1 : c.median_b < c.median_a;
  const bool above = defined ? c.ratio.low > 1 : c.median_b > c.median_a;
  if (c.n_a < kMinRepetitions || c.n_b < kMinRepetitions)
    c.verdict = Verdict::too_few;
  else if (c.u.p < alpha && below)
    c.verdict = Verdict::faster;
  else if (c.u.p < alpha && above)
    c.verdict = Verdict::slower;
  else
    c.verdict = Verdict::same;
  return c;
}

std::string verdict_text(Verdict v) {
  switch (v) {
    case Verdict::faster:
      return "faster";
    case Verdict::slower:
      return "slower";
    case Verdict::same:
      return "same within noise";
    case Verdict::too_few:
      break;
  }
  return "too few repetitions (n < " + std::to_string(kMinRepetitions) + ")";
}

}  // namespace pmlab
