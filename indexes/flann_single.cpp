// FLANN 1.9.2's KDTreeSingleIndex: one kd-tree, searched exactly (the index
// ignores `checks`; eps = 0). Built with reorder = true, FLANN's default and
// what its users get: FLANN copies the points into leaf order for locality,
// and that copy is counted in memory_bytes(). The copy is private to FLANN,
// so order() stays empty; ids are input rows all the same.
#include <flann/algorithms/kdtree_single_index.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "error.h"
#include "index.h"

namespace pmlab {

namespace {

// FLANN reads the points as rows of 3 floats, sizeof(Vec3f) bytes apart.
static_assert(sizeof(Vec3f) == 3 * sizeof(float) && offsetof(Vec3f, y) == sizeof(float) &&
                  offsetof(Vec3f, z) == 2 * sizeof(float),
              "Vec3f must be three packed floats");

// Point-to-query distances computed by this thread; read before and after a
// query, so concurrent queries on other threads do not disturb the count.
thread_local uint64_t t_distances = 0;

// FLANN's L2_Simple plus a count. operator() is the full squared distance of
// one point (once per point of every leaf the search enters): counted.
// accum_dist is one coordinate's term against a splitting plane or the root
// box, the per-node lower bound of a subtree: not a point distance, not counted.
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

using Tree = flann::KDTreeSingleIndex<CountingL2>;

class FlannSingleIndex final : public PointIndex {
 public:
  explicit FlannSingleIndex(long leaf) : leaf_(leaf) {}

  void build(const Vec3f* points, size_t n) override {
    tree_.reset();
    n_ = n;
    memory_ = 0;
    if (n == 0) return;  // queries answer nothing; FLANN would read points[0]
    if (n > size_t(INT_MAX)) throw InputError("flann-single: FLANN indexes at most 2^31-1 points");
    // FLANN never writes through the matrix: the const_cast is only its API.
    flann::Matrix<float> data(const_cast<float*>(&points[0].x), n, 3, sizeof(Vec3f));
    tree_ = std::make_unique<Tree>(data, flann::KDTreeSingleIndexParams(int(leaf_), true));
    tree_->buildIndex();
    // usedMemory(): node pool + index array. FLANN leaves out its reordered
    // copy of the points and its row-pointer array (NNIndex::points_): added.
    memory_ = size_t(unsigned(tree_->usedMemory())) + n * (3 * sizeof(float) + sizeof(float*));
  }

  // With a finite r2max, radiusSearch with max_neighbors = k: FLANN's
  // KNNRadiusResultSet, the k nearest within the radius, which prunes by the
  // radius from the start (exact). Without one, plain knnSearch.
  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    const size_t kk = std::min(k, n_);  // a capacity of 0 would index [-1]
    if (kk == 0) return;
    thread_local std::vector<size_t> ids;
    thread_local std::vector<float> dists;
    ids.resize(kk);
    dists.resize(kk);
    float query[3] = {q.x, q.y, q.z};
    flann::Matrix<float> queries(query, 1, 3);
    flann::Matrix<size_t> id_matrix(ids.data(), 1, kk);
    flann::Matrix<float> dist_matrix(dists.data(), 1, kk);
    flann::SearchParams params(flann::FLANN_CHECKS_UNLIMITED, 0, false);
    const uint64_t before = t_distances;
    int found;
    if (std::isinf(r2max) && r2max > 0) {
      found = tree_->knnSearch(queries, id_matrix, dist_matrix, kk, params);
    } else {
      params.max_neighbors = int(kk);
      found = tree_->radiusSearch(queries, id_matrix, dist_matrix, strict_radius(r2max), params);
    }
    stats.distances += t_distances - before;
    const size_t m = std::min(size_t(std::max(found, 0)), kk);
    out.reserve(m);
    for (size_t i = 0; i < m; ++i) out.push_back({uint32_t(ids[i]), dists[i]});
  }

  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    if (n_ == 0) return;
    thread_local std::vector<std::vector<size_t>> ids(1);
    thread_local std::vector<std::vector<float>> dists(1);
    float query[3] = {q.x, q.y, q.z};
    flann::Matrix<float> queries(query, 1, 3);
    flann::SearchParams params(flann::FLANN_CHECKS_UNLIMITED, 0, false);  // max_neighbors -1: all
    const uint64_t before = t_distances;
    tree_->radiusSearch(queries, ids, dists, strict_radius(r2max), params);
    stats.distances += t_distances - before;
    out.reserve(ids[0].size());
    for (size_t i = 0; i < ids[0].size(); ++i) out.push_back({uint32_t(ids[0][i]), dists[0][i]});
  }

  size_t memory_bytes() const override { return memory_; }
  // Nodes are entered inside FLANN's searchLevel, with no hook to count them.
  bool counts_nodes() const override { return false; }
  std::string name() const override { return "flann-single"; }
  std::string spec() const override { return "flann-single:leaf=" + std::to_string(leaf_); }

 private:
  // FLANN's radius result sets keep dist < radius (squared, for L2); the next
  // float up turns that into dist <= r2max, as the interface asks.
  static float strict_radius(float r2max) { return std::nextafter(r2max, INFINITY); }

  long leaf_;
  size_t n_ = 0;
  size_t memory_ = 0;
  std::unique_ptr<Tree> tree_;
};

}  // namespace

std::unique_ptr<PointIndex> make_flann_single(SpecReader& params) {
  const long leaf = params.integer("leaf", 10);
  if (leaf < 1 || leaf > INT_MAX)
    throw UsageError("flann-single: leaf = " + std::to_string(leaf) + ": must be between 1 and " +
                     std::to_string(INT_MAX));
  return std::make_unique<FlannSingleIndex>(leaf);
}

}  // namespace pmlab
