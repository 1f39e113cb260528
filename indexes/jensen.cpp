// The PointIndex adaptor of JensenTree: spec "jensen:record=16|28|40|soa".
#include "indexes/jensen.h"

#include <memory>
#include <string>

#include "base/error.h"

namespace pmlab {

namespace {

template <class Record>
class JensenIndex final : public PointIndex {
 public:
  void build(const Vec3f* points, size_t n) override { tree_.build(points, n); }

  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const override {
    tree_.knn(q, k, r2max, out, stats);
    to_rows(out);
  }
  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override {
    tree_.radius(q, r2max, out, stats);
    to_rows(out);
  }

  std::vector<uint32_t> order() const override {
    return {tree_.order(), tree_.order() + tree_.size()};
  }
  size_t memory_bytes() const override { return tree_.memory_bytes(); }
  std::string name() const override { return "jensen"; }
  std::string spec() const override {
    if constexpr (JensenTree<Record>::kSoA)
      return "jensen:record=soa";
    else
      return "jensen:record=" + std::to_string(sizeof(Record));
  }

 private:
  void to_rows(std::vector<Neighbor>& out) const {
    const uint32_t* order = tree_.order();
    for (Neighbor& nb : out) nb.id = order[nb.id];
  }
  JensenTree<Record> tree_;
};

}  // namespace

// The default is the 16-byte record: k-NN is as fast as with the larger ones
// (descendants are prefetched, so a record's size hardly matters), while the
// tree is the smallest (20 bytes a point with the permutation, 44 for 40) and
// the quickest to build. "soa" keeps the positions as three float arrays
// (16.5 bytes a point with the permutation and the axes).
std::unique_ptr<PointIndex> make_jensen(SpecReader& params) {
  const std::string record =
      params.string("record", "16",
                    "the node record: 16, 28 or 40 bytes (photon_records.h), or soa (three axes)");
  if (record == "16") return std::make_unique<JensenIndex<Photon16>>();
  if (record == "28") return std::make_unique<JensenIndex<Photon28>>();
  if (record == "40") return std::make_unique<JensenIndex<Photon40>>();
  if (record == "soa") return std::make_unique<JensenIndex<PositionsSoA>>();
  throw UsageError("jensen: record = " + record + " (known: 16, 28, 40, soa)");
}

}  // namespace pmlab
