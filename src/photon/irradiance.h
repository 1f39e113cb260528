// Jensen's irradiance estimate: the k nearest photons within a maximum
// radius, filtered, their power summed over an area. In topology mode the
// search uses only the query polygon's map; a shared map (single mode, auto's
// small partitions) adds the disc filter against leaking through corners.
// The area is the disc pi r^2, the photons' convex hull, or (`surface`) the
// area of the map's own polygons inside the search ball, through the same
// filters as the photons (map_surfaces.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/rgb.h"
#include "base/vec3.h"
#include "indexes/index.h"
#include "photon/map_surfaces.h"
#include "photon/photon_map_set.h"

namespace pmlab {

enum class AreaMethod { disc, hull, surface };
AreaMethod parse_area_method(const std::string& text);  // ParamError naming area
const char* area_method_name(AreaMethod method);

struct EstimateParams {
  size_t k = 200;
  float max_dist = 0;    // absolute; 0 in PipelineParams: a share of the scene's diagonal
  size_t min_count = 8;  // fewer contributing photons give zero
  // Shared maps: photons farther than disc * r from the tangent plane are
  // dropped (Jensen's disc instead of a sphere). 0.1 keeps the photons of a
  // surface curved with radius above 5 r (its sag over r is r^2 / 2R).
  float disc = 0.1f;
  AreaMethod area = AreaMethod::disc;
  // Shared maps: the least n . n_query of a polygon whose photons (and area)
  // count in the surface area's estimate, and of a precomputed photon that
  // answers a lookup (precompute.h).
  float normal_cos = 0.9f;
};
void validate(const EstimateParams& params);  // ParamError naming the parameter

// A point on a surface: its polygon and the normal of the side asked about
// (for a surface point, its polygon's front-side normal).
struct SurfaceQuery {
  Vec3f position;  // in the mesh's frame
  Vec3f normal;    // unit
  uint32_t polygon;
};

struct Estimate {
  Rgb irradiance;    // W / m^2 (scene units squared)
  uint32_t n_found;  // photons that contributed
  float r2;          // the squared radius of the disc, or the hull's or surface's area / pi
};

// Below this fraction of max_dist the disc's radius is not taken smaller: when
// all the photons found coincide (r -> 0) the estimate stays finite, as if
// they were spread over a disc of 1e-3 max_dist.
constexpr float kMinRadiusFraction = 1e-3f;

// Per-thread scratch memory of the estimate.
struct EstimateScratch {
  std::vector<Neighbor> found;
  std::vector<float> u, v;  // projected photons, for the hull
  std::vector<uint32_t> hull, sorted;
};

class IrradianceEstimator {
 public:
  // `surfaces` is needed by (only) the surface area: ParamError naming area
  // without it.
  IrradianceEstimator(const PhotonMapSet& maps, const EstimateParams& params,
                      const MapSurfaces* surfaces = nullptr);
  const EstimateParams& params() const { return params_; }
  const PhotonMapSet& maps() const { return maps_; }

  Estimate estimate(const SurfaceQuery& q, EstimateScratch& scratch, QueryStats& stats) const;

 private:
  const PhotonMapSet& maps_;
  EstimateParams params_;
  const MapSurfaces* surfaces_;
};

// Area of the convex hull of the points (u[i], v[i]) and, in `on_hull`, the
// indices of its vertices (Andrew's monotone chain; collinear points on an
// edge are not vertices); `sorted` is scratch. Exposed for its tests.
double convex_hull_area(const std::vector<float>& u, const std::vector<float>& v,
                        std::vector<uint32_t>& on_hull, std::vector<uint32_t>& sorted);

}  // namespace pmlab
