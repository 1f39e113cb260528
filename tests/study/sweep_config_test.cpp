#include <gtest/gtest.h>

#include <map>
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

// "random:N" is read as --points random:N is (base/points_csv.h): N in
// 1..1e9, exponent forms too; the old reader took digits only, with no
// bound, and random:0.
TEST(SweepConfig, RandomNIsReadAsThePointsFlagReadsIt) {
  auto with = [](const std::string& value) {
    return "name = \"t\"\nkind = \"index\"\n[fixed]\npoints = \"" + value + "\"\n";
  };
  EXPECT_EQ(parse_sweep_config(with("random:2e5"), "c.toml").fixed[0].values[0].integer, 200000);
  EXPECT_EQ(parse_sweep_config(with("random:1000000000"), "c.toml").fixed[0].values[0].integer,
            1000000000);
  for (const char* bad : {"random:0", "random:1000000001", "random:99999999999999999999"})
    EXPECT_EQ(error_of(with(bad)), std::string("c.toml:4: [fixed] points: '") + bad +
                                       "': random:N[:seed] needs an integer N in 1..1000000000")
        << bad;
  EXPECT_EQ(
      error_of(with("random:10:3")),
      "c.toml:4: [fixed] points: 'random:10:3': a sweep's \"random:N\" takes no seed (the seed "
      "parameter sets it)");
  EXPECT_EQ(error_of(with("random:")),
            "c.toml:4: [fixed] points: '" + std::string("random:") +
                "': random:N[:seed] needs an integer N in 1..1000000000");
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

TEST(SweepConfig, ValuesKeepTheirLine) {
  SweepConfig c = parse_sweep_config(kValid, "c.toml");
  EXPECT_EQ(c.fixed[0].values[0].line, 5);   // points
  EXPECT_EQ(c.query[1].values[1].line, 12);  // max_dist's 0.5
  c = parse_sweep_config("name = \"t\"\nkind = \"index\"\n[query]\nk = [\n  1,\n  2,\n]\n",
                         "c.toml");
  EXPECT_EQ(c.query[0].values[0].line, 5);  // each element its own
  EXPECT_EQ(c.query[0].values[1].line, 6);
  const auto g = expand_grid(c, 1);
  EXPECT_EQ(g[0].points[1].params.get("k").line, 6);
  EXPECT_EQ(g[0].points[1].params.get("points").line, 0);  // a default
}

// The first kinds' defaults, as the string tables before the typed ones had
// them (default_text): a config without a key runs what it ran. (A new kind
// needs no line here: SweepCli.DescribeDefaultsAreWhatAConfigWithoutTheKeyRuns
// covers every registered kind.)
TEST(SweepConfig, DefaultsStayTheSame) {
  const std::map<std::string, std::string> expected = {
      {"index",
       "repetitions=3 points=100000 maps=1 index=jensen threads=7 seed=1 data=random scene=none "
       "payload=none locality=input index_query=none queries=1000 query_data=random spread=all "
       "k=50 max_dist=none radius_cap=max_dist"},
      {"scene",
       "repetitions=3 scene=cornell photons=20000 seed=1 maps=topology alpha=30 seams=false "
       "min_photons=1000 merge_below=2 index=bucketkd threads=7 index_query=none k=200 "
       "max_dist=none area=disc disc=0.1 precompute=false stride=4 normal_cos=0.9 queries=1000 "
       "reference=none brute_check=true"},
      {"cachesim",
       "repetitions=3 kernel=balance points=100000 maps=1 index=jensen seed=1 queries=200 k=500 "
       "llc=1048576 llc_ways=16 line=64 d1=49152 d1_ways=12 threads=7"},
  };
  for (const auto& [kind, params] : expected) {
    const auto g =
        expand_grid(parse_sweep_config("name = \"t\"\nkind = \"" + kind + "\"\n", "c.toml"), 7);
    ASSERT_EQ(g.size(), 1u);
    ASSERT_EQ(g[0].points.size(), 1u);
    EXPECT_EQ(g[0].points[0].params.describe(), params) << kind;
    auto made = make_sweep_kind(kind);
    EXPECT_NO_THROW(made->validate(g[0].points[0].params)) << kind;
  }
}

// The typed tables: the scene kind states its own photons beside the
// library's, and "none" is null for parameters without a default.
TEST(SweepConfig, TablesStateTheLibrarysDefaultWhereTheSweepsDiffers) {
  std::map<std::string, const ParamDef*> scene;
  for (const ParamDef& d : sweep_kind_params("scene")) scene[d.name] = &d;
  ASSERT_TRUE(scene.at("photons")->cli_default);
  EXPECT_EQ(scene.at("photons")->cli_default->text, "100000");
  EXPECT_EQ(scene.at("photons")->default_value.text, "20000");
  EXPECT_FALSE(scene.at("k")->cli_default);
  EXPECT_TRUE(is_none(*scene.at("max_dist"), scene.at("max_dist")->default_value));
  EXPECT_TRUE(is_none(*scene.at("reference"), scene.at("reference")->default_value));
  EXPECT_FALSE(is_none(*scene.at("maps"), scene.at("maps")->default_value));
  EXPECT_EQ(scene.at("disc")->default_value.text, "0.1");  // a float field, as written
  EXPECT_EQ(scene.at("maps")->role, ParamRole::build);
  EXPECT_EQ(scene.at("k")->role, ParamRole::query);
  for (const std::string& kind : sweep_kinds())
    for (const ParamDef& d : sweep_kind_params(kind)) EXPECT_FALSE(d.doc.empty()) << d.name;
}

const char* kQuick = R"(name = "q"
kind = "index"
repetitions = 5
group = "paper"
[fixed]
points = 1000
queries = 10
[build]
index = ["jensen", "brute"]
maps = [1, 10, 100]
[query]
k = [1, 4]
[quick]
repetitions = 2
[quick.build]
maps = [1, 10]
points = [100, 200]
[quick.query]
queries = [5, 6]
)";

