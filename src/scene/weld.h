// Merging positions that are closer than a tolerance.
#pragma once

#include <cstdint>
#include <vector>

#include "base/vec3.h"

namespace pmlab {

// Maps every position to a representative: the first earlier position within
// `tolerance` (absolute; 0 merges identical positions only), else itself.
// Representatives are numbered 0..m-1 in order of first appearance; the
// result has one id per input position. Grid-hashed, O(n) expected.
std::vector<uint32_t> weld(const std::vector<Vec3d>& positions, double tolerance,
                           uint32_t* representative_count = nullptr);

}  // namespace pmlab
