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
  // True when it cannot be made without parameters (a plugin's path): the
  // listing then shows it only when given in full.
  bool needs_params = false;
};

// Every back end, in the order --help lists them.
const std::vector<IndexBackend>& index_backends();

// Throws UsageError for an unknown name (listing the back ends) or an unknown
// or invalid parameter (listing the back end's parameters). The index is
// empty until build().
std::unique_ptr<PointIndex> make_index(const std::string& spec);

// What a back end is and takes, for `pmlab knn --list`: its parameters are
// the ones its factory (build) and set_query_params (query) ask a reader for,
// with their defaults and docs.
struct BackendDescription {
  std::string name, summary, library;
  bool exact = true, concurrent = true;
  std::vector<SpecParam> build, query;
};

// The back end a spec names, described (a plugin needs its path).
BackendDescription describe_backend(const std::string& spec);

// The libraries every registered back end measures, with their versions,
// distinct, in registry order: "nanoflann 1.4.3; FLANN 1.9.2; ...".
std::string index_libraries();

// Applies the query parameters of `spec` (same form; the name must match the
// index's) to an already built index. Throws UsageError like make_index.
void set_query_params(PointIndex& index, const std::string& spec);

}  // namespace pmlab
