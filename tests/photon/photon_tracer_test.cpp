// The photon tracer: deterministic whatever the threads, stops at a path
// boundary, conserves energy in the furnace, and puts every photon where the
// geometry says it can be.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "base/error.h"
#include "base/rng.h"
#include "photon/photon_tracer.h"
#include "scene/builtin_scenes.h"
#include "scene/polygon_soup.h"
#include "scene/scene.h"
#include "trace_checks.h"

namespace pmlab {
namespace {

constexpr double kPi = 3.14159265358979323846;

TraceResult trace(const Scene& scene, const TraceParams& params, size_t threads = 0) {
  std::unique_ptr<tbb::global_control> limit;
  if (threads)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  threads);
  EmbreeScene embree(scene.mesh);
  return trace_photons(scene.mesh, embree, params);
}

TraceParams params_for(size_t photons, uint64_t seed = 1, MapKind map = MapKind::indirect) {
  TraceParams p;
  p.photons = photons;
  p.seed = seed;
  p.map = map;
  return p;
}

double mean(const Rgb& c) {
  return (double(c.r) + double(c.g) + double(c.b)) / 3;
}

// Signed distance of p to the plane of its polygon.
double plane_distance(const Mesh& mesh, const Photon& p) {
  const Vec3d v0(mesh.positions[mesh.indices[mesh.polygons[p.polygon].first]]);
  return dot(Vec3d(p.position) - v0, mesh.normals[p.polygon]);
}

// Distance of p to the nearest plane of its polygon's triangles (the Cornell
// box's quads are not quite planar).
double triangle_plane_distance(const Mesh& mesh, const Photon& p) {
  double best = INFINITY;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (mesh.triangle_polygon[t] != p.polygon) continue;
    const auto& tri = mesh.triangles[t];
    const Vec3d a(mesh.positions[tri[0]]), b(mesh.positions[tri[1]]), c(mesh.positions[tri[2]]);
    const Vec3d n = normalize(cross(b - a, c - a));
    best = std::min(best, std::abs(dot(Vec3d(p.position) - a, n)));
  }
  return best;
}

TEST(Rng, UniformInUnitIntervalAndStreamsReproducible) {
  Rng a(7, 3), b(7, 3), c(7, 4), d(8, 3);
  double sum = 0;
  bool differs_c = false, differs_d = false;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const float u = a.uniform();
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    EXPECT_EQ(u, b.uniform());
    differs_c |= u != c.uniform();
    differs_d |= u != d.uniform();
    sum += u;
  }
  EXPECT_TRUE(differs_c);
  EXPECT_TRUE(differs_d);
  EXPECT_NEAR(sum / n, 0.5, 0.005);  // 1/sqrt(12 n) ~ 0.0009
}

TEST(PhotonTracer, SameSeedSamePhotonsWithOneOrTwoThreadsAndAnyBatch) {
  Scene scene = load_scene("cornell");
  TraceParams p = params_for(20000);
  TraceResult one = trace(scene, p, 1);
  TraceResult two = trace(scene, p, 2);
  p.batch = 100;  // other rounds and batch boundaries, the same paths
  TraceResult small_batches = trace(scene, p, 2);
  ASSERT_GE(one.photons.size(), 20000u);
  EXPECT_TRUE(test::same_photons(one.photons, two.photons));
  EXPECT_TRUE(test::same_photons(one.photons, small_batches.photons));
  test::expect_same_trace_stats(one.stats, two.stats);
  test::expect_same_trace_stats(one.stats, small_batches.stats);
}

// On two threads a batch traced while an earlier one is unmerged stores into
// its own buffer, copied by the merge; one traced after stores straight into
// the result and stops at the count itself. Batches of a few paths mix the
// two many times, also at the path that completes the count.
TEST(PhotonTracer, TwoThreadsWithTinyBatchesSamePhotonsAsOne) {
  Scene scene = load_scene("room");
  TraceParams p = params_for(3001, 3, MapKind::global);
  p.max_depth = 4;
  TraceResult one = trace(scene, p, 1);
  ASSERT_GE(one.photons.size(), 3001u);
  for (uint32_t batch : {1u, 3u, 16u}) {
    p.batch = batch;
    TraceResult two = trace(scene, p, 2);
    EXPECT_TRUE(test::same_photons(one.photons, two.photons)) << batch;
    test::expect_same_trace_stats(one.stats, two.stats);
  }
}

