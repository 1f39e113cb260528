#include "base/morton.h"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "base/huge_pages.h"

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

struct Key {
  uint64_t code;
  uint32_t row;
  bool operator<(const Key& o) const { return code < o.code || (code == o.code && row < o.row); }
};

// The sort is a bucket pass on the codes' top bits, then std::sort inside
// each bucket, in parallel: the same order as one sort of (code, row), in
// about 0.45 of tbb::parallel_sort's time on one thread (1e6 photons of
// `room`: 39 against 88 ms), since most of a comparison sort's passes only
// settle the top bits. Up to 2^20 buckets, about one per point.
constexpr int kMaxBucketBits = 20;

}  // namespace

std::vector<uint32_t> morton_order(const Vec3f* points, size_t n) {
  if (n == 0) return {};
  // The bounding box by comparisons: min() and max() of vec3.h call fmin
  // and fmax, a function call per coordinate.
  Vec3f lo = points[0], hi = points[0];
  for (size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      const float c = points[i][a];
      if (c < lo[a]) lo[a] = c;
      if (c > hi[a]) hi[a] = c;
    }
  Vec3d scale;
  for (int a = 0; a < 3; ++a)
    scale[a] = hi[a] > lo[a] ? 2097151.0 / (double(hi[a]) - double(lo[a])) : 0.0;
  // Huge pages for the two key arrays: their 4 KiB page faults would cost
  // more than the bucket pass (huge_pages.h).
  AlignedBuffer<Key> keys = allocate_aligned<Key>(n), sorted = allocate_aligned<Key>(n);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    uint64_t code = 0;
    for (int a = 0; a < 3; ++a) {
      double c = std::min(2097151.0, (double(points[i][a]) - double(lo[a])) * scale[a]);
      code |= spread_bits(uint64_t(c)) << a;
    }
    keys[i] = {code, uint32_t(i)};
  });

  int bits = 1;
  while (bits < kMaxBucketBits && (size_t(1) << bits) < n) ++bits;
  const int shift = 63 - bits;
  std::vector<uint32_t> start((size_t(1) << bits) + 1, 0);  // bucket b: [start[b], start[b + 1])
  for (size_t i = 0; i < n; ++i) ++start[(keys[i].code >> shift) + 1];
  for (size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
  {
    std::vector<uint32_t> next(start.begin(), start.end() - 1);
    for (size_t i = 0; i < n; ++i) sorted[next[keys[i].code >> shift]++] = keys[i];
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, start.size() - 1, 1024),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t b = r.begin(); b != r.end(); ++b)
                        if (start[b + 1] - start[b] > 1)
                          std::sort(&sorted[start[b]], &sorted[start[b + 1]]);
                    });
  std::vector<uint32_t> order(n);
  tbb::parallel_for(size_t(0), n, [&](size_t i) { order[i] = sorted[i].row; });
  return order;
}

}  // namespace pmlab
