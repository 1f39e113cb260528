// The bucketkd kernel without vector instructions beyond the baseline's.
#include <cstdint>

#include "indexes/bucketkd_search.h"

namespace pmlab::bucketkd {

namespace {

struct ScalarLanes {
  static uint32_t scan(const TreeView& t, uint32_t first, uint32_t n, const float q[3], float bound,
                       uint64_t* out) {
    uint32_t c = 0;
    for (uint32_t i = 0; i < n; ++i) {
      const float* b = t.blocks + 4 * (first + i - i % kBlock) + i % kBlock;
      const float dx = b[0] - q[0], dy = b[kBlock] - q[1], dz = b[2 * kBlock] - q[2];
      const float d2 = (dx * dx + dy * dy) + dz * dz;
      uint32_t bits, id;
      __builtin_memcpy(&bits, &d2, sizeof bits);
      __builtin_memcpy(&id, b + 3 * kBlock, sizeof id);
      out[c] = uint64_t(bits) << 32 | id;  // written always, kept when within
      c += d2 <= bound;
    }
    return c;
  }
};

}  // namespace

uint32_t knn_scalar(const TreeView& tree, const float q[3], uint32_t k, float r2max,
                    Candidates& out, Counts& counts) {
  return knn<ScalarLanes>(tree, q, k, r2max, out, counts);
}

uint32_t radius_scalar(const TreeView& tree, const float q[3], float r2max, Candidates& out,
                       Counts& counts) {
  return radius<ScalarLanes>(tree, q, r2max, out, counts);
}

}  // namespace pmlab::bucketkd
