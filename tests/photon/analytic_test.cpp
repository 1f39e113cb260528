// Analytic checks of the irradiance estimate (issue 7, item 5): the furnace,
// a square area light over a black floor against the exact form factor, the
// k / (k - 1) bias of the disc at uniform density, and the half and quarter
// densities at a map's boundary and corner. Each test records its case, its
// expectation and the measured outcome (tests/check_report.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "check_report.h"
#include "estimate_helpers.h"
#include "photon/irradiance.h"
#include "photon/map_surfaces.h"
#include "photon/partition.h"
#include "photon/photon_map_set.h"
#include "photon/photon_tracer.h"
#include "scene/edge_table.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"

namespace pmlab {
namespace {

using test::CheckReport;
using test::strprintf;

constexpr double kPi = 3.14159265358979323846;

bool finite_non_negative(const Rgb& e) {
  return e.isfinite() && e.min_component() >= 0;
}

// ---------------------------------------------------------------------------
// 1. The furnace.

// Interior points of every furnace face: a 7 x 7 grid over [-0.4, 0.4]^2.
std::vector<SurfaceQuery> furnace_interior(const Mesh& mesh) {
  std::vector<SurfaceQuery> q;
  for (uint32_t f = 0; f < 6; ++f)
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j)
        q.push_back(
            test::face_query(mesh, f, -0.4f + 0.8f * float(i) / 6, -0.4f + 0.8f * float(j) / 6));
  return q;
}

TEST(Analytic, FurnaceInteriorEveryModeAndExactBackEnd) {
  // furnace:le=L,rho=R (src/builtin_scenes.cpp): radiance L / (1 - R)
  // everywhere; the indirect map holds the light after at least one bounce,
  // whose irradiance is pi L R / (1 - R). Photons all have the same power
  // (survival R, scaled by R / R), so the estimate's noise is k's alone.
  const double le = 2, rho = 0.6;
  const double exact = kPi * le * rho / (1 - rho);
  const size_t k = 1000;
  const double sigma = 1 / std::sqrt(double(k) - 2);  // one estimate's relative spread
  CheckReport report(
      "furnace:le=2,rho=0.6, 1e6 indirect photons, k = 1000, disc; 294 interior points "
      "(>= 2.3 search radii from every edge); modes single/topology/auto x back ends "
      "jensen/nanoflann/flann-single/embree",
      strprintf("E_ind = pi Le rho / (1 - rho) = %.4f: every face's interior mean within 2 %%, "
                "the mean over all within 1 %%, every point within 5 sigma = %.1f %% (sigma = "
                "1/sqrt(k-2)); back ends agree to 1e-5",
                exact, 500 * sigma));

  Scene scene = load_scene("furnace:le=2,rho=0.6");
  EmbreeScene embree(scene.mesh);
  TraceParams tp;
  tp.photons = 1000000;
  TraceResult traced = trace_photons(scene.mesh, embree, tp);
  Partition partition = partition_polygons(scene.mesh, build_edge_table(scene.mesh), {});
  ASSERT_EQ(partition.maps, 6u);
  const std::vector<SurfaceQuery> queries = furnace_interior(scene.mesh);

  EstimateParams ep;
  ep.k = k;
  ep.max_dist = 0.1f;  // the 1000th photon lies about 0.044 away
  std::string outcome;
  double worst_face_all = 0, worst_point_all = 0, worst_backend_diff = 0, worst_mean_all = 0;
  size_t bad = 0;
  for (MapMode mode : {MapMode::single, MapMode::topology, MapMode::automatic}) {
    double worst_face = 0, worst_point = 0, worst_mean = 0;
    std::vector<double> first;  // jensen's estimates, query by query
    std::string chose;
    for (const char* index : {"jensen", "nanoflann", "flann-single", "embree"}) {
      MapSetParams mp;
      mp.mode = mode;
      mp.index = index;
      PhotonMapSet maps(traced.photons, partition.map_of_polygon, partition.maps, mp);
      if (mode == MapMode::automatic) chose = maps.auto_choice().chose;
      IrradianceEstimator est(maps, ep);
      EstimateScratch scratch;
      QueryStats stats;
      std::vector<double> e;
      for (const SurfaceQuery& q : queries) {
        Rgb r = est.estimate(q, scratch, stats).irradiance;
        bad += !finite_non_negative(r);
        e.push_back(r.g);
      }
      double all = 0;
      for (uint32_t f = 0; f < 6; ++f) {
        double sum = 0;
        for (size_t i = 0; i < 49; ++i) sum += e[f * 49 + i];
        worst_face = std::max(worst_face, std::fabs(sum / 49 / exact - 1));
        all += sum;
      }
      worst_mean = std::max(worst_mean, std::fabs(all / double(e.size()) / exact - 1));
      for (double x : e) worst_point = std::max(worst_point, std::fabs(x / exact - 1));
      if (first.empty()) first = e;
      for (size_t i = 0; i < e.size(); ++i)
        worst_backend_diff = std::max(worst_backend_diff, std::fabs(e[i] / first[i] - 1));
    }
    outcome +=
        strprintf("%s%s: worst face mean %+.2f %%, worst point %.1f %%; ", map_mode_name(mode),
                  chose.empty() ? "" : (" (chose " + chose + ")").c_str(), 100 * worst_face,
                  100 * worst_point);
    worst_face_all = std::max(worst_face_all, worst_face);
    worst_point_all = std::max(worst_point_all, worst_point);
    worst_mean_all = std::max(worst_mean_all, worst_mean);
  }
  outcome += strprintf(
      "worst mean over all points %.2f %%; back ends differ by at most %.1e; "
      "%zu NaN/Inf/negative; %llu stored of %llu emitted",
      100 * worst_mean_all, worst_backend_diff, bad, (unsigned long long)traced.stats.stored,
      (unsigned long long)traced.stats.emitted);
  report.outcome(outcome);
  EXPECT_EQ(bad, 0u);
  EXPECT_LT(worst_face_all, 0.02);
  EXPECT_LT(worst_mean_all, 0.01);
  EXPECT_LT(worst_point_all, 5 * sigma);
  EXPECT_LT(worst_backend_diff, 1e-5);
}

// ---------------------------------------------------------------------------
// 2. A square area light over a large black floor.

// The form factor from a differential area to a parallel rectangle [0,a] x
// [0,b] at height h whose corner lies straight above it (a, b >= 0).
double corner_form_factor(double a, double b, double h) {
  const double A = a / h, B = b / h, sa = std::sqrt(1 + A * A), sb = std::sqrt(1 + B * B);
  return (A / sa * std::atan(B / sa) + B / sb * std::atan(A / sb)) / (2 * kPi);
}

// The same for signed widths: the rectangle between 0 and a, 0 and b counts
// negatively when exactly one of them is negative.
double signed_corner(double a, double b, double h) {
  double s = (a < 0) != (b < 0) ? -1 : 1;
  return s * corner_form_factor(std::fabs(a), std::fabs(b), h);
}

// From the point (px, py) of a plane to the parallel rectangle [x0, x1] x
// [y0, y1] at height h above it, facing it: superposition of four corner
// rectangles.
double rect_form_factor(double px, double py, double x0, double x1, double y0, double y1,
                        double h) {
  return signed_corner(x1 - px, y1 - py, h) - signed_corner(x0 - px, y1 - py, h) -
         signed_corner(x1 - px, y0 - py, h) + signed_corner(x0 - px, y0 - py, h);
}

// The integral of cos cos' / (pi d^2) over the rectangle, midpoint rule.
double numeric_form_factor(double px, double py, double x0, double x1, double y0, double y1,
                           double h, int n) {
  double sum = 0, dx = (x1 - x0) / n, dy = (y1 - y0) / n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double x = x0 + (i + 0.5) * dx - px, y = y0 + (j + 0.5) * dy - py;
      double d2 = x * x + y * y + h * h;
      sum += h * h / (kPi * d2 * d2);
    }
  return sum * dx * dy;
}

