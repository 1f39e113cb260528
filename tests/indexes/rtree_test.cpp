// The Boost.Geometry R-tree back end: its parameters (a fixed set of node
// sizes, three algorithms, two ways to build), its memory (counted by the
// allocator it is given), its version string, and concurrent queries.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <string>
#include <vector>

#include "base/error.h"
#include "index_checks.h"
#include "indexes/registry.h"

namespace pmlab {
namespace {

using test::expect_exact;
using test::uniform_points;

std::string usage_error(const std::string& spec) {
  try {
    make_index(spec);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(RtreeIndex, RefusesUnknownNodeSizesListingTheKnownOnes) {
  const std::string e = usage_error("rtree:node=12");
  EXPECT_NE(e.find("node = 12"), std::string::npos) << e;
  EXPECT_NE(e.find("8, 16, 32, 64"), std::string::npos) << e;
  EXPECT_NE(usage_error("rtree:algo=greene").find("rstar, quadratic or linear"), std::string::npos);
  EXPECT_NE(usage_error("rtree:build=bulk").find("pack or insert"), std::string::npos);
  EXPECT_EQ(usage_error("rtree:node=64,algo=linear,build=insert"), "");
}

TEST(RtreeIndex, ReportsBoostsVersionAndHidesItsCounts) {
  auto index = make_index("rtree");
  EXPECT_EQ(index->library(), "Boost.Geometry 1.74");  // Debian 12's libboost-dev
  EXPECT_FALSE(index->counts_nodes());
  EXPECT_FALSE(index->counts_distances());
  EXPECT_EQ(index->spec(), "rtree:algo=rstar,build=pack,node=16");
}

TEST(RtreeIndex, MemoryIsWhatTheNodesTake) {
  const std::vector<Vec3f> small = uniform_points(1000, 1), large = uniform_points(20000, 2);
  auto index = make_index("rtree");
  EXPECT_EQ(index->memory_bytes(), 0u);
  index->build(small.data(), small.size());
  const size_t a = index->memory_bytes();
  index->build(large.data(), large.size());
  const size_t b = index->memory_bytes();
  // Every value (a 12-byte point and a 4-byte id) lives in a leaf node, and
  // nodes are not full: more than the values, less than a few times them.
  EXPECT_GE(a, small.size() * 16);
  EXPECT_LT(a, small.size() * 16 * 4);
  EXPECT_GT(b, a * 10);  // it grows with n (and the first tree was freed)
  EXPECT_LT(b, a * 30);
  // Queries allocate nothing through the tree.
  std::vector<Neighbor> out;
  QueryStats stats;
  index->knn({0.5f, 0.5f, 0.5f}, 100, 0.01f, out, stats);
  EXPECT_EQ(index->memory_bytes(), b);
}

TEST(RtreeIndex, PackedAndInsertedTreesAnswerAlike) {
  const std::vector<Vec3f> p = uniform_points(3000, 3), q = uniform_points(50, 4);
  auto packed = make_index("rtree:algo=quadratic");
  auto inserted = make_index("rtree:algo=quadratic,build=insert");
  packed->build(p.data(), p.size());
  inserted->build(p.data(), p.size());
  std::vector<Neighbor> a, b;
  QueryStats stats;
  for (const Vec3f& v : q) {
    packed->knn(v, 30, 0.02f, a, stats);
    inserted->knn(v, 30, 0.02f, b, stats);
    expect_exact(a, b, p, v, "k 30");
  }
  // Different trees: the leaves' order differs (both permutations of the input).
  EXPECT_NE(packed->order(), inserted->order());
}

TEST(RtreeIndex, ConcurrentQueriesMatchSerial) {
  const std::vector<Vec3f> points = uniform_points(20000, 5), queries = uniform_points(2000, 6);
  auto index = make_index("rtree");
  index->build(points.data(), points.size());
  std::vector<std::vector<Neighbor>> parallel(queries.size());
  std::vector<QueryStats> pstats(queries.size());
  tbb::parallel_for(size_t(0), queries.size(), [&](size_t i) {
    index->knn(queries[i], 50, i % 2 ? INFINITY : 0.005f, parallel[i], pstats[i]);
  });
  std::vector<Neighbor> serial;
  QueryStats stats;
  for (size_t i = 0; i < queries.size(); ++i) {
    index->knn(queries[i], 50, i % 2 ? INFINITY : 0.005f, serial, stats);
    expect_exact(parallel[i], serial, points, queries[i], "query " + std::to_string(i));
    if (testing::Test::HasFatalFailure()) return;
  }
}

}  // namespace
}  // namespace pmlab
