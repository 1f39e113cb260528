// The sample set CSV of `pmlab samples --out` (accuracy/sample_set.h):
// write_sample_set_csv then read_sample_set_csv gives the same points
// (positions, normals and polygons bit for bit, regions), on scenes with and
// without an offset, and every malformed input is refused naming file and
// line.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "accuracy/sample_set.h"
#include "base/error.h"
#include "scene/scene.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::write_file;

void expect_round_trip(const std::string& spec, double edge_dist) {
  const Scene scene = load_scene(spec);
  SampleSetParams p;
  p.n = 500;
  p.edge_dist = edge_dist;
  p.seed = 11;
  const SampleSet set = make_sample_set(scene.mesh, p);
  const std::string path = test::temp_dir() + "/sample-set-" + std::to_string(set.points.size()) +
                           "-" + std::to_string(std::hash<std::string>()(spec)) + ".csv";
  {
    std::ofstream os(path);
    write_sample_set_csv(os, scene.mesh, set);
  }
  const std::vector<SamplePoint> back = read_sample_set_csv(path, scene.mesh);
  ASSERT_EQ(back.size(), set.points.size()) << spec;
  size_t regions[kRegions] = {};
  for (size_t i = 0; i < back.size(); ++i) {
    const SamplePoint &a = set.points[i], &b = back[i];
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(b.query.position[c], a.query.position[c]) << spec << " point " << i;
      EXPECT_EQ(b.query.normal[c], a.query.normal[c]) << spec << " point " << i;
    }
    EXPECT_EQ(b.query.polygon, a.query.polygon) << spec << " point " << i;
    EXPECT_EQ(b.region, a.region) << spec << " point " << i;
    EXPECT_FALSE(b.near_edge);  // not in the file
    ++regions[size_t(b.region)];
  }
  for (size_t r = 0; r < kRegions; ++r) EXPECT_EQ(regions[r], set.region_points[r]) << spec;
}

TEST(SampleSetFile, RoundTrip) {
  expect_round_trip("cornell", 20);
  expect_round_trip("room", 0.05);
  expect_round_trip("terrain:n=16", 0.05);
}

TEST(SampleSetFile, RoundTripFarFromTheOrigin) {
  // A square far from the origin: the mesh's offset is not 0.
  const std::string obj = write_file("sample-set-far/far.obj",
                                     "v 10000.25 20000 -3000\nv 10001.5 20000 -3000\n"
                                     "v 10001.5 20001.75 -3000\nv 10000.25 20001.75 -3000\n"
                                     "f 1 2 3 4\n");
  const Scene scene = load_scene(obj);
  ASSERT_NE(length(scene.mesh.offset), 0);
  expect_round_trip(obj, 0.1);
}

TEST(SampleSetFile, RegionNames) {
  for (size_t r = 0; r < kRegions; ++r) EXPECT_EQ(parse_region(region_name(Region(r))), Region(r));
  EXPECT_FALSE(parse_region("Interior"));
  EXPECT_FALSE(parse_region(""));
}

TEST(SampleSetFile, MalformedInputNamesFileAndLine) {
  const Scene scene = load_scene("cornell");  // polygons 0..
  const std::string last = std::to_string(scene.mesh.polygon_count() - 1);
  const std::string dir = test::temp_dir() + "/sample-set-bad/";
  const std::string h = "x,y,z,nx,ny,nz,face,region\n";
  const std::string good = "278,0,279,0,1,0,0,interior\n";
  const struct {
    const char* name;
    std::string text, message;
  } cases[] = {
      {"no-region.csv", "x,y,z,nx,ny,nz,face\n", "no-region.csv:1: missing column 'region'"},
      {"no-nz.csv", "x,y,z,nx,ny,face,region\n", "no-nz.csv:1: missing column 'nz'"},
      {"fields.csv", h + good + "278,0,279,0,1,0,0\n", "fields.csv:3: 7 fields, expected 8"},
      {"x.csv", h + "ex,0,279,0,1,0,0,interior\n", "x.csv:2: column 'x': not a number: 'ex'"},
      {"y-inf.csv", h + "278,inf,279,0,1,0,0,interior\n", "y-inf.csv:2: column 'y': infinite"},
      // Found by fuzz/queries_csv_fuzz: a finite double beyond float range
      // was read as an infinite position.
      {"z-range.csv", h + "278,0,5.6e159,0,1,0,0,interior\n",
       "z-range.csv:2: the position (x, y, z) lies beyond +-2.305e+17 of the scene's centre"},
      {"z-embree.csv", h + "278,0,1e18,0,1,0,0,interior\n",
       "z-embree.csv:2: the position (x, y, z) lies beyond +-2.305e+17"},
      {"normal.csv", h + good + "278,0,279,0,0,0,0,interior\n",
       "normal.csv:3: the normal (nx, ny, nz) is zero or not finite"},
      {"normal-range.csv", h + "278,0,279,0,1e39,0,0,interior\n",
       "normal-range.csv:2: the normal (nx, ny, nz) is zero or not finite"},
      {"face.csv", h + "278,0,279,0,1,0,-1,interior\n",
       "face.csv:2: face -1 is not a polygon of the scene (0.." + last + ")"},
      {"face-large.csv", h + "278,0,279,0,1,0,999,interior\n",
       "face-large.csv:2: face 999 is not a polygon of the scene"},
      {"face-word.csv", h + "278,0,279,0,1,0,floor,interior\n",
       "face-word.csv:2: column 'face': not an integer: 'floor'"},
      {"region.csv", h + good + good + "278,0,279,0,1,0,0,edge\n",
       "region.csv:4: column 'region': 'edge' is not a region (interior, crease or boundary)"},
      {"empty.csv", h, "empty.csv: no sample rows"},
  };
  for (const auto& c : cases) {
    const std::string path = write_file(std::string("sample-set-bad/") + c.name, c.text);
    std::string message = "no error";
    try {
      read_sample_set_csv(path, scene.mesh);
    } catch (const InputError& e) {
      message = e.what();
    }
    EXPECT_NE(message.find(dir + c.message), std::string::npos)
        << c.name << ": wanted '" << c.message << "' in: " << message;
  }
}

TEST(SampleSetFile, DegeneratePolygonIsRefused) {
  // A square and a collinear triangle (polygon 1, degenerate).
  const std::string obj = write_file("sample-set-degenerate/d.obj",
                                     "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
                                     "f 1 2 3 4\nf 1 2 5\n");
  const Scene scene = load_scene(obj);
  ASSERT_TRUE(scene.mesh.degenerate.at(1));
  const std::string path = write_file("sample-set-degenerate/S.csv",
                                      "x,y,z,nx,ny,nz,face,region\n"
                                      "0.5,0.5,0,0,0,1,0,interior\n"
                                      "0.5,0,0,0,0,1,1,boundary\n");
  try {
    read_sample_set_csv(path, scene.mesh);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":3: face 1 is a degenerate polygon");
  }
}

}  // namespace
}  // namespace pmlab