// The mean of the unit light's F over the disc of radius r about (px, 0) on
// the floor (polar midpoint rule).
double disc_mean_form_factor(double px, double r) {
  const int nr = 32, na = 64;
  double sum = 0, weight = 0;
  for (int i = 0; i < nr; ++i) {
    double rho = (i + 0.5) * r / nr;
    for (int j = 0; j < na; ++j) {
      double a = (j + 0.5) * 2 * kPi / na;
      sum += rho *
             rect_form_factor(px + rho * std::cos(a), rho * std::sin(a), -0.5, 0.5, -0.5, 0.5, 1);
      weight += rho;
    }
  }
  return sum / weight;
}

TEST(Analytic, FormFactorToAParallelRectangle) {
  CheckReport report(
      "point-to-parallel-rectangle form factor (closed form, four signed corner rectangles)",
      "F -> 1 under the centre of a huge rectangle (0 < 1 - F < 1e-6 at 1e4 x 1e4, h = 1); "
      "F(a,b) = F(b,a); the unit square at h = 1 from its corner = atan(1/sqrt 2) / (sqrt 2 pi) "
      "= 0.138532; within 1e-6 of a "
      "1000 x 1000 midpoint integral of cos cos' / (pi d^2) at 6 points inside and outside");
  const double huge = rect_form_factor(0, 0, -5e3, 5e3, -5e3, 5e3, 1);
  const double asym =
      std::fabs(corner_form_factor(0.3, 1.7, 0.8) - corner_form_factor(1.7, 0.3, 0.8));
  const double unit = corner_form_factor(1, 1, 1);
  const double points[6][2] = {{0, 0}, {0.5, 0}, {0.5, 0.5}, {1.5, 0}, {2.5, 0.7}, {-0.2, 0.45}};
  double worst = 0;
  for (auto& p : points) {
    double closed = rect_form_factor(p[0], p[1], -0.5, 0.5, -0.5, 0.5, 1);
    double numeric = numeric_form_factor(p[0], p[1], -0.5, 0.5, -0.5, 0.5, 1, 1000);
    worst = std::max(worst, std::fabs(closed - numeric));
  }
  report.outcome(
      strprintf("huge: 1 - F = %.2e; |F(a,b) - F(b,a)| = %.1e; unit corner %.6f; "
                "worst |closed - numeric| %.1e; F(centre of the unit light) = %.6f",
                1 - huge, asym, unit, worst, rect_form_factor(0, 0, -0.5, 0.5, -0.5, 0.5, 1)));
  EXPECT_LT(1 - huge, 1e-6);
  EXPECT_GT(1 - huge, 0);
  EXPECT_LT(asym, 1e-15);
  EXPECT_NEAR(unit, 0.138532, 1e-6);
  EXPECT_LT(worst, 1e-6);
}

