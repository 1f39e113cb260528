// The plugin back end (indexes/plugin.cpp) through the registry: the example
// plugin's parameters, spec and answers, the library kept loaded while its
// indexes live, and each failure mode an exception of the right kind naming
// the plugin (the plugins broken on purpose: tests/indexes/broken_plugin.cpp).
// The conformance suite (index_test.cpp) checks the example's answers.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <string>
#include <thread>

#include "base/error.h"
#include "index_checks.h"
#include "indexes/plugin_abi.h"
#include "indexes/registry.h"

namespace pmlab {
namespace {

using test::uniform_points;

const std::string kExample = PMLAB_PLUGIN_EXAMPLE;
const std::string kSpec = "plugin:path=" + kExample;

std::string broken(const std::string& mode) {
  return std::string(PMLAB_TEST_PLUGIN_DIR) + "/pmlab-plugin-broken-" + mode + ".so";
}

// The message of what make_index throws, checked to be an E.
template <class E>
std::string thrown(const std::string& spec) {
  try {
    make_index(spec);
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << spec << ": wrong exception type: " << e.what();
    return "";
  }
  ADD_FAILURE() << spec << ": nothing thrown";
  return "";
}

#define EXPECT_HAS(text, part)                               \
  EXPECT_NE(std::string(text).find(part), std::string::npos) \
      << "no '" << (part) << "' in: " << (text)

TEST(Plugin, SpecNamesEveryParameterAndRoundTrips) {
  std::unique_ptr<PointIndex> index = make_index(kSpec);
  EXPECT_EQ(index->name(), "plugin");
  EXPECT_EQ(index->spec(), kSpec + ",axis=auto,partial=1");
  EXPECT_EQ(index->library(), "pmlab");
  EXPECT_TRUE(index->exact());
  EXPECT_FALSE(index->counts_nodes());
  // As given (the text, not a reformatted number), and the query parameters set later.
  index = make_index(kSpec + ",partial=0,axis=z");
  EXPECT_EQ(index->spec(), kSpec + ",axis=z,partial=0");
  set_query_params(*index, "plugin:partial=1");
  EXPECT_EQ(index->spec(), kSpec + ",axis=z,partial=1");
  set_query_params(*index, kSpec + ",partial=0");  // the same path may be repeated
  EXPECT_EQ(make_index(index->spec())->spec(), index->spec());
  EXPECT_HAS(
      [&] {
        try {
          set_query_params(*index, "plugin:path=/elsewhere.so,partial=0");
        } catch (const UsageError& e) {
          return std::string(e.what());
        }
        return std::string("nothing thrown");
      }(),
      "query parameters for plugin /elsewhere.so, not this index's");
  EXPECT_THROW(set_query_params(*index, "plugin:axis=x"), UsageError);  // a build parameter
}

TEST(Plugin, DescribesItsParametersFromThePlugin) {
  const BackendDescription d = describe_backend(kSpec);
  EXPECT_EQ(d.name, "plugin");
  EXPECT_TRUE(d.exact);
  ASSERT_EQ(d.build.size(), 2u);
  EXPECT_EQ(d.build[0].key, "path");
  EXPECT_EQ(d.build[1].key, "axis");
  EXPECT_EQ(d.build[1].type, "string");
  EXPECT_EQ(d.build[1].fallback, "auto");
  EXPECT_FALSE(d.build[1].doc.empty());
  ASSERT_EQ(d.query.size(), 1u);
  EXPECT_EQ(d.query[0].key, "partial");
  EXPECT_EQ(d.query[0].type, "unsigned");
  EXPECT_EQ(d.query[0].fallback, "1");
  // The registry's own listing of back ends made by name leaves it out.
  EXPECT_EQ(index_libraries().find("plugin"), std::string::npos);
}

TEST(Plugin, RefusesBadParametersListingTheKnownOnes) {
  std::string m = thrown<UsageError>(kSpec + ",bogus=1");
  EXPECT_HAS(m, "unknown parameter 'bogus'");
  EXPECT_HAS(m, "known: path, axis, partial");
  EXPECT_HAS(thrown<UsageError>(kSpec + ",partial=x"), "partial = 'x'");        // the host's reader
  EXPECT_HAS(thrown<UsageError>(kSpec + ",partial=2"), "partial = 2: 0 or 1");  // the plugin's
  EXPECT_HAS(thrown<UsageError>(kSpec + ",axis=w"), "axis = 'w'");
  EXPECT_HAS(thrown<UsageError>("plugin"), "path is required");
  EXPECT_HAS(thrown<UsageError>("plugin:path=pmlab-plugin-example.so"), "is not absolute");
}

TEST(Plugin, EachFailureModeIsAnErrorNamingThePlugin) {
  std::string m = thrown<InputError>("plugin:path=/nonexistent/x.so");
  EXPECT_HAS(m, "cannot load it");
  EXPECT_HAS(m, "No such file");
  m = thrown<InputError>("plugin:path=" + std::string(PMLAB_SOURCE_DIR) + "/README.md");
  EXPECT_HAS(m, "cannot load it");  // not a shared library: dlerror's text
  m = thrown<InputError>("plugin:path=" + broken("no_destroy"));
  EXPECT_HAS(m, "no function pmlab_index_destroy");
  m = thrown<InputError>("plugin:path=" + broken("abi"));
  EXPECT_HAS(m, "ABI version " + std::to_string(PMLAB_INDEX_ABI_VERSION + 41));
  EXPECT_HAS(m, "this pmlab's is " + std::to_string(PMLAB_INDEX_ABI_VERSION));
  m = thrown<InputError>("plugin:path=" + broken("factory_throws"));
  EXPECT_HAS(m, "the factory is broken on purpose");
  EXPECT_HAS(m, broken("factory_throws"));
  EXPECT_HAS(thrown<InputError>("plugin:path=" + broken("factory_null")), "made no index");
  // A plugin's own parameters are refused like any back end's.
  EXPECT_HAS(thrown<UsageError>("plugin:path=" + broken("search_throws") + ",lvl=1"),
             "(known: path, level)");

  std::unique_ptr<PointIndex> index = make_index("plugin:path=" + broken("search_throws"));
  const std::vector<Vec3f> p = uniform_points(10, 1);
  index->build(p.data(), p.size());
  std::vector<Neighbor> out;
  QueryStats stats;
  try {
    index->knn(p[0], 3, INFINITY, out, stats);
    ADD_FAILURE() << "knn did not throw";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "index plugin broken (" + broken("search_throws") + "): knn failed");
    EXPECT_HAS(e.what(), "knn is broken on purpose");
  }
  try {
    index->radius(p[0], 1, out, stats);
    ADD_FAILURE() << "radius did not throw";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "radius threw an exception that is not a std::exception");
  }
}

