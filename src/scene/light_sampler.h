// The area lights: an emitting polygon chosen in proportion to its power,
// a point on it uniformly by area over its triangles. The photon tracer
// starts its paths there; the renderer aims its shadow rays there.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "base/rgb.h"
#include "base/rng.h"
#include "base/sampling.h"
#include "base/vec3.h"
#include "scene/mesh.h"

namespace pmlab {

struct LightSample {
  Vec3f point, normal;  // the light's front side
  Rgb radiance;         // Le
  Rgb power;            // the light's power / its selection probability
  float inv_pdf;        // 1 / the point's density by area: its light's area / selection probability
};

class LightSampler {
 public:
  explicit LightSampler(const Mesh& mesh);
  bool empty() const { return lights_.empty(); }
  // Inline: the photon tracer draws one a path, and out of line (the
  // generator's state in memory, a 48-byte return) it cost ~190 instructions.
  LightSample sample(Rng& rng) const {
    const Light& light = lights_[pick(light_cdf_.data(), light_cdf_.size(), rng.uniform())];
    const uint32_t t = light.first + pick(triangle_cdf_.data() + light.first,
                                          light.end - light.first, rng.uniform());
    const auto& c = corners_[t];
    return {uniform_on_triangle(c[0], c[1], c[2], rng), light.normal, light.radiance, light.power,
            light.inv_pdf};
  }
  // The density by area with which sample() returns a point on this polygon
  // (its selection probability / its area; 0 for a polygon that does not
  // emit), for weighing a ray that hit the light by multiple importance
  // sampling.
  float pdf_area(uint32_t polygon) const { return pdf_area_[polygon]; }

 private:
  // The first entry whose cumulative value exceeds u, else the last (zero-
  // width entries are never chosen). The last entry needs no comparison: it
  // is the answer whenever no other is, so one light or one triangle costs no
  // search (the tracer picks a light and a triangle per path).
  static uint32_t pick(const float* cdf, size_t n, float u) {
    return n > 1 ? uint32_t(std::upper_bound(cdf, cdf + (n - 1), u) - cdf) : 0;
  }

  struct Light {
    Rgb radiance, power;
    Vec3f normal;
    float inv_pdf = 0;
    uint32_t first = 0, end = 0;  // into corners_ and triangle_cdf_
  };

  std::vector<Light> lights_;
  std::vector<float> light_cdf_;
  std::vector<std::array<Vec3f, 3>> corners_;
  std::vector<float> triangle_cdf_;
  std::vector<float> pdf_area_;  // per polygon
};

}  // namespace pmlab