// A 20 x 20 floor of albedo 0 (y = 0, facing up) and a 1 x 1 light at
// height 1 (x, z in [-0.5, 0.5]) facing down, radiance 1, albedo 0.
PolygonSoup square_light_soup() {
  PolygonSoup s;
  uint32_t floor = s.material_id("floor");
  s.materials[floor].albedo = Rgb(0);
  uint32_t light = s.material_id("light");
  s.materials[light].albedo = Rgb(0);
  s.materials[light].emission = Rgb(1);
  uint32_t g = s.group_id("scene");
  auto quad = [&](double y, double h, bool up, uint32_t m) {
    std::vector<uint32_t> v = {s.add_vertex({-h, y, -h}), s.add_vertex({-h, y, h}),
                               s.add_vertex({h, y, h}), s.add_vertex({h, y, -h})};
    if (!up) std::reverse(v.begin(), v.end());
    s.add_polygon(v, m, g);
  };
  quad(0, 10, true, floor);
  quad(1, 0.5, false, light);
  return s;
}

TEST(Analytic, SquareLightOverABlackFloorAgainstTheFormFactor) {
  // Fixed photon count per map, many independent maps (seeds): the mean over
  // the maps is the estimate's expectation, its spread the noise.
  const size_t per_map = 10000, maps_n = 400;
  const std::vector<size_t> ks = {16, 50, 200, 800};
  CheckReport report(
      "1 x 1 light (Le = 1) at h = 1 over a 20 x 20 black floor, global map (direct hits only), "
      "10k stored photons a map, 400 maps (seeds 1..400), topology mode, disc; E = pi Le F at the "
      "centre, an edge's midpoint, a corner, 1 and 2 light sizes beyond the edge; k = "
      "16/50/200/800",
      "k = 16, centre: mean within 4 standard errors of k/(k-1) (Poisson counting, +6.7 %) and "
      "one map's spread within 20 % of 1/sqrt(k-2) x k/(k-1); the centre's bias falls as k grows "
      "and is below -2 % at k = 800: k/(k-1) shrinks, and the density is concave at the peak, "
      "so a wider disc averages in lower density (about -r^2/2 relative for this light); "
      "every estimate finite and non-negative");

  Scene scene;
  scene.mesh = build_mesh(square_light_soup());
  EmbreeScene embree(scene.mesh);
  const double exact_centre = kPi * rect_form_factor(0, 0, -0.5, 0.5, -0.5, 0.5, 1);
  struct Point {
    const char* name;
    double x, z;
  };
  const std::vector<Point> points = {
      {"centre", 0, 0}, {"edge", 0.5, 0}, {"corner", 0.5, 0.5}, {"+1", 1.5, 0}, {"+2", 2.5, 0}};
  const float y0 = float(0 - scene.mesh.offset.y);
  double emitted = 0;  // mean over the maps: the photon power is pi Le A / emitted
  std::vector<std::vector<std::vector<double>>> ratio(  // [k][point][map]
      ks.size(), std::vector<std::vector<double>>(points.size()));
  size_t bad = 0;
  for (size_t m = 0; m < maps_n; ++m) {
    TraceParams tp;
    tp.photons = per_map;
    tp.seed = 1 + m;
    tp.map = MapKind::global;
    TraceResult t = trace_photons(scene.mesh, embree, tp);
    emitted += double(t.stats.emitted) / double(maps_n);
    PhotonMapSet maps(t.photons, {0, 1}, 2, MapSetParams{});
    for (size_t ki = 0; ki < ks.size(); ++ki) {
      EstimateParams ep;
      ep.k = ks[ki];
      ep.max_dist = 5;
      IrradianceEstimator est(maps, ep);
      EstimateScratch scratch;
      QueryStats stats;
      for (size_t p = 0; p < points.size(); ++p) {
        SurfaceQuery q{Vec3f(float(points[p].x - scene.mesh.offset.x), y0,
                             float(points[p].z - scene.mesh.offset.z)),
                       Vec3f(0, 1, 0), 0};
        Rgb e = est.estimate(q, scratch, stats).irradiance;
        bad += !finite_non_negative(e);
        double exact = kPi * rect_form_factor(points[p].x, points[p].z, -0.5, 0.5, -0.5, 0.5, 1);
        ratio[ki][p].push_back(e.g / exact);
      }
    }
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / double(v.size());
  };
  auto sd = [&](const std::vector<double>& v) {
    double mu = mean(v), s = 0;
    for (double x : v) s += (x - mu) * (x - mu);
    return std::sqrt(s / double(v.size() - 1));
  };
  std::string outcome =
      strprintf("exact E at the centre %.4f; mean error (one map's rel. RMSE):", exact_centre);
  // The expected disc estimate: k/(k-1) times the exact E averaged over the
  // disc that holds k photons on average (density E / photon power).
  std::vector<double> predicted;
  const double photon_power = kPi / emitted;
  for (size_t k : ks) {
    double lo = 0, hi = 5;
    for (int it = 0; it < 60; ++it) {
      double r = (lo + hi) / 2;
      double expected_count = kPi * r * r * kPi * disc_mean_form_factor(0, r) / photon_power;
      (expected_count < double(k) ? lo : hi) = r;
    }
    double kk = double(k);
    predicted.push_back(kk / (kk - 1) * disc_mean_form_factor(0, lo) /
                            rect_form_factor(0, 0, -0.5, 0.5, -0.5, 0.5, 1) -
                        1);
  }
  std::vector<double> centre_bias, centre_stderr;
  for (size_t ki = 0; ki < ks.size(); ++ki) {
    outcome += strprintf(" k=%zu", ks[ki]);
    for (size_t p = 0; p < points.size(); ++p) {
      const std::vector<double>& r = ratio[ki][p];
      double rms = 0;
      for (double x : r) rms += (x - 1) * (x - 1);
      rms = std::sqrt(rms / double(r.size()));
      outcome += strprintf(" %s %+.1f%% (%.0f%%)", points[p].name, 100 * (mean(r) - 1), 100 * rms);
    }
    centre_bias.push_back(mean(ratio[ki][0]) - 1);
    centre_stderr.push_back(sd(ratio[ki][0]) / std::sqrt(double(maps_n)));
    outcome += strprintf(", centre predicted %+.1f%%;", 100 * predicted[ki]);
  }
  const double k0 = double(ks[0]), poisson = k0 / (k0 - 1);
  const double spread_theory = poisson / std::sqrt(k0 - 2);
  const double spread = sd(ratio[0][0]), stderr0 = spread / std::sqrt(double(maps_n));
  outcome += strprintf(
      " k=16 centre: mean %.4f vs k/(k-1) %.4f (standard error %.4f), spread %.3f "
      "vs %.3f; %zu NaN/Inf/negative",
      1 + centre_bias[0], poisson, stderr0, spread, spread_theory, bad);
  report.outcome(outcome);
  EXPECT_EQ(bad, 0u);
  EXPECT_NEAR(1 + centre_bias[0], poisson, 4 * stderr0);
  EXPECT_NEAR(spread / spread_theory, 1.0, 0.2);
  for (size_t ki = 1; ki < ks.size(); ++ki)
    EXPECT_LT(centre_bias[ki], centre_bias[ki - 1]) << "k = " << ks[ki];
  EXPECT_LT(centre_bias.back(), -0.02);
  for (size_t ki = 0; ki < ks.size(); ++ki)
    EXPECT_NEAR(centre_bias[ki], predicted[ki], 4 * centre_stderr[ki] + 0.01) << "k = " << ks[ki];
}

