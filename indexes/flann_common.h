// What the two FLANN back ends (flann_single.cpp, flann_kdtree.cpp) share: a
// counting distance functor, the view of the caller's points FLANN reads,
// and one k-NN and one radius search call.
#pragma once

#include <flann/config.h>
#include <flann/util/matrix.h>
#include <flann/util/params.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/error.h"
#include "indexes/index.h"

namespace pmlab::flann_common {

// FLANN reads the points as rows of 3 floats, sizeof(Vec3f) bytes apart.
static_assert(sizeof(Vec3f) == 3 * sizeof(float) && offsetof(Vec3f, y) == sizeof(float) &&
                  offsetof(Vec3f, z) == 2 * sizeof(float),
              "Vec3f must be three packed floats");

// Point-to-query distances computed by this thread; read before and after a
// query, so concurrent queries on other threads do not disturb the count.
inline thread_local uint64_t t_distances = 0;

// FLANN's L2_Simple plus a count. operator() is the full squared distance of
// one point (once per point of every leaf the search enters; a point reached
// again through another tree of a forest is skipped before it): counted.
// accum_dist is one coordinate's term against a splitting plane, the bound of
// a branch: not a point distance, not counted.
struct CountingL2 {
  typedef bool is_kdtree_distance;
  typedef float ElementType;
  typedef float ResultType;

  template <typename Iterator1, typename Iterator2>
  ResultType operator()(Iterator1 a, Iterator2 b, size_t size, ResultType = -1) const {
    ++t_distances;
    ResultType result = 0;
    for (size_t i = 0; i < size; ++i) {
      const ResultType diff = a[i] - b[i];
      result += diff * diff;
    }
    return result;
  }

  template <typename U, typename V>
  ResultType accum_dist(const U& a, const V& b, int) const {
    return (a - b) * (a - b);
  }
};

// The caller's points as FLANN's matrix. FLANN never writes through it: the
// const_cast is only its API. It indexes at most 2^31-1 points.
inline flann::Matrix<float> points_matrix(const Vec3f* points, size_t n, const char* backend) {
  if (n > size_t(INT_MAX))
    throw InputError(std::string(backend) + ": FLANN indexes at most 2^31-1 points");
  return flann::Matrix<float>(const_cast<float*>(&points[0].x), n, 3, sizeof(Vec3f));
}

// An int parameter in [1, INT_MAX] (FLANN takes int).
inline int positive_int(SpecReader& params, const char* backend, const std::string& key,
                        long fallback, const std::string& doc) {
  const long v = params.integer(key, fallback, doc);
  if (v < 1 || v > INT_MAX)
    throw UsageError(std::string(backend) + ": " + key + " = " + std::to_string(v) +
                     ": must be between 1 and " + std::to_string(INT_MAX));
  return int(v);
}

// The k (<= the index's size, >= 1) nearest by knnSearch, into `out`.
template <class Index>
void knn_search(const Index& index, const Vec3f& q, size_t k, const flann::SearchParams& params,
                std::vector<Neighbor>& out, QueryStats& stats) {
  thread_local std::vector<size_t> ids;
  thread_local std::vector<float> dists;
  ids.resize(k);
  dists.resize(k);
  float query[3] = {q.x, q.y, q.z};
  flann::Matrix<float> queries(query, 1, 3);
  flann::Matrix<size_t> id_matrix(ids.data(), 1, k);
  flann::Matrix<float> dist_matrix(dists.data(), 1, k);
  const uint64_t before = t_distances;
  const int found = index.knnSearch(queries, id_matrix, dist_matrix, k, params);
  stats.distances += t_distances - before;
  const size_t m = std::min(size_t(std::max(found, 0)), k);
  out.clear();
  for (size_t i = 0; i < m; ++i) out.push_back({uint32_t(ids[i]), dists[i]});
}

// Every point with dist2 <= r2max (params.max_neighbors < 0), or the
// max_neighbors nearest of them, by radiusSearch, into `out`.
template <class Index>
void radius_search(const Index& index, const Vec3f& q, float r2max,
                   const flann::SearchParams& params, std::vector<Neighbor>& out,
                   QueryStats& stats) {
  thread_local std::vector<std::vector<size_t>> ids(1);
  thread_local std::vector<std::vector<float>> dists(1);
  float query[3] = {q.x, q.y, q.z};
  flann::Matrix<float> queries(query, 1, 3);
  // FLANN's radius result sets keep dist < radius (squared, for L2); the next
  // float up turns that into dist <= r2max, as the interface asks.
  const float radius = std::nextafter(r2max, INFINITY);
  const uint64_t before = t_distances;
  index.radiusSearch(queries, ids, dists, radius, params);
  stats.distances += t_distances - before;
  out.clear();
  for (size_t i = 0; i < ids[0].size(); ++i) out.push_back({uint32_t(ids[0][i]), dists[0][i]});
}

}  // namespace pmlab::flann_common
