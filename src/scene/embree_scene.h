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

// A hit as Embree reports it, before any lookup in the mesh.
struct TriangleHit {
  float t = 0;
  uint32_t triangle = 0;  // index into Mesh::triangles (and Mesh::triangle_polygon)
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
  // The same nearest hit, as t and triangle only; false on a miss. Inline
  // and without intersect()'s polygon and normal lookups, for the photon
  // tracer's inner loop, which keeps what it reads per triangle in one table
  // (intersect() out of line cost ~70 instructions a ray beside Embree's ~600).
  bool intersect_triangle(const Vec3f& origin, const Vec3f& direction, TriangleHit& hit,
                          float tnear = 0, float tfar = INFINITY) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray = make_ray(origin, direction, tnear, tfar);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    hit.t = rh.ray.tfar;
    hit.triangle = rh.hit.primID;
    return true;
  }
  // Whether anything lies on the segment t in [tnear, tfar].
  bool occluded(const Vec3f& origin, const Vec3f& direction, float tnear = 0,
                float tfar = INFINITY) const;

  // The committed Embree scene (geometry 0: Mesh::triangles in order, so
  // primID indexes Mesh::triangle_polygon), for code that calls Embree
  // directly, such as the bare random walk of the tracing benchmark.
  RTCScene handle() const { return scene_; }

 private:
  static RTCRay make_ray(const Vec3f& origin, const Vec3f& direction, float tnear, float tfar) {
    RTCRay ray;
    ray.org_x = origin.x, ray.org_y = origin.y, ray.org_z = origin.z;
    ray.dir_x = direction.x, ray.dir_y = direction.y, ray.dir_z = direction.z;
    ray.tnear = tnear, ray.tfar = tfar, ray.time = 0;
    ray.mask = ~0u, ray.id = 0, ray.flags = 0;
    return ray;
  }
  void attach_triangles();
  void check(const char* what);  // constructor only: releases and throws

  const Mesh& mesh_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::string error_;  // set by Embree's error callback
};

}  // namespace pmlab