// ---------------------------------------------------------------------------
// 3 and 4. Synthetic photons, uniform on squares in the plane z = 0.

// A soup of n x n separate axis-aligned squares of side `side` in z = 0,
// facing +z, `gap` apart (they share no vertex: each is its own map).
PolygonSoup squares_soup(int n, double side, double gap) {
  PolygonSoup s;
  uint32_t m = s.material_id("white"), g = s.group_id("squares");
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double x = i * (side + gap), y = j * (side + gap);
      s.add_polygon({s.add_vertex({x, y, 0}), s.add_vertex({x + side, y, 0}),
                     s.add_vertex({x + side, y + side, 0}), s.add_vertex({x, y + side, 0})},
                    m, g);
    }
  return s;
}

// `count` photons uniform on polygon p (an axis-aligned square in z = 0 of
// the mesh), arriving straight down with power `power`.
void square_photons(const Mesh& mesh, uint32_t p, size_t count, float power, std::mt19937& rng,
                    std::vector<Photon>& out) {
  const Polygon& poly = mesh.polygons[p];
  Vec3f lo(INFINITY, INFINITY, 0), hi(-INFINITY, -INFINITY, 0);
  for (uint32_t k = 0; k < poly.count; ++k) {
    const Vec3f& v = mesh.positions[mesh.indices[poly.first + k]];
    lo = Vec3f(std::min(lo.x, v.x), std::min(lo.y, v.y), v.z);
    hi = Vec3f(std::max(hi.x, v.x), std::max(hi.y, v.y), v.z);
  }
  std::uniform_real_distribution<float> ux(lo.x, hi.x), uy(lo.y, hi.y);
  for (size_t i = 0; i < count; ++i)
    out.push_back({Vec3f(ux(rng), uy(rng), lo.z), Rgb(power), Vec3f(0, 0, -1), p});
}

