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

  static uint32_t partition(const uint64_t* src, uint32_t m, uint64_t pivot, uint64_t* low,
                            uint64_t* high) {
    uint32_t l = 0, h = 0;
    for (uint32_t i = 0; i < m; ++i) {  // both written, one kept
      const uint64_t v = src[i];
      const bool below = v <= pivot;
      low[l] = v, high[h] = v;
      l += below, h += !below;
    }
    return l;
  }
};

}  // namespace

PMLAB_BUCKETKD_ENTRY_POINTS(scalar, ScalarLanes)

}  // namespace pmlab::bucketkd
