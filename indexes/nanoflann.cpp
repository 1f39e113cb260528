// PLACEHOLDER: being written; replaced before this lands.
#include <memory>
#include <stdexcept>

#include "index.h"

namespace pmlab {

std::unique_ptr<PointIndex> make_nanoflann(SpecReader&) { throw std::runtime_error("nanoflann: not built yet"); }

}  // namespace pmlab
