// Triangulation of one polygon for the ray tracer. Correct for concave
// polygons and for weakly simple rings, where a hole is joined to the outer
// boundary by a bridge edge that the ring walks twice (the OBJ way of writing
// a polygon with a hole).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "base/vec3.h"

namespace pmlab {

// Triangulates the ring ring[0..n-1] whose Newell normal is `normal` (need not
// be unit length, must not be zero). Appends triangles of local indices
// (0..n-1) to `out`, each wound like the ring, and returns how many it added:
// n - 2 for a simple or weakly simple ring. The triangles' areas sum to the
// ring's Newell area.
int triangulate(const std::vector<Vec3d>& ring, const Vec3d& normal,
                std::vector<std::array<uint32_t, 3>>& out);

}  // namespace pmlab
