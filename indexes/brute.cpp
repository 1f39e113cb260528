// The oracle: every distance, every query. Exact by construction; the other
// back ends are tested against it.
#include <memory>

#include "indexes/knn_heap.h"

namespace pmlab {

namespace {

class BruteIndex final : public PointIndex {
 public:
  void build(const Vec3f* points, size_t n) override { points_ = points, n_ = n; }

  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const override {
    KnnHeap heap(k, r2max, out);
    for (size_t i = 0; i < n_; ++i) heap.push(uint32_t(i), length_squared(points_[i] - q));
    stats.queries += 1;
    stats.distances += n_;
  }

  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override {
    out.clear();
    for (size_t i = 0; i < n_; ++i) {
      float d2 = length_squared(points_[i] - q);
      if (d2 <= r2max) out.push_back({uint32_t(i), d2});
    }
    stats.queries += 1;
    stats.distances += n_;
  }

  size_t memory_bytes() const override { return 0; }
  bool counts_nodes() const override { return false; }  // there are no nodes
  std::string name() const override { return "brute"; }
  std::string spec() const override { return "brute"; }

 private:
  const Vec3f* points_ = nullptr;
  size_t n_ = 0;
};

}  // namespace

std::unique_ptr<PointIndex> make_brute(SpecReader&) {
  return std::make_unique<BruteIndex>();
}

}  // namespace pmlab
