// Sample sets (src/sample_set.h) and `pmlab samples`: the counts and regions
// on the built-in cornell box (its floor-wall crease is a crease at alpha 30
// and not at 180; the blocks' open bottoms are boundaries), the edge classes
// with --seams, area stratification, edge points within d of an edge, the
// file read back by read_surface_queries and by `pmlab irradiance`,
// determinism for a seed whatever the thread count, and bad flags.
#include "accuracy/sample_set.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "base/csv.h"
#include "photon/surface_queries.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::expect_failure;
using test::run_pmlab;
using test::RunResult;
using test::stray_files;
using Args = std::vector<std::string>;

constexpr double kD = 20;  // mm in cornell

const Scene& cornell() {
  static const Scene scene = load_scene("cornell");
  return scene;
}

SampleSetParams params(double alpha, size_t n = 2000) {
  SampleSetParams p;
  p.n = n;
  p.edge_dist = kD;
  p.partition.alpha_deg = alpha;
  p.seed = 3;
  return p;
}

Vec3f mesh_frame(const Mesh& mesh, double x, double y, double z) {
  return Vec3f(Vec3d(x, y, z) - mesh.offset);
}

double segment_distance(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double t = std::clamp(dot(p - a, ab) / length_squared(ab), 0.0, 1.0);
  return length(p - (a + ab * t));
}

// Brute force: the distance to the nearest crease or boundary edge.
double nearest_open_or_crease(const Mesh& mesh, const EdgeTable& edges,
                              const std::vector<EdgeClass>& cls, const Vec3f& p) {
  double best = INFINITY;
  for (size_t i = 0; i < edges.edges.size(); ++i)
    if (cls[i] != EdgeClass::connected)
      best = std::min(best, segment_distance(Vec3d(p), Vec3d(mesh.positions[edges.edges[i].v0]),
                                             Vec3d(mesh.positions[edges.edges[i].v1])));
  return best;
}

TEST(Samples, CountsAndEdgeClassesOnCornell) {
  const Mesh& mesh = cornell().mesh;
  const SampleSet s = make_sample_set(mesh, params(30));
  ASSERT_EQ(s.points.size(), 2000u);
  EXPECT_EQ(s.edge_points, 500u);  // the default quarter
  EXPECT_EQ(s.area_points, 1500u);
  EXPECT_TRUE(s.warnings.empty());
  size_t sum = 0;
  for (size_t r = 0; r < kRegions; ++r) {
    EXPECT_GT(s.region_points[r], 0u) << region_name(Region(r));
    sum += s.region_points[r];
  }
  EXPECT_EQ(sum, 2000u);
  // The shell's 8 inner corners and each block's 8 edges fold by 90 degrees;
  // the shell's 4 front edges, the blocks' bottoms and the light are open.
  EXPECT_EQ(s.crease_edges, 8u + 2 * 8u);
  EXPECT_EQ(s.boundary_edges, 4u + 2 * 4u + 4u);
  EXPECT_EQ(s.connected_edges, 0u);
  double area = 0;
  for (uint32_t p = 0; p < 15; ++p) area += mesh.areas[p];  // all but the light
  EXPECT_NEAR(s.area / area, 1, 1e-5);  // triangles in float, polygons' Newell areas
  for (size_t i = 0; i < s.points.size(); ++i) {
    EXPECT_NE(s.points[i].query.polygon, 15u) << i;  // never on the light
    EXPECT_EQ(s.points[i].near_edge, i >= 1500) << i;
  }

  const SampleSet all = make_sample_set(mesh, params(180));
  EXPECT_EQ(all.crease_edges, 0u);
  EXPECT_EQ(all.connected_edges, 24u);
  EXPECT_EQ(all.boundary_edges, 16u);
  EXPECT_EQ(all.region_points[size_t(Region::crease)], 0u);
}

TEST(Samples, FloorWallCreaseIsACreaseAtThirtyDegreesOnly) {
  const Mesh& mesh = cornell().mesh;
  const EdgeTable edges = build_edge_table(mesh);
  // On the floor 9.2 mm from the back wall; on the short block's side 5 mm
  // above its open bottom edge.
  const std::vector<Vec3f> points = {mesh_frame(mesh, 278, 0, 550), mesh_frame(mesh, 106, 5, 145),
                                     mesh_frame(mesh, 150, 0, 450)};
  for (double alpha : {30.0, 180.0}) {
    PartitionParams pp;
    pp.alpha_deg = alpha;
    const Partition part = partition_polygons(mesh, edges, pp);
    const std::vector<Region> r = classify_regions(mesh, edges, part.edge_class, kD, points);
    EXPECT_EQ(r[0], alpha == 30 ? Region::crease : Region::interior) << alpha;
    EXPECT_EQ(r[1], Region::boundary) << alpha;
    EXPECT_EQ(r[2], Region::interior) << alpha;
  }

  // The sample set's own floor points by the back wall: the same at both
  // alphas (area points do not depend on alpha), crease at 30 only.
  const SampleSet s30 = make_sample_set(mesh, params(30)),
                  s180 = make_sample_set(mesh, params(180));
  size_t near_wall = 0;
  for (size_t i = 0; i < s30.area_points; ++i) {
    const SamplePoint& p = s30.points[i];
    ASSERT_EQ(p.query.position, s180.points[i].query.position);
    const Vec3d w = Vec3d(p.query.position) + mesh.offset;
    if (p.query.polygon != 0 || w.z < 559.2 - kD + 0.5 || w.x > 540 || w.x < 10) continue;
    ++near_wall;
    EXPECT_EQ(p.region, Region::crease) << i;
    EXPECT_NE(s180.points[i].region, Region::crease) << i;
  }
  EXPECT_GT(near_wall, 5u);
}

