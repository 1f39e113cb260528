// A pinhole camera as scene files, built-ins and --camera give it, and the
// primary rays it shoots.
#pragma once

#include <string>

#include "base/vec3.h"

namespace pmlab {

struct Camera {
  Vec3d eye{0, 0, 1};  // world coordinates, as in the input
  Vec3d look{0, 0, 0};
  Vec3d up{0, 1, 0};
  double fov_deg = 40;  // vertical field of view
};

// Parses --camera "eye=x,y,z;look=x,y,z;up=x,y,z;fov=deg": keys in any order,
// each at most once; a key not given keeps its value in `base`. Throws
// ParamError naming camera and the bad part for an unknown key, a bad or
// non-finite number, eye == look, up zero or parallel to the view direction,
// or fov outside (0, 180).
Camera parse_camera(const std::string& text, const Camera& base);

// The primary rays of a camera for an image of width x height pixels, in a
// mesh's recentred frame (world position minus `offset`). The field of view
// is vertical; square pixels set the horizontal one.
class CameraRays {
 public:
  CameraRays(const Camera& camera, const Vec3d& offset, int width, int height);

  const Vec3f& origin() const { return origin_; }
  // Unit direction through image position (px, py) in pixels: (0, 0) is the
  // top-left corner of the image, x grows to the right, y downwards.
  Vec3f direction(double px, double py) const;
  // The angle (radians) one pixel subtends at the image centre.
  double pixel_angle() const { return pixel_angle_; }

 private:
  Vec3f origin_;
  Vec3d forward_, right_, up_;  // unit, orthogonal
  double tan_half_y_, aspect_;
  int width_, height_;
  double pixel_angle_;
};

}  // namespace pmlab
