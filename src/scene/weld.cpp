#include "scene/weld.h"

#include <cmath>
#include <cstring>
#include <unordered_map>

namespace pmlab {

namespace {
struct CellKey {
  int64_t x, y, z;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct CellHash {
  size_t operator()(const CellKey& k) const {
    uint64_t h = uint64_t(k.x) * 0x9E3779B97F4A7C15ull;
    h ^= uint64_t(k.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= uint64_t(k.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return size_t(h);
  }
};
}  // namespace

std::vector<uint32_t> weld(const std::vector<Vec3d>& positions, double tolerance,
                           uint32_t* representative_count) {
  std::vector<uint32_t> id(positions.size());
  std::vector<uint32_t> rep_of_id;  // representative id -> input index
  // Cells of size `tolerance`: a match lies in the 27 cells around a point.
  // Tolerance 0 uses the exact coordinates as the key.
  const double cell = tolerance > 0 ? tolerance : 1.0;
  const double tol2 = tolerance * tolerance;
  auto key_of = [&](const Vec3d& p) -> CellKey {
    if (tolerance > 0)
      return {int64_t(std::floor(p.x / cell)), int64_t(std::floor(p.y / cell)),
              int64_t(std::floor(p.z / cell))};
    CellKey k;
    const double c[3] = {p.x + 0.0, p.y + 0.0, p.z + 0.0};  // + 0.0 turns -0 into +0
    static_assert(sizeof(double) == sizeof(int64_t));
    std::memcpy(&k.x, &c[0], 8), std::memcpy(&k.y, &c[1], 8), std::memcpy(&k.z, &c[2], 8);
    return k;
  };
  std::unordered_map<CellKey, std::vector<uint32_t>, CellHash> grid;
  grid.reserve(positions.size());
  for (size_t i = 0; i < positions.size(); ++i) {
    const Vec3d& p = positions[i];
    CellKey k = key_of(p);
    int64_t found = -1;
    const int reach = tolerance > 0 ? 1 : 0;
    for (int dx = -reach; dx <= reach && found < 0; ++dx)
      for (int dy = -reach; dy <= reach && found < 0; ++dy)
        for (int dz = -reach; dz <= reach && found < 0; ++dz) {
          auto it = grid.find({k.x + dx, k.y + dy, k.z + dz});
          if (it == grid.end()) continue;
          for (uint32_t r : it->second)
            if (length_squared(positions[rep_of_id[r]] - p) <= tol2) {
              found = r;
              break;
            }
        }
    if (found < 0) {
      found = int64_t(rep_of_id.size());
      rep_of_id.push_back(uint32_t(i));
      grid[k].push_back(uint32_t(found));
    }
    id[i] = uint32_t(found);
  }
  if (representative_count) *representative_count = uint32_t(rep_of_id.size());
  return id;
}

}  // namespace pmlab
