// The one place an Embree 3 device is made: its own small target
// (pmlab_embree_device), linked by the Embree users (the scene's BVH and the
// embree back end), so that the rest of base needs no Embree.
#pragma once

#include <embree3/rtcore.h>

#include <string>

namespace pmlab {

// A new Embree device whose errors are written to `error` (the first one
// wins; the string must outlive the device). Throws when none can be made.
RTCDevice new_embree_device(std::string& error);

}  // namespace pmlab
