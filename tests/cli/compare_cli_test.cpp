// pmlab compare as a user runs it: an estimate and a reference written by
// hand give the figures worked out here (JSON and text), NaN estimates are
// counted and exit 0, rows that do not match and missing columns exit 1
// naming the file and line, usage errors exit 2, and two PFM images compare
// pixel by pixel.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>

#include "base/image.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::expect_failure;
using test::run_pmlab;
using test::RunResult;
using test::write_file;

// Grey values, so the luminance is the value. Regions: interior (r 1 and 2,
// e 1 and 3: differences 0 and 1), crease (r 1, e 2) and boundary (e NaN).
const char* const kReference =
    "x,y,z,nx,ny,nz,face,region,e_r,e_g,e_b,se_r,se_g,se_b\n"
    "0,0,0,0,1,0,0,interior,1,1,1,0,0,0\n"
    "1,0,0,0,1,0,0,interior,2,2,2,0,0,0\n"
    "2,0,0,0,1,0,0,crease,1,1,1,0,0,0\n"
    "3,0,0,0,1,0,0,boundary,4,4,4,0,0,0\n";
// As pmlab irradiance writes it; the second point reformatted.
const char* const kEstimate =
    "x,y,z,nx,ny,nz,face,region,e_r,e_g,e_b,n_found,r2\n"
    "0,0,0,0,1,0,0,interior,1,1,1,50,0.1\n"
    "1.0000000001,0,0,0,1,0,0,interior,3,3,3,50,0.1\n"
    "2,0,0,0,1,0,0,crease,2,2,2,50,0.1\n"
    "3,0,0,0,1,0,0,boundary,nan,nan,nan,50,0.1\n";

RunResult compare(const std::string& e, const std::string& r, bool json = true) {
  std::vector<std::string> args{"compare", "--estimate", e, "--reference", r};
  if (json) args.push_back("--json");
  return run_pmlab(args);
}

TEST(CompareCli, HandWrittenFilesGiveTheFigures) {
  const std::string r = write_file("compare/R.csv", kReference);
  const std::string e = write_file("compare/E.csv", kEstimate);
  RunResult run = compare(e, r);
  ASSERT_EQ(run.exit_code, 0) << run.err;  // NaNs are reported, not an error
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["command"], "compare");
  EXPECT_GE(j["threads"].get<int>(), 1);
  EXPECT_TRUE(j["time_s"]["total"].is_number());
  EXPECT_EQ(j["metric"], "luminance");

  const nlohmann::json& all = j["all"];
  EXPECT_EQ(all["points"], 4);
  EXPECT_EQ(all["nan"], 1);
  EXPECT_EQ(all["scored"], 3);
  // Scored differences 0, 1, 1 over references 1, 2, 1.
  EXPECT_NEAR(all["rmse"].get<double>(), std::sqrt(2.0 / 3), 1e-6);
  EXPECT_NEAR(all["bias"].get<double>(), 2.0 / 3, 1e-6);
  EXPECT_NEAR(all["reference_mean"].get<double>(), 4.0 / 3, 1e-6);
  EXPECT_NEAR(all["rel_rmse"].get<double>(), std::sqrt(2.0 / 3) / (4.0 / 3), 1e-6);
  EXPECT_EQ(all["rmse_reference_limited"], false);
  EXPECT_EQ(all["bias_reference_limited"], false);
  for (const char* key :
       {"points", "nan", "inf", "negative", "scored", "reference_mean", "rmse", "rmse_corrected",
        "rel_rmse", "bias", "rel_bias", "bias_se", "p95_rel", "p95_excluded", "reference_se_rms",
        "rmse_reference_limited", "bias_reference_limited", "p95_reference_limited"})
    EXPECT_TRUE(all.contains(key)) << key;

  const nlohmann::json& regions = j["regions"];
  const nlohmann::ordered_json ordered = nlohmann::ordered_json::parse(run.out);
  std::vector<std::string> names;  // in the order written
  for (const auto& [name, value] : ordered["regions"].items()) names.push_back(name);
  EXPECT_EQ(names, (std::vector<std::string>{"interior", "crease", "boundary"}));
  EXPECT_NEAR(regions["interior"]["rmse"].get<double>(), std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(regions["interior"]["bias"].get<double>(), 0.5, 1e-6);
  EXPECT_NEAR(regions["crease"]["p95_rel"].get<double>(), 1, 1e-6);
  EXPECT_EQ(regions["boundary"]["nan"], 1);
  EXPECT_TRUE(regions["boundary"]["rmse"].is_null());                 // nothing scored: no figure
  EXPECT_NE(run.err.find("interior"), std::string::npos) << run.err;  // the table on stderr

  // Text mode: the table on stdout, no footnote for an exact reference.
  RunResult text = compare(e, r, false);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("rel_rmse"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("crease"), std::string::npos) << text.out;
  EXPECT_EQ(text.out.find("*"), std::string::npos) << text.out;
}

