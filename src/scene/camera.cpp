#include "scene/camera.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "base/error.h"
#include "scene/mesh.h"

namespace pmlab {

namespace {

constexpr double kPi = 3.14159265358979323846;

ParamError bad_camera(const std::string& text, const std::string& why) {
  return ParamError("camera",
                    " '" + text + "': " + why + " (syntax: eye=x,y,z;look=x,y,z;up=x,y,z;fov=deg)");
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    size_t end = s.find(sep, start);
    parts.push_back(s.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

double parse_number(const std::string& text, const std::string& part, const std::string& item) {
  std::string t = trim(item);
  errno = 0;
  char* end = nullptr;
  double d = std::strtod(t.c_str(), &end);
  if (t.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(d))
    throw bad_camera(text, "'" + part + "': '" + item + "' is not a finite number");
  return d;
}

Vec3d parse_vec3(const std::string& text, const std::string& part, const std::string& value) {
  std::vector<std::string> items = split(value, ',');
  if (items.size() != 3) throw bad_camera(text, "'" + part + "': expected three numbers x,y,z");
  return {parse_number(text, part, items[0]), parse_number(text, part, items[1]),
          parse_number(text, part, items[2])};
}

}  // namespace

Camera parse_camera(const std::string& text, const Camera& base) {
  Camera cam = base;
  std::vector<std::string> seen;
  for (const std::string& raw : split(text, ';')) {
    std::string part = trim(raw);
    if (part.empty()) continue;  // "a;;b" and a trailing ';' are harmless
    size_t eq = part.find('=');
    if (eq == std::string::npos) throw bad_camera(text, "'" + part + "': expected key=value");
    std::string key = trim(part.substr(0, eq)), value = part.substr(eq + 1);
    for (const std::string& k : seen)
      if (k == key) throw bad_camera(text, "'" + key + "' given twice");
    seen.push_back(key);
    if (key == "eye") {
      cam.eye = parse_vec3(text, part, value);
    } else if (key == "look") {
      cam.look = parse_vec3(text, part, value);
    } else if (key == "up") {
      cam.up = parse_vec3(text, part, value);
    } else if (key == "fov") {
      cam.fov_deg = parse_number(text, part, value);
      if (!(cam.fov_deg > 0 && cam.fov_deg < 180))
        throw bad_camera(text, "'" + part + "': fov must be in (0, 180) degrees");
    } else {
      throw bad_camera(text,
                       "unknown key '" + key + "' in '" + part + "' (keys: eye, look, up, fov)");
    }
  }
  if (cam.eye == cam.look) throw bad_camera(text, "eye and look are the same point");
  Vec3d view = cam.look - cam.eye;
  // Relative test: a tiny up against a huge view distance is still usable.
  if (!(length(cross(cam.up, view)) > 1e-9 * length(cam.up) * length(view)))
    throw bad_camera(text, "up is zero or parallel to the view direction");
  if (!(cam.fov_deg > 0 && cam.fov_deg < 180))
    throw bad_camera(text, "fov must be in (0, 180) degrees");
  return cam;
}

CameraRays::CameraRays(const Camera& camera, const Vec3d& offset, int width, int height)
    : width_(width), height_(height) {
  origin_ = Vec3f(camera.eye - offset);
  forward_ = normalize(camera.look - camera.eye);
  right_ = normalize(cross(forward_, camera.up));
  up_ = cross(right_, forward_);
  // parse_camera and scene files check this already; a camera made in code may not be.
  if (!(isfinite(origin_) && length(right_) > 0.5 && camera.fov_deg > 0 && camera.fov_deg < 180))
    throw UsageError(
        "camera: eye equals look, up is parallel to the view direction, a value "
        "is not finite, or fov is outside (0, 180)");
  if (!within_range(camera.eye - offset, kMaxRayCoordinate))
    throw UsageError(beyond_range("camera: the eye", kMaxRayCoordinate));
  if (width < 1 || height < 1) throw UsageError("camera: the image has no pixels");
  tan_half_y_ = std::tan(camera.fov_deg * kPi / 360);
  aspect_ = double(width) / height;
  pixel_angle_ = 2 * std::atan(tan_half_y_ / height);
}

Vec3f CameraRays::direction(double px, double py) const {
  double sx = (2 * px / width_ - 1) * tan_half_y_ * aspect_;
  double sy = (1 - 2 * py / height_) * tan_half_y_;
  return Vec3f(normalize(forward_ + right_ * sx + up_ * sy));
}

}  // namespace pmlab
