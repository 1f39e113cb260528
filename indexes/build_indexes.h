// Building many indexes at once (one per photon map): a TBB loop over the
// builds, largest first, so that a big map started last does not leave the
// other cores idle. The thread count is TBB's (see cli::ThreadLimit).
#pragma once

#include <cstddef>
#include <vector>

#include "indexes/index.h"

namespace pmlab {

struct IndexBuild {
  PointIndex* index;
  const Vec3f* points;
  size_t n;
};

void build_indexes(const std::vector<IndexBuild>& builds);

}  // namespace pmlab
