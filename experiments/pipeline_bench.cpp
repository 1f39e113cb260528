// pmlab-pipeline-bench: the photon-map stages on a built-in scene, per thread
// count, so that their parallel speedups can be read off one run.
//   Balance/<scene>/<mode>/<index>/photons:N/threads:T     build the photon maps
//   Precompute/<scene>/<mode>/<index>/photons:N/threads:T  Christensen's precomputation
//   Rebuild/room/<partial|all>/<index>/photons:N/threads:T  the paper's animation point:
//       the room's crate (polygons 6-10) moves 0.5 m along x between frames, its
//       photons with it; `partial` rebuilds only the crate's maps
//       (PhotonMapSet::update), `all` builds every map again. Counter
//       `identical` is 1 when both give bit-identical estimates at 2,000
//       surface points, `rebuilt` the maps rebuilt.
// Counters: maps, largest (photons in the largest map), bytes_per_photon (index
// and payload of the maps), and for Precompute the precomputed photons.
// Flags besides Google Benchmark's: --scene=S (default room; repeatable),
// --photons=N (default 1e6), --index=SPEC (default jensen; repeatable),
// --alpha=DEG (default 30). The photons are traced once per scene, with every
// core, seed 1. For medians of interleaved runs:
//   build/pmlab-pipeline-bench --benchmark_repetitions=5
//       --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "photon/pipeline.h"

namespace {

using namespace pmlab;

// The photons and partition of a scene, traced once (every core, seed 1)
// through the library's pipeline stages.
struct Traced {
  std::unique_ptr<Pipeline> pipeline;
  const Scene& scene;
  const std::vector<Photon>& photons;
  const Partition& partition;
  float max_dist;
};

size_t g_photons = 1000000;
double g_alpha = 30;

const Traced& traced(const std::string& spec) {
  static std::map<std::string, std::unique_ptr<Traced>> cache;
  auto& t = cache[spec];
  if (!t) {
    PipelineParams params;
    params.scene = spec;
    params.trace.photons = g_photons;
    params.partition.alpha_deg = g_alpha;
    std::unique_ptr<Pipeline> p = load_stage(params);
    trace_stage(*p, params, "--photons=" + std::to_string(g_photons));
    p->partition = partition_stage(p->scene.mesh, params.partition);
    const Pipeline& q = *p;
    t.reset(
        new Traced{std::move(p), q.scene, q.traced.photons, q.partition, params.estimate.max_dist});
  }
  return *t;
}

std::unique_ptr<PhotonMapSet> make_maps(const Traced& t, MapMode mode, const std::string& index) {
  MapSetParams p;
  p.mode = mode;
  p.index = index;
  return std::make_unique<PhotonMapSet>(t.photons, t.partition.map_of_polygon, t.partition.maps, p);
}

void map_counters(benchmark::State& state, const PhotonMapSet& maps) {
  size_t largest = 0;
  for (size_t m = 0; m < maps.maps(); ++m) largest = std::max(largest, maps.map(m).size());
  state.counters["maps"] = double(maps.maps());
  state.counters["largest"] = double(largest);
  state.counters["bytes_per_photon"] =
      double(maps.index_bytes() + maps.payload_bytes()) / double(maps.photons());
}

void balance(benchmark::State& state, std::string scene, MapMode mode, std::string index) {
  const Traced& t = traced(scene);
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(state.range(1)));
  std::unique_ptr<PhotonMapSet> maps;
  for (auto _ : state) {
    maps = make_maps(t, mode, index);
    benchmark::DoNotOptimize(maps.get());
    state.PauseTiming();
    map_counters(state, *maps);
    maps.reset();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * int64_t(t.photons.size()));
}

void precompute(benchmark::State& state, std::string scene, MapMode mode, std::string index) {
  const Traced& t = traced(scene);
  std::unique_ptr<PhotonMapSet> maps = make_maps(t, mode, index);
  EstimateParams ep;
  ep.max_dist = t.max_dist;
  IrradianceEstimator estimator(*maps, ep);
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(state.range(1)));
  size_t count = 0;
  for (auto _ : state) {
    PrecomputedIrradiance pre(estimator, t.scene.mesh, PrecomputeParams{});
    count = pre.count();
    benchmark::DoNotOptimize(&pre);
  }
  map_counters(state, *maps);
  state.counters["precomputed"] = double(count);
  state.SetItemsProcessed(state.iterations() * int64_t(count));
}

// The room's crate, polygons 6-10 (src/builtin_scenes.cpp), moved by 0.5 m in x.
constexpr uint32_t kCrateFirst = 6, kCrateLast = 10;

std::vector<Photon> moved_crate(const std::vector<Photon>& photons) {
  std::vector<Photon> moved = photons;
  for (Photon& p : moved)
    if (p.polygon >= kCrateFirst && p.polygon <= kCrateLast) p.position.x += 0.5f;
  return moved;
}

