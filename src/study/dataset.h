// Data sets for comparing index back ends: the point sources that pmlab knn's
// --points/--queries and the index sweep's `data`/`query_data` name
// (docs/indexes.md, "Data sets").
//
//   random:N[:seed]   N points uniform in the unit cube (base/points_csv.h)
//   photons:N[:seed]  the positions of the first N stored photons of the
//                     scene, traced as `pmlab trace --photons N --seed seed`
//                     traces them (every other tracer parameter at its
//                     default; seed default: trace's)
//   surface:N[:seed]  N surface points of the scene as the irradiance
//                     estimate's queries are drawn (the scene sweep's
//                     sampler; seed default: the scene sweep's)
//   anything else     a CSV file with x, y, z columns
//
// photons: and surface: points are in the scene's mesh frame (recentred, as
// photon files store them). They need a scene, so this lives in the study
// layer, above the photon pipeline it calls, beside the ground-truth cache
// that scores searches on these sets; the CLI and the sweep kinds share it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "base/vec3.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"

namespace pmlab {

enum class SourceKind { random, photons, surface, file };

// "random", "photons", "surface", "file".
const char* source_kind_name(SourceKind kind);
// The kind of a scheme name ("random", "photons", "surface"); nullopt for
// another text.
std::optional<SourceKind> parse_source_scheme(const std::string& name);

struct PointSource {
  SourceKind kind = SourceKind::file;
  size_t n = 0;                  // N for the generated kinds; 0 for a file (known once read)
  std::optional<uint64_t> seed;  // when given
  std::string text;              // as written (a file's path)

  bool needs_scene() const { return kind == SourceKind::photons || kind == SourceKind::surface; }
};

// Reads a source as above. UsageError naming it for a bad N or seed, and for
// an unknown scheme: text whose part before the first ':' is a word (letters,
// digits, '-', '_') that names none ("./name:1.csv" names a file).
PointSource parse_point_source(const std::string& text);

// The default seeds of photons: (trace's, TraceParams) and surface: (the
// scene sweep's queries, kSurfaceQuerySeed).
uint64_t default_source_seed(SourceKind kind);

// The scene photons: and surface: draw from, with its BVH.
struct DataScene {
  Scene scene;
  std::unique_ptr<EmbreeScene> embree;
};
// load_scene (UsageError for an unknown built-in, InputError for a bad
// file) and its BVH.
std::unique_ptr<DataScene> load_data_scene(const std::string& spec,
                                           const SceneOptions& options = {});

// The positions of the first n stored photons traced with this seed and the
// other TraceParams at their defaults (trace_checked, photon/pipeline.h:
// InputError for a scene that cannot be traced, and with the estimate when n
// photons at sizeof(Photon) + extra_bytes_per_point each do not fit; `what`
// names the request, "--points photons:1000000").
std::vector<Vec3f> photon_positions(const DataScene& scene, size_t n, uint64_t seed,
                                    size_t extra_bytes_per_point, const std::string& what);

// The positions of sample_surface_queries(mesh, n, seed) (photon/surface_queries.h).
std::vector<Vec3f> surface_points(const DataScene& scene, size_t n, uint64_t seed);

// The points of a source; a random: or file source ignores `scene`, the
// others need it (std::logic_error without: callers refuse that first, naming
// their flag). default_random_seed: random:N's seed when none is given (knn's
// points and queries differ). extra_bytes_per_point and what: photon_positions'.
std::vector<Vec3f> load_point_source(const PointSource& source, uint64_t default_random_seed,
                                     const DataScene* scene, size_t extra_bytes_per_point = 0,
                                     const std::string& what = "");

}  // namespace pmlab
