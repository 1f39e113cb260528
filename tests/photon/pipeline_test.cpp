// The whole pipeline on scenes with known answers: trace -> partition ->
// maps -> estimate (-> precompute -> render).
#include <gtest/gtest.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>

#include <cmath>

#include "base/image.h"
#include "photon/irradiance.h"
#include "photon/partition.h"
#include "photon/photon_map_set.h"
#include "photon/photon_tracer.h"
#include "photon/precompute.h"
#include "photon/render.h"
#include "scene/edge_table.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"

namespace pmlab {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Traced {
  Scene scene;
  std::unique_ptr<EmbreeScene> embree;
  TraceResult traced;
  Partition partition;
};

std::unique_ptr<Traced> trace(const std::string& spec, size_t photons, uint64_t seed = 1) {
  auto t = std::make_unique<Traced>();
  t->scene = load_scene(spec);
  t->embree = std::make_unique<EmbreeScene>(t->scene.mesh);
  TraceParams tp;
  tp.photons = photons;
  tp.seed = seed;
  t->traced = trace_photons(t->scene.mesh, *t->embree, tp);
  t->partition = partition_polygons(t->scene.mesh, build_edge_table(t->scene.mesh), {});
  return t;
}

PhotonMapSet maps_of(const Traced& t, MapMode mode, const std::string& index) {
  MapSetParams p;
  p.mode = mode;
  p.index = index;
  return PhotonMapSet(t.traced.photons, t.partition.map_of_polygon, t.partition.maps, p);
}

// Interior points of every face of the furnace cube: a 5 x 5 grid over the
// middle 60 %, at least one search radius from the edges.
std::vector<SurfaceQuery> furnace_queries(const Mesh& mesh) {
  std::vector<SurfaceQuery> q;
  for (uint32_t f = 0; f < 6; ++f) {
    Vec3f n(mesh.normals[f]);
    int axis = f / 2;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) {
        Vec3f p;
        p[axis] = -n[axis] * 0.5f;
        p[(axis + 1) % 3] = 0.6f * (float(i) / 4 - 0.5f);
        p[(axis + 2) % 3] = 0.6f * (float(j) / 4 - 0.5f);
        q.push_back({p, n, f});
      }
  }
  return q;
}

// The furnace criterion: the mean indirect irradiance over interior
// points of each face within 2 % of pi Le rho / (1 - rho), at 1e6 photons,
// k = 500, disc area, every exact back end, both modes.
TEST(Pipeline, FurnaceIrradianceEveryExactBackEndBothModes) {
  auto t = trace("furnace:le=1,rho=0.5", 1000000);
  const double expected = kPi * 1 * 0.5 / (1 - 0.5);
  const std::vector<SurfaceQuery> queries = furnace_queries(t->scene.mesh);
  EstimateParams ep;
  ep.k = 500;
  ep.max_dist = 0.1f;
  for (MapMode mode : {MapMode::single, MapMode::topology}) {
    for (const char* index : {"brute", "jensen", "nanoflann", "flann-single", "embree"}) {
      PhotonMapSet maps = maps_of(*t, mode, index);
      IrradianceEstimator est(maps, ep);
      EstimateScratch s;
      QueryStats st;
      for (uint32_t f = 0; f < 6; ++f) {
        double sum = 0;
        for (size_t i = 0; i < 25; ++i)
          sum += est.estimate(queries[25 * f + i], s, st).irradiance.g;
        EXPECT_NEAR(sum / 25 / expected, 1.0, 0.02)
            << map_mode_name(mode) << " " << index << " face " << f;
      }
    }
  }
}

TEST(Pipeline, SameIrradianceWithOneAndTwoThreads) {
  std::vector<Rgb> results[2];
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    auto t = trace("cornell", 50000, 3);
    PhotonMapSet maps = maps_of(*t, MapMode::topology, "jensen");
    EstimateParams ep;
    ep.max_dist = 50;
    IrradianceEstimator est(maps, ep);
    PrecomputedIrradiance pre(est, t->scene.mesh, PrecomputeParams{});
    EstimateScratch s;
    QueryStats st;
    const Mesh& mesh = t->scene.mesh;
    // Floor, walls, the short block's top: a point each (the ceiling's centre lies
    // in the light's shadow).
    for (uint32_t poly : {0u, 2u, 3u, 4u, 5u}) {
      Vec3f c{};
      const Polygon& pg = mesh.polygons[poly];
      for (uint32_t v = 0; v < pg.count; ++v) c += mesh.positions[mesh.indices[pg.first + v]];
      SurfaceQuery q{c / float(pg.count), Vec3f(mesh.normals[poly]), poly};
      results[threads - 1].push_back(est.estimate(q, s, st).irradiance);
      results[threads - 1].push_back(pre.lookup(q, s.found, st).irradiance);
    }
  }
  EXPECT_EQ(results[0], results[1]);
  for (const Rgb& e : results[0]) EXPECT_GT(e.g, 0);
}

// Single and topology differ near corners (leaking, the disc filter) and by
// noise elsewhere: the images of cornell agree within an RMSE of 10 % of the
// mean pixel value.
TEST(Pipeline, SingleAndTopologyImagesOfCornellAgree) {
  auto t = trace("cornell", 100000);
  EstimateParams ep;
  ep.max_dist = 0.05f * float(length(t->scene.mesh.bbox_max - t->scene.mesh.bbox_min));
  RenderParams rp;
  rp.width = 64, rp.height = 64, rp.samples = 1, rp.light_samples = 2;
  Image images[2];
  for (MapMode mode : {MapMode::single, MapMode::topology}) {
    PhotonMapSet maps = maps_of(*t, mode, "jensen");
    IrradianceEstimator est(maps, ep);
    PrecomputedIrradiance pre(est, t->scene.mesh, PrecomputeParams{});
    tbb::enumerable_thread_specific<std::vector<Neighbor>> scratch;
    IrradianceLookup lookup = [&](const SurfacePoint& x) {
      QueryStats st;
      return pre.lookup({x.position, x.normal, x.polygon}, scratch.local(), st).irradiance;
    };
    images[mode == MapMode::topology] =
        render(t->scene.mesh, *t->embree, *t->scene.camera, rp, lookup, maps.map_of_polygon());
  }
  double mean = 0;
  for (const Rgb& p : images[1].pixels) mean += (p.r + p.g + p.b) / 3;
  mean /= double(images[1].pixels.size());
  double e = rmse(images[0], images[1]);
  std::printf("cornell 64 x 64: mean %.4g, RMSE single vs topology %.4g (%.1f %%)\n", mean, e,
              100 * e / mean);
  EXPECT_GT(mean, 0);
  EXPECT_LT(e, 0.10 * mean);
}

}  // namespace
}  // namespace pmlab
