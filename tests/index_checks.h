// What the index tests share: test point sets and the check that an answer
// is exact (the same multiset of squared distances as the oracle's).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "indexes/index.h"

namespace pmlab::test {

// n points uniform in the cube [lo, lo + size)^3. Test data only: the
// stream need not be the same on every standard library.
inline std::vector<Vec3f> uniform_points(size_t n, uint32_t seed, Vec3f lo = {0, 0, 0},
                                         float size = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<Vec3f> p(n);
  for (Vec3f& v : p) v = lo + Vec3f(u(rng), u(rng), u(rng)) * size;
  return p;
}

inline std::vector<float> sorted_dist2(const std::vector<Neighbor>& v) {
  std::vector<float> d;
  for (const Neighbor& n : v) d.push_back(n.dist2);
  std::sort(d.begin(), d.end());
  return d;
}

// Relative 1e-6: another code path may round the last bits differently.
inline bool close_dist2(float a, float b) {
  return a == b || std::fabs(a - b) <= 1e-6f * std::max(std::fabs(a), std::fabs(b));
}

// `got` is exact: each reported distance is its point's, no point twice, and
// the sorted distances equal `want` (ids may differ among equal distances).
inline void expect_exact(const std::vector<Neighbor>& got, const std::vector<float>& want,
                         const std::vector<Vec3f>& points, const Vec3f& q,
                         const std::string& where) {
  ASSERT_EQ(got.size(), want.size()) << where;
  std::vector<uint32_t> ids;
  for (const Neighbor& n : got) {
    ASSERT_LT(n.id, points.size()) << where;
    ASSERT_PRED2(close_dist2, n.dist2, length_squared(points[n.id] - q)) << where;
    ids.push_back(n.id);
  }
  std::sort(ids.begin(), ids.end());
  ASSERT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end()) << where << ": repeated id";
  const std::vector<float> d = sorted_dist2(got);
  for (size_t i = 0; i < d.size(); ++i)
    ASSERT_PRED2(close_dist2, d[i], want[i]) << where << " rank " << i;
}

inline void expect_exact(const std::vector<Neighbor>& got, const std::vector<Neighbor>& want,
                         const std::vector<Vec3f>& points, const Vec3f& q,
                         const std::string& where) {
  expect_exact(got, sorted_dist2(want), points, q, where);
}

}  // namespace pmlab::test
