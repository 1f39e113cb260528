// Synthetic photons of known density on the furnace cube and queries on its
// faces, shared by tests/irradiance_test.cpp and tests/analytic_test.cpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "photon/irradiance.h"
#include "photon/photon.h"
#include "scene/mesh.h"

namespace pmlab::test {

// `per_face` photons uniform on every face of the furnace cube (area 1 each),
// arriving from the front with cosine-distributed directions, each of power
// `power`: the irradiance on every face is per_face * power.
inline std::vector<Photon> cube_photons(const Mesh& mesh, size_t per_face, float power,
                                        uint32_t seed) {
  constexpr double kPi = 3.14159265358979323846;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<Photon> photons;
  for (uint32_t f = 0; f < 6; ++f) {
    Vec3f n(mesh.normals[f]);
    int axis = f / 2;
    for (size_t i = 0; i < per_face; ++i) {
      Vec3f p;
      p[axis] = -n[axis] * 0.5f;  // the face lies opposite its inward normal
      p[(axis + 1) % 3] = u(rng) - 0.5f;
      p[(axis + 2) % 3] = u(rng) - 0.5f;
      float r = std::sqrt(u(rng)), phi = float(2 * kPi) * u(rng);
      Vec3f d;
      d[axis] = -n[axis] * std::sqrt(std::max(0.0f, 1 - r * r));
      d[(axis + 1) % 3] = r * std::cos(phi);
      d[(axis + 2) % 3] = r * std::sin(phi);
      photons.push_back({p, Rgb(power), d, f});
    }
  }
  return photons;
}

inline std::vector<int32_t> one_partition_per_polygon(size_t n) {
  std::vector<int32_t> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = int32_t(i);
  return p;
}

// The point (s, t) of face f of the furnace cube (s, t in [-0.5, 0.5]: the
// face's two other axes in x, y, z order after its own), asked from the front.
inline SurfaceQuery face_query(const Mesh& mesh, uint32_t f, float s, float t) {
  Vec3f n(mesh.normals[f]);
  int axis = f / 2;
  Vec3f p;
  p[axis] = -n[axis] * 0.5f;
  p[(axis + 1) % 3] = s;
  p[(axis + 2) % 3] = t;
  return {p, n, f};
}

// The estimates (green) on a 5 x 5 grid over the middle `extent` of every face.
inline std::vector<double> face_estimates(const IrradianceEstimator& est, const Mesh& mesh,
                                          float extent) {
  EstimateScratch scratch;
  QueryStats stats;
  std::vector<double> e;
  for (uint32_t f = 0; f < 6; ++f)
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) {
        float s = extent * (float(i) / 4 - 0.5f), t = extent * (float(j) / 4 - 0.5f);
        e.push_back(est.estimate(face_query(mesh, f, s, t), scratch, stats).irradiance.g);
      }
  return e;
}

inline double mean_estimate(const IrradianceEstimator& est, const Mesh& mesh, float extent) {
  std::vector<double> e = face_estimates(est, mesh, extent);
  double sum = 0;
  for (double x : e) sum += x;
  return sum / double(e.size());
}

}  // namespace pmlab::test
