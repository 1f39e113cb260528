// Direct light at a surface point from one sample of the area lights, its
// shadow ray included: the renderer's direct term and the reference path
// tracer's next-event estimate (which also needs the sample's density).
#pragma once

#include "base/rgb.h"
#include "base/rng.h"
#include "base/vec3.h"
#include "scene/embree_scene.h"
#include "scene/light_sampler.h"

namespace pmlab {

struct DirectSample {
  // Le cos_x cos_light / d^2 / pdf_area: an unbiased estimate of the
  // irradiance at x from the lights (0 when the sample is occluded, behind
  // the light or below x's surface).
  Rgb irradiance;
  float cos_x = 0;            // between n and the direction to the sample
  float pdf_solid_angle = 0;  // the sample's density per solid angle seen from x (0: no light)
  bool shadow_ray = false;    // whether a shadow ray was traced
};

// x on a surface with unit normal n (the side lit); shadow rays leave both
// ends `offset` off their surfaces along their normals.
DirectSample sample_direct_light(const LightSampler& lights, const EmbreeScene& scene,
                                 const Vec3f& x, const Vec3f& n, float offset, Rng& rng);

}  // namespace pmlab
