// Reference CSV files: read alone (pmlab compare) and against the built-in
// Cornell box (the scene sweep). A read that succeeds must give finite
// values and non-negative finite standard errors, one per query.
#include "accuracy/reference_file.h"
#include "fuzz_support.h"

using namespace pmlab;

namespace {

void check_value(const Rgb& value, const Rgb& se) {
  if (!value.isfinite() || !se.isfinite() || se.min_component() < 0)
    fuzz::fail("a reference value or standard error is not finite, or se < 0");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz::write_input("reference.csv", data, size);
  fuzz::refused_or_ran([&] {
    for (const ReferenceRow& r : read_reference_csv(path)) {
      check_value(r.value, r.se);
      fuzz::check_finite(r.point.position, "a reference position");
    }
  });
  fuzz::refused_or_ran([&] {
    const Mesh& mesh = fuzz::cornell().mesh;
    const ReferenceSet set = read_reference_file(path, mesh, fuzz::cornell_embree());
    const size_t n = set.queries.size();
    if (set.value.size() != n || set.se.size() != n || set.region.size() != n)
      fuzz::fail("a reference set's arrays differ in size");
    for (size_t i = 0; i < n; ++i) {
      check_value(set.value[i], set.se[i]);
      if (set.queries[i].polygon >= mesh.polygon_count()) fuzz::fail("a polygon out of range");
    }
  });
  return 0;
}
