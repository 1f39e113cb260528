// pmlab-bench: Google Benchmark over every index back end.
//   Build/<index>/n:N                 build an index of N uniform points
//   Query/<index>/n:N/k:K             one k-NN query (no radius limit) on it
//   BuildMany/<index>/maps:M/n:N/threads:T
//                                     build M indexes of N points on T threads
//   Split/<index>/maps:M/total:N      the paper's Figure 7: N points split into M maps of
//                                     N/M (each uniform in its own unit cube), all built
//   SplitQuery/<index>/maps:M/total:N/k:K
//                                     one k-NN query on those maps, query i in map i % M
// Flags besides Google Benchmark's: --index=SPEC (repeatable; default: every
// back end with its defaults), --fine (a finer log grid of sizes, four per
// decade), --max-n=N (largest size, default 1e6), --threads=T (for Build and
// Query, default 1: Embree builds with TBB threads, the others with one).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "base/points_csv.h"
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
  bool fine = false;
  int64_t max_n = 1000000;
  // Take our flags out before Google Benchmark sees the rest.
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--index=", 8) == 0) {
      specs.push_back(argv[i] + 8);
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
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
