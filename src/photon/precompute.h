// Christensen's precomputed irradiance (JGT 1999): the estimate at every
// m-th photon in tracer order, and a lookup that answers with the nearest
// precomputed photon. In a shared map (single mode) that photon must face
// like the query (a stored normal within a cosine threshold); in a
// topology map every photon lies on similarly oriented polygons, so no
// normal is stored: the paper's saving.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "indexes/index.h"
#include "photon/irradiance.h"
#include "scene/mesh.h"

namespace pmlab {

// The shared maps' normal threshold is the estimate's (EstimateParams::
// normal_cos): the precomputed photons and the surface area apply one test.
struct PrecomputeParams {
  size_t stride = 4;  // every stride-th photon of the tracer's list
};
void validate(const PrecomputeParams& params);  // ParamError naming the parameter

struct PrecomputedMap {
  std::vector<Vec3f> positions;
  std::vector<Rgb> irradiance;
  std::vector<Vec3f> normal;  // shared maps only
  std::unique_ptr<PointIndex> index;
  size_t size() const { return positions.size(); }
};

struct PrecomputedLookup {
  Rgb irradiance;
  bool found = false;
  float dist2 = 0;  // to the precomputed photon used
};

class PrecomputedIrradiance {
 public:
  // Estimates in parallel (TBB), then builds one index per map, largest
  // first, with the maps' back end.
  PrecomputedIrradiance(const IrradianceEstimator& estimator, const Mesh& mesh,
                        const PrecomputeParams& params);

  // The nearest precomputed photon within the estimator's max_dist in the
  // query polygon's map (passing the normal test in a shared map). The
  // irradiance is the front side's: a query from behind its polygon finds
  // none, as the estimate's front-side filter finds no photon.
  PrecomputedLookup lookup(const SurfaceQuery& q, std::vector<Neighbor>& scratch,
                           QueryStats& stats) const;

  size_t count() const;
  // Bytes a precomputed photon takes in each kind of map: position and
  // irradiance, plus the normal in a shared one.
  static size_t payload_bytes(bool shared);
  size_t index_bytes() const;
  size_t payload_bytes() const;
  QueryStats estimate_stats() const { return estimate_stats_; }

 private:
  const PhotonMapSet& maps_;
  const Mesh& mesh_;
  PrecomputeParams params_;
  float r2max_;
  float normal_cos_;
  std::vector<PrecomputedMap> pre_;  // parallel to the photon maps
  QueryStats estimate_stats_;
};

}  // namespace pmlab
