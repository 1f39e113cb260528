// pmlab-bench: Google Benchmark over every index back end.
//   Build/<index>/n:N                 build an index of N uniform points
//   Query/<index>/n:N/k:K             one k-NN query (no radius limit) on it
//   BuildMany/<index>/maps:M/n:N/threads:T
//                                     build M indexes of N points on T threads
//   Split/<index>/maps:M/total:N      the paper's Figure 7: N points split into M maps of
//                                     N/M (each uniform in its own unit cube), all built
//   SplitQuery/<index>/maps:M/total:N/k:K
//                                     one k-NN query on those maps, query i in map i % M
//   StockRtree/n:N/k:K                Boost's R-tree called directly as its documentation
//                                     shows (packed, rstar<16>, query(nearest(q, k))) on the
//                                     same points and queries: against Query/rtree, what
//                                     the wrapper costs
//   Stock/ann/n:N/k:K, Stock/cgal/n:N/k:K
//                                     the library called as its own examples do, on the
//                                     same points and queries as Query/<index>: the cost
//                                     of the wrapper is Query / Stock
//   CgalCap/<how>/n:N/k:K             CGAL's radius-capped k-NN two ways (k search then a
//                                     filter, or the incremental search stopped at r), r
//                                     holding about k/2 points: indexes/cgal.cpp keeps the faster
// Flags besides Google Benchmark's: --ratios (only issue 16's figures for
// jensen, bucketkd and nanoflann, or the --index back ends, jensen first,
// and their ratio table: index_bench_ratios.cpp), --index=SPEC (repeatable;
// default: every back end with its defaults), --fine (a finer log grid of sizes, four per
// decade), --max-n=N (largest size, default 1e6), --threads=T (for Build and
// Query, default 1: Embree builds with TBB threads, the others with one).
// GCC 12 sees Boost's static vectors as maybe uninitialized (a false
// positive inside Boost's headers; indexes/rtree.cpp says the same).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

// Boost 1.74's geometry headers include one it deprecated itself
// (boost/detail/no_exceptions_support.hpp): no note about it in every build.
#define BOOST_ALLOW_DEPRECATED_HEADERS

#include <ANN/ANN.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Orthogonal_incremental_neighbor_search.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <boost/tuple/tuple.hpp>

#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "base/points_csv.h"
#include "index_bench_ratios.h"
#include "indexes/build_indexes.h"
#include "indexes/registry.h"

namespace {

using namespace pmlab;

size_t g_threads = 1;  // --threads, for Build and Query

const std::vector<Vec3f>& points_of_size(int64_t n) {
  static std::map<int64_t, std::vector<Vec3f>> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, random_points(size_t(n), 1)).first;
  return it->second;
}

// 10,000 queries, uniform in the same cube, reused by every Query benchmark.
const std::vector<Vec3f>& queries() {
  static const std::vector<Vec3f> q = random_points(10000, 2);
  return q;
}

void build(benchmark::State& state, const std::string& spec) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, g_threads);
  const std::vector<Vec3f>& p = points_of_size(state.range(0));
  // Only build() is timed: not making the empty index, not freeing it.
  for (auto _ : state) {
    state.PauseTiming();
    std::unique_ptr<PointIndex> index = make_index(spec);
    state.ResumeTiming();
    index->build(p.data(), p.size());
    benchmark::DoNotOptimize(index.get());
    benchmark::ClobberMemory();
    state.PauseTiming();
    index.reset();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void query(benchmark::State& state, const std::string& spec) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, g_threads);
  const std::vector<Vec3f>& p = points_of_size(state.range(0));
  const size_t k = size_t(state.range(1));
  // One build serves every k: keep the last index.
  static std::string built_spec;
  static int64_t built_n = -1;
  static std::unique_ptr<PointIndex> index;
  if (built_spec != spec || built_n != state.range(0)) {
    index = make_index(spec);
    index->build(p.data(), p.size());
    built_spec = spec, built_n = state.range(0);
  }
  const std::vector<Vec3f>& q = queries();
  std::vector<Neighbor> out;
  QueryStats stats;
  size_t i = 0;
  for (auto _ : state) {
    index->knn(q[i], k, INFINITY, out, stats);
    benchmark::DoNotOptimize(out.data());
    i = i + 1 == q.size() ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
  const double per_query = 1.0 / double(std::max<uint64_t>(stats.queries, 1));
  if (index->counts_distances()) state.counters["distances"] = double(stats.distances) * per_query;
  if (index->counts_nodes()) state.counters["nodes"] = double(stats.nodes_visited) * per_query;
}

