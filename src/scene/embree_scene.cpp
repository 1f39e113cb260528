#include "scene/embree_scene.h"

#include <cstring>
#include <stdexcept>

namespace pmlab {

EmbreeScene::EmbreeScene(const Mesh& mesh) : mesh_(mesh) {
  device_ = new_embree_device(error_);
  scene_ = rtcNewScene(device_);
  check("creating the scene");
  if (!mesh.triangles.empty()) attach_triangles();
  rtcCommitScene(scene_);
  check("building the BVH");
}

void EmbreeScene::attach_triangles() {
  const Mesh& mesh = mesh_;
  RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  check("creating the triangle geometry");
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               mesh.positions.size()));
  auto* triangles = static_cast<uint32_t*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(uint32_t), mesh.triangles.size()));
  if (!vertices || !triangles) {
    rtcReleaseGeometry(geometry);
    check("allocating geometry buffers");
    throw std::runtime_error("Embree: cannot allocate geometry buffers");
  }
  static_assert(sizeof(Vec3f) == 3 * sizeof(float));
  std::memcpy(vertices, mesh.positions.data(), mesh.positions.size() * sizeof(Vec3f));
  std::memcpy(triangles, mesh.triangles.data(), mesh.triangles.size() * 3 * sizeof(uint32_t));
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene_, geometry);
  rtcReleaseGeometry(geometry);
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

void EmbreeScene::check(const char* what) {
  if (rtcGetDeviceError(device_) == RTC_ERROR_NONE && error_.empty()) return;
  std::string message = error_.empty() ? "Embree error" : error_;
  if (scene_) rtcReleaseScene(scene_);
  rtcReleaseDevice(device_);
  scene_ = nullptr, device_ = nullptr;
  throw std::runtime_error(message + " (" + what + ")");
}

std::optional<Hit> EmbreeScene::intersect(const Vec3f& origin, const Vec3f& direction, float tnear,
                                          float tfar) const {
  TriangleHit t;
  if (!intersect_triangle(origin, direction, t, tnear, tfar)) return std::nullopt;
  Hit hit;
  hit.t = t.t;
  hit.point = origin + direction * hit.t;
  hit.polygon = mesh_.triangle_polygon[t.triangle];
  hit.normal = Vec3f(mesh_.normals[hit.polygon]);
  return hit;
}

bool EmbreeScene::occluded(const Vec3f& origin, const Vec3f& direction, float tnear,
                           float tfar) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray = make_ray(origin, direction, tnear, tfar);
  rtcOccluded1(scene_, &context, &ray);
  return ray.tfar < 0;  // Embree sets tfar to -inf on a hit
}

}  // namespace pmlab
