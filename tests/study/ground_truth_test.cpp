// The ground truth and its disk cache (study/ground_truth.h): equal to a
// brute force computed here, ties by id, a prefix for smaller k, a second
// call hits, a tampered or foreign file is detected and recomputed.
#include "study/ground_truth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>

#include "base/error.h"
#include "base/points_csv.h"
#include "indexes/registry.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace pmlab {
namespace {

using Answers = std::vector<std::vector<Neighbor>>;
constexpr float kInf = std::numeric_limits<float>::infinity();

// Integer coordinates: exact, tied distances; duplicates tie at 0.
std::vector<Vec3f> grid_points() {
  std::vector<Vec3f> p;
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 5; ++x) p.push_back(Vec3f(float(x), float(y), float(z)));
  p.push_back(p[7]);
  p.push_back(p[30]);
  return p;
}

Answers brute_force(const std::vector<Vec3f>& points, const std::vector<Vec3f>& queries, size_t k,
                    float r2max) {
  Answers answers;
  for (const Vec3f& q : queries) {
    std::vector<Neighbor> all;
    for (size_t i = 0; i < points.size(); ++i) {
      const float d2 = length_squared(points[i] - q);
      if (d2 <= r2max) all.push_back({uint32_t(i), d2});
    }
    std::sort(all.begin(), all.end(), [](const Neighbor& a, const Neighbor& b) {
      return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.id < b.id);
    });
    if (all.size() > k) all.resize(k);
    answers.push_back(all);
  }
  return answers;
}

void expect_equal(const Answers& a, const Answers& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t q = 0; q < a.size(); ++q) {
    ASSERT_EQ(a[q].size(), b[q].size()) << q;
    for (size_t i = 0; i < a[q].size(); ++i) {
      EXPECT_EQ(a[q][i].id, b[q][i].id) << q << " " << i;
      EXPECT_EQ(a[q][i].dist2, b[q][i].dist2) << q << " " << i;
    }
  }
}

TruthRequest request(const std::vector<Vec3f>& points, const std::vector<Vec3f>& queries, size_t k,
                     float r2max) {
  TruthRequest r;
  r.maps = {{points.data(), points.size()}};
  r.queries = &queries;
  r.k = k;
  r.r2max = r2max;
  return r;
}

TEST(GroundTruth, EqualsBruteForceWithTiesByIdAndRadiusCaps) {
  const std::vector<Vec3f> points = grid_points();
  const std::vector<Vec3f> queries = {{0, 0, 0}, {1.5f, 1.5f, 1.5f}, {2, 1, 0}, {-2, -1, 0.5f}};
  for (size_t k : {1, 5, 13, 200})
    for (float r2 : {kInf, 2.0f, 0.0f})
      expect_equal(compute_ground_truth(request(points, queries, k, r2)),
                   brute_force(points, queries, k, r2));
  // The brute back end finds the same distances (its ties may pick other ids).
  std::unique_ptr<PointIndex> brute = make_index("brute");
  brute->build(points.data(), points.size());
  const Answers truth = compute_ground_truth(request(points, queries, 7, kInf));
  for (size_t q = 0; q < queries.size(); ++q) {
    std::vector<Neighbor> out;
    QueryStats stats;
    brute->knn(queries[q], 7, kInf, out, stats);
    std::vector<float> a, b;
    for (const Neighbor& n : out) a.push_back(n.dist2);
    for (const Neighbor& n : truth[q]) b.push_back(n.dist2);
    std::sort(a.begin(), a.end());
    EXPECT_EQ(a, b);
  }
}

TEST(GroundTruth, ManyMapsEachQueryInItsOwn) {
  const std::vector<Vec3f> a = random_points(300, 1), b = random_points(200, 2);
  const std::vector<Vec3f> queries = random_points(40, 3);
  TruthRequest r = request(a, queries, 10, kInf);
  r.maps.push_back({b.data(), b.size()});
  for (size_t q = 0; q < queries.size(); ++q) r.map_of.push_back(uint32_t(q % 2));
  const Answers truth = compute_ground_truth(r);
  const Answers in_a = brute_force(a, queries, 10, kInf), in_b = brute_force(b, queries, 10, kInf);
  for (size_t q = 0; q < queries.size(); ++q) expect_equal({truth[q]}, {(q % 2 ? in_b : in_a)[q]});
}

