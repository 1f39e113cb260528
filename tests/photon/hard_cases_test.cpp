// Hard cases of the whole pipeline (issue 7, item 6): far-off and scaled
// coordinates, coincident photons, k above a map's photon count, empty maps,
// slivers, zero-area, coplanar, duplicate, non-manifold and mis-wound
// polygons, alpha at an edge's exact angle, and a fractal terrain. Each test
// states its expectation (finite, non-negative, within an error or equal to
// brute force) and records what it measured (tests/check_report.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "base/error.h"
#include "check_report.h"
#include "estimate_helpers.h"
#include "photon/irradiance.h"
#include "photon/map_surfaces.h"
#include "photon/partition.h"
#include "photon/photon_map_set.h"
#include "photon/photon_tracer.h"
#include "photon/surface_queries.h"
#include "scene/edge_table.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::CheckReport;
using test::strprintf;

constexpr double kPi = 3.14159265358979323846;
const char* const kExact[] = {"jensen", "nanoflann", "flann-single", "embree"};
const MapMode kModes[] = {MapMode::single, MapMode::topology, MapMode::automatic};

// NaN, Inf and negative estimates, counted over every channel.
struct Tally {
  size_t estimates = 0, nan = 0, inf = 0, negative = 0;
  void add(const Rgb& e) {
    ++estimates;
    for (float c : {e.r, e.g, e.b}) {
      nan += std::isnan(c);
      inf += std::isinf(c);
      negative += c < 0;
    }
  }
  bool clean() const { return nan == 0 && inf == 0 && negative == 0; }
  std::string str() const {
    return strprintf("%zu NaN, %zu Inf, %zu negative over %zu estimates", nan, inf, negative,
                     estimates);
  }
};

// A scene traced and partitioned, as every command does it.
struct Traced {
  Scene scene;
  std::unique_ptr<EmbreeScene> embree;
  TraceResult traced;
  Partition partition;
};

std::unique_ptr<Traced> trace(Scene scene, size_t photons, double alpha = 30,
                              MapKind kind = MapKind::indirect, uint64_t seed = 1) {
  auto t = std::make_unique<Traced>();
  t->scene = std::move(scene);
  check_traceable(t->scene);
  t->embree = std::make_unique<EmbreeScene>(t->scene.mesh);
  TraceParams tp;
  tp.photons = photons;
  tp.seed = seed;
  tp.map = kind;
  t->traced = trace_photons(t->scene.mesh, *t->embree, tp);
  PartitionParams pp;
  pp.alpha_deg = alpha;
  t->partition = partition_polygons(t->scene.mesh, build_edge_table(t->scene.mesh), pp);
  return t;
}

// Points on the polygons: `per_triangle` barycentric points of every
// triangle (at most `limit` triangles, evenly spread), asked from the front,
// in the mesh's frame.
std::vector<SurfaceQuery> surface_points(const Mesh& mesh, int per_triangle = 1,
                                         size_t limit = 100000) {
  static const float bary[7][3] = {
      {1 / 3.f, 1 / 3.f, 1 / 3.f}, {0.6f, 0.2f, 0.2f},   {0.2f, 0.6f, 0.2f},  {0.2f, 0.2f, 0.6f},
      {0.45f, 0.45f, 0.1f},        {0.1f, 0.45f, 0.45f}, {0.45f, 0.1f, 0.45f}};
  std::vector<SurfaceQuery> q;
  const size_t n = mesh.triangles.size(), step = std::max<size_t>(1, n / limit);
  for (size_t t = 0; t < n; t += step) {
    const auto& tri = mesh.triangles[t];
    const uint32_t p = mesh.triangle_polygon[t];
    for (int i = 0; i < per_triangle; ++i) {
      const float* b = bary[i];
      Vec3f x = mesh.positions[tri[0]] * b[0] + mesh.positions[tri[1]] * b[1] +
                mesh.positions[tri[2]] * b[2];
      q.push_back({x, Vec3f(mesh.normals[p]), p});
    }
  }
  return q;
}

std::vector<Rgb> estimates(const PhotonMapSet& maps, const EstimateParams& ep,
                           const std::vector<SurfaceQuery>& queries, Tally* tally = nullptr,
                           const MapSurfaces* surfaces = nullptr) {
  IrradianceEstimator est(maps, ep, surfaces);
  EstimateScratch scratch;
  QueryStats stats;
  std::vector<Rgb> e;
  for (const SurfaceQuery& q : queries) {
    e.push_back(est.estimate(q, scratch, stats).irradiance);
    if (tally) tally->add(e.back());
  }
  return e;
}

