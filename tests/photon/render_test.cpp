// The renderer: --camera parsing, the furnace's exact radiance with and
// without final gathering, thread-count independence, and the partition and
// wireframe views.
#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "base/error.h"
#include "photon/render.h"
#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"

namespace pmlab {
namespace {

constexpr float kPi = 3.14159265358979323846f;

// ---------------------------------------------------------------- --camera

TEST(CameraParse, FullAndPartialSpecs) {
  Camera base;
  base.eye = {1, 2, 3};
  base.look = {4, 5, 6};
  base.up = {0, 0, 1};
  base.fov_deg = 50;
  Camera c = parse_camera("eye=0,1,2;look=0,1,-5;up=0,1,0;fov=35.5", base);
  EXPECT_EQ(c.eye, Vec3d(0, 1, 2));
  EXPECT_EQ(c.look, Vec3d(0, 1, -5));
  EXPECT_EQ(c.up, Vec3d(0, 1, 0));
  EXPECT_EQ(c.fov_deg, 35.5);

  c = parse_camera("fov=20; eye = -1e2, 0.5 ,3;", base);  // any order, spaces, trailing ';'
  EXPECT_EQ(c.eye, Vec3d(-100, 0.5, 3));
  EXPECT_EQ(c.look, base.look);
  EXPECT_EQ(c.up, base.up);
  EXPECT_EQ(c.fov_deg, 20);

  c = parse_camera("", base);
  EXPECT_EQ(c.eye, base.eye);
  EXPECT_EQ(c.fov_deg, base.fov_deg);
}

TEST(CameraParse, EveryBadSpecIsAUsageErrorNamingCameraAndThePart) {
  Camera base;  // eye (0,0,1), look (0,0,0), up (0,1,0)
  // {spec, a part of the message}
  std::vector<std::pair<std::string, std::string>> bad = {
      {"eye=1,2", "eye=1,2"},                  // two numbers
      {"eye=1,2,3,4", "eye=1,2,3,4"},          // four
      {"eye=1,x,3", "'x'"},                    // not a number
      {"eye=1,,3", "eye=1,,3"},                // empty
      {"look=nan,0,0", "'nan'"},               // NaN
      {"look=0,inf,0", "'inf'"},               // infinite
      {"look=1e999,0,0", "'1e999'"},           // overflows
      {"fov=abc", "'abc'"},                    // not a number
      {"fov=0", "fov=0"},                      // outside (0, 180)
      {"fov=180", "fov=180"},                  //
      {"fov=-5", "fov=-5"},                    //
      {"fov=nan", "'nan'"},                    //
      {"zoom=2", "zoom"},                      // unknown key
      {"eye", "'eye'"},                        // no '='
      {"fov=30;fov=40", "given twice"},        // repeated key
      {"eye=0,0,0;look=0,0,0", "same point"},  // eye == look
      {"up=0,0,5", "parallel"},                // up along the view direction
      {"up=0,0,0", "parallel"},                // zero up
      {"eye=0,5,0", "parallel"},               // the base's up becomes parallel
  };
  for (const auto& [spec, part] : bad) {
    try {
      parse_camera(spec, base);
      ADD_FAILURE() << "'" << spec << "' was accepted";
    } catch (const ParamError& e) {  // the CLI says --camera
      std::string what = e.what();
      EXPECT_EQ(e.param(), "camera") << what;
      EXPECT_NE(what.find(part), std::string::npos) << spec << ": " << what;
    }
  }
}

TEST(CameraRays, CentreAndCornersFollowTheFieldOfView) {
  Camera cam;
  cam.eye = {10, 0, 0};
  cam.look = {10, 0, -1};
  cam.fov_deg = 90;
  CameraRays rays(cam, Vec3d(10, 0, 0), 200, 100);
  EXPECT_EQ(rays.origin(), Vec3f(0, 0, 0));
  Vec3f centre = rays.direction(100, 50);
  EXPECT_NEAR(centre.z, -1, 1e-6);
  // Top edge at 45 degrees up; the left edge at atan(2) (aspect 2).
  Vec3f top = rays.direction(100, 0);
  EXPECT_NEAR(top.y / -top.z, 1, 1e-6);
  Vec3f left = rays.direction(0, 50);
  EXPECT_NEAR(left.x / -left.z, -2, 1e-6);
  EXPECT_NEAR(rays.pixel_angle(), 2 * std::atan(1.0 / 100), 1e-12);
}

// ---------------------------------------------------------------- furnace

struct Stats {
  double mean = 0, median = 0, min = INFINITY, max = -INFINITY;
};
Stats stats(const Image& image) {
  std::vector<double> v;
  Stats s;
  for (const Rgb& c : image.pixels) {
    EXPECT_TRUE(c.r == c.g && c.g == c.b) << "a grey scene renders grey";
    v.push_back(c.r);
    s.mean += c.r;
    s.min = std::min(s.min, double(c.r));
    s.max = std::max(s.max, double(c.r));
  }
  s.mean /= v.size();
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  s.median = v[v.size() / 2];
  return s;
}

class Furnace : public ::testing::Test {
 protected:
  static constexpr float kLe = 1, kRho = 0.5f;
  Furnace() : scene_(load_scene("furnace:le=1,rho=0.5")), rt_(scene_.mesh) {}

