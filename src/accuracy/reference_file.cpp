#include "accuracy/reference_file.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>

#include "base/error.h"
#include "base/fnv1a.h"
#include "photon/photon_file.h"

namespace pmlab {

std::string scene_id(const Mesh& mesh) {
  Fnv1a h;
  h.add(scene_hash(mesh));
  for (double v : {mesh.offset.x, mesh.offset.y, mesh.offset.z}) h.add(v);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, h.value());
  return buf;
}

const std::vector<std::string>& reference_value_columns() {
  static const std::vector<std::string> columns = {"e_r", "e_g", "e_b", "se_r", "se_g", "se_b"};
  return columns;
}

void write_reference_csv(std::ostream& os, const SurfaceQueryFile& queries,
                         const std::vector<Rgb>& value, const std::vector<Rgb>& se,
                         const std::string& scene_id) {
  std::vector<bool> keep;  // the query file's scene_id is not this file's
  for (const std::string& c : queries.columns) {
    keep.push_back(c != "scene_id");
    if (keep.back()) os << csv_field(c) << ",";
  }
  for (const std::string& c : reference_value_columns()) os << c << ",";
  os << "scene_id\n";
  for (size_t i = 0; i < value.size(); ++i) {
    for (size_t c = 0; c < queries.rows[i].size(); ++c)
      if (keep[c]) os << csv_field(queries.rows[i][c]) << ",";
    const Rgb &e = value[i], &s = se[i];
    os << csv_number(e.r) << "," << csv_number(e.g) << "," << csv_number(e.b) << ","
       << csv_number(s.r) << "," << csv_number(s.g) << "," << csv_number(s.b) << "," << scene_id
       << "\n";
  }
}

ReferenceReader::ReferenceReader(const std::string& path) : csv_(path), point_(csv_) {
  const char* const channel = "rgb";
  for (int c = 0; c < 3; ++c) {
    e_[c] = csv_.column(std::string("e_") + channel[c]);
    se_[c] = csv_.column(std::string("se_") + channel[c]);
  }
  scene_id_ = csv_.find_column("scene_id");
}

float ReferenceReader::channel(size_t col, bool se) const {
  const double v = csv_.number(col);  // finite
  const auto fail = [&](const std::string& what) {
    throw InputError(
        located(path(), csv_.line(),
                "column '" + csv_.columns()[col] + "': " + what + ": " + csv_.text(col)));
  };
  if (!std::isfinite(float(v))) fail("outside float range");
  if (se && v < 0) fail("a standard error must be >= 0");
  return float(v);
}

bool ReferenceReader::next(ReferenceRow& row) {
  if (!csv_.next()) return false;
  row.point = point_.read(csv_);
  float v[3], s[3];
  for (int c = 0; c < 3; ++c) {
    v[c] = channel(e_[c], false);
    s[c] = channel(se_[c], true);
  }
  row.value = Rgb(v[0], v[1], v[2]);
  row.se = Rgb(s[0], s[1], s[2]);
  row.scene_id.reset();
  if (scene_id_) row.scene_id = csv_.text(*scene_id_);
  return true;
}

std::vector<ReferenceRow> read_reference_csv(const std::string& path) {
  ReferenceReader reader(path);
  std::vector<ReferenceRow> rows;
  for (ReferenceRow row; reader.next(row);) rows.push_back(row);
  return rows;
}

ReferenceSet read_reference_file(const std::string& path, const Mesh& mesh,
                                 const EmbreeScene& scene) {
  ReferenceSet set;
  set.queries = read_surface_queries(path, mesh, scene).queries;
  ReferenceReader reader(path);  // the value columns, row for row with the queries
  const std::string ours = scene_id(mesh);
  for (ReferenceRow row; reader.next(row);) {
    if (row.scene_id && *row.scene_id != ours)
      throw InputError(located(path, row.point.line,
                               "scene_id " + *row.scene_id + " is another scene's (this scene's: " +
                                   ours + "): compute its reference with pmlab reference"));
    set.value.push_back(row.value);
    set.se.push_back(row.se);
    set.region.push_back(row.point.region.value_or(""));
  }
  return set;
}

}  // namespace pmlab
