// The area lights: an emitting polygon chosen in proportion to its power,
// a point on it uniformly by area over its triangles. The photon tracer
// starts its paths there; the renderer aims its shadow rays there.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "base/rgb.h"
#include "base/rng.h"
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
  LightSample sample(Rng& rng) const;
  // The density by area with which sample() returns a point on this polygon
  // (its selection probability / its area; 0 for a polygon that does not
  // emit), for weighing a ray that hit the light by multiple importance
  // sampling.
  float pdf_area(uint32_t polygon) const { return pdf_area_[polygon]; }

 private:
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
