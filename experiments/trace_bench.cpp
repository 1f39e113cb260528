// pmlab-trace-bench: photon tracing throughput against a bare Embree walk.
//   Trace/<scene>/threads:T     trace_photons storing --photons (default 2e5)
//                               indirect photons: photons/s, rays/s, paths/s
//   BareWalk/<scene>/threads:T  the same number of paths as a bare diffuse
//                               random walk: rtcIntersect1 straight on the
//                               tracer's RTCScene (EmbreeScene::handle()),
//                               cosine emission from the lights and cosine
//                               bounces, roulette on the largest albedo
//                               component, no power, no storage, no per-path
//                               streams or counts beyond rays: paths/s, rays/s
// Rates are per second of wall time (UseRealTime); the CPU column is the
// whole process's (all threads). The issue asks for the tracer's path rate
// at >= 0.5 x the bare walk's in the same scene. On a shared machine run
//   pmlab-trace-bench --benchmark_repetitions=7
//     --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
// and compare medians.
// Flags besides Google Benchmark's: --photons=N, --scene=SPEC (repeatable;
// default cornell and room).
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "base/rng.h"
#include "base/sampling.h"
#include "photon/photon_tracer.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"

namespace {

using namespace pmlab;

size_t g_photons = 200000;

// A loaded scene and its BVH, built once per scene.
struct Loaded {
  Scene scene;
  std::unique_ptr<EmbreeScene> embree;
  uint64_t paths = 0;  // what Trace emitted for g_photons: BareWalk walks as many
};

Loaded& loaded(const std::string& spec) {
  static std::map<std::string, std::unique_ptr<Loaded>> cache;
  auto& slot = cache[spec];
  if (!slot) {
    slot = std::make_unique<Loaded>();
    slot->scene = load_scene(spec);
    check_traceable(slot->scene);
    slot->embree = std::make_unique<EmbreeScene>(slot->scene.mesh);
    TraceParams p;
    p.photons = g_photons;
    slot->paths = trace_photons(slot->scene.mesh, *slot->embree, p).stats.emitted;
  }
  return *slot;
}

void trace(benchmark::State& state, const std::string& spec) {
  Loaded& l = loaded(spec);
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(state.range(0)));
  TraceParams p;
  p.photons = g_photons;
  TraceStats total;
  for (auto _ : state) {
    TraceResult r = trace_photons(l.scene.mesh, *l.embree, p);
    total.stored += r.stats.stored, total.rays += r.stats.rays, total.emitted += r.stats.emitted;
    benchmark::DoNotOptimize(r.photons.data());
  }
  using benchmark::Counter;
  state.counters["photons/s"] = Counter(double(total.stored), Counter::kIsRate);
  state.counters["rays/s"] = Counter(double(total.rays), Counter::kIsRate);
  state.counters["paths/s"] = Counter(double(total.emitted), Counter::kIsRate);
}

// What the bare walk reads per triangle, precomputed.
struct Walk {
  RTCScene scene;
  std::vector<Vec3f> normal;                // per triangle: its polygon's
  std::vector<float> survive;               // per triangle: the largest albedo component
  std::vector<std::array<Vec3f, 3>> light;  // emitting triangles
  std::vector<Vec3f> light_normal;
  std::vector<float> light_cdf;  // by area * (r + g + b) radiance
  float offset;

  explicit Walk(const Loaded& l) : scene(l.embree->handle()) {
    const Mesh& m = l.scene.mesh;
    double total = 0;
    for (size_t t = 0; t < m.triangles.size(); ++t) {
      const uint32_t p = m.triangle_polygon[t];
      normal.push_back(Vec3f(m.normals[p]));
      survive.push_back(m.material_of(p).albedo.max_component());
      const Rgb e = m.material_of(p).emission;
      if (e.is_black()) continue;
      const auto& tri = m.triangles[t];
      const Vec3f a = m.positions[tri[0]], b = m.positions[tri[1]], c = m.positions[tri[2]];
      light.push_back({a, b, c});
      light_normal.push_back(normal.back());
      total += 0.5 * double(length(cross(b - a, c - a))) * (e.r + e.g + e.b);
      light_cdf.push_back(float(total));
    }
    for (float& c : light_cdf) c = float(c / total);
    offset = kRayOffset * float(length(m.bbox_max - m.bbox_min));
  }

  // One path; returns its rays.
  uint32_t path(Rng& rng) const {
    const size_t l = std::min<size_t>(
        size_t(std::upper_bound(light_cdf.begin(), light_cdf.end(), rng.uniform()) -
               light_cdf.begin()),
        light.size() - 1);
    const Vec3f& n0 = light_normal[l];
    Vec3f org = uniform_on_triangle(light[l][0], light[l][1], light[l][2], rng) + n0 * offset;
    Vec3f dir = cosine_direction(n0, rng);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (uint32_t rays = 1; rays <= 101; ++rays) {
      RTCRayHit rh;
      rh.ray.org_x = org.x, rh.ray.org_y = org.y, rh.ray.org_z = org.z;
      rh.ray.dir_x = dir.x, rh.ray.dir_y = dir.y, rh.ray.dir_z = dir.z;
      rh.ray.tnear = 0, rh.ray.tfar = INFINITY, rh.ray.time = 0;
      rh.ray.mask = ~0u, rh.ray.id = 0, rh.ray.flags = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &context, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return rays;
      const uint32_t t = rh.hit.primID;
      if (!(rng.uniform() < survive[t])) return rays;
      const Vec3f side = dot(dir, normal[t]) < 0 ? normal[t] : -normal[t];
      org = org + dir * rh.ray.tfar + side * offset;
      dir = cosine_direction(side, rng);
    }
    return 101;
  }
};

void bare_walk(benchmark::State& state, const std::string& spec) {
  Loaded& l = loaded(spec);
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(state.range(0)));
  const Walk walk(l);
  const uint64_t paths = l.paths;
  constexpr uint64_t kChunk = 4096;
  uint64_t rays = 0, round = 0;
  for (auto _ : state) {
    std::atomic<uint64_t> round_rays{0};
    tbb::parallel_for(uint64_t(0), (paths + kChunk - 1) / kChunk, [&](uint64_t c) {
      Rng rng(round, c);
      uint64_t r = 0;
      for (uint64_t i = c * kChunk; i < std::min(paths, (c + 1) * kChunk); ++i) r += walk.path(rng);
      round_rays += r;
    });
    rays += round_rays, ++round;
  }
  using benchmark::Counter;
  state.counters["paths/s"] = Counter(double(paths * state.iterations()), Counter::kIsRate);
  state.counters["rays/s"] = Counter(double(rays), Counter::kIsRate);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> scenes;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--photons=", 10) == 0)
      g_photons = size_t(std::max(1.0, std::atof(argv[i] + 10)));
    else if (std::strncmp(argv[i], "--scene=", 8) == 0)
      scenes.push_back(argv[i] + 8);
    else
      argv[kept++] = argv[i];
  }
  argc = kept;
  if (scenes.empty()) scenes = {"cornell", "room"};
  for (const std::string& spec : scenes) {
    try {
      loaded(spec);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pmlab-trace-bench: %s\n", e.what());
      return 2;
    }
    for (auto [name, fn] : {std::pair{"Trace/", trace}, {"BareWalk/", bare_walk}})
      benchmark::RegisterBenchmark((name + spec).c_str(), fn, spec)
          ->ArgNames({"threads"})
          ->Arg(1)
          ->Arg(2)
          ->UseRealTime()
          ->MeasureProcessCPUTime()
          ->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
