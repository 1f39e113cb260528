#include "photon/estimate_file.h"

#include <limits>

#include "base/error.h"

namespace pmlab {

const std::vector<std::string>& estimate_columns() {
  static const std::vector<std::string> columns = {"e_r", "e_g", "e_b", "n_found", "r2"};
  return columns;
}

void write_estimate_csv(std::ostream& os, const SurfaceQueryFile& queries,
                        const std::vector<Estimate>& estimates) {
  for (const std::string& c : queries.columns) os << csv_field(c) << ",";
  for (size_t i = 0; i < estimate_columns().size(); ++i)
    os << (i ? "," : "") << estimate_columns()[i];
  os << "\n";
  for (size_t i = 0; i < estimates.size(); ++i) {
    for (const std::string& f : queries.rows[i]) os << csv_field(f) << ",";
    const Estimate& e = estimates[i];
    os << csv_number(e.irradiance.r) << "," << csv_number(e.irradiance.g) << ","
       << csv_number(e.irradiance.b) << "," << e.n_found << "," << csv_number(e.r2) << "\n";
  }
}

EstimateReader::EstimateReader(const std::string& path)
    : csv_(path),
      point_(csv_),
      e_{csv_.column("e_r"), csv_.column("e_g"), csv_.column("e_b")},
      n_found_(csv_.find_column("n_found")),
      r2_(csv_.find_column("r2")) {}

bool EstimateReader::next(EstimateRow& row) {
  if (!csv_.next()) return false;
  row.point = point_.read(csv_);
  float v[3];
  for (int c = 0; c < 3; ++c) v[c] = float(csv_.any_number(e_[c]));
  row.irradiance = Rgb(v[0], v[1], v[2]);
  row.n_found.reset();
  if (n_found_) {
    const long n = csv_.integer(*n_found_);
    if (n < 0 || n > long(std::numeric_limits<uint32_t>::max()))
      throw InputError(located(path(), csv_.line(),
                               "column 'n_found': not a photon count: " + csv_.text(*n_found_)));
    row.n_found = uint32_t(n);
  }
  row.r2.reset();
  if (r2_) row.r2 = float(csv_.any_number(*r2_));
  return true;
}

std::vector<EstimateRow> read_estimate_csv(const std::string& path) {
  EstimateReader reader(path);
  std::vector<EstimateRow> rows;
  for (EstimateRow row; reader.next(row);) rows.push_back(row);
  return rows;
}

}  // namespace pmlab