  Image render_with(const RenderParams& params, float lookup, const Camera& camera) {
    return render(scene_.mesh, rt_, camera, params,
                  [=](const SurfacePoint&) { return Rgb(lookup); }, {});
  }
  // The default view sees every edge and corner of the cube. There, the
  // emitters touch the receiver and the estimate sampled by light area has
  // unbounded variance, so only the image's mean and median are tight. A
  // narrow view (fov 40) sees the back wall alone, its points at least 0.17
  // from an edge, where every pixel is tight.
  const Camera& wide() const { return *scene_.camera; }
  Camera narrow() const { return parse_camera("fov=40", *scene_.camera); }

  Scene scene_;
  EmbreeScene rt_;
};

TEST_F(Furnace, DirectLightAloneGivesLeTimesOnePlusRho) {
  // Direct irradiance inside a uniformly emitting enclosure is pi * Le.
  const double expected = kLe * (1 + kRho);
  RenderParams p;
  p.width = 32, p.height = 24, p.samples = 4, p.light_samples = 16;
  Stats wide = stats(render_with(p, 0, this->wide()));
  EXPECT_NEAR(wide.mean, expected, 0.015 * expected);
  EXPECT_NEAR(wide.median, expected, 0.03 * expected);
  EXPECT_GE(wide.min, kLe);  // Le plus non-negative terms

  p.width = 8, p.height = 6, p.samples = 8, p.light_samples = 256;
  Stats narrow = stats(render_with(p, 0, this->narrow()));
  EXPECT_NEAR(narrow.min, expected, 0.06 * expected);
  EXPECT_NEAR(narrow.max, expected, 0.06 * expected);
  EXPECT_NEAR(narrow.mean, expected, 0.01 * expected);
}

TEST_F(Furnace, ExactIndirectIrradianceGivesLeOverOneMinusRho) {
  const float indirect = kPi * kLe * kRho / (1 - kRho);
  const double expected = kLe / (1 - kRho);
  RenderParams p;
  p.width = 32, p.height = 24, p.samples = 4, p.light_samples = 16;
  Stats wide = stats(render_with(p, indirect, this->wide()));
  EXPECT_NEAR(wide.mean, expected, 0.015 * expected);
  EXPECT_NEAR(wide.median, expected, 0.03 * expected);

  p.width = 8, p.height = 6, p.samples = 8, p.light_samples = 256;
  Stats narrow = stats(render_with(p, indirect, this->narrow()));
  EXPECT_NEAR(narrow.min, expected, 0.05 * expected);
  EXPECT_NEAR(narrow.max, expected, 0.05 * expected);
}

TEST_F(Furnace, FinalGatheringOverTheExactLookupGivesTheSame) {
  const float indirect = kPi * kLe * kRho / (1 - kRho);
  const double expected = kLe / (1 - kRho);
  RenderParams p;
  p.width = 8, p.height = 6, p.samples = 8, p.light_samples = 64, p.final_gather = 256;
  // The gather points y lie anywhere, edges included, each with one shadow
  // ray: a heavier tail than the direct light at x (max +12 % here).
  Stats s = stats(render_with(p, indirect, narrow()));
  EXPECT_NEAR(s.mean, expected, 0.015 * expected);
  EXPECT_NEAR(s.median, expected, 0.02 * expected);
  EXPECT_NEAR(s.min, expected, 0.2 * expected);
  EXPECT_NEAR(s.max, expected, 0.2 * expected);

  // Over a zero lookup it sees one bounce of direct light: Le (1 + rho + rho^2).
  p.final_gather = 64;
  Stats one = stats(render_with(p, 0, narrow()));
  EXPECT_NEAR(one.mean, kLe * (1 + kRho + kRho * kRho), 0.02 * expected);
}

// ---------------------------------------------------------------- cornell

class Cornell : public ::testing::Test {
 protected:
  Cornell() : scene_(load_scene("cornell")), rt_(scene_.mesh) {}
  // Position-dependent, so that a mix-up of pixels or points would show.
  static Rgb lookup(const SurfacePoint& sp) {
    return Rgb(0.01f * std::fabs(sp.position.x), 0.02f * (1 + sp.normal.y), 0.001f * sp.polygon);
  }
  Image render_with(const RenderParams& p, const std::vector<int32_t>& maps = {}) {
    return render(scene_.mesh, rt_, *scene_.camera, p, lookup, maps);
  }
  // The polygon hit by the centre ray of every pixel, -1 for none.
  std::vector<int> centre_polygons(int width, int height) {
    CameraRays rays(*scene_.camera, scene_.mesh.offset, width, height);
    std::vector<int> polygon(size_t(width) * height, -1);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        if (auto hit = rt_.intersect(rays.origin(), rays.direction(x + 0.5, y + 0.5)))
          polygon[size_t(y) * width + x] = int(hit->polygon);
    return polygon;
  }

