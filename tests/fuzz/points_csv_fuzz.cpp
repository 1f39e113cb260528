// Point CSV files (knn --points, --queries) and, under them, the CsvReader
// every table goes through: every field read as text, number and integer.
// A read that succeeds must give finite float points and rows with the
// header's field count.
#include <cmath>

#include "base/csv.h"
#include "base/points_csv.h"
#include "fuzz_support.h"

using namespace pmlab;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz::write_input("points.csv", data, size);
  fuzz::refused_or_ran([&] {
    for (const Vec3f& p : read_points_csv(path))
      if (!isfinite(p)) fuzz::fail("a point is not finite");
  });
  fuzz::refused_or_ran([&] {
    CsvReader csv(path);
    const size_t columns = csv.columns().size();
    if (columns == 0) fuzz::fail("a header without columns");
    for (const std::string& c : csv.columns())
      if (c.empty()) fuzz::fail("an empty column name");
    long last = csv.line();
    while (csv.next()) {
      if (csv.line() <= last) fuzz::fail("line numbers do not increase");
      last = csv.line();
      for (size_t c = 0; c < columns; ++c) {
        const std::string& text = csv.text(c);
        if (text.find('\0') != std::string::npos) fuzz::fail("a field holds a NUL byte");
        fuzz::refused_or_ran([&] {
          if (!std::isfinite(csv.number(c))) fuzz::fail("number() gave a non-finite value");
        });
        fuzz::refused_or_ran([&] { csv.any_number(c); });
        fuzz::refused_or_ran([&] { csv.integer(c); });
      }
    }
  });
  return 0;
}
