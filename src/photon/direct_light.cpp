#include "photon/direct_light.h"

#include <cmath>

namespace pmlab {

DirectSample sample_direct_light(const LightSampler& lights, const EmbreeScene& scene,
                                 const Vec3f& x, const Vec3f& n, float offset, Rng& rng) {
  DirectSample out;
  const LightSample light = lights.sample(rng);
  Vec3f to_light = light.point - x;
  float d2 = length_squared(to_light);
  if (!(d2 > 0)) return out;
  Vec3f wi = to_light / std::sqrt(d2);
  float cos_x = dot(n, wi), cos_y = -dot(light.normal, wi);  // one-sided light
  if (cos_x <= 0 || cos_y <= 0) return out;
  Vec3f from = x + n * offset, to = light.point + light.normal * offset;
  Vec3f path = to - from;
  float dist = length(path);
  out.shadow_ray = dist > 0;
  if (dist > 0 && scene.occluded(from, path / dist, 0, dist)) return out;
  out.irradiance = light.radiance * (cos_x * cos_y / d2 * light.inv_pdf);
  out.cos_x = cos_x;
  out.pdf_solid_angle = d2 / (cos_y * light.inv_pdf);
  return out;
}

}  // namespace pmlab