TEST(Samples, SeamsMakeOverlappingEdgesShared) {
  // A floor and a wall meeting at 90 degrees along a T-junction: the wall's
  // bottom is split in two at x = 0.5, the floor's edge is not.
  const std::string obj = test::write_file("samples-seams/t.obj",
                                           "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\n"
                                           "v 0.5 0 0\nv 1 1 0\nv 0 1 0\n"
                                           "f 1 4 3 2\nf 1 5 2 6 7\n");
  const Mesh mesh = load_scene(obj).mesh;
  const EdgeTable edges = build_edge_table(mesh);
  const Vec3f near_seam = mesh_frame(mesh, 0.25, 0, 0.05);
  for (const auto& [seams, alpha, expected] :
       {std::tuple{false, 30.0, Region::boundary}, std::tuple{true, 30.0, Region::crease},
        std::tuple{true, 180.0, Region::interior}}) {
    PartitionParams pp;
    pp.alpha_deg = alpha;
    pp.seams = seams;
    const Partition part = partition_polygons(mesh, edges, pp);
    EXPECT_EQ(classify_regions(mesh, edges, part.edge_class, 0.1, {near_seam})[0], expected)
        << seams << " " << alpha;
  }
}

TEST(Samples, AreaPointsAreStratifiedByPolygonArea) {
  const Mesh& mesh = cornell().mesh;
  SampleSetParams p = params(30, 4000);
  p.edge_fraction = 0;
  const SampleSet s = make_sample_set(mesh, p);
  ASSERT_EQ(s.area_points, 4000u);
  std::vector<size_t> count(mesh.polygon_count(), 0);
  for (const SamplePoint& q : s.points) ++count[q.query.polygon];
  for (uint32_t poly = 0; poly < 15; ++poly) {
    // A polygon's triangles are a run of the CDF: its strata give it its
    // share to within the two strata at the ends of the run.
    const double expected = 4000 * mesh.areas[poly] / s.area;
    EXPECT_LE(std::fabs(double(count[poly]) - expected), 2.0) << poly;
  }
}

TEST(Samples, EdgePointsLieWithinDOfAnEdge) {
  const Mesh& mesh = cornell().mesh;
  const EdgeTable edges = build_edge_table(mesh);
  for (double alpha : {30.0, 180.0}) {
    PartitionParams pp;
    pp.alpha_deg = alpha;
    const Partition part = partition_polygons(mesh, edges, pp);
    const SampleSet s = make_sample_set(mesh, params(alpha));
    size_t near = 0;
    for (const SamplePoint& p : s.points) {
      if (!p.near_edge) continue;
      ++near;
      // d up to the float rounding of the point and the lift onto warped walls.
      EXPECT_LE(nearest_open_or_crease(mesh, edges, part.edge_class, p.query.position),
                kD * (1 + 1e-3));
      EXPECT_LE(distance_to_polygon(mesh, p.query.polygon, Vec3d(p.query.position)), 1e-3);
    }
    EXPECT_EQ(near, 500u);
  }
}

RunResult samples(const Args& extra) {
  Args args{"samples"};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_pmlab(args);
}

