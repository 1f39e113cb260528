// pmlab-bench --ratios: the figures issue 16 sets targets for, measured in
// one run and printed as ratios to the reference back end (jensen) from the
// medians of Google Benchmark's repetitions (--benchmark_repetitions, 5
// unless given; wall time):
//   Ratio/Build/<index>/threads:T      build of 1e6 uniform points
//   Ratio/Gather/<index>/uniform/k:K   k-NN on them, no radius cap, 10,000 queries
//   Ratio/Gather/<index>/<scene>/k:200 1e6 photons of the scene (photons:),
//                                      10,000 surface: queries, the
//                                      estimate's radius cap
#include "index_bench_ratios.h"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "base/points_csv.h"
#include "indexes/registry.h"
#include "photon/pipeline.h"
#include "photon/surface_queries.h"
#include "study/dataset.h"

namespace pmlab::bench {

namespace {

constexpr size_t kPoints = 1000000, kQueries = 10000;
const char* const kScenes[] = {"cornell", "room"};

struct DataSet {
  std::vector<Vec3f> points, queries;
  float r2max = INFINITY;
};

const DataSet& data_set(const std::string& name) {
  static std::map<std::string, DataSet> sets;
  auto it = sets.find(name);
  if (it != sets.end()) return it->second;
  DataSet d;
  if (name == "uniform") {
    d.points = random_points(kPoints, 1);
    d.queries = random_points(kQueries, 2);
  } else {
    const auto scene = load_data_scene(name);
    d.points = photon_positions(*scene, kPoints, default_source_seed(SourceKind::photons),
                                sizeof(Vec3f), "photons:" + std::to_string(kPoints));
    d.queries = surface_points(*scene, kQueries, kSurfaceQuerySeed);
    const float r = resolve_max_dist({}, scene->scene.mesh);
    d.r2max = r * r;
  }
  return sets.emplace(name, std::move(d)).first->second;
}

void build(benchmark::State& state, const std::string& spec, int threads) {
  tbb::global_control control(tbb::global_control::max_allowed_parallelism, size_t(threads));
  const std::vector<Vec3f>& p = data_set("uniform").points;
  for (auto _ : state) {
    std::unique_ptr<PointIndex> index = make_index(spec);
    index->build(p.data(), p.size());
    benchmark::DoNotOptimize(index.get());
    state.PauseTiming();
    index.reset();
    state.ResumeTiming();
  }
}

void gather(benchmark::State& state, const std::string& spec, const std::string& data, size_t k) {
  tbb::global_control control(tbb::global_control::max_allowed_parallelism, 1);
  const DataSet& d = data_set(data);
  static std::string built;  // one build serves the repetitions and every k
  static std::unique_ptr<PointIndex> index;
  if (built != spec + "\x1f" + data) {
    index = make_index(spec);
    index->build(d.points.data(), d.points.size());
    built = spec + "\x1f" + data;
  }
  std::vector<Neighbor> out;
  QueryStats stats;
  size_t i = 0;
  for (auto _ : state) {
    index->knn(d.queries[i], k, d.r2max, out, stats);
    benchmark::DoNotOptimize(out.data());
    i = i + 1 == d.queries.size() ? 0 : i + 1;
  }
  const double per = 1.0 / double(std::max<uint64_t>(stats.queries, 1));
  if (index->counts_distances()) state.counters["distances"] = double(stats.distances) * per;
  if (index->counts_nodes()) state.counters["nodes"] = double(stats.nodes_visited) * per;
}

std::string short_name(const std::string& spec) {
  return make_index(spec)->name();
}

// The figures, each a benchmark name pattern with {} for the back end.
struct Figure {
  std::string label, pattern, target;
};
std::vector<Figure> figures() {
  std::vector<Figure> f = {
      {"500-NN, 1e6 uniform", "Ratio/Gather/{}/uniform/k:500", "<= 0.33"},
      {"50-NN, 1e6 uniform", "Ratio/Gather/{}/uniform/k:50", "<= 0.4"},
  };
  for (const char* scene : kScenes)
    f.push_back({std::string("200-NN capped, ") + scene + " photons",
                 std::string("Ratio/Gather/{}/") + scene + "/k:200", "<= 0.33"});
  f.push_back({"build 1e6, 1 thread", "Ratio/Build/{}/threads:1", "<= 0.65"});
  f.push_back({"build 1e6, 2 threads", "Ratio/Build/{}/threads:2", ""});
  return f;
}

std::string name_of(const std::string& pattern, const std::string& backend) {
  std::string s = pattern;
  s.replace(s.find("{}"), 2, backend);
  return s;
}

class MedianReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> median_seconds;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median")
        median_seconds[r.run_name.function_name] =
            r.real_accumulated_time / double(std::max<benchmark::IterationCount>(r.iterations, 1));
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

void register_ratio_benchmarks(const std::vector<std::string>& specs) {
  for (const std::string& spec : specs) {
    const std::string name = short_name(spec);
    for (int threads : {1, 2})
      benchmark::RegisterBenchmark(
          name_of("Ratio/Build/{}/threads:" + std::to_string(threads), name).c_str(), build, spec,
          threads)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime()
          ->Iterations(5);
    for (size_t k : {50, 500})
      benchmark::RegisterBenchmark(
          name_of("Ratio/Gather/{}/uniform/k:" + std::to_string(k), name).c_str(), gather, spec,
          std::string("uniform"), k)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime()
          ->Iterations(kQueries);
    for (const char* scene : kScenes)
      benchmark::RegisterBenchmark(
          name_of(std::string("Ratio/Gather/{}/") + scene + "/k:200", name).c_str(), gather, spec,
          std::string(scene), size_t(200))
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime()
          ->Iterations(kQueries);
  }
}

int run_and_print_ratios(const std::vector<std::string>& specs) {
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::vector<std::string> names;
  for (const std::string& spec : specs) names.push_back(short_name(spec));
  const std::string& ref = names[0];
  std::printf("\nMedians of the repetitions (wall time), and ratios to %s:\n\n| figure |",
              ref.c_str());
  for (const std::string& n : names) std::printf(" %s |", n.c_str());
  for (size_t i = 1; i < names.size(); ++i)
    std::printf(" %s / %s |", names[i].c_str(), ref.c_str());
  std::printf(" target |\n|---|");
  for (size_t i = 0; i < 2 * names.size(); ++i) std::printf("---|");
  std::printf("\n");
  auto median = [&](const std::string& pattern, const std::string& backend) {
    auto it = reporter.median_seconds.find(name_of(pattern, backend));
    return it == reporter.median_seconds.end() ? NAN : it->second;
  };
  for (const Figure& f : figures()) {
    std::printf("| %s |", f.label.c_str());
    const double base = median(f.pattern, ref);
    for (const std::string& n : names) {
      const double s = median(f.pattern, n);
      if (s < 1e-3)
        std::printf(" %.3g us |", s * 1e6);
      else
        std::printf(" %.3g ms |", s * 1e3);
    }
    for (size_t i = 1; i < names.size(); ++i)
      std::printf(" %.2f |", median(f.pattern, names[i]) / base);
    std::printf(" %s |\n", f.target.c_str());
  }
  std::printf(
      "\nBuild speed-up on 2 threads (1-thread time / 2-thread time; target >= 1.9 for %s):",
      names.size() > 1 ? names[1].c_str() : ref.c_str());
  for (const std::string& n : names)
    std::printf(" %s %.2f", n.c_str(),
                median("Ratio/Build/{}/threads:1", n) / median("Ratio/Build/{}/threads:2", n));
  std::printf("\n");
  return 0;
}

}  // namespace pmlab::bench
