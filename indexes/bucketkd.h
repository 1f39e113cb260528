// What bucketkd (indexes/bucketkd.cpp) shows beyond the PointIndex
// interface: its default leaf size, and its selection alone, for
// pmlab-bench's selection floor.
#pragma once

#include <cstdint>

#include "base/simd_level.h"

namespace pmlab {

constexpr uint32_t kBucketKdLeaf = 32;

// The k-NN search's selection without the search: keys[0..e) (squared
// distance bits << 32 | row, bucketkd_kernel.h) met in that order, a leaf
// of kBucketKdLeaf at a time, kept under the bound and cut to the k nearest
// as a search does, with the kernel of `level` (one the CPU has). Returns
// the largest distance kept. 1 <= k <= e.
float bucketkd_select_only(const uint64_t* keys, uint32_t e, uint32_t k, SimdLevel level);

}  // namespace pmlab