// Loaded while an index from it lives, unloaded with the last one.
bool loaded(const std::string& path) {
  void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD);
  if (h) dlclose(h);
  return h != nullptr;
}

TEST(Plugin, StaysLoadedWhileAnIndexFromItLives) {
  const std::string path = broken("search_throws");  // loaded by no other test in this process
  ASSERT_FALSE(loaded(path));
  std::unique_ptr<PointIndex> a = make_index("plugin:path=" + path);
  std::unique_ptr<PointIndex> b = make_index("plugin:path=" + path);
  EXPECT_TRUE(loaded(path));
  a.reset();
  EXPECT_TRUE(loaded(path));
  std::vector<Vec3f> p = uniform_points(5, 2);
  b->build(p.data(), p.size());  // calls into the library still work
  EXPECT_EQ(b->memory_bytes(), 5u);
  b.reset();
  EXPECT_FALSE(loaded(path));
  // A refused plugin is not left loaded either.
  EXPECT_THROW(make_index("plugin:path=" + broken("factory_null")), InputError);
  EXPECT_FALSE(loaded(broken("factory_null")));
}

// Its state is the library's, not an index's: two indexes from it (two maps)
// must not search at once either.
TEST(Plugin, SearchesOfAPluginThatIsNotConcurrentRunOneAtATime) {
  std::unique_ptr<PointIndex> one = make_index("plugin:path=" + broken("serial"));
  std::unique_ptr<PointIndex> two = make_index("plugin:path=" + broken("serial"));
  EXPECT_FALSE(one->concurrent());  // measurements on more threads say "serialized"
  const std::vector<Vec3f> p = uniform_points(10, 1);
  one->build(p.data(), p.size());
  two->build(p.data(), p.size());
  std::atomic<int> failed{0};
  auto search = [&](const PointIndex& index) {
    std::vector<Neighbor> out;
    QueryStats stats;
    for (int i = 0; i < 100; ++i) try {
        index.knn(p[0], 3, INFINITY, out, stats);
      } catch (const InputError&) {
        ++failed;
      }
  };
  std::thread a(search, std::cref(*one)), b(search, std::cref(*one)), c(search, std::cref(*two));
  a.join(), b.join(), c.join();
  EXPECT_EQ(failed, 0);  // the plugin throws when two searches overlap
}

TEST(Plugin, UnsortedSweepAnswersLikeBrute) {
  // axis=none (every point, input order), with and without the partial sums;
  // the conformance suite covers the sorted sweep.
  const std::vector<Vec3f> p = uniform_points(3000, 5);
  std::unique_ptr<PointIndex> brute = make_index("brute");
  brute->build(p.data(), p.size());
  for (const char* extra : {",axis=none", ",axis=none,partial=0", ",axis=x"}) {
    std::unique_ptr<PointIndex> index = make_index(kSpec + extra);
    index->build(p.data(), p.size());
    std::vector<Neighbor> got, want;
    QueryStats stats, brute_stats;
    for (const Vec3f& q : uniform_points(30, 6, {-0.1f, -0.1f, -0.1f}, 1.2f)) {
      for (float r2 : {INFINITY, 0.005f}) {
        index->knn(q, 17, r2, got, stats);
        brute->knn(q, 17, r2, want, brute_stats);
        test::expect_exact(got, want, p, q, std::string(extra) + " knn");
      }
      index->radius(q, 0.01f, got, stats);
      brute->radius(q, 0.01f, want, brute_stats);
      test::expect_exact(got, want, p, q, std::string(extra) + " radius");
    }
    EXPECT_EQ(stats.queries, 90u);
    if (std::string(extra) == ",axis=none,partial=0") {
      EXPECT_EQ(stats.distances, 90u * 3000);
    }
    if (std::string(extra) == ",axis=x") {
      EXPECT_LT(stats.distances, 90u * 3000 / 4);  // pruned
    }
  }
}

}  // namespace
}  // namespace pmlab
