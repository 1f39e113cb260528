#include "base/statistics.h"

#include <algorithm>
#include <cmath>

namespace pmlab {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(mid), v.end());
  if (v.size() % 2) return v[mid];
  // After nth_element the lower half holds the smaller values: its largest
  // is the lower middle one.
  return (*std::max_element(v.begin(), v.begin() + long(mid)) + v[mid]) / 2;
}

}  // namespace pmlab
