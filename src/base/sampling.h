// Sampling a diffuse bounce and a point on a triangle from uniform numbers:
// shared by the photon tracer, its benchmark and anything that gathers.
#pragma once

#include <cmath>

#include "base/rng.h"
#include "base/vec3.h"

namespace pmlab {

// An orthonormal basis (t1, t2) of the plane normal to the unit n, without
// branches (Duff et al., JCGT 2017).
inline void orthonormal_basis(const Vec3f& n, Vec3f& t1, Vec3f& t2) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float b = n.x * n.y * a;
  t1 = Vec3f(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
  t2 = Vec3f(b, sign + n.y * n.y * a, -n.y);
}

// A cosine-distributed unit direction about the unit normal n (Malley's
// method). Never tangent: the cosine is at least 2^-12.
inline Vec3f cosine_direction(const Vec3f& n, Rng& rng) {
  Vec3f t1, t2;
  orthonormal_basis(n, t1, t2);
  const float u1 = rng.uniform(), phi = 6.28318530717958647692f * rng.uniform();
  const float r = std::sqrt(u1);
  const float z = std::sqrt(1.0f - u1);
  return t1 * (r * std::cos(phi)) + t2 * (r * std::sin(phi)) + n * z;
}

// A point uniformly distributed by area on the triangle abc (the square-root
// warp of the unit square).
inline Vec3f uniform_on_triangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, Rng& rng) {
  const float su = std::sqrt(rng.uniform()), v = rng.uniform();
  const float b0 = 1 - su, b1 = v * su;
  return a * b0 + b * b1 + c * (1 - b0 - b1);
}

}  // namespace pmlab
