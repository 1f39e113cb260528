#include "photon/render.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "base/enum_names.h"
#include "base/error.h"
#include "base/progress.h"
#include "base/rng.h"
#include "base/sampling.h"
#include "photon/direct_light.h"
#include "scene/light_sampler.h"

namespace pmlab {

namespace {

constexpr float kPi = 3.14159265358979323846f;
// Shadow and gather rays start this far (relative to the scene's bounding-box
// diagonal) off the surface: about 1000 float ulps at the scene's extent.
constexpr double kRayOffset = 1e-4;
constexpr int kMaxSide = 16384;
constexpr long kMaxPixels = 1L << 26;

// Whether the ray from the eye along `dir` passes within half a pixel of an
// edge of `polygon` (the hit point x is on it): the angle between the ray and
// the plane through the eye and the edge, or to the nearer endpoint beyond
// the edge's ends.
bool near_edge(const Mesh& mesh, uint32_t polygon, const Vec3f& eye, const Vec3f& x,
               const Vec3f& dir, double half_pixel) {
  const Polygon& poly = mesh.polygons[polygon];
  Vec3d e(eye), d(dir), p(x);
  double limit = std::sin(half_pixel);
  for (uint32_t i = 0; i < poly.count; ++i) {
    Vec3d a(mesh.positions[mesh.indices[poly.first + i]]);
    Vec3d b(mesh.positions[mesh.indices[poly.first + (i + 1) % poly.count]]);
    Vec3d ab = b - a;
    double len2 = length_squared(ab);
    double s = len2 > 0 ? dot(p - a, ab) / len2 : 0;
    Vec3d m = cross(a - e, b - e);
    double mlen = length(m);
    double sine;
    if (s >= 0 && s <= 1 && mlen > 0) {
      sine = std::fabs(dot(d, m)) / mlen;
    } else {
      Vec3d c = normalize((s < 0.5 ? a : b) - e);
      sine = length(cross(d, c));
    }
    if (sine < limit) return true;
  }
  return false;
}

}  // namespace

struct PixelRenderer::Renderer {
  const Mesh& mesh;
  const EmbreeScene& scene;
  const RenderParams params;
  const std::vector<int32_t>& map_of_polygon;
  CameraRays rays;
  LightSampler lights;
  float offset;

  static Rgb lookup(const IrradianceLookup& indirect, const SurfacePoint& sp) {
    return indirect ? indirect(sp) : Rgb();
  }

  Rgb direct(const Vec3f& x, const Vec3f& n, int count, Rng& rng) const {
    if (lights.empty() || count <= 0) return {};
    Rgb sum;
    for (int i = 0; i < count; ++i)
      sum += sample_direct_light(lights, scene, x, n, offset, rng).irradiance;
    return sum * (1.0f / count);
  }

  Rgb gather(const Vec3f& x, const Vec3f& n, Rng& rng, const IrradianceLookup& indirect) const {
    Rgb sum;
    Vec3f from = x + n * offset;
    for (int i = 0; i < params.final_gather; ++i) {
      Vec3f dir = cosine_direction(n, rng);
      auto hit = scene.intersect(from, dir);
      if (!hit) continue;
      Vec3f ny = dot(hit->normal, dir) < 0 ? hit->normal : -hit->normal;
      Rgb e = direct(hit->point, ny, 1, rng) + lookup(indirect, {hit->point, ny, hit->polygon});
      sum += mesh.material_of(hit->polygon).albedo * e;  // pi * rho/pi * E
    }
    return sum * (1.0f / params.final_gather);
  }

  Rgb shade(const Vec3f& dir, Rng& rng, const IrradianceLookup& indirect) const {
    auto hit = scene.intersect(rays.origin(), dir);
    if (!hit) return {};
    const Material& material = mesh.material_of(hit->polygon);
    bool front = dot(hit->normal, dir) < 0;
    Vec3f n = front ? hit->normal : -hit->normal;
    Rgb e = direct(hit->point, n, params.light_samples, rng);
    e += params.final_gather > 0 ? gather(hit->point, n, rng, indirect)
                                 : lookup(indirect, {hit->point, n, hit->polygon});
    Rgb radiance = material.albedo * e * (1 / kPi);
    if (front) radiance += material.emission;
    if (params.show == Show::wireframe &&
        near_edge(mesh, hit->polygon, rays.origin(), hit->point, dir, rays.pixel_angle() / 2))
      return {};
    return radiance;
  }

  Rgb partition_colour(int x, int y) const {
    auto hit = scene.intersect(rays.origin(), rays.direction(x + 0.5, y + 0.5));
    if (!hit || map_of_polygon.empty()) return {};
    return map_colour(map_of_polygon[hit->polygon]);
  }

