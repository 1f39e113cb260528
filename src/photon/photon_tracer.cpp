#include "photon/photon_tracer.h"

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <memory>

#include "base/enum_names.h"
#include "base/error.h"
#include "base/huge_pages.h"
#include "base/memory_budget.h"
#include "base/progress.h"
#include "base/rng.h"
#include "base/sampling.h"
#include "base/stopwatch.h"
#include "scene/light_sampler.h"
#include "scene/scene.h"

namespace pmlab {

namespace {

// Batches in flight per thread: enough that no thread waits while the
// in-order merge runs, few enough that little is traced past the end.
constexpr size_t kBatchesPerThread = 2;
// The input stage stops issuing when the batches in flight should bring this
// many batches' worth of photons beyond the count; a shortfall costs one more
// short pipeline, an excess is traced for nothing.
constexpr double kIssueMargin = 0.25;

enum class Outcome : uint8_t { absorbed, escaped, depth_capped };

// Where a path's photons end in the vector it stored into, and how it went.
struct PathEnd {
  uint64_t photon_end = 0;
  uint32_t rays = 0;
  Outcome outcome = Outcome::absorbed;
};

// One batch of paths in flight; its vectors are reused from batch to batch.
// A cache line each: two threads filling neighbouring slots would otherwise
// share the line that holds their vectors' end pointers.
struct alignas(64) Batch {
  uint64_t index = 0;  // in issue order
  uint64_t first = 0;  // its paths: first .. first + count - 1
  uint32_t count = 0;
  // Traced when every earlier batch was merged: its photons went straight
  // into the result, up to the path that completes the count (`photons` unused).
  bool direct = false;
  bool merged = false;          // by its trace stage, which found it next in line
  std::vector<Photon> photons;  // unnormalised power
  std::vector<PathEnd> paths;
  // Over all its paths, summed where the batch is traced: the merge, which
  // runs serially, adds these unless the count is completed inside the batch.
  uint64_t rays = 0, escaped = 0, depth_capped = 0;
};

// What a hit reads, per triangle (Embree's primID): one 32-byte record
// instead of the triangle's polygon, then that polygon's normal (double) and
// albedo, and the roulette's max and divisions at every bounce.
struct Surface {
  Vec3f normal;      // the polygon's Newell normal in float, as Hit::normal
  uint32_t polygon;  // Mesh::triangle_polygon
  Rgb weight;        // albedo / survive: a survivor's power factor
  float survive;     // the largest albedo component: the roulette's probability
};
static_assert(sizeof(Surface) == 32);

struct Tracer {
  const Mesh& mesh;
  const EmbreeScene& scene;
  const TraceParams& params;
  LightSampler lights;
  std::vector<Surface> surfaces;  // per triangle
  Rng::Seed seed;
  float offset;

  Tracer(const Mesh& m, const EmbreeScene& s, const TraceParams& p)
      : mesh(m), scene(s), params(p), lights(m), seed(p.seed) {
    surfaces.reserve(mesh.triangles.size());
    for (const uint32_t polygon : mesh.triangle_polygon) {
      const Rgb& rho = mesh.material_of(polygon).albedo;
      const float survive = rho.max_component();
      // Where survive is 0 the weight is never read (no photon survives).
      surfaces.push_back({Vec3f(mesh.normals[polygon]), polygon,
                          Rgb(rho.r / survive, rho.g / survive, rho.b / survive), survive});
    }
    offset = kRayOffset * float(length(mesh.bbox_max - mesh.bbox_min));
  }