TEST(PhotonTracer, DifferentSeedsDiffer) {
  Scene scene = load_scene("cornell");
  TraceResult a = trace(scene, params_for(2000, 1));
  TraceResult b = trace(scene, params_for(2000, 2));
  ASSERT_GE(b.photons.size(), 2000u);
  size_t same = 0;
  for (size_t i = 0; i < 2000; ++i)
    same += std::memcmp(&a.photons[i], &b.photons[i], sizeof(Photon)) == 0;
  EXPECT_EQ(same, 0u);
}

TEST(PhotonTracer, StopsAtThePathThatCompletesTheCount) {
  Scene scene = load_scene("room");
  TraceResult a = trace(scene, params_for(5000));
  const TraceStats& s = a.stats;
  ASSERT_GE(s.stored, 5000u);
  EXPECT_EQ(s.stored, a.photons.size());
  // Asking for exactly what was stored ends at the same path...
  TraceResult same = trace(scene, params_for(size_t(s.stored)));
  EXPECT_EQ(same.stats.emitted, s.emitted);
  EXPECT_EQ(same.stats.stored, s.stored);
  // ...one more needs at least one more path, whose photons follow in order.
  TraceResult more = trace(scene, params_for(size_t(s.stored) + 1));
  EXPECT_GT(more.stats.emitted, s.emitted);
  ASSERT_GT(more.photons.size(), a.photons.size());
  // Powers are normalised by the emitted count: compare the unnormalised ones.
  const float ratio = float(double(more.stats.emitted) / double(s.emitted));
  for (size_t i = 0; i < a.photons.size(); ++i) {
    ASSERT_EQ(more.photons[i].position, a.photons[i].position) << i;
    ASSERT_EQ(more.photons[i].polygon, a.photons[i].polygon) << i;
    ASSERT_NEAR(more.photons[i].power.r * ratio, a.photons[i].power.r,
                1e-5f * a.photons[i].power.r);
  }
}

TEST(PhotonTracer, FurnaceStoredIndirectPowerIsPhiRhoOverOneMinusRho) {
  // Each path stores a geometric number of photons (mean 1, variance 2), so
  // the relative standard error at 6e5 paths is sqrt(2 / 6e5) = 0.18 %.
  Scene scene = load_scene("furnace:le=1,rho=0.5");
  TraceResult r = trace(scene, params_for(600000));
  const double phi = 6 * kPi;
  EXPECT_NEAR(mean(r.stats.emitted_power), phi, 1e-4 * phi);
  EXPECT_EQ(r.stats.escaped, 0u);
  EXPECT_EQ(r.stats.depth_capped, 0u);
  EXPECT_NEAR(mean(r.stats.stored_power), phi * 0.5 / (1 - 0.5), 0.005 * phi);
  // Grey albedo 0.5 survives with p = 0.5: every photon carries phi / emitted.
  const float each = float(phi / double(r.stats.emitted));
  EXPECT_NEAR(r.photons.front().power.g, each, 1e-5f * each);
  EXPECT_NEAR(r.photons.back().power.b, each, 1e-5f * each);
}

TEST(PhotonTracer, FurnaceGlobalMapAlsoStoresDirectHits) {
  Scene scene = load_scene("furnace:le=1,rho=0.5");
  TraceResult r = trace(scene, params_for(600000, 1, MapKind::global));
  const double phi = 6 * kPi;
  EXPECT_NEAR(mean(r.stats.stored_power), phi / (1 - 0.5), 0.005 * phi);
  // A closed box: every path stores its direct hit, and rays = photons.
  EXPECT_EQ(r.stats.rays, r.stats.stored);
}

