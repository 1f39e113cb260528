#include "base/morton.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <utility>

namespace pmlab {

namespace {

// Spreads the low 21 bits of x to every third bit.
uint64_t spread_bits(uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffull;
  x = (x | x << 16) & 0x1f0000ff0000ffull;
  x = (x | x << 8) & 0x100f00f00f00f00full;
  x = (x | x << 4) & 0x10c30c30c30c30c3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

}  // namespace

std::vector<uint32_t> morton_order(const Vec3f* points, size_t n) {
  if (n == 0) return {};
  Vec3f lo = points[0], hi = points[0];
  for (size_t i = 0; i < n; ++i) lo = min(lo, points[i]), hi = max(hi, points[i]);
  Vec3d scale;
  for (int a = 0; a < 3; ++a)
    scale[a] = hi[a] > lo[a] ? 2097151.0 / (double(hi[a]) - double(lo[a])) : 0.0;
  std::vector<std::pair<uint64_t, uint32_t>> keys(n);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    uint64_t code = 0;
    for (int a = 0; a < 3; ++a) {
      double c = std::min(2097151.0, (double(points[i][a]) - double(lo[a])) * scale[a]);
      code |= spread_bits(uint64_t(c)) << a;
    }
    keys[i] = {code, uint32_t(i)};
  });
  tbb::parallel_sort(keys.begin(), keys.end());  // (code, row): ties by row
  std::vector<uint32_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = keys[i].second;
  return order;
}

}  // namespace pmlab
