// accuracy/comparison.h: an estimate CSV and a reference CSV as their
// writers write them, for the same query file, pair row by row with every
// value as written; regions come from the reference, else the estimate; rows
// that do not match are refused naming both files' lines.
#include "accuracy/comparison.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>

#include "accuracy/reference_file.h"
#include "base/error.h"
#include "base/image.h"
#include "photon/estimate_file.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::write_file;

SurfaceQueryFile queries() {
  SurfaceQueryFile q;
  q.columns = {"x", "y", "z", "nx", "ny", "nz", "face", "region"};
  q.rows = {{"0", "0", "0", "0", "1", "0", "0", "interior"},
            {"1e3", "2.5", "-3", "0", "0", "-1", "4", "crease"}};
  return q;
}

std::string written(const std::string& name, const std::function<void(std::ostream&)>& write) {
  const std::string path = test::temp_dir() + "/comparison-" + name;
  std::ofstream os(path);
  write(os);
  return path;
}

TEST(Comparison, WrittenFilesPairRowByRow) {
  const SurfaceQueryFile q = queries();
  const std::vector<Estimate> e = {{Rgb(1, 2, NAN), 50, 0.1f}, {Rgb(0.25f, -1, 7), 3, 2}};
  const std::vector<Rgb> value = {Rgb(1.5f, 2, 3), Rgb(0, 0.5f, 1e-20f)};
  const std::vector<Rgb> se = {Rgb(0.1f, 0, 0), Rgb(0, 0, 1e-21f)};
  const std::string ep = written("E.csv", [&](std::ostream& os) { write_estimate_csv(os, q, e); });
  const std::string rp =
      written("R.csv", [&](std::ostream& os) { write_reference_csv(os, q, value, se, "id"); });
  const std::vector<ErrorPoint> points = compare_csv_files(ep, rp);
  ASSERT_EQ(points.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(points[i].estimate.r, e[i].irradiance.r) << i;
    EXPECT_EQ(points[i].estimate.g, e[i].irradiance.g) << i;
    EXPECT_EQ(points[i].reference.b, value[i].b) << i;
    EXPECT_EQ(points[i].reference_se.b, se[i].b) << i;
    EXPECT_EQ(points[i].region, q.rows[i][7]) << i;
  }
  EXPECT_TRUE(std::isnan(points[0].estimate.b));
}

TEST(Comparison, RegionFromTheReferenceElseTheEstimate) {
  const std::string e =
      write_file("comparison/E.csv", "x,y,z,face,region,e_r,e_g,e_b\n0,0,0,0,from_e,1,1,1\n");
  const std::string r = write_file("comparison/R.csv",
                                   "x,y,z,face,region,e_r,e_g,e_b,se_r,se_g,se_b\n"
                                   "0,0,0,0,from_r,1,1,1,0,0,0\n");
  const std::string r0 = write_file("comparison/R0.csv",
                                    "x,y,z,face,e_r,e_g,e_b,se_r,se_g,se_b\n0,0,0,0,1,1,1,0,0,0\n");
  const std::string e0 = write_file("comparison/E0.csv", "x,y,z,face,e_r,e_g,e_b\n0,0,0,0,1,1,1\n");
  EXPECT_EQ(compare_csv_files(e, r)[0].region, "from_r");
  EXPECT_EQ(compare_csv_files(e, r0)[0].region, "from_e");
  EXPECT_EQ(compare_csv_files(e0, r0)[0].region, "");
  // A reformatted number is the same point: within 1e-6 of the coordinates' scale.
  const std::string r1 = write_file("comparison/R1.csv",
                                    "x,y,z,face,e_r,e_g,e_b,se_r,se_g,se_b\n1,0,0,0,1,1,1,0,0,0\n");
  const std::string e1 =
      write_file("comparison/E1.csv", "x,y,z,face,e_r,e_g,e_b\n1.0000000001,0,0,0,1,1,1\n");
  EXPECT_EQ(compare_csv_files(e1, r1).size(), 1u);
}

std::string error_of(const std::string& e, const std::string& r) {
  try {
    compare_csv_files(e, r);
  } catch (const InputError& x) {
    return x.what();
  }
  return "no error";
}