double relative_difference(const Rgb& a, const Rgb& b) {
  double scale = std::max({std::fabs(b.r), std::fabs(b.g), std::fabs(b.b), 1e-30f});
  return std::max({std::fabs(a.r - b.r), std::fabs(a.g - b.g), std::fabs(a.b - b.b)}) / scale;
}

// Every mode x (brute + exact back ends) x area method (disc, hull, surface): the tally, the worst
// relative difference of an exact back end from brute's (same mode, same
// area), how many estimates were not bit-equal to brute's, and the maps.
struct Sweep {
  Tally tally;
  double worst_vs_brute = 0;
  size_t not_bit_equal = 0, compared = 0;
  size_t topology_maps = 0;
  std::string auto_chose;
  std::string str() const {
    return strprintf(
        "%s; exact back ends vs brute: worst rel. diff %.1e, %zu of %zu not "
        "bit-equal; topology %zu maps, auto chose %s",
        tally.str().c_str(), worst_vs_brute, not_bit_equal, compared, topology_maps,
        auto_chose.c_str());
  }
};

Sweep sweep(const Mesh& mesh, const EmbreeScene& embree, const std::vector<Photon>& photons,
            const Partition& partition, const std::vector<SurfaceQuery>& queries, EstimateParams ep,
            const std::vector<MapMode>& modes = {std::begin(kModes), std::end(kModes)}) {
  Sweep s;
  for (MapMode mode : modes) {
    std::vector<std::vector<Rgb>> brute(3);
    for (const char* index : {"brute", "jensen", "nanoflann", "flann-single", "embree"}) {
      MapSetParams mp;
      mp.mode = mode;
      mp.index = index;
      PhotonMapSet maps(photons, partition.map_of_polygon, partition.maps, mp);
      if (mode == MapMode::topology) s.topology_maps = maps.maps();
      if (mode == MapMode::automatic) s.auto_chose = maps.auto_choice().chose;
      const MapSurfaces surfaces(mesh, embree, maps);
      for (AreaMethod area : {AreaMethod::disc, AreaMethod::hull, AreaMethod::surface}) {
        ep.area = area;
        std::vector<Rgb> e = estimates(maps, ep, queries, &s.tally, &surfaces);
        std::vector<Rgb>& oracle = brute[size_t(area)];
        if (oracle.empty()) {
          oracle = e;
          continue;
        }
        for (size_t i = 0; i < e.size(); ++i) {
          ++s.compared;
          s.not_bit_equal += e[i] != oracle[i];
          s.worst_vs_brute = std::max(s.worst_vs_brute, relative_difference(e[i], oracle[i]));
        }
      }
    }
  }
  return s;
}

EstimateParams params_for(const Mesh& mesh, size_t k = 100) {
  EstimateParams ep;
  ep.k = k;
  ep.max_dist = float(0.05 * length(mesh.bbox_max - mesh.bbox_min));  // the CLI's default
  return ep;
}

// Relative RMSE of a against b (all channels): sqrt(sum (a-b)^2 / sum b^2).
double relative_rmse(const std::vector<Rgb>& a, const std::vector<Rgb>& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      double x = c == 0 ? a[i].r : c == 1 ? a[i].g : a[i].b;
      double y = c == 0 ? b[i].r : c == 1 ? b[i].g : b[i].b;
      num += (x - y) * (x - y), den += y * y;
    }
  return std::sqrt(num / den);
}

// ---------------------------------------------------------------------------
// Offsets and scales, through scene files.

// The built-in cornell through a scene file with this transform.
Scene cornell_file(const std::string& name, const std::string& transform) {
  return load_scene(test::write_file("hard-cases/" + name + ".toml",
                                     "[[mesh]]\nbuiltin = \"cornell\"\n" + transform + "\n"));
}

// Estimates at the same relative points (the reference's surface points,
// world position scaled by `scale` and moved by `offset` in double) in the
// moved scene, topology and single mode.
std::vector<Rgb> transformed_estimates(const Traced& ref, const Traced& moved, double scale,
                                       double offset, Tally& tally) {
  const Mesh& a = ref.scene.mesh;
  const Mesh& b = moved.scene.mesh;
  std::vector<SurfaceQuery> queries = surface_points(a, 7);
  for (SurfaceQuery& q : queries) {
    Vec3d world = Vec3d(q.position) + a.offset;
    Vec3d w = world * scale + Vec3d(offset, offset, offset);
    q.position = Vec3f(w - b.offset);
  }
  std::vector<Rgb> all;
  for (MapMode mode : {MapMode::topology, MapMode::single}) {
    MapSetParams mp;
    mp.mode = mode;
    PhotonMapSet maps(moved.traced.photons, moved.partition.map_of_polygon, moved.partition.maps,
                      mp);
    std::vector<Rgb> e = estimates(maps, params_for(b), queries, &tally);
    all.insert(all.end(), e.begin(), e.end());
  }
  return all;
}

