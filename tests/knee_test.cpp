// The knee finder (plots/knee.py) on synthetic curves whose knee is known:
// a cost flat to within noise up to a size, then rising, and a plain power
// law that has no knee. Skipped when Debian's Python lacks numpy or scipy.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "base/rng.h"
#include "test_util.h"

namespace pmlab {
namespace {

const std::string kPython = "/usr/bin/python3";

bool have_scipy() {
  return std::system((kPython + " -c 'import numpy, scipy' >/dev/null 2>&1").c_str()) == 0;
}

// A CSV of (points, cost): 17 sizes from 1e3 to 1e7, 4 a decade, the
// log-log slope `before` up to `knee` and `after` beyond, times a noise
// of `noise` (relative, deterministic).
std::string curve(const std::string& name, double knee, double before, double after, double noise) {
  Rng rng(7, 0);
  std::string csv = "points,cost_s\n";
  for (int i = 0; i <= 16; ++i) {
    const double n = std::pow(10.0, 3 + i / 4.0);
    const double x = std::log10(n), x0 = std::log10(knee);
    const double y = before * (x - 3) + (x > x0 ? (after - before) * (x - x0) : 0);
    const double e = noise * (2 * rng.uniform() - 1);
    char row[64];
    std::snprintf(row, sizeof row, "%.9g,%.9g\n", n, 1e-7 * std::pow(10.0, y) * (1 + e));
    csv += row;
  }
  return test::write_file("knee/" + name + ".csv", csv);
}

// Runs knee.py with arguments (stderr joined to stdout); its exit status.
int run_knee(const std::string& args, std::string& out) {
  const std::string cmd = kPython + " " + PMLAB_SOURCE_DIR + "/plots/knee.py " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (size_t got = fread(buf, 1, sizeof buf, p)) out.append(buf, got);
  return pclose(p);
}

nlohmann::json knee(const std::string& csv) {
  std::string out;
  EXPECT_EQ(run_knee(csv + " --x points --y cost_s", out), 0) << out;
  return nlohmann::json::parse(out);
}

#define PMLAB_REQUIRE_SCIPY() \
  if (!have_scipy()) GTEST_SKIP() << kPython << " cannot import numpy and scipy: skipping"

TEST(Knee, FindsAKnownKneeWithinItsInterval) {
  PMLAB_REQUIRE_SCIPY();
  for (double truth : {2e4, 3e5}) {
    const nlohmann::json k = knee(curve("knee", truth, 0.05, 0.4, 0.03));
    EXPECT_TRUE(k["significant"].get<bool>()) << k;
    const double found = k["knee"], lo = k["lo"], hi = k["hi"];
    EXPECT_LE(lo, found);
    EXPECT_LE(found, hi);
    // Within a quarter decade (the grid's spacing), and the interval is not
    // the whole range.
    EXPECT_NEAR(std::log10(found), std::log10(truth), 0.25) << k;
    EXPECT_LT(std::log10(hi / lo), 1.0) << k;
    EXPECT_NEAR(k["slope_before"].get<double>(), 0.05, 0.05) << k;
    EXPECT_NEAR(k["slope_after"].get<double>(), 0.4, 0.05) << k;
  }
}

TEST(Knee, APowerLawHasNone) {
  PMLAB_REQUIRE_SCIPY();
  const nlohmann::json k = knee(curve("line", 1e5, 0.2, 0.2, 0.03));
  EXPECT_FALSE(k["significant"].get<bool>()) << k;
}

TEST(Knee, NamesAMissingColumn) {
  PMLAB_REQUIRE_SCIPY();
  const std::string csv = curve("columns", 1e5, 0.1, 0.3, 0.0);
  std::string out;
  EXPECT_NE(run_knee(csv + " --x size --y cost_s", out), 0);
  EXPECT_NE(out.find("no column 'size'"), std::string::npos) << out;
}

}  // namespace
}  // namespace pmlab