// The library without pmlab's wrapper: Boost's own types, its packing
// constructor, query(nearest) into a reused vector; the wrapper's defaults
// (rstar, 16 elements a node). The wrapper adds the (id, dist2) output.
void stock_rtree(benchmark::State& state) {
  namespace bg = boost::geometry;
  namespace bgi = boost::geometry::index;
  using Point = bg::model::point<float, 3, bg::cs::cartesian>;
  using Value = std::pair<Point, uint32_t>;
  const std::vector<Vec3f>& p = points_of_size(state.range(0));
  std::vector<Value> values(p.size());
  for (size_t i = 0; i < p.size(); ++i) values[i] = {Point(p[i].x, p[i].y, p[i].z), uint32_t(i)};
  const bgi::rtree<Value, bgi::rstar<16>> tree(values.begin(), values.end());
  const std::vector<Vec3f>& q = queries();
  const unsigned k = unsigned(state.range(1));
  std::vector<Value> out;
  size_t i = 0;
  for (auto _ : state) {
    out.clear();
    tree.query(bgi::nearest(Point(q[i].x, q[i].y, q[i].z), k), std::back_inserter(out));
    benchmark::DoNotOptimize(out.data());
    i = i + 1 == q.size() ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
}

void build_many(benchmark::State& state, const std::string& spec) {
  const int64_t maps = state.range(0), n = state.range(1);
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(state.range(2)));
  std::vector<std::vector<Vec3f>> points;
  for (int64_t m = 0; m < maps; ++m) points.push_back(random_points(size_t(n), uint64_t(100 + m)));
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<std::unique_ptr<PointIndex>> indexes;
    std::vector<IndexBuild> builds;
    for (const auto& p : points) {
      indexes.push_back(make_index(spec));
      builds.push_back({indexes.back().get(), p.data(), p.size()});
    }
    state.ResumeTiming();
    build_indexes(builds);
    benchmark::ClobberMemory();
    state.PauseTiming();
    indexes.clear();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * maps * n);
}

// N points in M maps of N / M, map m seeded 100 + m (Figure 7's set-up).
const std::vector<std::vector<Vec3f>>& split_points(int64_t maps, int64_t total) {
  static std::map<std::pair<int64_t, int64_t>, std::vector<std::vector<Vec3f>>> cache;
  auto& sets = cache[{maps, total}];
  if (sets.empty())
    for (int64_t m = 0; m < maps; ++m)
      sets.push_back(random_points(size_t(total / maps), uint64_t(100 + m)));
  return sets;
}

std::vector<std::unique_ptr<PointIndex>> build_split(const std::string& spec, int64_t maps,
                                                     int64_t total) {
  std::vector<std::unique_ptr<PointIndex>> indexes;
  std::vector<IndexBuild> builds;
  for (const auto& p : split_points(maps, total)) {
    indexes.push_back(make_index(spec));
    builds.push_back({indexes.back().get(), p.data(), p.size()});
  }
  build_indexes(builds);
  return indexes;
}

void split(benchmark::State& state, const std::string& spec) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, g_threads);
  split_points(state.range(0), state.range(1));  // generated outside the timing
  for (auto _ : state) {
    auto indexes = build_split(spec, state.range(0), state.range(1));
    benchmark::ClobberMemory();
    state.PauseTiming();
    indexes.clear();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * state.range(1));
}

