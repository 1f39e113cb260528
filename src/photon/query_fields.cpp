#include "photon/query_fields.h"

namespace pmlab {

QueryColumns::QueryColumns(const CsvReader& csv)
    : x_(csv.column("x")), y_(csv.column("y")), z_(csv.column("z")), face_(csv.column("face")) {
  const char* const names[3] = {"nx", "ny", "nz"};
  for (int c = 0; c < 3; ++c) n_[c] = csv.find_column(names[c]);
  if (!(n_[0] && n_[1] && n_[2])) n_[0] = n_[1] = n_[2] = std::nullopt;
  region_ = csv.find_column("region");
}

QueryFields QueryColumns::read(const CsvReader& csv) const {
  QueryFields f;
  f.line = csv.line();
  f.position = Vec3d{csv.number(x_), csv.number(y_), csv.number(z_)};  // braces: in order
  f.face = csv.integer(face_);
  f.text = csv.text(x_) + "," + csv.text(y_) + "," + csv.text(z_) + " face " + csv.text(face_);
  if (n_[0]) {
    f.normal = Vec3d{csv.number(*n_[0]), csv.number(*n_[1]), csv.number(*n_[2])};
    f.text += " normal " + csv.text(*n_[0]) + "," + csv.text(*n_[1]) + "," + csv.text(*n_[2]);
  }
  if (region_) f.region = csv.text(*region_);
  return f;
}

}  // namespace pmlab
