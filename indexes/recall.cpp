#include "indexes/recall.h"

#include <algorithm>

namespace pmlab {

double recall(const std::vector<Neighbor>& found, const std::vector<Neighbor>& truth) {
  if (truth.empty()) return 1;
  float kth = 0;
  for (const Neighbor& t : truth) kth = std::max(kth, t.dist2);
  const float bound = kth + kth * kTieTolerance;
  const size_t hits = size_t(std::count_if(found.begin(), found.end(),
                                           [&](const Neighbor& f) { return f.dist2 <= bound; }));
  return double(std::min(hits, truth.size())) / double(truth.size());
}

double mean_recall(const std::vector<std::vector<Neighbor>>& found,
                   const std::vector<std::vector<Neighbor>>& truth) {
  double sum = 0;
  for (size_t q = 0; q < truth.size(); ++q) sum += recall(found[q], truth[q]);
  return sum / double(truth.size());
}

}  // namespace pmlab
