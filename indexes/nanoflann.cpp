// nanoflann's KDTreeSingleIndexAdaptor (Debian 1.4.3) over the caller's points,
// used as its users get it: the stock KNNResultSet (an insertion sort) and
// radiusSearch. The tree references the points through an adaptor and never
// copies or reorders them, so ids are input rows; order() is the order of its
// leaves' index array (vAcc), in which a caller may store the points for
// locality (the sweep's locality = tree).
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "base/error.h"
#include "indexes/index.h"

namespace pmlab {

namespace {

// Point-to-query distances computed by this thread; read before and after a
// query, so concurrent queries on other threads do not disturb the count.
thread_local uint64_t t_distances = 0;

// The caller's array as nanoflann's dataset, without a copy.
struct PointsAdaptor {
  const Vec3f* points;
  size_t n;

  size_t kdtree_get_point_count() const { return n; }
  float kdtree_get_pt(size_t idx, size_t dim) const { return points[idx][int(dim)]; }
  // False: let nanoflann compute the bounding box itself.
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

// nanoflann's L2_Simple_Adaptor plus a count. evalMetric is the full squared
// distance of one point (called once per point of every leaf the search
// enters): that is what is counted. accum_dist is one coordinate's term
// against a splitting plane or the root box (the incremental lower bound of
// a subtree), bookkeeping per node rather than a point distance: not counted.
struct CountingL2 {
  using ElementType = float;
  using DistanceType = float;

  const PointsAdaptor& data_source;

  explicit CountingL2(const PointsAdaptor& source) : data_source(source) {}

  DistanceType evalMetric(const float* a, uint32_t b_idx, size_t size) const {
    ++t_distances;
    DistanceType result = 0;
    for (size_t i = 0; i < size; ++i) {
      const DistanceType diff = a[i] - data_source.kdtree_get_pt(b_idx, i);
      result += diff * diff;
    }
    return result;
  }

  template <typename U, typename V>
  DistanceType accum_dist(const U a, const V b, size_t) const {
    return (a - b) * (a - b);
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<CountingL2, PointsAdaptor, 3, uint32_t>;

// The adaptor and the tree that holds a reference to it, allocated together
// so the reference stays valid whatever happens to the owning index object.
struct Built {
  PointsAdaptor adaptor;
  Tree tree;  // the constructor builds the index (nanoflann 1.4.3)

  Built(const Vec3f* points, size_t n, size_t leaf)
      : adaptor{points, n}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(leaf)) {}
};

class NanoflannIndex final : public PointIndex {
 public:
  explicit NanoflannIndex(long leaf) : leaf_(leaf) {}

  void build(const Vec3f* points, size_t n) override {
    built_.reset();
    n_ = n;
    memory_ = 0;
    if (n == 0) return;  // queries answer nothing; nanoflann would throw on an empty bbox
    built_ = std::make_unique<Built>(points, n, size_t(leaf_));
    memory_ = built_->tree.usedMemory(built_->tree);  // node pool + index array
  }

  // k nearest with the stock result set, then drop those beyond r2max: exact,
  // since the nearest within r are the first of the k nearest. nanoflann 1.4.3
  // has no k-nearest result set with a radius, so r2max does not prune here.
  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    const size_t kk = std::min(k, n_);  // a capacity of 0 would read dists[-1]
    if (kk == 0) return;
    thread_local std::vector<uint32_t> ids;
    thread_local std::vector<float> dists;
    ids.resize(kk);
    dists.resize(kk);
    const float query[3] = {q.x, q.y, q.z};
    const uint64_t before = t_distances;
    const size_t found = built_->tree.knnSearch(query, kk, ids.data(), dists.data());
    stats.distances += t_distances - before;
    out.reserve(found);
    for (size_t i = 0; i < found; ++i)
      if (dists[i] <= r2max) out.push_back({ids[i], dists[i]});
  }

  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    if (n_ == 0) return;
    thread_local std::vector<std::pair<uint32_t, float>> matches;
    const float query[3] = {q.x, q.y, q.z};
    // RadiusResultSet keeps dist < radius; the next float up makes that
    // dist <= r2max, as the interface asks (squared radius for L2).
    const float radius = std::nextafter(r2max, INFINITY);
    nanoflann::SearchParams params;
    params.sorted = false;
    const uint64_t before = t_distances;
    built_->tree.radiusSearch(query, radius, matches, params);
    stats.distances += t_distances - before;
    out.reserve(matches.size());
    for (const auto& [id, d2] : matches) out.push_back({id, d2});
  }

  std::vector<uint32_t> order() const override {
    if (!built_) return {};
    return {built_->tree.vAcc.begin(), built_->tree.vAcc.end()};
  }
  size_t memory_bytes() const override { return memory_; }
  // Nodes are entered inside nanoflann's searchLevel, with no hook to count them.
  bool counts_nodes() const override { return false; }
  std::string name() const override { return "nanoflann"; }
  // Debian's 1.4.3 package still says 0x142 in NANOFLANN_VERSION (upstream
  // bumped it after the release): the header's own figure is reported.
  std::string library() const override {
    return "nanoflann " + std::to_string(NANOFLANN_VERSION >> 8) + "." +
           std::to_string((NANOFLANN_VERSION >> 4) & 0xf) + "." +
           std::to_string(NANOFLANN_VERSION & 0xf);
  }
  std::string spec() const override { return "nanoflann:leaf=" + std::to_string(leaf_); }

 private:
  long leaf_;
  size_t n_ = 0;
  size_t memory_ = 0;
  std::unique_ptr<Built> built_;
};

}  // namespace

std::unique_ptr<PointIndex> make_nanoflann(SpecReader& params) {
  const long leaf = params.integer("leaf", 10, "points per leaf at most");
  if (leaf < 1)
    throw UsageError("nanoflann: leaf = " + std::to_string(leaf) + ": must be at least 1");
  return std::make_unique<NanoflannIndex>(leaf);
}

}  // namespace pmlab
