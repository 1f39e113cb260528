// Order statistics of measured values, one copy for every caller (the knn
// command's query latencies, the sweep's timings, the reference's relative
// standard errors).
#pragma once

#include <vector>

namespace pmlab {

// The middle value, or the mean of the two middle values of an even count
// ((lower + upper) / 2). NaN when empty. The values must not be NaN.
// Linear time (nth_element): the copy is reordered, the caller's values not.
double median(std::vector<double> values);

}  // namespace pmlab
