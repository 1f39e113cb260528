// The bucketkd search, written once and compiled once per SIMD level: each
// kernel file defines `Lanes::scan` (a leaf's distances, the ones within the
// bound appended as keys) and instantiates Search<Lanes> in its own anonymous
// namespace, so nothing here is shared between files of different levels
// (bucketkd_kernel.h says why). No standard header is included for the same
// reason, and the two functions below are static.
//
// The search is depth first, near child first. A far child is entered only
// when the box distance (Arya & Mount's incremental distance: the per-axis
// offsets to the cells cut so far) is within the bound. Candidates are not
// kept in a heap: a leaf appends those within the bound, and when the buffer
// holds k for the first time, and then whenever it nears 2k, a selection
// keeps the k nearest and their k-th distance becomes the bound. A heap pays
// log k moves for every candidate (most of Jensen's time at k = 500); the
// buffer pays about two moves each.
#pragma once

#include <cstdint>

#include "indexes/bucketkd_kernel.h"

namespace pmlab::bucketkd {

static inline float key_dist2(uint64_t key) {
  uint32_t bits = uint32_t(key >> 32);
  float d;
  __builtin_memcpy(&d, &bits, sizeof d);
  return d;
}

// Moves the k smallest of a[0..n) (k <= n, keys distinct) to a[0..k), the
// k-th smallest to a[k - 1]. Quickselect with a median-of-three pivot and a
// branchless partition; ranges of 16 or less by insertion, and a shell sort
// should the pivots keep failing (never seen: keys are near random).
__attribute__((noinline)) static void select_smallest(uint64_t* a, uint32_t n, uint32_t k) {
  uint32_t lo = 0, hi = n - 1;
  const uint32_t target = k - 1;
  for (int rounds = 0; hi > lo; ++rounds) {
    if (hi - lo < 16 || rounds > 48) {
      static const uint32_t kGaps[] = {701, 301, 132, 57, 23, 10, 4, 1};  // Ciura's
      for (uint32_t gap : kGaps)
        for (uint32_t i = lo + gap; i <= hi; ++i) {
          uint64_t x = a[i];
          uint32_t j = i;
          for (; j >= lo + gap && a[j - gap] > x; j -= gap) a[j] = a[j - gap];
          a[j] = x;
        }
      return;
    }
    const uint32_t mid = lo + (hi - lo) / 2;
    // The median of a[lo], a[mid], a[hi] to a[hi], the pivot's place.
    uint64_t x = a[lo], y = a[mid], z = a[hi];
    uint64_t med = x < y ? (y < z ? y : (x < z ? z : x)) : (x < z ? x : (y < z ? z : y));
    uint32_t at = med == x ? lo : med == y ? mid : hi;
    a[at] = z, a[hi] = med;
    uint32_t p = lo;
    for (uint32_t i = lo; i < hi; ++i) {
      uint64_t v = a[i];
      bool before = v < med;
      a[i] = a[p];
      a[p] = v;
      p += before;
    }
    a[hi] = a[p], a[p] = med;
    if (p == target) return;
    if (p < target)
      lo = p + 1;
    else
      hi = p - 1;
  }
}

template <class Lanes>
struct Search {
  const TreeView tree;  // a copy: its pointers stay in registers
  float q[3];
  float bound;
  Candidates& out;
  Counts& counts;
  uint32_t k;  // 0: a radius search (keep everything)
  uint32_t count = 0;
  uint32_t compact_at = 0;  // k at first, then the room left for a leaf
  float off[3] = {0, 0, 0};

  void leaf(uint32_t first, uint32_t n) {
    if (k == 0 && count + n + 8 > out.capacity) out.keys = out.grow(out.context, &out.capacity);
    count += Lanes::scan(tree, first, n, q, bound, out.keys + count);
    counts.points += n;
    if (k != 0 && count >= compact_at) {
      select_smallest(out.keys, count, k);
      count = k;
      bound = key_dist2(out.keys[k - 1]);
      compact_at = out.capacity - kMaxLeaf;
    }
  }

  void visit(uint32_t i) {
    ++counts.nodes;
    const Node node = tree.nodes[i];
    const uint32_t axis = node.meta & 3;
    if (axis == kLeaf) {
      uint32_t first;
      __builtin_memcpy(&first, &node.split, sizeof first);
      return leaf(first, node.meta >> 2);
    }
    const float d = q[axis] - node.split;
    const uint32_t left = i + 1, right = node.meta >> 2;
    // The right child is a cache miss away, whichever side is near: start it.
    __builtin_prefetch(tree.nodes + right);
    visit(d <= 0 ? left : right);
    // The far cell's distance: the offset on this axis replaced by the
    // plane's. Summed in the order a point's distance is, so that it never
    // exceeds the distance of a point in the cell as computed (rounding is
    // monotone), and pruning stays exact.
    const float saved = off[axis];
    off[axis] = d;
    const float box = (off[0] * off[0] + off[1] * off[1]) + off[2] * off[2];
    if (box <= bound) visit(d <= 0 ? right : left);
    off[axis] = saved;
  }
};

template <class Lanes>
uint32_t knn(const TreeView& tree, const float q[3], uint32_t k, float r2max, Candidates& out,
             Counts& counts) {
  if (tree.n == 0) return 0;
  Search<Lanes> s{tree, {q[0], q[1], q[2]}, r2max, out, counts, k, 0, k};
  s.visit(0);
  if (s.count > k) {
    select_smallest(out.keys, s.count, k);
    s.count = k;
  }
  return s.count;
}

template <class Lanes>
uint32_t radius(const TreeView& tree, const float q[3], float r2max, Candidates& out,
                Counts& counts) {
  if (tree.n == 0) return 0;
  Search<Lanes> s{tree, {q[0], q[1], q[2]}, r2max, out, counts, 0, 0, 0};
  s.visit(0);
  return s.count;
}

}  // namespace pmlab::bucketkd
