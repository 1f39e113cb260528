// A pinhole camera as scene files and built-ins give it.
#pragma once

#include "vec3.h"

namespace pmlab {

struct Camera {
  Vec3d eye{0, 0, 1};  // world coordinates, as in the input
  Vec3d look{0, 0, 0};
  Vec3d up{0, 1, 0};
  double fov_deg = 40;  // vertical field of view
};

}  // namespace pmlab
