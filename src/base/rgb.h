// Linear RGB triple: albedo, radiance, flux, irradiance.
#pragma once

#include <cmath>

namespace pmlab {

struct Rgb {
  float r = 0, g = 0, b = 0;

  constexpr Rgb() = default;
  constexpr Rgb(float r_, float g_, float b_) : r(r_), g(g_), b(b_) {}
  constexpr explicit Rgb(float v) : r(v), g(v), b(v) {}

  Rgb operator+(const Rgb& o) const { return {r + o.r, g + o.g, b + o.b}; }
  Rgb operator*(const Rgb& o) const { return {r * o.r, g * o.g, b * o.b}; }
  Rgb operator*(float s) const { return {r * s, g * s, b * s}; }
  Rgb& operator+=(const Rgb& o) { return *this = *this + o; }
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Rgb& o) const { return !(*this == o); }

  float max_component() const { return std::fmax(r, std::fmax(g, b)); }
  float min_component() const { return std::fmin(r, std::fmin(g, b)); }
  bool is_black() const { return r == 0 && g == 0 && b == 0; }
  bool isfinite() const { return std::isfinite(r) && std::isfinite(g) && std::isfinite(b); }
};

}  // namespace pmlab
