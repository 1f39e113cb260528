// A diffuse material. Emitting polygons are one-sided Lambertian area lights
// that radiate from their front side (the side the normal points to).
#pragma once

#include <string>

#include "base/rgb.h"

namespace pmlab {

struct Material {
  std::string name;
  Rgb albedo{0.5f, 0.5f, 0.5f};  // diffuse reflectance, each channel in [0, 1]
  Rgb emission{};                // radiance, W / (sr m^2) in scene units squared
};

}  // namespace pmlab
