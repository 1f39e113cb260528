#include "study/dataset.h"

#include <cctype>
#include <stdexcept>

#include "base/enum_names.h"
#include "base/error.h"
#include "base/points_csv.h"
#include "photon/photon_tracer.h"
#include "photon/pipeline.h"
#include "photon/surface_queries.h"

namespace pmlab {

namespace {

const EnumName<SourceKind> kSourceKinds[] = {{SourceKind::random, "random"},
                                             {SourceKind::photons, "photons"},
                                             {SourceKind::surface, "surface"},
                                             {SourceKind::file, "file"}};

// Whether the text before the first ':' reads as a scheme (a word), not as a
// path ("./a:b.csv", "dir/x:1").
bool looks_like_scheme(const std::string& text) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos || colon == 0) return false;
  for (size_t i = 0; i < colon; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (!std::isalnum(c) && c != '-' && c != '_') return false;
  }
  return true;
}

}  // namespace

const char* source_kind_name(SourceKind kind) {
  return enum_name(kSourceKinds, kind);
}

std::optional<SourceKind> parse_source_scheme(const std::string& name) {
  for (const auto& k : kSourceKinds)
    if (k.value != SourceKind::file && name == k.name) return k.value;
  return std::nullopt;
}

PointSource parse_point_source(const std::string& text) {
  PointSource s;
  s.text = text;
  for (SourceKind kind : {SourceKind::random, SourceKind::photons, SourceKind::surface})
    if (std::optional<RandomSource> r = parse_counted_source(text, source_kind_name(kind))) {
      s.kind = kind;
      s.n = r->n;
      s.seed = r->seed;
      return s;
    }
  if (looks_like_scheme(text))
    throw UsageError("'" + text + "': unknown point source '" + text.substr(0, text.find(':')) +
                     ":' (random:N[:seed], photons:N[:seed], surface:N[:seed] or a CSV file; "
                     "./" +
                     text + " names a file)");
  return s;
}

uint64_t default_source_seed(SourceKind kind) {
  switch (kind) {
    case SourceKind::photons:
      return TraceParams{}.seed;
    case SourceKind::surface:
      return kSurfaceQuerySeed;
    default:
      throw std::logic_error("default_source_seed: random:N's default is the caller's");
  }
}

std::unique_ptr<DataScene> load_data_scene(const std::string& spec, const SceneOptions& options) {
  auto s = std::make_unique<DataScene>();
  s->scene = load_scene(spec, options);
  s->embree = std::make_unique<EmbreeScene>(s->scene.mesh);
  return s;
}

std::vector<Vec3f> photon_positions(const DataScene& scene, size_t n, uint64_t seed,
                                    size_t extra_bytes_per_point, const std::string& what) {
  TraceParams trace;
  trace.photons = n;
  trace.seed = seed;
  // The tracer stores a few past n (it stops after the path that reaches n):
  // the first n are the photons of any longer trace with this seed too.
  const TraceResult traced =
      trace_checked(scene.scene, *scene.embree, trace, extra_bytes_per_point, what);
  std::vector<Vec3f> points(n);
  for (size_t i = 0; i < n; ++i) points[i] = traced.photons[i].position;
  return points;
}

std::vector<Vec3f> surface_points(const DataScene& scene, size_t n, uint64_t seed) {
  const std::vector<SurfaceQuery> queries = sample_surface_queries(scene.scene.mesh, n, seed);
  std::vector<Vec3f> points(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) points[i] = queries[i].position;
  return points;
}

std::vector<Vec3f> load_point_source(const PointSource& source, uint64_t default_random_seed,
                                     const DataScene* scene, size_t extra_bytes_per_point,
                                     const std::string& what) {
  if (source.needs_scene() && !scene)
    throw std::logic_error("load_point_source: " + source.text + " without a scene");
  switch (source.kind) {
    case SourceKind::random:
      return random_points(source.n, source.seed.value_or(default_random_seed));
    case SourceKind::photons:
      return photon_positions(*scene, source.n,
                              source.seed.value_or(default_source_seed(source.kind)),
                              extra_bytes_per_point, what.empty() ? source.text : what);
    case SourceKind::surface:
      return surface_points(*scene, source.n,
                            source.seed.value_or(default_source_seed(source.kind)));
    case SourceKind::file:
      break;
  }
  return read_points_csv(source.text);
}

}  // namespace pmlab