  Scene scene_;
  EmbreeScene rt_;
};

TEST_F(Cornell, RendersFiniteAndNonNegative) {
  RenderParams p;
  p.width = 40, p.height = 30, p.samples = 2;
  for (int gather : {0, 4}) {
    p.final_gather = gather;
    Image image = render_with(p);
    double sum = 0;
    for (const Rgb& c : image.pixels) {
      ASSERT_TRUE(c.isfinite());
      ASSERT_GE(c.min_component(), 0);
      sum += c.r + c.g + c.b;
    }
    EXPECT_GT(sum / image.pixels.size(), 0.05) << "gather " << gather;
  }
}

TEST_F(Cornell, SameImageWithOneAndTwoThreads) {
  RenderParams p;
  p.width = 24, p.height = 18, p.samples = 2, p.light_samples = 2, p.final_gather = 3, p.seed = 7;
  for (Show show : {Show::shaded, Show::wireframe}) {
    p.show = show;
    Image one, two;
    tbb::task_arena(1).execute([&] { one = render_with(p); });
    tbb::task_arena(2).execute([&] { two = render_with(p); });
    ASSERT_EQ(one.pixels.size(), two.pixels.size());
    for (size_t i = 0; i < one.pixels.size(); ++i)
      ASSERT_EQ(one.pixels[i], two.pixels[i]) << "pixel " << i << " " << show_name(show);
  }
  // And another seed gives another image.
  p.show = Show::shaded;
  Image a = render_with(p);
  p.seed = 8;
  EXPECT_GT(rmse(a, render_with(p)), 0);
}

TEST_F(Cornell, PartitionsColourEveryPolygonFlatlyByItsMap) {
  // Maps: a few shared ids and one polygon without a map.
  std::vector<int32_t> maps(scene_.mesh.polygon_count());
  for (size_t i = 0; i < maps.size(); ++i) maps[i] = int32_t(i % 6);
  maps[2] = -1;  // the back wall: black
  RenderParams p;
  p.width = 48, p.height = 36, p.show = Show::partitions;
  Image image = render_with(p, maps);
  std::vector<int> polygon = centre_polygons(p.width, p.height);

  std::set<int32_t> ids;
  std::set<std::tuple<float, float, float>> colours;
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    int32_t id = polygon[i] < 0 ? -1 : maps[polygon[i]];
    ids.insert(id);
    const Rgb& c = image.pixels[i];
    colours.insert({c.r, c.g, c.b});
    ASSERT_EQ(c, map_colour(id)) << "pixel " << i;
  }
  EXPECT_GE(ids.size(), 5u);
  EXPECT_EQ(colours.size(), ids.size());
  EXPECT_EQ(map_colour(-1), Rgb());
  // Distinct and visible: no two of many ids share a colour, none is black.
  std::set<std::tuple<float, float, float>> many;
  for (int32_t id = 0; id < 1000; ++id) {
    Rgb c = map_colour(id);
    EXPECT_GT(c.max_component(), 0.5f);
    many.insert({c.r, c.g, c.b});
  }
  EXPECT_EQ(many.size(), 1000u);
  EXPECT_THROW(render_with(p, std::vector<int32_t>(3, 0)), std::invalid_argument);
}

TEST_F(Cornell, WireframeDarkensPolygonEdgesOnly) {
  RenderParams p;
  p.width = 64, p.height = 48, p.samples = 16, p.light_samples = 1;
  Image shaded = render_with(p);
  p.show = Show::wireframe;
  Image wire = render_with(p);
  std::vector<int> polygon = centre_polygons(p.width, p.height);
  auto poly = [&](int x, int y) { return polygon[size_t(y) * p.width + x]; };
  auto bright = [](const Rgb& c) { return double(c.r) + c.g + c.b; };

  // Inside a face: the 5 x 5 pixel centres around hit the same polygon, so
  // every edge is more than a pixel from any sample: the very same radiance.
  int inside = 0;
  for (int y = 2; y < p.height - 2; ++y)
    for (int x = 2; x < p.width - 2; ++x) {
      bool same = poly(x, y) >= 0;
      for (int dy = -2; dy <= 2 && same; ++dy)
        for (int dx = -2; dx <= 2 && same; ++dx) same = poly(x + dx, y + dy) == poly(x, y);
      if (!same) continue;
      ++inside;
      ASSERT_EQ(wire.at(x, y), shaded.at(x, y)) << x << "," << y;
    }
  EXPECT_GT(inside, p.width * p.height / 5);

  // Across an edge: two neighbouring centres on different polygons. The edge
  // lies between them, so at least one of the two pixels is darker.
  int pairs = 0, darker = 0;
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x)
      for (auto [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
        int x2 = x + dx, y2 = y + dy;
        if (x2 >= p.width || y2 >= p.height) continue;
        if (poly(x, y) < 0 || poly(x2, y2) < 0 || poly(x, y) == poly(x2, y2)) continue;
        if (bright(shaded.at(x, y)) <= 0 || bright(shaded.at(x2, y2)) <= 0) continue;
        ++pairs;
        bool d1 = bright(wire.at(x, y)) < 0.9 * bright(shaded.at(x, y));
        bool d2 = bright(wire.at(x2, y2)) < 0.9 * bright(shaded.at(x2, y2));
        darker += d1 || d2;
      }
  EXPECT_GT(pairs, 100);
  EXPECT_GE(darker, 0.95 * pairs) << darker << " of " << pairs;
  for (size_t i = 0; i < wire.pixels.size(); ++i)
    ASSERT_LE(bright(wire.pixels[i]), bright(shaded.pixels[i]));
}

// ---------------------------------------------------------------- back faces

// A floor quad under a downward-facing light, its normal up (front) or down.
Mesh lit_floor(bool floor_faces_up, float floor_emission) {
  PolygonSoup soup;
  uint32_t floor = soup.material_id("floor"), light = soup.material_id("light");
  soup.materials[floor].albedo = Rgb(0.5f);
  soup.materials[floor].emission = Rgb(floor_emission);
  soup.materials[light].albedo = Rgb(0);
  soup.materials[light].emission = Rgb(1);
  std::vector<uint32_t> f, l;
  for (auto [x, z] : {std::pair{-1, -1}, {-1, 1}, {1, 1}, {1, -1}})  // clockwise from above
    f.push_back(soup.add_vertex({double(x), 0, double(z)}));
  for (auto [x, z] : {std::pair{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}})
    l.push_back(soup.add_vertex({x, 1, z}));
  if (!floor_faces_up) std::reverse(f.begin(), f.end());
  soup.add_polygon(f, floor, soup.group_id("floor"));
  soup.add_polygon(l, light, soup.group_id("light"));
  return build_mesh(soup);
}

TEST(RenderBackFaces, ShadeWithTheirAlbedoButDoNotEmit) {
  Camera cam = parse_camera("eye=0,0.5,0;look=0,0,0;up=0,0,1;fov=40", Camera());
  RenderParams p;
  p.width = 8, p.height = 6, p.samples = 2, p.light_samples = 8;
  auto constant = [](const SurfacePoint& sp) { return Rgb(0.1f * (1 + sp.normal.y)); };
  Mesh up = lit_floor(true, 0.25f), down = lit_floor(false, 0.25f);
  ASSERT_GT(up.normals[0].y, 0.99);
  ASSERT_LT(down.normals[0].y, -0.99);
  EmbreeScene rt_up(up), rt_down(down);
  Image front = render(up, rt_up, cam, p, constant, {});
  Image back = render(down, rt_down, cam, p, constant, {});
  for (size_t i = 0; i < front.pixels.size(); ++i) {
    // The same samples; the lookup sees the upward normal both times.
    EXPECT_NEAR(front.pixels[i].r, back.pixels[i].r + 0.25f, 1e-4) << i;
    EXPECT_GT(back.pixels[i].r, 0.05f) << i;
  }
}

// ---------------------------------------------------------------- parameters

TEST(RenderParams, BadValuesAreUsageErrorsNamingTheFlag) {
  std::vector<std::pair<std::function<void(RenderParams&)>, std::string>> bad = {
      {[](RenderParams& p) { p.width = 0; }, "width"},
      {[](RenderParams& p) { p.height = -3; }, "height"},
      {[](RenderParams& p) { p.width = 100000; }, "width"},
      {[](RenderParams& p) { p.width = p.height = 16000; }, "width"},
      {[](RenderParams& p) { p.samples = 0; }, "samples"},
      {[](RenderParams& p) { p.light_samples = -1; }, "light_samples"},
      {[](RenderParams& p) { p.final_gather = -1; }, "final_gather"},
      {[](RenderParams& p) { p.exposure = 0; }, "exposure"},
      {[](RenderParams& p) { p.exposure = NAN; }, "exposure"},
  };
  for (auto& [change, flag] : bad) {
    RenderParams p;
    change(p);
    try {
      check_render_params(p);
      ADD_FAILURE() << flag << " accepted";
    } catch (const ParamError& e) {  // the CLI names the flag: --light-samples
      EXPECT_EQ(e.param(), flag) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(flag, 0), 0u) << e.what();
    }
  }
  EXPECT_NO_THROW(check_render_params(RenderParams()));
  EXPECT_EQ(parse_show("wireframe"), Show::wireframe);
  EXPECT_EQ(parse_show(show_name(Show::partitions)), Show::partitions);
  EXPECT_THROW(parse_show("edges"), UsageError);
  RenderParams p;
  p.exposure = 4;
  EXPECT_EQ(image_exposure(p), 4);
  p.show = Show::partitions;
  EXPECT_EQ(image_exposure(p), 1);
}

}  // namespace
}  // namespace pmlab
