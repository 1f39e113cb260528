// The example plugin (docs/indexes.md "Writing a plugin"): an exact back end
// built as pmlab-plugin-example.so against indexes/plugin_abi.h alone, linking
// nothing of pmlab. It lives here, beside the back ends and inside the layer
// checks, but not in indexes/ itself, whose files are linked into pmlab.
//
// Brute force over structure-of-arrays copies of the points, sorted along one
// axis: a query sweeps out from its own coordinate on both sides and stops a
// side once the axis distance alone exceeds the current k-th (the bound), and
// skips a point once a partial sum of its squared distance does (x, then y,
// then z: float addition of non-negative terms never decreases, so neither
// exit drops a point the full distance would keep). The full distance is
// summed in the order length_squared sums it, so it is the oracle's.
#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "indexes/plugin_abi.h"

namespace {

class BruteSoa final : public pmlab::plugin::Index {
 public:
  explicit BruteSoa(pmlab::plugin::Params& params) {
    const std::string axis = params.string(
        "axis", "auto",
        "sort along x, y or z and sweep out from the query; auto: the widest extent; none: "
        "every point in input order");
    if (axis == "x" || axis == "y" || axis == "z") {
      axis_ = axis[0] - 'x';
    } else if (axis == "none") {
      axis_ = kNone;
    } else if (axis != "auto") {
      throw pmlab::UsageError("axis = '" + axis + "': expected auto, x, y, z or none");
    }
  }

  void query_params(pmlab::plugin::Params& params) override {
    const uint64_t partial = params.unsigned_integer(
        "partial", 1,
        "1: skip a point once the partial sum of its squared distance exceeds the bound; 0: "
        "every distance in full");
    if (partial > 1) throw pmlab::UsageError("partial = " + std::to_string(partial) + ": 0 or 1");
    partial_ = partial == 1;
  }

  void build(const pmlab::Vec3f* points, size_t n) override {
    int axis = axis_;
    if (axis == kAuto) axis = widest(points, n);
    sweep_ = axis;
    ids_.resize(n);
    std::iota(ids_.begin(), ids_.end(), 0u);
    if (axis != kNone)
      std::stable_sort(ids_.begin(), ids_.end(),
                       [&](uint32_t a, uint32_t b) { return points[a][axis] < points[b][axis]; });
    for (int c = 0; c < 3; ++c) {
      coord_[c].resize(n);
      for (size_t i = 0; i < n; ++i) coord_[c][i] = points[ids_[i]][c];
    }
  }

  void knn(const pmlab::Vec3f& q, size_t k, float r2max, std::vector<pmlab::Neighbor>& out,
           pmlab::QueryStats& stats) const override {
    out.clear();
    if (k == 0) {
      stats.queries += 1;
      return;
    }
    out.reserve(std::min(k, ids_.size()));
    float bound = r2max;
    search(q, bound, stats, [&](uint32_t slot, float d2) {
      if (out.size() < k) {
        out.push_back({ids_[slot], d2});
        std::push_heap(out.begin(), out.end(), closer);
      } else {
        std::pop_heap(out.begin(), out.end(), closer);
        out.back() = {ids_[slot], d2};
        std::push_heap(out.begin(), out.end(), closer);
      }
      if (out.size() == k) bound = out.front().dist2;
    });
  }

  void radius(const pmlab::Vec3f& q, float r2max, std::vector<pmlab::Neighbor>& out,
              pmlab::QueryStats& stats) const override {
    out.clear();
    float bound = r2max;
    search(q, bound, stats, [&](uint32_t slot, float d2) { out.push_back({ids_[slot], d2}); });
  }

  std::vector<uint32_t> order() const override { return ids_; }
  size_t memory_bytes() const override {
    return ids_.capacity() * sizeof(uint32_t) + 3 * coord_[0].capacity() * sizeof(float);
  }
  bool counts_nodes() const override { return false; }      // there are no nodes
  std::string library() const override { return "pmlab"; }  // our own code
  std::string name() const override { return "brute-soa"; }

 private:
  static constexpr int kAuto = -1, kNone = -2;

  static bool closer(const pmlab::Neighbor& a, const pmlab::Neighbor& b) {
    return a.dist2 < b.dist2;
  }

  static int widest(const pmlab::Vec3f* points, size_t n) {
    if (n == 0) return 0;
    pmlab::Vec3f lo = points[0], hi = points[0];
    for (size_t i = 1; i < n; ++i)
      for (int c = 0; c < 3; ++c)
        lo[c] = std::min(lo[c], points[i][c]), hi[c] = std::max(hi[c], points[i][c]);
    int best = 0;
    for (int c = 1; c < 3; ++c)
      if (hi[c] - lo[c] > hi[best] - lo[best]) best = c;
    return best;
  }

  // Calls take(slot, d2) for the points within `bound`, which take may lower.
  template <class Take>
  void search(const pmlab::Vec3f& q, float& bound, pmlab::QueryStats& stats, Take take) const {
    const size_t n = ids_.size();
    const float* x = coord_[0].data();
    const float* y = coord_[1].data();
    const float* z = coord_[2].data();
    uint64_t examined = 0;
    auto visit = [&](size_t i) {
      ++examined;
      const float dx = x[i] - q.x, dy = y[i] - q.y, dz = z[i] - q.z;
      float d2 = dx * dx;
      if (partial_ && !(d2 <= bound)) return;
      d2 += dy * dy;
      if (partial_ && !(d2 <= bound)) return;
      d2 += dz * dz;
      if (d2 <= bound) take(uint32_t(i), d2);
    };
    if (sweep_ == kNone) {
      for (size_t i = 0; i < n; ++i) visit(i);
    } else {
      const float* c = coord_[sweep_].data();
      const float qc = q[sweep_];
      // Two cursors from the query's place in the sorted coordinate; the
      // nearer side goes next; a side ends past the bound along the axis.
      size_t hi = size_t(std::lower_bound(c, c + n, qc) - c), lo = hi;
      bool up = hi<n, down = lo> 0;
      while (up || down) {
        const float du = up ? (c[hi] - qc) * (c[hi] - qc) : 0;
        const float dd = down ? (c[lo - 1] - qc) * (c[lo - 1] - qc) : 0;
        if (up && !(du <= bound)) up = false;
        if (down && !(dd <= bound)) down = false;
        if (up && (!down || du <= dd)) {
          visit(hi++);
          up = hi < n;
        } else if (down) {
          visit(--lo);
          down = lo > 0;
        }
      }
    }
    stats.queries += 1;
    stats.distances += examined;
  }

  int axis_ = kAuto;   // as asked
  int sweep_ = kNone;  // as built
  bool partial_ = true;
  std::vector<uint32_t> ids_;    // ids_[slot]: the input row at that slot
  std::vector<float> coord_[3];  // x, y, z by slot
};

}  // namespace

extern "C" {

uint32_t pmlab_index_abi_version(void) {
  return PMLAB_INDEX_ABI_VERSION;
}

int pmlab_index_create(const pmlab_index_params* params, pmlab::plugin::Index** out, char* error,
                       size_t error_size) {
  return pmlab::plugin::create<BruteSoa>(params, out, error, error_size);
}

void pmlab_index_destroy(pmlab::plugin::Index* index) {
  delete index;
}

}  // extern "C"