TEST(Analytic, DiscBiasAtUniformDensity) {
  // One 1000 x 1000 square, 1e6 photons of power 1: density 1, E = 1.
  const std::vector<size_t> ks = {4, 8, 16, 64};
  CheckReport report(
      "1e6 photons uniform on a 1000 x 1000 square (density 1, power 1: E = 1), 9409 queries on "
      "a grid 10 apart (discs do not overlap); mean estimate / true for k = 4, 8, 16, 64",
      "disc: src/irradiance.cpp divides all k photons' power (the k-th included) by pi r_k^2, "
      "so for a Poisson process E[k / (pi r_k^2)] = k/(k-1) times the density: the ratio is "
      "k/(k-1) within 4 standard errors (sd of one estimate k/((k-1) sqrt(k-2))); hull: "
      "recorded, finite, and within 3 % of 1 for k >= 16 (Efron: hull vertices not counted)");
  PolygonSoup soup;
  uint32_t m = soup.material_id("white"), g = soup.group_id("plane");
  soup.add_polygon({soup.add_vertex({0, 0, 0}), soup.add_vertex({1000, 0, 0}),
                    soup.add_vertex({1000, 1000, 0}), soup.add_vertex({0, 1000, 0})},
                   m, g);
  Mesh mesh = build_mesh(soup);
  std::mt19937 rng(11);
  std::vector<Photon> photons;
  square_photons(mesh, 0, 1000000, 1.0f, rng, photons);
  PhotonMapSet maps(photons, {0}, 1, MapSetParams{});
  std::vector<SurfaceQuery> queries;
  for (int i = -48; i <= 48; ++i)
    for (int j = -48; j <= 48; ++j)
      queries.push_back({Vec3f(float(10 * i), float(10 * j), 0), Vec3f(0, 0, 1), 0});

  std::string outcome;
  std::vector<double> disc_ratio, hull_ratio, expected, stderr_;
  size_t bad = 0;
  for (size_t k : ks) {
    double sums[2] = {0, 0};
    for (AreaMethod area : {AreaMethod::disc, AreaMethod::hull}) {
      EstimateParams ep;
      ep.k = k;
      ep.max_dist = 20;
      ep.min_count = 1;
      ep.area = area;
      IrradianceEstimator est(maps, ep);
      EstimateScratch scratch;
      QueryStats stats;
      for (const SurfaceQuery& q : queries) {
        Rgb e = est.estimate(q, scratch, stats).irradiance;
        bad += !finite_non_negative(e);
        sums[area == AreaMethod::hull] += e.g;
      }
    }
    const double kk = double(k);
    disc_ratio.push_back(sums[0] / double(queries.size()));
    hull_ratio.push_back(sums[1] / double(queries.size()));
    expected.push_back(kk / (kk - 1));
    stderr_.push_back(kk / ((kk - 1) * std::sqrt(kk - 2)) / std::sqrt(double(queries.size())));
    outcome += strprintf("k=%zu: disc %.4f (k/(k-1) %.4f, s.e. %.4f), hull %.4f; ", k,
                         disc_ratio.back(), expected.back(), stderr_.back(), hull_ratio.back());
  }
  outcome += strprintf("%zu NaN/Inf/negative", bad);
  report.outcome(outcome);
  EXPECT_EQ(bad, 0u);
  for (size_t i = 0; i < ks.size(); ++i) {
    EXPECT_NEAR(disc_ratio[i], expected[i], 4 * stderr_[i]) << "k = " << ks[i];
    // And not 1: the bias is there, not hidden.
    EXPECT_GT(std::fabs(disc_ratio[i] - 1), 4 * stderr_[i]) << "k = " << ks[i];
    if (ks[i] >= 16) {
      EXPECT_NEAR(hull_ratio[i], 1.0, 0.03) << "k = " << ks[i];
    }
  }
}

