// pmlab reference: path-traced reference solutions (reference.h), cached on
// disk (reference_cache.h). With --queries, the indirect irradiance at
// surface points, the reference CSV (accuracy/reference_file.h): the query
// columns plus e_r,e_g,e_b,se_r,se_g,se_b,scene_id. With
// --image, a full path-traced image comparable to pmlab render's.
#include <filesystem>
#include <functional>
#include <iostream>
#include <optional>

#include "accuracy/reference.h"
#include "accuracy/reference_cache.h"
#include "accuracy/reference_file.h"
#include "base/atomic_file.h"
#include "base/error.h"
#include "base/image.h"
#include "base/memory_budget.h"
#include "base/stopwatch.h"
#include "cli/cli_common.h"
#include "cli/integer_option.h"
#include "photon/render.h"
#include "photon/surface_queries.h"
#include "scene/embree_scene.h"

namespace pmlab::cli {

namespace {

struct ReferenceArgs {
  SceneArgs scene;
  ReferenceParams params;
  std::string queries, out, image, camera, cache_dir, strategy = "mis";
  RenderParams render;  // --width, --height, --exposure
  bool no_cache = false;
};

// A query file in memory: each field a string (32 B, and its text beyond
// 15 characters), its row's vector, the query and its value and standard
// error, about 8 times the file's bytes for rows of short numbers.
constexpr size_t kQueryFileMemoryFactor = 8;

// Refuses (InputError) what cannot fit, before the scene is loaded: the image
// and the value and standard error of each pixel, or the query file.
void check_reference_memory(const ReferenceArgs& a) {
  if (!a.image.empty()) {
    const size_t extra = 2 * sizeof(Rgb);  // value and standard error
    check_memory(image_bytes(a.render.width, a.render.height, extra),
                 "--width " + std::to_string(a.render.width) + " --height " +
                     std::to_string(a.render.height),
                 std::to_string(image_bytes(1, 1, extra)) + " B per pixel");
    return;
  }
  std::error_code error;
  const uintmax_t size = std::filesystem::file_size(a.queries, error);
  if (error) return;  // the reader says what is wrong with it
  check_memory(saturating_bytes(size_t(size), kQueryFileMemoryFactor),
               "--queries " + a.queries + " (" + format_bytes(double(size)) + ")",
               std::to_string(kQueryFileMemoryFactor) + " B per byte of the file");
}

// Usage errors before any work (exit 2).
void check_usage(ReferenceArgs& a) {
  a.params.strategy = parse_strategy(a.strategy);
  validate(a.params);
  if (a.image.empty() == a.queries.empty())
    throw UsageError("give --queries Q.csv with --out R.csv, or --image OUT.pfm|.png");
  if (!a.queries.empty() && a.out.empty()) throw UsageError("--queries needs --out R.csv");
  if (!a.queries.empty() && a.params.paths < 2)
    throw UsageError("--paths must be at least 2 with --queries: a standard error needs two");
  if (!a.image.empty() && !a.out.empty())
    throw UsageError("--out is for --queries; --image names the image file");
  if (!a.image.empty()) {
    check_image_extension(a.image, "--image");
    check_render_params(a.render);
  }
}

std::string cache_dir(const ReferenceArgs& a) {
  if (a.no_cache) return "";
  return a.cache_dir.empty() ? default_reference_cache_dir() : a.cache_dir;
}

// The cached result for key, or a new one (stored).
ReferenceResult cached(const ReferenceCache& cache, const ReferenceKey& key, CacheStatus& status,
                       const std::function<ReferenceResult()>& compute) {
  if (std::optional<ReferenceResult> r = cache.load(key, status)) return *r;
  ReferenceResult r = compute();
  cache.store(key, r);
  return r;
}

// Median and largest relative standard error over the values (NaN ones, from
// a single path, make both JSON null).
void se_figures(const ReferenceResult& r, Json& j) {
  const std::optional<RelativeSeSummary> s = relative_se_summary(r);
  j["median_rel_se"] = s ? Json(s->median) : Json(nullptr);
  j["max_rel_se"] = s ? Json(s->max) : Json(nullptr);
}

Image to_image(const ReferenceResult& r, int width, int height) {
  Image image(width, height);
  image.pixels = r.value;
  return image;
}

void run(ReferenceArgs& a, const OutputArgs& out) {
  Stopwatch total;
  ThreadLimit limit(out.threads);
  check_usage(a);
  check_reference_memory(a);
  std::vector<NamedPath> inputs = scene_inputs(a.scene);
  inputs.push_back({"--queries", a.queries});
  check_outputs_are_not_inputs({{"--out", a.out}, {"--image", a.image}}, inputs);
  const bool points = a.image.empty();
  Json time_s = Json::object();

  Stopwatch load;
  Scene scene = load_scene(a.scene.scene, a.scene.options());
  print_warnings(scene.warnings);
  check_traceable(scene);
  const Mesh& mesh = scene.mesh;
  EmbreeScene embree(mesh);
  Camera camera = default_camera(scene);
  if (!points && !a.camera.empty()) camera = parse_camera(a.camera, camera);
  // An unwritable output fails before the work; nothing is written on failure.
  std::optional<AtomicFile> file;
  if (points)
    file.emplace(a.out);
  else
    check_writable(a.image);
  std::optional<SurfaceQueryFile> queries;
  if (points) queries = read_surface_queries(a.queries, mesh, embree, reference_value_columns());
  time_s["load"] = load.seconds();

  const ReferenceCache cache(cache_dir(a));
  const ReferenceKey key = points
                               ? points_key(mesh, queries->queries, queries->rows, a.params)
                               : image_key(mesh, camera, a.render.width, a.render.height, a.params);
  CacheStatus status = CacheStatus::off;
  Stopwatch work;
  const ReferenceResult r = cached(cache, key, status, [&] {
    return points
               ? reference_irradiance(mesh, embree, queries->queries, a.params)
               : reference_image(mesh, embree, camera, a.render.width, a.render.height, a.params);
  });
  time_s[points ? "estimate" : "render"] = work.seconds();
  if (points) {
    write_reference_csv(file->stream(), *queries, r.value, r.se, scene_id(mesh));
    file->commit();
  } else
    write_image(a.image, to_image(r, a.render.width, a.render.height), a.render.exposure);

  Json j;
  j["command"] = "reference";
  j["threads"] = limit.threads();
  j["scene"] = scene.source;
  if (points) {
    j["points"] = r.value.size();
    j["out"] = a.out;
  } else {
    j["width"] = a.render.width;
    j["height"] = a.render.height;
    j["image"] = a.image;
  }
  j["paths"] = a.params.paths;
  j["seed"] = a.params.seed;
  j["max_depth"] = a.params.max_depth;
  j["strategy"] = strategy_name(a.params.strategy);
  // The computation's figures (on a hit, as recorded when it was computed).
  j["rays"] = r.stats.rays;
  j["depth_capped"] = r.stats.depth_capped;
  j["seconds"] = r.stats.seconds;
  j[points ? "points_per_s" : "pixels_per_s"] =
      r.stats.seconds > 0 ? double(r.value.size()) / r.stats.seconds : 0.0;
  se_figures(r, j);
  j["cache"] = cache_status_name(status);
  j["cache_path"] = cache.path(key);
  j["key"] = key.hex;
  time_s["total"] = total.seconds();
  j["time_s"] = time_s;
  if (out.json) return print_json(j);
  std::cout << r.value.size() << (points ? " points" : " pixels") << " x " << a.params.paths
            << " paths -> " << (points ? a.out : a.image) << " (cache " << cache_status_name(status)
            << ", " << r.stats.seconds << " s computing, median "
            << "relative se " << j["median_rel_se"].dump() << ")\n";
}

}  // namespace

void add_reference_command(CLI::App& app) {
  auto args = std::make_shared<ReferenceArgs>();
  auto out = std::make_shared<OutputArgs>();
  CLI::App* cmd = app.add_subcommand(
      "reference",
      "Path-traced reference: indirect irradiance at surface points, or a full image (cached)");
  add_scene_args(*cmd, args->scene);
  ReferenceParams& p = args->params;
  add_integer_option(*cmd, "--paths", p.paths, "Paths per point (--image: per pixel), at least 1")
      ->required();
  add_integer_option(*cmd, "--seed", p.seed, "Random seed");
  add_integer_option(*cmd, "--max-depth", p.max_depth,
                     "Path vertices after the point (bounces of the light) before a path is cut");
  cmd->add_option("--strategy", args->strategy,
                  "Direct light at path vertices: mis (light and cosine sampling, power "
                  "heuristic), light or cosine (one alone: for checking)");
  cmd->add_option("--queries", args->queries,
                  "Surface query CSV: x,y,z,nx,ny,nz,face (face -1: found along -n); extra "
                  "columns are carried through");
  cmd->add_option("--out", args->out,
                  "Reference CSV: the query columns + e_r,e_g,e_b,se_r,se_g,se_b");
  cmd->add_option("--image", args->image,
                  "Render a path-traced image instead: .png (sRGB) or .pfm (linear)");
  RenderParams& r = args->render;
  add_integer_option(*cmd, "--width", r.width, "--image: width in pixels");
  add_integer_option(*cmd, "--height", r.height, "--image: height in pixels");
  cmd->add_option("--exposure", r.exposure, "--image PNG: scale the radiance by this before sRGB");
  cmd->add_option("--camera", args->camera,
                  "--image: eye=x,y,z;look=x,y,z;up=x,y,z;fov=deg (any subset; the rest from the "
                  "scene)");
  cmd->add_flag("--no-cache", args->no_cache, "Neither read nor write the reference cache");
  cmd->add_option("--cache-dir", args->cache_dir,
                  "The cache directory (default: $XDG_CACHE_HOME/pmlab/references, else "
                  "$HOME/.cache/pmlab/references)");
  add_output_args(*cmd, *out);
  cmd->callback([args, out] { run(*args, *out); });
}

}  // namespace pmlab::cli
