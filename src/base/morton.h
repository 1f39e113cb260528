// Morton (Z-order) ordering of points: consecutive points in this order are
// near in space, so work done in it (k-NN queries, an index's storage) reuses
// the cache. Ties keep the input order, so the result is deterministic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/vec3.h"

namespace pmlab {

// The permutation that sorts points[0..n-1] by their 63-bit Morton code over
// the points' bounding box (21 bits an axis): order[i] is the i-th point's row.
std::vector<uint32_t> morton_order(const Vec3f* points, size_t n);

}  // namespace pmlab
