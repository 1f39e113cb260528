// The `eps` query parameter of the back ends whose libraries offer
// (1 + eps)-approximate k-NN (ANN, CGAL): read on every call, with its
// default when absent, so that the setting is what the last spec says.
#pragma once

#include <cmath>
#include <string>

#include "base/error.h"
#include "base/spec.h"

namespace pmlab {

inline double read_eps(SpecReader& params, const std::string& backend) {
  const double eps = params.number(
      "eps", 0, "approximation: each reported distance within (1+eps) of the true one (0: exact)");
  if (!(eps >= 0) || !std::isfinite(eps))
    throw UsageError(backend + ": eps = " + std::to_string(eps) + ": must be finite and >= 0");
  return eps;
}

}  // namespace pmlab
