// Recall of k-NN answers against the exact answer, for approximate back
// ends (pmlab knn and the index sweep score theirs with these).
#pragma once

#include <vector>

#include "indexes/index.h"

namespace pmlab {

// A distance computed by another code path may differ in the last bits
// (docs/indexes.md): a found neighbour counts as a true one when its dist2 is at
// most the true k-th dist2 times (1 + kTieTolerance).
constexpr float kTieTolerance = 1e-6f;

// One query: (found neighbours whose dist2 is at most the true k-th dist2,
// within kTieTolerance) / (true neighbours), capped at 1, so that which of
// several tied points a back end returns does not matter. 1 when `truth` is
// empty (no point within the search radius).
double recall(const std::vector<Neighbor>& found, const std::vector<Neighbor>& truth);

// The mean of recall over the queries: found[q] against truth[q] (found has
// at least truth's size). truth must not be empty.
double mean_recall(const std::vector<std::vector<Neighbor>>& found,
                   const std::vector<std::vector<Neighbor>>& truth);

}  // namespace pmlab
