// The photon tracer: photons leave the area lights, bounce diffusely with
// Russian roulette and are stored where they land (docs/pipeline.md,
// "Tracer").
//
// Paths: a light is chosen with probability proportional to its power (the
// sum of its RGB channels), a point uniformly by area on it, a direction
// cosine-distributed about its front (Newell) normal. At each hit the photon
// is stored (after at least one diffuse bounce; MapKind::global also keeps
// the first hit), then survives with probability p = the largest albedo
// component, its power scaled by albedo / p, and bounces cosine-distributed
// off the side it arrived at. A path that survives max_depth bounces is cut
// (depth_capped); one whose ray leaves the scene has escaped.
//
// Power: a path starts with (its light's power / the light's selection
// probability) / emitted, emitted being the number of paths traced, so the
// stored powers estimate the flux arriving on the surfaces.
//
// Determinism: path i draws from its own stream Rng(seed, i). Paths run in
// batches of `batch` through a TBB pipeline: batches are traced in parallel
// (a few per thread in flight, their buffers reused) and merged in batch
// order, and tracing stops after the first path at which at least `photons`
// are stored. A batch traced when every earlier one is merged (on one
// thread, every batch) stores straight into the result and stops at that
// path itself; the others store into their own buffer, which the merge
// copies. The input stage stops issuing batches when those in flight should
// complete the count at the stored-per-path rate seen so far (another
// pipeline follows if they fall short), so little is traced past the end.
// The photons, emitted and every count are therefore the same whatever the
// thread count, the timing and `batch`. That pipeline is PhotonPaths::trace,
// for any range of paths: trace_photons runs it once from path 0, the
// distributed tracer (distributed_trace.h) on each rank's pieces.
//
// Self-intersection: a ray leaves a surface from the hit point moved by
// kRayOffset * (bounding-box diagonal) along the normal of the side it
// leaves, so that it cannot hit its own polygon again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/rgb.h"
#include "photon/photon.h"
#include "scene/embree_scene.h"
#include "scene/mesh.h"

namespace pmlab {

class Progress;

enum class MapKind { indirect, global };

// Field names are the parameters' (the CLI flags --photons, --seed, --map, --max-depth, --batch).
struct TraceParams {
  size_t photons = 100000;  // stored photons wanted (at least 1)
  uint64_t seed = 1;
  MapKind map = MapKind::indirect;
  int max_depth = 100;    // diffuse bounces before a path is cut (>= 0; >= 1 for indirect)
  uint32_t batch = 1024;  // paths per batch (>= 1); changes the speed, not the photons
};

struct TraceStats {
  uint64_t emitted = 0;       // paths traced
  uint64_t stored = 0;        // photons stored
  uint64_t rays = 0;          // intersect calls
  uint64_t depth_capped = 0;  // paths cut by max_depth
  uint64_t escaped = 0;       // paths whose last ray hit nothing
  Rgb emitted_power;          // W: the scene's lights
  Rgb stored_power;           // W: the sum of the stored photons' powers
  double seconds = 0;         // wall time of the tracing
};

struct TraceResult {
  std::vector<Photon> photons;  // in path order
  TraceStats stats;
};

// Distance a ray origin is pushed off its surface, relative to the mesh's
// bounding-box diagonal.
constexpr float kRayOffset = 1e-5f;

// "indirect" / "global"; parse_map_kind throws ParamError naming map.
const char* map_kind_name(MapKind map);
MapKind parse_map_kind(const std::string& name);

// Throws ParamError naming the parameter for photons = 0, max_depth < 0, batch = 0,
// or max_depth = 0 with the indirect map (nothing could be stored).
void validate(const TraceParams& params);

// Traces until at least params.photons are stored. The scene must have passed
// check_traceable (scene.h): some emitter and no albedo above 1. Throws
// UsageError for bad params, InputError when nothing at all is stored after
// kMaxBarrenPaths paths (lights facing away from everything, say).
TraceResult trace_photons(const Mesh& mesh, const EmbreeScene& scene, const TraceParams& params);

constexpr uint64_t kMaxBarrenPaths = 1000000;

// The InputError's message when no photon is stored after `paths` paths.
std::string barren_message(uint64_t paths, MapKind map);

// The tracer's machinery, shared by trace_photons and the distributed tracer
// (distributed_trace.h), which traces ranges of paths on each rank.

// The counts of a run of consecutive paths.
struct PathCounts {
  uint64_t paths = 0, stored = 0, rays = 0, escaped = 0, depth_capped = 0;
};

class PhotonPaths {
 public:
  // InputError when the mesh has no emitting polygon.
  PhotonPaths(const Mesh& mesh, const EmbreeScene& scene, const TraceParams& params);
  ~PhotonPaths();

  struct Run {
    PathCounts counts;    // of the paths taken, from `first`
    bool barren = false;  // stopped: nothing stored after barren_paths paths
  };
  // Traces paths first, first + 1, ... (before `end`) in batches of
  // params.batch through the TBB pipeline and appends their photons
  // (unnormalised power) in path order to `out`, up to the first path at
  // which `want` photons are stored by this run, or to `end`. batch_ends
  // (may be null) receives the counts so far after each batch, so that a
  // count can be cut inside one batch later by tracing that batch again.
  // progress (may be null) counts the photons stored.
  Run trace(uint64_t first, uint64_t end, uint64_t want, std::vector<Photon>& out,
            uint64_t barren_paths, std::vector<PathCounts>* batch_ends, Progress* progress) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Scales the powers by 1 / emitted (in double, rounded to float), and adds
// them to sum in order, as trace_photons does for stored_power.
void normalise_powers(Photon* begin, Photon* end, uint64_t emitted);
void add_powers(const Photon* begin, const Photon* end, double sum[3]);

// Batches the tracer keeps in flight under the current TBB arena: a few per
// thread that can run (this_task_arena::max_concurrency, which TBB caps at
// the machine's cores whatever max_allowed_parallelism asks for).
size_t trace_batches_in_flight();

// The tracer's own buffers beyond the photons it returns: each batch in
// flight holds `batch` path ends and their photons, counted at
// kPhotonsPerPathEstimate each (the built-in scenes store one to three
// photons per path; a batch's vectors keep their capacity).
constexpr size_t kPhotonsPerPathEstimate = 4;
size_t trace_buffer_bytes(const TraceParams& params);

}  // namespace pmlab