TEST(CompareCli, ReferenceLimitedFiguresAreMarked) {
  // se 1 against differences of 1: the reference's noise is the whole MSE.
  const std::string r = write_file("compare-noisy/R.csv",
                                   "x,y,z,face,e_r,e_g,e_b,se_r,se_g,se_b\n"
                                   "0,0,0,0,1,1,1,1,1,1\n"
                                   "1,0,0,0,2,2,2,1,1,1\n");
  const std::string e = write_file("compare-noisy/E.csv",
                                   "x,y,z,face,e_r,e_g,e_b\n"
                                   "0,0,0,0,2,2,2\n"
                                   "1,0,0,0,3,3,3\n");
  RunResult text = compare(e, r, false);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("rmse*"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("rmse_corrected"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("bias*"), std::string::npos) << text.out;
  RunResult json = compare(e, r);
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["all"]["rmse_reference_limited"], true);
  EXPECT_TRUE(j["regions"].empty());  // no region column

  // The region column of the estimate serves when the reference has none.
  const std::string tagged = write_file("compare-noisy/E2.csv",
                                        "x,y,z,face,region,e_r,e_g,e_b\n"
                                        "0,0,0,0,crease,2,2,2\n"
                                        "1,0,0,0,interior,3,3,3\n");
  RunResult by_e = compare(tagged, r);
  ASSERT_EQ(by_e.exit_code, 0) << by_e.err;
  const nlohmann::json je = nlohmann::json::parse(by_e.out);
  EXPECT_EQ(je["regions"]["crease"]["points"], 1);
  EXPECT_EQ(je["regions"]["interior"]["points"], 1);
}

TEST(CompareCli, MismatchingRowsExitOneNamingTheLine) {
  const std::string r = write_file("compare-bad/R.csv", kReference);
  std::string moved = kEstimate;
  moved.replace(moved.find("2,0,0,0,1,0,0,crease"), 1, "2.5");
  const std::string e = write_file("compare-bad/moved.csv", moved);
  expect_failure(compare(e, r), 1,
                 e + ":4: point differs from " + r +
                     ":4 (2.5,0,0 face 0 normal 0,1,0 vs 2,0,0 face 0 normal 0,1,0)");

  // The other side of the same point is another question.
  std::string flipped = kEstimate;
  flipped.replace(flipped.find("2,0,0,0,1,0,0,crease"), 20, "2,0,0,0,-1,0,0,crease");
  const std::string eb = write_file("compare-bad/flipped.csv", flipped);
  expect_failure(compare(eb, r), 1, eb + ":4: point differs from " + r + ":4");

  std::string face = kEstimate;
  face.replace(face.find("0,1,0,0,crease"), 14, "0,1,0,1,crease");
  const std::string ef = write_file("compare-bad/face.csv", face);
  expect_failure(compare(ef, r), 1, ef + ":4: point differs from " + r + ":4");

  const std::string longer =
      write_file("compare-bad/longer.csv", std::string(kEstimate) + "4,0,0,0,1,0,0,x,1,1,1,1,1\n");
  expect_failure(compare(longer, r), 1, longer + ":6: row 5 has no match: " + r + " has 4 rows");
  const std::string shorter =
      write_file("compare-bad/shorter.csv",
                 std::string(kEstimate).substr(0, std::string(kEstimate).rfind("3,0,0")));
  expect_failure(compare(shorter, r), 1, r + ":5: row 4 has no match: " + shorter + " has 3 rows");
}

