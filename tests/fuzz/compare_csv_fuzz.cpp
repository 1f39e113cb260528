// pmlab compare's CSV inputs: the estimate, then a line "--8<--" and the
// reference. The estimate is read alone (its reader) and both are matched
// and scored as `pmlab compare` does.
#include <cmath>

#include "accuracy/comparison.h"
#include "accuracy/error_metrics.h"
#include "fuzz_support.h"
#include "photon/estimate_file.h"

using namespace pmlab;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<std::string> parts = fuzz::split_input(data, size, 2);
  const std::string estimate = fuzz::write_input("estimate.csv", parts[0]);
  const std::string reference =
      fuzz::write_input("reference.csv", parts.size() > 1 ? parts[1] : std::string());
  fuzz::refused_or_ran([&] {
    for (const EstimateRow& r : read_estimate_csv(estimate))
      fuzz::check_finite(r.point.position, "an estimate position");
  });
  fuzz::refused_or_ran([&] {
    const std::vector<ErrorPoint> points = compare_csv_files(estimate, reference);
    if (points.empty()) fuzz::fail("compare_csv_files matched no rows and did not refuse");
    for (const ErrorPoint& p : points)
      if (!p.reference.isfinite() || !p.reference_se.isfinite())
        fuzz::fail("a matched reference value is not finite");
    error_metrics(points);
    error_metrics_by_region(points);
  });
  return 0;
}
