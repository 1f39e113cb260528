// The bucketkd search, written once and compiled once per SIMD level: each
// kernel file defines `Lanes::scan` (a leaf's distances, the ones within the
// bound appended as keys) and `Lanes::partition` (a selection's step) and instantiates
// Search<Lanes> in its own anonymous namespace, so nothing here is shared between files of
// different levels (bucketkd_kernel.h says why). No standard header is included for the same
// reason, and the functions below are static.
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

// The largest squared distance of keys[0..n).
static inline float max_dist2(const uint64_t* keys, uint32_t n) {
  uint64_t top = 0;
  for (uint32_t i = 0; i < n; ++i) top = keys[i] > top ? keys[i] : top;
  const uint32_t bits = uint32_t(top >> 32);
  float d;
  __builtin_memcpy(&d, &bits, sizeof d);
  return d;
}

// Moves the k smallest of a[0..n) (1 <= k <= n, keys distinct) to
// a[0..k). Quickselect out of place: Lanes::partition splits a range around
// a median-of-three pivot into two others (keys <= pivot, keys above),
// eight keys a step with a vector compress where the CPU has one, where a
// branchless swap loop moves one key a step. `a` and `spare` each have room
// for 2n + 16 keys. The keys known to be among the k smallest gather at the
// front of `a`; the rest of the search ping-pongs between the two. Out of
// line: it runs a few times a query, and inlined it would crowd the
// traversal's loop.
template <class Lanes>
__attribute__((noinline)) static void select_smallest(uint64_t* a, uint64_t* spare, uint32_t n,
                                                      uint32_t k) {
  uint64_t* cur = a;
  uint32_t m = n, base = 0;  // the answer: a[0..base) and the k - base smallest of cur[0..m)
  while (m > 12) {
    const uint64_t x = cur[0], y = cur[m / 2], z = cur[m - 1];
    const uint64_t pivot = x < y ? (y < z ? y : (x < z ? z : x)) : (x < z ? x : (y < z ? z : y));
    const bool in_a = cur >= a && cur < a + 2 * n + 16;
    uint64_t* low = in_a ? spare : a + base;
    uint64_t* high = low + m + 8;  // past the low side's whole-vector stores
    // The median of three distinct keys: 2 <= below <= m - 1, so both
    // branches shrink the range.
    const uint32_t below = Lanes::partition(cur, m, pivot, low, high);
    if (k - base <= below) {
      cur = low, m = below;
    } else {
      if (low != a + base)
        for (uint32_t i = 0; i < below; ++i) a[base + i] = low[i];
      base += below;
      cur = high, m -= below;
    }
  }
  for (uint32_t i = 1; i < m; ++i) {  // insertion: the few left
    const uint64_t v = cur[i];
    uint32_t j = i;
    for (; j > 0 && cur[j - 1] > v; --j) cur[j] = cur[j - 1];
    cur[j] = v;
  }
  if (cur != a + base)  // forward: cur, when in `a`, lies after the front
    for (uint32_t i = 0; i < k - base; ++i) a[base + i] = cur[i];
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
      select_smallest<Lanes>(out.keys, out.spare, count, k);
      count = k;
      bound = max_dist2(out.keys, k);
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
    select_smallest<Lanes>(out.keys, out.spare, s.count, k);
    s.count = k;
  }
  return s.count;
}

// The selection of knn() alone, for the selection floor: keys[0..n) in that
// order, `leaf` at a time, appended under the bound and cut to k as a search
// cuts them. The result as knn()'s.
template <class Lanes>
uint32_t select_only(const uint64_t* keys, uint32_t n, uint32_t k, uint32_t leaf, Candidates& out) {
  uint32_t count = 0, compact_at = k;
  float bound = __builtin_inff();
  for (uint32_t i = 0; i < n; i += leaf) {
    const uint32_t m = n - i < leaf ? n - i : leaf;
    for (uint32_t j = 0; j < m; ++j) {
      const uint64_t key = keys[i + j];
      out.keys[count] = key;
      const uint32_t bits = uint32_t(key >> 32);
      float d2;
      __builtin_memcpy(&d2, &bits, sizeof d2);
      count += d2 <= bound;
    }
    if (count >= compact_at) {
      select_smallest<Lanes>(out.keys, out.spare, count, k);
      count = k;
      bound = max_dist2(out.keys, k);
      compact_at = out.capacity - kMaxLeaf;
    }
  }
  if (count > k) {
    select_smallest<Lanes>(out.keys, out.spare, count, k);
    count = k;
  }
  return count;
}

template <class Lanes>
uint32_t radius(const TreeView& tree, const float q[3], float r2max, Candidates& out,
                Counts& counts) {
  if (tree.n == 0) return 0;
  Search<Lanes> s{tree, {q[0], q[1], q[2]}, r2max, out, counts, 0, 0, 0};
  s.visit(0);
  return s.count;
}

// The entry points of one level (bucketkd_kernel.h), in its kernel file.
#define PMLAB_BUCKETKD_ENTRY_POINTS(level, Lanes)                                               \
  uint32_t knn_##level(const TreeView& tree, const float q[3], uint32_t k, float r2max,         \
                       Candidates& out, Counts& counts) {                                       \
    return knn<Lanes>(tree, q, k, r2max, out, counts);                                          \
  }                                                                                             \
  uint32_t radius_##level(const TreeView& tree, const float q[3], float r2max, Candidates& out, \
                          Counts& counts) {                                                     \
    return radius<Lanes>(tree, q, r2max, out, counts);                                          \
  }                                                                                             \
  uint32_t select_only_##level(const uint64_t* keys, uint32_t n, uint32_t k, uint32_t leaf,     \
                               Candidates& out) {                                               \
    return select_only<Lanes>(keys, n, k, leaf, out);                                           \
  }

}  // namespace pmlab::bucketkd