TEST(HardCase, CoordinatesOffsetBy1e4And1e6) {
  CheckReport report(
      "coordinates offset by 1e4 and 1e6 (the built-in cornell, mm, through a scene file's "
      "translate), 50k photons, k = 100, topology and single mode, 224 points x 2 modes",
      "finite, non-negative; rel. RMSE vs. the un-offset scene < 1e-6 (scenes are recentred "
      "in double at load, so float sees the same frame: the photons should be bit-identical)");
  Tally tally;
  auto ref = trace(load_scene("cornell"), 50000);
  const std::vector<Rgb> base = transformed_estimates(*ref, *ref, 1, 0, tally);
  std::string outcome;
  double worst = 0;
  for (double offset : {1e4, 1e6}) {
    std::string t = strprintf("translate = [%.1f, %.1f, %.1f]", offset, offset, offset);
    auto moved = trace(cornell_file(strprintf("offset-%g", offset), t), 50000);
    double err = relative_rmse(transformed_estimates(*ref, *moved, 1, offset, tally), base);
    worst = std::max(worst, err);
    outcome += strprintf("offset %g: rel. RMSE %.1e (%llu vs %llu emitted); ", offset, err,
                         (unsigned long long)moved->traced.stats.emitted,
                         (unsigned long long)ref->traced.stats.emitted);
  }
  report.outcome(outcome + tally.str());
  EXPECT_TRUE(tally.clean()) << tally.str();
  EXPECT_LT(worst, 1e-6);
}

TEST(HardCase, ScenesScaledBy1eMinus4And1e4) {
  CheckReport report(
      "the built-in cornell scaled by 1e-4 and 1e4 through a scene file (radiance fixed), 50k "
      "photons, k = 100, max-dist 5 % of the diagonal, topology and single mode, 224 points x 2",
      "irradiance is scale-invariant at fixed radiance (power ~ s^2, photon density ~ 1/s^2), "
      "and the ray offset and search radius are relative to the scene: finite, non-negative, "
      "rel. RMSE vs. the unscaled scene < 1e-3 (float rounding only)");
  Tally tally;
  auto ref = trace(load_scene("cornell"), 50000);
  const std::vector<Rgb> base = transformed_estimates(*ref, *ref, 1, 0, tally);
  std::string outcome;
  double worst = 0;
  for (double scale : {1e-4, 1e4}) {
    auto moved =
        trace(cornell_file(strprintf("scale-%g", scale), strprintf("scale = %g", scale)), 50000);
    double err = relative_rmse(transformed_estimates(*ref, *moved, scale, 0, tally), base);
    worst = std::max(worst, err);
    outcome += strprintf("scale %g: rel. RMSE %.1e; ", scale, err);
  }
  report.outcome(outcome + tally.str());
  EXPECT_TRUE(tally.clean()) << tally.str();
  EXPECT_LT(worst, 1e-3);
}

// ---------------------------------------------------------------------------
// Degenerate photon sets.

TEST(HardCase, CoincidentAndCollinearPhotons) {
  CheckReport report(
      "300 coincident photons (r = 0) and 300 collinear ones (a degenerate hull) on furnace face "
      "0, every mode x brute and exact back ends x disc/hull/surface, k = 200",
      "finite, non-negative; coincident: exactly the floor radius's value 200 P / (pi (1e-3 "
      "max_dist)^2) within 1e-5; exact back ends equal brute within 1e-5");
  Scene scene = load_scene("furnace");
  std::vector<Photon> photons(300, Photon{{-0.5f, 0.1f, 0.1f}, Rgb(1e-3f), {-1, 0, 0}, 0});
  for (int i = 0; i < 300; ++i)
    photons.push_back({{-0.5f, -0.2f, -0.3f + 1e-4f * float(i)}, Rgb(1e-3f), {-1, 0, 0}, 0});
  const std::vector<int32_t> part = test::one_partition_per_polygon(6);
  Partition partition;
  partition.map_of_polygon = part;
  partition.maps = 6;
  EstimateParams ep;
  ep.k = 200;
  ep.max_dist = 0.1f;
  std::vector<SurfaceQuery> queries = {test::face_query(scene.mesh, 0, 0.1f, 0.1f),
                                       test::face_query(scene.mesh, 0, -0.2f, -0.29f)};
  const EmbreeScene embree(scene.mesh);
  Sweep s = sweep(scene.mesh, embree, photons, partition, queries, ep);
  MapSetParams mp;
  PhotonMapSet maps(photons, part, 6, mp);
  const float r = kMinRadiusFraction * ep.max_dist;
  const double expected = 200 * 1e-3 / (kPi * r * r);
  double coincident = estimates(maps, ep, {queries[0]})[0].g;
  report.outcome(
      strprintf("coincident: %.6g (expected %.6g); %s", coincident, expected, s.str().c_str()));
  EXPECT_TRUE(s.tally.clean()) << s.tally.str();
  EXPECT_NEAR(coincident / expected, 1.0, 1e-5);
  EXPECT_LT(s.worst_vs_brute, 1e-5);
}

