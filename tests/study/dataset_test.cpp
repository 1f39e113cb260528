// Data-set sources (study/dataset.h): the grammar and its refusals, photons:
// as the tracer stores them, surface: on the scene's surfaces.
#include "study/dataset.h"

#include <gtest/gtest.h>

#include "base/error.h"
#include "photon/pipeline.h"
#include "photon/surface_queries.h"
#include "scene/surface_area.h"

namespace pmlab {
namespace {

TEST(Dataset, ParsesEverySchemeAndPaths) {
  PointSource s = parse_point_source("photons:1000");
  EXPECT_EQ(s.kind, SourceKind::photons);
  EXPECT_EQ(s.n, 1000u);
  EXPECT_FALSE(s.seed);
  EXPECT_TRUE(s.needs_scene());
  s = parse_point_source("surface:5:18446744073709551615");
  EXPECT_EQ(s.kind, SourceKind::surface);
  EXPECT_EQ(s.n, 5u);
  EXPECT_EQ(*s.seed, UINT64_MAX);
  s = parse_point_source("random:7:3");
  EXPECT_EQ(s.kind, SourceKind::random);
  EXPECT_FALSE(s.needs_scene());
  EXPECT_EQ(*s.seed, 3u);
  for (const char* path : {"points.csv", "./foo:1", "dir/a:b.csv", "a.b:1", ":x"}) {
    s = parse_point_source(path);
    EXPECT_EQ(s.kind, SourceKind::file) << path;
    EXPECT_EQ(s.text, path);
    EXPECT_EQ(s.n, 0u);
  }
  EXPECT_EQ(parse_point_source("photons:1e3").n, 1000u);  // as random:N and --photons read N
  EXPECT_EQ(default_source_seed(SourceKind::photons), TraceParams{}.seed);
  EXPECT_EQ(default_source_seed(SourceKind::surface), kSurfaceQuerySeed);
}

TEST(Dataset, RefusesBadCountsSeedsAndSchemes) {
  auto message = [](const std::string& text) {
    try {
      parse_point_source(text);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  for (const char* bad :
       {"photons:0", "photons:1000000001", "photons:", "photons:x", "surface:-1", "photons:1.5"})
    EXPECT_NE(message(bad).find("needs an integer N in 1..1000000000"), std::string::npos) << bad;
  for (const char* bad : {"photons:10:", "surface:10:x", "photons:10:-1", "surface:10:1:2"})
    EXPECT_NE(message(bad).find("needs a seed in 0..2^64-1"), std::string::npos) << bad;
  EXPECT_NE(message("photon:10").find("unknown point source 'photon:'"), std::string::npos);
  EXPECT_NE(message("uniform:10").find("./uniform:10 names a file"), std::string::npos);
}

TEST(Dataset, PhotonsAreTheTracersStoredPhotons) {
  const auto scene = load_data_scene("cornell");
  TraceParams trace;
  trace.photons = 3000;
  trace.seed = 9;
  const TraceResult traced = trace_checked(scene->scene, *scene->embree, trace, 0, "test");
  ASSERT_GE(traced.photons.size(), 3000u);
  const PointSource source = parse_point_source("photons:3000:9");
  const std::vector<Vec3f> points = load_point_source(source, 1, scene.get());
  ASSERT_EQ(points.size(), 3000u);  // exactly N, the first N stored
  for (size_t i = 0; i < points.size(); ++i) ASSERT_EQ(points[i], traced.photons[i].position) << i;
  // Another seed traces other photons; the default is trace's.
  EXPECT_NE(photon_positions(*scene, 10, 1, 0, "x")[0], points[0]);
  EXPECT_EQ(load_point_source(parse_point_source("photons:10"), 1, scene.get()),
            photon_positions(*scene, 10, TraceParams{}.seed, 0, "x"));
}

TEST(Dataset, SurfacePointsLieOnTheScenesSurfaces) {
  const auto scene = load_data_scene("room");
  const Mesh& mesh = scene->scene.mesh;
  const std::vector<Vec3f> points =
      load_point_source(parse_point_source("surface:500:4"), 1, scene.get());
  const std::vector<SurfaceQuery> queries = sample_surface_queries(mesh, 500, 4);
  ASSERT_EQ(points.size(), 500u);
  const double diagonal = length(Vec3d(mesh.bbox_max - mesh.bbox_min));
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(points[i], queries[i].position);
    EXPECT_TRUE(queryable(mesh, queries[i].polygon));
    EXPECT_LT(distance_to_polygon(mesh, queries[i].polygon, Vec3d(points[i])), 1e-6 * diagonal)
        << i;
  }
  // The default seed is the scene sweep's: its queries are these.
  EXPECT_EQ(load_point_source(parse_point_source("surface:20"), 1, scene.get()),
            surface_points(*scene, 20, kSurfaceQuerySeed));
}

TEST(Dataset, TracingIsRefusedWithTheEstimateWhenItCannotFit) {
  const auto scene = load_data_scene("cornell");
  try {
    photon_positions(*scene, 1000000000, 1, 1000000, "--points photons:1000000000");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--points photons:1000000000"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pmlab
