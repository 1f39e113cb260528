// The path-traced reference (reference.h) and pmlab reference: the furnace's
// exact indirect irradiance and radiance, the MIS estimator against light
// and cosine sampling alone on cornell, the light sampler's density, thread
// independence, the disk cache (hits, misses, stale files, no strays, never
// the real ~/.cache) and bad input with its exit codes.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "accuracy/reference.h"
#include "base/csv.h"
#include "base/error.h"
#include "base/image.h"
#include "scene/embree_scene.h"
#include "scene/light_sampler.h"
#include "scene/scene.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace pmlab {
namespace {

using test::expect_failure;
using test::fresh_dir;
using test::read_file;
using test::RunResult;
using test::stray_files;
using test::write_file;
using Args = std::vector<std::string>;

constexpr double kPi = 3.14159265358979323846;

double channel(const Rgb& c, int i) {
  return i == 0 ? c.r : i == 1 ? c.g : c.b;
}

// Interior points of the furnace's faces (normals into the cube), away from
// the edges and corners.
std::vector<SurfaceQuery> furnace_points() {
  return {{Vec3f(-0.5f, 0.1f, 0.2f), Vec3f(1, 0, 0), 0},
          {Vec3f(0.5f, -0.3f, 0.0f), Vec3f(-1, 0, 0), 1},
          {Vec3f(0.2f, -0.5f, -0.1f), Vec3f(0, 1, 0), 2},
          {Vec3f(0.0f, 0.5f, 0.3f), Vec3f(0, -1, 0), 3},
          {Vec3f(-0.25f, 0.25f, 0.5f), Vec3f(0, 0, -1), 5}};
}

// Furnace: every face emits Le inwards and reflects rho, so the radiance is
// Le / (1 - rho) everywhere and the irradiance from reflected light alone is
// pi Le / (1 - rho) - pi Le = pi Le rho / (1 - rho).
TEST(ReferenceTest, FurnaceIndirectIrradianceIsExact) {
  for (auto [le, rho] : {std::pair{1.0, 0.5}, std::pair{2.0, 0.8}}) {
    std::ostringstream spec;
    spec << "furnace:le=" << le << ",rho=" << rho;
    Scene scene = load_scene(spec.str());
    EmbreeScene embree(scene.mesh);
    ReferenceParams params;
    params.paths = 20000;
    ReferenceResult r = reference_irradiance(scene.mesh, embree, furnace_points(), params);
    const double expected = kPi * le * rho / (1 - rho);
    ASSERT_EQ(r.value.size(), 5u);
    for (size_t i = 0; i < r.value.size(); ++i)
      for (int c = 0; c < 3; ++c) {
        const double e = channel(r.value[i], c), se = channel(r.se[i], c);
        EXPECT_NEAR(e, expected, 3 * se + 1e-3 * expected) << spec.str() << " point " << i;
        EXPECT_GT(se, 0) << i;
        EXPECT_LT(se, 0.01 * expected) << i;
      }
    EXPECT_GT(r.stats.rays, 5 * params.paths);
  }
}

// Pixels inside the furnace see radiance Le / (1 - rho) in every direction.
TEST(ReferenceTest, FurnaceImageRadianceIsExact) {
  Scene scene = load_scene("furnace:le=1,rho=0.5");
  EmbreeScene embree(scene.mesh);
  ReferenceParams params;
  params.paths = 1024;
  ReferenceResult r = reference_image(scene.mesh, embree, *scene.camera, 8, 6, params);
  ASSERT_EQ(r.value.size(), 48u);
  double sum = 0, var = 0;
  for (size_t i = 0; i < r.value.size(); ++i) {
    sum += r.value[i].g;
    var += double(r.se[i].g) * r.se[i].g;
  }
  const double mean = sum / 48, se = std::sqrt(var) / 48;
  EXPECT_NEAR(mean, 2.0, 3 * se + 2e-3);
  EXPECT_LT(se, 0.01);
}

// The power-heuristic weights sum to one: MIS, light sampling alone and
// cosine sampling alone agree within their standard errors at points lit
// directly by cornell's light, and MIS is the least noisy.
TEST(ReferenceTest, MisAgreesWithEachStrategyAloneOnCornell) {
  Scene scene = load_scene("cornell");
  EmbreeScene embree(scene.mesh);
  const std::vector<SurfaceQuery> points = {
      {Vec3f(Vec3d(278, 0, 279) - scene.mesh.offset), Vec3f(0, 1, 0), 0},       // floor
      {Vec3f(Vec3d(150, 548.8, 150) - scene.mesh.offset), Vec3f(0, -1, 0), 1},  // ceiling
      {Vec3f(Vec3d(0, 274, 279) - scene.mesh.offset), Vec3f(1, 0, 0), 3},       // green wall
      {Vec3f(Vec3d(185, 165, 169) - scene.mesh.offset), Vec3f(0, 1, 0), 5}};    // short block
  ReferenceParams params;
  params.paths = 20000;
  ReferenceResult mis = reference_irradiance(scene.mesh, embree, points, params);
  for (ReferenceStrategy s : {ReferenceStrategy::light, ReferenceStrategy::cosine}) {
    params.strategy = s;
    ReferenceResult one = reference_irradiance(scene.mesh, embree, points, params);
    for (size_t i = 0; i < points.size(); ++i)
      for (int c = 0; c < 3; ++c) {
        const double a = channel(mis.value[i], c), b = channel(one.value[i], c);
        const double sa = channel(mis.se[i], c), sb = channel(one.se[i], c);
        EXPECT_GT(a, 0);
        EXPECT_NEAR(a, b, 4 * std::hypot(sa, sb)) << strategy_name(s) << " point " << i << " " << c;
        // MIS is never much noisier than a single strategy
        EXPECT_LT(sa, 1.2 * sb) << strategy_name(s) << " point " << i << " " << c;
      }
  }
}

TEST(ReferenceTest, LightSamplerAreaDensity) {
  Scene cornell = load_scene("cornell");
  LightSampler lights(cornell.mesh);
  for (uint32_t p = 0; p < 15; ++p) EXPECT_EQ(lights.pdf_area(p), 0.0f) << p;
  EXPECT_NEAR(lights.pdf_area(15), 1.0 / cornell.mesh.areas[15], 1e-6 / cornell.mesh.areas[15]);
  // Six equal lights: each chosen with probability 1/6, area 1.
  Scene furnace = load_scene("furnace");
  LightSampler six(furnace.mesh);
  for (uint32_t p = 0; p < 6; ++p) EXPECT_NEAR(six.pdf_area(p), 1.0 / 6, 1e-6) << p;
  // The density sample() reports for its points is the same.
  Rng rng(1, 0);
  EXPECT_NEAR(1 / lights.sample(rng).inv_pdf, lights.pdf_area(15), 1e-9);
}

TEST(ReferenceTest, ValidatesParams) {
  ReferenceParams p;
  p.paths = 0;
  EXPECT_THROW(validate(p), UsageError);
  p.paths = 1;
  p.max_depth = 0;
  EXPECT_THROW(validate(p), UsageError);
  EXPECT_THROW(parse_strategy("nee"), UsageError);
  EXPECT_EQ(parse_strategy("cosine"), ReferenceStrategy::cosine);
}

// ---- the CLI -------------------------------------------------------------

// Every run gets a private XDG_CACHE_HOME: tests never touch the real cache.
std::string xdg_home() {
  return test::temp_dir() + "/xdg";
}

RunResult reference(const Args& extra) {
  Args args{"reference"};
  args.insert(args.end(), extra.begin(), extra.end());
  return test::run_pmlab(args, {"XDG_CACHE_HOME=" + xdg_home()});
}

std::string cornell_queries() {
  return write_file("ref/cornell.csv",
                    "region,x,y,z,nx,ny,nz,face\n"
                    "floor,278,0,279,0,1,0,0\n"
                    "\"back, wall\",278,274,559.2,0,0,-1,-1\n"
                    "green,0,274,279,1,0,0,3\n"
                    "block,185,165,169,0,1,0,-1\n");
}

std::string furnace_queries() {
  return write_file("ref/furnace.csv",
                    "x,y,z,nx,ny,nz,face\n"
                    "-0.5,0.1,0.2,1,0,0,0\n"
                    "0,0.5,0.3,0,-1,0,3\n");
}

TEST(ReferenceCli, WritesTheQueryColumnsAndTheContract) {
  const std::string dir = fresh_dir("ref-out"), cache = fresh_dir("ref-out-cache");
  RunResult r = reference({"--scene", "cornell", "--queries", cornell_queries(), "--paths", "200",
                           "--out", dir + "/R.csv", "--json", "--cache-dir", cache});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["command"], "reference");
  EXPECT_GE(j["threads"].get<int>(), 1);
  for (const char* t : {"load", "estimate", "total"}) EXPECT_TRUE(j["time_s"][t].is_number()) << t;
  EXPECT_EQ(j["points"], 4);
  EXPECT_EQ(j["paths"], 200);
  EXPECT_GT(j["rays"].get<uint64_t>(), 4u * 200u);
  EXPECT_GT(j["median_rel_se"].get<double>(), 0);
  EXPECT_GE(j["max_rel_se"].get<double>(), j["median_rel_se"].get<double>());
  EXPECT_EQ(j["cache"], "miss");
  EXPECT_EQ(j["key"].get<std::string>().size(), 16u);
  EXPECT_EQ(j["cache_path"], cache + "/" + j["key"].get<std::string>() + ".ref");

