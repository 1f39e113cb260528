// PLACEHOLDER: being written; replaced before this lands.
#include <memory>
#include <stdexcept>

#include "index.h"

namespace pmlab {

std::unique_ptr<PointIndex> make_embree_points(SpecReader&) { throw std::runtime_error("embree: not built yet"); }

}  // namespace pmlab