TEST(Comparison, RowsThatDoNotMatchNameBothLines) {
  const std::string h = "x,y,z,nx,ny,nz,face,e_r,e_g,e_b,se_r,se_g,se_b\n";
  const std::string r = write_file("comparison-bad/R.csv", h + "0,0,0,0,1,0,0,1,1,1,0,0,0\n"
                                                               "1,0,0,0,1,0,0,1,1,1,0,0,0\n");
  const std::string eh = "x,y,z,nx,ny,nz,face,e_r,e_g,e_b\n";
  const std::string moved =
      write_file("comparison-bad/moved.csv", eh + "0,0,0,0,1,0,0,1,1,1\n1.01,0,0,0,1,0,0,1,1,1\n");
  EXPECT_EQ(error_of(moved, r), moved + ":3: point differs from " + r +
                                    ":3 (1.01,0,0 face 0 normal 0,1,0 vs 1,0,0 face 0 normal "
                                    "0,1,0)");
  const std::string back =
      write_file("comparison-bad/back.csv", eh + "0,0,0,0,-1,0,0,1,1,1\n1,0,0,0,1,0,0,1,1,1\n");
  EXPECT_EQ(error_of(back, r).find(back + ":2: point differs from " + r + ":2"), 0u);
  const std::string face =
      write_file("comparison-bad/face.csv", eh + "0,0,0,0,1,0,1,1,1,1\n1,0,0,0,1,0,0,1,1,1\n");
  EXPECT_EQ(error_of(face, r).find(face + ":2: point differs from " + r + ":2"), 0u);
  const std::string one = write_file("comparison-bad/one.csv", eh + "0,0,0,0,1,0,0,1,1,1\n");
  EXPECT_EQ(error_of(one, r),
            r + ":3: row 2 has no match: " + one + " has 1 rows (rows are matched by position)");
  const std::string three = write_file("comparison-bad/three.csv", eh + "0,0,0,0,1,0,0,1,1,1\n"
                                                                        "1,0,0,0,1,0,0,1,1,1\n"
                                                                        "\n"
                                                                        "2,0,0,0,1,0,0,1,1,1\n");
  EXPECT_EQ(error_of(three, r),
            three + ":5: row 3 has no match: " + r + " has 2 rows (rows are matched by position)");
  const std::string none = write_file("comparison-bad/none.csv", eh);
  const std::string rnone = write_file("comparison-bad/rnone.csv", h);
  EXPECT_EQ(error_of(none, rnone), none + " and " + rnone + ": no rows to compare");
  // Either reader's refusals, by file and line.
  const std::string word =
      write_file("comparison-bad/word.csv", eh + "0,0,0,0,1,0,0,1,1,1\n1,0,0,0,1,0,0,1,x,1\n");
  EXPECT_EQ(error_of(word, r).find(word + ":3: column 'e_g': not a number: 'x'"), 0u);
}

TEST(Comparison, ImagesOfAnotherSizeOrNotFinite) {
  const std::string dir = test::fresh_dir("comparison-pfm");
  Image a(2, 1), b(1, 2), c(2, 1);
  a.at(0, 0) = Rgb(1), a.at(1, 0) = Rgb(2);
  c.at(1, 0) = Rgb(INFINITY);
  write_pfm(dir + "/A.pfm", a);
  write_pfm(dir + "/B.pfm", b);
  write_pfm(dir + "/C.pfm", c);
  const std::vector<ErrorPoint> p = compare_pfm_images(dir + "/C.pfm", dir + "/A.pfm");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[1].reference.g, 2);
  EXPECT_EQ(p[1].reference_se.g, 0);
  EXPECT_TRUE(std::isinf(p[1].estimate.g));  // an estimate may be anything
  try {
    compare_pfm_images(dir + "/A.pfm", dir + "/C.pfm");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir + "/C.pfm: pixel (1, 0) is not finite");
  }
  try {
    compare_pfm_images(dir + "/A.pfm", dir + "/B.pfm");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the images must be the same size"), std::string::npos);
  }
}

}  // namespace
}  // namespace pmlab
