// The estimate CSV that `pmlab irradiance --out` writes (docs/formats.md,
// "Formats"): the columns of its surface query file (surface_queries.h, face
// -1 resolved to the polygon found) followed by e_r,e_g,e_b,n_found,r2, and
// its reader, as `pmlab compare` scores it against a reference
// (accuracy/comparison.h).
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "base/csv.h"
#include "base/rgb.h"
#include "photon/irradiance.h"
#include "photon/query_fields.h"
#include "photon/surface_queries.h"

namespace pmlab {

// The columns an estimate CSV adds after the query columns: e_r, e_g, e_b,
// n_found, r2 (a query file must not have them: read_surface_queries).
const std::vector<std::string>& estimate_columns();

// Row i: the query file's fields (csv_field) and estimates[i], numbers as
// csv_number writes them (%.9g: every float reads back exactly). estimates
// has one value per query.
void write_estimate_csv(std::ostream& os, const SurfaceQueryFile& queries,
                        const std::vector<Estimate>& estimates);

struct EstimateRow {
  QueryFields point;
  // As written, any float: NaN, infinite or negative estimates are read, to
  // be counted by the metrics (error_metrics.h).
  Rgb irradiance;
  std::optional<uint32_t> n_found;  // when the file has the column
  std::optional<float> r2;          // when the file has the column (any float)
};

// An estimate CSV, row by row. Required columns: x, y, z, face, e_r, e_g,
// e_b; the normal, region, n_found and r2 are read when present (a file
// written by hand may lack them). Every error is an InputError naming the
// file and line: a missing column (at the header), a field count that
// differs from the header's, a position, normal or face that is not a finite
// number (an integer), an e_* or r2 that is not a number, an n_found that is
// not a count.
class EstimateReader {
 public:
  explicit EstimateReader(const std::string& path);
  const std::string& path() const { return csv_.path(); }
  // The next row into row; false at the end.
  bool next(EstimateRow& row);

 private:
  CsvReader csv_;
  QueryColumns point_;
  size_t e_[3];
  std::optional<size_t> n_found_, r2_;
};

// All the rows of an estimate CSV (EstimateReader's errors; none for a file
// without rows).
std::vector<EstimateRow> read_estimate_csv(const std::string& path);

}  // namespace pmlab