TEST(Samples, CliFileReadsBackAsSurfaceQueries) {
  const std::string dir = test::fresh_dir("samples-cli");
  const std::string out = dir + "/Q.csv";
  RunResult r = samples({"--scene", "cornell", "--n", "600", "--alpha", "30", "--edge-dist", "20",
                         "--seed", "3", "--out", out, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["command"], "samples");
  EXPECT_GE(j["threads"].get<int>(), 1);
  EXPECT_TRUE(j["time_s"]["total"].is_number());
  EXPECT_TRUE(j["time_s"]["load"].is_number());
  EXPECT_EQ(j["n"], 600);
  EXPECT_EQ(j["edge_points"], 150);
  EXPECT_EQ(j["area_points"], 450);
  EXPECT_EQ(j["edge_dist"], 20.0);
  EXPECT_EQ(j["alpha"], 30.0);
  EXPECT_EQ(j["edges"]["crease"], 24);
  EXPECT_EQ(j["edges"]["boundary"], 16);
  EXPECT_GT(j["area"].get<double>(), 0);
  EXPECT_TRUE(j["warnings"].empty());
  EXPECT_NE(r.err.find("600 points"), std::string::npos) << r.err;  // the text on stderr

  // Every row accepted, on its polygon, region as tagged.
  const Mesh& mesh = cornell().mesh;
  const EmbreeScene embree(mesh);
  const SurfaceQueryFile f = read_surface_queries(out, mesh, embree);
  EXPECT_EQ(f.columns,
            (std::vector<std::string>{"x", "y", "z", "nx", "ny", "nz", "face", "region"}));
  ASSERT_EQ(f.queries.size(), 600u);
  SampleSetParams p = params(30, 600);
  const SampleSet s = make_sample_set(mesh, p);
  size_t per_region[kRegions] = {};
  for (size_t i = 0; i < 600; ++i) {
    EXPECT_EQ(f.queries[i].polygon, s.points[i].query.polygon) << i;
    EXPECT_LE(length(Vec3d(f.queries[i].position) - Vec3d(s.points[i].query.position)), 1e-9) << i;
    EXPECT_EQ(f.rows[i][7], region_name(s.points[i].region)) << i;
    ++per_region[size_t(s.points[i].region)];
  }
  for (size_t r2 = 0; r2 < kRegions; ++r2)
    EXPECT_EQ(j["regions"][region_name(Region(r2))], per_region[r2]);

  // pmlab irradiance reads it unchanged and carries the region through.
  RunResult e = run_pmlab({"irradiance", "--scene", "cornell", "--photons", "5000", "--queries",
                           out, "--out", dir + "/E.csv"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  CsvReader csv(dir + "/E.csv");
  EXPECT_TRUE(csv.find_column("region"));
  EXPECT_EQ(stray_files(dir), "E.csv Q.csv ");
}

TEST(Samples, SameSeedSameFileWhateverTheThreads) {
  const std::string dir = test::fresh_dir("samples-threads");
  auto file = [&](const std::string& threads, const std::string& seed) {
    const std::string out = dir + "/Q" + threads + "-" + seed + ".csv";
    RunResult r = samples({"--scene", "room", "--n", "3000", "--alpha", "30", "--edge-dist", "0.05",
                           "--seed", seed, "--threads", threads, "--out", out});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return test::read_file(out);
  };
  const std::string one = file("1", "5");
  EXPECT_FALSE(one.empty());
  EXPECT_EQ(one, file("2", "5"));
  EXPECT_NE(one, file("2", "6"));
}

TEST(Samples, NoCreaseOrBoundaryEdgesWarnsAndStratifiesAll) {
  const std::string dir = test::fresh_dir("samples-closed");
  // The furnace cube is closed: at alpha 180 every edge is connected.
  RunResult r = samples({"--scene", "furnace:le=0", "--n", "100", "--alpha", "180", "--edge-dist",
                         "0.05", "--out", dir + "/Q.csv", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["edge_points"], 0);
  EXPECT_EQ(j["area_points"], 100);
  EXPECT_EQ(j["regions"]["interior"], 100);
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_NE(j["warnings"][0].get<std::string>().find("stratified"), std::string::npos);
  EXPECT_NE(r.err.find(j["warnings"][0].get<std::string>()), std::string::npos) << r.err;
}

TEST(Samples, BadFlagsExitTwoAndWriteNothing) {
  const std::string dir = test::fresh_dir("samples-bad");
  const std::string out = dir + "/Q.csv";
  auto run = [&](const Args& flags) {
    Args args{"--out", out};
    for (const auto& [flag, value] : {std::pair{"--scene", "cornell"}, std::pair{"--n", "100"},
                                      std::pair{"--alpha", "30"}, std::pair{"--edge-dist", "20"}})
      if (std::find(flags.begin(), flags.end(), flag) == flags.end())
        args.insert(args.end(), {flag, value});
    args.insert(args.end(), flags.begin(), flags.end());
    return samples(args);
  };
  expect_failure(run({"--n", "0"}), 2, "--n must be in [1, 1e9], got 0");
  expect_failure(run({"--n", "-5"}), 2, "--n -5: must not be negative");
  expect_failure(run({"--n", "2000000000"}), 2, "--n must be in [1, 1e9], got 2000000000");
  expect_failure(run({"--n", "many"}), 2, "--n");
  expect_failure(run({"--edge-dist", "0"}), 2, "--edge-dist must be a positive distance");
  expect_failure(run({"--edge-dist", "-1"}), 2, "--edge-dist must be a positive distance");
  expect_failure(run({"--edge-dist", "nan"}), 2, "--edge-dist must be a positive distance");
  expect_failure(run({"--edge-fraction", "1.5"}), 2, "--edge-fraction must be in [0, 1]");
  expect_failure(run({"--alpha", "181"}), 2, "--alpha must be an angle in [0, 180] degrees");
  expect_failure(samples({"--scene", "cornell", "--n", "10", "--edge-dist", "1", "--out", out}), 2,
                 "--alpha is required");
  expect_failure(run({"--scene", "cornel"}), 2, "cornel");
  EXPECT_EQ(stray_files(dir), "");
  // An unreadable scene file is an input error, and leaves nothing either.
  expect_failure(run({"--scene", dir + "/absent.obj"}), 1, "absent.obj");
  EXPECT_EQ(stray_files(dir), "");
}

}  // namespace
}  // namespace pmlab