TEST(GroundTruth, CacheHitsServesPrefixesAndRecomputesWhatDoesNotMatch) {
  const std::string dir = test::fresh_dir("ground_truth_cache");
  const std::vector<Vec3f> points = random_points(2000, 5);
  const std::vector<Vec3f> queries = random_points(50, 6);
  const Answers exact20 = brute_force(points, queries, 20, 0.05f);

  GroundTruth t = ground_truth(request(points, queries, 20, 0.05f), dir);
  EXPECT_EQ(t.status, CacheStatus::miss);
  ASSERT_TRUE(fs::is_regular_file(t.path)) << t.path;
  expect_equal(t.answers, exact20);
  const std::string path = t.path;

  t = ground_truth(request(points, queries, 20, 0.05f), dir);
  EXPECT_EQ(t.status, CacheStatus::hit);
  expect_equal(t.answers, exact20);
  // A smaller k is the prefix of the same file.
  t = ground_truth(request(points, queries, 4, 0.05f), dir);
  EXPECT_EQ(t.status, CacheStatus::hit);
  EXPECT_EQ(t.path, path);
  EXPECT_EQ(t.cached_k, 20u);
  expect_equal(t.answers, brute_force(points, queries, 4, 0.05f));
  // A larger k recomputes and replaces the entry.
  t = ground_truth(request(points, queries, 30, 0.05f), dir);
  EXPECT_EQ(t.status, CacheStatus::miss);
  EXPECT_EQ(t.path, path);
  expect_equal(t.answers, brute_force(points, queries, 30, 0.05f));
  EXPECT_EQ(ground_truth(request(points, queries, 30, 0.05f), dir).status, CacheStatus::hit);

  // Other points, queries or radius: other files.
  std::vector<Vec3f> moved = points;
  moved[1234].x += 1e-3f;
  EXPECT_NE(ground_truth(request(moved, queries, 20, 0.05f), dir).path, path);
  EXPECT_NE(ground_truth(request(points, queries, 20, 0.06f), dir).path, path);
  EXPECT_NE(ground_truth(request(points, moved, 20, 0.05f), dir).path, path);

  // A tampered payload byte: detected (stale) and recomputed, then stored again.
  std::string bytes = test::read_file(path);
  bytes[bytes.size() - 3] ^= 0x40;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  t = ground_truth(request(points, queries, 30, 0.05f), dir);
  EXPECT_EQ(t.status, CacheStatus::stale);
  expect_equal(t.answers, brute_force(points, queries, 30, 0.05f));
  EXPECT_EQ(ground_truth(request(points, queries, 30, 0.05f), dir).status, CacheStatus::hit);
  // Truncated, and another entry's file copied over it: stale too.
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  EXPECT_EQ(ground_truth(request(points, queries, 30, 0.05f), dir).status, CacheStatus::stale);
  const GroundTruth other = ground_truth(request(points, queries, 20, 0.06f), dir);
  fs::copy_file(other.path, path, fs::copy_options::overwrite_existing);
  EXPECT_EQ(ground_truth(request(points, queries, 30, 0.05f), dir).status, CacheStatus::stale);

  // Off: computed, nothing stored.
  t = ground_truth(request(points, queries, 20, 0.05f), "");
  EXPECT_EQ(t.status, CacheStatus::off);
  EXPECT_TRUE(t.path.empty());
  expect_equal(t.answers, exact20);
}

TEST(GroundTruth, ADirectoryWhereTheEntryGoesIsAnInputError) {
  const std::string dir = test::fresh_dir("ground_truth_dir");
  const std::vector<Vec3f> points = random_points(100, 1), queries = random_points(5, 2);
  const std::string path = ground_truth(request(points, queries, 3, kInf), dir).path;
  fs::remove(path);
  fs::create_directory(path);
  EXPECT_THROW(ground_truth(request(points, queries, 3, kInf), dir), InputError);
}

}  // namespace
}  // namespace pmlab
