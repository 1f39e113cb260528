// FLANN 1.9.2's randomized kd-trees (KDTreeIndex, Silpa-Anan & Hartley):
// `trees` trees with random split dimensions among the highest-variance ones,
// searched best-bin-first across all trees until `checks` points have been
// examined. Approximate: exact() is false and the figure to report is recall.
//
// The one exception to determinism in pmlab: every build shuffles the points
// with std::random_device (and picks split dimensions with std::rand(), whose
// process-wide sequence it also advances), so two builds of the same points
// answer differently (measured: 200 of 200 queries, 50,000 points, k = 50,
// checks = 64). One build answers the same query the same way every time and
// on every thread.
//
// `checks` below k changes nothing (verified, ids equal, in
// tests/library_indexes_test.cpp): every leaf holds one point and, until k
// are held, every point examined enters the result set, so the result is full
// exactly when k points have been examined; FLANN stops when checks are used
// up *and* the result is full, hence any checks <= k stops at k points. More
// checks examine a superset (the best-bin-first order does not depend on
// checks), so on one build recall never falls as checks rise.
//
// With 4 trees recall stops short of 1 however large checks is: the search ends
// by itself (heap empty) after ~300 distances at k = 50 and ~1,200 at k = 500.
// A branch's bound adds one plane term per split on the way down, and two
// splits on the same axis overestimate the distance to the cell, so FLANN
// prunes cells that hold true neighbours. Its source knowingly does not correct
// for this ("unlikely to happen"); with only 3 axes it is common. (In a scratch
// copy of the header, the max of the plane terms instead of their sum, a true
// lower bound, gives recall 1.000 at k = 50 and 500 with 4 trees.)
//
// Recall (fraction of the true k nearest found, by id), 50,000 uniform points
// in the unit cube, 200 queries in it, mean of 5 builds (min in brackets):
//   trees  checks    k = 50            k = 500
//     4     <= k     0.470 (0.445)     0.676 (0.662)
//     4       64     0.567 (0.541)     = checks <= k
//     4      128     0.865 (0.839)     = checks <= k
//     4      256     0.994 (0.993)     = checks <= k
//     4      512     0.999 (0.999)
//     4     1024     0.999 (0.999)     0.959 (0.949)
//     4     2048                       0.989 (0.986)
//     4     8192                       0.987 (0.985)   (the search has ended by itself)
//     8     1536                       0.998 (0.996)
//     8     2048                       0.999 (0.999)
// Settings for recall >= 0.99: k = 50: trees = 4, checks = 512 (256 is just
// above on average but fell to 0.988 in 1 of 10 test runs); k = 500: trees = 8,
// checks = 2048 (4 trees top out at 0.984 to 0.990). The test checks both, on
// one build each (40 runs: no failure).
#include <flann/algorithms/kdtree_index.h>

#include <algorithm>
#include <memory>
#include <string>

#include "indexes/flann_common.h"

namespace pmlab {

namespace {

using namespace flann_common;

using Forest = flann::KDTreeIndex<CountingL2>;

class FlannKdtreeIndex final : public PointIndex {
 public:
  explicit FlannKdtreeIndex(int trees) : trees_(trees) {}

  void build(const Vec3f* points, size_t n) override {
    forest_.reset();
    n_ = n;
    memory_ = 0;
    if (n == 0) return;  // queries answer nothing; FLANN would divide an empty set
    // Leaves point into the caller's array; FLANN keeps no copy.
    flann::Matrix<float> data = points_matrix(points, n, "flann-kdtree");
    forest_ = std::make_unique<Forest>(data, flann::KDTreeIndexParams(trees_));
    forest_->buildIndex();
    // usedMemory(): node pool (+ n ints FLANN counts). Its row-pointer array
    // (NNIndex::points_) is left out by FLANN: added.
    memory_ = size_t(unsigned(forest_->usedMemory())) + n * sizeof(float*);
  }

  // Read on every call, with its default when absent, so the setting is what
  // the last spec says, not what an earlier one left behind.
  void set_query_params(SpecReader& params) override {
    checks_ = positive_int(params, "flann-kdtree", "checks", 32,
                           "points examined before the search may stop (recall against speed)");
  }

  // knnSearch, then drop those beyond r2max. FLANN's radius-bounded k-nearest
  // set (radiusSearch with max_neighbors) reports itself full from the start,
  // which would make the search stop after `checks` points even with fewer
  // than k found: filtering after keeps one meaning of `checks` whatever r2max.
  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    const size_t kk = std::min(k, n_);  // a capacity of 0 would index [-1]
    if (kk == 0) return;
    knn_search(*forest_, q, kk, flann::SearchParams(checks_, 0, false), out, stats);
    out.erase(std::remove_if(out.begin(), out.end(),
                             [&](const Neighbor& n) { return !(n.dist2 <= r2max); }),
              out.end());
  }

  // Approximate too: the search stops after `checks` points, like knn.
  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    if (n_ == 0) return;
    const flann::SearchParams params(checks_, 0, false);  // max_neighbors -1: all
    radius_search(*forest_, q, r2max, params, out, stats);
  }

  size_t memory_bytes() const override { return memory_; }
  bool exact() const override { return false; }
  // Nodes are entered inside FLANN's searchLevel, with no hook to count them.
  bool counts_nodes() const override { return false; }
  std::string name() const override { return "flann-kdtree"; }
  std::string library() const override { return "FLANN " FLANN_VERSION_; }
  std::string spec() const override {
    return "flann-kdtree:trees=" + std::to_string(trees_) + ",checks=" + std::to_string(checks_);
  }

 private:
  int trees_;
  int checks_ = 32;
  size_t n_ = 0;
  size_t memory_ = 0;
  std::unique_ptr<Forest> forest_;
};

}  // namespace

std::unique_ptr<PointIndex> make_flann_kdtree(SpecReader& params) {
  return std::make_unique<FlannKdtreeIndex>(
      positive_int(params, "flann-kdtree", "trees", 4, "randomized trees searched together"));
}

}  // namespace pmlab
