// PLACEHOLDER: being written; replaced before this lands.
#include <memory>
#include <stdexcept>

#include "index.h"

namespace pmlab {

std::unique_ptr<PointIndex> make_flann_kdtree(SpecReader&) { throw std::runtime_error("flann_kdtree: not built yet"); }

}  // namespace pmlab
