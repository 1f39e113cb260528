// What the ANN and CGAL back ends add to the conformance suite
// (index_test.cpp): eps > 0 makes them approximate (exact() says so, and
// follows the parameter currently set) with recall still high, eps = 0 is
// exact again on the same build; ANN, whose searches share process globals,
// answers concurrent callers as one thread does (its mutex); ANN's bd-tree
// refuses what would crash it; their memory estimates match malloc.
#include <gtest/gtest.h>
#include <malloc.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "base/error.h"
#include "index_checks.h"
#include "indexes/recall.h"
#include "indexes/registry.h"

namespace pmlab {
namespace {

using test::expect_exact;
using test::uniform_points;

class EpsSearch : public ::testing::TestWithParam<const char*> {};

TEST_P(EpsSearch, EpsMakesItApproximateWithHighRecall) {
  const std::string name = GetParam();
  const std::vector<Vec3f> points = uniform_points(50000, 31);
  const std::vector<Vec3f> queries = uniform_points(200, 32);
  const size_t k = 50;
  std::unique_ptr<PointIndex> brute = make_index("brute");
  brute->build(points.data(), points.size());
  std::vector<std::vector<Neighbor>> truth(queries.size());
  QueryStats brute_stats;
  for (size_t i = 0; i < queries.size(); ++i)
    brute->knn(queries[i], k, INFINITY, truth[i], brute_stats);

  std::unique_ptr<PointIndex> index = make_index(name);
  index->build(points.data(), points.size());
  ASSERT_TRUE(index->exact());
  const std::string short_name = index->name();  // query parameters take the bare name
  auto answer = [&](std::vector<std::vector<Neighbor>>& found, QueryStats& stats) {
    found.assign(queries.size(), {});
    for (size_t i = 0; i < queries.size(); ++i)
      index->knn(queries[i], k, INFINITY, found[i], stats);
  };
  std::vector<std::vector<Neighbor>> exact, approx, loose;
  QueryStats exact_stats, approx_stats, loose_stats;
  answer(exact, exact_stats);
  EXPECT_EQ(mean_recall(exact, truth), 1.0);

  set_query_params(*index, short_name + ":eps=0.5");
  EXPECT_FALSE(index->exact());
  EXPECT_NE(index->spec().find("eps=0.5"), std::string::npos) << index->spec();
  answer(approx, approx_stats);
  const double r = mean_recall(approx, truth);
  EXPECT_GT(r, 0.9) << name;
  EXPECT_LT(r, 1.0) << name << ": eps = 0.5 changed nothing";
  // Pruning more examines fewer points (ANN and CGAL both count them).
  EXPECT_LT(approx_stats.distances, exact_stats.distances) << name;
  for (size_t i = 0; i < queries.size(); ++i) {
    ASSERT_EQ(approx[i].size(), k);
    // Each reported distance is within (1 + eps) of the true one of its rank:
    // the largest, the k-th, within (1 + eps)^2 in squared distance.
    float worst = 0;
    for (const Neighbor& n : approx[i]) worst = std::max(worst, n.dist2);
    float true_kth = 0;
    for (const Neighbor& n : truth[i]) true_kth = std::max(true_kth, n.dist2);
    EXPECT_LE(worst, true_kth * 1.5f * 1.5f * (1 + 1e-6f)) << name << " query " << i;
  }

  set_query_params(*index, short_name + ":eps=4");
  answer(loose, loose_stats);
  EXPECT_LT(mean_recall(loose, truth), r) << name;

  // Back to exact on the same build: the default, not the last setting.
  set_query_params(*index, short_name);
  EXPECT_TRUE(index->exact());
  for (size_t i = 0; i < queries.size(); ++i) {
    std::vector<Neighbor> got;
    index->knn(queries[i], k, INFINITY, got, exact_stats);
    expect_exact(got, truth[i], points, queries[i], name + " query " + std::to_string(i));
    if (HasFatalFailure()) return;
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, EpsSearch,
                         ::testing::Values("ann", "ann:tree=bd", "cgal", "cgal:bucket=3"),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (char& ch : s)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return s;
                         });

TEST(AnnIndex, IsSerializedAndAnswersConcurrentCallersLikeOneThread) {
  const std::vector<Vec3f> points = uniform_points(30000, 41);
  const std::vector<Vec3f> queries = uniform_points(2000, 42);
  // Two trees, searched at once: ANN's globals are shared between them too.
  std::unique_ptr<PointIndex> kd = make_index("ann");
  std::unique_ptr<PointIndex> bd = make_index("ann:tree=bd,eps=0.2");
  EXPECT_FALSE(kd->concurrent());
  kd->build(points.data(), points.size());
  bd->build(points.data(), points.size());
  auto ask = [&](size_t i, std::vector<Neighbor>& out) {
    QueryStats stats;
    const PointIndex& index = i % 2 ? *kd : *bd;
    if (i % 3 == 0)
      index.radius(queries[i], 0.002f, out, stats);
    else
      index.knn(queries[i], 10 + i % 90, i % 3 == 1 ? 0.01f : INFINITY, out, stats);
    return stats.distances;
  };
  std::vector<std::vector<Neighbor>> serial(queries.size()), parallel(queries.size());
  std::vector<uint64_t> serial_d(queries.size()), parallel_d(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) serial_d[i] = ask(i, serial[i]);
  tbb::parallel_for(size_t(0), queries.size(),
                    [&](size_t i) { parallel_d[i] = ask(i, parallel[i]); });
  for (size_t i = 0; i < queries.size(); ++i) {
    ASSERT_EQ(parallel[i].size(), serial[i].size()) << "query " << i;
    for (size_t j = 0; j < serial[i].size(); ++j) {
      ASSERT_EQ(parallel[i][j].id, serial[i][j].id) << "query " << i;
      ASSERT_EQ(parallel[i][j].dist2, serial[i][j].dist2) << "query " << i;
    }
    ASSERT_EQ(parallel_d[i], serial_d[i]) << "query " << i;
  }
}

// Some of ANN's rules never finish a build over more than `bucket` points at
// one position: refused with a message; the others take them.
TEST(AnnIndex, BdTreeRefusesStackedPointsWithTheSimpleRule) {
  std::vector<Vec3f> points = uniform_points(100, 61);
  points.push_back(points[7]);
  for (const char* spec : {"ann:tree=bd", "ann:tree=bd,shrink=simple", "ann:split=midpt",
                           "ann:tree=bd,shrink=centroid,split=midpt"}) {
    std::unique_ptr<PointIndex> index = make_index(spec);
    try {
      index->build(points.data(), points.size());
      ADD_FAILURE() << spec << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("split=sl_midpt"), std::string::npos) << e.what();
    }
  }
  for (const char* spec :
       {"ann:tree=bd,bucket=2", "ann:tree=bd,shrink=centroid", "ann:tree=bd,shrink=none", "ann"}) {
    std::unique_ptr<PointIndex> index = make_index(spec);
    index->build(points.data(), points.size());
    std::vector<Neighbor> got;
    QueryStats stats;
    index->knn(points[7], 3, INFINITY, got, stats);
    ASSERT_EQ(got.size(), 3u) << spec;
    EXPECT_EQ(test::sorted_dist2(got)[1], 0.0f) << spec << ": both copies found";
  }
}

// ANN and CGAL report no memory of their own: memory_bytes() is an estimate
// from node counts (indexes/ann.cpp, indexes/cgal.cpp). Checked against what
// malloc handed out during the build (glibc's mallinfo2; this test builds on
// one thread). Not under AddressSanitizer, whose allocator mallinfo2 does not see.
#if defined(__SANITIZE_ADDRESS__)
#define PMLAB_NO_MALLINFO 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PMLAB_NO_MALLINFO 1
#endif
#endif

#ifndef PMLAB_NO_MALLINFO
// Bytes in use: small blocks and mmapped large ones (the point copies).
size_t malloc_held() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}
#endif

