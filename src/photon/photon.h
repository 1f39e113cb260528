// A stored photon: where it landed, the power that arrived, the way it was
// travelling and the polygon it hit. 40 bytes, the paper's record size.
#pragma once

#include <cstdint>

#include "base/rgb.h"
#include "base/vec3.h"

namespace pmlab {

struct Photon {
  Vec3f position;   // in the mesh's (recentred) frame
  Rgb power;        // incident flux, W per channel
  Vec3f direction;  // unit, of travel: it points into the surface
  uint32_t polygon;
};

static_assert(sizeof(Photon) == 40);

}  // namespace pmlab
