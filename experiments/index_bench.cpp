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
//   Select/<how>/n:N/k:K/E:E          the selection floor: the k smallest of the squared
//                                     distances of a query's E nearest points, nearest
//                                     first, by Jensen's bounded max-heap (heap), a buffer of
//                                     2k cut by nth_element (buffer) or bucketkd's own
//                                     selection (bucketkd); one query an iteration
//                                     (docs/experiments.md, the performance report)
// Flags besides Google Benchmark's: --ratios (only issue 16's figures for
// jensen, bucketkd and nanoflann, or the --index back ends, jensen first,
// and their ratio table: index_bench_ratios.cpp), --index=SPEC (repeatable;
// default: every back end with its defaults), --fine (a finer log grid of sizes, four per
// decade), --max-n=N (largest size, default 1e6), --threads=T (for Build and
// Query, default 1: Embree builds with TBB threads, the others with one),
// --select=K:E (repeatable: a Select pair at n = --max-n; default: k = 10, 50,
// 200, 500, each at Friedman, Bentley and Finkel's expected count
// E* = (k^(1/3) + 1)^3).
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

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "base/points_csv.h"
#include "index_bench_ratios.h"
#include "indexes/bucketkd.h"
#include "indexes/build_indexes.h"
#include "indexes/jensen.h"
#include "indexes/registry.h"
#include "study/point_maps.h"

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

// The selection floor (Select/<how>/n:N/k:K/E:E): what choosing the k nearest
// costs on its own, without the search. The input stands for the points a
// search examined: per query, the squared distances of its E nearest points
// (E: a back end's points examined per query, or E*), nearest first: the
// order in which an ideal search would meet them, and the cheapest for every
// way of selecting here (the fewest replacements in the heap, one cut of
// the buffer), so no search that examines E points can select for less.
// <how>: heap (Jensen's bounded max-heap, jensen_detail::KnnSink), buffer
// (append under the bound, std::nth_element at 2k) and bucketkd (its own
// buffer and vector quickselect, bucketkd_select_only). The data are the
// index sweep's (random_points(N, map_seed(1, 0)) and its first
// kSelectQueries queries), so the floor sits beside the sweep's rows.
constexpr size_t kSelectQueries = 64;  // E floats each: they stay in L2 up to E ~ 4000

// Friedman, Bentley and Finkel's expected count of points a kd-tree's k-NN
// search examines, (k^(1/3) + 1)^3, rounded.
int64_t fbf_expected(int64_t k) {
  return std::llround(std::pow(std::cbrt(double(k)) + 1, 3));
}

// kSelectQueries * e squared distances, query after query.
const std::vector<float>& select_input(int64_t n, int64_t e) {
  static std::map<std::pair<int64_t, int64_t>, std::vector<float>> cache;
  auto& d2 = cache[{n, e}];
  if (!d2.empty()) return d2;
  // One exact index of the sweep's points serves every E.
  static int64_t built_n = -1;
  static std::vector<Vec3f> points;
  static std::unique_ptr<PointIndex> index;
  if (built_n != n) {
    points = random_points(size_t(n), map_seed(1, 0));
    index = make_index("jensen");
    index->build(points.data(), points.size());
    built_n = n;
  }
  const std::vector<Vec3f> q = random_points(kSelectQueries, kQuerySeed);
  std::vector<Neighbor> out;
  QueryStats stats;
  for (size_t i = 0; i < kSelectQueries; ++i) {
    index->knn(q[i], size_t(e), INFINITY, out, stats);
    std::sort(out.begin(), out.end(),
              [](const Neighbor& a, const Neighbor& b) { return a.dist2 < b.dist2; });
    for (const Neighbor& nb : out) d2.push_back(nb.dist2);
  }
  return d2;
}

// The buffered selection: a candidate under the bound is appended (written
// always, counted only when under it: no branch to mispredict); when 2k have
// gathered, nth_element keeps the k smallest and the k-th becomes the bound;
// finish() cuts to k once more. The storage holds 2k items.
class BufferSink {
 public:
  BufferSink(size_t k, float r2max, Neighbor* items) : items_(items), k_(k), bound_(r2max) {}
  float bound() const { return bound_; }
  void add(uint32_t id, float d2) {
    items_[m_] = {id, d2};
    m_ += d2 <= bound_;  // NaN never counts
    if (m_ == 2 * k_) cut();
  }
  void finish() {
    if (m_ > k_) cut();
  }
  size_t size() const { return m_; }

 private:
  void cut() {
    std::nth_element(items_, items_ + (k_ - 1), items_ + m_,
                     [](const Neighbor& x, const Neighbor& y) { return x.dist2 < y.dist2; });
    bound_ = items_[k_ - 1].dist2;
    m_ = k_;
  }
  Neighbor* items_;
  size_t k_, m_ = 0;
  float bound_;
};

