#include "accuracy/reference.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "base/error.h"
#include "base/progress.h"
#include "base/rng.h"
#include "base/sampling.h"
#include "base/statistics.h"
#include "base/stopwatch.h"
#include "photon/direct_light.h"
#include "photon/photon_tracer.h"
#include "scene/light_sampler.h"

namespace pmlab {

namespace {

constexpr float kPi = 3.14159265358979323846f;

// Power heuristic (beta = 2) weight of the strategy of density a against b.
float power_heuristic(float a, float b) {
  if (!(a > 0)) return 0;
  if (!(b > 0)) return 1;
  const float r = b / a;  // a ratio: squaring a grazing density would overflow to inf / inf
  return 1 / (1 + r * r);
}

// Mean and sample variance per channel (Welford), in double.
struct Moments {
  uint64_t n = 0;
  double mean[3] = {0, 0, 0}, m2[3] = {0, 0, 0};

  void add(const Rgb& x) {
    ++n;
    const double v[3] = {x.r, x.g, x.b};
    for (int c = 0; c < 3; ++c) {
      const double d = v[c] - mean[c];
      mean[c] += d / double(n);
      m2[c] += d * (v[c] - mean[c]);
    }
  }
  Rgb value() const { return Rgb(float(mean[0]), float(mean[1]), float(mean[2])); }
  Rgb se() const {
    if (n < 2) return Rgb(NAN);
    float s[3];
    for (int c = 0; c < 3; ++c) s[c] = float(std::sqrt(m2[c] / double(n - 1) / double(n)));
    return Rgb(s[0], s[1], s[2]);
  }
};

// The weights of the light sample and of the cosine-sampled ray for light
// found both ways, from the two densities per solid angle.
float light_weight(ReferenceStrategy s, float pdf_light, float pdf_cosine) {
  if (s == ReferenceStrategy::mis) return power_heuristic(pdf_light, pdf_cosine);
  return s == ReferenceStrategy::light ? 1.0f : 0.0f;
}
float cosine_weight(ReferenceStrategy s, float pdf_cosine, float pdf_light) {
  if (s == ReferenceStrategy::mis) return power_heuristic(pdf_cosine, pdf_light);
  // Light sampling alone still needs the cosine rays for emitters it cannot
  // sample (pdf 0: none, since every emitter is a light).
  return s == ReferenceStrategy::cosine || !(pdf_light > 0) ? 1.0f : 0.0f;
}

struct Counts {
  uint64_t rays = 0, depth_capped = 0;
};

struct PathTracer {
  const Mesh& mesh;
  const EmbreeScene& scene;
  const ReferenceParams& params;
  LightSampler lights;
  float offset;

  PathTracer(const Mesh& m, const EmbreeScene& s, const ReferenceParams& p)
      : mesh(m), scene(s), params(p), lights(m) {
    // The photon tracer's convention: off the surface along the side's normal.
    offset = kRayOffset * float(length(mesh.bbox_max - mesh.bbox_min));
  }

  // Direct light at y (normal n of the side) from one light sample, times its
  // MIS weight against cosine sampling.
  Rgb next_event(const Vec3f& y, const Vec3f& n, Rng& rng, Counts& counts) const {
    if (params.strategy == ReferenceStrategy::cosine) return {};
    const DirectSample d = sample_direct_light(lights, scene, y, n, offset, rng);
    counts.rays += d.shadow_ray;
    if (!(d.pdf_solid_angle > 0)) return {};
    return d.irradiance * light_weight(params.strategy, d.pdf_solid_angle, d.cos_x / kPi);
  }

  // The radiance leaving the hit `y` back along `dir` (the ray that found it),
  // its own emission left out: the path continued from y.
  Rgb reflected(Hit y, Vec3f dir, Rng& rng, Counts& counts) const {
    Rgb radiance, throughput(1);
    for (int depth = 1;; ++depth) {
      const Vec3f n = dot(dir, y.normal) < 0 ? y.normal : -y.normal;  // the side arrived at
      const Rgb& rho = mesh.material_of(y.polygon).albedo;
      radiance += throughput * rho * next_event(y.point, n, rng, counts) * (1 / kPi);
      const float p = rho.max_component();
      if (!(rng.uniform() < p)) break;
      throughput = throughput * Rgb(rho.r / p, rho.g / p, rho.b / p);  // f cos / pdf = rho
      dir = cosine_direction(n, rng);
      ++counts.rays;
      const std::optional<Hit> hit = scene.intersect(y.point + n * offset, dir);
      if (!hit) break;
      // Light this continuation ray found, weighted against the light sample
      // at y that could have found the same point.
      const float cos_light = -dot(hit->normal, dir);
      const Rgb& le = mesh.material_of(hit->polygon).emission;
      if (cos_light > 0 && !le.is_black()) {
        const float pdf_light = lights.pdf_area(hit->polygon) * hit->t * hit->t / cos_light;
        radiance += throughput * le * cosine_weight(params.strategy, dot(n, dir) / kPi, pdf_light);
      }
      if (depth == params.max_depth) {
        ++counts.depth_capped;
        break;
      }
      y = *hit;
    }
    return radiance;
  }

