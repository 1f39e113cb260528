// The answer to a surface query, as irradiance and render give it: the
// precomputed irradiance's lookup when there is one (n_found 1 when a
// precomputed photon answered, r2 its squared distance), else Jensen's
// estimate. One copy for the one-process and the distributed paths.
#pragma once

#include <vector>

#include "photon/irradiance.h"
#include "photon/precompute.h"

namespace pmlab {

Estimate answer_query(const IrradianceEstimator& estimator,
                      const PrecomputedIrradiance* precomputed, const SurfaceQuery& q,
                      EstimateScratch& scratch, QueryStats& stats);

// Every query answered in parallel (TBB), in their order; their search
// statistics added to `stats`; a progress bar labelled `label`.
std::vector<Estimate> answer_queries(const IrradianceEstimator& estimator,
                                     const PrecomputedIrradiance* precomputed,
                                     const std::vector<SurfaceQuery>& queries, QueryStats& stats,
                                     const char* label);

}  // namespace pmlab
