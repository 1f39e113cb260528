// photon/estimate_file.h, the estimate CSV of `pmlab irradiance --out`: what
// the writer writes reads back to the same values (every float exactly, NaN
// and infinities included, quoted query fields kept), files written by hand
// with fewer columns are read, and every malformed input is refused naming
// file and line.
#include "photon/estimate_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>

#include "base/error.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::write_file;

// Query columns as a query file may have them: region first (one quoted),
// an extra column, face resolved.
SurfaceQueryFile queries() {
  SurfaceQueryFile q;
  q.columns = {"region", "x", "y", "z", "nx", "ny", "nz", "face", "note"};
  q.rows = {{"interior", "1.5", "0", "-2", "0", "1", "0", "3", "a"},
            {"crease, left", "1e-7", "278.25", "559.2", "0", "0", "-1", "2", ""},
            {"boundary", "-0.1", "6.1035156022626325e-06", "3", "1", "0", "0", "0", " b "}};
  q.face_column = 7;
  return q;
}

bool same_float(float a, float b) {
  return std::memcmp(&a, &b, sizeof a) == 0;  // NaN too, and the sign of 0
}

TEST(EstimateFile, RoundTrip) {
  const SurfaceQueryFile q = queries();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<Estimate> e = {
      {Rgb(0.1f, 1.0f / 3, 3.4028235e38f), 200, 2307.55518f},
      {Rgb(NAN, inf, -inf), 0, inf},
      {Rgb(-0.5f, 1e-45f, -0.0f), 4294967295u, 1.17549435e-38f},
  };
  const std::string path = test::temp_dir() + "/estimate-roundtrip.csv";
  {
    std::ofstream os(path);
    write_estimate_csv(os, q, e);
  }
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "region,x,y,z,nx,ny,nz,face,note,e_r,e_g,e_b,n_found,r2");

  const std::vector<EstimateRow> rows = read_estimate_csv(path);
  ASSERT_EQ(rows.size(), e.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const EstimateRow& r = rows[i];
    EXPECT_EQ(r.point.line, long(i) + 2);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(r.point.position[c], std::stod(q.rows[i][1 + size_t(c)])) << i;
      ASSERT_TRUE(r.point.normal);
      EXPECT_EQ((*r.point.normal)[c], std::stod(q.rows[i][4 + size_t(c)])) << i;
    }
    EXPECT_EQ(r.point.face, std::stol(q.rows[i][7]));
    EXPECT_EQ(r.point.region, q.rows[i][0]);
    EXPECT_TRUE(same_float(r.irradiance.r, e[i].irradiance.r)) << i << " " << r.irradiance.r;
    EXPECT_TRUE(same_float(r.irradiance.g, e[i].irradiance.g)) << i << " " << r.irradiance.g;
    EXPECT_TRUE(same_float(r.irradiance.b, e[i].irradiance.b)) << i << " " << r.irradiance.b;
    EXPECT_EQ(r.n_found, e[i].n_found);
    ASSERT_TRUE(r.r2);
    EXPECT_TRUE(same_float(*r.r2, e[i].r2)) << i;
  }
  EXPECT_EQ(rows[0].point.text, "1.5,0,-2 face 3 normal 0,1,0");
}

TEST(EstimateFile, HandWrittenFilesNeedOnlyPointFaceAndValues) {
  const std::string path = write_file("estimate/short.csv",
                                      "x,y,z,face,e_r,e_g,e_b,nx\n"
                                      "0,1,2,4,1,2,3,1\n");
  const std::vector<EstimateRow> rows = read_estimate_csv(path);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_FALSE(rows[0].point.normal);  // nx alone is not a normal
  EXPECT_FALSE(rows[0].point.region);
  EXPECT_FALSE(rows[0].n_found);
  EXPECT_FALSE(rows[0].r2);
  EXPECT_EQ(rows[0].irradiance.b, 3);
  EXPECT_EQ(rows[0].point.text, "0,1,2 face 4");
  EXPECT_TRUE(
      read_estimate_csv(write_file("estimate/empty.csv", "x,y,z,face,e_r,e_g,e_b\n")).empty());
}

std::string error_of(const std::string& name, const std::string& text) {
  const std::string path = write_file("estimate-bad/" + name, text);
  try {
    read_estimate_csv(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(EstimateFile, MalformedInputNamesFileAndLine) {
  const std::string dir = test::temp_dir() + "/estimate-bad/";
  const std::string h = "x,y,z,nx,ny,nz,face,e_r,e_g,e_b,n_found,r2\n";
  const std::string good = "0,0,0,0,1,0,0,1,1,1,5,0.5\n";
  const struct {
    const char* name;
    std::string text, message;
  } cases[] = {
      {"no-eg.csv", "x,y,z,face,e_r,e_b\n", "no-eg.csv:1: missing column 'e_g'"},
      {"no-face.csv", "x,y,z,e_r,e_g,e_b\n", "no-face.csv:1: missing column 'face'"},
      {"no-x.csv", "y,z,face,e_r,e_g,e_b\n", "no-x.csv:1: missing column 'x'"},
      {"fields.csv", h + good + "0,0,0,0,1,0,0,1,1,1,5\n", "fields.csv:3: 11 fields, expected 12"},
      {"x.csv", h + good + good + "abc,0,0,0,1,0,0,1,1,1,5,0.5\n",
       "x.csv:4: column 'x': not a number: 'abc'"},
      {"x-nan.csv", h + "nan,0,0,0,1,0,0,1,1,1,5,0.5\n", "x-nan.csv:2: column 'x': NaN"},
      {"z-inf.csv", h + "0,0,inf,0,1,0,0,1,1,1,5,0.5\n", "z-inf.csv:2: column 'z': infinite"},
      {"nz.csv", h + "0,0,0,0,1,?,0,1,1,1,5,0.5\n", "nz.csv:2: column 'nz': not a number: '?'"},
      {"face.csv", h + "0,0,0,0,1,0,1.5,1,1,1,5,0.5\n",
       "face.csv:2: column 'face': not an integer: '1.5'"},
      {"e-empty.csv", h + "0,0,0,0,1,0,0,,1,1,5,0.5\n", "e-empty.csv:2: column 'e_r': empty field"},
      {"e-word.csv", h + "0,0,0,0,1,0,0,1,one,1,5,0.5\n",
       "e-word.csv:2: column 'e_g': not a number: 'one'"},
      {"n-negative.csv", h + "0,0,0,0,1,0,0,1,1,1,-3,0.5\n",
       "n-negative.csv:2: column 'n_found': not a photon count: -3"},
      {"n-large.csv", h + "0,0,0,0,1,0,0,1,1,1,4294967296,0.5\n",
       "n-large.csv:2: column 'n_found': not a photon count: 4294967296"},
      {"n-word.csv", h + "0,0,0,0,1,0,0,1,1,1,many,0.5\n",
       "n-word.csv:2: column 'n_found': not an integer: 'many'"},
      {"r2.csv", h + "0,0,0,0,1,0,0,1,1,1,5,far\n", "r2.csv:2: column 'r2': not a number: 'far'"},
      {"quote.csv", h + "\"0,0,0,0,1,0,0,1,1,1,5,0.5\n", "quote.csv:2: "},
  };
  for (const auto& c : cases) {
    const std::string message = error_of(c.name, c.text);
    EXPECT_NE(message.find(dir + c.message), std::string::npos)
        << c.name << ": wanted '" << c.message << "' in: " << message;
  }
  try {
    read_estimate_csv(dir + "absent.csv");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "absent.csv: cannot open file"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pmlab
