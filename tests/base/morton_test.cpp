// morton_order against an independent statement of the order: points
// quantised to 21 bits an axis over their bounding box, compared by the axis
// whose coordinates differ in the highest bit (z above y above x at the same
// bit), ties by row. No interleaved codes are computed here.
#include "base/morton.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <numeric>
#include <random>

namespace pmlab {
namespace {

std::vector<uint32_t> reference_order(const std::vector<Vec3f>& p) {
  Vec3f lo = p[0], hi = p[0];
  for (const Vec3f& x : p) lo = min(lo, x), hi = max(hi, x);
  std::vector<std::array<uint32_t, 3>> q(p.size());
  for (size_t i = 0; i < p.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      double scale = hi[a] > lo[a] ? 2097151.0 / (double(hi[a]) - double(lo[a])) : 0.0;
      q[i][a] = uint32_t(std::min(2097151.0, (double(p[i][a]) - double(lo[a])) * scale));
    }
  // a's highest set bit is above b's (Chan's trick: b < a and b < a ^ b).
  auto higher = [](uint32_t a, uint32_t b) { return b < a && b < (a ^ b); };
  std::vector<uint32_t> order(p.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t i, uint32_t j) {
    int axis = 0;
    uint32_t most = q[i][0] ^ q[j][0];
    for (int a = 1; a < 3; ++a)
      if (uint32_t d = q[i][a] ^ q[j][a]; !higher(most, d)) axis = a, most = d;
    if (most == 0) return i < j;
    return q[i][axis] < q[j][axis];
  });
  return order;
}

std::vector<Vec3f> uniform(size_t n, uint32_t seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Vec3f> p(n);
  for (Vec3f& x : p) x = Vec3f(u(g), u(g), u(g));
  return p;
}

TEST(Morton, SameOrderAsTheReference) {
  std::vector<Vec3f> cases[5];
  cases[0] = uniform(300000, 1);                              // every bucket size, and 2^19 buckets
  cases[1] = uniform(1500000, 2);                             // more points than the 2^20 buckets
  for (Vec3f& x : cases[2] = uniform(50000, 3)) x.y = 0.25f;  // a plane: one axis constant
  // Duplicates (ties by row) and a tight cluster beside one far point: most
  // points in one bucket.
  std::vector<Vec3f> few = uniform(40, 4);
  for (size_t i = 0; i < 20000; ++i) cases[3].push_back(few[i * 7919 % few.size()]);
  cases[4] = uniform(20000, 5);
  for (Vec3f& x : cases[4]) x = x * 1e-4f;
  cases[4].push_back(Vec3f(100, 100, 100));
  for (const std::vector<Vec3f>& p : cases)
    ASSERT_EQ(morton_order(p.data(), p.size()), reference_order(p)) << p.size() << " points";
  const std::vector<Vec3f> one = {Vec3f(1, 2, 3)};
  EXPECT_EQ(morton_order(one.data(), 1), std::vector<uint32_t>{0});
  EXPECT_TRUE(morton_order(nullptr, 0).empty());
}

TEST(Morton, SameOrderWithOneAndTwoThreads) {
  const std::vector<Vec3f> p = uniform(200000, 6);
  std::vector<uint32_t> order[2];
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    order[threads - 1] = morton_order(p.data(), p.size());
  }
  EXPECT_EQ(order[0], order[1]);
}

}  // namespace
}  // namespace pmlab
