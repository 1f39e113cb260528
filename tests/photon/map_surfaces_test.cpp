// MapSurfaces against a plain sum of clipped areas over the map's own
// triangles, on both of its search paths: a map of many triangles (the
// Embree point query) and one of few (the loop).
#include "photon/map_surfaces.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "base/clipped_area.h"
#include "photon/partition.h"
#include "photon/photon_map_set.h"
#include "scene/edge_table.h"
#include "scene/embree_scene.h"

#include "mesh_builder.h"

namespace pmlab {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Scene {
  Mesh mesh;
  Partition partition;
  std::vector<Photon> photons;
};

// A 16 x 16 grid of unit quads in z = 0 (512 triangles, one map), a unit
// quad floating above it (2 triangles, its own map), and a wall standing on
// the grid's edge x = 16 (its own map: 90 degrees).
Scene scene() {
  test::Builder b;
  b.grid(16);
  b.quad({8, 8, 3}, {0.5, 0, 0}, {0, 0.5, 0});
  b.quad({16, 8, 2}, {0, 8, 0}, {0, 0, 2});
  Scene s{b.mesh(), {}, {}};
  s.partition = partition_polygons(s.mesh, build_edge_table(s.mesh), {});
  for (uint32_t p = 0; p < s.mesh.polygon_count(); ++p) {  // a photon each: every map exists
    const Vec3f v = s.mesh.positions[s.mesh.indices[s.mesh.polygons[p].first]];
    s.photons.push_back({v, Rgb(1), Vec3f(0, 0, -1), p});
  }
  return s;
}

double plain_sum(const Scene& s, const PhotonMapSet& maps, int map, const Vec3d& x, double r,
                 const SurfaceFilter* f) {
  double sum = 0;
  for (size_t t = 0; t < s.mesh.triangles.size(); ++t) {
    const uint32_t polygon = s.mesh.triangle_polygon[t];
    if (maps.map_of(polygon) != map) continue;
    if (f && dot(Vec3f(s.mesh.normals[polygon]), f->normal) < f->normal_cos) continue;
    const auto& v = s.mesh.triangles[t];
    const Vec3d a(s.mesh.positions[v[0]]), b(s.mesh.positions[v[1]]), c(s.mesh.positions[v[2]]);
    sum += f ? triangle_ball_slab_area(a, b, c, x, r, normalize(Vec3d(f->normal)), f->half_width)
             : triangle_ball_area(a, b, c, x, r);
  }
  return sum;
}

TEST(MapSurfaces, AreaIsTheSumOverTheMapsOwnTriangles) {
  const Scene s = scene();
  ASSERT_EQ(s.partition.maps, 3u);
  const PhotonMapSet maps(s.photons, s.partition.map_of_polygon, s.partition.maps, MapSetParams{});
  const EmbreeScene embree(s.mesh);
  const MapSurfaces surfaces(s.mesh, embree, maps);
  const int grid = maps.map_of(0), floating = maps.map_of(256), wall = maps.map_of(257);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-9, 9), h(-3, 3), rad(0.05f, 6);  // the recentred frame
  size_t nonzero = 0;
  for (int i = 0; i < 400; ++i) {
    const Vec3f x(u(rng), u(rng), h(rng));
    const float r = rad(rng);
    const SurfaceFilter filter{Vec3f(0, 0, 1), 0.1f * r, 0.9f};
    for (int map : {grid, floating, wall})
      for (const SurfaceFilter* f : {static_cast<const SurfaceFilter*>(nullptr), &filter}) {
        const double want = plain_sum(s, maps, map, Vec3d(x), double(r), f);
        const double got = surfaces.area(x, r, map, f);
        EXPECT_NEAR(got, want, 1e-12 * std::max(1.0, want)) << i << " map " << map;
        nonzero += want > 0;
      }
  }
  EXPECT_GT(nonzero, 400u);  // the cases are not all empty
  // Points given in the scene's frame; the mesh is recentred.
  auto at = [&](double x, double y, double z) { return Vec3f(Vec3d(x, y, z) - s.mesh.offset); };
  // Closed forms: a disc inside the grid, and one cut by the wall's map
  // boundary (the grid's edge x = 16: half the disc).
  EXPECT_NEAR(surfaces.area(at(7.3, 8.6, 0), 2, grid, nullptr), kPi * 4, 1e-9 * kPi * 4);
  EXPECT_NEAR(surfaces.area(at(16, 8, 0), 2, grid, nullptr), kPi * 2, 1e-9 * kPi * 2);
  // The wall faces -x or +x, never +z: the normal test drops it whole.
  const SurfaceFilter up{Vec3f(0, 0, 1), 0.2f, 0.9f};
  EXPECT_EQ(surfaces.area(at(16, 8, 0.5), 2, wall, &up), 0.0);
  EXPECT_GT(surfaces.area(at(16, 8, 0.5), 2, wall, nullptr), 0.0);
  EXPECT_EQ(surfaces.area(at(8, 8, 0), 1, -1, nullptr), 0.0);  // no map
}

}  // namespace
}  // namespace pmlab