TEST(HardCase, KLargerThanTheMapsPhotonCount) {
  CheckReport report(
      "k = stored + 1 > every map's photon count (cornell, 2000 photons), max-dist the whole "
      "diagonal and 5 % of it, every mode x exact back end x disc/hull/surface, 2 points per triangle",
      "finite, non-negative; every exact back end bit-equal to brute (same photons, the sum in "
      "double is exact)");
  auto t = trace(load_scene("cornell"), 2000);
  const size_t k = t->traced.photons.size() + 1;  // the tracer stores at least 2000
  std::vector<SurfaceQuery> queries = surface_points(t->scene.mesh, 2);
  Sweep all;
  for (float fraction : {1.0f, 0.05f}) {
    EstimateParams ep = params_for(t->scene.mesh, k);
    ep.max_dist = fraction * float(length(t->scene.mesh.bbox_max - t->scene.mesh.bbox_min));
    Sweep s = sweep(t->scene.mesh, *t->embree, t->traced.photons, t->partition, queries, ep);
    all.tally.estimates += s.tally.estimates, all.tally.nan += s.tally.nan;
    all.tally.inf += s.tally.inf, all.tally.negative += s.tally.negative;
    all.worst_vs_brute = std::max(all.worst_vs_brute, s.worst_vs_brute);
    all.not_bit_equal += s.not_bit_equal, all.compared += s.compared;
    all.topology_maps = s.topology_maps, all.auto_chose = s.auto_chose;
  }
  report.outcome(strprintf("%llu photons stored; %s", (unsigned long long)t->traced.stats.stored,
                           all.str().c_str()));
  EXPECT_TRUE(all.tally.clean()) << all.tally.str();
  EXPECT_EQ(all.not_bit_equal, 0u);
}

TEST(HardCase, MapsWithZeroOrOnePhoton) {
  CheckReport report(
      "no photons at all, and one photon, on the furnace; every mode x brute and exact back "
      "ends; min_count 1 and the default 8",
      "0 photons: no crash, every estimate zero; 1 photon: finite, non-negative, = P / (pi "
      "max_dist^2) at min_count 1 on its face (zero elsewhere), zero at min_count 8");
  Scene scene = load_scene("furnace");
  const std::vector<int32_t> part = test::one_partition_per_polygon(6);
  std::vector<SurfaceQuery> queries;
  for (uint32_t f = 0; f < 6; ++f) queries.push_back(test::face_query(scene.mesh, f, 0.1f, 0.1f));
  Tally tally;
  size_t nonzero_empty = 0, wrong_one = 0, nonzero_strict = 0;
  const Photon one{{-0.5f, 0.12f, 0.1f}, Rgb(2e-3f), {-1, 0, 0}, 0};
  for (MapMode mode : kModes)
    for (const char* index : {"brute", "jensen", "nanoflann", "flann-single", "embree"}) {
      MapSetParams mp;
      mp.mode = mode;
      mp.index = index;
      EstimateParams ep;
      ep.max_dist = 0.1f;
      PhotonMapSet empty({}, part, 6, mp);
      for (const Rgb& e : estimates(empty, ep, queries, &tally)) nonzero_empty += !e.is_black();
      PhotonMapSet single({one}, part, 6, mp);
      for (const Rgb& e : estimates(single, ep, queries, &tally)) nonzero_strict += !e.is_black();
      ep.min_count = 1;
      std::vector<Rgb> e = estimates(single, ep, queries, &tally);
      const double expected = 2e-3 / (kPi * 0.1 * 0.1);
      for (uint32_t f = 0; f < 6; ++f)
        wrong_one += f == 0 ? std::fabs(e[f].g / expected - 1) > 1e-5 : !e[f].is_black();
    }
  report.outcome(
      strprintf("0 photons: %zu non-zero; 1 photon: %zu wrong at min_count 1, %zu "
                "non-zero at min_count 8; %s",
                nonzero_empty, wrong_one, nonzero_strict, tally.str().c_str()));
  EXPECT_TRUE(tally.clean()) << tally.str();
  EXPECT_EQ(nonzero_empty, 0u);
  EXPECT_EQ(wrong_one, 0u);
  EXPECT_EQ(nonzero_strict, 0u);
}

