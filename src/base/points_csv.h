// Point sets: CSV files of points (docs/formats.md) and the random:N[:seed]
// generator.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "base/vec3.h"

namespace pmlab {

// The x, y, z columns of a CSV file (other columns are ignored). InputError
// also for values outside float range and for a file without rows.
std::vector<Vec3f> read_points_csv(const std::string& path);

// n points uniform in [0, 1)^3, the same on every platform and thread count:
// coordinate c of point i is the top 24 bits of output 3i + c of splitmix64
// seeded with `seed`, times 2^-24.
std::vector<Vec3f> random_points(size_t n, uint64_t seed);

// The most points a set may hold (random:N, pmlab samples --n, a sweep's
// points): tens of GB of points and their index.
constexpr size_t kMaxPoints = 1000000000;

// "random:N[:seed]" read: N in 1..kMaxPoints, the seed when given.
struct RandomSource {
  size_t n = 0;
  std::optional<uint64_t> seed;
};
// nullopt for a source that does not start with "random:" (a CSV path);
// UsageError naming the source for a bad N or seed. The one reader of the
// form: the point sources of study/dataset.h and a sweep's "random:N" values.
std::optional<RandomSource> parse_random_source(const std::string& source);

// The same form for another scheme: "SCHEME:N[:seed]" (photons:N, surface:N:
// study/dataset.h), the same bounds and messages naming SCHEME.
std::optional<RandomSource> parse_counted_source(const std::string& source,
                                                 const std::string& scheme);

}  // namespace pmlab