// [quick] changes nothing without --quick; with it, a key of [quick.X]
// leaves the other tables and is set in [X], in place or after X's keys.
TEST(SweepConfig, QuickAppliesItsTablesOnlyWithQuick) {
  SweepConfig full = parse_sweep_config(kQuick, "q.toml");
  EXPECT_EQ(full.repetitions, 5);
  EXPECT_EQ(grid_size(full), 2u * 3 * 2);
  ASSERT_EQ(full.fixed.size(), 2u);
  EXPECT_EQ(full.json.find("quick"), std::string::npos);  // the config run, without [quick]
  EXPECT_NE(full.json.find("\"group\""), std::string::npos);

  SweepConfig q = parse_sweep_config(kQuick, "q.toml", true);
  EXPECT_EQ(q.repetitions, 2);
  EXPECT_TRUE(q.fixed.empty());  // points and queries left [fixed]
  ASSERT_EQ(q.build.size(), 3u);
  EXPECT_EQ(q.build[0].name, "index");
  EXPECT_EQ(q.build[1].name, "maps");  // replaced in place
  EXPECT_EQ(q.build[1].values.size(), 2u);
  EXPECT_EQ(q.build[2].name, "points");  // new in [build]: after its keys
  ASSERT_EQ(q.query.size(), 2u);
  EXPECT_EQ(q.query[0].name, "k");
  EXPECT_EQ(q.query[1].name, "queries");
  EXPECT_EQ(grid_size(q), 2u * 2 * 2 * 2 * 2);
  std::vector<BuildGroup> g = expand_grid(q, 1);
  EXPECT_EQ(g[0].build.integer("points"), 100);
  EXPECT_EQ(g[1].build.integer("points"), 200);  // the last axis, fastest
  EXPECT_EQ(g[0].points[1].params.integer("queries"), 6);
  EXPECT_EQ(g[0].points[0].params.integer("repetitions"), 2);
  EXPECT_EQ(q.json.find("quick"), std::string::npos);
  EXPECT_NE(q.json.find("200"), std::string::npos);
  // A config without [quick] is the same either way.
  EXPECT_EQ(grid_size(parse_sweep_config(kValid, "c.toml", true)), 2u * 3 * 2 * 2);
}

TEST(SweepConfig, QuickIsCheckedWithoutQuickToo) {
  const std::string head = "name = \"t\"\nkind = \"index\"\n[build]\nmaps = [1]\n";
  // A stale key fails every run, saying it is [quick]'s.
  const std::string stale = error_of(head + "[quick.build]\npointz = [1]\n");
  EXPECT_NE(stale.find("c.toml:6: [build] pointz: unknown parameter"), std::string::npos) << stale;
  EXPECT_NE(stale.find("with [quick] applied"), std::string::npos) << stale;
  EXPECT_NE(error_of(head + "[quick.build]\nk = [1]\n").find("k: a query parameter"),
            std::string::npos);
  EXPECT_NE(error_of(head + "[quick]\nscale = 2\n").find("c.toml:6: [quick] scale: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of(head + "[quick]\nbuild = 2\n").find("expected a table [quick.build]"),
            std::string::npos);
  EXPECT_NE(error_of("quick = 1\n" + head).find("c.toml:1: quick: expected a table"),
            std::string::npos);
  EXPECT_NE(error_of(head + "[quick.build]\nk = [1]\n[quick.query]\nk = [2]\n")
                .find("c.toml:8: [quick.query] k: already given in [quick.build]"),
            std::string::npos);
  EXPECT_NE(error_of("name = \"t\"\nkind = \"index\"\n[quick.build]\nmaps = [1]\n"
                     "[build]\npoints = [1]\n")
                .find("c.toml:4: [quick.build] maps: [quick] must come after"),
            std::string::npos);
  EXPECT_NE(error_of("group = 1\n" + head).find("c.toml:1: group: expected a string"),
            std::string::npos);
  EXPECT_EQ(error_of("name = \"t\"\nkind = \"index\"\ngroup = \"x\"\n"), "");
}

TEST(SweepConfig, UnreadableFileIsAnInputError) {
  EXPECT_THROW(load_sweep_config(test::temp_dir() + "/absent.toml"), InputError);
  EXPECT_THROW(load_sweep_config(test::temp_dir()), InputError);
  const std::string path = test::write_file("ok.toml", kValid);
  EXPECT_EQ(load_sweep_config(path).name, "t");
}

TEST(SweepConfig, ParamValueText) {
  ParamDef d;
  d.name = "x";
  d.type = ParamType::number;
  d.role = ParamRole::query;
  d.takes_none = true;
  d.default_value = none_value(ParamType::number);
  EXPECT_EQ(parse_param_value(d, "0.1").text, "0.1");
  EXPECT_EQ(parse_param_value(d, "1e6").text, "1000000");
  EXPECT_TRUE(parse_param_value(d, "none").none);
  EXPECT_THROW(parse_param_value(d, "\"a\""), UsageError);
}

}  // namespace
}  // namespace pmlab
