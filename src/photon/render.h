// The renderer: a pinhole camera, direct light from the area lights by shadow
// rays, indirect diffuse light from an irradiance lookup (the photon maps,
// precomputed or not) or by final gathering over it, and two views that show
// what the partitioner did (the paper's Figures 3 and 4).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "base/image.h"
#include "base/rgb.h"
#include "base/vec3.h"
#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "scene/mesh.h"

namespace pmlab {

enum class Show {
  shaded,      // the rendered radiance
  partitions,  // every polygon flat in the colour of its photon map (Figure 4)
  wireframe,   // shaded, with the polygons' edges drawn black (Figure 3)
};

// Field names are the CLI flags: --width --height --samples --light-samples
// --final-gather --seed --show --exposure.
struct RenderParams {
  int width = 512, height = 384;
  int samples = 4;        // jittered camera rays per pixel (partitions: one, at the centre)
  int light_samples = 4;  // shadow rays per camera hit (0: no direct light)
  int final_gather = 0;   // gather rays per camera hit; 0 uses the lookup at the hit directly
  uint64_t seed = 1;
  Show show = Show::shaded;
  float exposure = 1;  // PNG output only: the radiance is scaled before sRGB encoding
};

// ParamError naming the parameter for a size below 1 or above 16384 (or more than
// 2^26 pixels), samples < 1, light_samples or final_gather < 0, or an
// exposure that is not a positive finite number.
void check_render_params(const RenderParams& params);

// The exposure to write the image with: params.exposure, but 1 for
// Show::partitions, whose flat colours are display values in [0, 1].
float image_exposure(const RenderParams& params);

// "shaded", "partitions", "wireframe"; parse_show throws ParamError naming show.
Show parse_show(const std::string& text);
const char* show_name(Show show);

// A point on a surface as the irradiance lookup sees it.
struct SurfacePoint {
  Vec3f position;    // in the mesh's (recentred) frame
  Vec3f normal;      // unit; the polygon's normal flipped to the side the ray came from
  uint32_t polygon;  // index into Mesh::polygons
};

// Indirect irradiance E (W/m^2, arriving on the side `normal` points to).
// Called from many threads at once: it must be thread-safe, and deterministic
// for the image to be.
using IrradianceLookup = std::function<Rgb(const SurfacePoint&)>;

// The flat colour of a photon map id in Show::partitions: well spread hues,
// distinct for distinct ids in practice; black for -1 (no map).
Rgb map_colour(int32_t id);

// Renders the scene as the camera (world coordinates) sees it. Radiance at
// the first hit x: Le (front side only) + rho/pi * (E_direct + E_indirect),
// with E_indirect = indirect(x), or with final_gather = N, pi times the mean
// over N cosine-distributed rays of the radiance rho/pi * (E_direct(y), one
// shadow ray, + indirect(y)) leaving the point y they hit (its emission is
// direct light at x, already counted). A polygon seen from behind shades with
// its albedo and the normal on the viewer's side. Rays that miss are black.
// `map_of_polygon` (per polygon, -1 for none; empty: all -1) is read by
// Show::partitions only. The same image for a seed whatever the thread count
// (one random stream per pixel); a progress bar counts rows. Throws what
// check_render_params throws, and std::invalid_argument when map_of_polygon
// is neither empty nor one per polygon.
// render()'s pixels one at a time, for a driver that splits the image (the
// distributed render, photon/distributed_render.h): pixel (x, y) depends on
// the lookup's answers alone, and calls it in the same sequence whatever
// the answers (they are only summed into the radiance), so a first pass can
// record the lookups and a second answer them from a list.
class PixelRenderer {
 public:
  // Throws what render() throws for its parameters. The arguments must outlive this.
  PixelRenderer(const Mesh& mesh, const EmbreeScene& scene, const Camera& camera,
                const RenderParams& params, const std::vector<int32_t>& map_of_polygon);
  ~PixelRenderer();
  // Thread-safe when `indirect` is.
  Rgb pixel(int x, int y, const IrradianceLookup& indirect) const;

 private:
  struct Renderer;
  std::unique_ptr<Renderer> r_;
};

Image render(const Mesh& mesh, const EmbreeScene& scene, const Camera& camera,
             const RenderParams& params, const IrradianceLookup& indirect,
             const std::vector<int32_t>& map_of_polygon);

}  // namespace pmlab
