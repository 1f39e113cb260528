// What the bucketkd searches (indexes/bucketkd.cpp) hand to a kernel built
// for one SIMD level (indexes/bucketkd_{scalar,avx2,avx512}.cpp): plain
// structs and one function pair per level. The kernel files are compiled with
// -mavx2 or -mavx512f, so they include nothing but this header, <cstdint> and
// the intrinsics: an inline function of a shared header compiled there could
// be the copy the linker keeps for every caller, and run AVX-512 code on a CPU
// without it.
#pragma once

#include <cstdint>

namespace pmlab::bucketkd {

// One node, 8 bytes, in depth-first order: the left child follows its
// parent, the right child's index is stored. A leaf's `split` holds the bits
// of its first slot.
struct Node {
  float split;
  uint32_t meta;  // bits 0-1: split axis, 3 for a leaf; bits 2-31: right child, or the leaf's count
};
constexpr uint32_t kLeaf = 3;

// The tree as a search reads it. Points are stored by slot in blocks of 8,
// one AVX2 register of each field: x[8], y[8], z[8], then the input rows'
// bits[8], 128 bytes. Slot s is lane s % 8 of block s / 8, whose x is at
// blocks + 32 * (s / 8). A leaf starts a block and is padded to whole ones,
// so its points are adjacent lines of memory and a kernel loads whole
// registers.
struct TreeView {
  const float* blocks;
  const Node* nodes;
  uint32_t n;  // points (0: no node)
};
constexpr uint32_t kBlock = 8;

// A search's candidates: 64-bit keys, squared distance bits above the input
// row, so that one unsigned comparison orders by distance and breaks ties by
// row (distances are >= 0, whose bits order as the floats do). The kernel
// writes whole vectors: `keys` has room for `capacity` + 8.
struct Candidates {
  uint64_t* keys;
  uint32_t capacity;
  // Radius searches: called when fewer than a leaf's worth + 8 are free;
  // returns the new storage (the old keys copied) and sets capacity.
  uint64_t* (*grow)(void* context, uint32_t* capacity);
  void* context;
};

// The largest leaf: a kernel scans a leaf into the candidates' spare room.
constexpr uint32_t kMaxLeaf = 64;

struct Counts {
  uint64_t nodes = 0, points = 0;
};

// k-NN: the min(k, found) nearest within squared radius r2max, as keys in
// out.keys[0..return), unordered. k >= 1; out.capacity >= 2k + kMaxLeaf.
// Radius: every point within r2max.
#define PMLAB_BUCKETKD_LEVEL(level)                                                             \
  uint32_t knn_##level(const TreeView& tree, const float q[3], uint32_t k, float r2max,         \
                       Candidates& out, Counts& counts);                                        \
  uint32_t radius_##level(const TreeView& tree, const float q[3], float r2max, Candidates& out, \
                          Counts& counts);
PMLAB_BUCKETKD_LEVEL(scalar)
PMLAB_BUCKETKD_LEVEL(avx2)
PMLAB_BUCKETKD_LEVEL(avx512)
#undef PMLAB_BUCKETKD_LEVEL

}  // namespace pmlab::bucketkd
