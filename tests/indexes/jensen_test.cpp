// Jensen's left-balanced kd-tree: its structure (a complete heap, the
// left-balanced split property), exactness against a brute-force loop for
// every record layout (and the structure-of-arrays one), and why photonmap.cc's
// `half_stored_photons` rule is not exact.
#include "indexes/jensen.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "base/error.h"
#include "index_checks.h"
#include "indexes/registry.h"

namespace pmlab {
namespace {

using test::expect_exact;
using test::uniform_points;

constexpr float kInf = std::numeric_limits<float>::infinity();

// Sorted squared distances of the min(k, n) nearest within r2max, by brute force.
std::vector<float> brute_knn(const std::vector<Vec3f>& p, const Vec3f& q, size_t k, float r2max) {
  std::vector<float> d;
  for (const Vec3f& v : p)
    if (length_squared(v - q) <= r2max) d.push_back(length_squared(v - q));
  std::sort(d.begin(), d.end());
  d.resize(std::min(k, d.size()));
  return d;
}

template <class Record>
class JensenTreeTest : public ::testing::Test {};
using Records = ::testing::Types<Photon16, Photon28, Photon40, PositionsSoA>;
TYPED_TEST_SUITE(JensenTreeTest, Records);

TEST(JensenRecords, Sizes) {
  EXPECT_EQ(sizeof(Photon16), 16u);
  EXPECT_EQ(sizeof(Photon28), 28u);
  EXPECT_EQ(sizeof(Photon40), 40u);
}

// photonmap.cc's median index gives the left subtree of the complete tree.
TEST(JensenRecords, LeftSizeIsTheCompleteTreesLeftSubtree) {
  for (uint32_t m = 1; m <= 2000; ++m) {
    uint32_t count = 0;  // slots < m under slot 1 (0-based heap)
    for (uint32_t first = 1, width = 1; first < m; first = 2 * first + 1, width *= 2)
      count += std::min(width, m - first);
    EXPECT_EQ(jensen_detail::left_size(m), count) << "m = " << m;
  }
}

// Every slot holds one input point, and every node splits its subtrees:
// left <= split value <= right on its axis.
TYPED_TEST(JensenTreeTest, CompleteAndLeftBalanced) {
  for (size_t n : {0, 1, 2, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 100, 1000, 4097}) {
    std::vector<Vec3f> p = uniform_points(n, uint32_t(n));
    for (size_t i = 0; i < n / 3; ++i) p[i].x = 0.5f;  // equal split values too
    JensenTree<TypeParam> tree;
    tree.build(p.data(), n);
    ASSERT_EQ(tree.size(), n);
    std::vector<bool> seen(n);
    for (size_t s = 0; s < n; ++s) {
      uint32_t row = tree.order()[s];
      ASSERT_LT(row, n);
      EXPECT_FALSE(seen[row]) << "row " << row << " stored twice";
      seen[row] = true;
      EXPECT_EQ(tree.position(s), p[row]);
    }
    for (size_t s = 0; 2 * s + 1 < n; ++s) {
      int a = tree.axis(s);
      ASSERT_TRUE(a >= 0 && a < 3);
      float split = tree.coord(s, a);
      // Walk each subtree of s through its slots, level by level.
      for (size_t child : {2 * s + 1, 2 * s + 2})
        for (size_t first = child, width = 1; first < n; first = 2 * first + 1, width *= 2)
          for (size_t t = first; t < std::min(first + width, n); ++t) {
            float v = tree.coord(t, a);
            if (child == 2 * s + 1)
              EXPECT_LE(v, split) << "n " << n << " slot " << s << " left " << t;
            else
              EXPECT_GE(v, split) << "n " << n << " slot " << s << " right " << t;
          }
    }
  }
}

// Every size 0..40 exhaustively, then larger random ones; every k from 0 to
// past n, no radius limit, a tiny one and a middling one.
TYPED_TEST(JensenTreeTest, ExactAgainstBruteForce) {
  std::vector<size_t> sizes;
  for (size_t n = 0; n <= 40; ++n) sizes.push_back(n);
  std::mt19937 rng(7);
  for (int i = 0; i < 6; ++i) sizes.push_back(41 + rng() % 3000);
  for (size_t n : sizes) {
    std::vector<Vec3f> p = uniform_points(n, uint32_t(100 + n));
    JensenTree<TypeParam> tree;
    tree.build(p.data(), n);
    std::vector<size_t> ks = {0, 1, 2, n / 2, n, n + 3};
    if (n > 100) ks = {1, 10, 100};
    std::vector<Neighbor> out;
    QueryStats stats;
    for (const Vec3f& q : uniform_points(n > 100 ? 10 : 4, uint32_t(n))) {
      for (float r2max : {kInf, 1e-9f, 0.05f}) {
        for (size_t k : ks) {
          tree.knn(q, k, r2max, out, stats);
          for (Neighbor& nb : out) nb.id = tree.order()[nb.id];
          expect_exact(out, brute_knn(p, q, k, r2max), p, q, "");
        }
        tree.radius(q, r2max, out, stats);
        for (Neighbor& nb : out) nb.id = tree.order()[nb.id];
        expect_exact(out, brute_knn(p, q, n, r2max), p, q, "");
      }
      if (this->HasFailure()) return;
    }
  }
}

// Extent 0 on every axis, heavy duplication, flat and thin sets, a far offset.
TYPED_TEST(JensenTreeTest, DegenerateSetsStayExact) {
  struct Set {
    std::vector<Vec3f> points;
    Vec3f origin;  // of the queries, in a unit cube scaled by `scale`
    float scale;
  };
  std::vector<Set> sets;
  sets.push_back({std::vector<Vec3f>(777, Vec3f(0.25f, 0.5f, 0.75f)), {}, 1});
  std::vector<Vec3f> dup;
  for (const Vec3f& v : uniform_points(30, 1))
    for (int i = 0; i < 25; ++i) dup.push_back(v);
  sets.push_back({dup, {}, 1});
  std::vector<Vec3f> flat = uniform_points(600, 2), line = uniform_points(600, 3),
                     far = uniform_points(600, 4);
  for (Vec3f& v : flat) v.z = 0.5f;
  for (Vec3f& v : line) v.x = v.y = 0.5f;
  const Vec3f offset(1e6f, -1e6f, 1e6f);
  for (Vec3f& v : far) v = offset + v * 100.0f;
  sets.push_back({flat, {}, 1});
  sets.push_back({line, {}, 1});
  sets.push_back({far, offset, 100});
  for (const Set& set : sets) {
    const std::vector<Vec3f>& p = set.points;
    JensenTree<TypeParam> tree;
    tree.build(p.data(), p.size());
    std::vector<Neighbor> out;
    QueryStats stats;
    for (const Vec3f& u : uniform_points(5, 9)) {
      Vec3f q = set.origin + u * set.scale;
      for (size_t k : {1, 50, 10000}) {
        tree.knn(q, k, kInf, out, stats);
        for (Neighbor& nb : out) nb.id = tree.order()[nb.id];
        expect_exact(out, brute_knn(p, q, k, kInf), p, q, "");
      }
    }
  }
}

// photonmap.cc's locate_photons, 1-based, with its `half_stored_photons =
// n/2 - 1` rule for internal nodes, over the same tree.
template <class Record>
void naive_locate(const JensenTree<Record>& tree, const Vec3f& q, size_t index, size_t max_found,
                  std::vector<float>& found) {
  const size_t half_stored_photons = tree.size() / 2 - 1;
  const Vec3f p = tree.position(index - 1);
  auto bound = [&] { return found.size() < max_found ? kInf : found.back(); };
  if (index < half_stored_photons) {
    int a = tree.axis(index - 1);
    float dist1 = q[a] - p[a];
    size_t near = dist1 > 0 ? 2 * index + 1 : 2 * index,
           far = dist1 > 0 ? 2 * index : 2 * index + 1;
    naive_locate(tree, q, near, max_found, found);
    if (dist1 * dist1 < bound()) naive_locate(tree, q, far, max_found, found);
  }
  float d2 = length_squared(p - q);
  if (d2 < bound()) {
    found.insert(std::upper_bound(found.begin(), found.end(), d2), d2);
    if (found.size() > max_found) found.pop_back();
  }
}

TEST(JensenNaiveRule, MissesTheLastPhotons) {
  // n = 7: half_stored_photons = 2, so only the root counts as internal and
  // slots 4..7 (1-based) are never visited.
  std::vector<Vec3f> p = uniform_points(7, 5);
  JensenTree<Photon28> tree;
  tree.build(p.data(), p.size());
  const Vec3f q(0.5f, 0.5f, 0.5f);
  std::vector<float> naive;
  naive_locate(tree, q, 1, p.size(), naive);
  EXPECT_EQ(naive.size(), 3u);
  EXPECT_EQ(brute_knn(p, q, 7, kInf).size(), 7u);
  std::vector<Neighbor> out;
  QueryStats stats;
  tree.knn(q, 7, kInf, out, stats);
  EXPECT_EQ(out.size(), 7u);

  // At a realistic size the naive nearest neighbour is wrong for queries at
  // the points stored in the last slots, which the exact search finds at 0.
  std::vector<Vec3f> big = uniform_points(5000, 6);
  JensenTree<Photon28> big_tree;
  big_tree.build(big.data(), big.size());
  for (size_t slot : {big.size() - 1, big.size() - 2}) {
    const Vec3f at = big_tree.position(slot);
    std::vector<float> nearest;
    naive_locate(big_tree, at, 1, 1, nearest);
    EXPECT_GT(nearest.at(0), 0.0f) << "slot " << slot;
    big_tree.knn(at, 1, kInf, out, stats);
    EXPECT_EQ(out.at(0).dist2, 0.0f);
  }
}

// A photon map fills the payload by slot, from its own rows, through order().
TEST(JensenPayload, FilledBySlot) {
  std::vector<Vec3f> p = uniform_points(3000, 8);
  std::vector<Rgb> power(p.size());
  for (size_t i = 0; i < p.size(); ++i) power[i] = Rgb(float(i), 0.5f * float(i), 1.0f);
  const Vec3f dir = normalize(Vec3f(1, -2, 0.5f));
  JensenTree<Photon40> tree40;
  JensenTree<Photon16> tree16;
  tree40.build(p.data(), p.size());
  tree16.build(p.data(), p.size());
  for (size_t s = 0; s < p.size(); ++s) {
    const int axis = s < p.size() / 2 ? tree40.axis(s) : -1;
    tree40.records()[s].store({p[tree40.order()[s]], power[tree40.order()[s]], dir});
    if (axis >= 0) {
      EXPECT_EQ(tree40.axis(s), axis);  // the payload leaves the axis
    }
    tree16.records()[s].store({p[tree16.order()[s]], power[tree16.order()[s]], dir});
  }
  std::vector<Neighbor> out;
  QueryStats stats;
  const Vec3f q(0.3f, 0.6f, 0.2f);
  tree40.knn(q, 50, kInf, out, stats);
  for (const Neighbor& nb : out) {
    EXPECT_EQ(tree40.records()[nb.id].load_power(), power[tree40.order()[nb.id]]);
    EXPECT_EQ(tree40.records()[nb.id].load_direction(), dir);
  }
  for (Neighbor& nb : out) nb.id = tree40.order()[nb.id];
  expect_exact(out, brute_knn(p, q, 50, kInf), p, q, "40 after store");
  tree16.knn(q, 50, kInf, out, stats);
  for (const Neighbor& nb : out) {
    Rgb want = power[tree16.order()[nb.id]], got = tree16.records()[nb.id].load_power();
    // Ward's rgbe keeps 8 bits of mantissa relative to the largest channel.
    float tol = want.max_component() / 128;
    EXPECT_NEAR(got.r, want.r, tol);
    EXPECT_NEAR(got.g, want.g, tol);
    EXPECT_NEAR(got.b, want.b, tol);
  }
  for (Neighbor& nb : out) nb.id = tree16.order()[nb.id];
  expect_exact(out, brute_knn(p, q, 50, kInf), p, q, "16 after store");
}

TEST(JensenStats, Counted) {
  std::vector<Vec3f> p = uniform_points(2000, 10);
  JensenTree<Photon16> tree;
  tree.build(p.data(), p.size());
  std::vector<Neighbor> out;
  QueryStats stats;
  tree.knn(Vec3f(0.5f, 0.5f, 0.5f), 20, kInf, out, stats);
  tree.radius(Vec3f(0.5f, 0.5f, 0.5f), 0.01f, out, stats);
  EXPECT_EQ(stats.queries, 2u);
  EXPECT_GT(stats.nodes_visited, 20u);
  EXPECT_GE(stats.distances, 20u + out.size());
  EXPECT_LT(stats.distances, 2 * p.size());  // it prunes
}

TEST(JensenIndex, SpecsOrderAndIds) {
  EXPECT_EQ(make_index("jensen")->spec(), "jensen:record=16");
  EXPECT_EQ(make_index("jensen:record=40")->spec(), "jensen:record=40");
  EXPECT_EQ(make_index("jensen:record=28")->name(), "jensen");
  EXPECT_EQ(make_index("jensen:record=soa")->spec(), "jensen:record=soa");
  EXPECT_THROW(make_index("jensen:record=20"), UsageError);
  EXPECT_THROW(make_index("jensen:record=SoA"), UsageError);
  EXPECT_THROW(make_index("jensen:leaf=3"), UsageError);

  std::vector<Vec3f> p = uniform_points(1000, 11);
  std::unique_ptr<PointIndex> index = make_index("jensen:record=28");
  index->build(p.data(), p.size());
  std::vector<uint32_t> order = index->order();
  ASSERT_EQ(order.size(), p.size());
  std::sort(order.begin(), order.end());
  for (size_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], i);
  EXPECT_GE(index->memory_bytes(), p.size() * (28 + 4));
  std::unique_ptr<PointIndex> soa = make_index("jensen:record=soa");
  soa->build(p.data(), p.size());
  EXPECT_GE(soa->memory_bytes(), p.size() * (12 + 4) + p.size() / 2);
  EXPECT_LE(soa->memory_bytes(), p.size() * (12 + 4) + p.size() / 2 + 3 * 64);
  // knn and radius answer with input rows.
  std::vector<Neighbor> out;
  QueryStats stats;
  const Vec3f q(0.1f, 0.9f, 0.4f);
  index->knn(q, 30, kInf, out, stats);
  expect_exact(out, brute_knn(p, q, 30, kInf), p, q, "");
  index->radius(q, 0.02f, out, stats);
  expect_exact(out, brute_knn(p, q, p.size(), 0.02f), p, q, "");
}

}  // namespace
}  // namespace pmlab
