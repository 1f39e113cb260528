// FLANN 1.9.2's KDTreeSingleIndex: one kd-tree, searched exactly (the index
// ignores `checks`; eps = 0). Built with reorder = true, FLANN's default and
// what its users get: FLANN copies the points into leaf order for locality,
// and that copy is counted in memory_bytes(). The copy is private to FLANN,
// so order() stays empty; ids are input rows all the same.
#include <flann/algorithms/kdtree_single_index.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "indexes/flann_common.h"

namespace pmlab {

namespace {

using namespace flann_common;

using Tree = flann::KDTreeSingleIndex<CountingL2>;

class FlannSingleIndex final : public PointIndex {
 public:
  explicit FlannSingleIndex(int leaf) : leaf_(leaf) {}

  void build(const Vec3f* points, size_t n) override {
    tree_.reset();
    n_ = n;
    memory_ = 0;
    if (n == 0) return;  // queries answer nothing; FLANN would read points[0]
    flann::Matrix<float> data = points_matrix(points, n, "flann-single");
    tree_ = std::make_unique<Tree>(data, flann::KDTreeSingleIndexParams(leaf_, true));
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
    flann::SearchParams params(flann::FLANN_CHECKS_UNLIMITED, 0, false);
    if (std::isinf(r2max) && r2max > 0) return knn_search(*tree_, q, kk, params, out, stats);
    params.max_neighbors = int(kk);
    radius_search(*tree_, q, r2max, params, out, stats);
  }

  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    if (n_ == 0) return;
    const flann::SearchParams params(flann::FLANN_CHECKS_UNLIMITED, 0, false);  // all within
    radius_search(*tree_, q, r2max, params, out, stats);
  }

  size_t memory_bytes() const override { return memory_; }
  // Nodes are entered inside FLANN's searchLevel, with no hook to count them.
  bool counts_nodes() const override { return false; }
  std::string name() const override { return "flann-single"; }
  std::string library() const override { return "FLANN " FLANN_VERSION_; }
  std::string spec() const override { return "flann-single:leaf=" + std::to_string(leaf_); }

 private:
  int leaf_;
  size_t n_ = 0;
  size_t memory_ = 0;
  std::unique_ptr<Tree> tree_;
};

}  // namespace

std::unique_ptr<PointIndex> make_flann_single(SpecReader& params) {
  const int leaf = positive_int(params, "flann-single", "leaf", 10, "points per leaf at most");
  return std::make_unique<FlannSingleIndex>(leaf);
}

}  // namespace pmlab
