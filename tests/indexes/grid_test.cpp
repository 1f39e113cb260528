// The grid back end beyond the conformance suite: its cell size as
// documented (uniform and planar clouds), the cap on its cell count, exact
// memory, and the ring search's stopping rule on inputs made to break it: a
// query far outside the box, two far clusters, every point in one cell.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <string>
#include <vector>

#include "base/error.h"
#include "index_checks.h"
#include "indexes/registry.h"

namespace pmlab {
namespace {

using test::expect_exact;
using test::uniform_points;

std::unique_ptr<PointIndex> built(const std::string& spec, const std::vector<Vec3f>& p) {
  std::unique_ptr<PointIndex> index = make_index(spec);
  index->build(p.data(), p.size());
  return index;
}

// The grid's cell count: an unbounded radius query enters every cell.
uint64_t cells(const PointIndex& index) {
  std::vector<Neighbor> out;
  QueryStats stats;
  index.radius({0, 0, 0}, INFINITY, out, stats);
  return stats.nodes_visited;
}

// Every k, radius cap and query against the oracle; returns the distances
// computed by the grid, summed.
uint64_t expect_matches_brute(const PointIndex& grid, const std::vector<Vec3f>& p,
                              const std::vector<Vec3f>& queries, const std::vector<size_t>& ks,
                              const std::vector<float>& r2s) {
  auto brute = built("brute", p);
  std::vector<Neighbor> got, want;
  QueryStats stats, brute_stats;
  for (size_t qi = 0; qi < queries.size(); ++qi)
    for (size_t k : ks)
      for (float r2 : r2s) {
        grid.knn(queries[qi], k, r2, got, stats);
        brute->knn(queries[qi], k, r2, want, brute_stats);
        expect_exact(got, want, p, queries[qi],
                     "query " + std::to_string(qi) + " k " + std::to_string(k) + " r2 " +
                         std::to_string(r2));
        if (testing::Test::HasFatalFailure()) return stats.distances;
      }
  return stats.distances;
}

TEST(GridIndex, CellEdgeIsTheRadiusHoldingKexpPoints) {
  // 1e5 uniform points in the unit cube: (4/3) pi r^3 1e5 = 50 gives
  // r = 0.04924, so ceil(1 / r) = 21 cells an axis.
  const std::vector<Vec3f> cube = uniform_points(100000, 1);
  EXPECT_EQ(cells(*built("grid:cell=1", cube)), 21u * 21 * 21);
  // cell = 2: edges twice as long, ceil(1 / 0.0985) = 11 an axis.
  EXPECT_EQ(cells(*built("grid:cell=2", cube)), 11u * 11 * 11);
  // A plane (y = 0.5): the box counts one cell thick, so h^3 = C h with
  // C = 3 * 50 / (4 pi 1e4): h = 0.03455, 29 x 1 x 29 cells.
  std::vector<Vec3f> plane = uniform_points(10000, 2);
  for (Vec3f& v : plane) v.y = 0.5f;
  EXPECT_EQ(cells(*built("grid:cell=1", plane)), 29u * 29);
}

TEST(GridIndex, CellCountIsCappedAndMemoryExact) {
  const size_t n = 2000;
  std::vector<Vec3f> p = uniform_points(n, 3);
  for (const std::string spec : {"grid", "grid:cell=0.001", "grid:kexp=0.0001"}) {
    auto grid = built(spec, p);
    const uint64_t c = cells(*grid);
    EXPECT_LE(c, 8 * n + 64) << spec;
    EXPECT_EQ(grid->memory_bytes(), n * 16 + (c + 1) * 4) << spec;  // slots + offsets
  }
  // A degenerate extent: a needle of points 1e18 long with a clump at one end.
  std::vector<Vec3f> needle(n, Vec3f(0, 0, 0));
  for (size_t i = 0; i < n; ++i) needle[i].x = i % 2 ? float(i) * 5e14f : float(i) * 1e-6f;
  auto grid = built("grid", needle);
  EXPECT_LE(cells(*grid), 8 * n + 64);
  expect_matches_brute(*grid, needle, {{0, 0, 0}, {1e17f, 1, 0}, {3e17f, -5, 2}}, {1, 10, n},
                       {INFINITY, 1.0f, 1e34f});
}

TEST(GridIndex, QueriesFarOutsideTheBoxAreExactAndPruned) {
  const std::vector<Vec3f> p = uniform_points(20000, 4);
  auto grid = built("grid", p);
  const std::vector<Vec3f> far = {{1e4f, 0.5f, 0.5f}, {-1e4f, 0.2f, 0.9f}, {0.5f, 0.5f, 3e4f},
                                  {-50, -50, -50},    {1e4f, -1e4f, 1e4f}, {0.5f, 1.5f, 0.5f}};
  const uint64_t distances =
      expect_matches_brute(*grid, p, far, {1, 10, 100}, {INFINITY, 1e8f + 5e4f});
  // 6 queries x 3 k x 2 caps = 36 searches; cells are skipped on their box
  // distance, so each computes far fewer than the 20000 distances.
  EXPECT_LT(distances, 36u * 20000 / 10);
}

TEST(GridIndex, TwoFarClustersStopAtTheNearOne) {
  // 1000 points in each of two unit cubes 1000 apart: a few cells each, the
  // rest of the grid empty.
  std::vector<Vec3f> p = uniform_points(1000, 5);
  const std::vector<Vec3f> b = uniform_points(1000, 6, {1000, 1000, 1000});
  p.insert(p.end(), b.begin(), b.end());
  auto grid = built("grid", p);
  std::vector<Neighbor> out;
  QueryStats stats;
  grid->knn({0.5f, 0.5f, 0.5f}, 10, INFINITY, out, stats);
  EXPECT_LE(stats.distances, 1000u);  // the far cluster's cell never scanned
  expect_matches_brute(
      *grid, p, {{0.5f, 0.5f, 0.5f}, {1000.5f, 1000.5f, 1000.5f}, {500, 500, 500}, {0, 1000, 0}},
      {1, 10, 999, 1000, 1001, 1500, 2000}, {INFINITY, 3e6f, 1.0f});
}

TEST(GridIndex, AllPointsInOneCell) {
  // kexp above n: the ball holds more than the cloud, so one cell.
  const std::vector<Vec3f> p = uniform_points(500, 7);
  auto grid = built("grid:kexp=1e6", p);
  EXPECT_EQ(cells(*grid), 1u);
  std::vector<Neighbor> out;
  QueryStats stats;
  grid->knn({0.5f, 0.5f, 0.5f}, 10, INFINITY, out, stats);
  EXPECT_EQ(stats.nodes_visited, 1u);
  EXPECT_EQ(stats.distances, 500u);
  expect_matches_brute(*grid, p, uniform_points(20, 8, {-1, -1, -1}, 3), {1, 10, 500, 600},
                       {INFINITY, 0.05f});
  // Every point in one place, and a single point.
  const std::vector<Vec3f> same(300, Vec3f(1, 2, 3)), one(1, Vec3f(-1, 0, 4));
  EXPECT_EQ(cells(*built("grid", same)), 1u);
  expect_matches_brute(*built("grid", same), same, {{1, 2, 3}, {0, 0, 0}}, {1, 300, 301},
                       {INFINITY, 0.0f, 1.0f});
  expect_matches_brute(*built("grid", one), one, {{-1, 0, 4}, {5, 5, 5}}, {1, 2}, {INFINITY, 0.0f});
}

TEST(GridIndex, BuildsAndAnswersDeterministically) {
  const std::vector<Vec3f> p = uniform_points(5000, 9), q = uniform_points(100, 10);
  auto a = built("grid", p), b = built("grid", p);
  EXPECT_EQ(a->order(), b->order());
  std::vector<Neighbor> x, y;
  QueryStats sx, sy;
  for (const Vec3f& v : q) {
    a->knn(v, 20, INFINITY, x, sx);
    b->knn(v, 20, INFINITY, y, sy);
    ASSERT_EQ(x.size(), y.size());
    for (size_t i = 0; i < x.size(); ++i) ASSERT_EQ(x[i].id, y[i].id);
  }
  EXPECT_EQ(sx.distances, sy.distances);
  EXPECT_EQ(sx.nodes_visited, sy.nodes_visited);
}

TEST(GridIndex, ConcurrentQueriesMatchSerial) {
  const std::vector<Vec3f> points = uniform_points(20000, 11), queries = uniform_points(2000, 12);
  auto grid = built("grid", points);
  std::vector<std::vector<Neighbor>> parallel(queries.size());
  std::vector<QueryStats> pstats(queries.size());
  tbb::parallel_for(size_t(0), queries.size(),
                    [&](size_t i) { grid->knn(queries[i], 50, INFINITY, parallel[i], pstats[i]); });
  std::vector<Neighbor> serial;
  QueryStats stats;
  for (size_t i = 0; i < queries.size(); ++i) {
    grid->knn(queries[i], 50, INFINITY, serial, stats);
    expect_exact(parallel[i], serial, points, queries[i], "query " + std::to_string(i));
    if (testing::Test::HasFatalFailure()) return;
  }
}

TEST(GridIndex, RefusesBadParameters) {
  for (const char* spec : {"grid:cell=0", "grid:cell=-1", "grid:kexp=0", "grid:cell=inf"})
    EXPECT_THROW(make_index(spec), UsageError) << spec;
  EXPECT_EQ(make_index("grid:cell=0.1")->spec(), "grid:cell=0.1,kexp=50");
  EXPECT_EQ(make_index("grid")->spec(), "grid:cell=0.7,kexp=50");
}

}  // namespace
}  // namespace pmlab
