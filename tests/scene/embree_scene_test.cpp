// Embree hits report the polygon that was hit, from many threads at once.
#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <set>

#include "base/error.h"
#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"
#include "test_util.h"

namespace pmlab {
namespace {

TEST(EmbreeScene, RaysFromCentreHitTheFaceTheyPointAt) {
  Scene scene = load_scene("furnace");  // a cube; its faces' normals point inward
  const Mesh& mesh = scene.mesh;
  EmbreeScene rt(mesh);
  for (uint32_t p = 0; p < mesh.polygon_count(); ++p) {
    Vec3f towards = -Vec3f(mesh.normals[p]);  // from the centre to face p
    auto hit = rt.intersect(Vec3f(0, 0, 0), towards);
    ASSERT_TRUE(hit);
    EXPECT_EQ(hit->polygon, p);
    EXPECT_NEAR(hit->t, 0.5f, 1e-6f);
    EXPECT_NEAR(length(hit->point - towards * 0.5f), 0, 1e-6f);
    EXPECT_EQ(hit->normal, Vec3f(mesh.normals[p]));
    EXPECT_TRUE(rt.occluded(Vec3f(0, 0, 0), towards, 0, 1));
    EXPECT_FALSE(rt.occluded(Vec3f(0, 0, 0), towards, 0, 0.4f));
    EXPECT_FALSE(rt.intersect(Vec3f(0, 0, 0), towards, 0, 0.4f));
  }
}

TEST(EmbreeScene, ConcurrentQueriesAgree) {
  Scene scene = load_scene("cornell");
  EmbreeScene rt(scene.mesh);
  // Rays straight down from a grid under the ceiling, clear of the slanted red
  // wall: each hits the floor or a block top.
  const int n = 64;
  std::vector<int> polygon(n * n, -1);
  tbb::parallel_for(0, n * n, [&](int i) {
    Vec3d world(10 + 530.0 * (i % n + 0.5) / n, 540, 10 + 540.0 * (i / n + 0.5) / n);
    auto hit = rt.intersect(Vec3f(world - scene.mesh.offset), Vec3f(0, -1, 0));
    if (hit) polygon[i] = int(hit->polygon);
  });
  std::vector<int> serial(n * n, -1);
  for (int i = 0; i < n * n; ++i) {
    Vec3d world(10 + 530.0 * (i % n + 0.5) / n, 540, 10 + 540.0 * (i / n + 0.5) / n);
    auto hit = rt.intersect(Vec3f(world - scene.mesh.offset), Vec3f(0, -1, 0));
    if (hit) serial[i] = int(hit->polygon);
  }
  EXPECT_EQ(polygon, serial);
  std::set<std::string> groups;
  for (int p : polygon) {
    ASSERT_GE(p, 0);
    groups.insert(scene.mesh.groups[scene.mesh.polygons[p].group]);
  }
  EXPECT_EQ(groups.size(), 3u);  // floor, the short block's top, the tall block's top
  EXPECT_EQ(groups.count("floor"), 1u);
}

TEST(EmbreeScene, EmptyMeshHasNoHits) {
  Mesh empty;
  EmbreeScene rt(empty);
  EXPECT_FALSE(rt.intersect(Vec3f(0, 0, 0), Vec3f(0, 0, 1)));
  EXPECT_FALSE(rt.occluded(Vec3f(0, 0, 0), Vec3f(0, 0, 1)));
}

// Embree asserts on a ray whose origin has a coordinate beyond +-1.844e18
// and aborts the process: scenes and cameras beyond that are refused with a
// message instead (the first case was found by fuzz/reference_csv_fuzz).
TEST(EmbreeScene, ScenesAndCamerasBeyondItsRangeAreRefused) {
  const std::string far =
      test::write_file("range/far.obj", "v -1e18 0 0\nv 1e18 0 0\nv 0 1 0\nf 1 2 3\n");
  try {
    load_scene(far);
    ADD_FAILURE() << "a scene 2e18 wide was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("far.obj: the geometry reaches 1e+18 from its centre"),
              std::string::npos)
        << e.what();
  }
  // Far from the origin but small is fine: the mesh is recentred.
  const std::string offset = test::write_file(
      "range/offset.obj", "v 1e20 0 0\nv 1.00001e20 0 0\nv 1e20 1e15 0\nf 1 2 3\n");
  EXPECT_NO_THROW(load_scene(offset));

  Camera camera;
  camera.eye = {0, 0, 1e19};
  EXPECT_THROW(CameraRays(camera, Vec3d(0, 0, 0), 4, 4), UsageError);
  camera.eye = {0, 0, 1e18};
  EXPECT_NO_THROW(CameraRays(camera, Vec3d(0, 0, 0), 4, 4));
}

}  // namespace
}  // namespace pmlab