TEST(PhotonTracer, LightsAreChosenInProportionToTheirPower) {
  // The furnace cube, black, lit only by x_min (radiance 1) and x_max (3):
  // a quarter of the direct hits travel towards +x, and each carries the
  // total power / emitted whichever light it left.
  BuiltinScene cube = make_builtin("furnace");
  PolygonSoup& soup = cube.soup;
  soup.materials[0].albedo = Rgb(0);
  soup.materials[0].emission = Rgb(0);
  Material dim, bright;
  dim.name = "dim", dim.albedo = Rgb(0), dim.emission = Rgb(1);
  bright.name = "bright", bright.albedo = Rgb(0), bright.emission = Rgb(3);
  soup.materials.push_back(dim);
  soup.materials.push_back(bright);
  soup.material[0] = 1;  // x_min
  soup.material[1] = 2;  // x_max
  Mesh mesh = build_mesh(soup);
  EmbreeScene embree(mesh);
  TraceParams p = params_for(40000, 1, MapKind::global);
  p.max_depth = 0;
  TraceResult r = trace_photons(mesh, embree, p);
  EXPECT_EQ(r.stats.stored, r.stats.emitted);  // closed: one direct hit per path
  size_t towards_plus_x = 0;
  for (const Photon& ph : r.photons) towards_plus_x += ph.direction.x > 0;
  // Binomial: sd = sqrt(0.25 * 0.75 / 40000) = 0.0022.
  EXPECT_NEAR(double(towards_plus_x) / double(r.photons.size()), 0.25, 0.01);
  const double phi = 4 * kPi;  // pi * area 1 * (1 + 3)
  EXPECT_NEAR(mean(r.stats.emitted_power), phi, 1e-5 * phi);
  EXPECT_NEAR(mean(r.stats.stored_power), phi, 1e-4 * phi);
  EXPECT_FLOAT_EQ(r.photons.front().power.r, float(phi / double(r.stats.emitted)));
}

TEST(PhotonTracer, FurnacePhotonsLieOnTheirPolygonsAndArriveAtTheFront) {
  Scene scene = load_scene("furnace:le=1,rho=0.7");
  const Mesh& mesh = scene.mesh;
  TraceResult r = trace(scene, params_for(50000, 3, MapKind::global));
  const double diagonal = length(mesh.bbox_max - mesh.bbox_min);
  for (const Photon& p : r.photons) {
    ASSERT_LT(p.polygon, mesh.polygon_count());
    ASSERT_LT(std::abs(plane_distance(mesh, p)), 1e-6 * diagonal);
    for (int a = 0; a < 3; ++a) ASSERT_LE(std::abs(p.position[a]), 0.5f + 1e-6f);
    ASSERT_NEAR(length(p.direction), 1.0f, 1e-5f);
    ASSERT_LT(dot(p.direction, Vec3f(mesh.normals[p.polygon])), 0);
    ASSERT_TRUE(p.power.isfinite());
    ASSERT_GT(p.power.min_component(), 0);
  }
}

TEST(PhotonTracer, AlbedoOneEndsThroughTheDepthCap) {
  SceneOptions white;
  white.albedo_scale = 2;  // rho 0.5 -> 1: nothing is ever absorbed
  Scene scene = load_scene("furnace:le=1,rho=0.5", white);
  TraceParams p = params_for(1000);
  p.max_depth = 5;
  TraceResult r = trace(scene, p);
  const TraceStats& s = r.stats;
  EXPECT_EQ(s.depth_capped, s.emitted);  // every path is cut
  EXPECT_EQ(s.escaped, 0u);
  EXPECT_EQ(s.rays, s.emitted * 6);    // the emission ray and 5 bounces
  EXPECT_EQ(s.stored, s.emitted * 5);  // every hit after the first
  const double phi = 6 * kPi;
  EXPECT_NEAR(mean(s.stored_power), 5 * phi, 1e-4 * phi);
}

TEST(PhotonTracer, CornellDirectHitsComeDownFromTheLightOntoFrontSides) {
  Scene scene = load_scene("cornell");
  const Mesh& mesh = scene.mesh;
  TraceParams p = params_for(20000, 1, MapKind::global);
  p.max_depth = 0;  // direct hits only
  TraceResult r = trace(scene, p);
  const TraceStats& s = r.stats;
  EXPECT_EQ(s.stored + s.escaped, s.emitted);  // each path: one hit, or out of the open front
  EXPECT_GT(s.escaped, 0u);
  EXPECT_EQ(s.rays, s.emitted);
  const float light_y = float(548.0 - mesh.offset.y);
  for (const Photon& ph : r.photons) {
    ASSERT_NE(ph.polygon, 1u);   // the ceiling is above the light
    ASSERT_NE(ph.polygon, 15u);  // the light is flat
    ASSERT_LT(ph.direction.y, 0);
    ASSERT_LT(ph.position.y, light_y);
    ASSERT_LT(dot(ph.direction, Vec3f(mesh.normals[ph.polygon])), 0);
  }
  // Each carries phi / emitted, so the stored power is the light's share
  // that does not escape.
  const double phi = mean(s.emitted_power);
  EXPECT_NEAR(mean(s.stored_power), phi * double(s.stored) / double(s.emitted), 1e-4 * phi);
}