// bucketkd's own selection, fed keys (distance bits << 32 | row) as its
// leaves' scans write them: written here before the timing, since the scan,
// not the selection, makes them in a search.
struct BucketKdSelect {
  BucketKdSelect(size_t k, float, Neighbor*) : k_(k) {}
  float run(const float* d2, size_t e) {
    static const SimdLevel level = default_simd_level();
    auto it = keys_.find(d2);
    if (it == keys_.end()) {
      std::vector<uint64_t> keys(e);
      for (size_t i = 0; i < e; ++i) {
        uint32_t bits;
        std::memcpy(&bits, &d2[i], sizeof bits);
        keys[i] = uint64_t(bits) << 32 | i;
      }
      it = keys_.emplace(d2, std::move(keys)).first;
    }
    return bucketkd_select_only(it->second.data(), uint32_t(e), uint32_t(k_), level);
  }

 private:
  size_t k_;
  static inline std::map<const float*, std::vector<uint64_t>> keys_;  // made once per query
};

// One query's selection by `how`; returns the largest of the k kept.
template <class Sink>
float select_k(const float* d2, size_t e, size_t k, Neighbor* items) {
  if constexpr (std::is_same_v<Sink, BucketKdSelect>) {
    return Sink(k, 0, items).run(d2, e);
  } else {
    Sink sink(k, INFINITY, items);
    for (size_t i = 0; i < e; ++i) sink.add(uint32_t(i), d2[i]);
    if constexpr (std::is_same_v<Sink, BufferSink>) sink.finish();
    float largest = -INFINITY;
    for (size_t i = 0; i < sink.size(); ++i) largest = std::max(largest, items[i].dist2);
    return largest;
  }
}

template <class Sink>
void select_bench(benchmark::State& state) {
  const int64_t n = state.range(0);
  const size_t k = size_t(state.range(1)), e = size_t(state.range(2));
  if (k < 1 || e < k || int64_t(e) > n) {
    state.SkipWithError("Select needs 1 <= k <= E <= n");
    return;
  }
  const std::vector<float>& d2 = select_input(n, int64_t(e));
  std::vector<Neighbor> items(2 * k + 1);  // the heap's k + 1, the buffer's 2k
  // Every query's k-th smallest checked against a sort before timing.
  for (size_t q = 0; q < kSelectQueries; ++q) {
    std::vector<float> sorted(d2.begin() + ptrdiff_t(q * e), d2.begin() + ptrdiff_t((q + 1) * e));
    std::nth_element(sorted.begin(), sorted.begin() + ptrdiff_t(k - 1), sorted.end());
    if (select_k<Sink>(d2.data() + q * e, e, k, items.data()) != sorted[k - 1]) {
      state.SkipWithError("the selection's k-th smallest differs from a sort's");
      return;
    }
  }
  size_t q = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(select_k<Sink>(d2.data() + q * e, e, k, items.data()));
    benchmark::ClobberMemory();
    q = q + 1 == kSelectQueries ? 0 : q + 1;
  }
  state.SetItemsProcessed(state.iterations());
}

// "K:E" of --select.
bool parse_select(const char* text, int64_t& k, int64_t& e) {
  char* end = nullptr;
  k = std::strtoll(text, &end, 10);
  if (end == text || *end != ':') return false;
  const char* rest = end + 1;
  e = std::strtoll(rest, &end, 10);
  return end != rest && *end == '\0' && k >= 1 && e >= k;
}

void register_select(const std::vector<std::pair<int64_t, int64_t>>& pairs, int64_t n) {
  auto* heap = benchmark::RegisterBenchmark("Select/heap", select_bench<jensen_detail::KnnSink>);
  auto* buffer = benchmark::RegisterBenchmark("Select/buffer", select_bench<BufferSink>);
  auto* own = benchmark::RegisterBenchmark("Select/bucketkd", select_bench<BucketKdSelect>);
  for (auto* b : {heap, buffer, own}) {
    b->ArgNames({"n", "k", "E"})->Unit(benchmark::kMicrosecond);
    for (const auto& [k, e] : pairs) b->Args({n, k, std::min(e, n)});
  }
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
  std::vector<std::pair<int64_t, int64_t>> select_pairs;  // (k, E)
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
    } else if (std::strncmp(argv[i], "--select=", 9) == 0) {
      int64_t k = 0, e = 0;
      if (!parse_select(argv[i] + 9, k, e)) {
        std::fprintf(stderr, "pmlab-bench: --select=%s: expected K:E with 1 <= K <= E\n",
                     argv[i] + 9);
        return 2;
      }
      select_pairs.emplace_back(k, e);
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
  if (select_pairs.empty())
    for (int64_t k : {10, 50, 200, 500}) select_pairs.emplace_back(k, fbf_expected(k));
  register_select(select_pairs, max_n);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
