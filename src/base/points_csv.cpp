#include "base/points_csv.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>

#include "base/csv.h"
#include "base/error.h"
#include "base/parse_integer.h"

namespace pmlab {

namespace {

uint64_t splitmix64_at(uint64_t seed, uint64_t i) {
  uint64_t z = seed + (i + 1) * 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

float unit_float(uint64_t bits) {
  return float(bits >> 40) * 0x1p-24f;
}

}  // namespace

std::vector<Vec3f> read_points_csv(const std::string& path) {
  CsvReader csv(path);
  const size_t cols[3] = {csv.column("x"), csv.column("y"), csv.column("z")};
  std::vector<Vec3f> points;
  while (csv.next()) {
    Vec3f p;
    for (int c = 0; c < 3; ++c) {
      double d = csv.number(cols[c]);
      if (!std::isfinite(float(d)))
        throw InputError(located(path, csv.line(),
                                 "column '" + csv.columns()[cols[c]] + "': " + csv.text(cols[c]) +
                                     " is outside float range"));
      p[c] = float(d);
    }
    points.push_back(p);
  }
  if (points.empty()) throw InputError(path + ": no points after the header");
  if (points.size() > std::numeric_limits<uint32_t>::max())
    throw InputError(path + ": more points than 32-bit ids can name");
  return points;
}

std::vector<Vec3f> random_points(size_t n, uint64_t seed) {
  std::vector<Vec3f> points(n);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    for (int c = 0; c < 3; ++c) points[i][c] = unit_float(splitmix64_at(seed, 3 * i + c));
  });
  return points;
}

std::optional<RandomSource> parse_counted_source(const std::string& source,
                                                 const std::string& scheme) {
  const std::string prefix = scheme + ":";
  if (source.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  const std::string rest = source.substr(prefix.size());
  const size_t colon = rest.find(':');
  uint64_t n = 0;
  if (!parse_unsigned(rest.substr(0, colon), 1, kMaxPoints, &n).empty())
    throw UsageError("'" + source + "': " + scheme + ":N[:seed] needs an integer N in 1.." +
                     std::to_string(kMaxPoints));
  RandomSource r;
  r.n = size_t(n);
  if (colon != std::string::npos) {
    uint64_t seed = 0;
    if (!parse_unsigned(rest.substr(colon + 1), 0, UINT64_MAX, &seed).empty())
      throw UsageError("'" + source + "': " + scheme + ":N[:seed] needs a seed in 0..2^64-1");
    r.seed = seed;
  }
  return r;
}

std::optional<RandomSource> parse_random_source(const std::string& source) {
  return parse_counted_source(source, "random");
}

}  // namespace pmlab
