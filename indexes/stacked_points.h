// The most points sharing one position, for a back end whose library never
// finishes a build over more coincident points than a leaf holds with some
// rules (ANN's midpt and simple shrinking: indexes/ann.cpp; CGAL's sliding
// splitters recurse once a point: indexes/cgal.cpp). It refuses such input
// with a message instead of overflowing the stack. At most 2^32 - 2 points.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "base/vec3.h"

namespace pmlab {

struct Stacked {
  size_t count = 0;  // the most points at one position (0 for no points)
  Vec3f where;
};

// O(n): counts positions in an open-addressing table of 8 bytes a slot, two
// slots a point (a sort costs several times as much, and the check runs in
// every build of the back ends that need it).
inline Stacked most_stacked(const Vec3f* points, size_t n) {
  Stacked most;
  if (n == 0) return most;
  size_t cap = 16;
  while (cap < 2 * n) cap <<= 1;
  std::vector<uint32_t> first(cap, 0);  // 1 + the first point at the slot's position
  std::vector<uint32_t> count(cap, 0);
  auto bits = [](float v) {
    v += 0.0f;  // -0 as +0: they compare equal, so they must hash alike
    uint32_t u;
    std::memcpy(&u, &v, sizeof u);
    return uint64_t(u);
  };
  for (size_t i = 0; i < n; ++i) {
    const Vec3f& p = points[i];
    uint64_t h = (bits(p.x) * 0x9E3779B97F4A7C15ull) ^ (bits(p.y) * 0xC2B2AE3D27D4EB4Full) ^
                 (bits(p.z) * 0x165667B19E3779F9ull);
    h ^= h >> 29;
    size_t s = size_t(h) & (cap - 1);
    while (first[s] != 0 && !(points[first[s] - 1] == p)) s = (s + 1) & (cap - 1);
    if (first[s] == 0) first[s] = uint32_t(i + 1);
    if (++count[s] > most.count) most = {count[s], p};
  }
  return most;
}

inline std::string describe_stacked(const Stacked& s) {
  return std::to_string(s.count) + " points at (" + std::to_string(s.where.x) + ", " +
         std::to_string(s.where.y) + ", " + std::to_string(s.where.z) + ")";
}

}  // namespace pmlab