  // Inlined into trace_batch, its one caller, whatever GCC's size heuristics
  // decide: out of line its state is spilled around every call (~40
  // instructions a path here).
  [[gnu::always_inline]] PathEnd trace_path(uint64_t index, std::vector<Photon>& out) const {
    Rng rng(seed, index);
    const LightSample light = lights.sample(rng);
    // The photon in flight: its power and direction as they will be stored.
    Photon photon;
    photon.power = light.power;
    photon.direction = cosine_direction(light.normal, rng);
    Vec3f origin = light.point + light.normal * offset;
    const bool store_direct = params.map == MapKind::global;
    const int max_depth = params.max_depth;
    PathEnd end;
    for (int bounce = 0;; ++bounce) {
      ++end.rays;
      TriangleHit hit;
      if (!scene.intersect_triangle(origin, photon.direction, hit)) {
        end.outcome = Outcome::escaped;
        break;
      }
      const Surface& surface = surfaces[hit.triangle];
      photon.position = origin + photon.direction * hit.t;
      photon.polygon = surface.polygon;
      if (bounce > 0 || store_direct) out.push_back(photon);
      if (!(rng.uniform() < surface.survive)) break;  // absorbed
      if (bounce == max_depth) {
        end.outcome = Outcome::depth_capped;
        break;
      }
      photon.power = photon.power * surface.weight;
      // Off the side it arrived at.
      const Vec3f side =
          dot(photon.direction, surface.normal) < 0 ? surface.normal : -surface.normal;
      photon.direction = cosine_direction(side, rng);
      origin = photon.position + side * offset;
    }
    end.photon_end = out.size();
    return end;
  }