TEST(Analytic, HalfAtAStraightMapBoundaryQuarterAtAConvexCorner) {
  // 64 separate unit squares (topology mode: each its own map), 10,000
  // photons of power 1e-4 on each: E = 1 inside.
  const size_t k = 100;
  CheckReport report(
      "topology mode, 64 separate unit squares (each its own map), 10k uniform photons each "
      "(E = 1), k = 100; queries at the 4 edge midpoints, the 4 corners and 5 interior points of "
      "every square",
      "disc: the k nearest photons fill only half (edge) or a quarter (corner) of the disc, so "
      "mean(edge) / mean(interior) within 0.5 +- 0.02 and mean(corner) / mean(interior) within "
      "0.25 +- 0.015; hull: the area of what the photons cover, so closer to 1 than the disc at "
      "both, within 10 % of 1; surface: the square's own area inside the ball, exactly what the "
      "photons cover, so within 1 +- 0.03 at both (the k/(k-1) bias cancels in the ratio)");
  Mesh mesh = build_mesh(squares_soup(8, 1, 0.5));
  std::mt19937 rng(5);
  std::vector<Photon> photons;
  for (uint32_t p = 0; p < mesh.polygon_count(); ++p)
    square_photons(mesh, p, 10000, 1e-4f, rng, photons);
  PhotonMapSet maps(photons, test::one_partition_per_polygon(mesh.polygon_count()),
                    uint32_t(mesh.polygon_count()), MapSetParams{});
  const EmbreeScene scene(mesh);
  const MapSurfaces surfaces(mesh, scene, maps);
  double sum[3][3] = {};  // [disc, hull, surface][interior, edge, corner]
  size_t count[3] = {}, bad = 0;
  for (AreaMethod area : {AreaMethod::disc, AreaMethod::hull, AreaMethod::surface}) {
    EstimateParams ep;
    ep.k = k;
    ep.max_dist = 0.5f;
    ep.area = area;
    IrradianceEstimator est(maps, ep, &surfaces);
    EstimateScratch scratch;
    QueryStats stats;
    for (uint32_t p = 0; p < mesh.polygon_count(); ++p) {
      const Polygon& poly = mesh.polygons[p];
      Vec3f c[4];
      for (int i = 0; i < 4; ++i) c[i] = mesh.positions[mesh.indices[poly.first + uint32_t(i)]];
      Vec3f centre = (c[0] + c[2]) * 0.5f;
      auto at = [&](const Vec3f& x, int kind) {
        Rgb e = est.estimate({x, Vec3f(0, 0, 1), p}, scratch, stats).irradiance;
        bad += !finite_non_negative(e);
        sum[int(area)][kind] += e.g;
        if (area == AreaMethod::disc) ++count[kind];
      };
      at(centre, 0);
      for (float dx : {-0.25f, 0.25f})
        for (float dy : {-0.25f, 0.25f}) at(centre + Vec3f(dx, dy, 0), 0);
      for (int i = 0; i < 4; ++i) {
        at((c[i] + c[(i + 1) % 4]) * 0.5f, 1);
        at(c[i], 2);
      }
    }
  }
  static_assert(int(AreaMethod::disc) == 0 && int(AreaMethod::hull) == 1 &&
                int(AreaMethod::surface) == 2);
  double ratio[3][2];
  for (int h = 0; h < 3; ++h)
    for (int kind = 1; kind < 3; ++kind)
      ratio[h][kind - 1] = (sum[h][kind] / double(count[kind])) / (sum[h][0] / double(count[0]));
  report.outcome(
      strprintf("disc: edge/interior %.4f, corner/interior %.4f; hull: edge/interior "
                "%.4f, corner/interior %.4f; surface: edge/interior %.4f, corner/interior %.4f; "
                "interior means disc %.4f, hull %.4f, surface %.4f; %zu NaN/Inf/negative",
                ratio[0][0], ratio[0][1], ratio[1][0], ratio[1][1], ratio[2][0], ratio[2][1],
                sum[0][0] / double(count[0]), sum[1][0] / double(count[0]),
                sum[2][0] / double(count[0]), bad));
  EXPECT_EQ(bad, 0u);
  EXPECT_NEAR(ratio[0][0], 0.5, 0.02);
  EXPECT_NEAR(ratio[0][1], 0.25, 0.015);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(std::fabs(ratio[1][i] - 1), std::fabs(ratio[0][i] - 1)) << i;
    EXPECT_NEAR(ratio[1][i], 1.0, 0.1) << i;
    EXPECT_NEAR(ratio[2][i], 1.0, 0.03) << i;
  }
  // Inside, the square's area in the ball is the whole disc: as the disc.
  EXPECT_NEAR(sum[2][0], sum[0][0], 1e-4 * sum[0][0]);
}