// ---------------------------------------------------------------------------
// Degenerate and defective geometry.

// A closed unit box (inward walls and ceiling, albedo 0.5) whose floor is a
// fan of `n` + `n` slivers from the corner (0, 0, 0) to the far edges, and
// a 0.4 x 0.4 light just below the ceiling.
PolygonSoup sliver_box(int n) {
  PolygonSoup s;
  uint32_t white = s.material_id("white");
  uint32_t light = s.material_id("light");
  s.materials[light].albedo = Rgb(0);
  s.materials[light].emission = Rgb(5);
  uint32_t g = s.group_id("box");
  // Floor y = 0, facing +y: the rim runs from (0, 0, 1) along z = 1 to
  // (1, 0, 1), then along x = 1 to (1, 0, 0), so that (apex, rim[i],
  // rim[i + 1]) winds counter-clockwise seen from above.
  std::vector<uint32_t> rim;
  for (int i = 0; i < n; ++i) rim.push_back(s.add_vertex({double(i) / n, 0, 1}));
  for (int i = n; i >= 0; --i) rim.push_back(s.add_vertex({1, 0, double(i) / n}));
  const uint32_t apex = s.add_vertex({0, 0, 0});
  for (size_t i = 0; i + 1 < rim.size(); ++i) s.add_polygon({apex, rim[i], rim[i + 1]}, white, g);
  auto quad = [&](Vec3d a, Vec3d b, Vec3d c, Vec3d d, uint32_t m) {
    s.add_polygon({s.add_vertex(a), s.add_vertex(b), s.add_vertex(c), s.add_vertex(d)}, m, g);
  };
  quad({0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}, white);  // ceiling, facing -y
  quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, white);  // x = 0, facing +x
  quad({1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}, white);  // x = 1, facing -x
  quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, white);  // z = 0, facing +z
  quad({0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, white);  // z = 1, facing -z
  quad({0.3, 0.999, 0.3}, {0.7, 0.999, 0.3}, {0.7, 0.999, 0.7}, {0.3, 0.999, 0.7}, light);
  return s;
}

double min_angle_deg(const Mesh& mesh, const std::array<uint32_t, 3>& t) {
  double worst = 180;
  for (int i = 0; i < 3; ++i) {
    Vec3d a = Vec3d(mesh.positions[t[i]]), b = Vec3d(mesh.positions[t[(i + 1) % 3]]),
          c = Vec3d(mesh.positions[t[(i + 2) % 3]]);
    Vec3d u = b - a, v = c - a;
    worst = std::min(worst, std::atan2(length(cross(u, v)), dot(u, v)) * 180 / kPi);
  }
  return worst;
}

TEST(HardCase, SliverTriangles) {
  CheckReport report(
      "a closed box whose floor is a fan of 2000 sliver triangles (min angle < 0.1 deg), 20k "
      "photons, k = 50, every mode x brute and exact back ends x disc/hull/surface at every sliver's "
      "centroid and one more point",
      "finite, non-negative; exact back ends equal brute within 1e-5 (summation order only)");
  Scene scene;
  scene.mesh = build_mesh(sliver_box(1000));
  size_t slivers = 0;
  double largest_min_angle = 0;
  for (size_t t = 0; t < scene.mesh.triangles.size(); ++t) {
    if (scene.mesh.triangle_polygon[t] >= 2000) continue;
    double a = min_angle_deg(scene.mesh, scene.mesh.triangles[t]);
    largest_min_angle = std::max(largest_min_angle, a);
    ++slivers;
  }
  size_t floor_up = 0;
  for (uint32_t p = 0; p < 2000; ++p) floor_up += scene.mesh.normals[p].y > 0.999;
  auto t = trace(std::move(scene), 20000);
  std::vector<SurfaceQuery> queries = surface_points(t->scene.mesh, 2);
  Sweep s = sweep(t->scene.mesh, *t->embree, t->traced.photons, t->partition, queries,
                  params_for(t->scene.mesh, 50));
  report.outcome(
      strprintf("%zu slivers (largest min angle %.3f deg, %zu facing up), %zu "
                "points; %s",
                slivers, largest_min_angle, floor_up, queries.size(), s.str().c_str()));
  EXPECT_EQ(slivers, 2000u);
  EXPECT_EQ(floor_up, 2000u);
  EXPECT_LT(largest_min_angle, 0.1);
  EXPECT_TRUE(s.tally.clean()) << s.tally.str();
  EXPECT_LT(s.worst_vs_brute, 1e-5);
}

