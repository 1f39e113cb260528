// The lazy grid (sweep_config.h): counted with overflow checks, enumerated
// in the same order and with the same points as the expanded grid, and
// refused above kMaxGridPoints without force.
#include <gtest/gtest.h>

#include <string>

#include "base/error.h"
#include "study/sweep.h"
#include "study/sweep_config.h"

namespace pmlab {
namespace {

const char* kConfig = R"(name = "t"
kind = "index"
repetitions = 2
[fixed]
points = 1000
[build]
index = ["jensen", "brute"]
threads = [0, 1]
maps = [1, 2, 5]
[query]
k = [1, 4]
max_dist = ["none", 0.5]
spread = ["all", "one"]
)";

std::string array(size_t n) {
  std::string s = "[";
  for (size_t i = 0; i < n; ++i) s += (i ? ", " : "") + std::to_string(i + 1);
  return s + "]";
}

std::string strings(size_t n) {
  std::string s = "[";
  for (size_t i = 0; i < n; ++i) s += (i ? ", \"v" : "\"v") + std::to_string(i) + "\"";
  return s + "]";
}

TEST(SweepGrid, EnumeratesTheExpandedGridLazily) {
  const SweepConfig c = parse_sweep_config(kConfig, "c.toml");
  const std::vector<BuildGroup> groups = expand_grid(c, 3);
  const Grid grid(c, 3);
  ASSERT_EQ(grid.builds(), groups.size());
  ASSERT_EQ(grid.per_build(), 8u);
  EXPECT_EQ(grid.size(), 2u * 2 * 3 * 8);
  size_t index = 0;
  for (uint64_t b = 0; b < grid.builds(); ++b) {
    EXPECT_EQ(grid.point(b, 0).params.describe(), groups[b].build.describe());
    grid.for_each_in_build(b, [&](const GridPoint& p) {
      EXPECT_EQ(p.index, index);
      EXPECT_EQ(p.params.describe(), groups[b].points[p.index - b * 8].params.describe());
      ++index;
    });
  }
  EXPECT_EQ(index, grid.size());
  EXPECT_NE(grid.point(0, 0).params.integer("threads"), 0);  // 0: the core count
}

// Every parameter of kind index an axis: 32^12 * 16 = 2^64 points, one too
// many for 64 bits; with 15 values on the last axis, 15 * 2^60 fit.
std::string every_axis(size_t last) {
  std::string text = "name = \"o\"\nkind = \"index\"\n[build]\n";
  for (const char* key : {"repetitions", "points", "maps", "threads", "seed"})
    text += std::string(key) + " = " + array(32) + "\n";
  for (const char* key : {"index", "payload", "locality"})
    text += std::string(key) + " = " + strings(32) + "\n";
  text += "[query]\nindex_query = " + strings(32) + "\nspread = " + strings(32) + "\n";
  text += "queries = " + array(32) + "\nk = " + array(32) + "\nmax_dist = " + array(last) + "\n";
  return text;
}

TEST(SweepGrid, CountsWithOverflowChecks) {
  const SweepConfig c = parse_sweep_config(every_axis(16), "o.toml");
  EXPECT_FALSE(grid_count(c));
  try {
    grid_size(c);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("o.toml: the grid has more than 2^64 - 1 points", 0), 0u);
  }
  EXPECT_THROW(Grid(c, 1), UsageError);
  EXPECT_EQ(grid_count(parse_sweep_config(every_axis(15), "o.toml")), uint64_t(15) << 60);
}

TEST(SweepGrid, LimitsTheGridWithoutForce) {
  const SweepConfig c =
      parse_sweep_config("name = \"l\"\nkind = \"index\"\n[build]\nmaps = " + array(1000) +
                             "\n[query]\nk = " + array(1001) + "\n",
                         "l.toml");
  const Grid grid(c, 1);
  EXPECT_EQ(grid.size(), 1001000u);
  try {
    check_grid_limit(c, grid, false);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()),
              "l.toml: the grid has 1001000 points, more than 1000000: --force runs (or lists) it "
              "anyway");
  }
  check_grid_limit(c, grid, true);
  const SweepConfig m =
      parse_sweep_config("name = \"l\"\nkind = \"index\"\n[build]\nmaps = " + array(1000) +
                             "\n[query]\nk = " + array(1000) + "\n",
                         "l.toml");
  check_grid_limit(m, Grid(m, 1), false);  // 10^6 exactly
}

TEST(SweepGrid, AValueTwiceInAnAxisIsRefused) {
  try {
    parse_sweep_config(
        "name = \"d\"\nkind = \"index\"\n[query]\nmax_dist = [0.5, \"none\", 0.50]\n", "d.toml");
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("d.toml:4: [query] max_dist: 0.5 is given twice", 0), 0u)
        << e.what();
  }
}

// Every point of a big grid is checked quickly: the checks that cost run
// once per distinct value.
TEST(SweepGrid, ValidatesEveryPointOfABigGrid) {
  const SweepConfig c = parse_sweep_config(
      "name = \"v\"\nkind = \"index\"\n[build]\nindex = [\"jensen\", \"nanoflann:leaf=8\"]\n"
      "maps = " +
          array(100) + "\n[query]\nindex_query = [\"none\"]\nk = " + array(1000) + "\n",
      "v.toml");
  std::unique_ptr<SweepKind> kind = make_sweep_kind("index");
  size_t n = 0;
  validate_grid(c, *kind, Grid(c, 1), [&](const GridPoint&) { ++n; });
  EXPECT_EQ(n, 200000u);
  const SweepConfig bad = parse_sweep_config(
      "name = \"v\"\nkind = \"index\"\n[build]\nmaps = [1, 2]\n[query]\nk = [1, 2]\n"
      "max_dist = [1, -1]\n",
      "v.toml");
  EXPECT_THROW(validate_grid(bad, *kind, Grid(bad, 1)), UsageError);
}

}  // namespace
}  // namespace pmlab
