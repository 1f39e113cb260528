// The embree back end against the brute-force oracle: the same multiset of
// squared distances for k-NN, the same set for radius queries.
#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "base/error.h"
#include "index_checks.h"
#include "indexes/registry.h"

namespace pmlab {
namespace {

using test::sorted_dist2;
using test::uniform_points;

// n points uniform in [lo, hi)^3.
std::vector<Vec3f> cube(size_t n, uint32_t seed, float lo, float hi) {
  return uniform_points(n, seed, Vec3f(lo, lo, lo), hi - lo);
}

std::unique_ptr<PointIndex> built(const std::string& spec, const std::vector<Vec3f>& p) {
  std::unique_ptr<PointIndex> index = make_index(spec);
  index->build(p.data(), p.size());
  return index;
}

// Same multiset of squared distances, to a relative 1e-6.
void expect_same_dist2(const std::vector<Neighbor>& got, const std::vector<Neighbor>& want,
                       const std::string& what) {
  std::vector<float> g = sorted_dist2(got), w = sorted_dist2(want);
  ASSERT_EQ(g.size(), w.size()) << what;
  for (size_t i = 0; i < g.size(); ++i)
    ASSERT_TRUE(g[i] == w[i] || std::fabs(g[i] - w[i]) <= 1e-6f * std::fabs(w[i]))  // inf == inf
        << what << " rank " << i << ": " << g[i] << " vs " << w[i];
}

// k-NN for each query, both indexes.
void expect_knn_like_brute(const std::vector<Vec3f>& points, const std::vector<Vec3f>& queries,
                           size_t k, float r2max, const std::string& spec = "embree") {
  auto embree = built(spec, points), brute = built("brute", points);
  std::vector<Neighbor> got, want;
  QueryStats stats;
  for (size_t i = 0; i < queries.size(); ++i) {
    embree->knn(queries[i], k, r2max, got, stats);
    brute->knn(queries[i], k, r2max, want, stats);
    expect_same_dist2(got, want,
                      "n=" + std::to_string(points.size()) + " k=" + std::to_string(k) +
                          " r2max=" + std::to_string(r2max) + " query " + std::to_string(i));
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(EmbreeIndex, KnnMatchesBruteOnUniformPoints) {
  // Queries a little beyond the cube too, where the BVH's root box is far.
  const std::vector<Vec3f> queries = cube(40, 7, -0.2f, 1.2f);
  for (size_t n : {1000, 20000}) {
    const std::vector<Vec3f> points = uniform_points(n, unsigned(n));
    for (size_t k : {1, 50, 500})
      for (float r2max : {INFINITY, 0.01f}) expect_knn_like_brute(points, queries, k, r2max);
  }
}

TEST(EmbreeIndex, EveryBuildQualityIsExact) {
  const std::vector<Vec3f> points = uniform_points(5000, 3);
  for (const char* spec : {"embree:quality=low", "embree:quality=medium", "embree:quality=high"})
    expect_knn_like_brute(points, uniform_points(20, 8), 50, INFINITY, spec);
}

TEST(EmbreeIndex, AllPointsIdentical) {
  const std::vector<Vec3f> points(100, Vec3f(0.25f, -3, 7));
  std::vector<Vec3f> queries = uniform_points(10, 9);
  queries.push_back(points[0]);  // every distance 0
  expect_knn_like_brute(points, queries, 10, INFINITY);
  auto index = built("embree", points);
  std::vector<Neighbor> out;
  QueryStats stats;
  index->knn(points[0], 10, 0, out, stats);
  EXPECT_EQ(sorted_dist2(out), std::vector<float>(10, 0.0f));
}

TEST(EmbreeIndex, ManyDuplicates) {
  // 3000 points on 30 sites: ties at every rank.
  const std::vector<Vec3f> sites = uniform_points(30, 11);
  std::vector<Vec3f> points;
  for (size_t i = 0; i < 3000; ++i) points.push_back(sites[(i * 7) % sites.size()]);
  std::vector<Vec3f> queries = uniform_points(20, 12);
  queries.insert(queries.end(), sites.begin(), sites.begin() + 5);
  for (size_t k : {1, 100, 150, 1000}) expect_knn_like_brute(points, queries, k, INFINITY);
}

TEST(EmbreeIndex, CoordinatesOffsetByAMillion) {
  // float spacing near 1e6 is 1/16: points on that lattice, and between.
  std::vector<Vec3f> points = cube(3000, 13, 1e6f, 1e6f + 4);
  std::vector<Vec3f> queries = cube(20, 14, 1e6f - 1, 1e6f + 5);
  for (Vec3f& q : cube(10, 15, -1e6f - 4, -1e6f)) points.push_back(q), queries.push_back(q);
  for (size_t k : {1, 50, 500}) expect_knn_like_brute(points, queries, k, INFINITY);
  expect_knn_like_brute(points, queries, 50, 0.5f);
}

TEST(EmbreeIndex, PointsTooFarForTheBvhAreStillFound) {
  // Embree leaves out primitives beyond 1.8e18; the index scans them itself.
  std::vector<Vec3f> points = uniform_points(500, 16);
  points.push_back({1e20f, 0, 0});
  points.push_back({0, -3e30f, 0});
  points.push_back({INFINITY, 0, 0});
  std::vector<Vec3f> queries = uniform_points(5, 17);
  queries.push_back({2e20f, 0, 0});
  queries.push_back({1e20f, 0, 0});  // dist2 0 to a far point: only a scan finds it
  expect_knn_like_brute(points, queries, 1, INFINITY);
  expect_knn_like_brute(points, queries, 503, INFINITY);
}

TEST(EmbreeIndex, OnlyFarPoints) {
  std::vector<Vec3f> points = {{2e18f, 0, 0}, {0, 0, -5e18f}};
  expect_knn_like_brute(points, {{0, 0, 0}, {3e18f, 0, 0}}, 2, INFINITY);
  points.push_back({NAN, 0, 0});  // within no radius
  auto index = built("embree", points);
  std::vector<Neighbor> out;
  QueryStats stats;
  index->radius({1.9e18f, 0, 0}, 1e35f, out, stats);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0u);
}

TEST(EmbreeIndex, OrderIsAPermutationOfTheRows) {
  std::vector<Vec3f> points = uniform_points(1000, 30);
  points[10] = {3e19f, 0, 0};  // stored apart from the BVH, still in the order
  auto index = built("embree", points);
  std::vector<uint32_t> order = index->order();
  ASSERT_EQ(order.size(), points.size());
  std::sort(order.begin(), order.end());
  for (uint32_t i = 0; i < order.size(); ++i) ASSERT_EQ(order[i], i);
}

TEST(EmbreeIndex, TinyIndexes) {
  const std::vector<Vec3f> all = {{0, 0, 0}, {1, 2, 3}};
  const std::vector<Vec3f> queries = {{0, 0, 0}, {1, 1, 1}, {-5, 9, 0.5f}};
  for (size_t n : {0, 1, 2}) {
    std::vector<Vec3f> points(all.begin(), all.begin() + n);
    for (size_t k : {0, 1, 2, 3}) {
      expect_knn_like_brute(points, queries, k, INFINITY);
      expect_knn_like_brute(points, queries, k, 2.0f);
    }
  }
}

TEST(EmbreeIndex, EmptyIndexAnswersNothing) {
  auto index = make_index("embree");
  std::vector<Neighbor> out = {{1, 1}};
  QueryStats stats;
  index->knn({0, 0, 0}, 5, INFINITY, out, stats);  // before any build
  EXPECT_TRUE(out.empty());
  index->build(nullptr, 0);
  out = {{1, 1}};
  index->knn({0, 0, 0}, 5, INFINITY, out, stats);
  EXPECT_TRUE(out.empty());
  out = {{1, 1}};
  index->radius({0, 0, 0}, INFINITY, out, stats);
  EXPECT_TRUE(out.empty());
}

TEST(EmbreeIndex, KBeyondNReturnsEveryPoint) {
  const std::vector<Vec3f> points = uniform_points(300, 18);
  auto index = built("embree", points);
  std::vector<Neighbor> out;
  QueryStats stats;
  index->knn({0.5f, 0.5f, 0.5f}, 1000, INFINITY, out, stats);
  EXPECT_EQ(out.size(), 300u);
  index->knn({0.5f, 0.5f, 0.5f}, size_t(-1), INFINITY, out, stats);
  EXPECT_EQ(out.size(), 300u);
}

TEST(EmbreeIndex, RadiusBelowEveryDistanceFindsNothing) {
  const std::vector<Vec3f> points = uniform_points(2000, 19);
  auto index = built("embree", points);
  const Vec3f q(3, 3, 3);  // 2 from the unit cube in each axis: every dist2 > 12
  std::vector<Neighbor> out;
  QueryStats stats;
  for (float r2max : {11.9f, 1.0f, 0.0f, -1.0f}) {
    index->knn(q, 10, r2max, out, stats);
    EXPECT_TRUE(out.empty()) << r2max;
    index->radius(q, r2max, out, stats);
    EXPECT_TRUE(out.empty()) << r2max;
  }
}

TEST(EmbreeIndex, RadiusMatchesBrute) {
  const std::vector<Vec3f> points = uniform_points(20000, 20);
  auto embree = built("embree", points), brute = built("brute", points);
  std::vector<Neighbor> got, want;
  QueryStats stats;
  auto by_id = [](std::vector<Neighbor> v) {
    std::sort(v.begin(), v.end(), [](const Neighbor& a, const Neighbor& b) { return a.id < b.id; });
    return v;
  };
  for (const Vec3f& q : cube(20, 21, -0.1f, 1.1f))
    for (float r2max : {0.0f, 1e-3f, 0.02f, INFINITY}) {
      embree->radius(q, r2max, got, stats);
      brute->radius(q, r2max, want, stats);
      std::vector<Neighbor> g = by_id(got), w = by_id(want);
      ASSERT_EQ(g.size(), w.size()) << r2max;
      for (size_t i = 0; i < g.size(); ++i) {
        ASSERT_EQ(g[i].id, w[i].id);
        ASSERT_EQ(g[i].dist2, w[i].dist2);
      }
    }
}

TEST(EmbreeIndex, SpecNameAndCapabilities) {
  auto index = make_index("embree");
  EXPECT_EQ(index->name(), "embree");
  EXPECT_EQ(index->spec(), "embree:quality=medium");
  EXPECT_EQ(make_index("embree:quality=low")->spec(), "embree:quality=low");
  EXPECT_EQ(make_index("embree:quality=high")->spec(), "embree:quality=high");
  EXPECT_TRUE(index->exact());
  EXPECT_FALSE(index->counts_nodes());
  EXPECT_TRUE(index->counts_distances());
  EXPECT_TRUE(index->order().empty());
}

TEST(EmbreeIndex, BadParameterIsUsageError) {
  EXPECT_THROW(make_index("embree:quality=best"), UsageError);
  EXPECT_THROW(make_index("embree:quality="), UsageError);
  EXPECT_THROW(make_index("embree:leaf=4"), UsageError);
  auto index = make_index("embree");
  EXPECT_THROW(set_query_params(*index, "embree:quality=low"), UsageError);  // a build parameter
}

TEST(EmbreeIndex, CountsDistancesAndCullsWithTheShrinkingRadius) {
  const std::vector<Vec3f> points = uniform_points(20000, 22);
  auto index = built("embree", points);
  std::vector<Neighbor> out;
  QueryStats stats;
  for (const Vec3f& q : uniform_points(100, 23)) index->knn(q, 1, INFINITY, out, stats);
  EXPECT_EQ(stats.queries, 100u);
  EXPECT_GT(stats.distances, 100u);
  // Without the radius shrinking, an unbounded query would visit every point.
  EXPECT_LT(stats.distances, 100u * 20000 / 50);
  QueryStats r;
  index->radius({0.5f, 0.5f, 0.5f}, 0.01f, out, r);
  EXPECT_GE(r.distances, out.size());
  EXPECT_GT(out.size(), 0u);
}

TEST(EmbreeIndex, MemoryIsReported) {
  const std::vector<Vec3f> points = uniform_points(20000, 24);
  auto index = built("embree", points);
  EXPECT_GT(index->memory_bytes(), 20000u * 8);  // at least a primitive reference per point
  EXPECT_LT(index->memory_bytes(), 20000u * 1000);
}

TEST(EmbreeIndex, RebuildReplacesThePoints) {
  const std::vector<Vec3f> a = uniform_points(1000, 25), b = cube(1000, 26, 5, 6);
  auto index = built("embree", a);
  index->build(b.data(), b.size());
  auto brute = built("brute", b);
  std::vector<Neighbor> got, want;
  QueryStats stats;
  index->knn({0, 0, 0}, 20, INFINITY, got, stats);
  brute->knn({0, 0, 0}, 20, INFINITY, want, stats);
  expect_same_dist2(got, want, "after rebuild");
}

TEST(EmbreeIndex, ConcurrentQueriesMatchSerial) {
  const std::vector<Vec3f> points = uniform_points(20000, 27);
  const std::vector<Vec3f> queries = uniform_points(2000, 28);
  auto index = built("embree", points);
  const size_t k = 50;
  std::vector<std::vector<Neighbor>> parallel(queries.size()), serial(queries.size());
  std::vector<QueryStats> pstats(queries.size());
  tbb::parallel_for(size_t(0), queries.size(),
                    [&](size_t i) { index->knn(queries[i], k, INFINITY, parallel[i], pstats[i]); });
  QueryStats sstats, ptotal;
  for (size_t i = 0; i < queries.size(); ++i) {
    index->knn(queries[i], k, INFINITY, serial[i], sstats);
    ptotal += pstats[i];
    auto by_id = [](std::vector<Neighbor> v) {
      std::sort(v.begin(), v.end(),
                [](const Neighbor& a, const Neighbor& b) { return a.id < b.id; });
      return v;
    };
    std::vector<Neighbor> p = by_id(parallel[i]), s = by_id(serial[i]);
    ASSERT_EQ(p.size(), s.size());
    for (size_t j = 0; j < p.size(); ++j) ASSERT_EQ(p[j].id, s[j].id);
  }
  EXPECT_EQ(ptotal.distances, sstats.distances);  // same traversal, thread or not
}

TEST(EmbreeIndex, ConcurrentBuilds) {
  // Many small maps built at once, on the one shared device.
  std::vector<std::vector<Vec3f>> points;
  for (unsigned m = 0; m < 8; ++m) points.push_back(uniform_points(2000, 100 + m));
  std::vector<std::unique_ptr<PointIndex>> indexes(points.size());
  tbb::parallel_for(size_t(0), points.size(),
                    [&](size_t m) { indexes[m] = built("embree", points[m]); });
  std::vector<Neighbor> got, want;
  QueryStats stats;
  for (size_t m = 0; m < points.size(); ++m) {
    auto brute = built("brute", points[m]);
    for (const Vec3f& q : uniform_points(5, 200)) {
      indexes[m]->knn(q, 10, INFINITY, got, stats);
      brute->knn(q, 10, INFINITY, want, stats);
      expect_same_dist2(got, want, "map " + std::to_string(m));
    }
  }
}

// More indexes alive at once than a process can make Embree devices (about
// a thousand): topology mode on the terrain at alpha 30 needs over 2,000.
// With a device per index the 1023rd failed with "cannot create device".
TEST(EmbreeIndex, MoreIndexesThanEmbreeDevices) {
  const std::vector<Vec3f> points = uniform_points(50, 7);
  std::vector<std::unique_ptr<PointIndex>> indexes(2500);
  tbb::parallel_for(size_t(0), indexes.size(),
                    [&](size_t m) { indexes[m] = built("embree", points); });
  auto brute = built("brute", points);
  std::vector<Neighbor> got, want;
  QueryStats stats;
  const Vec3f q = uniform_points(1, 8)[0];
  brute->knn(q, 5, INFINITY, want, stats);
  for (size_t m = 0; m < indexes.size(); m += 97) {
    indexes[m]->knn(q, 5, INFINITY, got, stats);
    expect_same_dist2(got, want, "index " + std::to_string(m));
    EXPECT_GT(indexes[m]->memory_bytes(), 50 * sizeof(Vec3f)) << "index " << m;
  }
}

}  // namespace
}  // namespace pmlab
