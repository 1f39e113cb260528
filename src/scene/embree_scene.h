// The mesh's triangles in an Embree 3 BVH: closest hit and occlusion queries,
// safe to call from many threads at once. Embree errors become exceptions.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <optional>
#include <string>

#include "base/embree_device.h"
#include "base/vec3.h"
#include "scene/mesh.h"

namespace pmlab {

struct Hit {
  float t = 0;
  Vec3f point;       // origin + t * direction, in the mesh's (recentred) frame
  uint32_t polygon;  // index into Mesh::polygons
  Vec3f normal;      // the polygon's unit Newell normal (its front side)
};

class EmbreeScene {
 public:
  explicit EmbreeScene(const Mesh& mesh);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // The nearest hit with t in [tnear, tfar], either side of a triangle.
  std::optional<Hit> intersect(const Vec3f& origin, const Vec3f& direction, float tnear = 0,
                               float tfar = INFINITY) const;
  // Whether anything lies on the segment t in [tnear, tfar].
  bool occluded(const Vec3f& origin, const Vec3f& direction, float tnear = 0,
                float tfar = INFINITY) const;

  // The committed Embree scene (geometry 0: Mesh::triangles in order, so
  // primID indexes Mesh::triangle_polygon), for code that calls Embree
  // directly, such as the bare random walk of the tracing benchmark.
  RTCScene handle() const { return scene_; }

 private:
  void attach_triangles();
  void check(const char* what);  // constructor only: releases and throws

  const Mesh& mesh_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::string error_;  // set by Embree's error callback
};

}  // namespace pmlab
