// pmlab render as a user runs it: PNG and PFM files, the partition and
// wireframe views, the JSON of the CLI contract, thread-count independence,
// and every bad input with its exit code, a message naming the flag or file,
// and no image (not even a temporary) left behind.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <tuple>

#include "base/image.h"
#include "photon/render.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace pmlab {
namespace {

using test::expect_failure;
using test::run_pmlab;
using test::RunResult;
using test::stray_files;
using test::write_file;
using Args = std::vector<std::string>;

// A small, fast render of cornell with `flags`, which replace the defaults
// here of the options they name (--photons-in replaces --photons).
RunResult render(const std::string& out, const Args& flags = {}) {
  const std::vector<std::pair<std::string, std::string>> defaults = {{"--scene", "cornell"},
                                                                     {"--photons", "20000"},
                                                                     {"--width", "32"},
                                                                     {"--height", "24"},
                                                                     {"--samples", "1"}};
  Args args{"render", "--out", out};
  auto given = [&](const std::string& flag) {
    return std::find(flags.begin(), flags.end(), flag) != flags.end();
  };
  for (const auto& [flag, value] : defaults)
    if (!given(flag) && !(flag == "--photons" && given("--photons-in"))) {
      args.push_back(flag);
      args.push_back(value);
    }
  args.insert(args.end(), flags.begin(), flags.end());
  return run_pmlab(args);
}

// Width and height from a PNG's IHDR chunk (big-endian at bytes 16 and 20).
std::pair<uint32_t, uint32_t> png_size(const std::string& bytes) {
  auto be32 = [&](size_t at) {
    uint32_t v = 0;
    for (size_t i = 0; i < 4; ++i) v = v << 8 | uint8_t(bytes[at + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

const std::string kPngSignature("\x89PNG\r\n\x1a\n", 8);

void expect_contract(const nlohmann::json& j, bool precompute) {
  EXPECT_EQ(j["command"], "render");
  EXPECT_TRUE(j["threads"].is_number_integer());
  std::vector<std::string> phases{"load", "trace", "partition", "balance", "render", "total"};
  if (precompute) phases.push_back("precompute");
  for (const std::string& phase : phases) EXPECT_TRUE(j["time_s"][phase].is_number()) << phase;
  EXPECT_EQ(j["time_s"].contains("precompute"), precompute);
  for (const char* key : {"maps", "emitted", "stored"})
    EXPECT_TRUE(j[key].is_number_unsigned()) << key;
  EXPECT_GT(j["bytes_per_photon"]["total"].get<double>(), 0);
}

TEST(RenderCli, WritesPngAndPfm) {
  const std::string dir = test::fresh_dir("render-files");
  RunResult r = render(dir + "/cornell.png", {"--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  expect_contract(j, true);
  EXPECT_EQ(j["width"], 32);
  EXPECT_EQ(j["height"], 24);
  EXPECT_EQ(j["show"], "shaded");
  EXPECT_EQ(j["indirect"], "precomputed");
  EXPECT_EQ(j["out"], dir + "/cornell.png");
  EXPECT_EQ(j["maps"], 16);  // cornell at alpha 30: every polygon its own map
  const std::string png = test::read_file(dir + "/cornell.png");
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(0, 8), kPngSignature);
  EXPECT_EQ(png_size(png), std::make_pair(32u, 24u));

  // The same render as a linear PFM; and one with an estimate per lookup.
  RunResult p = render(dir + "/cornell.pfm", {"--json", "--no-precompute"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  nlohmann::json jp = nlohmann::json::parse(p.out);
  expect_contract(jp, false);
  EXPECT_EQ(jp["indirect"], "estimate");
  Image image = read_pfm(dir + "/cornell.pfm");
  ASSERT_EQ(image.width, 32);
  ASSERT_EQ(image.height, 24);
  size_t lit = 0;
  for (const Rgb& c : image.pixels) {
    EXPECT_TRUE(std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b));
    EXPECT_GE(std::min({c.r, c.g, c.b}), 0);
    lit += c.r + c.g + c.b > 0;
  }
  EXPECT_GT(lit, image.pixels.size() / 2);  // the box fills most of the default view
  EXPECT_EQ(stray_files(dir), "cornell.pfm cornell.png ");
  // Upper-case extensions are images too.
  ASSERT_EQ(render(dir + "/upper.PNG").exit_code, 0);
  EXPECT_EQ(test::read_file(dir + "/upper.PNG").substr(0, 8), kPngSignature);
}

TEST(RenderCli, ShowPartitionsAndWireframe) {
  const std::string dir = test::fresh_dir("render-show");
  RunResult r = render(dir + "/parts.pfm", {"--show", "partitions", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  expect_contract(j, false);  // flat colours need no irradiance
  EXPECT_EQ(j["show"], "partitions");
  EXPECT_EQ(j["indirect"], "none");
  // Every pixel is black (a miss) or exactly the colour of one map.
  const int maps = j["maps"].get<int>();
  Image parts = read_pfm(dir + "/parts.pfm");
  ASSERT_EQ(parts.pixels.size(), 32u * 24u);
  std::set<int> seen;
  for (const Rgb& c : parts.pixels) {
    if (c.r == 0 && c.g == 0 && c.b == 0) continue;
    int id = -1;
    for (int m = 0; m < maps && id < 0; ++m)
      if (map_colour(m) == c) id = m;
    EXPECT_GE(id, 0) << "a colour of no map: " << c.r << " " << c.g << " " << c.b;
    seen.insert(id);
  }
  EXPECT_GE(seen.size(), 6u);  // floor, ceiling, three walls, the blocks...
  ASSERT_EQ(render(dir + "/parts.png", {"--show", "partitions"}).exit_code, 0);
  EXPECT_EQ(test::read_file(dir + "/parts.png").substr(0, 8), kPngSignature);

  // Wireframe: the shaded image with the samples near an edge black, so no
  // pixel is brighter and the edges are darker.
  ASSERT_EQ(render(dir + "/shaded.pfm", {"--samples", "4"}).exit_code, 0);
  RunResult w = render(dir + "/wire.pfm", {"--samples", "4", "--show", "wireframe", "--json"});
  ASSERT_EQ(w.exit_code, 0) << w.err;
  EXPECT_EQ(nlohmann::json::parse(w.out)["show"], "wireframe");
  Image shaded = read_pfm(dir + "/shaded.pfm"), wire = read_pfm(dir + "/wire.pfm");
  ASSERT_EQ(wire.pixels.size(), shaded.pixels.size());
  size_t darker = 0;
  for (size_t i = 0; i < wire.pixels.size(); ++i) {
    const Rgb &a = shaded.pixels[i], &b = wire.pixels[i];
    EXPECT_LE(b.r, a.r * (1 + 1e-6f)) << i;
    EXPECT_LE(b.g, a.g * (1 + 1e-6f)) << i;
    darker += b.r + b.g + b.b < 0.99f * (a.r + a.g + a.b);
  }
  EXPECT_GT(darker, 20u);
  EXPECT_LT(darker, wire.pixels.size() / 2);
}

TEST(RenderCli, SameImageWithOneAndTwoThreadsAndCameraOverride) {
  const std::string dir = test::fresh_dir("render-threads");
  for (int t = 1; t <= 2; ++t)
    ASSERT_EQ(render(dir + "/t" + std::to_string(t) + ".pfm",
                     {"--threads", std::to_string(t), "--light-samples", "2"})
                  .exit_code,
              0);
  const std::string one = test::read_file(dir + "/t1.pfm");
  EXPECT_FALSE(one.empty());
  EXPECT_EQ(one, test::read_file(dir + "/t2.pfm"));
  // --camera replaces the parts it names: a narrower view of the same scene.
  ASSERT_EQ(render(dir + "/narrow.pfm", {"--light-samples", "2", "--camera", "fov=10"}).exit_code,
            0);
  EXPECT_NE(test::read_file(dir + "/narrow.pfm"), one);
}

TEST(RenderCli, UsageErrorsExitTwo) {
  const std::string dir = test::fresh_dir("render-usage");
  const std::string png = dir + "/image.png";
  expect_failure(render(png, {"--width", "0"}), 2, "--width 0: must be in [1, 16384]");
  expect_failure(render(png, {"--height", "-1"}), 2, "--height -1: must not be negative");
  expect_failure(render(png, {"--samples", "0"}), 2, "--samples");
  expect_failure(render(png, {"--light-samples", "-1"}), 2, "--light-samples");
  expect_failure(render(png, {"--exposure", "nan"}), 2, "--exposure");
  expect_failure(render(png, {"--show", "edges"}), 2,
                 "--show 'edges': expected shaded, partitions or wireframe");
  expect_failure(render(dir + "/image.jpg"), 2, "--out: '" + dir + "/image.jpg' must end in .png");
  expect_failure(render(dir + "/image"), 2, "must end in .png or .pfm");
  expect_failure(render(png, {"--camera", "garbage"}), 2,
                 "--camera 'garbage': 'garbage': expected key=value");
  expect_failure(render(png, {"--camera", "eye=1,2"}), 2, "expected three numbers");
  expect_failure(render(png, {"--camera", "fov=180"}), 2, "fov must be in (0, 180)");
  expect_failure(render(png, {"--camera", "zoom=2"}), 2, "--camera");
  expect_failure(render(png, {"--maps", "many"}), 2, "--maps: unknown mode 'many'");
  expect_failure(render(png, {"--index", "octree"}), 2, "unknown back end 'octree'");
  expect_failure(render(png, {"--k", "0"}), 2, "--k must be at least 1");
  expect_failure(render(png, {"--max-dist", "-1"}), 2, "--max-dist must be a positive distance");
  expect_failure(render(png, {"--alpha", "nan"}), 2, "--alpha must be an angle in [0, 180]");
  expect_failure(render(png, {"--stride", "0"}), 2, "--stride must be at least 1");
  expect_failure(render(png, {"--photons", "0"}), 2, "--photons must be at least 1");
  expect_failure(run_pmlab({"render", "--scene", "cornell"}), 2, "--out is required");
  // Usage errors come before an unwritable --out or a scene's input errors.
  expect_failure(render(dir + "/no/such/dir/image.png", {"--camera", "fov=0"}), 2, "fov");
  const std::string dark =
      write_file("render-usage-scene/dark.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  expect_failure(render(png, {"--scene", dark, "--k", "0"}), 2, "--k must be at least 1");
  EXPECT_EQ(stray_files(dir), "");
}

TEST(RenderCli, InputErrorsExitOneAndLeaveNoFile) {
  const std::string dir = test::fresh_dir("render-input");
  const std::string png = dir + "/image.png";
  const std::string dark =
      write_file("render-input-scene/dark.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  expect_failure(render(png, {"--scene", dark}), 1, dark + ": no emitting polygon");
  expect_failure(render(png, {"--albedo-scale", "3"}), 1, "above 1");
  expect_failure(
      render(png, {"--photons", "1e15"}), 1,
      // The record, the map's payload and index, and a quarter of a precomputed photon.
      "--photons 1000000000000000 needs about 111 PB (40 B per photon + 71 B for the command)");
  expect_failure(render(dir + "/no/such/dir/image.png"), 1,
                 dir + "/no/such/dir/image.png: cannot write");
  const std::string pdir = test::fresh_dir("render-input-photons");
  const std::string photons = pdir + "/f.pmph";
  ASSERT_EQ(
      run_pmlab({"trace", "--scene", "furnace", "--photons", "5000", "--out", photons}).exit_code,
      0);
  expect_failure(render(png, {"--photons-in", photons}), 1,
                 photons + ": photon file of another scene");
  EXPECT_EQ(stray_files(dir), "");
  // An existing image is left as it was.
  std::ofstream(png) << "old";
  expect_failure(render(png, {"--scene", dark}), 1, "no emitting polygon");
  EXPECT_EQ(test::read_file(png), "old");
  EXPECT_EQ(stray_files(dir), "image.png ");
  // The photons of the file do render the furnace.
  RunResult ok = run_pmlab({"render", "--scene", "furnace", "--photons-in", photons, "--width",
                            "32", "--height", "24", "--out", dir + "/furnace.pfm"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

}  // namespace
}  // namespace pmlab
