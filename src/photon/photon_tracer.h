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
// thread count, the timing and `batch`.
//
// Self-intersection: a ray leaves a surface from the hit point moved by
// kRayOffset * (bounding-box diagonal) along the normal of the side it
// leaves, so that it cannot hit its own polygon again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/rgb.h"
#include "photon/photon.h"
#include "scene/embree_scene.h"
#include "scene/mesh.h"

namespace pmlab {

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
