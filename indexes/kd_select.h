// The pieces of a kd-tree build shared by the trees of our own (jensen.h,
// bucketkd.cpp): a point as one 16-byte vector, the axis of a box's largest
// extent, and Floyd and Rivest's selection by one coordinate.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>

namespace pmlab::kd {

// The axis of the box's largest extent, ties as in photonmap.cc.
inline int largest_axis(const float lo[3], const float hi[3]) {
  float e0 = hi[0] - lo[0], e1 = hi[1] - lo[1], e2 = hi[2] - lo[2];
  if (e0 > e1 && e0 > e2) return 0;
  return e1 > e2 ? 1 : 2;
}

// x < y with NaN after every number: a strict weak order, which
// std::nth_element needs (with NaN compared as is it reads out of bounds).
inline bool nan_last_less(float x, float y) {
  return x < y || (y != y && x == x);
}

// A point during the build: x, y, z and the bits of its input row, as one
// 16-byte vector (a GCC/Clang extension) so that every move is one load and
// one store. A struct copy gets split into pieces, and a 16-byte load of
// pieces just stored cannot be forwarded: that stall halved the build speed.
typedef float Item __attribute__((vector_size(16)));

inline uint32_t item_id(const Item& item) {
  float f = item[3];
  uint32_t id;
  std::memcpy(&id, &f, sizeof id);
  return id;
}

// Floyd and Rivest's SELECT (CACM 1975): moves the item of rank k in
// a[left..right] by coordinate A to a[k], no larger ones before it, no
// smaller after. The pivot is picked recursively from a sample around k,
// so one selection costs about 1.5 partition passes instead of
// quickselect's 3. The partition is branchless Lomuto (a coin-flip branch
// per item costs more than moving every item); items equal to the pivot go
// left when the item before the range equals it too (pdqsort's rule), so
// runs of equal coordinates end in one pass. `start` is where the segment
// begins: a[left - 1] bounds the range from below only after it.
template <int A>
void select(Item* a, ptrdiff_t start, ptrdiff_t left, ptrdiff_t right, ptrdiff_t k) {
  while (right > left) {
    if (right - left > 600) {
      double n = double(right - left + 1), i = double(k - left + 1), z = std::log(n);
      double s = 0.5 * std::exp(2 * z / 3);
      double sd = 0.5 * std::sqrt(z * s * (n - s) / n) * (i < n / 2 ? -1 : 1);
      ptrdiff_t sample_left = std::max(left, ptrdiff_t(double(k) - i * s / n + sd));
      ptrdiff_t sample_right = std::min(right, ptrdiff_t(double(k) + (n - i) * s / n + sd));
      select<A>(a, sample_left, sample_left, sample_right, k);
    }
    const float t = a[k][A];
    std::swap(a[k], a[right]);
    const bool equal_left = left > start && !(a[left - 1][A] < t);
    ptrdiff_t p = left;
    for (ptrdiff_t i = left; i < right; ++i) {
      Item x = a[i];
      bool before = equal_left ? x[A] <= t : x[A] < t;
      a[i] = a[p];
      a[p] = x;
      p += before;
    }
    std::swap(a[p], a[right]);
    if (p == k || (equal_left && k < p)) return;
    if (p < k)
      left = p + 1;
    else
      right = p - 1;
  }
}

// Moves the items of a[0..m) whose coordinate A is below t to the front
// (branchless Lomuto, as in select) and returns how many there are.
template <int A>
size_t partition_below(Item* a, size_t m, float t) {
  size_t p = 0;
  for (size_t i = 0; i < m; ++i) {
    Item x = a[i];
    bool before = x[A] < t;
    a[i] = a[p];
    a[p] = x;
    p += before;
  }
  return p;
}

// The two above by a run-time axis.
inline void select_axis(int axis, Item* a, ptrdiff_t m, ptrdiff_t k) {
  if (axis == 0) return select<0>(a, 0, 0, m - 1, k);
  if (axis == 1) return select<1>(a, 0, 0, m - 1, k);
  select<2>(a, 0, 0, m - 1, k);
}
inline size_t partition_axis(int axis, Item* a, size_t m, float t) {
  if (axis == 0) return partition_below<0>(a, m, t);
  if (axis == 1) return partition_below<1>(a, m, t);
  return partition_below<2>(a, m, t);
}

}  // namespace pmlab::kd