  Rgb pixel(int x, int y, const IrradianceLookup& indirect) const {
    if (params.show == Show::partitions) return partition_colour(x, y);
    Rng rng(params.seed, uint64_t(y) * params.width + x);
    Rgb sum;
    for (int s = 0; s < params.samples; ++s) {
      float jx = rng.uniform(), jy = rng.uniform();
      sum += shade(rays.direction(x + jx, y + jy), rng, indirect);
    }
    return sum * (1.0f / params.samples);
  }
};

namespace {

void require(bool ok, const std::string& param, const std::string& what, double value) {
  if (!ok) {
    std::string v = std::to_string(value);
    if (value == std::floor(value) && std::fabs(value) < 1e15) v = std::to_string(long(value));
    throw ParamError(param, " " + v + ": " + what);
  }
}

}  // namespace

void check_render_params(const RenderParams& p) {
  std::string side = "must be in [1, " + std::to_string(kMaxSide) + "]";
  require(p.width >= 1 && p.width <= kMaxSide, "width", side, p.width);
  require(p.height >= 1 && p.height <= kMaxSide, "height", side, p.height);
  require(long(p.width) * p.height <= kMaxPixels, "width",
          "times --height must be at most " + std::to_string(kMaxPixels) + " pixels", p.width);
  require(p.samples >= 1, "samples", "must be at least 1", p.samples);
  require(p.light_samples >= 0, "light_samples", "must be at least 0", p.light_samples);
  require(p.final_gather >= 0, "final_gather", "must be at least 0", p.final_gather);
  require(std::isfinite(p.exposure) && p.exposure > 0, "exposure",
          "must be a positive finite number", p.exposure);
}

float image_exposure(const RenderParams& params) {
  return params.show == Show::partitions ? 1.0f : params.exposure;
}

namespace {
const EnumName<Show> kShowNames[] = {
    {Show::shaded, "shaded"}, {Show::partitions, "partitions"}, {Show::wireframe, "wireframe"}};
}  // namespace

Show parse_show(const std::string& text) {
  if (auto s = enum_value(kShowNames, text)) return *s;
  throw ParamError("show", " '" + text + "': expected " + enum_list(kShowNames, " or "));
}

const char* show_name(Show show) {
  return enum_name(kShowNames, show);
}

Rgb map_colour(int32_t id) {
  if (id < 0) return {};
  // Golden-ratio hues never repeat; saturation and value alternate so that
  // ids next to each other differ in more than hue.
  double h = std::fmod(0.1 + id * 0.618033988749895, 1.0) * 6;
  double s = (id & 1) ? 0.55 : 0.85, v = (id & 2) ? 0.75 : 1.0;
  int i = int(h);
  double f = h - i, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r, g, b;
  switch (i % 6) {
    case 0:
      r = v, g = t, b = p;
      break;
    case 1:
      r = q, g = v, b = p;
      break;
    case 2:
      r = p, g = v, b = t;
      break;
    case 3:
      r = p, g = q, b = v;
      break;
    case 4:
      r = t, g = p, b = v;
      break;
    default:
      r = v, g = p, b = q;
      break;
  }
  return {float(r), float(g), float(b)};
}

PixelRenderer::PixelRenderer(const Mesh& mesh, const EmbreeScene& scene, const Camera& camera,
                             const RenderParams& params,
                             const std::vector<int32_t>& map_of_polygon) {
  check_render_params(params);
  if (!map_of_polygon.empty() && map_of_polygon.size() != mesh.polygon_count())
    throw std::invalid_argument("render: map_of_polygon has " +
                                std::to_string(map_of_polygon.size()) + " entries for " +
                                std::to_string(mesh.polygon_count()) + " polygons");
  double diagonal = length(mesh.bbox_max - mesh.bbox_min);
  r_ = std::make_unique<Renderer>(
      Renderer{mesh, scene, params, map_of_polygon,
               CameraRays(camera, mesh.offset, params.width, params.height), LightSampler(mesh),
               float(kRayOffset * (diagonal > 0 ? diagonal : 1))});
}

PixelRenderer::~PixelRenderer() = default;

Rgb PixelRenderer::pixel(int x, int y, const IrradianceLookup& indirect) const {
  return r_->pixel(x, y, indirect);
}

Image render(const Mesh& mesh, const EmbreeScene& scene, const Camera& camera,
             const RenderParams& params, const IrradianceLookup& indirect,
             const std::vector<int32_t>& map_of_polygon) {
  const PixelRenderer r(mesh, scene, camera, params, map_of_polygon);
  Image image(params.width, params.height);
  Progress progress("render", uint64_t(params.height), "rows");
  tbb::parallel_for(tbb::blocked_range<int>(0, params.height),
                    [&](const tbb::blocked_range<int>& rows) {
                      for (int y = rows.begin(); y < rows.end(); ++y) {
                        for (int x = 0; x < params.width; ++x)
                          image.at(x, y) = r.pixel(x, y, indirect);
                        progress.add(1);
                      }
                    });
  progress.finish();
  return image;
}

}  // namespace pmlab