TEST(CompareCli, MissingColumnsAndBadValuesNameFileAndColumn) {
  const std::string e = write_file("compare-cols/E.csv", kEstimate);
  const std::string no_se =
      write_file("compare-cols/R.csv", "x,y,z,face,e_r,e_g,e_b,se_r,se_b\n0,0,0,0,1,1,1,0,0\n");
  expect_failure(compare(e, no_se), 1, no_se + ":1: missing column 'se_g'");
  const std::string no_face = write_file("compare-cols/E2.csv", "x,y,z,e_r,e_g,e_b\n0,0,0,1,1,1\n");
  expect_failure(compare(no_face, write_file("compare-cols/R2.csv", kReference)), 1,
                 no_face + ":1: missing column 'face'");
  const std::string nan_ref = write_file("compare-cols/R3.csv",
                                         "x,y,z,face,e_r,e_g,e_b,se_r,se_g,se_b\n"
                                         "0,0,0,0,nan,1,1,0,0,0\n");
  const std::string one =
      write_file("compare-cols/E3.csv", "x,y,z,face,e_r,e_g,e_b\n0,0,0,0,1,1,1\n");
  expect_failure(compare(one, nan_ref), 1, nan_ref + ":2: column 'e_r': NaN");
  const std::string neg_se = write_file("compare-cols/R4.csv",
                                        "x,y,z,face,e_r,e_g,e_b,se_r,se_g,se_b\n"
                                        "0,0,0,0,1,1,1,0,-1,0\n");
  expect_failure(compare(one, neg_se), 1,
                 neg_se + ":2: column 'se_g': a standard error must be >= 0");
  const std::string word =
      write_file("compare-cols/E4.csv", "x,y,z,face,e_r,e_g,e_b\n0,0,0,0,1,one,1\n");
  const std::string good = write_file("compare-cols/R5.csv",
                                      "x,y,z,face,e_r,e_g,e_b,se_r,se_g,se_b\n"
                                      "0,0,0,0,1,1,1,0,0,0\n");
  expect_failure(compare(word, good), 1, word + ":2: column 'e_g': not a number: 'one'");
  expect_failure(compare(one, "compare-cols/absent.csv"), 1, "absent.csv");
}

TEST(CompareCli, UsageErrorsExitTwo) {
  const std::string e = write_file("compare-usage/E.csv", kEstimate);
  expect_failure(run_pmlab({"compare", "--estimate", e}), 2, "--reference is required");
  expect_failure(run_pmlab({"compare", "--estimate", e, "--reference", "R.pfm"}), 2,
                 "--estimate and --reference must both be CSV files or both .pfm images");
}

TEST(CompareCli, PfmImagesComparePixelByPixel) {
  const std::string dir = test::fresh_dir("compare-pfm");
  Image ref(2, 1), est(2, 1), small(1, 1);
  ref.at(0, 0) = Rgb(1), ref.at(1, 0) = Rgb(2);
  est.at(0, 0) = Rgb(1), est.at(1, 0) = Rgb(4);
  write_pfm(dir + "/R.pfm", ref);
  write_pfm(dir + "/E.pfm", est);
  write_pfm(dir + "/S.pfm", small);
  RunResult r = compare(dir + "/E.pfm", dir + "/R.pfm");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["all"]["points"], 2);
  EXPECT_NEAR(j["all"]["rmse"].get<double>(), std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(j["all"]["bias"].get<double>(), 1, 1e-6);
  EXPECT_EQ(j["all"]["reference_se_rms"], 0.0);
  EXPECT_TRUE(j["regions"].empty());
  expect_failure(compare(dir + "/S.pfm", dir + "/R.pfm"), 1, "the images must be the same size");
}

}  // namespace
}  // namespace pmlab
