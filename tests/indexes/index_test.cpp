// Every exact back end against the brute-force oracle on the hard cases:
// the same multiset of squared distances (ids may differ only among equal
// distances), for k-nearest and radius queries.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/simd_level.h"
#include "index_checks.h"
#include "indexes/build_indexes.h"
#include "indexes/registry.h"

namespace pmlab {
namespace {

using test::expect_exact;
using test::uniform_points;

// Every registered exact back end at its defaults (brute is the oracle), so
// a new back end is covered by registering it, plus the record layouts and
// leaf sizes worth covering, and the example plugin (a back end that needs
// parameters, a plugin's path, is not made by name).
const std::string kPlugin = std::string("plugin:path=") + PMLAB_PLUGIN_EXAMPLE;
const std::string kVariants[] = {"bucketkd:leaf=8",
                                 "bucketkd:leaf=24",
                                 "bucketkd:leaf=64",
                                 "jensen:record=28",
                                 "jensen:record=40",
                                 "jensen:record=soa",
                                 "nanoflann:leaf=1",
                                 "rtree:algo=linear",
                                 "rtree:algo=quadratic,node=64",
                                 "rtree:node=8",
                                 "rtree:algo=rstar,build=insert,node=8",
                                 "rtree:algo=linear,build=insert,node=32",
                                 "grid:cell=1",
                                 "grid:cell=3",     // coarse: about 320 points a cell
                                 "grid:cell=0.01",  // far more cells than the cap: the cap decides
                                 "grid:kexp=1",
                                 "ann:tree=bd,shrink=centroid",
                                 "ann:tree=bd,split=std,shrink=none,bucket=4",
                                 "ann:split=std,bucket=8",
                                 "ann:tree=bd,shrink=centroid,split=std",
                                 "cgal:bucket=1",
                                 "cgal:bucket=3",
                                 kPlugin,
                                 kPlugin + ",axis=y,partial=0"};

std::vector<std::string> exact_specs() {
  std::vector<std::string> specs;
  for (const IndexBackend& b : index_backends())
    if (b.name != "brute" && !b.needs_params && make_index(b.name)->exact())
      specs.push_back(b.name);
  specs.insert(specs.end(), std::begin(kVariants), std::end(kVariants));
  // Every SIMD level this CPU has (the default is the widest): the kernels
  // must give the same answers.
  for (SimdLevel level : cpu_simd_levels())
    specs.push_back(std::string("bucketkd:simd=") + simd_level_name(level));
  return specs;
}

struct Case {
  std::string name;
  std::vector<Vec3f> points;
  std::vector<Vec3f> queries;
};

std::vector<Case> cases() {
  std::vector<Case> c;
  const std::vector<Vec3f> q = uniform_points(40, 99, {-0.2f, -0.2f, -0.2f}, 1.4f);
  c.push_back({"uniform", uniform_points(3000, 1), q});
  {
    std::mt19937 rng(2);
    std::normal_distribution<float> g(0, 0.01f);
    std::vector<Vec3f> p;
    for (const Vec3f& centre : uniform_points(8, 3))
      for (int i = 0; i < 300; ++i) p.push_back(centre + Vec3f(g(rng), g(rng), g(rng)));
    c.push_back({"clustered", p, q});
  }
  c.push_back({"identical", std::vector<Vec3f>(500, Vec3f(0.5f, 0.25f, 0.125f)), q});
  {
    std::vector<Vec3f> p;
    for (const Vec3f& v : uniform_points(50, 4))
      for (int i = 0; i < 20; ++i) p.push_back(v);
    c.push_back({"duplicates", p, q});
  }
  {
    std::vector<Vec3f> p = uniform_points(2000, 5);
    for (Vec3f& v : p) v.y = 0.5f;
    c.push_back({"coplanar", p, q});
  }
  {
    std::vector<Vec3f> p = uniform_points(2000, 6);
    for (Vec3f& v : p) v.y = v.z = 0.5f;
    c.push_back({"collinear", p, q});
  }
  {
    // A grid: many exactly equal distances.
    std::vector<Vec3f> p;
    for (int x = 0; x < 12; ++x)
      for (int y = 0; y < 12; ++y)
        for (int z = 0; z < 12; ++z) p.push_back(Vec3f(float(x), float(y), float(z)) * 0.1f);
    c.push_back({"grid", p, uniform_points(20, 7, {0, 0, 0}, 1.1f)});
  }
  for (float offset : {1e5f, 1e6f}) {
    Vec3f o(offset, -offset, offset);
    std::vector<Vec3f> p = uniform_points(2000, 8, o, 100);
    c.push_back(
        {"offset" + std::to_string(int(std::log10(offset))), p, uniform_points(30, 9, o, 100)});
  }
  c.push_back({"scaled1e-6", uniform_points(2000, 10, {0, 0, 0}, 1e-6f),
               uniform_points(30, 11, {0, 0, 0}, 1e-6f)});
  {
    // Queries far outside the cloud and exactly on points.
    std::vector<Vec3f> p = uniform_points(1500, 12);
    std::vector<Vec3f> on(p.begin(), p.begin() + 20);
    on.push_back({1e4f, -1e4f, 3e4f});
    on.push_back({-50, 0.5f, 0.5f});
    c.push_back({"far_and_on", p, on});
  }
  for (size_t n : {0, 1, 2, 3, 7}) c.push_back({"n" + std::to_string(n), uniform_points(n, 13), q});
  return c;
}

class ExactIndex : public ::testing::TestWithParam<std::string> {};

TEST_P(ExactIndex, MatchesBruteOnHardCases) {
  for (const Case& c : cases()) {
    std::unique_ptr<PointIndex> index = make_index(GetParam());
    std::unique_ptr<PointIndex> brute = make_index("brute");
    ASSERT_TRUE(index->exact());
    index->build(c.points.data(), c.points.size());
    brute->build(c.points.data(), c.points.size());
    const size_t n = c.points.size();
    std::vector<Neighbor> got, want;
    QueryStats stats, brute_stats;
    for (size_t qi = 0; qi < c.queries.size(); ++qi) {
      const Vec3f& q = c.queries[qi];
      for (size_t k : {size_t(1), size_t(10), n, n + 5, size_t(200)}) {
        for (float r2 : {INFINITY, 0.01f, 0.0f}) {
          const std::string where = c.name + " query " + std::to_string(qi) + " k " +
                                    std::to_string(k) + " r2 " + std::to_string(r2);
          // Radii in the scaled case are scaled too, so that they cut.
          const float r2max = c.name == "scaled1e-6" && std::isfinite(r2) ? r2 * 1e-12f : r2;
          index->knn(q, k, r2max, got, stats);
          brute->knn(q, k, r2max, want, brute_stats);
          expect_exact(got, want, c.points, q, where);
          if (testing::Test::HasFatalFailure()) return;
        }
      }
      const float r2 = c.name == "scaled1e-6" ? 1e-14f : 0.02f;
      index->radius(q, r2, got, stats);
      brute->radius(q, r2, want, brute_stats);
      expect_exact(got, want, c.points, q, c.name + " radius " + std::to_string(qi));
      if (testing::Test::HasFatalFailure()) return;
    }
  }
}

TEST_P(ExactIndex, SmallerRadiusThanEveryDistanceFindsNothing) {
  std::vector<Vec3f> p = uniform_points(1000, 21);
  std::unique_ptr<PointIndex> index = make_index(GetParam());
  index->build(p.data(), p.size());
  std::vector<Neighbor> got;
  QueryStats stats;
  index->knn(Vec3f(5, 5, 5), 10, 1.0f, got, stats);  // nearest is > 4^2 * 3 away
  EXPECT_TRUE(got.empty());
  index->radius(Vec3f(5, 5, 5), 1.0f, got, stats);
  EXPECT_TRUE(got.empty());
}

TEST_P(ExactIndex, ReportsItsNameSpecAndStatistics) {
  std::unique_ptr<PointIndex> index = make_index(GetParam());
  const std::string spec = GetParam();
  EXPECT_EQ(spec.substr(0, spec.find(':')), index->name());
  EXPECT_EQ(index->spec().substr(0, index->name().size()), index->name());
  // The full spec names every parameter and builds the same back end.
  EXPECT_EQ(make_index(index->spec())->spec(), index->spec());
  std::vector<Vec3f> p = uniform_points(5000, 22);
  index->build(p.data(), p.size());
  EXPECT_GT(index->memory_bytes(), 0u);
  std::vector<Neighbor> got;
  QueryStats stats;
  index->knn(Vec3f(0.5f, 0.5f, 0.5f), 50, INFINITY, got, stats);
  EXPECT_EQ(stats.queries, 1u);
  if (index->counts_distances()) {
    EXPECT_GE(stats.distances, 50u);
    EXPECT_LT(stats.distances, 5000u);  // a tree prunes
  }
  if (index->counts_nodes()) {
    EXPECT_GT(stats.nodes_visited, 0u);
  }
  const std::vector<uint32_t> order = index->order();
  // The sweep's locality = tree stores points in this order: these have one.
  if (index->name() == "jensen" || index->name() == "nanoflann") {
    EXPECT_EQ(order.size(), p.size());
  }
  if (!order.empty()) {
    std::vector<uint32_t> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    for (uint32_t i = 0; i < sorted.size(); ++i) ASSERT_EQ(sorted[i], i);
  }
}

TEST_P(ExactIndex, ParallelBuildsAnswerLikeSerialOnes) {
  // 30 maps of different sizes, built together and one by one.
  std::vector<std::vector<Vec3f>> maps;
  for (uint32_t m = 0; m < 30; ++m) maps.push_back(uniform_points(100 + 97 * m, 100 + m));
  std::vector<std::unique_ptr<PointIndex>> together, alone;
  std::vector<IndexBuild> builds;
  for (const auto& pts : maps) {
    together.push_back(make_index(GetParam()));
    builds.push_back({together.back().get(), pts.data(), pts.size()});
    alone.push_back(make_index(GetParam()));
    alone.back()->build(pts.data(), pts.size());
  }
  build_indexes(builds);
  std::vector<Neighbor> a, b;
  QueryStats stats;
  for (size_t m = 0; m < maps.size(); ++m) {
    together[m]->knn(Vec3f(0.5f, 0.5f, 0.5f), 20, INFINITY, a, stats);
    alone[m]->knn(Vec3f(0.5f, 0.5f, 0.5f), 20, INFINITY, b, stats);
    expect_exact(a, b, maps[m], Vec3f(0.5f, 0.5f, 0.5f), "map " + std::to_string(m));
  }
  build_indexes({});  // nothing to do
}

INSTANTIATE_TEST_SUITE_P(Backends, ExactIndex, ::testing::ValuesIn(exact_specs()),
                         [](const auto& info) {
                           std::string s = info.param;
                           // Not the build directory's path.
                           if (s.rfind(kPlugin, 0) == 0)
                             s = "plugin_example" + s.substr(kPlugin.size());
                           for (char& ch : s)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return s;
                         });

TEST(IndexRegistry, RejectsUnknownNamesAndKeysListingWhatExists) {
  try {
    make_index("kdtree");
    ADD_FAILURE();
  } catch (const UsageError& e) {
    for (const IndexBackend& b : index_backends())
      EXPECT_NE(std::string(e.what()).find(b.name), std::string::npos) << e.what();
  }
  try {
    make_index("brute:leaf=3");
    ADD_FAILURE();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("leaf"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_index(""), UsageError);
  EXPECT_THROW(make_index("brute:=1"), UsageError);
}

// Every back end describes what it takes (knn --list): each parameter has a
// doc, and the described defaults, given explicitly, make the same index.
TEST(IndexRegistry, DescriptionsRoundTripThroughTheirDefaults) {
  for (const IndexBackend& b : index_backends()) {
    if (b.needs_params) continue;
    const BackendDescription d = describe_backend(b.name);
    EXPECT_EQ(d.name, b.name);
    EXPECT_FALSE(d.library.empty()) << b.name;
    std::string spec = b.name, query = b.name;
    for (const SpecParam& p : d.build) {
      EXPECT_FALSE(p.doc.empty()) << b.name << ": " << p.key;
      spec += (spec == b.name ? ":" : ",") + p.key + "=" + p.fallback;
    }
    for (const SpecParam& p : d.query) {
      EXPECT_FALSE(p.doc.empty()) << b.name << ": " << p.key;
      query += (query == b.name ? ":" : ",") + p.key + "=" + p.fallback;
    }
    std::unique_ptr<PointIndex> index = make_index(spec);
    EXPECT_EQ(index->spec(), make_index(b.name)->spec()) << spec;
    set_query_params(*index, query);
    EXPECT_EQ(index->spec(), make_index(b.name)->spec()) << query;
  }
  EXPECT_NE(index_libraries().find("FLANN"), std::string::npos) << index_libraries();
}

}  // namespace
}  // namespace pmlab