  // One path's estimate of E_ind at q: pi L for a cosine-distributed
  // direction, without the first hit's emission.
  Rgb irradiance_sample(const SurfaceQuery& q, Rng& rng, Counts& counts) const {
    const Vec3f dir = cosine_direction(q.normal, rng);
    ++counts.rays;
    const std::optional<Hit> hit = scene.intersect(q.position + q.normal * offset, dir);
    if (!hit) return {};
    return reflected(*hit, dir, rng, counts) * kPi;
  }

  // One camera ray's radiance: the first hit's emission (front side) and
  // what it reflects.
  Rgb radiance_sample(const Vec3f& eye, const Vec3f& dir, Rng& rng, Counts& counts) const {
    ++counts.rays;
    const std::optional<Hit> hit = scene.intersect(eye, dir);
    if (!hit) return {};
    Rgb radiance = reflected(*hit, dir, rng, counts);
    if (dot(hit->normal, dir) < 0) radiance += mesh.material_of(hit->polygon).emission;
    return radiance;
  }
};

// Runs `estimate(i, rng, counts)` params.paths times for every item i in
// parallel, item i on the stream Rng(seed, i).
template <typename Estimate>
ReferenceResult run(size_t items, const ReferenceParams& params, const char* unit,
                    const Estimate& estimate) {
  Stopwatch clock;
  ReferenceResult result;
  result.value.resize(items);
  result.se.resize(items);
  std::vector<Counts> counts(items);
  Progress progress("reference", items, unit);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, items, 1),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i) {
                        Rng rng(params.seed, i);
                        Moments m;
                        for (uint64_t k = 0; k < params.paths; ++k)
                          m.add(estimate(i, rng, counts[i]));
                        result.value[i] = m.value();
                        result.se[i] = m.se();
                      }
                      progress.add(r.size());
                    });
  progress.finish();
  for (const Counts& c : counts) {
    result.stats.rays += c.rays;
    result.stats.depth_capped += c.depth_capped;
  }
  result.stats.seconds = clock.seconds();
  return result;
}

}  // namespace

ReferenceStrategy parse_strategy(const std::string& text) {
  for (ReferenceStrategy s :
       {ReferenceStrategy::mis, ReferenceStrategy::light, ReferenceStrategy::cosine})
    if (text == strategy_name(s)) return s;
  throw ParamError("strategy", " '" + text + "': expected mis, light or cosine");
}

const char* strategy_name(ReferenceStrategy strategy) {
  switch (strategy) {
    case ReferenceStrategy::mis:
      return "mis";
    case ReferenceStrategy::light:
      return "light";
    case ReferenceStrategy::cosine:
      return "cosine";
  }
  return "?";
}

void validate(const ReferenceParams& params) {
  if (params.paths < 1) throw ParamError("paths", " must be at least 1");
  if (params.max_depth < 1)
    throw ParamError("max_depth", " must be at least 1 (light reflected once), got " +
                                      std::to_string(params.max_depth));
}

ReferenceResult reference_irradiance(const Mesh& mesh, const EmbreeScene& scene,
                                     const std::vector<SurfaceQuery>& queries,
                                     const ReferenceParams& params) {
  validate(params);
  const PathTracer tracer(mesh, scene, params);
  if (tracer.lights.empty()) throw InputError("no emitting polygon (check_traceable)");
  return run(queries.size(), params, "points", [&](size_t i, Rng& rng, Counts& counts) {
    return tracer.irradiance_sample(queries[i], rng, counts);
  });
}

ReferenceResult reference_image(const Mesh& mesh, const EmbreeScene& scene, const Camera& camera,
                                int width, int height, const ReferenceParams& params) {
  validate(params);
  const PathTracer tracer(mesh, scene, params);
  if (tracer.lights.empty()) throw InputError("no emitting polygon (check_traceable)");
  const CameraRays rays(camera, mesh.offset, width, height);
  return run(
      size_t(width) * size_t(height), params, "pixels", [&](size_t i, Rng& rng, Counts& counts) {
        const double x = double(i % size_t(width)), y = double(i / size_t(width));
        const float jx = rng.uniform(), jy = rng.uniform();
        return tracer.radiance_sample(rays.origin(), rays.direction(x + jx, y + jy), rng, counts);
      });
}

double relative_se(const Rgb& value, const Rgb& se) {
  double worst = 0;
  const float v[3] = {value.r, value.g, value.b}, s[3] = {se.r, se.g, se.b};
  for (int c = 0; c < 3; ++c) {
    if (std::isnan(s[c])) return NAN;
    if (v[c] != 0) worst = std::max(worst, double(s[c]) / std::fabs(double(v[c])));
  }
  return worst;
}

std::optional<RelativeSeSummary> relative_se_summary(const ReferenceResult& r) {
  std::vector<double> rel;
  for (size_t i = 0; i < r.value.size(); ++i) rel.push_back(relative_se(r.value[i], r.se[i]));
  if (rel.empty() || std::any_of(rel.begin(), rel.end(), [](double v) { return std::isnan(v); }))
    return std::nullopt;
  return RelativeSeSummary{median(rel), *std::max_element(rel.begin(), rel.end())};
}

}  // namespace pmlab