void split_query(benchmark::State& state, const std::string& spec) {
  const int64_t maps = state.range(0);
  const auto indexes = build_split(spec, maps, state.range(1));
  const std::vector<Vec3f>& q = queries();
  std::vector<Neighbor> out;
  QueryStats stats;
  size_t i = 0;
  for (auto _ : state) {
    indexes[i % size_t(maps)]->knn(q[i % q.size()], size_t(state.range(2)), INFINITY, out, stats);
    benchmark::DoNotOptimize(out.data());
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
}

// ANN as its manual's example (ann_sample.cpp) uses it: an ANNpointArray,
// an ANNkd_tree with the defaults, annkSearch with eps = 0.
void stock_ann(benchmark::State& state) {
  const std::vector<Vec3f>& p = points_of_size(state.range(0));
  const int k = int(state.range(1));
  ANNpointArray pts = annAllocPts(int(p.size()), 3);
  for (size_t i = 0; i < p.size(); ++i)
    for (int d = 0; d < 3; ++d) pts[i][d] = p[i][d];
  auto tree = std::make_unique<ANNkd_tree>(pts, int(p.size()), 3);
  std::vector<ANNidx> ids(static_cast<size_t>(k));
  std::vector<ANNdist> dists(static_cast<size_t>(k));
  const std::vector<Vec3f>& q = queries();
  size_t i = 0;
  for (auto _ : state) {
    ANNcoord query[3] = {q[i].x, q[i].y, q[i].z};
    tree->annkSearch(query, k, ids.data(), dists.data(), 0);
    benchmark::DoNotOptimize(ids.data());
    i = i + 1 == q.size() ? 0 : i + 1;
  }
  tree.reset();
  annDeallocPts(pts);
  state.SetItemsProcessed(state.iterations());
}

// CGAL as its "points with info" example uses it: a tuple of point and id,
// Search_traits_adapter, Orthogonal_k_neighbor_search (here unsorted, as the
// back end asks, and over float, as the back end stores).
using CgalKernel = CGAL::Simple_cartesian<float>;
using CgalPointId = boost::tuple<CgalKernel::Point_3, uint32_t>;
using CgalBase = CGAL::Search_traits_3<CgalKernel>;
using CgalPmap = CGAL::Nth_of_tuple_property_map<0, CgalPointId>;
using CgalTraits = CGAL::Search_traits_adapter<CgalPointId, CgalPmap, CgalBase>;
using CgalDistance =
    CGAL::Distance_adapter<CgalPointId, CgalPmap, CGAL::Euclidean_distance<CgalBase>>;
using CgalKnn = CGAL::Orthogonal_k_neighbor_search<CgalTraits, CgalDistance>;
using CgalIncremental = CGAL::Orthogonal_incremental_neighbor_search<CgalTraits, CgalDistance>;

std::unique_ptr<CgalKnn::Tree> cgal_tree(const std::vector<Vec3f>& p) {
  std::vector<CgalPointId> items;
  for (size_t i = 0; i < p.size(); ++i)
    items.emplace_back(CgalKernel::Point_3(p[i].x, p[i].y, p[i].z), uint32_t(i));
  auto tree = std::make_unique<CgalKnn::Tree>(items.begin(), items.end());
  tree->build();
  return tree;
}

void stock_cgal(benchmark::State& state) {
  const std::vector<Vec3f>& p = points_of_size(state.range(0));
  const unsigned k = unsigned(state.range(1));
  const auto tree = cgal_tree(p);
  const std::vector<Vec3f>& q = queries();
  std::vector<uint32_t> ids;
  size_t i = 0;
  for (auto _ : state) {
    CgalKnn search(*tree, CgalKernel::Point_3(q[i].x, q[i].y, q[i].z), k, 0, true, CgalDistance(),
                   false);
    ids.clear();
    for (const auto& [item, d2] : search) ids.push_back(boost::get<1>(item));
    benchmark::DoNotOptimize(ids.data());
    i = i + 1 == q.size() ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
}

// The radius cap: r such that a ball holds about k/2 uniform points.
void cgal_cap(benchmark::State& state, bool incremental) {
  const std::vector<Vec3f>& p = points_of_size(state.range(0));
  const unsigned k = unsigned(state.range(1));
  const float r2 = float(std::pow(0.5 * k / double(p.size()) * 3 / (4 * M_PI), 2.0 / 3));
  const auto tree = cgal_tree(p);
  const std::vector<Vec3f>& q = queries();
  std::vector<uint32_t> ids;
  size_t i = 0, found = 0;
  for (auto _ : state) {
    const CgalKernel::Point_3 c(q[i].x, q[i].y, q[i].z);
    ids.clear();
    if (incremental) {
      CgalIncremental search(*tree, c, 0, true, CgalDistance());
      for (auto it = search.begin(); it != search.end() && ids.size() < k && it->second <= r2; ++it)
        ids.push_back(boost::get<1>(it->first));
    } else {
      CgalKnn search(*tree, c, k, 0, true, CgalDistance(), false);
      for (const auto& [item, d2] : search)
        if (d2 <= r2) ids.push_back(boost::get<1>(item));
    }
    found += ids.size();
    benchmark::DoNotOptimize(ids.data());
    i = i + 1 == q.size() ? 0 : i + 1;
  }
  state.counters["found"] = double(found) / double(std::max<size_t>(state.iterations(), 1));
  state.SetItemsProcessed(state.iterations());
}

std::vector<int64_t> sizes(bool fine, int64_t max_n) {
  std::vector<int64_t> s;
  const int steps = fine ? 4 : 1;
  for (int i = 3 * steps; i <= 7 * steps; ++i) {
    int64_t n = int64_t(std::llround(std::pow(10.0, double(i) / steps)));
    if (n <= max_n) s.push_back(n);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> specs;
  bool fine = false, ratios = false;
  int64_t max_n = 1000000;
  // Take our flags out before Google Benchmark sees the rest.
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--index=", 8) == 0) {
      specs.push_back(argv[i] + 8);
    } else if (std::strcmp(argv[i], "--ratios") == 0) {
      ratios = true;
    } else if (std::strcmp(argv[i], "--fine") == 0) {
      fine = true;
    } else if (std::strncmp(argv[i], "--max-n=", 8) == 0) {
      max_n = std::atoll(argv[i] + 8);
    } else if (std::strncmp(argv[i], "--threads=", 10) == 0) {
      g_threads = size_t(std::max(1, std::atoi(argv[i] + 10)));
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  if (ratios) {
    if (specs.empty()) specs = {"jensen", "bucketkd", "nanoflann"};
    static std::string reps = "--benchmark_repetitions=5";
    std::vector<char*> args(argv, argv + argc);
    bool has_reps = false;
    for (char* a : args) has_reps |= std::strncmp(a, "--benchmark_repetitions", 23) == 0;
    if (!has_reps) args.push_back(reps.data());
    int n = int(args.size());
    try {
      pmlab::bench::register_ratio_benchmarks(specs);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pmlab-bench: %s\n", e.what());
      return 2;
    }
    benchmark::Initialize(&n, args.data());
    if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;
    return pmlab::bench::run_and_print_ratios(specs);
  }
  if (specs.empty())
    for (const IndexBackend& b : index_backends())
      if (!b.needs_params) specs.push_back(b.name);  // a plugin is benchmarked by its spec

  for (const std::string& spec : specs) {
    std::unique_ptr<PointIndex> probe;
    try {
      probe = make_index(spec);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pmlab-bench: %s\n", e.what());
      return 2;
    }
    const std::string name = probe->name();
    // Brute force is the baseline, not a contender at a million points.
    const int64_t limit = name == "brute" ? std::min<int64_t>(max_n, 100000) : max_n;
    auto* b = benchmark::RegisterBenchmark(("Build/" + name).c_str(), build, spec);
    b->ArgNames({"n"})->Unit(benchmark::kMillisecond);
    for (int64_t n : sizes(fine, limit)) b->Arg(n);
    auto* q = benchmark::RegisterBenchmark(("Query/" + name).c_str(), query, spec);
    q->ArgNames({"n", "k"})->Unit(benchmark::kMicrosecond)->Iterations(10000);
    for (int64_t n : sizes(fine, limit))
      for (int64_t k : {50, 500}) q->Args({n, k});
    if (name == "brute") continue;
    if (probe->spec() == make_index("rtree")->spec()) {  // the stock one at the same settings
      auto* st = benchmark::RegisterBenchmark("StockRtree", stock_rtree);
      st->ArgNames({"n", "k"})->Unit(benchmark::kMicrosecond)->Iterations(10000);
      for (int64_t n : sizes(fine, limit))
        for (int64_t k : {50, 500}) st->Args({n, k});
    }
    const int64_t total = std::min<int64_t>(max_n, 100000);  // "small scale"
    auto* sp = benchmark::RegisterBenchmark(("Split/" + name).c_str(), split, spec);
    sp->ArgNames({"maps", "total"})->Unit(benchmark::kMillisecond);
    auto* sq = benchmark::RegisterBenchmark(("SplitQuery/" + name).c_str(), split_query, spec);
    sq->ArgNames({"maps", "total", "k"})->Unit(benchmark::kMicrosecond)->Iterations(5000);
    for (int64_t maps : {1, 10, 100, 1000}) {
      sp->Args({maps, total});
      sq->Args({maps, total, 500});
    }
    benchmark::RegisterBenchmark(("BuildMany/" + name).c_str(), build_many, spec)
        ->ArgNames({"maps", "n", "threads"})
        ->Args({100, 10000, 1})
        ->Args({100, 10000, 2})
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  }
  for (int64_t n : {int64_t(100000), int64_t(1000000)}) {
    if (n > max_n) continue;
    benchmark::RegisterBenchmark("Stock/ann", stock_ann)
        ->ArgNames({"n", "k"})
        ->Args({n, 50})
        ->Unit(benchmark::kMicrosecond)
        ->Iterations(10000);
    benchmark::RegisterBenchmark("Stock/cgal", stock_cgal)
        ->ArgNames({"n", "k"})
        ->Args({n, 50})
        ->Unit(benchmark::kMicrosecond)
        ->Iterations(10000);
    for (bool incremental : {false, true})
      benchmark::RegisterBenchmark(incremental ? "CgalCap/incremental" : "CgalCap/k_then_filter",
                                   cgal_cap, incremental)
          ->ArgNames({"n", "k"})
          ->Args({n, 50})
          ->Unit(benchmark::kMicrosecond)
          ->Iterations(10000);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
