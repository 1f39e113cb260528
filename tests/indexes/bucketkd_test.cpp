// bucketkd beyond the conformance suite (index_test.cpp): inputs large enough
// for the sampled-median top levels and the parallel partition (65,536
// points and more), the fallback to the exact median on many equal
// coordinates, a tree and answers that do not depend on the thread count or
// the SIMD level, and its parameters.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/simd_level.h"
#include "index_checks.h"
#include "indexes/registry.h"

namespace pmlab {
namespace {

using test::expect_exact;
using test::uniform_points;

struct Set {
  std::string name;
  std::vector<Vec3f> points;
};

std::vector<Set> large_sets() {
  std::vector<Set> sets = {{"uniform", uniform_points(200000, 5)}};
  // Photons on a floor: one y for all, x and z on a coarse grid, so that
  // most points share their coordinates with hundreds of others.
  std::mt19937 rng(6);
  std::uniform_int_distribution<int> cell(0, 99);
  std::vector<Vec3f> floor;
  for (int i = 0; i < 150000; ++i) floor.push_back({cell(rng) * 0.01f, 0.0f, cell(rng) * 0.01f});
  sets.push_back({"floor", floor});
  // Half the points in one spot: sampled medians fall on the spot.
  std::vector<Vec3f> spot = uniform_points(70000, 7);
  spot.resize(140000, Vec3f(0.25f, 0.5f, 0.75f));
  sets.push_back({"spot", spot});
  return sets;
}

std::vector<Neighbor> brute(const std::vector<Vec3f>& points, const Vec3f& q, size_t k,
                            float r2max) {
  std::vector<Neighbor> all;
  for (uint32_t i = 0; i < points.size(); ++i) {
    const float d2 = length_squared(points[i] - q);
    if (d2 <= r2max) all.push_back({i, d2});
  }
  k = std::min(k, all.size());
  std::nth_element(all.begin(), all.begin() + ptrdiff_t(k) - (k > 0), all.end(),
                   [](const Neighbor& a, const Neighbor& b) { return a.dist2 < b.dist2; });
  all.resize(k);
  return all;
}

TEST(BucketKd, LargeInputsAnswerLikeBruteForceAtEverySimdLevel) {
  const std::vector<Vec3f> queries = uniform_points(12, 8, {-0.1f, -0.1f, -0.1f}, 1.2f);
  for (const Set& set : large_sets())
    for (SimdLevel level : cpu_simd_levels()) {
      const std::string spec = std::string("bucketkd:simd=") + simd_level_name(level);
      auto index = make_index(spec);
      index->build(set.points.data(), set.points.size());
      std::vector<Neighbor> got;
      QueryStats stats;
      for (const Vec3f& q : queries)
        for (size_t k : {1, 50, 500})
          for (float r2max : {INFINITY, 1e-3f}) {
            const std::string where = set.name + " " + spec + " k " + std::to_string(k) +
                                      " r2max " + std::to_string(r2max);
            index->knn(q, k, r2max, got, stats);
            expect_exact(got, brute(set.points, q, k, r2max), set.points, q, where);
          }
      index->radius(queries[0], 0.01f, got, stats);
      expect_exact(got, brute(set.points, queries[0], set.points.size(), 0.01f), set.points,
                   queries[0], set.name + " radius");
    }
}

TEST(BucketKd, TreeAndAnswersDoNotDependOnThreadsOrSimdLevel) {
  for (const Set& set : large_sets()) {
    std::vector<std::vector<uint32_t>> orders;
    std::vector<std::vector<Neighbor>> answers;
    for (size_t threads : {1, 2})
      for (SimdLevel level : cpu_simd_levels()) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        auto index = make_index(std::string("bucketkd:simd=") + simd_level_name(level));
        index->build(set.points.data(), set.points.size());
        orders.push_back(index->order());
        std::vector<Neighbor> all, out;
        QueryStats stats;
        for (const Vec3f& q : uniform_points(20, 9)) {
          index->knn(q, 200, INFINITY, out, stats);
          all.insert(all.end(), out.begin(), out.end());
        }
        answers.push_back(all);
      }
    for (size_t i = 1; i < orders.size(); ++i) {
      EXPECT_EQ(orders[i], orders[0]) << set.name << " build " << i;
      ASSERT_EQ(answers[i].size(), answers[0].size()) << set.name;
      for (size_t j = 0; j < answers[0].size(); ++j) {
        EXPECT_EQ(answers[i][j].id, answers[0][j].id) << set.name << " " << i << " at " << j;
        EXPECT_EQ(answers[i][j].dist2, answers[0][j].dist2) << set.name << " " << i << " at " << j;
      }
    }
    // order() is a permutation of the rows.
    std::vector<uint32_t> sorted = orders[0];
    std::sort(sorted.begin(), sorted.end());
    for (uint32_t i = 0; i < sorted.size(); ++i) ASSERT_EQ(sorted[i], i) << set.name;
  }
}

TEST(BucketKd, Parameters) {
  EXPECT_EQ(make_index("bucketkd:leaf=8,simd=scalar")->spec(), "bucketkd:leaf=8,simd=scalar");
  EXPECT_EQ(make_index("bucketkd")->spec(),
            std::string("bucketkd:leaf=32,simd=") + simd_level_name(default_simd_level()));
  for (const char* bad : {"bucketkd:leaf=12", "bucketkd:leaf=0", "bucketkd:leaf=72",
                          "bucketkd:simd=avx9", "bucketkd:depth=3"})
    EXPECT_THROW(make_index(bad), UsageError) << bad;
}

}  // namespace
}  // namespace pmlab