TEST(HardCase, ZeroAreaPolygons) {
  CheckReport report(
      "the built-in cornell plus an OBJ of 3 zero-area polygons (a collinear triangle, one with "
      "a repeated vertex, a quad folded onto a line) through a scene file, 20k photons",
      "loads with the 3 flagged degenerate and given no map; traces; every estimate finite and "
      "non-negative, zero on the degenerate ones; a query file naming one is refused with "
      "'degenerate polygon'");
  const std::string obj =
      test::write_file("hard-cases/zero-area.obj",
                       "v 100 100 100\nv 200 100 100\nv 300 100 100\nv 100 200 100\nv 300 300 300\n"
                       "v 100 300 100\nv 200 300 100\n"
                       "f 1 2 3\nf 1 4 4\nf 6 7 6 7\n");
  const std::string toml =
      test::write_file("hard-cases/zero-area.toml",
                       "[[mesh]]\nbuiltin = \"cornell\"\n[[mesh]]\npath = \"" + obj + "\"\n");
  Scene scene = load_scene(toml);
  size_t degenerate = 0;
  for (uint8_t d : scene.mesh.degenerate) degenerate += d;
  auto t = trace(std::move(scene), 20000);
  const Mesh& mesh = t->scene.mesh;
  size_t without_map = 0;
  for (uint32_t p = 16; p < 19; ++p) without_map += t->partition.map_of_polygon[p] < 0;
  std::vector<SurfaceQuery> queries = surface_points(mesh, 7);
  for (uint32_t p = 16; p < 19; ++p)  // asked on the degenerate polygons directly
    queries.push_back({Vec3f(Vec3d(150, 100, 100) - mesh.offset), Vec3f(0, 1, 0), p});
  Sweep s =
      sweep(t->scene.mesh, *t->embree, t->traced.photons, t->partition, queries, params_for(mesh));
  Tally tally;
  MapSetParams mp;
  std::vector<Rgb> e = estimates(
      PhotonMapSet(t->traced.photons, t->partition.map_of_polygon, t->partition.maps, mp),
      params_for(mesh), std::vector<SurfaceQuery>(queries.end() - 3, queries.end()), &tally);
  size_t nonzero = 0;
  for (const Rgb& x : e) nonzero += !x.is_black();
  const std::string csv = test::write_file("hard-cases/zero-area-queries.csv",
                                           "x,y,z,nx,ny,nz,face\n150,100,100,0,1,0,16\n");
  std::string message = "no error";
  try {
    read_surface_queries(csv, mesh, *t->embree);
  } catch (const InputError& err) {
    message = err.what();
  }
  report.outcome(
      strprintf("%zu degenerate, %zu without a map, %zu non-zero on them; query "
                "file: '%s'; %s",
                degenerate, without_map, nonzero, message.c_str(), s.str().c_str()));
  EXPECT_EQ(degenerate, 3u);
  EXPECT_EQ(without_map, 3u);
  EXPECT_EQ(nonzero, 0u);
  EXPECT_NE(message.find("degenerate polygon"), std::string::npos) << message;
  EXPECT_TRUE(s.tally.clean()) << s.tally.str();
  EXPECT_LT(s.worst_vs_brute, 1e-5);
}

// A real scene traced and swept: the scene's counts and the sweep.
std::string real_scene_sweep(Scene scene, size_t photons, Sweep& s, size_t limit = 100000) {
  EdgeTable edges = build_edge_table(scene.mesh);
  size_t degenerate = 0;
  for (uint8_t d : scene.mesh.degenerate) degenerate += d;
  std::string counts = strprintf(
      "%zu polygons (%zu degenerate), %zu non-manifold and %zu inconsistently wound edges",
      scene.mesh.polygon_count(), degenerate, edges.nonmanifold, edges.inconsistent);
  auto t = trace(std::move(scene), photons);
  std::vector<SurfaceQuery> queries = surface_points(t->scene.mesh, 3, limit);
  s = sweep(t->scene.mesh, *t->embree, t->traced.photons, t->partition, queries,
            params_for(t->scene.mesh));
  return counts + strprintf(", %zu points; ", queries.size()) + s.str();
}

