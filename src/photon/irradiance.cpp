#include "photon/irradiance.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <type_traits>

#include "base/enum_names.h"
#include "base/error.h"
#include "base/sampling.h"

namespace pmlab {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The weight of a photon on the hull. k / A_hull overestimates the density:
// the hull of points spread uniformly misses part of their region, and by
// Efron's identity (1965) the expected missed fraction is E[vertices] / k.
// So the hull's own photons are not counted. Measured on uniform density
// (tests/irradiance_test.cpp, HullAreaBias): at full weight the bias is
// +31 % at k = 50 and +5.2 % at k = 500, at half weight +16 % and +2.4 %, at
// zero weight +0.4 % and -0.4 % (the disc: +2.2 % and -0.3 %).
constexpr double kHullVertexWeight = 0;

// The largest squared distance, in four independent lanes: a single running
// maximum is a chain of k dependent instructions.
float largest_dist2(const std::vector<Neighbor>& found) {
  float m[4] = {0, 0, 0, 0};
  size_t i = 0;
  for (; i + 4 <= found.size(); i += 4)
    for (int l = 0; l < 4; ++l) m[l] = std::max(m[l], found[i + l].dist2);
  for (; i < found.size(); ++i) m[0] = std::max(m[0], found[i].dist2);
  return std::max(std::max(m[0], m[1]), std::max(m[2], m[3]));
}

}  // namespace

namespace {
const EnumName<AreaMethod> kAreaNames[] = {
    {AreaMethod::disc, "disc"}, {AreaMethod::hull, "hull"}, {AreaMethod::surface, "surface"}};
}  // namespace

AreaMethod parse_area_method(const std::string& text) {
  if (auto a = enum_value(kAreaNames, text)) return *a;
  throw ParamError("area",
                   ": unknown method '" + text + "' (known: " + enum_list(kAreaNames) + ")");
}

const char* area_method_name(AreaMethod method) {
  return enum_name(kAreaNames, method);
}

void validate(const EstimateParams& p) {
  if (p.k < 1) throw ParamError("k", " must be at least 1");
  if (!(p.max_dist > 0) || !std::isfinite(p.max_dist))
    throw ParamError("max_dist", " must be a positive distance, got " + std::to_string(p.max_dist));
  if (!(p.disc >= 0) || !std::isfinite(p.disc))
    throw ParamError("disc", " must be a fraction >= 0, got " + std::to_string(p.disc));
  if (!(p.normal_cos >= -1 && p.normal_cos <= 1))
    throw ParamError("normal_cos", " must be in [-1, 1], got " + std::to_string(p.normal_cos));
}

double convex_hull_area(const std::vector<float>& u, const std::vector<float>& v,
                        std::vector<uint32_t>& on_hull, std::vector<uint32_t>& sorted) {
  const size_t n = u.size();
  sorted.resize(n);
  std::iota(sorted.begin(), sorted.end(), 0u);
  std::sort(sorted.begin(), sorted.end(),
            [&](uint32_t a, uint32_t b) { return u[a] < u[b] || (u[a] == u[b] && v[a] < v[b]); });
  // Coincident points are one point.
  sorted.erase(std::unique(sorted.begin(), sorted.end(),
                           [&](uint32_t a, uint32_t b) { return u[a] == u[b] && v[a] == v[b]; }),
               sorted.end());
  on_hull.clear();
  if (sorted.size() < 3) {
    on_hull = sorted;
    return 0;
  }
  auto turn = [&](uint32_t o, uint32_t a, uint32_t b) {
    return (double(u[a]) - u[o]) * (double(v[b]) - v[o]) -
           (double(v[a]) - v[o]) * (double(u[b]) - u[o]);
  };
  std::vector<uint32_t>& h = on_hull;
  h.resize(2 * sorted.size());
  size_t m = 0;
  for (uint32_t p : sorted) {  // lower chain
    while (m >= 2 && turn(h[m - 2], h[m - 1], p) <= 0) --m;
    h[m++] = p;
  }
  for (size_t i = sorted.size() - 1, lower = m + 1; i-- > 0;) {  // upper chain
    uint32_t p = sorted[i];
    while (m >= lower && turn(h[m - 2], h[m - 1], p) <= 0) --m;
    h[m++] = p;
  }
  h.resize(m - 1);  // the last point is the first
  double area2 = 0;
  for (size_t i = 0; i < h.size(); ++i) {
    uint32_t a = h[i], b = h[(i + 1) % h.size()];
    area2 += double(u[a]) * v[b] - double(u[b]) * v[a];
  }
  return 0.5 * std::fabs(area2);
}