TEST(AnnCgal, MemoryEstimateMatchesWhatMallocGave) {
#ifdef PMLAB_NO_MALLINFO
  GTEST_SKIP() << "mallinfo2 does not see AddressSanitizer's allocator";
#else
  const std::vector<Vec3f> points = uniform_points(100000, 51);
  for (const char* spec : {"ann", "ann:bucket=8", "ann:tree=bd", "ann:tree=bd,shrink=centroid",
                           "ann:split=std", "cgal", "cgal:bucket=1"}) {
    std::unique_ptr<PointIndex> index = make_index(spec);
    const size_t before = malloc_held();
    index->build(points.data(), points.size());
    const double held = double(malloc_held() - before);
    const double estimate = double(index->memory_bytes());
    EXPECT_GT(estimate, 0.9 * held) << spec << ": estimate " << estimate << ", malloc " << held;
    EXPECT_LT(estimate, 1.1 * held) << spec << ": estimate " << estimate << ", malloc " << held;
  }
#endif
}

// A point exactly at the cap, by the float distance the interface (and brute)
// computes, is kept: ANN's own distance is a double and may lie an ulp or two
// beyond it. And radius() is exact whatever eps.
TEST(AnnIndex, RadiusCapIsDecidedOnTheFloatDistance) {
  const std::vector<Vec3f> points = uniform_points(2000, 5);
  const std::vector<Vec3f> queries = uniform_points(50, 6);
  for (const char* spec : {"ann", "ann:eps=0.5"}) {
    std::unique_ptr<PointIndex> index = make_index(spec);
    index->build(points.data(), points.size());
    std::vector<Neighbor> out;
    QueryStats stats;
    size_t kept = 0;
    for (const Vec3f& q : queries)
      for (size_t i = 0; i < points.size(); i += 97) {
        const float r2 = length_squared(points[i] - q);
        index->radius(q, r2, out, stats);
        bool found = false;
        for (const Neighbor& n : out) {
          EXPECT_LE(n.dist2, r2) << spec;
          found = found || n.id == i;
        }
        EXPECT_TRUE(found) << spec << ": point " << i << " at exactly the radius";
        kept += found;
      }
    EXPECT_EQ(kept, queries.size() * ((points.size() + 96) / 97)) << spec;
  }
  std::unique_ptr<PointIndex> exact = make_index("ann");
  exact->build(points.data(), points.size());
  std::vector<Neighbor> out;
  QueryStats stats;
  for (const Vec3f& q : queries) {
    std::vector<float> d2;
    for (const Vec3f& p : points) d2.push_back(length_squared(p - q));
    std::sort(d2.begin(), d2.end());
    exact->knn(q, 10, d2[9], out, stats);  // the cap at the 10th distance: all 10 within it
    EXPECT_EQ(out.size(), 10u);
  }
}

// CGAL's sliding_midpoint build recurses once a coincident point: a large
// cluster at one position is refused with a message instead of a crash.
TEST(CgalIndex, ManyCoincidentPointsAreRefusedNotACrash) {
  const std::vector<Vec3f> same(5000, Vec3f(0.5f, 0.25f, 0.125f));
  std::unique_ptr<PointIndex> index = make_index("cgal");
  try {
    index->build(same.data(), same.size());
    ADD_FAILURE() << "built";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("5000 points at"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("more than 2000"), std::string::npos) << e.what();
  }
  // Below the limit it builds and answers (the conformance suite's 500 too).
  const std::vector<Vec3f> some(1500, Vec3f(0.5f, 0.25f, 0.125f));
  index->build(some.data(), some.size());
  std::vector<Neighbor> out;
  QueryStats stats;
  index->knn(Vec3f(0, 0, 0), 7, INFINITY, out, stats);
  EXPECT_EQ(out.size(), 7u);
  EXPECT_THROW(make_index("cgal:split=sliding_fair"), UsageError);
}

}  // namespace
}  // namespace pmlab