std::vector<uint32_t> crate_polygons() {
  std::vector<uint32_t> v;
  for (uint32_t p = kCrateFirst; p <= kCrateLast; ++p) v.push_back(p);
  return v;
}

// Whether the two map sets give bit-identical estimates at photons of frame 2.
bool identical_estimates(const PhotonMapSet& a, const PhotonMapSet& b,
                         const std::vector<Photon>& photons, const Mesh& mesh, float max_dist) {
  EstimateParams ep;
  ep.max_dist = max_dist;
  IrradianceEstimator ea(a, ep), eb(b, ep);
  EstimateScratch s;
  QueryStats st;
  for (size_t i = 0; i < photons.size(); i += std::max<size_t>(1, photons.size() / 2000)) {
    const Photon& p = photons[i];
    SurfaceQuery q{p.position, Vec3f(mesh.normals[p.polygon]), p.polygon};
    if (ea.estimate(q, s, st).irradiance != eb.estimate(q, s, st).irradiance) return false;
  }
  return true;
}

void rebuild(benchmark::State& state, bool partial, std::string index) {
  const Traced& t = traced("room");
  const std::vector<Photon> frame2 = moved_crate(t.photons);
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(state.range(1)));
  size_t rebuilt = 0;
  bool identical = true;
  if (partial) {  // once: the partial rebuild answers as maps built from scratch
    std::unique_ptr<PhotonMapSet> maps = make_maps(t, MapMode::topology, index);
    maps->update(frame2, crate_polygons());
    MapSetParams p;
    p.index = index;
    PhotonMapSet fresh(frame2, t.partition.map_of_polygon, t.partition.maps, p);
    identical = identical_estimates(*maps, fresh, frame2, t.scene.mesh, t.max_dist);
  }
  for (auto _ : state) {
    state.PauseTiming();
    std::unique_ptr<PhotonMapSet> maps = make_maps(t, MapMode::topology, index);
    state.ResumeTiming();
    std::unique_ptr<PhotonMapSet> fresh;  // freed untimed, like the frame-1 maps
    if (partial) {
      rebuilt = maps->update(frame2, crate_polygons()).size();
    } else {
      MapSetParams p;
      p.index = index;
      fresh =
          std::make_unique<PhotonMapSet>(frame2, t.partition.map_of_polygon, t.partition.maps, p);
      rebuilt = fresh->maps();
    }
    benchmark::DoNotOptimize(maps.get());
    benchmark::DoNotOptimize(fresh.get());
    state.PauseTiming();
    fresh.reset();
    maps.reset();
    state.ResumeTiming();
  }
  state.counters["rebuilt"] = double(rebuilt);
  state.counters["identical"] = identical ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> scenes, indexes;
  std::vector<char*> rest = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    auto value = [&](const char* flag) -> const char* {
      size_t n = std::strlen(flag);
      return std::strncmp(argv[i], flag, n) == 0 ? argv[i] + n : nullptr;
    };
    if (const char* v = value("--scene="))
      scenes.push_back(v);
    else if (const char* v = value("--index="))
      indexes.push_back(v);
    else if (const char* v = value("--photons="))
      g_photons = size_t(std::stod(v));
    else if (const char* v = value("--alpha="))
      g_alpha = std::stod(v);
    else
      rest.push_back(argv[i]);
  }
  if (scenes.empty()) scenes = {"room"};
  if (indexes.empty()) indexes = {"jensen"};
  int n = int(rest.size());
  benchmark::Initialize(&n, rest.data());
  for (const std::string& scene : scenes)
    for (MapMode mode : {MapMode::single, MapMode::topology})
      for (const std::string& index : indexes)
        for (const char* stage : {"Balance", "Precompute"}) {
          std::string name =
              std::string(stage) + "/" + scene + "/" + map_mode_name(mode) + "/" + index;
          auto* b = benchmark::RegisterBenchmark(
              name.c_str(), stage[0] == 'B' ? balance : precompute, scene, mode, index);
          b->ArgNames({"photons", "threads"})
              ->Args({int64_t(g_photons), 1})
              ->Args({int64_t(g_photons), 2})
              ->Unit(benchmark::kMillisecond)
              ->UseRealTime();
        }
  for (const std::string& index : indexes)
    for (bool partial : {true, false}) {
      std::string name = std::string("Rebuild/room/") + (partial ? "partial" : "all") + "/" + index;
      benchmark::RegisterBenchmark(name.c_str(), rebuild, partial, index)
          ->ArgNames({"photons", "threads"})
          ->Args({int64_t(g_photons), 1})
          ->Iterations(20)  // each needs an untimed build of every map first
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
