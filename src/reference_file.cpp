#include "reference_file.h"

#include "error.h"
#include "points_csv.h"
#include "surface_queries.h"

namespace pmlab {

ReferenceSet read_reference_file(const std::string& path, const Mesh& mesh,
                                 const EmbreeScene& scene) {
  ReferenceSet set;
  set.queries = read_surface_queries(path, mesh, scene).queries;
  CsvReader csv(path);  // the value columns, row for row with the queries
  size_t e[3], se[3];
  const char* channel = "rgb";
  for (int c = 0; c < 3; ++c) {
    e[c] = csv.column(std::string("e_") + channel[c]);
    se[c] = csv.column(std::string("se_") + channel[c]);
  }
  const std::optional<size_t> region = csv.find_column("region");
  while (csv.next()) {
    float v[3], s[3];
    for (int c = 0; c < 3; ++c) {
      v[c] = float(csv.number(e[c]));
      s[c] = float(csv.number(se[c]));
      if (s[c] < 0)
        throw InputError(
            located(path, csv.line(), std::string("se_") + channel[c] + " is negative"));
    }
    set.value.emplace_back(v[0], v[1], v[2]);
    set.se.emplace_back(s[0], s[1], s[2]);
    set.region.push_back(region ? csv.text(*region) : std::string());
  }
  return set;
}

}  // namespace pmlab