// A direction of travel into a surface of front normal n: the reverse of a
// cosine-distributed direction about n.
Vec3f arriving(const Vec3f& n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0, 1);
  float r = std::sqrt(u(rng)), phi = float(2 * kPi) * u(rng);
  Vec3f t = std::fabs(n.x) < 0.5f ? normalize(cross(n, Vec3f(1, 0, 0)))
                                  : normalize(cross(n, Vec3f(0, 1, 0)));
  Vec3f b = cross(n, t);
  return -(t * (r * std::cos(phi)) + b * (r * std::sin(phi)) +
           n * std::sqrt(std::max(0.0f, 1 - r * r)));
}

TEST(Analytic, ConcaveCornerSingleModeLeaksThroughTheDisc) {
  // 16 separate L-shaped pairs: a unit floor (z = 0, facing +z) and a unit
  // wall (y = y0, facing +y) sharing the floor's edge y = y0, 40,000 photons
  // on each (E = 1), arriving cosine-distributed.
  const size_t k = 200;
  const double strip = (0.1 * std::sqrt(1 - 0.01) + std::asin(0.1)) / (kPi / 2);
  const double predicted = 0.5 * (1 + 0.5 * strip);
  CheckReport report(
      "a concave 90-degree corner: 16 floor/wall pairs (unit squares sharing an edge), 40k "
      "uniform photons on each, k = 200, disc; 9 floor points on the shared edge and 9 x 5 in "
      "the floor's middle of every pair; topology (alpha 30: floor and wall in different maps) and "
      "single mode",
      strprintf("edge / interior: topology 0.5 +- 0.02 (the floor's half disc); single %.4f "
                "+- 0.02: the sphere holds the floor's and the wall's half discs (same r as "
                "inside), and the disc filter (0.1 r) lets through the wall's photons within "
                "0.1 r of the floor plane (%.2f %% of the wall's) that arrive from the floor's "
                "front (half of them): 0.5 (1 + %.4f / 2); hull recorded; surface: the floor's "
                "half disc in both modes (single: the wall faces away by 90 degrees, past "
                "normal_cos, so neither its photons nor its area count), so 1 +- 0.03",
                predicted, 100 * strip, strip));
  PolygonSoup soup;
  uint32_t m = soup.material_id("white"), g = soup.group_id("corners");
  const int pairs = 16;
  for (int i = 0; i < pairs; ++i) {
    const double x0 = 3.0 * (i % 4), y0 = 3.0 * (i / 4);
    uint32_t a = soup.add_vertex({x0, y0, 0}), b = soup.add_vertex({x0 + 1, y0, 0});
    soup.add_polygon({a, b, soup.add_vertex({x0 + 1, y0 + 1, 0}), soup.add_vertex({x0, y0 + 1, 0})},
                     m, g);
    soup.add_polygon({a, soup.add_vertex({x0, y0, 1}), soup.add_vertex({x0 + 1, y0, 1}), b}, m, g);
  }
  Mesh mesh = build_mesh(soup);
  Partition partition = partition_polygons(mesh, build_edge_table(mesh), {});
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<Photon> photons;
  std::vector<SurfaceQuery> edge, inside;
  for (uint32_t p = 0; p < mesh.polygon_count(); ++p) {
    const Polygon& poly = mesh.polygons[p];
    const Vec3f o = mesh.positions[mesh.indices[poly.first]];  // (x0, y0, 0)
    const Vec3f s = mesh.positions[mesh.indices[poly.first + 1]] - o;
    const Vec3f t = mesh.positions[mesh.indices[poly.first + 3]] - o;
    const Vec3f n(mesh.normals[p]);
    for (int i = 0; i < 40000; ++i)
      photons.push_back({o + s * u(rng) + t * u(rng), Rgb(2.5e-5f), arriving(n, rng), p});
    if (p % 2 == 0)  // a floor: its first edge is the shared one
      for (int j = 1; j <= 9; ++j) {
        edge.push_back({o + s * (0.1f * float(j)), n, p});
        for (float y : {0.3f, 0.4f, 0.5f, 0.6f, 0.7f})
          inside.push_back({o + s * (0.1f * float(j)) + t * y, n, p});
      }
  }
  double ratio[2][3];  // [single][disc, hull, surface]
  size_t bad = 0;
  const EmbreeScene scene(mesh);
  for (MapMode mode : {MapMode::topology, MapMode::single}) {
    MapSetParams mp;
    mp.mode = mode;
    PhotonMapSet maps(photons, partition.map_of_polygon, partition.maps, mp);
    const MapSurfaces surfaces(mesh, scene, maps);
    for (AreaMethod area : {AreaMethod::disc, AreaMethod::hull, AreaMethod::surface}) {
      EstimateParams ep;
      ep.k = k;
      ep.max_dist = 0.3f;
      ep.area = area;
      IrradianceEstimator est(maps, ep, &surfaces);
      EstimateScratch scratch;
      QueryStats stats;
      double mean[2] = {0, 0};
      for (int which = 0; which < 2; ++which) {
        const std::vector<SurfaceQuery>& queries = which ? inside : edge;
        for (const SurfaceQuery& q : queries) {
          Rgb e = est.estimate(q, scratch, stats).irradiance;
          bad += !finite_non_negative(e);
          mean[which] += e.g / double(queries.size());
        }
      }
      ratio[mode == MapMode::single][int(area)] = mean[0] / mean[1];
    }
  }
  report.outcome(strprintf(
      "%u maps in topology; edge / interior: topology disc %.4f, hull %.4f, surface %.4f; "
      "single disc %.4f (predicted %.4f), hull %.4f, surface %.4f; %zu NaN/Inf/negative",
      partition.maps, ratio[0][0], ratio[0][1], ratio[0][2], ratio[1][0], predicted, ratio[1][1],
      ratio[1][2], bad));
  EXPECT_EQ(partition.maps, uint32_t(2 * pairs));
  EXPECT_EQ(bad, 0u);
  EXPECT_NEAR(ratio[0][0], 0.5, 0.02);
  EXPECT_NEAR(ratio[1][0], predicted, 0.02);
  EXPECT_GT(ratio[1][0], ratio[0][0]);
  EXPECT_NEAR(ratio[0][2], 1.0, 0.03);
  EXPECT_NEAR(ratio[1][2], 1.0, 0.03);
}

}  // namespace
}  // namespace pmlab