  // Stores into `out`, and ends before a path once the photons merged so far
  // (`merged`: all from earlier batches of the run) and this batch's own reach
  // `want`: the path that completes it is behind, and no later one would be
  // taken. `merged` is read again every 32 paths (it is constant for a direct
  // batch).
  void trace_batch(Batch& batch, std::vector<Photon>& out, uint64_t want,
                   const std::atomic<uint64_t>& merged) const {
    const uint64_t first = batch.first, start = out.size();
    auto own_limit = [&] { return want - std::min<uint64_t>(want, merged.load()); };
    batch.paths.resize(batch.count);
    uint64_t rays = 0, escaped = 0, depth_capped = 0, own = 0, limit = own_limit();
    uint32_t i = 0;
    for (; i < batch.count && own < limit; ++i) {
      const PathEnd end = trace_path(first + i, out);
      batch.paths[i] = end;
      own = end.photon_end - start;
      rays += end.rays;
      escaped += end.outcome == Outcome::escaped;
      depth_capped += end.outcome == Outcome::depth_capped;
      if (i % 32 == 31 && !batch.direct) limit = own_limit();
    }
    batch.paths.resize(i);
    batch.rays = rays, batch.escaped = escaped, batch.depth_capped = depth_capped;
  }
};

}  // namespace

namespace {
const EnumName<MapKind> kMapKindNames[] = {{MapKind::indirect, "indirect"},
                                           {MapKind::global, "global"}};
}  // namespace

size_t trace_batches_in_flight() {
  const size_t threads = size_t(std::max(1, tbb::this_task_arena::max_concurrency()));
  return std::max<size_t>(2, kBatchesPerThread * threads);
}

size_t trace_buffer_bytes(const TraceParams& params) {
  const size_t per_path = sizeof(PathEnd) + kPhotonsPerPathEstimate * sizeof(Photon);
  return saturating_bytes(trace_batches_in_flight(), saturating_bytes(params.batch, per_path));
}

const char* map_kind_name(MapKind map) {
  return enum_name(kMapKindNames, map);
}

MapKind parse_map_kind(const std::string& name) {
  if (auto m = enum_value(kMapKindNames, name)) return *m;
  throw ParamError("map", " '" + name + "': expected " + enum_list(kMapKindNames, " or "));
}

void validate(const TraceParams& params) {
  if (params.photons == 0) throw ParamError("photons", " must be at least 1");
  if (params.max_depth < 0)
    throw ParamError("max_depth", " must be >= 0, got " + std::to_string(params.max_depth));
  if (params.batch == 0) throw ParamError("batch", " must be at least 1");
  if (params.max_depth == 0 && params.map == MapKind::indirect)
    throw ParamError("max_depth",
                     " 0 allows no bounce, so the indirect map would stay empty (use --map global "
                     "or --max-depth >= 1)");
}

struct PhotonPaths::Impl {
  TraceParams params;
  Tracer tracer;
  Impl(const Mesh& mesh, const EmbreeScene& scene, const TraceParams& p)
      : params(p), tracer(mesh, scene, params) {}
};

PhotonPaths::PhotonPaths(const Mesh& mesh, const EmbreeScene& scene, const TraceParams& params)
    : impl_(std::make_unique<Impl>(mesh, scene, params)) {
  if (impl_->tracer.lights.empty())
    throw InputError("no emitting polygon: photons need an area light (check_traceable)");
}

PhotonPaths::~PhotonPaths() = default;

PhotonPaths::Run PhotonPaths::trace(uint64_t first, uint64_t end, uint64_t want,
                                    std::vector<Photon>& out, uint64_t barren_paths,
                                    std::vector<PathCounts>* batch_ends, Progress* progress) const {
  const Tracer& tracer = impl_->tracer;
  const TraceParams& params = impl_->params;
  Run run;
  PathCounts& stats = run.counts;
  if (first >= end || want == 0) return run;
  const size_t base = out.size();  // this run's photons start here
  const size_t tokens = trace_batches_in_flight();
  const double batch = params.batch;
  // Tokens leave the in-order merge in the order they entered, at most
  // `tokens` at a time, so token k can use slot k % tokens.
  std::vector<Batch> slots(tokens);

  // Written by the merge, read by the input stage to size what it issues.
  std::atomic<uint64_t> merged_stored{0}, merged_paths{0}, merged_batches{0};
  std::atomic<bool> done{false};
  bool barren = false;
  uint64_t issued = 0;  // batches; the input stage's own

  auto issue = [&](tbb::flow_control& flow) -> Batch* {
    const uint64_t stored = merged_stored, paths = merged_paths;
    if (done || (stored == 0 && paths >= barren_paths)) {
      barren = !done;
      flow.stop();
      return nullptr;
    }
    if (issued * params.batch >= end - first) {  // the whole range is issued
      flow.stop();
      return nullptr;
    }
    // Enough in flight to finish, by the rate seen so far? Then stop this
    // pipeline; if the guess falls short the loop below starts another.
    if (stored > 0) {
      const double rate = double(stored) / double(paths);
      const double in_flight = double(issued - merged_batches) * batch * rate;
      if (double(stored) + in_flight >= double(want) + kIssueMargin * batch * rate) {
        flow.stop();
        return nullptr;
      }
    }
    Batch* b = &slots[issued % tokens];
    b->index = issued;
    b->first = first + issued * params.batch;
    b->count = uint32_t(std::min<uint64_t>(params.batch, end - b->first));
    ++issued;
    return b;
  };
  // In batch order, up to the first path that completes the count: exactly
  // once a batch, when every earlier batch is merged, so never two at once.
  auto merge_batch = [&](Batch& b) {
    if (b.direct) {
      stats.rays += b.rays;
      stats.escaped += b.escaped;
      stats.depth_capped += b.depth_capped;
      stats.paths += b.paths.size();
      const uint64_t stored = out.size() - base;
      if (progress) progress->add(stored - stats.stored);
      stats.stored = stored;
      done = stats.stored >= want || b.first + b.count == end;
    } else {
      size_t take_paths = b.paths.size();
      size_t take_photons = b.photons.size();
      if (stats.stored + take_photons < want) {
        stats.rays += b.rays;
        stats.escaped += b.escaped;
        stats.depth_capped += b.depth_capped;
        done = b.first + b.count == end;
      } else {
        take_paths = 0;
        while (stats.stored + b.paths[take_paths].photon_end < want) ++take_paths;
        take_photons = size_t(b.paths[take_paths++].photon_end);
        done = true;
        for (size_t i = 0; i < take_paths; ++i) {
          const PathEnd& p = b.paths[i];
          stats.rays += p.rays;
          stats.escaped += p.outcome == Outcome::escaped;
          stats.depth_capped += p.outcome == Outcome::depth_capped;
        }
      }
      stats.paths += take_paths;
      stats.stored += take_photons;
      out.insert(out.end(), b.photons.begin(), b.photons.begin() + long(take_photons));
      if (progress) progress->add(take_photons);
    }
    if (batch_ends) batch_ends->push_back(stats);
    merged_paths = stats.paths;
    merged_stored = stats.stored;
    b.merged = true;
    ++merged_batches;  // last: the next batch may merge from here on
  };
  auto trace = [&](Batch* b) {
    // Every earlier batch merged? Then nothing else touches `out` until
    // this one is merged, and the count merged is exact: the batch stores
    // straight into `out` (no copy) and stops at the path that completes
    // the count. On one thread every batch does. The others stop once the
    // count is certain to be complete before them (a batch still tracing
    // when an earlier one completes it).
    b->direct = merged_batches == b->index;
    b->merged = false;
    if (!b->direct) b->photons.clear();
    tracer.trace_batch(*b, b->direct ? out : b->photons, want, merged_stored);
    // Next in line by now? Then it merges here, its photons copied from this
    // thread's cache, rather than in the serial merge stage.
    if (!done && merged_batches == b->index) merge_batch(*b);
    return b;
  };
  auto merge = [&](Batch* b) {
    if (!done && !b->merged) merge_batch(*b);
  };

  while (!done) {
    tbb::parallel_pipeline(
        tokens, tbb::make_filter<void, Batch*>(tbb::filter_mode::serial_in_order, issue) &
                    tbb::make_filter<Batch*, Batch*>(tbb::filter_mode::parallel, trace) &
                    tbb::make_filter<Batch*, void>(tbb::filter_mode::serial_in_order, merge));
    if (barren) {
      run.barren = true;
      break;
    }
  }
  return run;
}

std::string barren_message(uint64_t paths, MapKind map) {
  return "no photon stored after " + std::to_string(paths) +
         " paths: do the lights face any surface?" +
         (map == MapKind::indirect
              ? " (--map indirect needs a bounce; --map global keeps direct hits)"
              : "");
}

void normalise_powers(Photon* begin, Photon* end, uint64_t emitted) {
  const double scale = 1.0 / double(emitted);
  for (Photon* p = begin; p != end; ++p)
    p->power = Rgb(float(p->power.r * scale), float(p->power.g * scale), float(p->power.b * scale));
}

void add_powers(const Photon* begin, const Photon* end, double sum[3]) {
  for (const Photon* p = begin; p != end; ++p)
    sum[0] += p->power.r, sum[1] += p->power.g, sum[2] += p->power.b;
}

TraceResult trace_photons(const Mesh& mesh, const EmbreeScene& scene, const TraceParams& params) {
  validate(params);
  Stopwatch clock;
  const PhotonPaths paths(mesh, scene, params);

  TraceResult result;
  TraceStats& stats = result.stats;
  // A path stores at most max_depth + 1 photons, so this is enough.
  result.photons.reserve(params.photons + size_t(params.max_depth) + 1);
  advise_huge_pages(result.photons.data(), result.photons.capacity() * sizeof(Photon));
  Progress progress("trace", params.photons, "photons");
  const PhotonPaths::Run run = paths.trace(0, UINT64_MAX, params.photons, result.photons,
                                           kMaxBarrenPaths, nullptr, &progress);
  if (run.barren) throw InputError(barren_message(run.counts.paths, params.map));
  progress.finish();
  stats.emitted = run.counts.paths;
  stats.stored = run.counts.stored;
  stats.rays = run.counts.rays;
  stats.escaped = run.counts.escaped;
  stats.depth_capped = run.counts.depth_capped;

  // Power normalisation, now that emitted is known; stored power in double.
  Photon* const photons = result.photons.data();
  normalise_powers(photons, photons + result.photons.size(), stats.emitted);
  double sum[3] = {0, 0, 0};
  add_powers(photons, photons + result.photons.size(), sum);
  stats.stored_power = Rgb(float(sum[0]), float(sum[1]), float(sum[2]));
  stats.emitted_power = emitted_power(mesh);
  stats.seconds = clock.seconds();
  return result;
}

}  // namespace pmlab