TEST(HardCase, CoplanarOverlappingPolygons) {
  PMLAB_REQUIRE_SHARED(dir);
  CheckReport report(
      "cornell-box-measured/cornell_box.obj (the block footprints lie in the floor plane, facing "
      "down: coplanar overlapping quads), light = its Ka-only material lit with --emitter "
      "light=20, albedo scaled by 0.7 (the MTL's white is 1), 20k photons",
      "finite, non-negative in every mode; exact back ends equal brute within 1e-5");
  SceneOptions options;
  options.emitters.push_back(parse_emitter("light=20"));
  options.albedo_scale = 0.7f;
  Sweep s;
  std::string outcome = real_scene_sweep(
      load_scene(dir + "/scenes/cornell-box-measured/cornell_box.obj", options), 20000, s);
  report.outcome(outcome);
  EXPECT_TRUE(s.tally.clean()) << s.tally.str();
  EXPECT_LT(s.worst_vs_brute, 1e-5);
}

TEST(HardCase, DuplicateFaces) {
  PMLAB_REQUIRE_SHARED(dir);
  CheckReport report(
      "cornell-box-mcguire/CornellBox-Original.obj (each block has a side face duplicated: 2 "
      "coincident duplicate faces), its own Ke light, 20k photons",
      "finite, non-negative in every mode; exact back ends equal brute within 1e-5");
  Sweep s;
  std::string outcome = real_scene_sweep(
      load_scene(dir + "/scenes/cornell-box-mcguire/CornellBox-Original.obj"), 20000, s);
  report.outcome(outcome);
  EXPECT_TRUE(s.tally.clean()) << s.tally.str();
  EXPECT_LT(s.worst_vs_brute, 1e-5);
}

// The OBJ inside an emitting furnace cube twice its size, through a scene file.
Scene in_a_furnace(const std::string& obj, const std::string& name) {
  Scene alone = load_scene(obj);
  Vec3d c = (alone.mesh.bbox_min + alone.mesh.bbox_max) * 0.5;
  Vec3d e = alone.mesh.bbox_max - alone.mesh.bbox_min;
  double size = 2 * std::max({e.x, e.y, e.z});
  std::ostringstream toml;
  toml.precision(17);
  toml << "[[mesh]]\npath = \"" << obj << "\"\n[[mesh]]\nbuiltin = \"furnace:le=1,rho=0.5\"\n"
       << "scale = " << size << "\ntranslate = [" << c.x << ", " << c.y << ", " << c.z << "]\n";
  return load_scene(test::write_file("hard-cases/" + name + ".toml", toml.str()));
}

TEST(HardCase, NonManifoldAndInconsistentlyWound) {
  PMLAB_REQUIRE_SHARED(dir);
  CheckReport report(
      "polygon-edge-cases/spider.obj and beetle.obj (non-manifold edges, inconsistent winding, "
      "zero-area triangles, boundary edges), each inside an emitting furnace cube twice its size "
      "(scene file), 20k photons, 3 points on every triangle (at most 1000 triangles)",
      "finite, non-negative in every mode; exact back ends equal brute within 1e-5");
  std::string outcome;
  Tally tally;
  double worst = 0;
  for (const char* name : {"spider", "beetle"}) {
    Sweep s;
    outcome +=
        std::string(name) + ": " +
        real_scene_sweep(in_a_furnace(dir + "/scenes/polygon-edge-cases/" + name + ".obj", name),
                         20000, s, 1000) +
        "; ";
    tally.nan += s.tally.nan, tally.inf += s.tally.inf, tally.negative += s.tally.negative;
    worst = std::max(worst, s.worst_vs_brute);
  }
  report.outcome(outcome);
  EXPECT_TRUE(tally.clean()) << outcome;
  EXPECT_LT(worst, 1e-5);
}