  CsvReader csv(dir + "/R.csv");
  EXPECT_EQ(csv.columns(),
            (std::vector<std::string>{"region", "x", "y", "z", "nx", "ny", "nz", "face", "e_r",
                                      "e_g", "e_b", "se_r", "se_g", "se_b", "scene_id"}));
  std::vector<std::string> regions, faces;
  while (csv.next()) {
    regions.push_back(csv.text(0));
    faces.push_back(csv.text(7));
    EXPECT_GT(csv.number(csv.column("e_r")), 0);
    EXPECT_GT(csv.number(csv.column("se_r")), 0);
  }
  EXPECT_EQ(regions, (std::vector<std::string>{"floor", "back, wall", "green", "block"}));
  EXPECT_EQ(faces, (std::vector<std::string>{"0", "2", "3", "5"}));  // -1 resolved
  EXPECT_EQ(stray_files(dir), "R.csv ");
}

TEST(ReferenceCli, SameBytesWhateverTheThreadCount) {
  const std::string dir = fresh_dir("ref-threads");
  for (const char* t : {"1", "2"}) {
    RunResult r = reference({"--scene", "cornell", "--queries", cornell_queries(), "--paths", "300",
                             "--threads", t, "--no-cache", "--out", dir + "/R" + t + ".csv"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_FALSE(read_file(dir + "/R1.csv").empty());
  EXPECT_EQ(read_file(dir + "/R1.csv"), read_file(dir + "/R2.csv"));
  RunResult img;
  for (const char* t : {"1", "2"}) {
    img =
        reference({"--scene", "cornell", "--image", dir + "/I" + std::string(t) + ".pfm", "--width",
                   "12", "--height", "9", "--paths", "4", "--threads", t, "--no-cache"});
    ASSERT_EQ(img.exit_code, 0) << img.err;
  }
  EXPECT_EQ(read_file(dir + "/I1.pfm"), read_file(dir + "/I2.pfm"));
}

nlohmann::json run_json(const Args& args) {
  Args a = args;
  a.push_back("--json");
  RunResult r = reference(a);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
}

TEST(ReferenceCli, CacheHitsMissesAndStaleFiles) {
  const std::string dir = fresh_dir("ref-cache"), cache = fresh_dir("ref-cache-dir");
  const std::string q = furnace_queries();
  auto args = [&](const std::string& scene, const std::string& paths, const std::string& seed,
                  const std::string& out) {
    return Args{"--scene", scene,           "--queries",   q,    "--paths", paths, "--seed", seed,
                "--out",   dir + "/" + out, "--cache-dir", cache};
  };
  nlohmann::json first = run_json(args("furnace", "400", "1", "a.csv"));
  EXPECT_EQ(first["cache"], "miss");
  nlohmann::json second = run_json(args("furnace", "400", "1", "b.csv"));
  EXPECT_EQ(second["cache"], "hit");
  EXPECT_EQ(second["key"], first["key"]);
  EXPECT_EQ(second["rays"], first["rays"]);  // the recorded computation's figures
  EXPECT_EQ(read_file(dir + "/a.csv"), read_file(dir + "/b.csv"));
  EXPECT_FALSE(read_file(dir + "/a.csv").empty());

  // Whatever changes the numbers changes the key.
  for (const Args& other :
       {args("furnace", "500", "1", "c.csv"), args("furnace", "400", "2", "c.csv"),
        args("furnace:rho=0.4", "400", "1", "c.csv")}) {
    nlohmann::json j = run_json(other);
    EXPECT_EQ(j["cache"], "miss") << other[1] << " " << other[5] << " " << other[7];
    EXPECT_NE(j["key"], first["key"]);
  }
  Args depth = args("furnace", "400", "1", "c.csv");
  depth.insert(depth.end(), {"--max-depth", "3"});
  EXPECT_EQ(run_json(depth)["cache"], "miss");

  // Another scene's entry copied onto this key's file: detected, recomputed
  // (the right answer) and overwritten.
  nlohmann::json rho4 = run_json(args("furnace:rho=0.4", "400", "1", "rho4.csv"));
  EXPECT_EQ(rho4["cache"], "hit");
  fs::copy_file(rho4["cache_path"].get<std::string>(), first["cache_path"].get<std::string>(),
                fs::copy_options::overwrite_existing);
  Args stale = args("furnace", "400", "1", "d.csv");
  stale.push_back("--json");
  RunResult r = reference(stale);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["cache"], "stale");
  EXPECT_NE(r.err.find("reference cache " + first["cache_path"].get<std::string>() +
                       " is for another scene/parameters: recomputing"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(read_file(dir + "/d.csv"), read_file(dir + "/a.csv"));
  EXPECT_EQ(run_json(args("furnace", "400", "1", "e.csv"))["cache"], "hit");

  // A truncated entry is stale too.
  const std::string path = first["cache_path"];
  std::string bytes = read_file(path);
  std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() - 5);
  EXPECT_EQ(run_json(args("furnace", "400", "1", "f.csv"))["cache"], "stale");
  EXPECT_EQ(read_file(dir + "/f.csv"), read_file(dir + "/a.csv"));

  // Only whole entries, no temporaries.
  for (const auto& e : fs::directory_iterator(cache))
    EXPECT_EQ(e.path().extension(), ".ref") << e.path();
  EXPECT_EQ(stray_files(dir), "a.csv b.csv c.csv d.csv e.csv f.csv rho4.csv ");
}

TEST(ReferenceCli, DefaultCacheDirAndNoCache) {
  const std::string dir = fresh_dir("ref-xdg");
  fs::remove_all(xdg_home());
  const Args base{"--scene", "furnace", "--queries", furnace_queries(), "--paths", "50"};
  Args off = base;
  off.insert(off.end(), {"--out", dir + "/off.csv", "--no-cache", "--json"});
  RunResult r = reference(off);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["cache"], "off");
  EXPECT_EQ(j["cache_path"], "");
  EXPECT_FALSE(fs::exists(xdg_home()));  // nothing written anywhere
  const std::string given = fresh_dir("ref-xdg-given");
  Args off_given = off;
  off_given.insert(off_given.end(), {"--cache-dir", given});
  ASSERT_EQ(reference(off_given).exit_code, 0);
  EXPECT_EQ(stray_files(given), "");

  Args on = base;
  on.insert(on.end(), {"--out", dir + "/on.csv", "--json"});
  j = run_json(on);
  EXPECT_EQ(j["cache"], "miss");
  EXPECT_EQ(j["cache_path"],
            xdg_home() + "/pmlab/references/" + j["key"].get<std::string>() + ".ref");
  EXPECT_TRUE(fs::exists(j["cache_path"].get<std::string>()));
  EXPECT_EQ(read_file(dir + "/on.csv"), read_file(dir + "/off.csv"));
}

TEST(ReferenceCli, ImageMatchesTheFurnaceAndIsCached) {
  const std::string dir = fresh_dir("ref-image"), cache = fresh_dir("ref-image-cache");
  const Args args{"--scene", "furnace", "--width", "8",           "--height",
                  "6",       "--paths", "256",     "--cache-dir", cache};
  Args a = args;
  a.insert(a.end(), {"--image", dir + "/a.pfm"});
  nlohmann::json j = run_json(a);
  EXPECT_EQ(j["cache"], "miss");
  EXPECT_EQ(j["width"], 8);
  EXPECT_TRUE(j["time_s"]["render"].is_number());
  Image image = read_pfm(dir + "/a.pfm");
  ASSERT_EQ(image.width, 8);
  ASSERT_EQ(image.height, 6);
  double sum = 0;
  for (const Rgb& p : image.pixels) sum += p.r;
  EXPECT_NEAR(sum / 48, 2.0, 0.05);  // Le / (1 - rho)

  Args b = args;
  b.insert(b.end(), {"--image", dir + "/b.pfm"});
  EXPECT_EQ(run_json(b)["cache"], "hit");
  EXPECT_EQ(read_file(dir + "/a.pfm"), read_file(dir + "/b.pfm"));
  Args png = args;
  png.insert(png.end(), {"--image", dir + "/c.png"});
  EXPECT_EQ(run_json(png)["cache"], "hit");  // the format is not part of the key
  Args moved = args;
  moved.insert(moved.end(), {"--image", dir + "/d.pfm", "--camera", "fov=60"});
  EXPECT_EQ(run_json(moved)["cache"], "miss");
  EXPECT_EQ(stray_files(dir), "a.pfm b.pfm c.png d.pfm ");
}

TEST(ReferenceCli, BadInput) {
  const std::string dir = fresh_dir("ref-bad");
  const std::string out = dir + "/R.csv";
  const std::string q = cornell_queries();
  expect_failure(reference({"--scene", "cornell", "--queries", q, "--paths", "0", "--out", out}), 2,
                 "--paths");
  expect_failure(reference({"--scene", "cornell", "--queries", q, "--paths", "10", "--max-depth",
                            "0", "--out", out}),
                 2, "--max-depth");
  expect_failure(reference({"--scene", "cornell", "--paths", "10", "--out", out}), 2, "--queries");
  expect_failure(reference({"--scene", "cornell", "--paths", "10", "--image", dir + "/x.jpg"}), 2,
                 "--image");
  expect_failure(reference({"--scene", "cornell", "--queries", q, "--paths", "10", "--strategy",
                            "nee", "--out", out}),
                 2, "--strategy");

  // Polygon ids of another scene: face 20 of 16, and a face the point is not on.
  const std::string ids = write_file("ref-bad-q/ids.csv",
                                     "x,y,z,nx,ny,nz,face\n"
                                     "278,0,279,0,1,0,0\n"
                                     "278,0,279,0,1,0,20\n");
  expect_failure(reference({"--scene", "cornell", "--queries", ids, "--paths", "10", "--out", out,
                            "--no-cache"}),
                 1, ids + ":3: face 20 is not a polygon of the scene");
  const std::string off = write_file("ref-bad-q/off.csv",
                                     "x,y,z,nx,ny,nz,face\n"
                                     "278,0,279,0,1,0,1\n");
  expect_failure(reference({"--scene", "cornell", "--queries", off, "--paths", "10", "--out", out,
                            "--no-cache"}),
                 1, off + ":2: the point lies");
  expect_failure(reference({"--scene", "cornell", "--queries", dir + "/missing.csv", "--paths",
                            "10", "--out", out, "--no-cache"}),
                 1, "missing.csv");
  expect_failure(reference({"--scene", "cornell:le=0", "--queries", q, "--paths", "10", "--out",
                            out, "--no-cache"}),
                 1, "no emitting polygon");
  EXPECT_EQ(stray_files(dir), "");
}

}  // namespace
}  // namespace pmlab
