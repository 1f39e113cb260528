// Creates index back ends from spec strings: "jensen", "nanoflann:leaf=20",
// "flann-kdtree:trees=4,checks=256".
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "indexes/index.h"

namespace pmlab {

struct IndexBackend {
  std::string name;
  std::string summary;
  // Reads the build parameters it takes from the reader (the registry then
  // passes the same reader to set_query_params). With no parameters given,
  // the index's spec() shows every default.
  std::unique_ptr<PointIndex> (*make)(SpecReader& params);
};

// Every back end, in the order --help lists them.
const std::vector<IndexBackend>& index_backends();

// Throws UsageError for an unknown name (listing the back ends) or an unknown
// or invalid parameter (listing the back end's parameters). The index is
// empty until build().
std::unique_ptr<PointIndex> make_index(const std::string& spec);

// Applies the query parameters of `spec` (same form; the name must match the
// index's) to an already built index. Throws UsageError like make_index.
void set_query_params(PointIndex& index, const std::string& spec);

}  // namespace pmlab