TEST(HardCase, AlphaExactlyAtTheEdgesAngle) {
  CheckReport report(
      "a floor quad and a wall quad meeting at exactly 90 degrees (concave, facing a quad light), "
      "global map, 20k photons; alpha = 90 and 89.999; estimates at 0, 1e-6, 1e-4 and 1e-2 from "
      "the shared edge on both quads, every mode",
      "crease angle exactly 90; alpha = 90 connects (the two quads share a map), 89.999 splits "
      "(two maps), as tests/partition_test.cpp AlphaEqualToTheAngleConnects; every estimate "
      "finite and non-negative");
  PolygonSoup s;
  uint32_t white = s.material_id("white"), light = s.material_id("light");
  s.materials[light].albedo = Rgb(0);
  s.materials[light].emission = Rgb(10);
  uint32_t g = s.group_id("corner");
  auto quad = [&](Vec3d a, Vec3d b, Vec3d c, Vec3d d, uint32_t m) {
    s.add_polygon({s.add_vertex(a), s.add_vertex(b), s.add_vertex(c), s.add_vertex(d)}, m, g);
  };
  quad({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, white);  // floor y = 0, facing +y
  quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, white);  // wall x = 0, facing +x
  quad({0.4, 1, 0.3}, {0.8, 1, 0.3}, {0.8, 1, 0.7}, {0.4, 1, 0.7}, light);  // facing -y
  Scene scene;
  scene.mesh = build_mesh(s);
  const double angle = crease_angle_deg(scene.mesh.normals[0], scene.mesh.normals[1], false);
  std::string outcome = strprintf("crease angle %.17g; ", angle);
  Tally tally;
  bool joined = false, split = false;
  for (double alpha : {90.0, 89.999}) {
    auto t = trace(scene, 20000, alpha, MapKind::global);
    const Mesh& mesh = t->scene.mesh;
    const bool same = t->partition.map_of_polygon[0] == t->partition.map_of_polygon[1];
    if (alpha == 90.0)
      joined = same;
    else
      split = !same;
    std::vector<SurfaceQuery> queries;
    for (double d : {0.0, 1e-6, 1e-4, 1e-2}) {
      queries.push_back({Vec3f(Vec3d(d, 0, 0.5) - mesh.offset), Vec3f(0, 1, 0), 0});
      queries.push_back({Vec3f(Vec3d(0, d, 0.5) - mesh.offset), Vec3f(1, 0, 0), 1});
    }
    std::string modes;
    for (MapMode mode : kModes) {
      MapSetParams mp;
      mp.mode = mode;
      PhotonMapSet maps(t->traced.photons, t->partition.map_of_polygon, t->partition.maps, mp);
      std::vector<Rgb> e = estimates(maps, params_for(mesh), queries, &tally);
      modes += strprintf(" %s floor at the edge %.3g, at 1e-2 %.3g;", map_mode_name(mode), e[0].g,
                         e[6].g);
    }
    outcome += strprintf("alpha %g: %u maps, floor and wall %s;%s ", alpha, t->partition.maps,
                         same ? "joined" : "split", modes.c_str());
  }
  report.outcome(outcome + tally.str());
  EXPECT_EQ(angle, 90.0);
  EXPECT_TRUE(joined);
  EXPECT_TRUE(split);
  EXPECT_TRUE(tally.clean()) << tally.str();
}

TEST(HardCase, FractalTerrainSplitsIntoManySmallMaps) {
  CheckReport report(
      "the built-in terrain:n=64,rough=0.6,seed=1 (8192 small, sharply angled triangles in a "
      "closed box), alpha = 30, 50k photons, k = 100; every mode x brute and exact back ends x "
      "disc/hull/surface at a point of every 4th triangle",
      "the partition splits the terrain into many small maps (over 100); every estimate finite "
      "and non-negative in every mode; exact back ends equal brute within 1e-5; what auto "
      "chose recorded");
  auto t = trace(load_scene("terrain:n=64,rough=0.6,seed=1"), 50000);
  std::vector<uint64_t> per_map = photons_per_map(t->partition, t->traced.photons);
  size_t below_min = 0, empty = 0;
  for (uint64_t c : per_map) below_min += c < MapSetParams{}.min_photons, empty += c == 0;
  std::vector<uint64_t> sorted = per_map;
  std::sort(sorted.begin(), sorted.end());
  MapSetParams mp;
  mp.mode = MapMode::automatic;
  PhotonMapSet automatic(t->traced.photons, t->partition.map_of_polygon, t->partition.maps, mp);
  std::vector<SurfaceQuery> queries = surface_points(t->scene.mesh, 1, 2048);
  Sweep s = sweep(t->scene.mesh, *t->embree, t->traced.photons, t->partition, queries,
                  params_for(t->scene.mesh));
  report.outcome(strprintf(
      "%u maps (largest %u polygons), photons per map: median %llu, max %llu, %zu below auto's "
      "%zu, %zu empty; auto: %zu own maps, %zu partitions shared (%s: %s); %zu points; %s",
      t->partition.maps, t->partition.largest_map_polygons,
      (unsigned long long)sorted[sorted.size() / 2], (unsigned long long)sorted.back(), below_min,
      MapSetParams{}.min_photons, empty, automatic.auto_choice().own_maps,
      automatic.auto_choice().shared_partitions, automatic.auto_choice().chose.c_str(),
      automatic.auto_choice().reason.c_str(), queries.size(), s.str().c_str()));
  EXPECT_GT(t->partition.maps, 100u);
  EXPECT_TRUE(s.tally.clean()) << s.tally.str();
  EXPECT_LT(s.worst_vs_brute, 1e-5);
}

}  // namespace
}  // namespace pmlab
