#include "photon/query_answer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "base/progress.h"

namespace pmlab {

Estimate answer_query(const IrradianceEstimator& estimator,
                      const PrecomputedIrradiance* precomputed, const SurfaceQuery& q,
                      EstimateScratch& scratch, QueryStats& stats) {
  if (precomputed) {
    PrecomputedLookup l = precomputed->lookup(q, scratch.found, stats);
    return {l.irradiance, l.found ? 1u : 0u, l.dist2};
  }
  return estimator.estimate(q, scratch, stats);
}

std::vector<Estimate> answer_queries(const IrradianceEstimator& estimator,
                                     const PrecomputedIrradiance* precomputed,
                                     const std::vector<SurfaceQuery>& queries, QueryStats& stats,
                                     const char* label) {
  const size_t n = queries.size();
  std::vector<Estimate> results(n);
  struct Local {
    EstimateScratch scratch;
    QueryStats stats;
  };
  tbb::enumerable_thread_specific<Local> locals;
  Progress progress(label, n, "queries");
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& r) {
    Local& local = locals.local();
    for (size_t i = r.begin(); i != r.end(); ++i)
      results[i] = answer_query(estimator, precomputed, queries[i], local.scratch, local.stats);
    progress.add(r.size());
  });
  progress.finish();
  for (const Local& l : locals) stats += l.stats;
  return results;
}

}  // namespace pmlab
