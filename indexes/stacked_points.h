// The most points sharing one position, for a back end whose library never
// finishes a build over more coincident points than a leaf holds with some
// rules (ANN's midpt and simple shrinking: indexes/ann.cpp). It refuses such
// input with a message instead of overflowing the stack.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "base/vec3.h"

namespace pmlab {

struct Stacked {
  size_t count = 0;  // the most points at one position (0 for no points)
  Vec3f where;
};

// O(n log n): sorts a copy.
inline Stacked most_stacked(const Vec3f* points, size_t n) {
  std::vector<Vec3f> sorted(points, points + n);
  std::sort(sorted.begin(), sorted.end(), [](const Vec3f& a, const Vec3f& b) {
    return a.x < b.x || (a.x == b.x && (a.y < b.y || (a.y == b.y && a.z < b.z)));
  });
  Stacked most;
  size_t run = 0;
  for (size_t i = 0; i < n; ++i) {
    run = i > 0 && sorted[i] == sorted[i - 1] ? run + 1 : 1;
    if (run > most.count) most = {run, sorted[i]};
  }
  return most;
}

inline std::string describe_stacked(const Stacked& s) {
  return std::to_string(s.count) + " points at (" + std::to_string(s.where.x) + ", " +
         std::to_string(s.where.y) + ", " + std::to_string(s.where.z) + ")";
}

}  // namespace pmlab