TEST(PhotonTracer, CornellBackSideHitsOnlyInTheGapAboveTheLight) {
  // The box is open at the front and its blocks are closed by the floor, so
  // light reaches the back of a polygon only in the 0.8 mm gap between the
  // light (y = 548.0, facing down) and the ceiling (y = 548.8).
  Scene scene = load_scene("cornell");
  const Mesh& mesh = scene.mesh;
  TraceResult r = trace(scene, params_for(100000));
  EXPECT_GT(r.stats.escaped, 0u);
  const double diagonal = length(mesh.bbox_max - mesh.bbox_min);
  const float light_y = float(548.0 - mesh.offset.y);
  for (const Photon& ph : r.photons) {
    ASSERT_LT(triangle_plane_distance(mesh, ph), 1e-6 * diagonal);
    if (dot(ph.direction, Vec3f(mesh.normals[ph.polygon])) < 0) continue;
    ASSERT_EQ(ph.polygon, 15u);
    ASSERT_LT(ph.direction.y, 0);  // down from the ceiling onto the light's top
    ASSERT_NEAR(ph.position.y, light_y, 1e-3f);
  }
}

TEST(PhotonTracer, RoomIsClosed) {
  // Nothing escapes from the closed room and every photon arrives at a front
  // side: a ray origin offset too small or too large would show here.
  Scene scene = load_scene("room");
  const Mesh& mesh = scene.mesh;
  TraceResult r = trace(scene, params_for(100000));
  EXPECT_EQ(r.stats.escaped, 0u);
  for (const Photon& ph : r.photons)
    ASSERT_LT(dot(ph.direction, Vec3f(mesh.normals[ph.polygon])), 0) << ph.polygon;
}

TEST(PhotonTracer, BadParametersAreUsageErrors) {
  Scene scene = load_scene("furnace");
  EmbreeScene embree(scene.mesh);
  auto expect_usage = [&](TraceParams p, const std::string& param) {
    try {
      trace_photons(scene.mesh, embree, p);
      ADD_FAILURE() << "no error for " << param;
    } catch (const ParamError& e) {  // the CLI names the flag: --max-depth
      EXPECT_EQ(e.param(), param) << e.what();
    }
  };
  TraceParams p;
  p.photons = 0;
  expect_usage(p, "photons");
  p = {};
  p.max_depth = -1;
  expect_usage(p, "max_depth");
  p = {};
  p.max_depth = 0;  // the indirect map needs a bounce
  expect_usage(p, "max_depth");
  p = {};
  p.batch = 0;
  expect_usage(p, "batch");
  EXPECT_EQ(parse_map_kind("global"), MapKind::global);
  EXPECT_THROW(parse_map_kind("direct"), UsageError);
}

TEST(PhotonTracer, LightFacingAwayFromEverythingIsAnInputError) {
  // A light facing up over a floor: every path escapes, nothing is ever stored.
  PolygonSoup soup;
  Material lamp;
  lamp.name = "lamp";
  lamp.emission = Rgb(1);
  soup.materials.push_back(lamp);
  soup.materials.push_back(Material{});
  const uint32_t g = soup.group_id("all");
  auto quad = [&](double y, bool up, uint32_t material) {
    std::vector<uint32_t> v;
    for (auto [x, z] : {std::pair{0, 0}, {0, 1}, {1, 1}, {1, 0}})
      v.push_back(soup.add_vertex({double(x), y, double(z)}));
    if (!up) std::swap(v[1], v[3]);
    soup.add_polygon(v, material, g);
  };
  quad(1, true, 0);
  quad(0, true, 1);
  Mesh mesh = build_mesh(soup);
  ASSERT_GT(mesh.normals[0].y, 0);
  EmbreeScene embree(mesh);
  TraceParams p = params_for(10, 1, MapKind::global);
  try {
    trace_photons(mesh, embree, p);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no photon stored"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pmlab