IrradianceEstimator::IrradianceEstimator(const PhotonMapSet& maps, const EstimateParams& params,
                                         const MapSurfaces* surfaces)
    : maps_(maps), params_(params), surfaces_(surfaces) {
  validate(params_);
  if (params_.area == AreaMethod::surface && !surfaces_)
    throw ParamError("area", ": surface needs the scene's polygons, and this front end has none");
}

Estimate IrradianceEstimator::estimate(const SurfaceQuery& q, EstimateScratch& s,
                                       QueryStats& stats) const {
  const float r2max = params_.max_dist * params_.max_dist;
  const float floor2 = r2max * kMinRadiusFraction * kMinRadiusFraction;
  Estimate e{{}, 0, r2max};
  const int m = q.polygon < maps_.map_of_polygon().size() ? maps_.map_of(q.polygon) : -1;
  if (m < 0) return e;
  const PhotonMap& map = maps_.map(size_t(m));
  map.index->knn(q.position, params_.k, r2max, s.found, stats);

  // r is the k-th distance, or the maximum radius when fewer were found.
  float r2 = s.found.size() == params_.k ? largest_dist2(s.found) : r2max;
  r2 = std::max(r2, floor2);
  e.r2 = r2;

  // Filters, after the search (Jensen): the front side always, the disc in
  // shared maps, and with the surface area there also the polygon's facing
  // (the area counts only polygons that face like the query, so the photons
  // must too). Survivors are moved to the front of `found`, and their power
  // summed in the same pass: each neighbour's payload is read once.
  // A map of one partition needs no disc: its loop reads no positions.
  const float disc2 = params_.disc * params_.disc * r2;
  const bool surface = params_.area == AreaMethod::surface;
  size_t n = 0;
  double sum[3] = {0, 0, 0};
  auto filter = [&](auto disc, auto facing) {
    for (const Neighbor& nb : s.found) {
      if (!(dot(map.direction[nb.id], q.normal) < 0)) continue;
      if constexpr (decltype(disc)::value) {
        float h = dot(map.positions[nb.id] - q.position, q.normal);
        if (h * h > disc2) continue;
      }
      if constexpr (decltype(facing)::value)
        if (!(dot(surfaces_->normal(map.polygon[nb.id]), q.normal) >= params_.normal_cos)) continue;
      s.found[n++] = nb;
      const Rgb& p = map.power[nb.id];
      sum[0] += p.r, sum[1] += p.g, sum[2] += p.b;
    }
  };
  if (map.shared && surface)
    filter(std::true_type{}, std::true_type{});
  else if (map.shared)
    filter(std::true_type{}, std::false_type{});
  else
    filter(std::false_type{}, std::false_type{});
  s.found.resize(n);
  e.n_found = uint32_t(n);
  if (n < params_.min_count) return e;

  double area = kPi * r2;
  if (params_.area == AreaMethod::hull) {
    Vec3f t, b;
    orthonormal_basis(q.normal, t, b);
    s.u.resize(n), s.v.resize(n);
    for (size_t i = 0; i < n; ++i) {
      Vec3f d = map.positions[s.found[i].id] - q.position;
      s.u[i] = dot(d, t), s.v[i] = dot(d, b);
    }
    double hull = convex_hull_area(s.u, s.v, s.hull, s.sorted);
    if (hull >= kPi * floor2) {  // else a degenerate hull: the disc's area
      area = hull;
      e.r2 = float(hull / kPi);
      for (uint32_t i : s.hull) {
        const Rgb& p = map.power[s.found[i].id];
        constexpr double drop = 1 - kHullVertexWeight;
        sum[0] -= drop * p.r, sum[1] -= drop * p.g, sum[2] -= drop * p.b;
      }
    }
  }
  if (surface) {
    const float r = std::sqrt(r2);
    const SurfaceFilter slab{q.normal, params_.disc * r, params_.normal_cos};
    const double a = surfaces_->area(q.position, r, m, map.shared ? &slab : nullptr);
    if (a >= kPi * floor2) {  // else (no polygon found: rounding) the disc's area
      area = a;
      e.r2 = float(a / kPi);
    }
  }
  e.irradiance = Rgb(float(sum[0] / area), float(sum[1] / area), float(sum[2] / area));
  return e;
}

}  // namespace pmlab
