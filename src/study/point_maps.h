// How the `index` sweep and the cache kernel (experiments/cache_kernel.cpp)
// split N random points into M maps, so that their figures line up: map m
// holds map_points(n, M, m) points from random_points(.., map_seed(seed, m)),
// and the queries are random_points(Q, kQuerySeed).
#pragma once

#include <cstddef>
#include <cstdint>

namespace pmlab {

constexpr uint64_t kQuerySeed = 2;  // queries differ from the points (seed 1 by default)

// Map m's seed: different streams for different maps and seeds.
inline uint64_t map_seed(uint64_t seed, size_t m) {
  return seed * 0x9e3779b97f4a7c15ull + m;
}

// N / M points a map, the first N % M one more.
inline size_t map_points(size_t n, size_t maps, size_t m) {
  return n / maps + (m < n % maps ? 1 : 0);
}

}  // namespace pmlab
