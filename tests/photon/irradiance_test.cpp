// The photon map set, Jensen's estimate and Christensen's precomputation on
// synthetic photons of known density, so that every expected value is exact.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <numeric>
#include <random>

#include "base/error.h"
#include "base/morton.h"
#include "estimate_helpers.h"
#include "indexes/registry.h"
#include "photon/irradiance.h"
#include "photon/photon_map_set.h"
#include "photon/precompute.h"
#include "scene/scene.h"

namespace pmlab {
namespace {

constexpr double kPi = 3.14159265358979323846;

using test::cube_photons;
using test::face_estimates;
using test::face_query;
using test::mean_estimate;
using test::one_partition_per_polygon;

struct Cube {
  Scene scene = load_scene("furnace");
  const Mesh& mesh = scene.mesh;
  std::vector<Photon> photons = cube_photons(mesh, 20000, 1e-4f, 7);  // E = 2 on every face
  std::vector<int32_t> partition = one_partition_per_polygon(6);
};

TEST(PhotonMapSet, ModesMakeTheMapsTheyPromise) {
  Cube c;
  MapSetParams p;
  p.mode = MapMode::single;
  PhotonMapSet single(c.photons, c.partition, 6, p);
  ASSERT_EQ(single.maps(), 1u);
  EXPECT_TRUE(single.map(0).shared);
  EXPECT_EQ(single.photons(), c.photons.size());
  for (uint32_t f = 0; f < 6; ++f) EXPECT_EQ(single.map_of(f), 0);

  p.mode = MapMode::topology;
  PhotonMapSet topo(c.photons, c.partition, 6, p);
  ASSERT_EQ(topo.maps(), 6u);
  for (uint32_t f = 0; f < 6; ++f) {
    EXPECT_FALSE(topo.map(topo.map_of(f)).shared);
    EXPECT_EQ(topo.map(topo.map_of(f)).size(), 20000u);
  }
  // Every map holds its photons in Morton order of their positions, ties in
  // tracer order (a sorted map is its own Morton order), each row the photon
  // its tracer index names.
  for (const PhotonMapSet* set : {&single, &topo})
    for (size_t m = 0; m < set->maps(); ++m) {
      const PhotonMap& map = set->map(m);
      std::vector<uint32_t> identity(map.size());
      std::iota(identity.begin(), identity.end(), 0u);
      EXPECT_EQ(morton_order(map.positions.data(), map.size()), identity) << "map " << m;
      EXPECT_FALSE(std::is_sorted(map.photon.begin(), map.photon.end())) << "map " << m;
      std::vector<uint8_t> seen(c.photons.size(), 0);
      for (size_t r = 0; r < map.size(); ++r) {
        const Photon& ph = c.photons[map.photon[r]];
        ASSERT_FALSE(seen[map.photon[r]]++) << "map " << m << " row " << r;
        ASSERT_EQ(set->map_of(ph.polygon), int(m));
        ASSERT_EQ(map.positions[r], ph.position);
        ASSERT_EQ(map.power[r], ph.power);
        ASSERT_EQ(map.direction[r], ph.direction);
        ASSERT_EQ(map.polygon[r], ph.polygon);
      }
    }
}

TEST(PhotonMapSet, AutoSharesSmallPartitionsAndSaysWhy) {
  Cube c;
  // Faces 4 and 5 get only 100 photons each.
  std::vector<Photon> photons;
  size_t kept[6] = {0};
  for (const Photon& ph : c.photons)
    if (ph.polygon < 4 || kept[ph.polygon]++ < 100) photons.push_back(ph);
  MapSetParams p;
  p.mode = MapMode::automatic;
  p.min_photons = 1000;
  PhotonMapSet maps(photons, c.partition, 6, p);
  EXPECT_EQ(maps.auto_choice().chose, "topology");
  EXPECT_EQ(maps.auto_choice().own_maps, 4u);
  EXPECT_EQ(maps.auto_choice().shared_partitions, 2u);
  EXPECT_EQ(maps.auto_choice().shared_photons, 200u);
  ASSERT_EQ(maps.maps(), 5u);
  EXPECT_EQ(maps.map_of(4), maps.map_of(5));
  EXPECT_TRUE(maps.map(maps.map_of(4)).shared);
  EXPECT_FALSE(maps.map(maps.map_of(0)).shared);
  EXPECT_NE(maps.auto_choice().reason.find("share one map"), std::string::npos);

  // When most photons would be in small partitions: one map.
  p.min_photons = 50000;
  PhotonMapSet one(photons, c.partition, 6, p);
  EXPECT_EQ(one.auto_choice().chose, "single");
  EXPECT_EQ(one.maps(), 1u);
  EXPECT_NE(one.auto_choice().reason.find("one map for the scene"), std::string::npos);
}

TEST(PhotonMapSet, ChangedPolygonsRebuildOnlyTheirMaps) {
  Cube c;
  MapSetParams p;
  PhotonMapSet maps(c.photons, c.partition, 6, p);
  // Face 2's photons get twice the power.
  std::vector<Photon> changed = c.photons;
  for (Photon& ph : changed)
    if (ph.polygon == 2) ph.power = ph.power * 2;
  std::vector<uint32_t> rebuilt = maps.update(changed, {2});
  ASSERT_EQ(rebuilt.size(), 1u);
  EXPECT_EQ(int(rebuilt[0]), maps.map_of(2));
  for (uint32_t f = 0; f < 6; ++f)
    EXPECT_EQ(maps.map(maps.map_of(f)).builds, f == 2 ? 2u : 1u) << "face " << f;

  // The result is that of maps built from scratch on the changed photons.
  PhotonMapSet fresh(changed, c.partition, 6, p);
  EstimateParams ep;
  ep.max_dist = 0.1f;
  IrradianceEstimator a(maps, ep), b(fresh, ep);
  EstimateScratch s;
  QueryStats st;
  for (uint32_t f = 0; f < 6; ++f) {
    SurfaceQuery q = face_query(c.mesh, f, 0.1f, -0.2f);
    EXPECT_EQ(a.estimate(q, s, st).irradiance, b.estimate(q, s, st).irradiance);
  }
  EXPECT_NEAR(a.estimate(face_query(c.mesh, 2, 0, 0), s, st).irradiance.r, 4.0, 0.4);
  EXPECT_THROW(maps.update(changed, {6}), InputError);
}

TEST(PhotonMapSet, RejectsPhotonsOfAnotherScene) {
  Cube c;
  c.photons[5].polygon = 99;
  EXPECT_THROW(PhotonMapSet(c.photons, c.partition, 6, MapSetParams{}), InputError);
  EXPECT_THROW(parse_map_mode("many"), UsageError);
}

TEST(Irradiance, UniformDensityInEveryModeAndExactBackEnd) {
  Cube c;
  EstimateParams ep;
  ep.k = 200;
  ep.max_dist = 0.2f;
  for (MapMode mode : {MapMode::single, MapMode::topology}) {
    std::vector<double> oracle;  // brute's, query by query
    for (const char* index :
         {"brute", "jensen", "jensen:record=40", "nanoflann", "flann-single", "embree"}) {
      MapSetParams p;
      p.mode = mode;
      p.index = index;
      PhotonMapSet maps(c.photons, c.partition, 6, p);
      IrradianceEstimator est(maps, ep);
      std::vector<double> e = face_estimates(est, c.mesh, 0.6f);
      double mean = 0;
      for (double x : e) mean += x / double(e.size());
      // k / (pi r_k^2) is biased by k / (k - 1); the spread over 150 queries is about 1 %.
      EXPECT_NEAR(mean, 2.0 * 200 / 199, 0.04) << map_mode_name(mode) << " " << index;
      // Exact back ends find the same photons: only the summation order differs.
      if (oracle.empty()) oracle = e;
      for (size_t i = 0; i < e.size(); ++i)
        ASSERT_NEAR(e[i] / oracle[i], 1.0, 1e-5)
            << map_mode_name(mode) << " " << index << " query " << i;
    }
  }
}

TEST(Irradiance, ApproximateBackEndIsCloseAtItsChecks) {
  Cube c;
  EstimateParams ep;
  ep.max_dist = 0.2f;
  MapSetParams p;
  PhotonMapSet exact(c.photons, c.partition, 6, p);
  double e = mean_estimate(IrradianceEstimator(exact, ep), c.mesh, 0.6f);
  // FLANN stops after `checks` leaves and its trees are random (a new
  // shuffle every build): at k = 200 here, trees=4,checks=256 leaves r far
  // too large (about 0.2 of the irradiance), checks=1024 gives 0.98-1.0 from
  // build to build, trees=8,checks=2048 1.000.
  p.index = "flann-kdtree:trees=8,checks=2048";
  PhotonMapSet approx(c.photons, c.partition, 6, p);
  double a = mean_estimate(IrradianceEstimator(approx, ep), c.mesh, 0.6f);
  // Missing a near photon for a farther one widens r: biased low, by under 1 %.
  EXPECT_NEAR(a / e, 1.0, 0.01);
}

TEST(Irradiance, FrontSideFilterAndMinimumCount) {
  Cube c;
  MapSetParams p;
  PhotonMapSet maps(c.photons, c.partition, 6, p);
  EstimateParams ep;
  ep.max_dist = 0.2f;
  IrradianceEstimator est(maps, ep);
  EstimateScratch s;
  QueryStats st;
  SurfaceQuery q = face_query(c.mesh, 0, 0, 0);
  q.normal = -q.normal;  // asked from behind: every photon arrives from the other side
  Estimate e = est.estimate(q, s, st);
  EXPECT_EQ(e.n_found, 0u);
  EXPECT_TRUE(e.irradiance.is_black());

  ep.min_count = 300;  // more than k: never enough
  IrradianceEstimator strict(maps, ep);
  e = strict.estimate(face_query(c.mesh, 0, 0, 0), s, st);
  EXPECT_EQ(e.n_found, 200u);
  EXPECT_TRUE(e.irradiance.is_black());

  EstimateParams bad;
  EXPECT_THROW(IrradianceEstimator(maps, bad), UsageError);  // max_dist 0
  bad.max_dist = 1, bad.k = 0;
  EXPECT_THROW(IrradianceEstimator(maps, bad), UsageError);
}

TEST(Irradiance, FewerThanKUseTheMaximumRadius) {
  Cube c;
  std::vector<Photon> few(c.photons.begin(), c.photons.begin() + 50);  // face 0 only
  MapSetParams p;
  PhotonMapSet maps(few, c.partition, 6, p);
  EstimateParams ep;
  ep.max_dist = 2;  // covers the whole face
  IrradianceEstimator est(maps, ep);
  EstimateScratch s;
  QueryStats st;
  Estimate e = est.estimate(face_query(c.mesh, 0, 0, 0), s, st);
  EXPECT_EQ(e.n_found, 50u);
  EXPECT_FLOAT_EQ(e.r2, 4.0f);
  EXPECT_NEAR(e.irradiance.r, 50 * 1e-4 / (kPi * 4), 1e-9);
}

TEST(Irradiance, CoincidentPhotonsStayFinite) {
  Scene scene = load_scene("furnace");
  std::vector<Photon> photons(300, Photon{{-0.5f, 0.1f, 0.1f}, Rgb(1e-3f), {-1, 0, 0}, 0});
  PhotonMapSet maps(photons, one_partition_per_polygon(6), 6, MapSetParams{});
  for (AreaMethod area : {AreaMethod::disc, AreaMethod::hull}) {
    EstimateParams ep;
    ep.max_dist = 0.1f;
    ep.area = area;
    IrradianceEstimator est(maps, ep);
    EstimateScratch s;
    QueryStats st;
    Estimate e = est.estimate(face_query(scene.mesh, 0, 0.1f, 0.1f), s, st);
    // As if spread over a disc of kMinRadiusFraction * max_dist.
    float r = kMinRadiusFraction * ep.max_dist;
    EXPECT_EQ(e.n_found, 200u);
    EXPECT_FLOAT_EQ(e.r2, r * r);
    EXPECT_NEAR(e.irradiance.r / (200 * 1e-3 / (kPi * r * r)), 1.0, 1e-5) << area_method_name(area);
  }
}

TEST(ConvexHull, AreaAndVertices) {
  std::vector<float> u = {0, 1, 1, 0, 0.5f, 0.5f, 1}, v = {0, 0, 1, 1, 0.5f, 0, 0.5f};
  std::vector<uint32_t> hull, sorted;
  EXPECT_DOUBLE_EQ(convex_hull_area(u, v, hull, sorted), 1.0);
  EXPECT_EQ(hull.size(), 4u);  // the points on edges are not vertices
  u = {0, 1, 2}, v = {0, 1, 2};
  EXPECT_EQ(convex_hull_area(u, v, hull, sorted), 0.0);
  u = {}, v = {};
  EXPECT_EQ(convex_hull_area(u, v, hull, sorted), 0.0);
}

// The hull's bias on uniform density, at k = 50 and 500: the figures
// are +28 % and +5 % for k / A_hull; without the hull's own photons (Efron's
// identity, src/irradiance.cpp) under 1 % remains.
TEST(Irradiance, HullAreaBiasAfterTheCorrection) {
  Scene scene = load_scene("furnace");
  std::vector<Photon> photons = cube_photons(scene.mesh, 200000, 1e-5f, 3);  // E = 2
  MapSetParams p;
  PhotonMapSet maps(photons, one_partition_per_polygon(6), 6, p);
  for (size_t k : {50, 500}) {
    EstimateParams ep;
    ep.k = k;
    ep.max_dist = 0.3f;
    ep.area = AreaMethod::hull;
    IrradianceEstimator hull(maps, ep);
    ep.area = AreaMethod::disc;
    IrradianceEstimator disc(maps, ep);
    double h = mean_estimate(hull, scene.mesh, 0.5f) / 2 - 1;
    double d = mean_estimate(disc, scene.mesh, 0.5f) / 2 - 1;
    std::printf("k = %zu: disc bias %+.2f %%, hull bias %+.2f %%\n", k, 100 * d, 100 * h);
    EXPECT_LT(std::fabs(h), 0.015) << "k = " << k;
    EXPECT_LT(std::fabs(d), 0.03) << "k = " << k;
  }
}

TEST(Precompute, LookupsInBothModes) {
  Cube c;
  EstimateParams ep;
  ep.max_dist = 0.2f;
  PrecomputeParams pp;
  std::vector<PrecomputedLookup> corner[2];
  for (MapMode mode : {MapMode::single, MapMode::topology}) {
    MapSetParams p;
    p.mode = mode;
    PhotonMapSet maps(c.photons, c.partition, 6, p);
    IrradianceEstimator est(maps, ep);
    PrecomputedIrradiance pre(est, c.mesh, pp);
    EXPECT_EQ(pre.count(), c.photons.size() / 4);
    std::vector<Neighbor> scratch;
    QueryStats st;
    for (uint32_t f = 0; f < 6; ++f) {
      PrecomputedLookup l = pre.lookup(face_query(c.mesh, f, 0.1f, -0.1f), scratch, st);
      ASSERT_TRUE(l.found);
      EXPECT_NEAR(l.irradiance.r, 2.0, 0.2) << map_mode_name(mode) << " face " << f;
      // Near a corner the nearest precomputed photon may lie on another
      // face: single mode's normal test must skip it, as topology's map does.
      for (float s : {-0.499f, 0.499f})
        corner[mode == MapMode::topology].push_back(
            pre.lookup(face_query(c.mesh, f, s, 0.499f), scratch, st));
      // From behind, in either mode: nothing was precomputed for that side.
      SurfaceQuery back = face_query(c.mesh, f, 0.1f, -0.1f);
      back.normal = -back.normal;
      EXPECT_FALSE(pre.lookup(back, scratch, st).found) << map_mode_name(mode) << " face " << f;
    }
  }
  ASSERT_EQ(corner[0].size(), corner[1].size());
  for (size_t i = 0; i < corner[0].size(); ++i) {
    ASSERT_TRUE(corner[0][i].found && corner[1][i].found);
    EXPECT_EQ(corner[0][i].dist2, corner[1][i].dist2) << "corner query " << i;
  }
  EXPECT_EQ(PrecomputedIrradiance::payload_bytes(true), 36u);
  EXPECT_EQ(PrecomputedIrradiance::payload_bytes(false), 24u);
}

TEST(Precompute, SameResultWithOneAndTwoThreads) {
  Cube c;
  EstimateParams ep;
  ep.max_dist = 0.2f;
  std::vector<Rgb> results[2];
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    MapSetParams p;
    p.mode = MapMode::single;
    PhotonMapSet maps(c.photons, c.partition, 6, p);
    IrradianceEstimator est(maps, ep);
    PrecomputedIrradiance pre(est, c.mesh, PrecomputeParams{});
    std::vector<Neighbor> scratch;
    QueryStats st;
    for (uint32_t f = 0; f < 6; ++f)
      for (float s = -0.45f; s < 0.5f; s += 0.1f)
        results[threads - 1].push_back(
            pre.lookup(face_query(c.mesh, f, s, -s), scratch, st).irradiance);
  }
  EXPECT_EQ(results[0], results[1]);
}

}  // namespace
}  // namespace pmlab
