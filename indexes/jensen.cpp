// PLACEHOLDER: being written; replaced before this lands.
#include <memory>
#include <stdexcept>

#include "index.h"

namespace pmlab {

std::unique_ptr<PointIndex> make_jensen(SpecReader&) { throw std::runtime_error("jensen: not built yet"); }

}  // namespace pmlab
