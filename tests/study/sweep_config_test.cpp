#include <gtest/gtest.h>

#include <string>

#include "base/error.h"
#include "study/sweep.h"
#include "study/sweep_config.h"
#include "test_util.h"

namespace pmlab {
namespace {

const char* kValid = R"(name = "t"
kind = "index"
repetitions = 2
[fixed]
points = "random:1000"
queries = 10
[build]
index = ["jensen", "brute"]
maps = [1, 2, 5]
[query]
k = [1, 4]
max_dist = ["none", 0.5]
)";

std::string error_of(const std::string& text) {
  try {
    parse_sweep_config(text, "c.toml");
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(SweepConfig, ParsesAValidConfig) {
  SweepConfig c = parse_sweep_config(kValid, "c.toml");
  EXPECT_EQ(c.name, "t");
  EXPECT_EQ(c.kind, "index");
  EXPECT_EQ(c.repetitions, 2);
  ASSERT_EQ(c.fixed.size(), 2u);
  EXPECT_EQ(c.fixed[0].values[0].integer, 1000);  // "random:N" is N
  ASSERT_EQ(c.build.size(), 2u);
  ASSERT_EQ(c.query.size(), 2u);
  EXPECT_TRUE(c.query[1].values[0].none);
  EXPECT_EQ(c.query[1].values[1].text, "0.5");
  EXPECT_NE(c.json.find("\"maps\""), std::string::npos);
}

TEST(SweepConfig, ExpandsBuildPointsOuterLastAxisFastest) {
  SweepConfig c = parse_sweep_config(kValid, "c.toml");
  EXPECT_EQ(grid_size(c), 2u * 3 * 2 * 2);
  std::vector<BuildGroup> g = expand_grid(c, 1);
  ASSERT_EQ(g.size(), 6u);  // one build per (index, maps)
  EXPECT_EQ(g[0].build.str("index"), "jensen");
  EXPECT_EQ(g[1].build.integer("maps"), 2);
  EXPECT_EQ(g[3].build.str("index"), "brute");
  EXPECT_EQ(g[3].build.integer("maps"), 1);
  size_t expected = 0;
  for (const BuildGroup& b : g) {
    ASSERT_EQ(b.points.size(), 4u);
    for (const GridPoint& p : b.points) {
      EXPECT_EQ(p.index, expected++);
      EXPECT_EQ(p.params.str("index"), b.build.str("index"));
      EXPECT_EQ(p.params.integer("points"), 1000);
      EXPECT_EQ(p.params.integer("repetitions"), 2);
      EXPECT_EQ(p.params.integer("threads"), 1);
      EXPECT_EQ(p.params.str("spread"), "all");  // a default
    }
    EXPECT_EQ(b.points[0].params.integer("k"), 1);
    EXPECT_TRUE(b.points[0].params.none("max_dist"));
    EXPECT_EQ(b.points[1].params.number("max_dist"), 0.5);
    EXPECT_EQ(b.points[2].params.integer("k"), 4);
  }
}

// toml++ keeps a table's keys sorted; the grid follows the file instead.
TEST(SweepConfig, AxesVaryInFileOrderNotKeyOrder) {
  SweepConfig c = parse_sweep_config(
      "name = \"o\"\nkind = \"index\"\n[build]\npoints = [100, 200]\nmaps = [1, 2, 4]\n", "o.toml");
  std::vector<BuildGroup> g = expand_grid(c, 1);
  ASSERT_EQ(g.size(), 6u);
  EXPECT_EQ(g[0].build.integer("points"), 100);
  EXPECT_EQ(g[1].build.integer("points"), 100);  // maps, the last in the file, varies fastest
  EXPECT_EQ(g[1].build.integer("maps"), 2);
  EXPECT_EQ(g[3].build.integer("points"), 200);
}

TEST(SweepConfig, ASingleValueIsAnAxisOfOne) {
  SweepConfig c = parse_sweep_config(
      "name=\"a\"\nkind=\"scene\"\n[build]\nmaps=\"single\"\n"
      "[query]\nk=[5,6]\nprecompute=true\n",
      "c.toml");
  EXPECT_EQ(grid_size(c), 2u);
  std::vector<BuildGroup> g = expand_grid(c, 2);
  EXPECT_EQ(g[0].points[1].params.str("maps"), "single");
  EXPECT_TRUE(g[0].points[1].params.boolean("precompute"));
  EXPECT_EQ(g[0].points[1].params.number("alpha"), 30);
  EXPECT_EQ(g[0].points[1].params.get("alpha").text, "30");
}

TEST(SweepConfig, ErrorsNameFileLineAndKey) {
  const std::string head = "name = \"t\"\nkind = \"index\"\n";
  EXPECT_NE(error_of(head + "[build]\nfoo = [1]\n").find("c.toml:4: [build] foo: unknown"),
            std::string::npos);
  EXPECT_NE(error_of(head + "[build]\nfoo = [1]\n").find("maps"), std::string::npos);  // lists
  EXPECT_NE(error_of(head + "[build]\nmaps = []\n").find("c.toml:4: [build] maps: empty array"),
            std::string::npos);
  EXPECT_NE(error_of(head + "[build]\nmaps = [1, \"x\"]\n").find("maps: expected an integer"),
            std::string::npos);
  EXPECT_NE(
      error_of(head + "[query]\nk = [1.5]\n").find("c.toml:4: [query] k: expected an integer"),
      std::string::npos);
  EXPECT_NE(error_of(head + "[fixed]\nindex = 3\n").find("index: expected a string"),
            std::string::npos);
  EXPECT_NE(error_of(head + "[build]\nk = [1]\n").find("k: a query parameter"), std::string::npos);
  EXPECT_NE(error_of(head + "[query]\nindex = [\"brute\"]\n").find("index: a build parameter"),
            std::string::npos);
  EXPECT_NE(error_of(head + "[fixed]\nk = 1\n[query]\nk = [2]\n")
                .find("c.toml:6: [query] k: "
                      "already given in [fixed]"),
            std::string::npos);
  EXPECT_NE(error_of(head + "[fixed]\nk = [1, 2]\n").find("[fixed] takes one value"),
            std::string::npos);
  EXPECT_NE(error_of(head + "[query]\nmax_dist = [true]\n").find("max_dist: expected a number"),
            std::string::npos);
  EXPECT_NE(error_of(head + "colour = 1\n").find("c.toml:3: unknown top-level key 'colour'"),
            std::string::npos);
  EXPECT_NE(error_of(head + "repetitions = 0\n").find("repetitions: must be at least 1"),
            std::string::npos);
  EXPECT_NE(error_of("name = \"t\"\nkind = \"nope\"\n")
                .find("c.toml:2: kind: unknown kind 'nope' "
                      "(known: index, scene, cachesim)"),
            std::string::npos);
  EXPECT_NE(error_of("kind = \"index\"\n").find("missing top-level key 'name'"), std::string::npos);
  EXPECT_NE(error_of("name = \"a/b\"\nkind = \"index\"\n").find("name: letters"),
            std::string::npos);
  EXPECT_NE(error_of("name = \"t\"\nkind = [\n").find("c.toml:"), std::string::npos);  // no parse
  EXPECT_NE(error_of(head + "[build]\nseams = [1]\n").find("unknown parameter of kind 'index'"),
            std::string::npos);  // a scene parameter
}

TEST(SweepConfig, UnreadableFileIsAnInputError) {
  EXPECT_THROW(load_sweep_config(test::temp_dir() + "/absent.toml"), InputError);
  EXPECT_THROW(load_sweep_config(test::temp_dir()), InputError);
  const std::string path = test::write_file("ok.toml", kValid);
  EXPECT_EQ(load_sweep_config(path).name, "t");
}

TEST(SweepConfig, ParamValueText) {
  const ParamDef d{"x", ParamType::number, ParamRole::query, "none"};
  EXPECT_EQ(parse_param_value(d, "0.1").text, "0.1");
  EXPECT_EQ(parse_param_value(d, "1e6").text, "1000000");
  EXPECT_TRUE(parse_param_value(d, "none").none);
  EXPECT_THROW(parse_param_value(d, "\"a\""), UsageError);
}

}  // namespace
}  // namespace pmlab
