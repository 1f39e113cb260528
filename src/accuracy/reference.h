// Reference solutions by Monte Carlo path tracing, independent of the photon
// maps: the indirect irradiance at surface points (what the indirect photon
// map estimates) and full path-traced images (what pmlab render approximates).
//
// Indirect irradiance at x with normal n: E_ind(x) = integral over the
// hemisphere of n of L_i(x, w) cos dw, where L_i leaves out the light the
// first surface hit emits itself: only light reflected at least once counts
// (light reflected off an emitter does count). A path starts with a
// cosine-distributed direction about n (estimate pi * L). At every vertex y
// (two-sided diffuse: the normal of the side the ray arrived at, as the
// photon tracer) the light is sampled (next-event estimation, LightSampler)
// and a cosine-distributed direction continues the path; a continuation ray
// that hits an emitter's front side adds its radiance. The two estimates of
// direct light at y are combined by the power heuristic (Veach): light
// sampling alone has unbounded variance near an emitter's edges, cosine
// sampling alone is noisy for small lights. Russian roulette after each
// vertex with survival p = the largest albedo component (throughput scaled
// by albedo / p, as the tracer); a path is cut after max_depth vertices
// (counted), so light of up to max_depth bounces reaches x.
//
// Images: per pixel, jittered camera rays; the radiance of the first hit is
// its emission (front side) plus the same path-traced reflected radiance.
//
// Every figure comes with its standard error: per point (pixel) the mean and
// the sample variance per channel over its paths, se = sqrt(var / N) (NaN for
// N = 1). Point i draws all of its paths from the stream Rng(seed, i) (pixel
// y * width + x), so results are the same whatever the thread count.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "base/rgb.h"
#include "photon/irradiance.h"
#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "scene/mesh.h"

namespace pmlab {

// How direct light at a path vertex is found: light sampling and cosine
// sampling weighted by the power heuristic (mis), or one of them alone. All
// three agree in expectation (the MIS weights sum to one); the single ones
// are there to check that, and are noisier.
enum class ReferenceStrategy { mis, light, cosine };
ReferenceStrategy parse_strategy(const std::string& text);  // ParamError naming strategy
const char* strategy_name(ReferenceStrategy strategy);

// Field names are the parameters a ParamError names (pmlab reference sets
// them with --paths, --seed, --max-depth, --strategy).
struct ReferenceParams {
  uint64_t paths = 1024;  // per point (images: per pixel), >= 1
  uint64_t seed = 1;
  int max_depth = 100;  // path vertices after x (bounces of the light), >= 1; as TraceParams
  ReferenceStrategy strategy = ReferenceStrategy::mis;
};

// ParamError naming paths or max_depth.
void validate(const ReferenceParams& params);

struct ReferenceStats {
  uint64_t rays = 0;          // intersect and occlusion calls
  uint64_t depth_capped = 0;  // paths cut by max_depth
  double seconds = 0;         // wall time of the computation
};

struct ReferenceResult {
  std::vector<Rgb> value;  // per point, or per pixel row-major, top row first
  std::vector<Rgb> se;     // standard error of each value, per channel
  ReferenceStats stats;
};

// E_ind at each query (W / m^2 in scene units, as pmlab irradiance). The
// scene must have passed check_traceable. A progress bar counts points.
ReferenceResult reference_irradiance(const Mesh& mesh, const EmbreeScene& scene,
                                     const std::vector<SurfaceQuery>& queries,
                                     const ReferenceParams& params);

// The radiance image (params.paths camera rays per pixel), with pmlab
// render's camera conventions. Sizes as check_render_params allows.
ReferenceResult reference_image(const Mesh& mesh, const EmbreeScene& scene, const Camera& camera,
                                int width, int height, const ReferenceParams& params);

// The largest relative standard error of a value over its channels
// (se / value; channels of value 0 are left out, and a value black in every
// channel gives 0). NaN when se is.
double relative_se(const Rgb& value, const Rgb& se);

// The median and the largest relative_se over a result's values: nullopt
// when there are none or one is NaN (a single path).
struct RelativeSeSummary {
  double median = 0, max = 0;
};
std::optional<RelativeSeSummary> relative_se_summary(const ReferenceResult& result);

}  // namespace pmlab
