// Surface queries of a distributed run answered by the ranks that own their
// maps: each rank's queries go to the owner of their polygon's map (one
// all_to_all), the owners answer them with answer_queries (the one-process
// code), and the answers come back (another) in each rank's query order.
// A query whose polygon has no map is answered where it was asked (the
// estimate of no map: zero, without reading a map).
#pragma once

#include <vector>

#include "base/comm.h"
#include "photon/irradiance.h"
#include "photon/photon_map_set.h"
#include "photon/precompute.h"

namespace pmlab {

// Collective: every rank calls it, with its own queries (maybe none).
// owner[m]: the rank owning map m. `stats`: the searches this rank did.
std::vector<Estimate> answer_distributed(Comm& comm, const PhotonMapSet& maps,
                                         const std::vector<int>& owner,
                                         const IrradianceEstimator& estimator,
                                         const PrecomputedIrradiance* precomputed,
                                         const std::vector<SurfaceQuery>& queries,
                                         QueryStats& stats, const char* label);

}  // namespace pmlab
