// The library back ends (nanoflann, flann-single, flann-kdtree) through the
// registry: exact ones against brute on uniform points, the approximate one by
// recall against brute, plus their specs, parameter errors, statistics and
// concurrent queries.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "base/error.h"
#include "index_checks.h"
#include "indexes/registry.h"

namespace pmlab {
namespace {

using test::expect_exact;
using test::sorted_dist2;
using test::uniform_points;

std::vector<uint32_t> sorted_ids(const std::vector<Neighbor>& v) {
  std::vector<uint32_t> ids;
  for (const Neighbor& n : v) ids.push_back(n.id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

class LibraryIndexesExact : public ::testing::TestWithParam<const char*> {};

TEST_P(LibraryIndexesExact, MatchBruteOnUniformPoints) {
  for (size_t n : {size_t(1000), size_t(20000)}) {
    const std::vector<Vec3f> points = uniform_points(n, uint32_t(n));
    const std::vector<Vec3f> queries = uniform_points(25, 7);
    std::unique_ptr<PointIndex> index = make_index(GetParam());
    std::unique_ptr<PointIndex> brute = make_index("brute");
    index->build(points.data(), points.size());
    brute->build(points.data(), points.size());
    std::vector<Neighbor> got, want;
    QueryStats stats, brute_stats;
    for (size_t qi = 0; qi < queries.size(); ++qi) {
      const Vec3f& q = queries[qi];
      for (size_t k : {size_t(1), size_t(50), size_t(500)}) {
        // 0.02 and 0.002 cut the k = 500 and k = 50 searches at both sizes.
        for (float r2max : {float(INFINITY), 0.02f, 0.002f}) {
          const std::string where = "n " + std::to_string(n) + " query " + std::to_string(qi) +
                                    " k " + std::to_string(k) + " r2max " + std::to_string(r2max);
          index->knn(q, k, r2max, got, stats);
          brute->knn(q, k, r2max, want, brute_stats);
          expect_exact(got, want, points, q, where);
          if (HasFatalFailure()) return;
        }
      }
      for (float r2max : {0.001f, 0.01f}) {
        const std::string where = "n " + std::to_string(n) + " radius query " + std::to_string(qi);
        index->radius(q, r2max, got, stats);
        brute->radius(q, r2max, want, brute_stats);
        EXPECT_EQ(sorted_ids(got), sorted_ids(want)) << where;
        expect_exact(got, want, points, q, where);
        if (HasFatalFailure()) return;
      }
    }
  }
}

// Every library here hides the nodes it enters but CGAL, whose searches count them.
TEST_P(LibraryIndexesExact, CountDistancesButNotNodes) {
  const std::vector<Vec3f> points = uniform_points(20000, 3);
  std::unique_ptr<PointIndex> index = make_index(GetParam());
  EXPECT_EQ(index->memory_bytes(), 0u);
  index->build(points.data(), points.size());
  EXPECT_TRUE(index->exact());
  const bool counts_nodes = index->name() == "cgal";
  EXPECT_EQ(index->counts_nodes(), counts_nodes);
  EXPECT_TRUE(index->counts_distances());
  EXPECT_GT(index->memory_bytes(), 0u);
  std::vector<Neighbor> got;
  QueryStats stats;
  index->knn(Vec3f(0.5f, 0.5f, 0.5f), 50, INFINITY, got, stats);
  EXPECT_EQ(stats.queries, 1u);
  if (counts_nodes) {
    EXPECT_GT(stats.nodes_visited, 0u);
    EXPECT_LT(stats.nodes_visited, 2000u);
  } else {
    EXPECT_EQ(stats.nodes_visited, 0u);
  }
  EXPECT_GE(stats.distances, 50u);
  EXPECT_LT(stats.distances, 2000u);  // a tree prunes
  const uint64_t knn_distances = stats.distances;
  index->radius(Vec3f(0.5f, 0.5f, 0.5f), 0.001f, got, stats);
  EXPECT_EQ(stats.queries, 2u);
  EXPECT_GT(stats.distances, knn_distances);
  EXPECT_LT(stats.distances, knn_distances + 2000u);
}

// One build, queried from several threads at once: the same answers and the
// same counts as one thread asking everything (k-nearest, with and without a
// radius limit, and radius queries).
void expect_concurrent_like_serial(const std::string& spec) {
  const std::vector<Vec3f> points = uniform_points(20000, 5);
  const std::vector<Vec3f> queries = uniform_points(400, 6);
  std::unique_ptr<PointIndex> index = make_index(spec);
  index->build(points.data(), points.size());
  auto ask = [&](size_t i, std::vector<Neighbor>& out, QueryStats& stats) {
    if (i % 3 == 2)
      index->radius(queries[i], 0.002f, out, stats);
    else
      index->knn(queries[i], 20 + i % 100, i % 3 ? 0.01f : INFINITY, out, stats);
  };
  std::vector<std::vector<Neighbor>> serial(queries.size()), parallel(queries.size());
  QueryStats serial_stats;
  for (size_t i = 0; i < queries.size(); ++i) ask(i, serial[i], serial_stats);
  const int threads = 4;
  std::vector<QueryStats> stats(threads);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (size_t i = size_t(t); i < queries.size(); i += threads) ask(i, parallel[i], stats[t]);
    });
  for (std::thread& th : pool) th.join();
  QueryStats total;
  for (const QueryStats& s : stats) total += s;
  EXPECT_EQ(total.queries, serial_stats.queries) << spec;
  EXPECT_EQ(total.distances, serial_stats.distances) << spec;
  for (size_t i = 0; i < queries.size(); ++i)
    ASSERT_EQ(sorted_ids(parallel[i]), sorted_ids(serial[i])) << spec << " query " << i;
}

TEST_P(LibraryIndexesExact, ConcurrentQueriesAnswerLikeSerialOnes) {
  expect_concurrent_like_serial(GetParam());
}

// The forest is random per build, but one build answers deterministically.
TEST(LibraryIndexes, FlannKdtreeConcurrentQueriesAnswerLikeSerialOnes) {
  expect_concurrent_like_serial("flann-kdtree:checks=128");
}

INSTANTIATE_TEST_SUITE_P(LibraryIndexes, LibraryIndexesExact,
                         ::testing::Values("nanoflann", "nanoflann:leaf=1", "nanoflann:leaf=40",
                                           "flann-single", "flann-single:leaf=1", "ann",
                                           "ann:tree=bd,bucket=8", "cgal", "cgal:bucket=1"),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (char& ch : s)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return s;
                         });

TEST(LibraryIndexes, SpecsShowEveryParameter) {
  EXPECT_EQ(make_index("nanoflann")->spec(), "nanoflann:leaf=10");
  EXPECT_EQ(make_index("nanoflann:leaf=20")->spec(), "nanoflann:leaf=20");
  EXPECT_EQ(make_index("nanoflann")->name(), "nanoflann");
  EXPECT_EQ(make_index("flann-single")->spec(), "flann-single:leaf=10");
  EXPECT_EQ(make_index("flann-single:leaf=3")->spec(), "flann-single:leaf=3");
  EXPECT_EQ(make_index("flann-single")->name(), "flann-single");
  EXPECT_EQ(make_index("flann-kdtree")->spec(), "flann-kdtree:trees=4,checks=32");
  EXPECT_EQ(make_index("flann-kdtree:checks=256,trees=8")->spec(),
            "flann-kdtree:trees=8,checks=256");
  EXPECT_EQ(make_index("flann-kdtree")->name(), "flann-kdtree");
  EXPECT_FALSE(make_index("flann-kdtree")->exact());
  EXPECT_TRUE(make_index("flann-kdtree")->counts_distances());
  EXPECT_FALSE(make_index("flann-kdtree")->counts_nodes());
}

TEST(LibraryIndexes, ChecksAreAQueryParameter) {
  std::unique_ptr<PointIndex> index = make_index("flann-kdtree:trees=2,checks=64");
  set_query_params(*index, "flann-kdtree:checks=512");
  EXPECT_EQ(index->spec(), "flann-kdtree:trees=2,checks=512");
  set_query_params(*index, "flann-kdtree");  // back to the default, not the last setting
  EXPECT_EQ(index->spec(), "flann-kdtree:trees=2,checks=32");
  // trees is fixed at build time.
  EXPECT_THROW(set_query_params(*index, "flann-kdtree:trees=4"), UsageError);
  EXPECT_THROW(set_query_params(*index, "flann-kdtree:checks=0"), UsageError);
  // The exact back ends take no query parameter.
  std::unique_ptr<PointIndex> nano = make_index("nanoflann");
  EXPECT_THROW(set_query_params(*nano, "nanoflann:checks=4"), UsageError);
  set_query_params(*nano, "nanoflann");
}

TEST(LibraryIndexes, BadParametersNameTheKey) {
  const std::pair<const char*, const char*> bad[] = {
      {"nanoflann:leaf=0", "leaf"},
      {"nanoflann:leaf=-1", "leaf"},
      {"nanoflann:leaf=2.5", "leaf"},
      {"nanoflann:leaf=", "leaf"},
      {"nanoflann:trees=4", "trees"},
      {"flann-single:leaf=0", "leaf"},
      {"flann-single:leaf=-5", "leaf"},
      {"flann-single:leaf=ten", "leaf"},
      {"flann-single:leaf=99999999999", "leaf"},
      {"flann-single:checks=8", "checks"},
      {"flann-kdtree:trees=0", "trees"},
      {"flann-kdtree:trees=-2", "trees"},
      {"flann-kdtree:trees=1.5", "trees"},
      {"flann-kdtree:checks=0", "checks"},
      {"flann-kdtree:checks=-1", "checks"},
      {"flann-kdtree:checks=2.5e0", "checks"},  // 1e3 reads as 1000, as every integer
      {"flann-kdtree:checks=99999999999", "checks"},
      {"flann-kdtree:leaf=4", "leaf"},
      {"ann:tree=quad", "tree"},
      {"ann:split=median", "split"},
      {"ann:split=fair", "split"},
      {"ann:split=sl_fair", "split"},
      {"ann:shrink=all", "shrink"},
      {"ann:bucket=0", "bucket"},
      {"ann:eps=-1", "eps"},
      {"ann:eps=nan", "eps"},
      {"ann:leaf=4", "leaf"},
      {"cgal:split=kd", "split"},
      {"cgal:split=median_of_max_spread", "split"},
      {"cgal:split=fair", "split"},
      {"cgal:split=median_of_rectangle", "split"},
      {"cgal:split=sliding_fair", "split"},
      {"cgal:split=midpoint_of_max_spread", "split"},
      {"cgal:split=midpoint_of_rectangle", "split"},
      {"cgal:bucket=0", "bucket"},
      {"cgal:eps=-0.5", "eps"},
      {"cgal:eps=inf", "eps"},
      {"cgal:tree=kd", "tree"},
  };
  for (const auto& [spec, key] : bad) {
    try {
      make_index(spec);
      ADD_FAILURE() << spec << ": accepted";
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << spec << ": " << e.what();
    }
  }
}

// One index rebuilt over each input in turn, the empty one included.
TEST(LibraryIndexes, EmptyAndTinyInputs) {
  for (const char* spec :
       {"nanoflann", "flann-single", "flann-kdtree", "ann", "ann:tree=bd", "cgal"}) {
    std::unique_ptr<PointIndex> index = make_index(spec);
    for (size_t n : {size_t(5), size_t(0), size_t(1), size_t(2)}) {
      const std::vector<Vec3f> points = uniform_points(n, 11);
      index->build(points.data(), points.size());
      EXPECT_EQ(index->memory_bytes() > 0, n > 0) << spec << " n " << n;
      std::vector<Neighbor> got = {{7, 1.0f}};
      QueryStats stats;
      index->knn(Vec3f(0.5f, 0.5f, 0.5f), 0, INFINITY, got, stats);
      EXPECT_TRUE(got.empty()) << spec << " n " << n;
      // k beyond n: every point, even from the approximate forest (it searches
      // until k are found, so it examines them all).
      index->knn(Vec3f(0.5f, 0.5f, 0.5f), n + 3, INFINITY, got, stats);
      EXPECT_EQ(got.size(), n) << spec << " n " << n;
      index->radius(Vec3f(0.5f, 0.5f, 0.5f), 10.0f, got, stats);
      EXPECT_EQ(got.size(), n) << spec << " n " << n;
      EXPECT_EQ(stats.queries, 3u);
    }
  }
}

TEST(LibraryIndexes, RadiusIncludesPointsExactlyOnIt) {
  // Squared distances 1, 4, 9 exactly: r2max = 4 keeps the point at 4.
  const std::vector<Vec3f> points = {{1, 0, 0}, {0, 2, 0}, {0, 0, 3}};
  for (const char* spec :
       {"nanoflann", "flann-single", "flann-kdtree", "ann", "ann:tree=bd", "cgal"}) {
    std::unique_ptr<PointIndex> index = make_index(spec);
    index->build(points.data(), points.size());
    std::vector<Neighbor> got;
    QueryStats stats;
    index->radius(Vec3f(0, 0, 0), 4.0f, got, stats);
    EXPECT_EQ(sorted_ids(got), (std::vector<uint32_t>{0, 1})) << spec;
    index->knn(Vec3f(0, 0, 0), 3, 4.0f, got, stats);
    EXPECT_EQ(sorted_ids(got), (std::vector<uint32_t>{0, 1})) << spec;
  }
}

// The fraction of the true k nearest (by brute) that the index found, by id,
// averaged over the queries.
double recall(const PointIndex& index, const std::vector<std::vector<uint32_t>>& truth,
              const std::vector<Vec3f>& queries, size_t k,
              std::vector<std::vector<uint32_t>>* found = nullptr) {
  std::vector<Neighbor> got;
  QueryStats stats;
  double sum = 0;
  if (found) found->clear();
  for (size_t i = 0; i < queries.size(); ++i) {
    index.knn(queries[i], k, INFINITY, got, stats);
    const std::vector<uint32_t> ids = sorted_ids(got);
    std::vector<uint32_t> common;
    std::set_intersection(ids.begin(), ids.end(), truth[i].begin(), truth[i].end(),
                          std::back_inserter(common));
    sum += double(common.size()) / double(truth[i].size());
    if (found) found->push_back(ids);
  }
  EXPECT_EQ(stats.queries, queries.size());
  EXPECT_GT(stats.distances, 0u);
  return sum / double(queries.size());
}

// The true k nearest by brute, each as sorted ids.
std::vector<std::vector<uint32_t>> true_neighbours(const std::vector<Vec3f>& points,
                                                   const std::vector<Vec3f>& queries, size_t k) {
  std::unique_ptr<PointIndex> brute = make_index("brute");
  brute->build(points.data(), points.size());
  std::vector<std::vector<uint32_t>> truth;
  std::vector<Neighbor> got;
  QueryStats stats;
  for (const Vec3f& q : queries) {
    brute->knn(q, k, INFINITY, got, stats);
    truth.push_back(sorted_ids(got));
  }
  return truth;
}

double recall_at(PointIndex& index, long checks, const std::vector<std::vector<uint32_t>>& truth,
                 const std::vector<Vec3f>& queries, size_t k,
                 std::vector<std::vector<uint32_t>>* found = nullptr) {
  set_query_params(index, "flann-kdtree:checks=" + std::to_string(checks));
  const double r = recall(index, truth, queries, k, found);
  std::printf("%s k=%zu recall=%.4f\n", index.spec().c_str(), k, r);
  return r;
}

// One build serves every setting. More checks examine a superset of the
// points (FLANN's best-bin-first order does not depend on checks), so recall
// cannot fall; checks below k stop at k points, exactly like checks = k. The
// >= 0.99 settings are the ones documented in indexes/flann_kdtree.cpp.
TEST(LibraryIndexes, FlannKdtreeRecallRisesWithChecks) {
  const std::vector<Vec3f> points = uniform_points(50000, 17);
  const std::vector<Vec3f> queries = uniform_points(200, 18);
  std::unique_ptr<PointIndex> index = make_index("flann-kdtree");  // trees=4
  index->build(points.data(), points.size());
  for (size_t k : {size_t(50), size_t(500)}) {
    const std::vector<std::vector<uint32_t>> truth = true_neighbours(points, queries, k);
    std::vector<std::vector<uint32_t>> at_k, other;
    const double r_k = recall_at(*index, long(k), truth, queries, k, &at_k);
    // The same build answers the same way twice.
    recall(*index, truth, queries, k, &other);
    EXPECT_EQ(other, at_k) << "k " << k;
    for (long c : {1L, 16L, long(k) - 1}) {
      set_query_params(*index, "flann-kdtree:checks=" + std::to_string(c));
      recall(*index, truth, queries, k, &other);
      EXPECT_EQ(other, at_k) << "k " << k << " checks " << c << " differs from checks = k";
    }
    if (k == 50) {
      const double r64 = recall_at(*index, 64, truth, queries, k);
      const double r256 = recall_at(*index, 256, truth, queries, k);
      const double r512 = recall_at(*index, 512, truth, queries, k);
      const double r1024 = recall_at(*index, 1024, truth, queries, k);
      EXPECT_GT(r64, r_k);  // r_k is also checks = 16's
      EXPECT_GT(r256, r64);
      EXPECT_GE(r512, r256);
      EXPECT_GE(r1024, r512);
      EXPECT_GE(r512, 0.99);  // the documented setting for k = 50
    } else {
      const double r1024 = recall_at(*index, 1024, truth, queries, k);
      const double r2048 = recall_at(*index, 2048, truth, queries, k);
      EXPECT_GT(r1024, r_k);
      EXPECT_GT(r2048, r1024);
      // More checks never lose neighbours on one build. (With 4 trees the
      // search ends by itself near 0.987 however large the budget, see
      // flann_kdtree.cpp; not asserted: it is FLANN's flaw, not a contract.)
      EXPECT_GE(recall_at(*index, 1000000, truth, queries, k), r2048);
    }
  }
  // k = 500 reaches 0.99 with 8 trees (the documented setting).
  std::unique_ptr<PointIndex> eight = make_index("flann-kdtree:trees=8");
  eight->build(points.data(), points.size());
  const std::vector<std::vector<uint32_t>> truth = true_neighbours(points, queries, 500);
  EXPECT_GE(recall_at(*eight, 2048, truth, queries, 500), 0.99);
}

TEST(LibraryIndexes, FlannKdtreeRadiusLimitFilters) {
  const std::vector<Vec3f> points = uniform_points(20000, 19);
  std::unique_ptr<PointIndex> index = make_index("flann-kdtree:checks=4096");
  index->build(points.data(), points.size());
  std::vector<Neighbor> all, cut;
  QueryStats stats;
  const Vec3f q(0.4f, 0.6f, 0.5f);
  index->knn(q, 200, INFINITY, all, stats);
  index->knn(q, 200, 0.002f, cut, stats);
  EXPECT_EQ(all.size(), 200u);
  ASSERT_FALSE(cut.empty());
  EXPECT_LT(cut.size(), all.size());
  for (const Neighbor& n : cut) EXPECT_LE(n.dist2, 0.002f);
  // Those within the radius are the first of the unlimited answer.
  std::vector<Neighbor> within;
  for (const Neighbor& n : all)
    if (n.dist2 <= 0.002f) within.push_back(n);
  EXPECT_EQ(sorted_ids(cut), sorted_ids(within));
}

}  // namespace
}  // namespace pmlab
