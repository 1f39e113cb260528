// The neighbours CSV that pmlab knn writes (docs/formats.md).
#pragma once

#include <ostream>
#include <vector>

#include "indexes/index.h"

namespace pmlab {

// Neighbours CSV: header query,rank,id,dist2; answers[q] is query q's result
// in any order, written sorted by (dist2, id) so rank 0 is the nearest;
// dist2 in the shortest form that reads back to the same float.
void write_neighbours_csv(std::ostream& os, const std::vector<std::vector<Neighbor>>& answers);

}  // namespace pmlab
